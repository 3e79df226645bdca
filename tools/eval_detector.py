#!/usr/bin/python3
"""AP50 per class and scene of detector models on held-out `evfuse simulate` scenes.

For every test folder (an `evfuse simulate --out` folder with rgb/ and eb/ from `evfuse frames`,
as tools/make_detector_data.sh writes them) this gathers three image sets with their ground truth:
- rgb: the RGB frames, ground truth = every object of labels_rgb.json;
- eb: the aligned 5 ms event frames, ground truth = the moving objects (L-EB in RGB pixels);
- ef: Early Fusion blends (1 - alpha) * eb + alpha * rgb (alpha 0.5, the paper's), ground truth =
  every object;
then runs `evfuse detect` with each requested model and `evfuse eval --by scenario --json` and
prints a Markdown table (AP50 per class and scene) and writes the reports as JSON.

Usage: /usr/bin/python3 tools/eval_detector.py --evfuse build/tools/evfuse --tests DATA/test/*
         --run rgb=deploy/models/rgb.onnx --run eb=deploy/models/eb.onnx
         --run ef=deploy/models/rgb.onnx [--out DIR] [--threads 2]
"""

import argparse
import json
import os
import subprocess
import sys

import cv2

ALPHA = 0.5


def moving(obj):
    bbox = obj["object_data"]["bbox"][0]
    return any(b["name"] == "moving" and b["val"]
               for b in bbox.get("attributes", {}).get("boolean", []))


def gather(kind, tests, out_dir):
    """Writes out_dir/<kind>/images/*.png and out_dir/<kind>/gt.json; returns the folder."""
    folder = os.path.join(out_dir, kind)
    images = os.path.join(folder, "images")
    os.makedirs(images, exist_ok=True)
    gt = None
    frames = {}
    objects = {}
    for test in sorted(tests):
        with open(os.path.join(test, "labels_rgb.json")) as f:
            doc = json.load(f)
        if gt is None:
            gt = doc
        tag = os.path.basename(os.path.normpath(test))
        for frame in sorted(doc["openlabel"]["frames"].values(),
                            key=lambda fr: fr["frame_properties"]["image_file_name"]):
            name = frame["frame_properties"]["image_file_name"]
            target = f"{tag}_{name}"
            write_image(kind, test, name, os.path.join(images, target))
            kept = {}
            for uid, obj in frame.get("objects", {}).items():
                if kind == "eb" and not moving(obj):
                    continue
                kept[f"{tag}_{uid}"] = obj
                objects[f"{tag}_{uid}"] = doc["openlabel"]["objects"][uid]
            frame = dict(frame, objects=kept)
            frame["frame_properties"] = dict(frame["frame_properties"], image_file_name=target)
            frames[target] = frame
    ordered = {str(i): frames[k] for i, k in enumerate(sorted(frames))}
    gt["openlabel"]["frames"] = ordered
    gt["openlabel"]["objects"] = objects
    gt["openlabel"]["metadata"]["comment"] = f"evfuse eval_detector ground truth ({kind})"
    with open(os.path.join(folder, "gt.json"), "w") as f:
        json.dump(gt, f)
    return folder


def write_image(kind, test, name, target):
    if os.path.exists(target):
        return
    rgb_path = os.path.join(test, "rgb", name)
    eb_path = os.path.join(test, "eb", os.path.splitext(name)[0] + ".png")
    if kind == "rgb":
        os.symlink(os.path.abspath(rgb_path), target)
    elif kind == "eb":
        os.symlink(os.path.abspath(eb_path), target)
    else:
        rgb = cv2.imread(rgb_path, cv2.IMREAD_COLOR)
        eb = cv2.imread(eb_path, cv2.IMREAD_COLOR)
        if rgb is None or eb is None:
            sys.exit(f"eval_detector: cannot read {rgb_path} or {eb_path}")
        cv2.imwrite(target, cv2.addWeighted(eb, 1 - ALPHA, rgb, ALPHA, 0))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"eval_detector: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    return r.stdout


def table(name, report):
    groups = report.get("groups", {}).get("scenario", {})
    classes = sorted({c for g in groups.values() for c, v in g["classes"].items()
                      if v.get("gt", 0) > 0})
    lines = [f"| {name} | " + " | ".join(classes) + " | mAP |",
             "|---|" + "---|" * (len(classes) + 1)]
    for scene in ("day", "night-lit", "night-dark"):
        if scene not in groups:
            continue
        g = groups[scene]
        cells = []
        for c in classes:
            v = g["classes"].get(c)
            cells.append("—" if not v or v.get("gt", 0) == 0 or v["ap"] is None
                         else f"{v['ap']:.3f} ({v['gt']})")
        m = g.get("map")
        cells.append("—" if m is None else f"{m:.3f}")
        lines.append(f"| {scene} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evfuse", required=True)
    ap.add_argument("--tests", nargs="+", required=True)
    ap.add_argument("--run", action="append", required=True,
                    help="KIND=MODEL (kind rgb | eb | ef; MODEL an .onnx file or 'cluster')")
    ap.add_argument("--out", default="eval-detector")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--conf", type=float, default=0.05,
                    help="detector score threshold while measuring AP (the PR curve below the "
                         "deployed 0.3 is part of AP)")
    a = ap.parse_args()
    reports = {}
    for spec in a.run:
        kind, model = spec.split("=", 1)
        if kind not in ("rgb", "eb", "ef"):
            sys.exit(f"eval_detector: --run {spec}: kind must be rgb, eb or ef")
        folder = gather(kind, a.tests, a.out)
        tag = f"{kind}_{os.path.splitext(os.path.basename(model))[0]}"
        pred = os.path.join(a.out, f"pred_{tag}.json")
        cmd = [a.evfuse, "detect", "--images", os.path.join(folder, "images"), "--out", pred,
               "--threads", str(a.threads), "--conf", str(a.conf), "--quiet"]
        cmd += ["--backend", "cluster"] if model == "cluster" else ["--model", model]
        run(cmd)
        report = json.loads(run([a.evfuse, "eval", "--gt", os.path.join(folder, "gt.json"),
                                 "--pred", pred, "--iou", "0.5", "--by", "scenario", "--json"]))
        reports[tag] = report
        print(f"\n{tag}: AP50 per class (GT boxes)\n")
        print(table(tag, report))
    with open(os.path.join(a.out, "reports.json"), "w") as f:
        json.dump(reports, f, indent=1)


if __name__ == "__main__":
    main()
