#!/usr/bin/python3
"""Cross-checks `evfuse eval` against reference_eval.py on random OpenLABEL cases.

  cross_check.py --evfuse PATH_TO_evfuse [--cases 100] [--seed 1] [--work DIR] [--only N]

Each case writes a random ground-truth / prediction pair (up to 50 frames, up to 7 classes;
overlapping GT, duplicate and jittered detections, exact score ties, scores equal to the
confidence threshold, empty frames, frames in only one file, shuffled frame order, classes only in
the predictions), runs `evfuse eval --gt GT --pred PRED --metric M --iou 0.5 --conf C --json` for M
in voc and coco and compares its JSON with reference_eval.evaluate(): every ap / ap50 / ap75 /
precision / recall / map* to 1e-6 absolute, counts and lists exactly. Case N is generated from
(seed, N) alone, so `--only N` reproduces it. Exit 0 with one summary line when all agree, 1 on
the first disagreement (the case's files are kept and named).
"""

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_eval  # noqa: E402

CLASS_POOL = ["CAR", "TRUCK", "BUS", "VAN", "PEDESTRIAN", "BICYCLE", "MOTORCYCLE", "TRAILER",
              "EMERGENCY_VEHICLE", "OTHER"]
TIE_SCORES = [0.0, 0.3, 0.5, 0.55, 0.9, 1.0]  # includes the --conf values themselves
CONFS = [0.0, 0.3, 0.55]
IOU = 0.5
TOLERANCE = 1e-6
FLOAT_KEYS = {"ap", "ap50", "ap75", "precision", "recall", "map", "map50", "map75"}
INT_KEYS = {"gt", "det", "tp", "fp", "fn", "pred_frames_without_gt"}


# ----------------------------------------------------------------------------------------------
# Random cases


class CaseGenerator:
    """One random case; `grid` cases use half-pixel coordinates so every IoU is exact."""

    def __init__(self, rng):
        self.rng = rng
        self.grid = rng.random() < 0.6
        self.p_detect = rng.uniform(0.4, 0.97)
        self.p_duplicate = rng.choice([0.0, 0.1, 0.3])
        self.fp_rate = rng.choice([0.0, 0.5, 1.5])
        self.jitter = rng.choice([0.05, 0.15, 0.3])  # relative to the box size

    def coord(self, lo, hi):
        if self.grid:
            return self.rng.randint(int(2 * lo), int(2 * hi)) / 2
        return self.rng.uniform(lo, hi)

    def size(self):
        if self.rng.random() < 0.03:
            return 0.0
        return float(self.rng.randint(1, 120)) if self.grid else self.rng.uniform(0.5, 120)

    def box(self):
        return [self.coord(0, 640), self.coord(0, 480), self.size(), self.size()]

    def jittered(self, box):
        if self.rng.random() < 0.2:
            return list(box)
        xc, yc, w, h = box
        j = self.jitter
        dx, dy = self.rng.uniform(-j, j) * max(w, 4), self.rng.uniform(-j, j) * max(h, 4)
        sw, sh = self.rng.uniform(1 - 2 * j, 1 + 2 * j), self.rng.uniform(1 - 2 * j, 1 + 2 * j)
        out = [xc + dx, yc + dy, max(w * sw, 0.0), max(h * sh, 0.0)]
        if self.grid:
            out = [round(2 * v) / 2 for v in out[:2]] + [float(round(v)) for v in out[2:]]
        return out

    def score(self):
        u = self.rng.random()
        if u < 0.3:
            return self.rng.choice(TIE_SCORES)
        if u < 0.65:
            return round(self.rng.random(), 2)
        return self.rng.random()

    def count(self, mean, cap):
        n = 0
        while n < cap and self.rng.random() < mean / (mean + 1):
            n += 1
        return n

    def generate(self):
        """Returns (gt_frames, pred_frames) in the form reference_eval.openlabel_doc() takes."""
        rng = self.rng
        classes = rng.sample(CLASS_POOL, rng.randint(1, 7))
        n_pred_only = min(rng.choice([0, 0, 1, 2]), len(classes) - 1)
        gt_classes = classes[n_pred_only:]  # the first n_pred_only classes only get detections
        n_frames = 0 if rng.random() < 0.03 else rng.randint(1, 50)
        keys = rng.sample(range(0, 200), n_frames)
        p_gt_only, p_pred_only = rng.choice([0.0, 0.1, 0.25]), rng.choice([0.0, 0.1, 0.25])
        p_empty = rng.choice([0.0, 0.1, 0.3])
        gt_frames, pred_frames = [], []
        for key in sorted(keys):
            u = rng.random()
            in_gt, in_pred = u >= p_pred_only, u < p_pred_only or u >= p_pred_only + p_gt_only
            gts, planned = ([], []) if rng.random() < p_empty else self.gt_objects(gt_classes)
            if in_gt:
                gt_frames.append((str(key), self.with_uids("g", gts)))
            if in_pred:
                pred_frames.append((str(key), self.detections(gts, planned, classes)))
        for frames in (gt_frames, pred_frames):
            if rng.random() < 0.3:
                rng.shuffle(frames)  # file order != numeric order
        return gt_frames, pred_frames

    def gt_objects(self, classes):
        """Returns GT objects [(class, box, detect?)] and planned detections [(class, box,
        score)] for one frame."""
        rng, objects, planned = self.rng, [], []
        for _ in range(1 + self.count(2.5, 9)):
            cls, b = rng.choice(classes), self.box()
            u = rng.random()
            if u < 0.08:
                objects += [(cls, b, True), (cls, list(b), True)]  # identical GT boxes
            elif u < 0.25:
                objects += [(cls, b, True), (cls, self.jittered(b), True)]  # overlapping GT
            elif self.grid and u < 0.35:
                # Two GT boxes 2d apart along x or y; detection `mid` halfway has equal IoUs
                # with both and must take the first in file order; `side` (lower score) overlaps
                # only `b` enough: (s - d) / (s + d) >= .5 > (s - 3d) / (s + 3d), d ~ size / 6.
                axis, size = rng.randint(0, 1), float(rng.randint(6, 120))
                b[2 + axis], b[3 - axis] = size, max(b[3 - axis], 1.0)
                d = round(size / 3) / 2  # half pixels, so every IoU stays exact
                other, mid, side = list(b), list(b), list(b)
                other[axis] += 2 * d
                mid[axis] += d
                side[axis] -= d
                objects += [(cls, b, False), (cls, other, False)]
                s1, s2 = sorted((self.score(), self.score()))
                planned += [(cls, mid, s2), (cls, side, s1)]
            elif self.grid and u < 0.45:
                # IoU exactly k / 20, i.e. exactly a COCO threshold (0.50 ... 0.95, or 1).
                b[2], b[3] = 20.0 * rng.randint(1, 6), float(rng.randint(1, 120))
                det = list(b)
                det[2] = b[2] * rng.randint(10, 20) / 20
                objects.append((cls, b, False))
                planned.append((cls, det, self.score()))
            else:
                objects.append((cls, b, True))
        return objects, planned

    def detections(self, gts, planned, classes):
        objects = [(cls, b, score) for cls, b, score in planned]
        for cls, b, detect in gts:
            if detect and self.rng.random() < self.p_detect:
                if self.rng.random() < 0.05:
                    cls = self.rng.choice(classes)  # wrong class
                objects.append((cls, self.jittered(b), self.score()))
                while self.rng.random() < self.p_duplicate:
                    objects.append((cls, self.jittered(b), self.score()))  # duplicate detection
        for _ in range(self.count(self.fp_rate, 6)):
            objects.append((self.rng.choice(classes), self.box(), self.score()))
        return self.with_uids("p", objects)

    def with_uids(self, prefix, objects):
        """Shuffles the objects (file order) and gives each a uid reused across frames."""
        objects = list(objects)
        self.rng.shuffle(objects)
        slots, out = {}, []
        for cls, b, score in objects:
            slot = slots[cls] = slots.get(cls, -1) + 1
            uid = "%s-%d-%03d" % (prefix, CLASS_POOL.index(cls), slot)
            out.append((uid, cls, b, score if prefix == "p" else 1.0))
        return out


def write_doc(path, frames, with_scores):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(reference_eval.openlabel_doc(frames, with_scores), f, indent=1)


# ----------------------------------------------------------------------------------------------
# Comparison


def compare(ref, got, path, out):
    """Appends (key path, reference value, evfuse value) for every disagreement to `out`."""
    key = path.rsplit(".", 1)[-1]
    if isinstance(ref, dict):
        if not isinstance(got, dict):
            out.append((path, ref, got))
            return
        for k in ref:
            sub = "%s.%s" % (path, k) if path else k
            if k not in got:
                out.append((sub, ref[k], "<missing>"))
            else:
                compare(ref[k], got[k], sub, out)
        if path:  # extra top-level keys are tolerated, extra classes or class keys are not
            for k in got:
                if k not in ref:
                    out.append(("%s.%s" % (path, k), "<absent>", got[k]))
    elif key in FLOAT_KEYS or key in ("iou", "conf"):
        ok = (ref is None and got is None) or (
            ref is not None and isinstance(got, (int, float)) and not isinstance(got, bool)
            and abs(ref - got) <= (TOLERANCE if key in FLOAT_KEYS else 1e-12))
        if not ok:
            out.append((path, ref, got))
    elif key in INT_KEYS:
        if not (type(got) is int and got == ref):
            out.append((path, ref, got))
    elif ref != got:
        out.append((path, ref, got))


# ----------------------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--evfuse", required=True, help="path of the evfuse binary")
    parser.add_argument("--cases", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--work", help="folder for the case files (kept); default: a temporary one")
    parser.add_argument("--only", type=int, help="run only this case number")
    args = parser.parse_args()

    work = args.work or tempfile.mkdtemp(prefix="evfuse_cross_check_")
    os.makedirs(work, exist_ok=True)
    started = time.monotonic()
    stats = dict(frames=0, gt=0, det=0, runs=0)
    for case in ([args.only] if args.only is not None else range(args.cases)):
        rng = random.Random("evfuse-eval-%d-%d" % (args.seed, case))
        gt_frames, pred_frames = CaseGenerator(rng).generate()
        gt_path = os.path.join(work, "case%03d_gt.json" % case)
        pred_path = os.path.join(work, "case%03d_pred.json" % case)
        write_doc(gt_path, gt_frames, with_scores=False)
        write_doc(pred_path, pred_frames, with_scores=True)
        stats["frames"] += len({k for k, _ in gt_frames} | {k for k, _ in pred_frames})
        stats["gt"] += sum(len(o) for _, o in gt_frames)
        stats["det"] += sum(len(o) for _, o in pred_frames)
        for metric in ("voc", "coco"):
            conf = rng.choice(CONFS)
            cmd = [args.evfuse, "eval", "--gt", gt_path, "--pred", pred_path, "--metric", metric,
                   "--iou", repr(IOU), "--conf", repr(conf), "--json"]
            where = "case %d (%s, conf %r): files kept: %s %s\n  command: %s" % (
                case, metric, conf, gt_path, pred_path, " ".join(cmd))
            try:
                proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
            except (OSError, subprocess.TimeoutExpired) as e:
                print("FAIL %s\n  could not run evfuse: %s" % (where, e))
                return 1
            if proc.returncode != 0:
                print("FAIL %s\n  evfuse exited %d; stderr:\n%s" % (where, proc.returncode,
                                                                 proc.stderr))
                return 1
            try:
                got = json.loads(proc.stdout)
            except ValueError as e:
                print("FAIL %s\n  stdout is not JSON (%s):\n%s" % (where, e, proc.stdout[:2000]))
                return 1
            ref = reference_eval.evaluate(gt_path, pred_path, metric, IOU, conf)
            diffs = []
            compare(ref, got, "", diffs)
            if diffs:
                print("FAIL %s" % where)
                for p, r, g in diffs[:30]:
                    print("  %s: reference %s, evfuse %s" % (p, json.dumps(r), json.dumps(g)))
                if len(diffs) > 30:
                    print("  ... %d more" % (len(diffs) - 30))
                return 1
            stats["runs"] += 1
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    print("cross_check OK: %d evfuse eval runs agree with reference_eval.py (seed %d; %d frames, "
          "%d GT boxes, %d detections) in %.1f s" % (stats["runs"], args.seed, stats["frames"],
                                                     stats["gt"], stats["det"],
                                                     time.monotonic() - started))
    return 0


if __name__ == "__main__":
    sys.exit(main())
