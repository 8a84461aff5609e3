"""Checks a converted raw-map model in OpenCV DNN against an independent evaluation of the model it
came from, and, where they part, finds the first layer whose output OpenCV computes differently.

The reference is PyTorch when the network is given (a TorchScript file, or an Ultralytics `.pt`
where the `ultralytics` package is importable), else the source ONNX graph evaluated with numpy
(`onnx_eval`). Both sides end as decoded boxes [4 + nc, N] (cx, cy, w, h in input pixels, sigmoid
scores), compared anchor by anchor, so no threshold or NMS can hide or invent a difference.
"""
import os

import cv2
import numpy as np
import onnx
from onnx import helper

from . import onnx_eval

REG_MAX = 16


class VerificationError(Exception):
    pass


# ----------------------------------------------------------------------------- inputs

def letterbox_blob(img_bgr, h, w):
    """[1, 3, h, w] float32 RGB in 0..1, letterboxed with grey 114 like the detector plugin."""
    from .data import letterbox  # cv2 INTER_AREA, the plugin's resize
    boxed, _ = letterbox(img_bgr, w, h)
    return np.ascontiguousarray(boxed[:, :, ::-1].transpose(2, 0, 1)[None].astype(np.float32) / 255.0)


def synthetic_inputs(h, w, count=2, seed=7):
    """Picture-like inputs when no images are given: smooth colour fields with edges and blocks."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        coarse = rng.random((max(h // 16, 1), max(w // 16, 1), 3)).astype(np.float32)
        x = cv2.resize(coarse, (w, h), interpolation=cv2.INTER_LINEAR)
        for _ in range(12):
            y0, x0 = rng.integers(0, h - 8), rng.integers(0, w - 8)
            x[y0:y0 + rng.integers(4, h // 3), x0:x0 + rng.integers(4, w // 6)] = rng.random(3)
        x = np.clip(x + 0.05 * rng.standard_normal(x.shape), 0, 1).astype(np.float32)
        out.append((f"synthetic #{k + 1}", np.ascontiguousarray(x.transpose(2, 0, 1)[None])))
    return out


def image_inputs(paths, h, w):
    """(label, blob) for every image file in `paths` (files or folders)."""
    files = []
    for p in paths:
        if os.path.isdir(p):
            files += sorted(os.path.join(p, f) for f in os.listdir(p)
                            if f.lower().endswith((".jpg", ".jpeg", ".png", ".bmp")))
        else:
            files.append(p)
    out = []
    for f in files:
        img = cv2.imread(f, cv2.IMREAD_COLOR)
        if img is None:
            raise VerificationError(f"{f}: not an image OpenCV can read")
        out.append((os.path.basename(f), letterbox_blob(img, h, w)))
    if paths and not out:
        raise VerificationError(f"no images in {', '.join(paths)}")
    return out


# ----------------------------------------------------------------------------- decoding

def decode_maps(maps, input_hw):
    """Raw head maps [1, 64 + nc, H/s, W/s] (any order) -> [4 + nc, N], finest level first, through
    the training code's reference decode (rwdet.decode.decode_maps)."""
    import torch

    from .decode import decode_maps as reference_decode
    h, w = input_hw
    maps = sorted(maps, key=lambda m: -m.shape[2] * m.shape[3])
    strides = []
    for m in maps:
        if h % m.shape[2] or w % m.shape[3] or h // m.shape[2] != w // m.shape[3]:
            raise VerificationError(f"head map {list(m.shape)} is not on a stride grid of the {w}x{h} input")
        strides.append(h // m.shape[2])
    tensors = [torch.from_numpy(np.ascontiguousarray(m, np.float64)) for m in maps]
    nc = maps[0].shape[1] - 4 * REG_MAX
    return reference_decode(tensors, nc, strides)[0].numpy()


def as_decoded(out, input_hw, nc):
    """A model's output in either layout -> [4 + nc, N]."""
    if isinstance(out, (list, tuple)):
        arrays = [np.asarray(o) for o in out]
        if all(a.ndim == 4 for a in arrays):
            return decode_maps(arrays, input_hw)
        three = [a for a in arrays if a.ndim == 3]
        if three:
            out = three[0]
        else:
            raise VerificationError(f"reference outputs of shapes {[list(a.shape) for a in arrays]} fit no YOLO layout")
    a = np.asarray(out, np.float64)
    if a.ndim == 4:
        return decode_maps([a], input_hw)
    a = a[0]
    if nc is not None and a.shape[0] != 4 + nc and a.shape[1] == 4 + nc:
        a = a.T
    return a


# ----------------------------------------------------------------------------- references

class OnnxReference:
    """The source ONNX graph, evaluated with numpy."""

    def __init__(self, model):
        self.model = model
        self.name = "the source ONNX graph evaluated with numpy"

    def __call__(self, x):
        values = onnx_eval.run(self.model, {self.model.graph.input[0].name: x})
        return [values[o.name] for o in self.model.graph.output]


class TorchReference:
    """A TorchScript file, or an Ultralytics checkpoint (needs the ultralytics package)."""

    def __init__(self, path):
        import torch
        self.torch = torch
        self.name = f"PyTorch ({os.path.basename(path)})"
        try:
            self.net = torch.jit.load(path, map_location="cpu").eval()
            return
        except Exception as e:  # not TorchScript: maybe a pickled checkpoint
            jit_error = e
        try:
            ck = torch.load(path, map_location="cpu")
        except ModuleNotFoundError as e:
            raise VerificationError(f"{path}: a pickled PyTorch checkpoint that needs the '{e.name}' package to load, "
                                    "which is not installed; pass a TorchScript export (yolo export format=torchscript) "
                                    "or leave --torch out to check against the ONNX graph itself") from None
        except Exception:
            raise VerificationError(f"{path}: neither TorchScript nor a PyTorch checkpoint ({jit_error})") from None
        net = ck
        if isinstance(ck, dict):
            net = ck.get("ema") if ck.get("ema") is not None else ck.get("model")
        if not isinstance(net, torch.nn.Module):
            raise VerificationError(f"{path}: the checkpoint holds no network ('model' or 'ema')")
        self.net = net.float().eval()

    def __call__(self, x):
        with self.torch.no_grad():
            out = self.net(self.torch.from_numpy(x))
        return self._numpy(out)

    def _numpy(self, out):
        if isinstance(out, (list, tuple)):
            flat = []
            for o in out:
                r = self._numpy(o)
                flat += r if isinstance(r, list) else [r]
            return flat
        return out.numpy()


# ----------------------------------------------------------------------------- OpenCV

def opencv_forward(model_bytes, x):
    net = cv2.dnn.readNetFromONNX(model_bytes if isinstance(model_bytes, str) else np.frombuffer(model_bytes, np.uint8))
    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    net.setInput(x)
    return list(net.forward(net.getUnconnectedOutLayersNames()))


def compare(ref, got):
    """Largest box (px) and score differences between two [4 + nc, N] arrays."""
    if ref.shape != got.shape:
        raise VerificationError(f"the reference decodes to {list(ref.shape)}, OpenCV to {list(got.shape)}")
    return float(np.abs(ref[:4] - got[:4]).max()), float(np.abs(ref[4:] - got[4:]).max())


def verify(converted, reference, inputs, input_hw, nc, box_tol=0.1, score_tol=1e-3, log=print):
    """Raises VerificationError naming the input, the differences and the first layer where OpenCV
    parts from numpy; returns the worst (box px, score) differences otherwise."""
    data = converted.SerializeToString()
    worst = (0.0, 0.0)
    for label, x in inputs:
        try:
            got = as_decoded(opencv_forward(data, x), input_hw, nc)
        except cv2.error as e:
            raise VerificationError(f"OpenCV {cv2.__version__} cannot run the converted graph: {str(e).strip()[-400:]}") from None
        ref = as_decoded(reference(x), input_hw, nc)
        box, score = compare(ref, got)
        log(f"  {label}: boxes within {box:.2g} px, scores within {score:.2g} of {reference.name}")
        worst = (max(worst[0], box), max(worst[1], score))
        if box > box_tol or score > score_tol:
            where = locate(converted, x)
            raise VerificationError(
                f"OpenCV's boxes differ from {reference.name} on {label}: up to {box:.3g} px (tolerance {box_tol}) "
                f"and {score:.3g} in score (tolerance {score_tol}); {where}")
    return worst


def _cut(model, tensor, shape):
    m = onnx.ModelProto()
    m.CopyFrom(model)
    del m.graph.output[:]
    m.graph.output.append(helper.make_tensor_value_info(tensor, onnx.TensorProto.FLOAT, shape))
    # keep only what the tensor depends on
    producer = {o: n for n in m.graph.node for o in n.output}
    need, stack = set(), [tensor]
    while stack:
        t = stack.pop()
        n = producer.get(t)
        if n is not None and id(n) not in need:
            need.add(id(n))
            stack.extend(i for i in n.input if i)
    nodes = [n for n in m.graph.node if id(n) in need]
    del m.graph.node[:]
    m.graph.node.extend(nodes)
    return m


def _differs(ref, got, rel=1e-3):
    return got.shape != ref.shape or float(np.abs(ref - got).max()) > rel * max(1.0, float(np.abs(ref).max()))


def locate(model, x):
    """'outputs part at node ...' for the first node (in graph order) whose output OpenCV computes
    differently from numpy, found by cutting the graph there; a bisection over the nodes."""
    try:
        values = onnx_eval.run(model, {model.graph.input[0].name: x}, keep_all=True)
    except onnx_eval.UnsupportedOp as e:
        return f"the layer could not be located (the numpy evaluator has no {e})"
    candidates = [(k, n, n.output[0]) for k, n in enumerate(model.graph.node)
                  if n.op_type not in ("Constant", "Shape") and n.output and n.output[0] in values
                  and np.issubdtype(values[n.output[0]].dtype, np.floating) and values[n.output[0]].ndim >= 2]

    def bad(i):
        _, n, t = candidates[i]
        try:
            got = opencv_forward(_cut(model, t, list(values[t].shape)).SerializeToString(), x)[0]
        except cv2.error:
            return None
        return _differs(values[t], got.reshape(values[t].shape) if got.size == values[t].size else got)

    lo, hi = -1, len(candidates) - 1  # candidates[hi] differs (the outputs do); lo: the last known good
    while hi - lo > 1:
        mid = (lo + hi) // 2
        probe, verdict = mid, bad(mid)
        while verdict is None and probe > lo + 1:  # OpenCV could not import the cut: try earlier
            probe -= 1
            verdict = bad(probe)
        if verdict is None:  # nothing between lo and mid could be imported alone: take it as good
            lo = mid
        elif verdict:
            hi = probe
        else:
            lo = probe
    _, n, t = candidates[hi]
    producer = {o: p for p in model.graph.node for o in p.output}
    feeds = ", ".join(f"{producer[i].op_type} '{producer[i].name}'" for i in n.input if i in producer)
    return (f"outputs part at node '{n.name}' ({n.op_type}{', after ' + feeds if feeds else ''}), "
            f"output '{t}' {list(values[t].shape)}")
