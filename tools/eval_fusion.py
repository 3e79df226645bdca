#!/usr/bin/python3
"""The paper's fusion comparison on held-out simulator scenes: RGB-only, event-only, Early Fusion,
Simple Late Fusion and Spatiotemporal Late Fusion, AP50 per scenario against the L-RGB ground truth.

For every scene (day, night-lit, night-dark) and seed (default 1001..1003, never used in training):
1. `evfuse simulate` (960x600 RGB at 10 fps, 6 s, 18 objects: the detectors' training geometry),
   `evfuse frames` (the event_frames service's aligned 5 ms frames at every RGB stamp, E = 30),
   `evfuse motion` (the motion service's masks) and `evfuse blend` (EF, alpha 0.5);
2. `evfuse detect` with the shipped models at their deployed settings (deploy/config/detector_*.yaml
   thresholds): rgb on RGB, eb on the aligned event frames, ef = the rgb model on the blends;
3. `evfuse fuse --method slf|stlf --rgb --eb --motion` with deploy/config/fusion.yaml (evfuse's SLF),
   with its SLF extensions off (the paper's SLF and STLF: `-paper`), and STLF for every C of the
   ablation;
4. merges the scenes and runs `evfuse eval --by scenario --json` (AP50, VOC all-point; precision and
   recall at --conf) with every method, plus `--plots` (PR curves per class, CAR among them).
Writes OUT/report.md (Markdown tables), OUT/reports.json, OUT/plots/ and OUT/ablation_stlf_c.png.

Usage: /usr/bin/python3 tools/eval_fusion.py --evfuse build/tools/evfuse [--out eval-fusion]
         [--seeds 1001 1002 1003] [--jobs 2] [--ef-model NAME=MODEL.onnx ...]
`--ef-model` adds a method: that model on the blends at the ef detector's settings (e.g. EF-1 and
EF-2, trained on `evfuse label` pseudo-labels by tools/train_detector.py --set ef1 / ef2).
"""

import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ("day", "night-lit", "night-dark")
ABLATION_C = (0.3, 0.5, 0.6, 0.7, 0.77, 0.85, 0.9, 1.0)
# evfuse's SLF extensions off (deploy/config/fusion.yaml documents each).
PAPER_SLF = {"fused_score": "weighted", "overlap_iou": 0, "min_pair_iou": 0, "event_only_weight": 1}


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"eval_fusion: {' '.join(map(str, cmd))} failed ({r.returncode}): "
                 f"{r.stderr.strip()[-2000:]}")
    return r.stdout


def prepare(evfuse, folder, scene, seed):
    """Simulated scene with eb/, motion/ and ef/ beside rgb/ (skipped when complete)."""
    done = os.path.join(folder, ".complete")
    if os.path.exists(done):
        return folder
    tmp = folder + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    run([evfuse, "simulate", "--out", tmp, "--scene", scene, "--seed", seed, "--seconds", 6,
         "--rgb-size", "960x600", "--rgb-fps", 10, "--objects", 18, "--quiet"])
    run([evfuse, "frames", "--events", f"{tmp}/events.raw", "--rgb-timestamps",
         f"{tmp}/rgb_timestamps.csv", "--calibration", f"{tmp}/calibration_gt.yaml",
         "--rgb-size", "960x600", "--out", f"{tmp}/eb", "--quiet"])
    os.remove(f"{tmp}/events.raw")
    run([evfuse, "motion", "--images", f"{tmp}/rgb", "--out", f"{tmp}/motion", "--quiet"])
    run([evfuse, "blend", "--rgb", f"{tmp}/rgb", "--events", f"{tmp}/eb", "--out", f"{tmp}/ef",
         "--quiet"])
    shutil.rmtree(folder, ignore_errors=True)
    os.rename(tmp, folder)
    open(done, "w").close()
    return folder


def detect_and_fuse(evfuse, folder, threads, ef_models=()):
    ts = f"{folder}/rgb_timestamps.csv"
    models = f"{ROOT}/deploy/models"
    runs = [("rgb", "rgb", f"{models}/rgb.onnx", "rgb"), ("eb", "eb", f"{models}/eb.onnx", "eb"),
            ("ef", "ef", f"{models}/rgb.onnx", "ef")]
    runs += [(name, "ef", os.path.abspath(path), "ef") for name, path in ef_models]
    for name, images, model, kind in runs:
        run([evfuse, "detect", "--config", f"{ROOT}/deploy/config/detector_{kind}.yaml",
             "--model", model, "--images", f"{folder}/{images}",
             "--timestamps", ts, "--threads", threads, "--out", f"{folder}/det_{name}.json",
             "--quiet"])
    common = ["--rgb", f"{folder}/det_rgb.json", "--eb", f"{folder}/det_eb.json", "--motion",
              f"{folder}/motion", "--quiet"]
    with open(f"{ROOT}/deploy/config/fusion.yaml") as f:
        shipped = f.read().replace("../models/", f"{models}/")
    configs = {"": shipped, "_paper": paper_config(shipped)}
    configs.update({f"_c{c}": shipped.replace("rgb_confidence: 0.77", f"rgb_confidence: {c}")
                    for c in ABLATION_C})
    for tag, text in configs.items():
        cfg = f"{folder}/fusion{tag}.yaml"
        with open(cfg, "w") as f:
            f.write(text)
        methods = ("stlf",) if tag.startswith("_c") else ("slf", "stlf")
        for m in methods:
            run([evfuse, "fuse", "--method", m, "--config", cfg, *common, "--out",
                 f"{folder}/{m}{tag}.json"])


def paper_config(text):
    """The shipped fusion YAML with evfuse's SLF extensions off: the paper's SLF and STLF."""
    for key, value in PAPER_SLF.items():
        lines = text.split("\n")
        for i, line in enumerate(lines):
            if line.strip().startswith(f"{key}:"):
                indent = line[:len(line) - len(line.lstrip())]
                comment = line[line.index("#"):] if "#" in line else ""
                lines[i] = f"{indent}{key}: {value}".ljust(32) + comment
        text = "\n".join(lines)
    return text


def merge(folders, name, out):
    """One OpenLABEL file of every scene's `name`, frames renumbered scene after scene."""
    merged = None
    frames, objects = {}, {}
    offset = 0
    for folder in folders:
        with open(os.path.join(folder, name)) as f:
            doc = json.load(f)
        tag = os.path.basename(folder)
        if merged is None:
            merged = doc
        count = 0
        for key, frame in doc["openlabel"]["frames"].items():
            renamed = {}
            for uid, obj in frame.get("objects", {}).items():
                renamed[f"{tag}_{uid}"] = obj
                if uid in doc["openlabel"].get("objects", {}):
                    objects[f"{tag}_{uid}"] = doc["openlabel"]["objects"][uid]
            frames[str(offset + int(key))] = dict(frame, objects=renamed)
            count = max(count, int(key) + 1)
        offset += count_frames(folder)
    merged["openlabel"]["frames"] = frames
    merged["openlabel"]["objects"] = objects
    with open(out, "w") as f:
        json.dump(merged, f)
    return out


def count_frames(folder):
    with open(os.path.join(folder, "rgb_timestamps.csv")) as f:
        return sum(1 for line in f if line.strip() and not line.startswith("frame"))


def evaluate(evfuse, gt, preds, conf, plots=None):
    cmd = [evfuse, "eval", "--gt", gt, "--iou", 0.5, "--conf", conf, "--by", "scenario", "--json"]
    for name, path in preds:
        cmd += ["--pred", f"{name}={path}"]
    if plots:
        cmd += ["--plots", plots]
    return json.loads(run(cmd))


def reports_by_name(result, names):
    return result["methods"] if "methods" in result else {names[0]: result}


def cell(v, key):
    return "—" if v is None or v.get(key) is None else f"{v[key]:.3f}"


def tables(reps, names, conf):
    lines = ["| method | " + " | ".join(f"{s} mAP" for s in SCENES) + " | " +
             " | ".join(f"{s} CAR AP" for s in SCENES) + " |",
             "|---|" + "---|" * (2 * len(SCENES))]
    for n in names:
        g = reps[n]["groups"]["scenario"]
        maps = [cell(g.get(s), "map") for s in SCENES]
        cars = [cell(g.get(s, {}).get("classes", {}).get("CAR"), "ap") for s in SCENES]
        lines.append(f"| {n} | " + " | ".join(maps + cars) + " |")
    lines += ["", f"Precision / recall over every class at confidence {conf}:", "",
              "| method | " + " | ".join(f"{s} P / R" for s in SCENES) + " |",
              "|---|" + "---|" * len(SCENES)]
    for n in names:
        g = reps[n]["groups"]["scenario"]
        cells = []
        for s in SCENES:
            tp = sum(c.get("tp", 0) for c in g[s]["classes"].values())
            fp = sum(c.get("fp", 0) for c in g[s]["classes"].values())
            fn = sum(c.get("fn", 0) for c in g[s]["classes"].values())
            p = tp / (tp + fp) if tp + fp else 0.0
            r = tp / (tp + fn) if tp + fn else 0.0
            cells.append(f"{p:.3f} / {r:.3f}")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def ablation_plot(values, path):
    """mAP over C per scenario: a small line chart (white background, one colour per scene)."""
    w, h, m = 640, 400, 60
    img = np.full((h, w, 3), 255, np.uint8)
    colours = {"day": (0, 140, 255), "night-lit": (200, 80, 0), "night-dark": (60, 60, 60)}
    x0, x1, y0, y1 = m, w - 20, h - m, 30
    lo, hi = min(ABLATION_C), max(ABLATION_C)
    top = max(max(v) for v in values.values()) * 1.1 or 1.0

    def px(c, v):
        return (int(x0 + (c - lo) / (hi - lo) * (x1 - x0)), int(y0 - v / top * (y0 - y1)))

    cv2.line(img, (x0, y0), (x1, y0), (0, 0, 0), 1)
    cv2.line(img, (x0, y0), (x0, y1), (0, 0, 0), 1)
    for c in ABLATION_C:
        cv2.putText(img, f"{c:g}", (px(c, 0)[0] - 12, y0 + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (0, 0, 0), 1, cv2.LINE_AA)
    for i in range(5):
        v = top * i / 4
        cv2.putText(img, f"{v:.2f}", (8, px(lo, v)[1] + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (0, 0, 0), 1, cv2.LINE_AA)
    for k, (scene, ys) in enumerate(values.items()):
        pts = [px(c, v) for c, v in zip(ABLATION_C, ys)]
        for a, b in zip(pts, pts[1:]):
            cv2.line(img, a, b, colours[scene], 2, cv2.LINE_AA)
        for p in pts:
            cv2.circle(img, p, 3, colours[scene], -1, cv2.LINE_AA)
        cv2.putText(img, scene, (x1 - 110, y1 + 16 * k + 10), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    colours[scene], 1, cv2.LINE_AA)
    cv2.putText(img, "STLF mAP (AP50) over C, the RGB-only confidence gate", (m, 20),
                cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(path, img)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evfuse", required=True)
    ap.add_argument("--out", default="eval-fusion")
    ap.add_argument("--seeds", nargs="+", default=["1001", "1002", "1003"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--conf", type=float, default=0.3)
    ap.add_argument("--ef-model", nargs="*", default=[], help="NAME=MODEL.onnx on the blends")
    a = ap.parse_args()
    ef_models = [tuple(m.split("=", 1)) for m in a.ef_model]
    if any(len(m) != 2 for m in ef_models):
        sys.exit("eval_fusion: --ef-model expects NAME=MODEL.onnx")
    evfuse = os.path.abspath(a.evfuse)
    os.makedirs(a.out, exist_ok=True)
    work = [(os.path.join(a.out, "scenes", f"{s}_{seed}"), s, seed)
            for s in SCENES for seed in a.seeds]
    os.makedirs(os.path.join(a.out, "scenes"), exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        folders = list(pool.map(lambda w: prepare(evfuse, *w), work))
        print(f"eval_fusion: {len(folders)} scenes ready", file=sys.stderr)
        list(pool.map(lambda f: detect_and_fuse(evfuse, f, a.threads, ef_models), folders))
    print("eval_fusion: detected and fused", file=sys.stderr)
    merged = os.path.join(a.out, "merged")
    os.makedirs(merged, exist_ok=True)
    gt = merge(folders, "labels_rgb.json", os.path.join(merged, "gt.json"))
    methods = [("RGB", "det_rgb.json"), ("EB", "det_eb.json"), ("EF", "det_ef.json")]
    methods += [(name, f"det_{name}.json") for name, _ in ef_models]
    methods += [("SLF-paper", "slf_paper.json"), ("STLF-paper", "stlf_paper.json"),
                ("SLF", "slf.json"), ("STLF", "stlf.json")]
    preds = [(n, merge(folders, f, os.path.join(merged, f))) for n, f in methods]
    names = [n for n, _ in preds]
    result = evaluate(evfuse, gt, preds, a.conf, os.path.join(a.out, "plots"))
    reps = reports_by_name(result, names)
    abl = [(f"C{c}", merge(folders, f"stlf_c{c}.json", os.path.join(merged, f"stlf_c{c}.json")))
           for c in ABLATION_C]
    abl_reps = reports_by_name(evaluate(evfuse, gt, abl, a.conf), [n for n, _ in abl])
    curve = {s: [abl_reps[f"C{c}"]["groups"]["scenario"][s]["map"] or 0.0 for c in ABLATION_C]
             for s in SCENES}
    ablation_plot(curve, os.path.join(a.out, "ablation_stlf_c.png"))
    text = tables(reps, names, a.conf)
    text += "\n\nSTLF mAP over C (the RGB-only confidence gate):\n\n| C | " + " | ".join(
        SCENES) + " |\n|---|" + "---|" * len(SCENES) + "\n"
    for i, c in enumerate(ABLATION_C):
        text += f"| {c:g} | " + " | ".join(f"{curve[s][i]:.3f}" for s in SCENES) + " |\n"
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "reports.json"), "w") as f:
        json.dump({"methods": reps, "ablation": abl_reps}, f, indent=1)
    print(text)


if __name__ == "__main__":
    main()
