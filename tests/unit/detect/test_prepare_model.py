#!/usr/bin/python3
"""Tests of tools/prepare_model.py (ctest detect.prepare_model).

  /usr/bin/python3 test_prepare_model.py PATH/TO/tools/prepare_model.py
"""

import os
import subprocess
import sys
import tempfile
import unittest

try:
    import numpy as np
    import onnx
    from onnx import TensorProto, helper, numpy_helper, shape_inference
except ImportError:
    sys.exit("test_prepare_model.py: python3-onnx is missing: apt-get install -y python3-onnx")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_graphs  # noqa: E402  (the YOLOv7 --grid-like test graph)

TOOL = None


def run(*args):
    return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)


def small_model(nodes, inits, out_shape, out="y"):
    graph = helper.make_graph(
        nodes, "t", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3, 4, 4, 2])],
        [helper.make_tensor_value_info(out, TensorProto.FLOAT, out_shape)],
        [numpy_helper.from_array(v, k) for k, v in inits.items()])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 12)])
    model.ir_version = 7
    return model


class PrepareModel(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def prepare(self, model):
        src = os.path.join(self.dir, "in.onnx")
        dst = os.path.join(self.dir, "out.onnx")
        onnx.save(model, src)
        r = run(src, dst)
        self.assertEqual(r.returncode, 0, r.stderr)
        out = onnx.load(dst)
        onnx.checker.check_model(out)
        return r.stdout.splitlines(), out

    def test_grid_export(self):
        graph, _ = make_graphs.grid_graph()
        model = onnx.load(graph.save(self.dir))
        lines, out = self.prepare(model)
        self.assertIn("removed Identity h0_grid -> h0_grid_id", lines)
        self.assertIn("removed Identity output_raw -> output", lines)
        self.assertIn("expanded constant h0_grid 1x1x8x8x2 -> h0_grid_expanded 1x3x8x8x2 "
                      "(input of Add ?)", lines)
        self.assertIn("expanded constant h2_anchor 1x3x1x1x2 -> h2_anchor_expanded 1x3x2x2x2 "
                      "(input of Mul ?)", lines)
        self.assertEqual(len([x for x in lines if x.startswith("expanded constant")]), 6)
        self.assertTrue(lines[-1].endswith(": 2 Identity nodes removed, 6 constants expanded"))
        self.assertFalse([n for n in out.graph.node if n.op_type == "Identity"])
        self.assertEqual([o.name for o in out.graph.output], ["output"])
        self.assertEqual([(o.domain, o.version) for o in out.opset_import], [("", 12)])
        before = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
        after = {t.name: numpy_helper.to_array(t) for t in out.graph.initializer}
        for head, size in (("h0", 8), ("h1", 4), ("h2", 2)):
            for name in ("grid", "anchor"):
                old, new = before[head + "_" + name], after[head + "_" + name + "_expanded"]
                self.assertEqual(new.shape, (1, 3, size, size, 2))
                np.testing.assert_array_equal(new, np.broadcast_to(old, new.shape))
                self.assertNotIn(head + "_" + name, after)  # nothing reads it any more
        self.compare_with_reference(model, out)

    def compare_with_reference(self, model, out):
        """Both graphs give the same outputs where onnx has a reference evaluator (>= 1.13)."""
        try:
            from onnx.reference import ReferenceEvaluator
        except ImportError:
            return  # onnx 1.12 (Debian 12): the C++ test compares OpenCV with numpy instead
        x = np.random.default_rng(0).random((1, 3, 64, 64), np.float32)
        want = ReferenceEvaluator(model).run(None, {"images": x})[0]
        got = ReferenceEvaluator(out).run(None, {"images": x})[0]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)

    def test_constant_node_and_single_element(self):
        anchor = np.arange(6, dtype=np.float32).reshape(1, 3, 1, 1, 2)
        nodes = [
            helper.make_node("Constant", [], ["c"], value=numpy_helper.from_array(anchor)),
            helper.make_node("Mul", ["x", "c"], ["m"]),
            helper.make_node("Add", ["one", "m"], ["y"]),
        ]
        model = small_model(nodes, {"one": np.ones((1, 1, 1, 1, 1), np.float32)}, [1, 3, 4, 4, 2])
        lines, out = self.prepare(model)
        self.assertIn("expanded constant c 1x3x1x1x2 -> c_expanded 1x3x4x4x2 (input of Mul ?)",
                      lines)
        self.assertIn("expanded constant one 1x1x1x1x1 -> one_expanded scalar (input of Add ?)",
                      lines)
        self.assertFalse([n for n in out.graph.node if n.op_type == "Constant"])
        after = {t.name: numpy_helper.to_array(t) for t in out.graph.initializer}
        self.assertEqual(after["one_expanded"].shape, ())
        inferred = shape_inference.infer_shapes(out)
        dims = [d.dim_value for d in inferred.graph.output[0].type.tensor_type.shape.dim]
        self.assertEqual(dims, [1, 3, 4, 4, 2])

    def test_identity_of_a_constant_into_a_graph_output_is_kept(self):
        nodes = [helper.make_node("Identity", ["k"], ["y"]),
                 helper.make_node("Relu", ["x"], ["unused"])]
        model = small_model(nodes, {"k": np.zeros((1, 3, 4, 4, 2), np.float32)}, [1, 3, 4, 4, 2])
        lines, out = self.prepare(model)
        self.assertIn("kept Identity k -> y (a graph output read from an input or constant)",
                      lines)
        self.assertEqual([n.op_type for n in out.graph.node], ["Identity", "Relu"])

    def test_not_onnx_and_bad_arguments(self):
        text = os.path.join(self.dir, "notes.onnx")
        with open(text, "w") as f:
            f.write("this is a text file, not a model\n")
        r = run(text, os.path.join(self.dir, "out.onnx"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("notes.onnx: not an ONNX model", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "out.onnx")))
        r = run(os.path.join(self.dir, "none.onnx"), os.path.join(self.dir, "out.onnx"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("none.onnx: cannot read", r.stderr)
        r = run(text)
        self.assertEqual(r.returncode, 1)
        self.assertIn("usage:", r.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: test_prepare_model.py PATH/TO/prepare_model.py")
    TOOL = sys.argv[1]
    unittest.main(argv=[sys.argv[0], "-v"])
