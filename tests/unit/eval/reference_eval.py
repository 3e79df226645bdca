#!/usr/bin/python3
"""Independent reference implementation of `evfuse eval` (detection AP / counts) in numpy.

Used by cross_check.py to check the C++ evaluator on random cases. Only the standard library and
numpy. The rules implemented here are the contract of `evfuse eval`:

* Boxes are OpenLABEL `full_bbox` values [x_center, y_center, w, h] in continuous pixels; corners
  are xc -/+ w/2 and yc -/+ h/2. IoU = intersection / union (no +1 convention); union 0 -> IoU 0.
* The class of an object is `object_data.type`; a prediction's score is the first `num` attribute
  of its bbox named `score` or `confidence` (1.0 when absent; ground truth always scores 1.0).
* Frames are matched by their key. Frames only in the prediction file are skipped entirely and
  counted in `pred_frames_without_gt`; frames only in the GT file contribute their GT boxes.
* Per frame and class, detections in order of descending score (ties: file order) each take the
  still-unmatched GT box with the highest IoU >= threshold (ties: first GT in file order).
* AP of a class ranks all its detections by descending score (ties: prediction file frame order,
  then object order). `voc`: all-point interpolated AP at --iou. `coco`: mean over IoU thresholds
  0.50:0.05:0.95 of the 101-point interpolated AP. AP ignores --conf; it is null for a class
  without GT, and such classes are left out of `map`.
* Counts (gt, det, tp, fp, fn, precision, recall) use detections with score >= --conf, matched at
  --iou.

Usage:
  reference_eval.py --gt GT.json --pred PRED.json --metric voc|coco [--iou 0.5] [--conf 0.0]
  reference_eval.py --self-test
"""

import argparse
import json
import os
import sys
import tempfile
from collections import Counter

import numpy as np

COCO_THRESHOLDS = [round(0.5 + 0.05 * k, 2) for k in range(10)]
# k / 100 (a correctly rounded division), so `recall >= r` is exact for recall = tp / n_gt.
RECALL_POINTS = np.arange(101) / 100.0


# ----------------------------------------------------------------------------------------------
# Reading and writing OpenLABEL


def _score(bbox):
    for attr in bbox.get("attributes", {}).get("num", []):
        if attr.get("name") in ("score", "confidence"):
            return float(attr["val"])
    return 1.0


def load_openlabel(path, with_scores):
    """Returns [(frame_key, [(class, [xc, yc, w, h], score), ...]), ...] in file order."""
    with open(path, encoding="utf-8") as f:
        root = json.load(f)
    frames = []
    for key, frame in root["openlabel"].get("frames", {}).items():
        objects = []
        for obj in (frame.get("objects") or {}).values():
            data = obj["object_data"]
            bbox = next(b for b in data["bbox"] if b.get("name") == "full_bbox")
            score = _score(bbox) if with_scores else 1.0
            objects.append((data["type"], [float(v) for v in bbox["val"]], score))
        frames.append((key, objects))
    return frames


def openlabel_doc(frames, with_scores):
    """Builds an OpenLABEL document from [(key, [(uid, class, [xc, yc, w, h], score), ...])]."""
    declared, out_frames = {}, {}
    for key, objects in frames:
        frame_objects = {}
        for uid, cls, box, score in objects:
            if uid not in declared:
                declared[uid] = {"name": "%s_%03d" % (cls, len(declared)), "type": cls}
            bbox = {"name": "full_bbox", "val": [float(v) for v in box]}
            if with_scores:
                bbox["attributes"] = {"num": [{"name": "score", "val": float(score)}]}
            frame_objects[uid] = {"object_data": {"name": declared[uid]["name"], "type": cls,
                                                  "bbox": [bbox]}}
        t_us = int(key) * 50000
        out_frames[str(key)] = {"frame_properties": {"timestamp": t_us * 1e-6, "t_us": t_us,
                                                     "image_file_name": ""},
                                "objects": frame_objects}
    return {"openlabel": {"metadata": {"schema_version": "1.0.0"}, "objects": declared,
                          "frames": out_frames}}


# ----------------------------------------------------------------------------------------------
# Matching and AP


def iou_matrix(dets, gts):
    """IoU of every detection (rows) with every GT box (columns); boxes are (n, 4) xc, yc, w, h."""
    dets = np.asarray(dets, float).reshape(-1, 4)
    gts = np.asarray(gts, float).reshape(-1, 4)
    d0, d1 = dets[:, :2] - dets[:, 2:] / 2, dets[:, :2] + dets[:, 2:] / 2
    g0, g1 = gts[:, :2] - gts[:, 2:] / 2, gts[:, :2] + gts[:, 2:] / 2
    overlap = np.minimum(d1[:, None], g1[None]) - np.maximum(d0[:, None], g0[None])
    overlap = np.maximum(overlap, 0.0)
    inter = overlap[..., 0] * overlap[..., 1]
    area_d = (d1 - d0)[:, 0] * (d1 - d0)[:, 1]
    area_g = (g1 - g0)[:, 0] * (g1 - g0)[:, 1]
    union = area_d[:, None] + area_g[None] - inter
    return np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)


def match_frame(scores, ious, threshold):
    """Greedy matching of one frame and class; returns a TP flag per detection (input order)."""
    tp = np.zeros(len(scores), bool)
    taken = np.zeros(ious.shape[1], bool)
    for d in np.argsort(-np.asarray(scores), kind="stable"):
        if taken.all():
            break
        candidates = np.where(taken, -1.0, ious[d])
        g = int(np.argmax(candidates))  # first GT among equal IoUs
        if candidates[g] >= threshold:
            taken[g] = tp[d] = True
    return tp


def pr_curve(scores, tp, n_gt):
    order = np.argsort(-np.asarray(scores), kind="stable")  # ties keep (frame, object) order
    tp = np.asarray(tp, bool)[order]
    tp_cum, fp_cum = np.cumsum(tp), np.cumsum(~tp)
    return tp_cum / n_gt, tp_cum / (tp_cum + fp_cum)


def voc_ap(recall, precision):
    mrec = np.concatenate([[0.0], recall, [1.0]])
    mpre = np.concatenate([[0.0], precision, [0.0]])
    mpre = np.maximum.accumulate(mpre[::-1])[::-1]
    i = np.nonzero(mrec[1:] != mrec[:-1])[0] + 1
    return float(np.sum((mrec[i] - mrec[i - 1]) * mpre[i]))


def coco_ap(recall, precision):
    if len(recall) == 0:
        return 0.0
    envelope = np.maximum.accumulate(precision[::-1])[::-1]
    first = np.searchsorted(recall, RECALL_POINTS, side="left")  # first index with recall >= r
    values = np.where(first < len(recall), envelope[np.minimum(first, len(recall) - 1)], 0.0)
    return float(np.mean(values))


def _mean_or_none(values):
    return float(np.mean(values)) if values else None


def evaluate(gt_path, pred_path, metric, iou=0.5, conf=0.0):
    """Evaluates a prediction file against a GT file; returns the `evfuse eval --json` dict."""
    if metric not in ("voc", "coco"):
        raise ValueError("metric must be voc or coco, got %r" % (metric,))
    gt_frames = dict(load_openlabel(gt_path, with_scores=False))
    pred_frames = load_openlabel(pred_path, with_scores=True)
    n_gt = Counter(cls for objects in gt_frames.values() for cls, _, _ in objects)
    thresholds = [iou] if metric == "voc" else sorted(set(COCO_THRESHOLDS + [iou]))

    # Per class: scores and, per threshold, TP flags, in (prediction frame, object) order.
    scores, flags = {}, {}
    pred_frames_without_gt = 0
    for key, dets in pred_frames:
        if key not in gt_frames:
            pred_frames_without_gt += 1
            continue
        gts = gt_frames[key]
        for cls in dict.fromkeys(c for c, _, _ in dets):
            s = [score for c, _, score in dets if c == cls]
            ious = iou_matrix([b for c, b, _ in dets if c == cls],
                              [b for c, b, _ in gts if c == cls])
            scores.setdefault(cls, []).extend(s)
            per_t = flags.setdefault(cls, {t: [] for t in thresholds})
            for t in thresholds:
                per_t[t].extend(match_frame(s, ious, t))

    classes = {}
    for cls in sorted(set(n_gt) | set(scores)):
        s = np.array(scores.get(cls, []), float)
        f = {t: np.array(flags[cls][t], bool) if cls in flags else np.zeros(0, bool)
             for t in thresholds}
        gt = n_gt.get(cls, 0)
        entry = {}
        if gt == 0:
            entry["ap"] = None
            if metric == "coco":
                entry["ap50"] = entry["ap75"] = None
        elif metric == "voc":
            entry["ap"] = voc_ap(*pr_curve(s, f[iou], gt))
        else:
            ap_t = {t: coco_ap(*pr_curve(s, f[t], gt)) for t in COCO_THRESHOLDS}
            entry["ap"] = float(np.mean([ap_t[t] for t in COCO_THRESHOLDS]))
            entry["ap50"], entry["ap75"] = ap_t[0.5], ap_t[0.75]
        kept = s >= conf
        det, tp = int(kept.sum()), int((f[iou] & kept).sum())
        entry.update(precision=tp / det if det else 0.0, recall=tp / gt if gt else None,
                     gt=gt, det=det, tp=tp, fp=det - tp, fn=gt - tp)
        classes[cls] = entry

    with_gt = [e for e in classes.values() if e["gt"] > 0]
    result = {"metric": metric, "iou": iou, "conf": conf, "classes": classes,
              "map": _mean_or_none([e["ap"] for e in with_gt])}
    if metric == "coco":
        result["map50"] = _mean_or_none([e["ap50"] for e in with_gt])
        result["map75"] = _mean_or_none([e["ap75"] for e in with_gt])
    result["classes_without_gt"] = sorted(c for c, e in classes.items() if e["gt"] == 0)
    result["pred_frames_without_gt"] = pred_frames_without_gt
    return result


# ----------------------------------------------------------------------------------------------
# Self-checks (run by hand: reference_eval.py --self-test)


def _run(gt_frames, pred_frames, metric, iou=0.5, conf=0.0):
    with tempfile.TemporaryDirectory() as tmp:
        gt, pred = os.path.join(tmp, "gt.json"), os.path.join(tmp, "pred.json")
        for path, frames, with_scores in ((gt, gt_frames, False), (pred, pred_frames, True)):
            with open(path, "w", encoding="utf-8") as f:
                json.dump(openlabel_doc(frames, with_scores), f)
        return evaluate(gt, pred, metric, iou, conf)


def _close(a, b):
    assert abs(a - b) < 1e-12, (a, b)


def self_test():
    A, B, C = [100, 100, 20, 20], [300, 100, 40, 20], [500, 300, 10, 30]
    # Perfect detector: AP 1 under both metrics, all counts TP.
    gt = [("0", [("g0", "CAR", A, 1), ("g1", "CAR", B, 1)]), ("1", [("g2", "PEDESTRIAN", C, 1)])]
    pred = [("0", [("p0", "CAR", A, 0.9), ("p1", "CAR", B, 0.8)]),
            ("1", [("p2", "PEDESTRIAN", C, 0.7)])]
    for metric in ("voc", "coco"):
        r = _run(gt, pred, metric)
        _close(r["map"], 1.0)
        assert r["classes"]["CAR"]["tp"] == 2 and r["classes"]["CAR"]["fp"] == 0
        assert r["classes_without_gt"] == [] and r["pred_frames_without_gt"] == 0
    _close(_run(gt, pred, "coco")["map75"], 1.0)

    # A duplicate detection is a FP: the lower-scored copy finds its GT taken.
    r = _run([("0", [("g0", "CAR", A, 1)])],
             [("0", [("p0", "CAR", A, 0.8), ("p1", "CAR", A, 0.9)])], "voc")
    car = r["classes"]["CAR"]
    assert (car["tp"], car["fp"], car["fn"], car["det"]) == (1, 1, 0, 2), car
    _close(car["ap"], 1.0)  # the FP ranks below the TP
    _close(car["precision"], 0.5)

    # By hand: 2 GT, detections .9 TP, .8 FP, .7 TP -> recall .5 .5 1, precision 1 .5 2/3.
    # voc: .5 * 1 + .5 * 2/3. coco (IoU 1 at every threshold): recall points 0-.50 -> 1,
    # .51-1 -> 2/3, so (51 + 50 * 2/3) / 101.
    gt = [("0", [("g0", "CAR", A, 1), ("g1", "CAR", B, 1)])]
    pred = [("0", [("p0", "CAR", A, 0.9), ("p1", "CAR", C, 0.8), ("p2", "CAR", B, 0.7)])]
    _close(_run(gt, pred, "voc")["classes"]["CAR"]["ap"], 0.5 + 0.5 * 2 / 3)
    r = _run(gt, pred, "coco", conf=0.75)
    _close(r["classes"]["CAR"]["ap"], (51 + 50 * 2 / 3) / 101)
    car = r["classes"]["CAR"]
    assert (car["det"], car["tp"], car["fp"], car["fn"]) == (2, 1, 1, 1), car
    _close(car["recall"], 0.5)

    # IoU exactly 0.6 (same centre, GT 30 x 20, detection 18 x 20: 360 / 600) matches at the
    # COCO thresholds 0.50, 0.55, 0.60 only -> AP 0.3; at --iou 0.6 it still matches.
    gt = [("0", [("g0", "CAR", [100, 100, 30, 20], 1)])]
    pred = [("0", [("p0", "CAR", [100, 100, 18, 20], 0.5)])]
    r = _run(gt, pred, "coco")
    _close(r["classes"]["CAR"]["ap"], 0.3)
    _close(r["classes"]["CAR"]["ap50"], 1.0)
    _close(r["classes"]["CAR"]["ap75"], 0.0)
    _close(_run(gt, pred, "voc", iou=0.6)["classes"]["CAR"]["ap"], 1.0)
    assert _run(gt, pred, "voc", iou=0.61)["classes"]["CAR"]["tp"] == 0

    # The highest IoU wins: p0 (IoU .86 with g0, .95 with g1) takes g1, so p1 (.6 with g0,
    # .48 with g1) still finds g0. Had p0 taken the first GT, p1 would be a FP.
    box = lambda x: [x, 100, 20, 20]
    gt = [("0", [("g0", "CAR", box(100), 1), ("g1", "CAR", box(102), 1)])]
    pred = [("0", [("p1", "CAR", box(95), 0.8), ("p0", "CAR", box(101.5), 0.9)])]
    assert _run(gt, pred, "voc")["classes"]["CAR"]["tp"] == 2
    # Equal IoUs: the first GT in file order. p0 at 101 is equally close to both; it must take
    # g1 (first in the file), leaving g0 for p1 (.54 with g0, .43 with g1).
    gt = [("0", [("g1", "CAR", box(102), 1), ("g0", "CAR", box(100), 1)])]
    pred = [("0", [("p0", "CAR", box(101), 0.9), ("p1", "CAR", box(94), 0.8)])]
    ious = iou_matrix([box(101)], [box(102), box(100)])
    assert ious[0, 0] == ious[0, 1]
    assert _run(gt, pred, "voc")["classes"]["CAR"]["tp"] == 2
    # Score ties keep file order: of two tied detections on one GT the first in the file is TP.
    ious = iou_matrix([box(100), box(101.5)], [box(101)])
    assert match_frame([0.7, 0.7], ious, 0.5).tolist() == [True, False]
    assert match_frame([0.6, 0.7], ious, 0.5).tolist() == [False, True]
    # Across frames, tied scores rank by prediction-file frame order: FP (frame "5", first in
    # the prediction file) before TP (frame "1") -> precision 0, .5 -> voc AP .5; reversed: 1.
    gt = [("1", [("g0", "CAR", A, 1)]), ("5", [])]
    pred = [("5", [("p0", "CAR", A, 0.5)]), ("1", [("p1", "CAR", A, 0.5)])]
    _close(_run(gt, pred, "voc")["classes"]["CAR"]["ap"], 0.5)
    _close(_run(gt, pred[::-1], "voc")["classes"]["CAR"]["ap"], 1.0)

    # Class without GT: ap null, listed, not in map. Pred-only frame skipped; GT-only frame FN;
    # a detection exactly at --conf is kept.
    gt = [("0", [("g0", "CAR", A, 1)]), ("2", [("g1", "CAR", B, 1)])]
    pred = [("0", [("p0", "CAR", A, 0.3), ("p1", "TRUCK", C, 0.2)]),
            ("1", [("p2", "CAR", B, 0.9), ("p3", "BUS", C, 0.9)])]
    for metric in ("voc", "coco"):
        r = _run(gt, pred, metric, conf=0.3)
        assert sorted(r["classes"]) == ["CAR", "TRUCK"], r["classes"]
        assert r["classes_without_gt"] == ["TRUCK"] and r["pred_frames_without_gt"] == 1
        truck, car = r["classes"]["TRUCK"], r["classes"]["CAR"]
        assert truck["ap"] is None and truck["recall"] is None and truck["det"] == 0
        assert (car["gt"], car["det"], car["tp"], car["fn"]) == (2, 1, 1, 1), car
        _close(r["map"], 0.5 if metric == "voc" else 51 / 101)  # recall .5 at precision 1
    # No GT at all: map null.
    r = _run([], [("0", [("p0", "CAR", A, 0.5)])], "coco")
    assert r["map"] is None and r["map50"] is None and r["pred_frames_without_gt"] == 1
    r = _run([("0", [])], [("0", [("p0", "CAR", A, 0.5)])], "voc")
    assert r["map"] is None and r["classes"]["CAR"]["fp"] == 1
    assert r["classes_without_gt"] == ["CAR"]
    # Zero-area boxes: union 0 -> IoU 0.
    assert iou_matrix([[5, 5, 0, 0]], [[5, 5, 0, 0]])[0, 0] == 0.0
    print("reference_eval self-test OK")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gt")
    parser.add_argument("--pred")
    parser.add_argument("--metric", choices=("voc", "coco"), default="voc")
    parser.add_argument("--iou", type=float, default=0.5)
    parser.add_argument("--conf", type=float, default=0.0)
    parser.add_argument("--json", action="store_true", help="accepted for evfuse compatibility")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args(argv)
    if args.self_test:
        self_test()
        return 0
    if not args.gt or not args.pred:
        parser.error("--gt and --pred are required")
    print(json.dumps(evaluate(args.gt, args.pred, args.metric, args.iou, args.conf), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
