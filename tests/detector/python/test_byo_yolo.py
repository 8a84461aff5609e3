"""Bring your own YOLO: the converter on YOLOv8- and YOLO11-family networks exported the way
Ultralytics exports them, its rewrites of what OpenCV 4.6 computes wrongly, its check of what it
writes, its refusals, and the numpy ONNX evaluator it checks against.

Run: /usr/bin/python3 -m unittest -v tests/detector/python/test_byo_yolo.py (ctest: detector_byo_yolo)
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np
import onnx
import torch
from onnx import TensorProto, helper, numpy_helper

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
TOOLS = os.path.join(ROOT, "tools", "detector")
DATA = os.path.join(ROOT, "tests", "detector", "data")
sys.path.insert(0, TOOLS)

import convert_ultralytics  # noqa: E402
from make_yolo_family import export  # noqa: E402
from rwdet import onnx_eval, opencv46, verify_onnx  # noqa: E402
from rwdet.yolo_family import YoloFamilyNet, count_parameters  # noqa: E402

HW = (352, 640)
IMAGES = [os.path.join(DATA, "sim_frame.jpg"), os.path.join(DATA, "real_cone.jpg")]


def quiet(*_):
    pass


def opencv_run(model, x):
    net = cv2.dnn.readNetFromONNX(np.frombuffer(model.SerializeToString(), np.uint8))
    net.setInput(x)
    return net.forward()


def matmul_then(op_nodes, out, initializers=()):
    """x [1, 2, 4, 30] -> MatMul(x^T, x) [1, 2, 30, 30] -> the given nodes -> out."""
    nodes = [helper.make_node("Transpose", ["x"], ["xt"], perm=[0, 1, 3, 2], name="t"),
             helper.make_node("MatMul", ["xt", "x"], ["mm"], name="mm")] + op_nodes
    g = helper.make_graph(nodes, "g", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 2, 4, 30])],
                          [helper.make_tensor_value_info(out, TensorProto.FLOAT, [1, 2, 30, 30])],
                          initializer=list(initializers))
    return helper.make_model(g, opset_imports=[helper.make_opsetid("", 12)])


class OpenCV46Faults(unittest.TestCase):
    """The minimal cases behind rwdet/opencv46.py."""

    x = np.random.default_rng(0).standard_normal((1, 2, 4, 30)).astype(np.float32)

    def truth(self):
        return np.swapaxes(self.x, 2, 3) @ self.x

    def test_a_scale_after_a_matmul_of_two_computed_tensors_is_lost_and_moving_it_first_restores_it(self):
        s = np.array([0.177], np.float32)
        m = matmul_then([helper.make_node("Mul", ["mm", "s"], ["y"], name="scale")], "y",
                        [numpy_helper.from_array(s, "s")])
        want = self.truth() * s
        # OpenCV 4.6 fuses the Mul into the MatMul and never applies it: the unscaled product comes out
        np.testing.assert_allclose(opencv_run(m, self.x), self.truth(), atol=1e-4)
        self.assertEqual(len(opencv46.wrongly_computed(m)), 1)
        done = opencv46.rewrite(m, {"mm": [1, 2, 30, 30]})
        self.assertIn("moved onto its first operand", done[0])
        self.assertEqual(opencv46.wrongly_computed(m), [])
        np.testing.assert_allclose(opencv_run(m, self.x), want, atol=1e-5)
        np.testing.assert_allclose(onnx_eval.run(m, {"x": self.x})["y"], want, atol=1e-5)

    def test_an_activation_after_such_a_matmul_is_kept_by_a_same_shape_reshape(self):
        m = matmul_then([helper.make_node("Relu", ["mm"], ["y"], name="relu")], "y")
        self.assertGreater(np.abs(opencv_run(m, self.x) - np.maximum(self.truth(), 0)).max(), 1.0)
        done = opencv46.rewrite(m, {"mm": [1, 2, 30, 30]})
        self.assertIn("same-shape Reshape", done[0])
        np.testing.assert_allclose(opencv_run(m, self.x), np.maximum(self.truth(), 0), atol=1e-5)

    def test_softmax_right_after_the_matmul_and_an_add_of_a_computed_tensor_are_left_alone(self):
        m = matmul_then([helper.make_node("Softmax", ["mm"], ["y"], axis=-1)], "y")
        self.assertEqual(opencv46.wrongly_computed(m), [])
        e = np.exp(self.truth() - self.truth().max(-1, keepdims=True))
        np.testing.assert_allclose(opencv_run(m, self.x), e / e.sum(-1, keepdims=True), atol=1e-5)
        m = matmul_then([helper.make_node("Add", ["mm", "mm"], ["y"])], "y")
        self.assertEqual(opencv46.wrongly_computed(m), [])


class Evaluator(unittest.TestCase):
    """onnx_eval against PyTorch, op by op, on the forms YOLO graphs use."""

    def export(self, module, x, opset=12):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "m.onnx")
            torch.onnx.export(module.eval(), x, path, opset_version=opset)
            return onnx.load(path)

    def check(self, module, x, opset=12, atol=1e-4):
        m = self.export(module, x, opset)
        with torch.no_grad():
            want = module(x).numpy()
        got = list(onnx_eval.run(m, {m.graph.input[0].name: x.numpy()}).values())[0]
        np.testing.assert_allclose(got, want, atol=atol)

    def test_convolutions_plain_strided_padded_grouped_and_depthwise(self):
        torch.manual_seed(1)
        x = torch.randn(1, 8, 13, 17)
        for conv in (torch.nn.Conv2d(8, 6, 3, 1, 1), torch.nn.Conv2d(8, 6, 3, 2, 1), torch.nn.Conv2d(8, 4, 1),
                     torch.nn.Conv2d(8, 8, 3, 1, 1, groups=8), torch.nn.Conv2d(8, 4, 3, 2, 1, groups=2),
                     torch.nn.Conv2d(8, 6, 5, 1, 2, dilation=1)):
            with self.subTest(conv=str(conv)):
                self.check(conv, x)

    def test_pooling_upsampling_and_softmax_in_both_opset_semantics(self):
        x = torch.randn(1, 4, 10, 12)
        self.check(torch.nn.MaxPool2d(5, 1, 2), x)
        self.check(torch.nn.Upsample(scale_factor=2, mode="nearest"), x)
        for opset in (12, 13):
            with self.subTest(opset=opset):
                self.check(SoftmaxOn(1), x, opset)
                self.check(SoftmaxOn(-1), x, opset)

    def test_an_op_it_does_not_implement_is_named(self):
        n = helper.make_node("NonMaxSuppression", ["a", "b"], ["c"])
        with self.assertRaises(onnx_eval.UnsupportedOp) as e:
            onnx_eval.evaluate_node(n, 12, [np.zeros(1), np.zeros(1)])
        self.assertIn("NonMaxSuppression", str(e.exception))


class SoftmaxOn(torch.nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.dim = dim

    def forward(self, x):
        return x.softmax(self.dim)


class Architectures(unittest.TestCase):
    def test_parameter_counts_are_the_published_ones(self):
        # Ultralytics' model summaries at 80 classes; theirs count the 16 weights of the DFL
        # convolution, which sits in the export wrapper here (rwdet/decode.py).
        published = {("yolov8", "n"): 3157200, ("yolov8", "s"): 11166560, ("yolov8", "m"): 25902640,
                     ("yolo11", "n"): 2624080, ("yolo11", "s"): 9458752, ("yolo11", "m"): 20114688}
        for (family, scale), count in published.items():
            with self.subTest(model=family + scale):
                self.assertEqual(count_parameters(YoloFamilyNet(family, scale, 80)) + 16, count)


class Conformance(unittest.TestCase):
    """Exported as Ultralytics exports (decoded output, opset 12), converted, compared with torch."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="byo_yolo_")
        cls.inputs = verify_onnx.image_inputs(IMAGES, *HW)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def convert_and_compare(self, family, scale, **kw):
        paths, decoded = export(family, scale, self.dir, HW)
        dst = os.path.join(self.dir, f"{family}{scale}_raw.onnx")
        log = []
        convert_ultralytics.convert(paths["onnx"], dst, images=IMAGES, log=log.append, **kw)
        self.assertTrue(any("boxes within" in line for line in log), log)
        # Independently of the converter's own check: OpenCV's maps decoded, against torch.
        model = onnx.load(dst)
        for label, x in self.inputs:
            got = verify_onnx.as_decoded(verify_onnx.opencv_forward(model.SerializeToString(), x), HW, 4)
            with torch.no_grad():
                want = decoded(torch.from_numpy(x))[0].numpy()
            self.assertEqual(got.shape, want.shape)
            box, score = np.abs(got[:4] - want[:4]).max(), np.abs(got[4:] - want[4:]).max()
            self.assertLess(box, 0.1, f"{family}{scale} on {label}")
            self.assertLess(score, 1e-3, f"{family}{scale} on {label}")
            # the check is not vacuous: the network's scores spread and its boxes vary
            self.assertGreater(want[4:].max(), 0.5)
            self.assertGreater(want[2:4].std(), 5.0)
        return log

    def test_yolov8n_converts_and_gives_torchs_boxes(self):
        log = self.convert_and_compare("yolov8", "n")
        self.assertFalse(any("rewritten" in line for line in log), log)

    def test_yolo11n_attention_is_rewritten_and_gives_torchs_boxes(self):
        log = self.convert_and_compare("yolo11", "n")
        self.assertTrue(any("Mul '/model/b10/m/m.0/attn/Mul'" in line and "moved onto its first operand" in line
                            for line in log), log)

    def test_yolo11m_the_papers_size_checked_against_torchscript(self):
        paths, decoded = export("yolo11", "m", self.dir, HW)
        ts = os.path.join(self.dir, "yolo11m_decoded.torchscript")
        with torch.no_grad():
            torch.jit.trace(decoded, torch.zeros(1, 3, *HW), check_trace=False).save(ts)
        self.convert_and_compare("yolo11", "m", torch_ref=ts)

    def test_without_the_rewrite_the_check_refuses_and_names_the_attention(self):
        paths, _ = export("yolo11", "n", self.dir, HW, seed=3)
        dst = os.path.join(self.dir, "unrewritten.onnx")
        saved = (opencv46.rewrite, opencv46.wrongly_computed)
        opencv46.rewrite, opencv46.wrongly_computed = (lambda m, s: []), (lambda m: [])
        try:
            with self.assertRaises(verify_onnx.VerificationError) as e:
                convert_ultralytics.convert(paths["onnx"], dst, log=quiet)
        finally:
            opencv46.rewrite, opencv46.wrongly_computed = saved
        msg = str(e.exception)
        self.assertIn("outputs part at node '/model/b10/m/m.0/attn/Mul' (Mul, after MatMul", msg)
        self.assertFalse(os.path.exists(dst), "nothing is written when the check fails")


class BadInputs(unittest.TestCase):
    """Every input the converter cannot use: exit 2, one clear line, no traceback, nothing written."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="byo_bad_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def run_tool(self, src, *extra):
        dst = os.path.join(self.dir, "out.onnx")
        if os.path.exists(dst):
            os.remove(dst)
        r = subprocess.run([sys.executable, os.path.join(TOOLS, "convert_ultralytics.py"), src, dst, *extra],
                           capture_output=True, text=True)
        self.assertNotIn("Traceback", r.stderr)
        self.assertFalse(os.path.exists(dst))
        return r

    def write(self, name, data):
        path = os.path.join(self.dir, name)
        with open(path, "wb") as f:
            f.write(data)
        return path

    def test_files_that_are_not_onnx(self):
        pt = os.path.join(self.dir, "weights.pt")
        torch.save({"model": {"w": torch.zeros(3)}}, pt)
        ts = os.path.join(self.dir, "net.torchscript")
        torch.jit.script(torch.nn.Conv2d(3, 4, 1)).save(ts)
        with open(os.path.join(DATA, "tiny_ultralytics.onnx"), "rb") as f:
            tiny = f.read()
        cases = {
            pt: "a PyTorch file",
            ts: "a PyTorch file",
            self.write("empty.onnx", b""): "the file is empty",
            self.write("notes.onnx", b"these are not the weights you are looking for\n" * 20): "not",
            self.write("truncated.onnx", tiny[: len(tiny) // 2]): "truncated",
            os.path.join(self.dir, "absent.onnx"): "no such file",
        }
        for src, phrase in cases.items():
            with self.subTest(src=os.path.basename(src)):
                r = self.run_tool(src)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(phrase, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

    def test_a_quantized_graph_is_refused(self):
        nodes = [helper.make_node("DynamicQuantizeLinear", ["images"], ["q", "s", "z"]),
                 helper.make_node("MatMulInteger", ["q", "w", "z"], ["y"])]
        g = helper.make_graph(nodes, "int8", [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 4, 4])],
                              [helper.make_tensor_value_info("y", TensorProto.INT32, [1, 3, 4, 4])],
                              initializer=[numpy_helper.from_array(np.ones((4, 4), np.uint8), "w")])
        path = os.path.join(self.dir, "int8.onnx")
        onnx.save(helper.make_model(g, opset_imports=[helper.make_opsetid("", 12)]), path)
        r = self.run_tool(path)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("quantized (int8) graph (DynamicQuantizeLinear, MatMulInteger)", r.stderr)

    def test_an_already_converted_file_is_named_as_such(self):
        conv = os.path.join(self.dir, "converted.onnx")
        convert_ultralytics.convert(os.path.join(DATA, "tiny_ultralytics.onnx"), conv, log=quiet)
        r = self.run_tool(conv)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("already converted", r.stderr)

    def test_bad_images_for_the_check(self):
        r = self.run_tool(os.path.join(DATA, "tiny_ultralytics.onnx"), "--images", os.path.join(DATA, "sim_frame.txt"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("not an image OpenCV can read", r.stderr)
        r = self.run_tool(os.path.join(DATA, "tiny_ultralytics.onnx"), "--torch", os.path.join(DATA, "sim_frame.txt"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("neither TorchScript nor a PyTorch checkpoint", r.stderr)


if __name__ == "__main__":
    unittest.main()
