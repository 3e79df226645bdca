#!/usr/bin/python3
"""Trains evfuse's small demo detector on `evfuse simulate` output and exports it to ONNX.

The network is a small anchor-free YOLO-style detector written for evfuse (not a copy of any
published model): a strided convolutional backbone (strides 2..32), a top-down neck back to
stride 8, and one head per stride-8 cell predicting the distances to the box sides (left, top,
right, bottom, in strides, through exp) and one logit per class. Training assigns a ground-truth
box to the cells near its centre (inside the box, within `--centre-radius` cells; the smallest
box wins), with a focal loss on the class logits and a GIoU loss on the boxes of those cells.

The ONNX export decodes inside the graph into the YOLOv8 layout that evfuse's detector reads:
one output `1 x (4 + nc) x N` of (cx, cy, w, h) in network pixels and sigmoid class scores.
Input: `1 x 3 x H x W`, RGB / 255 after YOLOv7's letterbox (grey 114 padding), as evfuse does.

Run with Debian's interpreter (python3-torch, python3-onnx, python3-opencv):
  /usr/bin/python3 tools/train_detector.py --kind rgb --data SIM_DIR... --out deploy/models/rgb.onnx
Each SIM_DIR is an `evfuse simulate --out` folder; `--kind eb` reads SIM_DIR/eb/ (written by
`evfuse frames`) and keeps only the moving objects of labels_rgb.json.

From pseudo-labels instead (`evfuse label --out DATASET`, the paper's way): the YOLO txt layout
of one set of each dataset, its train split:
  /usr/bin/python3 tools/train_detector.py --dataset DATASET... --set eb|rgb|ef1|ef2 --out M.onnx
(`eb`: event frames in the event view with L-EB; `ef1`: blended frames with L-EB; `ef2`: blended
frames with L-RGB; `rgb`: RGB frames with L-RGB). For `eb`, a box with fewer than --min-events
event pixels is an ignore region, as with --kind eb.
"""

import argparse
import json
import math
import os
import sys
import time

import cv2
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

CLASSES = ["PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS", "TRUCK", "TRAILER"]
STRIDE = 8


def letterbox(image, net_w, net_h):
    """YOLOv7's letterbox (auto=False, scaleup=True): returns the padded image, r, left, top."""
    h, w = image.shape[:2]
    r = min(net_w / w, net_h / h)
    new_w, new_h = int(round(w * r)), int(round(h * r))
    dw, dh = (net_w - new_w) / 2, (net_h - new_h) / 2
    if (new_w, new_h) != (w, h):
        image = cv2.resize(image, (new_w, new_h), interpolation=cv2.INTER_LINEAR)
    top, bottom = int(round(dh - 0.1)), int(round(dh + 0.1))
    left, right = int(round(dw - 0.1)), int(round(dw + 0.1))
    image = cv2.copyMakeBorder(image, top, bottom, left, right, cv2.BORDER_CONSTANT,
                               value=(114, 114, 114))
    return image, r, left, top


def read_labels(path, moving_only):
    """frame image file name -> list of (class id, x0, y0, x1, y1) in source pixels."""
    with open(path) as f:
        doc = json.load(f)["openlabel"]
    out = {}
    for frame in doc["frames"].values():
        name = frame["frame_properties"]["image_file_name"]
        boxes = []
        for obj in frame.get("objects", {}).values():
            data = obj["object_data"]
            bbox = data["bbox"][0]
            moving = any(b["name"] == "moving" and b["val"]
                         for b in bbox.get("attributes", {}).get("boolean", []))
            if moving_only and not moving:
                continue
            cx, cy, w, h = bbox["val"]
            boxes.append((CLASSES.index(data["type"]), cx - w / 2, cy - h / 2, cx + w / 2,
                          cy + h / 2))
        out[os.path.basename(name)] = boxes
    return out


def load_dataset(dirs, kind, net_w, net_h, min_px, min_events):
    """Letterboxed uint8 images (N, H, W, 3, RGB) and per-image boxes (class, x0, y0, x1, y1) in
    network pixels. Event frames: a moving object with fewer than `min_events` event pixels in
    its box shows nothing to learn from; it becomes an ignore region (class -1: neither positive
    nor negative in training)."""
    images, targets = [], []
    for d in dirs:
        labels = read_labels(os.path.join(d, "labels_rgb.json"), moving_only=(kind == "eb"))
        folder = os.path.join(d, "rgb" if kind == "rgb" else "eb")
        for name in sorted(labels):
            img = cv2.imread(os.path.join(folder, os.path.splitext(name)[0] + ".png"),
                             cv2.IMREAD_COLOR)
            if img is None:
                sys.exit(f"train_detector: cannot read {folder}/{name}")
            lb, target = to_network(img, labels[name], net_w, net_h, min_px,
                                    min_events if kind == "eb" else 0)
            images.append(lb)
            targets.append(target)
    return np.stack(images), targets


def to_network(img, boxes, net_w, net_h, min_px, min_events):
    """The letterboxed RGB image and its (class, x0, y0, x1, y1) rows in network pixels; a box
    with fewer than `min_events` event pixels (0: no check) becomes an ignore region (class -1),
    a box smaller than `min_px` is dropped."""
    lb, r, left, top = letterbox(img, net_w, net_h)
    rows = []
    for c, x0, y0, x1, y1 in boxes:
        if min_events and event_pixels(img, x0, y0, x1, y1) < min_events:
            c = -1
        b = [x0 * r + left, y0 * r + top, x1 * r + left, y1 * r + top]
        if min(b[2] - b[0], b[3] - b[1]) >= min_px or c < 0:
            rows.append([c] + b)
    return cv2.cvtColor(lb, cv2.COLOR_BGR2RGB), np.array(rows, dtype=np.float32).reshape(-1, 5)


def read_yolo_txt(path):
    """(class id, cx, cy, w, h) normalised, checked as evfuse's parser does (file:line errors)."""
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != 5:
                sys.exit(f"train_detector: {path}:{n}: expected 5 fields, got {len(fields)}")
            try:
                c, vals = int(fields[0]), [float(v) for v in fields[1:]]
            except ValueError:
                sys.exit(f"train_detector: {path}:{n}: expected an integer class and 4 numbers")
            if not 0 <= c < len(CLASSES) or not all(0 <= v <= 1 for v in vals):
                sys.exit(f"train_detector: {path}:{n}: class or value out of range")
            rows.append([c] + vals)
    return rows


def load_yolo(dirs, set_name, split, net_w, net_h, min_px, min_events):
    """As load_dataset, from `evfuse label` datasets: DATASET/yolo/SET/{images,labels}/SPLIT."""
    images, targets = [], []
    for d in dirs:
        with open(os.path.join(d, "yolo", "classes.txt")) as f:
            names = f.read().split()
        if names != CLASSES:
            sys.exit(f"train_detector: {d}/yolo/classes.txt lists {names}, expected {CLASSES}")
        label_dir = os.path.join(d, "yolo", set_name, "labels", split)
        if not os.path.isdir(label_dir):
            print(f"note: {label_dir} missing (no {split} frames in {d})", flush=True)
            continue
        for name in sorted(os.listdir(label_dir)):
            stem = os.path.splitext(name)[0]
            path = os.path.join(d, "yolo", set_name, "images", split, stem + ".png")
            img = cv2.imread(path, cv2.IMREAD_COLOR)
            if img is None:
                sys.exit(f"train_detector: cannot read {path}")
            h, w = img.shape[:2]
            boxes = [(c, (cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h)
                     for c, cx, cy, bw, bh in read_yolo_txt(os.path.join(label_dir, name))]
            lb, target = to_network(img, boxes, net_w, net_h, min_px,
                                    min_events if set_name == "eb" else 0)
            images.append(lb)
            targets.append(target)
    if not images:
        sys.exit(f"train_detector: no {split} frames of set {set_name} in {dirs}")
    return np.stack(images), targets


def event_pixels(frame, x0, y0, x1, y1):
    h, w = frame.shape[:2]
    roi = frame[max(0, int(y0)):min(h, int(math.ceil(y1))), max(0, int(x0)):min(w, int(math.ceil(x1))), 0]
    return int(np.count_nonzero(roi != 127))


def cbr(cin, cout, k=3, s=1):
    return nn.Sequential(nn.Conv2d(cin, cout, k, s, k // 2, bias=False), nn.BatchNorm2d(cout),
                         nn.LeakyReLU(0.1, inplace=True))


class Detector(nn.Module):
    """Backbone to stride 32, top-down neck to stride 8, one anchor-free head."""

    def __init__(self, nc, width):
        super().__init__()
        c = [int(width * m) for m in (16, 24, 48, 64, 96)]
        self.s2 = cbr(3, c[0], 3, 2)
        self.s4 = nn.Sequential(cbr(c[0], c[1], 3, 2), cbr(c[1], c[1]))
        self.s8 = nn.Sequential(cbr(c[1], c[2], 3, 2), cbr(c[2], c[2]))
        self.s16 = nn.Sequential(cbr(c[2], c[3], 3, 2), cbr(c[3], c[3]))
        self.s32 = nn.Sequential(cbr(c[3], c[4], 3, 2), cbr(c[4], c[4]))
        self.lat32 = cbr(c[4], c[3], 1)
        self.top16 = cbr(2 * c[3], c[3])
        self.lat16 = cbr(c[3], c[2], 1)
        self.top8 = nn.Sequential(cbr(2 * c[2], c[2]), cbr(c[2], c[2]))
        self.head = nn.Conv2d(c[2], 4 + nc, 1)
        self.nc = nc
        prior = 0.01
        nn.init.constant_(self.head.bias[4:], -math.log((1 - prior) / prior))
        nn.init.constant_(self.head.bias[:4], 0.5)

    def forward(self, x):
        x8 = self.s8(self.s4(self.s2(x)))
        x16 = self.s16(x8)
        x32 = self.s32(x16)
        p16 = self.top16(torch.cat([F.interpolate(self.lat32(x32), scale_factor=2.0), x16], 1))
        p8 = self.top8(torch.cat([F.interpolate(self.lat16(p16), scale_factor=2.0), x8], 1))
        return self.head(p8)  # B x (4 + nc) x H/8 x W/8


def cell_centres(h, w):
    ys, xs = torch.meshgrid(torch.arange(h), torch.arange(w), indexing="ij")
    return ((xs.flatten() + 0.5) * STRIDE).float(), ((ys.flatten() + 0.5) * STRIDE).float()


class Exported(nn.Module):
    """Decodes the head into YOLOv8's layout: 1 x (4 + nc) x N, (cx, cy, w, h, scores)."""

    def __init__(self, model, net_w, net_h):
        super().__init__()
        self.model = model
        cx, cy = cell_centres(net_h // STRIDE, net_w // STRIDE)
        self.centres = torch.stack([cx, cy]).reshape(1, 2, -1).numpy()

    def forward(self, x):
        out = self.model(x)
        out = out.reshape(1, out.shape[1], -1)
        d = torch.exp(out[:, :4]) * STRIDE  # l, t, r, b (OpenCV 4.6 has no 3-input Clip)
        xy = torch.from_numpy(self.centres) + (d[:, 2:4] - d[:, 0:2]) * 0.5
        wh = d[:, 0:2] + d[:, 2:4]
        return torch.cat([xy, wh, torch.sigmoid(out[:, 4:])], 1)


def assign(targets, cx, cy, h, w, radius):
    """Per image: (cell index, class, box x0y0x1y1) of the positive cells (cx, cy: the cell
    centres of an h x w head)."""
    out = []
    for t in targets:
        t = t[t[:, 0] >= 0]
        if len(t) == 0:
            out.append((torch.zeros(0, dtype=torch.long), torch.zeros(0, dtype=torch.long),
                        torch.zeros(0, 4)))
            continue
        t = torch.from_numpy(t)
        boxes = t[:, 1:]
        bcx, bcy = (boxes[:, 0] + boxes[:, 2]) / 2, (boxes[:, 1] + boxes[:, 3]) / 2
        inside = ((cx[:, None] > boxes[None, :, 0]) & (cx[:, None] < boxes[None, :, 2]) &
                  (cy[:, None] > boxes[None, :, 1]) & (cy[:, None] < boxes[None, :, 3]))
        near = ((cx[:, None] - bcx[None]).abs() <= radius * STRIDE) & \
               ((cy[:, None] - bcy[None]).abs() <= radius * STRIDE)
        ok = inside & near
        # The cell holding the centre is always positive, also for boxes smaller than a cell.
        centre_cell = (torch.clamp((bcy / STRIDE).long(), 0, h - 1) * w +
                       torch.clamp((bcx / STRIDE).long(), 0, w - 1))
        ok[centre_cell, torch.arange(len(t))] = True
        area = ((boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1]))[None].expand_as(ok)
        area = torch.where(ok, area, torch.full_like(area, float("inf")))
        best_area, best = area.min(1)
        cells = torch.nonzero(torch.isfinite(best_area)).flatten()
        gt = best[cells]
        out.append((cells, t[gt, 0].long(), boxes[gt]))
    return out


def giou(a, b):
    ix0, iy0 = torch.max(a[:, 0], b[:, 0]), torch.max(a[:, 1], b[:, 1])
    ix1, iy1 = torch.min(a[:, 2], b[:, 2]), torch.min(a[:, 3], b[:, 3])
    inter = (ix1 - ix0).clamp(min=0) * (iy1 - iy0).clamp(min=0)
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    union = area_a + area_b - inter + 1e-7
    cx0, cy0 = torch.min(a[:, 0], b[:, 0]), torch.min(a[:, 1], b[:, 1])
    cx1, cy1 = torch.max(a[:, 2], b[:, 2]), torch.max(a[:, 3], b[:, 3])
    hull = (cx1 - cx0) * (cy1 - cy0) + 1e-7
    iou = inter / union
    return iou - (hull - union) / hull, iou


def ignore_mask(targets, cx, cy):
    """B x N: 0 at cells inside an ignore box (class -1) that no positive took, else 1."""
    mask = torch.ones(len(targets), len(cx))
    for i, t in enumerate(targets):
        ign = torch.from_numpy(t[t[:, 0] < 0][:, 1:])
        if len(ign):
            inside = ((cx[:, None] >= ign[None, :, 0]) & (cx[:, None] <= ign[None, :, 2]) &
                      (cy[:, None] >= ign[None, :, 1]) & (cy[:, None] <= ign[None, :, 3]))
            mask[i, inside.any(1)] = 0
    return mask


def loss_of(out, targets, radius):
    b, ch, h, w = out.shape
    nc = ch - 4
    out = out.reshape(b, ch, -1)
    cx, cy = cell_centres(h, w)
    cls_target = torch.zeros(b, nc, h * w)
    box_loss, positives = out.new_zeros(()), 0
    for i, (cells, cls, boxes) in enumerate(assign(targets, cx, cy, h, w, radius)):
        if len(cells) == 0:
            continue
        d = torch.exp(out[i, :4, cells].clamp(max=8.0)) * STRIDE
        pred = torch.stack([cx[cells] - d[0], cy[cells] - d[1], cx[cells] + d[2],
                            cy[cells] + d[3]], 1)
        g, iou = giou(pred, boxes)
        box_loss = box_loss + (1 - g).sum()
        cls_target[i, cls, cells] = iou.detach().clamp(min=0.05)
        positives += len(cells)
    logits = out[:, 4:]
    p = torch.sigmoid(logits)
    bce = F.binary_cross_entropy_with_logits(logits, cls_target, reduction="none")
    negative = 0.75 * p.detach() ** 2 * ignore_mask(targets, cx, cy)[:, None, :]
    weight = torch.where(cls_target > 0, torch.ones_like(p), negative)
    n = max(positives, 1)
    return (bce * weight).sum() / n + 2.0 * box_loss / n


def augment(images, rng):
    """Horizontal flips and brightness/contrast jitter (boxes are flipped by the caller)."""
    flips = rng.random(len(images)) < 0.5
    gains = rng.uniform(0.75, 1.25, size=(len(images), 1, 1, 1)).astype(np.float32)
    return flips, gains


def batches(images, targets, batch, rng, net_w):
    order = rng.permutation(len(images))
    for s in range(0, len(order) - batch + 1, batch):
        idx = order[s:s + batch]
        flips, gains = augment(idx, rng)
        x = images[idx].astype(np.float32) / 255.0
        shift = rng.uniform(-0.1, 0.1, size=gains.shape).astype(np.float32)
        x = np.clip((x - 0.5) * gains + 0.5 + shift, 0, 1)
        ts = []
        for k, i in enumerate(idx):
            t = targets[i].copy()
            if flips[k]:
                x[k] = x[k, :, ::-1]
                t[:, [1, 3]] = net_w - t[:, [3, 1]]
            ts.append(t)
        yield torch.from_numpy(np.ascontiguousarray(x.transpose(0, 3, 1, 2))), ts


def fold_identities(proto):
    """Replaces Identity nodes on initializers (torch shares equal folded BatchNorm constants
    through them) by copies of the initializer: OpenCV 4.6 cannot load such nodes."""
    import onnx
    inits = {i.name: i for i in proto.graph.initializer}
    keep = []
    for node in proto.graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            copy = onnx.TensorProto()
            copy.CopyFrom(inits[node.input[0]])
            copy.name = node.output[0]
            proto.graph.initializer.append(copy)
        else:
            keep.append(node)
    del proto.graph.node[:]
    proto.graph.node.extend(keep)


def export(model, path, net_w, net_h):
    model.eval()
    wrapped = Exported(model, net_w, net_h).eval()
    dummy = torch.zeros(1, 3, net_h, net_w)
    torch.onnx.export(wrapped, dummy, path, opset_version=12, input_names=["images"],
                      output_names=["output0"], do_constant_folding=True)
    import onnx
    model_proto = onnx.load(path)
    fold_identities(model_proto)
    onnx.checker.check_model(model_proto)
    onnx.save(model_proto, path)
    net = cv2.dnn.readNetFromONNX(path)
    probe = torch.rand(1, 3, net_h, net_w)
    net.setInput(probe.numpy())
    ours = net.forward()
    with torch.no_grad():
        ref = wrapped(probe).numpy()
    diff = float(np.abs(ours - ref).max())
    print(f"exported {path}: output {list(ref.shape)}, OpenCV vs torch max diff {diff:.2e}")
    if diff > 1e-2:
        sys.exit("train_detector: OpenCV's output differs from torch's")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", choices=["rgb", "eb"], help="with --data")
    ap.add_argument("--data", nargs="+", help="evfuse simulate folders")
    ap.add_argument("--dataset", nargs="+", help="evfuse label folders (instead of --data)")
    ap.add_argument("--set", choices=["eb", "rgb", "ef1", "ef2"], help="with --dataset")
    ap.add_argument("--split", default="train", help="with --dataset: the split to train on")
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--net", default="416x256", help="network input WxH (multiples of 32)")
    ap.add_argument("--width", type=float, default=1.0, help="channel multiplier")
    ap.add_argument("--epochs", type=int, default=12)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--centre-radius", type=float, default=1.5, help="cells")
    ap.add_argument("--min-px", type=float, default=2.0, help="smaller boxes (net px) are dropped")
    ap.add_argument("--min-events", type=int, default=5,
                    help="eb: moving objects with fewer event pixels are ignore regions")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-minutes", type=float, default=40, help="stop training after this")
    a = ap.parse_args()
    if bool(a.data) == bool(a.dataset) or (a.data and not a.kind) or (a.dataset and not a.set):
        sys.exit("train_detector: give --data DIR... --kind K, or --dataset DIR... --set S")
    net_w, net_h = (int(v) for v in a.net.split("x"))
    if net_w % 32 or net_h % 32:
        sys.exit("train_detector: --net sides must be multiples of 32")
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(a.seed)
    t0 = time.time()
    if a.dataset:
        images, targets = load_yolo(a.dataset, a.set, a.split, net_w, net_h, a.min_px,
                                    a.min_events)
    else:
        images, targets = load_dataset(a.data, a.kind, net_w, net_h, a.min_px, a.min_events)
    labels = np.concatenate([t[:, 0] for t in targets]).astype(int)
    counts = np.bincount(labels[labels >= 0], minlength=len(CLASSES))
    print(f"{len(images)} images, boxes per class "
          f"{dict(zip(CLASSES, counts.tolist()))}, {int((labels < 0).sum())} ignored, loaded in {time.time() - t0:.0f} s", flush=True)
    model = Detector(len(CLASSES), a.width)
    params = sum(p.numel() for p in model.parameters())
    steps = a.epochs * (len(images) // a.batch)
    opt = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=5e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=steps,
                                                pct_start=0.1)
    print(f"model: {params} parameters, {steps} steps of {a.batch}", flush=True)
    step, t_train = 0, time.time()
    for epoch in range(a.epochs):
        model.train()
        total, n = 0.0, 0
        for x, ts in batches(images, targets, a.batch, rng, net_w):
            loss = loss_of(model(x), ts, a.centre_radius)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
            opt.step()
            sched.step()
            step += 1
            total, n = total + float(loss), n + 1
        minutes = (time.time() - t_train) / 60
        print(f"epoch {epoch + 1}/{a.epochs}: loss {total / max(n, 1):.4f}, "
              f"{minutes:.1f} min", flush=True)
        if minutes > a.max_minutes:
            print(f"stopping: --max-minutes {a.max_minutes} reached", flush=True)
            break
    export(model, a.out, net_w, net_h)
    classes = os.path.splitext(a.out)[0] + ".classes.yaml"
    with open(classes, "w") as f:
        f.write("# Classes of " + os.path.basename(a.out) + " (the seven TUMTraf classes).\n")
        f.write("classes: [" + ", ".join(CLASSES) + "]\n")
    print(f"wrote {a.out} and {classes} in {(time.time() - t0) / 60:.1f} min")


if __name__ == "__main__":
    main()
