#!/usr/bin/python3
"""Writes the small ONNX graphs of the evfuse_detect tests into OUTDIR.

Every graph takes `images` (1 x 3 x 64 x 64, float) and outputs constants that are known exactly
for any input: a convolution with zero weights consumes the input (OpenCV 4.6 needs a graph that
does), a constant is added, and Reshape / Transpose give the layout of a real export:

- v7_raw.onnx          YOLOv7 without --grid: heads p3 1x3x8x8x8, p4 1x3x4x4x8, p5 1x3x2x2x8.
- v7_raw_shuffled.onnx the same heads, outputs in the order p5, p3, p4 (names out0..out2).
- decoded.onnx         YOLOv7 --grid / YOLOv5: one 1x12x8 tensor of (cx, cy, w, h, obj, cls x3).
- v8.onnx              YOLOv8: one 1x7x12 tensor of (cx, cy, w, h, cls x3).
- grid.onnx            YOLOv7 --grid as exported: sigmoid heads decoded in the graph with 5-D
                       broadcast grid / anchor constants, an Identity on a constant (OpenCV 4.6
                       rejects it); grid_prepared.onnx is tools/prepare_model.py's output and
                       grid_expected.bin its output computed with numpy (float32, 1x252x8).
- end2end.onnx         YOLOv7 --end2end: num_dets 1x1, det_boxes 1x100x4, det_scores 1x100,
                       det_classes 1x100 (unsupported).
- dynamic.onnx         decoded.onnx's output with a dynamic input 1 x 3 x height x width.

All layouts hold the same seven candidates (tests/unit/detect/test_onnx_backend.cpp lists them
and their boxes): nc = 3, network 64 x 64.
Run with Debian's interpreter: /usr/bin/python3 make_graphs.py OUTDIR
"""

import os
import subprocess
import sys

try:
    import numpy as np
    import onnx
    from onnx import TensorProto, helper, numpy_helper
except ImportError:
    sys.exit("make_graphs.py: python3-onnx is missing: apt-get install -y python3-onnx "
             "(run with /usr/bin/python3)")

NET = 64
NC = 3
NO = 5 + NC
ANCHORS = [[(12, 16), (19, 36), (40, 28)], [(36, 75), (76, 55), (72, 146)],
           [(142, 110), (192, 243), (459, 401)]]
STRIDES = [8, 16, 32]
BACKGROUND_LOGIT = -12.0

# (head, anchor, y, x, sigmoid of tx, ty, tw, th, objectness, class scores)
CANDIDATES = [
    (0, 1, 2, 5, 0.5, 0.5, 0.5, 0.5, 0.8, (0.1, 0.1, 0.75)),
    (0, 1, 2, 4, 0.875, 0.5, 0.5, 0.5, 0.8, (0.1, 0.1, 0.7)),
    (0, 1, 2, 6, 0.125, 0.5, 0.5, 0.5, 0.9, (0.6, 0.1, 0.1)),
    (1, 0, 1, 2, 0.5, 0.5, 0.25, 0.25, 0.9, (0.9, 0.1, 0.1)),
    (2, 0, 0, 0, 0.5, 0.5, 0.25, 0.25, 0.5, (0.1, 0.8, 0.1)),
    (2, 2, 1, 1, 0.5, 0.5, 0.25, 0.25, 0.9, (0.2, 0.1, 0.1)),
    (0, 0, 0, 1, 0.5, 0.25, 0.5, 0.5, 0.95, (0.1, 0.95, 0.1)),
]


def logit(p):
    return float(np.log(p / (1.0 - p)))


def head_logits():
    """Per head: logits A x H x W x NO, background objectness very low."""
    heads = []
    for stride in STRIDES:
        g = NET // stride
        heads.append(np.full((3, g, g, NO), BACKGROUND_LOGIT, np.float32))
    for head, a, y, x, sx, sy, sw, sh, obj, cls in CANDIDATES:
        values = [sx, sy, sw, sh, obj, *cls]
        heads[head][a, y, x, :] = [logit(v) for v in values]
    return heads


def decoded_rows():
    """The candidates as YOLOv7 --grid decodes them: N x NO rows (cx, cy, w, h, obj, cls...)."""
    rows = np.zeros((12, NO), np.float32)
    for i, (head, a, y, x, sx, sy, sw, sh, obj, cls) in enumerate(CANDIDATES):
        s = STRIDES[head]
        aw, ah = ANCHORS[head][a]
        rows[i] = [(2 * sx - 0.5 + x) * s, (2 * sy - 0.5 + y) * s, (2 * sw) ** 2 * aw,
                   (2 * sh) ** 2 * ah, obj, *cls]
    return rows


class Graph:
    """Builds one graph whose outputs are constants added to a zero convolution of the input."""

    def __init__(self, name, input_dims=(1, 3, NET, NET)):
        self.name = name
        self.input_dims = list(input_dims)
        self.nodes, self.inits, self.outputs = [], [], []

    def init(self, name, array):
        self.inits.append(numpy_helper.from_array(np.asarray(array), name))
        return name

    def zero_conv(self, tag, channels, kernel):
        """1 x channels x (NET / kernel)^2 zeros computed from the input."""
        w = self.init(tag + "_w", np.zeros((channels, 3, kernel, kernel), np.float32))
        self.nodes.append(helper.make_node("Conv", ["images", w], [tag + "_conv"],
                                           kernel_shape=[kernel, kernel],
                                           strides=[kernel, kernel]))
        return tag + "_conv"

    def raw_head(self, out, logits, stride):
        """A YOLOv7 head: Conv -> Reshape 1 x A x NO x H x W -> Transpose 1 x A x H x W x NO."""
        a, g = logits.shape[0], logits.shape[1]
        conv = self.zero_conv(out, a * NO, stride)
        bias = self.init(out + "_c", logits.transpose(0, 3, 1, 2).reshape(1, a * NO, g, g))
        shape = self.init(out + "_s", np.array([1, a, NO, g, g], np.int64))
        self.nodes += [helper.make_node("Add", [conv, bias], [out + "_a"]),
                       helper.make_node("Reshape", [out + "_a", shape], [out + "_r"])]
        return out + "_r"

    def transpose_out(self, src, out):
        self.nodes.append(helper.make_node("Transpose", [src], [out], perm=[0, 1, 3, 4, 2]))

    def constant(self, out, value):
        """`out` = value (any shape) via a whole-image zero convolution."""
        value = np.asarray(value, np.float32)
        conv = self.zero_conv(out, value.size, NET)
        bias = self.init(out + "_c", value.reshape(1, value.size, 1, 1))
        shape = self.init(out + "_s", np.array(value.shape, np.int64))
        self.nodes += [helper.make_node("Add", [conv, bias], [out + "_a"]),
                       helper.make_node("Reshape", [out + "_a", shape], [out])]
        self.output(out, value.shape)

    def output(self, name, dims):
        self.outputs.append(helper.make_tensor_value_info(name, TensorProto.FLOAT, list(dims)))

    def save(self, outdir):
        graph = helper.make_graph(
            self.nodes, self.name,
            [helper.make_tensor_value_info("images", TensorProto.FLOAT, self.input_dims)],
            self.outputs, self.inits)
        model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 12)],
                                  producer_name="evfuse-tests")
        model.ir_version = 7
        onnx.checker.check_model(model)
        path = os.path.join(outdir, self.name + ".onnx")
        onnx.save(model, path)
        return path


def raw_graph(name, order, names):
    g = Graph(name)
    heads = head_logits()
    for head, out in zip(order, names):
        g.transpose_out(g.raw_head(out, heads[head], STRIDES[head]), out)
        size = NET // STRIDES[head]
        g.output(out, (1, 3, size, size, NO))
    return g


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x.astype(np.float64)))


def grid_graph():
    """YOLOv7 --grid after onnx-simplifier: per head sigmoid, Split, xy * 2s + s (grid - 0.5) and
    wh^2 * 4 anchor with 5-D broadcast constants, Concat, Reshape 1 x (A H W) x NO; heads
    concatenated. The p3 grid constant passes through an Identity, as torch exports do."""
    g = Graph("grid")
    heads = head_logits()
    flat, expected = [], []
    for i, (logits, stride) in enumerate(zip(heads, STRIDES)):
        tag = "h%d" % i
        size = NET // stride
        t = tag + "_t"
        g.transpose_out(g.raw_head(tag, logits, stride), t)
        ys, xs = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
        grid = np.stack((xs, ys), 2).reshape(1, 1, size, size, 2).astype(np.float32)
        offset = (stride * (grid - 0.5)).astype(np.float32)
        anchor = (4 * np.array(ANCHORS[i], np.float32)).reshape(1, 3, 1, 1, 2)
        offset_name = g.init(tag + "_grid", offset)
        if i == 0:
            g.nodes.append(helper.make_node("Identity", [offset_name], [tag + "_grid_id"]))
            offset_name = tag + "_grid_id"
        g.nodes += [
            helper.make_node("Sigmoid", [t], [tag + "_sg"]),
            helper.make_node("Split", [tag + "_sg"], [tag + "_xy", tag + "_wh", tag + "_conf"],
                             axis=4, split=[2, 2, NC + 1]),
            helper.make_node("Mul", [tag + "_xy", g.init(tag + "_2s", np.float32(2 * stride))],
                             [tag + "_xy2"]),
            helper.make_node("Add", [tag + "_xy2", offset_name], [tag + "_xy3"]),
            helper.make_node("Pow", [tag + "_wh", g.init(tag + "_two", np.float32(2))],
                             [tag + "_wh2"]),
            helper.make_node("Mul", [tag + "_wh2", g.init(tag + "_anchor", anchor)],
                             [tag + "_wh3"]),
            helper.make_node("Concat", [tag + "_xy3", tag + "_wh3", tag + "_conf"],
                             [tag + "_cat"], axis=4),
            helper.make_node("Reshape", [tag + "_cat", g.init(tag + "_flat",
                                                               np.array([1, -1, NO], np.int64))],
                             [tag + "_out"]),
        ]
        flat.append(tag + "_out")
        s = sigmoid(logits)[None]
        expected.append(np.concatenate(
            [s[..., :2] * 2 * stride + offset, s[..., 2:4] ** 2 * anchor, s[..., 4:]],
            4).reshape(1, -1, NO))
    g.nodes.append(helper.make_node("Concat", flat, ["output_raw"], axis=1))
    g.nodes.append(helper.make_node("Identity", ["output_raw"], ["output"]))
    total = sum(3 * (NET // s) ** 2 for s in STRIDES)
    g.output("output", (1, total, NO))
    return g, np.concatenate(expected, 1).astype(np.float32)


def dynamic_graph():
    """decoded.onnx's output from a 1 x 3 x height x width input."""
    g = Graph("dynamic", (1, 3, "height", "width"))
    rows = decoded_rows()
    w = g.init("w", np.zeros((rows.size, 3, 1, 1), np.float32))
    g.nodes += [helper.make_node("GlobalAveragePool", ["images"], ["pool"]),
                helper.make_node("Conv", ["pool", w], ["conv"], kernel_shape=[1, 1]),
                helper.make_node("Add", ["conv", g.init("c", rows.reshape(1, -1, 1, 1))], ["a"]),
                helper.make_node("Reshape", ["a", g.init("s", np.array([1, 12, NO], np.int64))],
                                 ["output"])]
    g.output("output", (1, 12, NO))
    return g


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_graphs.py OUTDIR")
    outdir = sys.argv[1]
    os.makedirs(outdir, exist_ok=True)
    raw_graph("v7_raw", [0, 1, 2], ["p3", "p4", "p5"]).save(outdir)
    raw_graph("v7_raw_shuffled", [2, 0, 1], ["out0", "out1", "out2"]).save(outdir)
    rows = decoded_rows()
    g = Graph("decoded")
    g.constant("output", rows[None])
    g.save(outdir)
    v8 = rows[:, :4]
    v8 = np.concatenate([v8, rows[:, 4:5] * rows[:, 5:]], 1)
    g = Graph("v8")
    g.constant("output0", v8.T[None])
    g.save(outdir)
    grid, expected = grid_graph()
    grid_path = grid.save(outdir)
    expected.tofile(os.path.join(outdir, "grid_expected.bin"))
    g = Graph("end2end")
    g.constant("num_dets", np.full((1, 1), 5, np.float32))
    g.constant("det_boxes", np.zeros((1, 100, 4), np.float32))
    g.constant("det_scores", np.zeros((1, 100), np.float32))
    g.constant("det_classes", np.zeros((1, 100), np.float32))
    g.save(outdir)
    dynamic_graph().save(outdir)
    tool = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools",
                        "prepare_model.py")
    subprocess.run([sys.executable, tool, grid_path, os.path.join(outdir, "grid_prepared.onnx")],
                   check=True)
    print("make_graphs.py: wrote the test graphs to", outdir)


if __name__ == "__main__":
    main()
