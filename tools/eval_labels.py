#!/usr/bin/python3
"""Pseudo-labelled datasets from simulator recordings with `evfuse label`, and how good they are.

Stages (each skips the work already done in OUT):
  calibrate  `evfuse simulate` a day scene (seed --calib-seed, 4.5 s, 960x600 at 25 fps, as the
             main job) and `evfuse calibrate` it: OUT/calibration.yaml, scored against the
             simulator's transform (OUT/calibration_eval.json). The rig is fixed, so this one
             calibration serves every scene, as on a roadside unit.
  data       Day training scenes (--train-seeds; 6 s, 960x600 at 4 fps, 18 objects, as the shipped
             detectors' data) -> `evfuse label --model deploy/models/rgb.onnx --calibration
             OUT/calibration.yaml --scenario day`: OUT/datasets/day_<seed>/.
  quality    Quality scenes (--quality-seeds of day, night-lit and night-dark, never used
             elsewhere), labelled with the calibration and with the ground-truth transform; L-RGB
             against the simulator's labels_rgb.json and L-EB against labels_eb.json (event pixels,
             moving objects) with `evfuse eval --by scenario` (AP50 VOC), on the frames the
             quality filter kept: OUT/quality.md.
  test       Held-out scenes (--test-seeds of the three scenarios): event-view 5 ms frames
             (`evfuse frames`, no alignment) -> `evfuse detect --model EB.onnx`, against
             labels_eb.json; RGB frames -> the rgb model against labels_rgb.json: the paper's
             "train during the day, detect at night": OUT/test.md.

Usage: /usr/bin/python3 tools/eval_labels.py --evfuse build/tools/evfuse --out eval-labels
         --stage calibrate data quality [--train-seeds 2001-2040] [--jobs 2]
       /usr/bin/python3 tools/eval_labels.py ... --stage test --eb-model eb_pl.onnx
"""

import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ("day", "night-lit", "night-dark")
SCENE_ARGS = ["--seconds", 6, "--rgb-size", "960x600", "--rgb-fps", 4, "--objects", 18]


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"eval_labels: {' '.join(map(str, cmd))} failed ({r.returncode}): "
                 f"{r.stderr.strip()[-2000:]}")
    return r.stdout


def seeds_of(spec):
    out = []
    for part in spec:
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def simulate(evfuse, folder, scene, seed, args=SCENE_ARGS):
    if os.path.exists(os.path.join(folder, ".complete")):
        return folder
    tmp = folder + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    run([evfuse, "simulate", "--out", tmp, "--scene", scene, "--seed", seed, *args, "--quiet"])
    shutil.rmtree(folder, ignore_errors=True)
    os.rename(tmp, folder)
    open(os.path.join(folder, ".complete"), "w").close()
    return folder


def label(evfuse, scene_dir, out, scenario, calibration, model):
    if os.path.isdir(out):
        return out
    run([evfuse, "label", "--rgb", f"{scene_dir}/rgb", "--rgb-timestamps",
         f"{scene_dir}/rgb_timestamps.csv", "--events", f"{scene_dir}/events.raw",
         "--calibration", calibration, "--model", model, "--scenario", scenario, "--out", out,
         "--quiet"])
    return out


def stage_calibrate(a, evfuse):
    out = os.path.join(a.out, "calibration.yaml")
    if os.path.exists(out):
        return
    scene = simulate(evfuse, os.path.join(a.out, "scenes", f"calib_{a.calib_seed}"), "day",
                     a.calib_seed, ["--seconds", 4.5, "--rgb-size", "960x600", "--rgb-fps", 25])
    report = run([evfuse, "calibrate", "--rgb", f"{scene}/rgb", "--rgb-timestamps",
                  f"{scene}/rgb_timestamps.csv", "--events", f"{scene}/events.raw", "--out",
                  out + ".tmp", "--json", "--quiet"])
    score = run([evfuse, "calibrate", "--out", out + ".tmp", "--eval",
                 f"{scene}/calibration_gt.yaml", "--json"])
    with open(os.path.join(a.out, "calibration_eval.json"), "w") as f:
        f.write(json.dumps({"calibrate": json.loads(report), "eval": json.loads(score)}, indent=1))
    os.rename(out + ".tmp", out)
    print(f"eval_labels: calibration {score.strip()}", file=sys.stderr)


def stage_data(a, evfuse):
    cal = os.path.join(a.out, "calibration.yaml")
    model = os.path.join(ROOT, "deploy/models/rgb.onnx")

    def one(seed):
        out = os.path.join(a.out, "datasets", f"day_{seed}")
        if os.path.isdir(out):
            return out
        scene = simulate(evfuse, os.path.join(a.out, "scenes", f"train_day_{seed}"), "day", seed)
        label(evfuse, scene, out, "day", cal, model)
        shutil.rmtree(scene)
        return out

    os.makedirs(os.path.join(a.out, "datasets"), exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        done = list(pool.map(one, seeds_of(a.train_seeds)))
    totals = {}
    for d in done:
        with open(os.path.join(d, "manifest.json")) as f:
            m = json.load(f)
        for k in ("total", "kept", "excluded"):
            totals[k] = totals.get(k, 0) + m["frames"][k]
        for split, s in m["splits"].items():
            totals[split] = totals.get(split, 0) + s["frames"]
    print(f"eval_labels: {len(done)} datasets in {a.out}/datasets: {totals}", file=sys.stderr)


def subset_gt(gt_path, kept_indices, out):
    """The ground truth of the frames a dataset kept (the quality filter's excluded ones out)."""
    with open(gt_path) as f:
        doc = json.load(f)
    frames = doc["openlabel"]["frames"]
    doc["openlabel"]["frames"] = {k: v for k, v in frames.items() if int(k) in kept_indices}
    with open(out, "w") as f:
        json.dump(doc, f)
    return out


def merge(files, out):
    """One OpenLABEL file of several, frames renumbered file after file (frame keys + offset)."""
    merged, frames, objects, offset = None, {}, {}, 0
    for i, (path, count) in enumerate(files):
        with open(path) as f:
            doc = json.load(f)
        if merged is None:
            merged = doc
        for key, frame in doc["openlabel"]["frames"].items():
            renamed = {f"{i}_{uid}": o for uid, o in frame.get("objects", {}).items()}
            for uid in frame.get("objects", {}):
                if uid in doc["openlabel"].get("objects", {}):
                    objects[f"{i}_{uid}"] = doc["openlabel"]["objects"][uid]
            frames[str(offset + int(key))] = dict(frame, objects=renamed)
        offset += count
    merged["openlabel"]["frames"] = frames
    merged["openlabel"]["objects"] = objects
    with open(out, "w") as f:
        json.dump(merged, f)
    return out


def frame_count(scene):
    with open(os.path.join(scene, "rgb_timestamps.csv")) as f:
        return sum(1 for line in f if line.strip() and not line.startswith("frame"))


def evaluate(evfuse, gt, preds):
    cmd = [evfuse, "eval", "--gt", gt, "--iou", 0.5, "--by", "scenario", "--json"]
    for name, path in preds:
        cmd += ["--pred", f"{name}={path}"]
    r = json.loads(run(cmd))
    return r["methods"] if "methods" in r else {preds[0][0]: r}


def table(reps, names, classes=("CAR", "BUS", "TRUCK", "TRAILER", "BICYCLE", "MOTORCYCLE",
                               "PEDESTRIAN")):
    head = "| labels | scenario | " + " | ".join(classes) + " | mAP | P / R (conf 0.3) |"
    lines = [head, "|---|---|" + "---|" * (len(classes) + 2)]
    for n in names:
        for s in SCENES:
            g = reps[n]["groups"]["scenario"].get(s)
            if not g:
                continue
            cells = []
            for c in classes:
                v = g["classes"].get(c)
                cells.append("—" if not v or v.get("ap") is None else f"{v['ap']:.3f} ({v['gt']})")
            tp = sum(v.get("tp", 0) for v in g["classes"].values())
            fp = sum(v.get("fp", 0) for v in g["classes"].values())
            fn = sum(v.get("fn", 0) for v in g["classes"].values())
            pr = f"{tp / max(tp + fp, 1):.3f} / {tp / max(tp + fn, 1):.3f}"
            m = "—" if g.get("map") is None else f"{g['map']:.3f}"
            lines.append(f"| {n} | {s} | " + " | ".join(cells) + f" | {m} | {pr} |")
    return "\n".join(lines)


def eb_boxes(path):
    """(frame, uid) -> (x0, y0, x1, y1) of an L-EB file."""
    with open(path) as f:
        frames = json.load(f)["openlabel"]["frames"]
    out = {}
    for key, frame in frames.items():
        for uid, o in frame.get("objects", {}).items():
            cx, cy, w, h = o["object_data"]["bbox"][0]["val"]
            out[(key, uid)] = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
    return out


def box_iou(a, b):
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - ix * iy
    return ix * iy / union if union > 0 else 0.0


def calibration_cost(done):
    """The same L-RGB detections mapped with the calibration and with the ground truth: how far
    apart the two L-EB boxes of each object are (event pixels)."""
    ious, shifts = [], []
    for _, out in done:
        cal = eb_boxes(os.path.join(out["calibrated"], "labels_eb.json"))
        gt = eb_boxes(os.path.join(out["gt"], "labels_eb.json"))
        for k in cal.keys() & gt.keys():
            a, b = cal[k], gt[k]
            ious.append(box_iou(a, b))
            shifts.append(max(abs(a[i] - b[i]) for i in range(4)))
    if not ious:
        return "No L-EB box in both label sets."
    ious.sort()
    shifts.sort()
    q = lambda v, p: v[min(len(v) - 1, int(p * len(v)))]
    return (f"L-EB boxes of the same detections, calibrated vs ground-truth transform ({len(ious)} "
            f"boxes): IoU median {q(ious, 0.5):.4f}, min {ious[0]:.4f}; largest side shift median "
            f"{q(shifts, 0.5):.3f} px, p95 {q(shifts, 0.95):.3f} px, max {shifts[-1]:.3f} px.")


def stage_quality(a, evfuse):
    model = os.path.join(ROOT, "deploy/models/rgb.onnx")
    work = [(s, seed) for s in SCENES for seed in seeds_of(a.quality_seeds)]

    def one(w):
        scene, seed = w
        sim = simulate(evfuse, os.path.join(a.out, "scenes", f"quality_{scene}_{seed}"), scene, seed)
        out = {}
        for tag, cal in (("calibrated", os.path.join(a.out, "calibration.yaml")),
                         ("gt", f"{sim}/calibration_gt.yaml")):
            out[tag] = label(evfuse, sim, os.path.join(a.out, "quality", f"{scene}_{seed}_{tag}"),
                             scene, cal, model)
        return sim, out

    os.makedirs(os.path.join(a.out, "quality"), exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        done = list(pool.map(one, work))
    merged = os.path.join(a.out, "quality", "merged")
    os.makedirs(merged, exist_ok=True)
    text, excluded = [], []
    for tag in ("calibrated", "gt"):
        preds, gts = {}, {}
        for kind in ("rgb", "eb"):
            gt_files, pred_files = [], []
            for sim, out in done:
                ds = out[tag]
                with open(os.path.join(ds, f"labels_{kind}.json")) as f:
                    kept = {int(k) for k in json.load(f)["openlabel"]["frames"]}
                n = frame_count(sim)
                sub = subset_gt(f"{sim}/labels_{kind}.json", kept,
                                os.path.join(merged, f"gt_{kind}_{tag}_{os.path.basename(ds)}.json"))
                gt_files.append((sub, n))
                pred_files.append((os.path.join(ds, f"labels_{kind}.json"), n))
            gts[kind] = merge(gt_files, os.path.join(merged, f"gt_{kind}_{tag}.json"))
            preds[kind] = merge(pred_files, os.path.join(merged, f"pl_{kind}_{tag}.json"))
        name_rgb, name_eb = f"L-RGB ({tag})", f"L-EB ({tag})"
        reps = evaluate(evfuse, gts["rgb"], [(name_rgb, preds["rgb"])])
        reps.update(evaluate(evfuse, gts["eb"], [(name_eb, preds["eb"])]))
        text.append(table(reps, [name_rgb, name_eb]))
    text.append(calibration_cost(done))
    for sim, out in done:
        with open(os.path.join(out["calibrated"], "manifest.json")) as f:
            m = json.load(f)
        excluded.append(f"{os.path.basename(out['calibrated'])}: {m['frames']['kept']} of "
                        f"{m['frames']['total']} kept; " +
                        "; ".join(f"{e['frame']}: {e['reason']}" for e in m["excluded"]))
    report = "\n\n".join(text) + "\n\nExcluded frames (calibrated):\n\n" + "\n".join(
        f"- {e}" for e in excluded) + "\n"
    with open(os.path.join(a.out, "quality.md"), "w") as f:
        f.write(report)
    print(report)


def stage_test(a, evfuse):
    if not a.eb_model:
        sys.exit("eval_labels: --stage test needs --eb-model")
    work = [(s, seed) for s in SCENES for seed in seeds_of(a.test_seeds)]

    def one(w):
        scene, seed = w
        sim = simulate(evfuse, os.path.join(a.out, "scenes", f"test_{scene}_{seed}"), scene, seed)
        if not os.path.isdir(f"{sim}/event_view"):
            run([evfuse, "frames", "--events", f"{sim}/events.raw", "--rgb-timestamps",
                 f"{sim}/rgb_timestamps.csv", "--out", f"{sim}/event_view.tmp", "--quiet"])
            os.rename(f"{sim}/event_view.tmp", f"{sim}/event_view")
        tag = os.path.splitext(os.path.basename(a.eb_model))[0]
        for name, images, model in ((tag, "event_view", a.eb_model),
                                    ("rgb", "rgb", os.path.join(ROOT, "deploy/models/rgb.onnx"))):
            run([evfuse, "detect", "--model", model, "--images", f"{sim}/{images}", "--timestamps",
                 f"{sim}/rgb_timestamps.csv", "--conf", 0.05, "--out", f"{sim}/det_{name}.json",
                 "--quiet"])
        return sim, tag

    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        done = list(pool.map(one, work))
    tag = done[0][1]
    merged = os.path.join(a.out, "test_merged")
    os.makedirs(merged, exist_ok=True)
    m = lambda name: merge([(f"{s}/{name}", frame_count(s)) for s, _ in done],
                           os.path.join(merged, name))
    reps = evaluate(evfuse, m("labels_eb.json"), [(f"{tag} on event frames", m(f"det_{tag}.json"))])
    reps.update(evaluate(evfuse, m("labels_rgb.json"), [("rgb on RGB", m("det_rgb.json"))]))
    report = table(reps, [f"{tag} on event frames", "rgb on RGB"]) + "\n"
    with open(os.path.join(a.out, f"test_{tag}.md"), "w") as f:
        f.write(report)
    with open(os.path.join(a.out, f"test_{tag}.json"), "w") as f:
        json.dump(reps, f, indent=1)
    print(report)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evfuse", required=True)
    ap.add_argument("--out", default="eval-labels")
    ap.add_argument("--stage", nargs="+", required=True,
                    choices=["calibrate", "data", "quality", "test"])
    ap.add_argument("--calib-seed", default="2000")
    ap.add_argument("--train-seeds", nargs="+", default=["2001-2040"])
    ap.add_argument("--quality-seeds", nargs="+", default=["2101-2103"])
    ap.add_argument("--test-seeds", nargs="+", default=["1001-1003"])
    ap.add_argument("--eb-model", help="test: the event-view model to score")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    evfuse = os.path.abspath(a.evfuse)
    os.makedirs(os.path.join(a.out, "scenes"), exist_ok=True)
    for stage in ("calibrate", "data", "quality", "test"):
        if stage in a.stage:
            globals()[f"stage_{stage}"](a, evfuse)


if __name__ == "__main__":
    main()
