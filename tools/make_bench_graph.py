#!/usr/bin/python3
"""Writes YOLO-shaped ONNX graphs with random (or fixed) weights for `evfuse bench detect` and
the detector tests (Debian python3-onnx + numpy; run with /usr/bin/python3; opset 12; every graph
loads in OpenCV 4.6's DNN module).

usage: make_bench_graph.py OUT.onnx [--layout yolov7_tiny|yolov8_small|fixed_boxes]
                           [--size W H] [--classes N] [--seed S] [--boxes "cx,cy,w,h,class,score;..."]

Beside OUT.onnx it writes OUT.classes.yaml (`classes: [...]`, found by common/detect next to
the model): the 80 COCO names for 80 classes, the 7 TUMTraf names for 7, else CLASS_<i>.

Layouts (the output shapes common/detect/decode.hpp decodes):
  yolov7_tiny   the yolov7-tiny layer structure (conv + LeakyReLU(0.1) blocks with 4-way concats,
                2x2 max-pool downsampling, the SPP-like neck of 5/9/13 max-pools, an FPN/PAN head
                with nearest upsampling) and three raw heads 1x255xHxW reshaped to 1x3xHxWx85
                (YOLOv7 exported without --grid); default 640x640, 80 classes. A timing graph: its
                boxes mean nothing.
  yolov8_small  a small strided conv stack with heads at strides 8, 16, 32 concatenated into one
                1x(4+nc)xN tensor (YOLOv8 layout: cx, cy, w, h in network px, then class scores
                after a sigmoid); default 416x416, 7 classes. Boxes depend on the image through
                the random weights (for comparing two runs on the same frames).
  fixed_boxes   outputs a constant 1x(4+nc)x16 YOLOv8-layout tensor whatever the image: the
                candidates of --boxes (network px, class id, score), the rest with score 0.001
                (for tests with a known answer); default 416x416, 7 classes.
"""

import argparse
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 12


class Graph:
    """Accumulates nodes and initializers; names are generated."""

    def __init__(self, seed):
        self.nodes = []
        self.inits = []
        self.count = 0
        self.rng = np.random.default_rng(seed)

    def name(self, prefix):
        self.count += 1
        return f"{prefix}_{self.count}"

    def const(self, array, prefix="c"):
        n = self.name(prefix)
        self.inits.append(numpy_helper.from_array(np.asarray(array), n))
        return n

    def node(self, op, inputs, prefix=None, **attrs):
        out = self.name(prefix or op.lower())
        self.nodes.append(helper.make_node(op, inputs, [out], **attrs))
        return out

    def conv(self, x, cin, cout, k=1, s=1, act=True, bias=None, gain=1.0):
        """Conv (BatchNorm folded in, as in an export) + LeakyReLU(0.1)."""
        fan_in = cin * k * k
        w = self.rng.normal(0, gain * np.sqrt(2.0 / fan_in), (cout, cin, k, k)).astype(np.float32)
        b = np.zeros(cout, np.float32) if bias is None else np.asarray(bias, np.float32)
        y = self.node("Conv", [x, self.const(w, "w"), self.const(b, "b")], kernel_shape=[k, k],
                      strides=[s, s], pads=[k // 2] * 4)
        return self.node("LeakyRelu", [y], alpha=0.1) if act else y

    def maxpool(self, x, k, s):
        pad = (k - 1) // 2 if s == 1 else 0
        return self.node("MaxPool", [x], kernel_shape=[k, k], strides=[s, s], pads=[pad] * 4)

    def concat(self, xs):
        return self.node("Concat", xs, axis=1)

    def upsample(self, x):
        return self.node("Resize", [x, self.const(np.array([], np.float32), "roi"),
                                    self.const(np.array([1, 1, 2, 2], np.float32), "scales")],
                         mode="nearest")

    def reshape(self, x, shape):
        return self.node("Reshape", [x, self.const(np.array(shape, np.int64), "shape")])

    def elan(self, x, cin, c, cout):
        """yolov7-tiny's block: two 1x1 branches, two 3x3 on the second, concat, 1x1."""
        a = self.conv(x, cin, c)
        b = self.conv(x, cin, c)
        b1 = self.conv(b, c, c, 3)
        b2 = self.conv(b1, c, c, 3)
        return self.conv(self.concat([b2, b1, b, a]), 4 * c, cout)

    def model(self, inp, outs, w, h, out_shapes):
        inputs = [helper.make_tensor_value_info(inp, TensorProto.FLOAT, [1, 3, h, w])]
        outputs = [helper.make_tensor_value_info(o, TensorProto.FLOAT, s)
                   for o, s in zip(outs, out_shapes)]
        g = helper.make_graph(self.nodes, "evfuse_bench", inputs, outputs, self.inits)
        m = helper.make_model(g, opset_imports=[helper.make_opsetid("", OPSET)],
                              producer_name="evfuse make_bench_graph.py")
        m.ir_version = 7
        onnx.checker.check_model(m)
        return m


def yolov7_tiny(args):
    g = Graph(args.seed)
    w, h = args.size
    nc = args.classes
    x = "images"
    x = g.conv(x, 3, 32, 3, 2)                      # 0  P1/2
    x = g.conv(x, 32, 64, 3, 2)                     # 1  P2/4
    x = g.elan(x, 64, 32, 64)                       # 7
    p3 = g.elan(g.maxpool(x, 2, 2), 64, 64, 128)    # 14 P3/8
    p4 = g.elan(g.maxpool(p3, 2, 2), 128, 128, 256)  # 21 P4/16
    p5 = g.elan(g.maxpool(p4, 2, 2), 256, 256, 512)  # 28 P5/32
    # SPP-like neck (SPPCSPC tiny): 5/9/13 max-pools on one branch, concat with the other.
    a = g.conv(p5, 512, 256)
    b = g.conv(p5, 512, 256)
    spp = g.concat([g.maxpool(a, 13, 1), g.maxpool(a, 9, 1), g.maxpool(a, 5, 1), a])
    n37 = g.conv(g.concat([g.conv(spp, 1024, 256), b]), 512, 256)
    # FPN top-down.
    up = g.upsample(g.conv(n37, 256, 128))
    n47 = g.elan(g.concat([up, g.conv(p4, 256, 128)]), 256, 64, 128)
    up = g.upsample(g.conv(n47, 128, 64))
    n57 = g.elan(g.concat([up, g.conv(p3, 128, 64)]), 128, 32, 64)
    # PAN bottom-up.
    n65 = g.elan(g.concat([g.conv(n57, 64, 128, 3, 2), n47]), 256, 64, 128)
    n73 = g.elan(g.concat([g.conv(n65, 128, 256, 3, 2), n37]), 512, 128, 256)
    heads = [g.conv(n57, 64, 128, 3), g.conv(n65, 128, 256, 3), g.conv(n73, 256, 512, 3)]
    outs, shapes = [], []
    no = 5 + nc
    # Objectness biased low (about 2% of candidates above 0.5, like a trained model's few boxes).
    bias = np.zeros((3, no), np.float32)
    bias[:, 4] = -4.0
    for i, (hd, cin, stride) in enumerate(zip(heads, [128, 256, 512], [8, 16, 32])):
        gh, gw = h // stride, w // stride
        y = g.conv(hd, cin, 3 * no, 1, act=False, bias=bias.reshape(-1), gain=0.5)
        y = g.reshape(y, [1, 3, no, gh, gw])
        out = g.node("Transpose", [y], prefix=f"head{i}", perm=[0, 1, 3, 4, 2])
        outs.append(out)
        shapes.append([1, 3, gh, gw, no])
    return g.model("images", outs, w, h, shapes)


def yolov8_small(args):
    g = Graph(args.seed)
    w, h = args.size
    nc = args.classes
    x = g.conv("images", 3, 8, 3, 2)    # /2
    x = g.conv(x, 8, 16, 3, 2)          # /4
    p3 = g.conv(x, 16, 16, 3, 2)        # /8
    p4 = g.conv(p3, 16, 32, 3, 2)       # /16
    p5 = g.conv(p4, 32, 32, 3, 2)       # /32
    parts = []
    for feat, cin, stride in ((p3, 16, 8), (p4, 32, 16), (p5, 32, 32)):
        n = (h // stride) * (w // stride)
        bias = np.concatenate([np.zeros(4), np.full(nc, -6.0)]).astype(np.float32)
        y = g.node("Sigmoid", [g.conv(feat, cin, 4 + nc, 1, act=False, bias=bias, gain=16.0)])
        y = g.reshape(y, [1, 4 + nc, n])
        parts.append(y)
    y = g.node("Concat", parts, axis=2)
    # Boxes: cx, cy in [0, W] x [0, H]; w, h in [0, W/4] x [0, H/4] network px.
    scale = np.concatenate([[w, h, w / 4, h / 4], np.ones(nc)]).astype(np.float32)
    out = g.node("Mul", [y, g.const(scale.reshape(1, 4 + nc, 1), "scale")], prefix="output")
    n = sum((h // s) * (w // s) for s in (8, 16, 32))
    return g.model("images", [out], w, h, [[1, 4 + nc, n]])


def fixed_boxes(args):
    g = Graph(args.seed)
    w, h = args.size
    nc = args.classes
    n = 16
    table = np.zeros((4 + nc, n), np.float32)
    table[0, :] = w / 2
    table[1, :] = h / 2
    table[2, :] = 4
    table[3, :] = 4
    table[4:, :] = 0.001
    boxes = [b for b in args.boxes.split(";") if b] if args.boxes else []
    if len(boxes) > n:
        sys.exit(f"make_bench_graph.py: at most {n} --boxes")
    for i, spec in enumerate(boxes):
        cx, cy, bw, bh, cls, score = (float(v) for v in spec.split(","))
        if not 0 <= int(cls) < nc:
            sys.exit(f"make_bench_graph.py: class {int(cls)} outside 0..{nc - 1}")
        table[0:4, i] = [cx, cy, bw, bh]
        table[4 + int(cls), i] = score
    # The image enters (OpenCV needs a path from the input) but is multiplied by zero:
    # an average pool to 4x4, a 1x1 conv with zero weights to 4+nc channels, plus the table.
    pooled = g.node("AveragePool", ["images"], kernel_shape=[h // 4, w // 4],
                    strides=[h // 4, w // 4])
    zero = g.node("Conv", [pooled, g.const(np.zeros((4 + nc, 3, 1, 1), np.float32), "w"),
                           g.const(np.zeros(4 + nc, np.float32), "b")], kernel_shape=[1, 1])
    y = g.node("Add", [zero, g.const(table.reshape(1, 4 + nc, 4, 4), "table")])
    out = g.reshape(y, [1, 4 + nc, n])
    return g.model("images", [out], w, h, [[1, 4 + nc, n]])


TUMTRAF = ["PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS", "TRUCK", "EMERGENCY_VEHICLE"]
COCO = ("person bicycle car motorcycle airplane bus train truck boat traffic_light fire_hydrant "
        "stop_sign parking_meter bench bird cat dog horse sheep cow elephant bear zebra giraffe "
        "backpack umbrella handbag tie suitcase frisbee skis snowboard sports_ball kite "
        "baseball_bat baseball_glove skateboard surfboard tennis_racket bottle wine_glass cup fork "
        "knife spoon bowl banana apple sandwich orange broccoli carrot hot_dog pizza donut cake "
        "chair couch potted_plant bed dining_table toilet tv laptop mouse remote keyboard "
        "cell_phone microwave oven toaster sink refrigerator book clock vase scissors teddy_bear "
        "hair_drier toothbrush").upper().split()


def class_names(n):
    if n == len(COCO):
        return COCO
    if n == len(TUMTRAF):
        return TUMTRAF
    return [f"CLASS_{i}" for i in range(n)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--layout", default="yolov7_tiny",
                    choices=["yolov7_tiny", "yolov8_small", "fixed_boxes"])
    ap.add_argument("--size", type=int, nargs=2, metavar=("W", "H"))
    ap.add_argument("--classes", type=int)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--boxes", default="", help="fixed_boxes: cx,cy,w,h,class,score;...")
    args = ap.parse_args()
    v7 = args.layout == "yolov7_tiny"
    if args.size is None:
        args.size = [640, 640] if v7 else [416, 416]
    if args.classes is None:
        args.classes = 80 if v7 else 7
    if args.size[0] % 32 or args.size[1] % 32 or min(args.size) < 64:
        sys.exit("make_bench_graph.py: --size must be multiples of 32, at least 64")
    build = {"yolov7_tiny": yolov7_tiny, "yolov8_small": yolov8_small,
             "fixed_boxes": fixed_boxes}[args.layout]
    onnx.save(build(args), args.out)
    stem = args.out[:-5] if args.out.endswith(".onnx") else args.out
    with open(stem + ".classes.yaml", "w", encoding="utf-8") as f:
        f.write("# classes of " + args.out.split("/")[-1] + " (make_bench_graph.py)\n")
        f.write("classes: [" + ", ".join(class_names(args.classes)) + "]\n")


if __name__ == "__main__":
    main()
