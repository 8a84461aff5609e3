"""A small numpy evaluator of ONNX graphs: the operators YOLO detection exports use, to the ONNX
operator specification, opsets 11-17.

Debian's python3-onnx 1.12 ships no reference runtime and onnxruntime is not packaged, so the
converter checks OpenCV's results against this one (and folds constant subgraphs with it). It
favours being obviously right over being fast: float32 in, float32 out, convolutions as one
matrix product per kernel offset.

    values = run(model, {"images": x})                  # every graph output
    values = run(model, {"images": x}, keep_all=True)   # every tensor, for locating a difference
"""
import numpy as np
import onnx
from onnx import helper, numpy_helper


class UnsupportedOp(Exception):
    """The graph uses an operator (or an attribute value) this evaluator does not implement."""


def attr(node, name, default=None):
    for a in node.attribute:
        if a.name == name:
            return helper.get_attribute_value(a)
    return default


def np_dtype(onnx_type):
    return onnx.mapping.TENSOR_TYPE_TO_NP_TYPE[onnx_type]


def opset_of(model):
    for o in model.opset_import:
        if o.domain in ("", "ai.onnx"):
            return o.version
    return 0


# ----------------------------------------------------------------------------- operators
# Each takes (node, opset, *inputs) with None for an omitted optional input, and returns one
# array or a tuple of arrays (one per output).

def _int_div(n, op, a, b):
    if np.issubdtype(a.dtype, np.integer) and np.issubdtype(b.dtype, np.integer):
        return np.trunc(a / b).astype(np.result_type(a, b))
    return (a / b).astype(np.result_type(a, b))


def _axes(n, op, given, since):
    """Axes from the input (opset >= since) or the attribute (before)."""
    if op >= since:
        return None if given is None else [int(v) for v in given]
    a = attr(n, "axes")
    return None if a is None else list(a)


def _unsqueeze(n, op, x, axes=None):
    axes = _axes(n, op, axes, 13)
    rank = x.ndim + len(axes)
    for a in sorted(int(v) % rank for v in axes):
        x = np.expand_dims(x, a)
    return x


def _squeeze(n, op, x, axes=None):
    axes = _axes(n, op, axes, 13)
    return np.squeeze(x, axis=None if axes is None else tuple(int(a) % x.ndim for a in axes))


def _slice(n, op, x, starts=None, ends=None, axes=None, steps=None):
    if op < 10:
        starts, ends, axes = attr(n, "starts"), attr(n, "ends"), attr(n, "axes")
    axes = list(range(len(starts))) if axes is None else [int(a) % x.ndim for a in axes]
    steps = [1] * len(starts) if steps is None else steps
    sl = [slice(None)] * x.ndim
    for s, e, a, st in zip(starts, ends, axes, steps):
        dim = x.shape[a]
        s, e, st = int(s), int(e), int(st)
        # clamp like the spec (INT64_MAX ends, negative starts)
        s = max(min(s + dim if s < 0 else s, dim if st > 0 else dim - 1), 0 if st > 0 else -1)
        e = max(min(e + dim if e < 0 else e, dim if st > 0 else dim - 1), 0 if st > 0 else -1)
        sl[a] = slice(s, e if e >= 0 else None, st)
    return x[tuple(sl)]


def _split(n, op, x, split=None):
    axis = attr(n, "axis", 0) % x.ndim
    if op < 13:
        split = attr(n, "split")
    if split is None:
        k = len(n.output)
        split = [x.shape[axis] // k] * k
    idx = np.cumsum([int(s) for s in split])[:-1]
    return tuple(np.split(x, idx, axis=axis))


def _reshape(n, op, x, shape):
    shape = [int(v) for v in shape]
    if not attr(n, "allowzero", 0):
        shape = [x.shape[i] if v == 0 else v for i, v in enumerate(shape)]
    return x.reshape(shape)


def _flatten(n, op, x):
    axis = attr(n, "axis", 1) % max(x.ndim, 1)
    return x.reshape(int(np.prod(x.shape[:axis])), -1)


def _softmax_like(fn):
    def run(n, op, x):
        if op < 13:  # the input is coerced to 2-D at axis (default 1)
            axis = attr(n, "axis", 1) % x.ndim
            flat = x.reshape(int(np.prod(x.shape[:axis])), -1)
            return fn(flat, 1).reshape(x.shape)
        return fn(x, attr(n, "axis", -1) % x.ndim)
    return run


def _softmax(x, axis):
    e = np.exp(x - x.max(axis=axis, keepdims=True))
    return e / e.sum(axis=axis, keepdims=True)


def _log_softmax(x, axis):
    m = x - x.max(axis=axis, keepdims=True)
    return m - np.log(np.exp(m).sum(axis=axis, keepdims=True))


def _pads_2d(n, x, k, s, d):
    """(top, left, bottom, right) for a 2-D window, from pads or auto_pad."""
    auto = attr(n, "auto_pad", b"NOTSET")
    auto = auto.decode() if isinstance(auto, bytes) else auto
    if auto in ("SAME_UPPER", "SAME_LOWER"):
        out = []
        for i in range(2):
            size = x.shape[2 + i]
            o = -(-size // s[i])
            total = max((o - 1) * s[i] + (k[i] - 1) * d[i] + 1 - size, 0)
            out.append((total // 2, total - total // 2) if auto == "SAME_UPPER" else (total - total // 2, total // 2))
        return out[0][0], out[1][0], out[0][1], out[1][1]
    if auto == "VALID":
        return 0, 0, 0, 0
    p = attr(n, "pads", [0, 0, 0, 0])
    return p[0], p[1], p[2], p[3]


def _window(n, x, k):
    s = attr(n, "strides", [1, 1])
    d = attr(n, "dilations", [1, 1])
    return s, d, _pads_2d(n, x, k, s, d)


def _conv(n, op, x, w, b=None):
    if x.ndim != 4:
        raise UnsupportedOp(f"Conv on a {x.ndim}-D input")
    g = attr(n, "group", 1)
    m, cg, kh, kw = w.shape
    s, d, (pt, pl, pb, pr) = _window(n, x, (kh, kw))
    xp = np.pad(x, ((0, 0), (0, 0), (pt, pb), (pl, pr)))
    nb, c, hp, wp = xp.shape
    ho = (hp - (kh - 1) * d[0] - 1) // s[0] + 1
    wo = (wp - (kw - 1) * d[1] - 1) // s[1] + 1
    out = np.zeros((nb, m, ho, wo), np.float32)
    mg = m // g
    for i in range(kh):
        for j in range(kw):
            patch = xp[:, :, i * d[0]: i * d[0] + (ho - 1) * s[0] + 1: s[0], j * d[1]: j * d[1] + (wo - 1) * s[1] + 1: s[1]]
            if g == 1:
                out += (w[:, :, i, j] @ patch.reshape(nb, c, -1)).reshape(nb, m, ho, wo)
            elif cg == 1 and mg == 1:  # depthwise
                out += patch * w[:, 0, i, j].reshape(1, m, 1, 1)
            else:
                for gi in range(g):
                    part = patch[:, gi * cg:(gi + 1) * cg].reshape(nb, cg, -1)
                    out[:, gi * mg:(gi + 1) * mg] += (w[gi * mg:(gi + 1) * mg, :, i, j] @ part).reshape(nb, mg, ho, wo)
    if b is not None:
        out += b.reshape(1, -1, 1, 1)
    return out


def _pool(reduce, pad_value):
    def run(n, op, x):
        k = attr(n, "kernel_shape")
        if len(k) != 2 or attr(n, "ceil_mode", 0):
            raise UnsupportedOp(f"{n.op_type} with kernel {k}, ceil_mode {attr(n, 'ceil_mode', 0)}")
        s, d, (pt, pl, pb, pr) = _window(n, x, k)
        xp = np.pad(x, ((0, 0), (0, 0), (pt, pb), (pl, pr)), constant_values=pad_value)
        win = np.lib.stride_tricks.sliding_window_view(xp, ((k[0] - 1) * d[0] + 1, (k[1] - 1) * d[1] + 1), axis=(2, 3))
        win = win[:, :, ::s[0], ::s[1], ::d[0], ::d[1]]
        if reduce == "avg" and not attr(n, "count_include_pad", 0) and (pt or pl or pb or pr):
            ones = np.pad(np.ones(x.shape[2:], np.float32), ((pt, pb), (pl, pr)))
            cnt = np.lib.stride_tricks.sliding_window_view(ones, win.shape[-2:])[::s[0], ::s[1]].sum((-1, -2))
            return (win.sum((-1, -2)) / cnt).astype(x.dtype)
        return win.max((-1, -2)) if reduce == "max" else win.mean((-1, -2)).astype(x.dtype)
    return run


def _resize(n, op, x, roi=None, scales=None, sizes=None):
    mode = attr(n, "mode", b"nearest")
    mode = mode.decode() if isinstance(mode, bytes) else mode
    if op < 11 or n.op_type == "Upsample":
        scales = scales if scales is not None else roi  # Upsample(X, scales)
    if sizes is not None and len(sizes):
        out_shape = [int(v) for v in sizes]
    else:
        out_shape = [int(np.floor(dim * float(sc))) for dim, sc in zip(x.shape, scales)]
    if mode != "nearest":
        raise UnsupportedOp(f"Resize mode '{mode}'")
    ctm = attr(n, "coordinate_transformation_mode", b"half_pixel")
    ctm = ctm.decode() if isinstance(ctm, bytes) else ctm
    nearest = attr(n, "nearest_mode", b"round_prefer_floor")
    nearest = nearest.decode() if isinstance(nearest, bytes) else nearest
    if op < 11 or n.op_type == "Upsample":
        ctm, nearest = "asymmetric", "floor"
    y = x
    for axis, (size, out) in enumerate(zip(x.shape, out_shape)):
        if size == out:
            continue
        scale = out / size if sizes is not None and len(sizes) else float(scales[axis])
        o = np.arange(out, dtype=np.float64)
        if ctm == "asymmetric":
            src = o / scale
        elif ctm == "half_pixel":
            src = (o + 0.5) / scale - 0.5
        elif ctm == "align_corners":
            src = o * (size - 1) / max(out - 1, 1)
        elif ctm == "pytorch_half_pixel":
            src = (o + 0.5) / scale - 0.5 if out > 1 else np.zeros_like(o)
        else:
            raise UnsupportedOp(f"Resize coordinate_transformation_mode '{ctm}'")
        rounding = {"floor": np.floor, "ceil": np.ceil,
                    "round_prefer_floor": lambda v: np.ceil(v - 0.5), "round_prefer_ceil": lambda v: np.floor(v + 0.5)}
        idx = np.clip(rounding[nearest](src).astype(np.int64), 0, size - 1)
        y = np.take(y, idx, axis=axis)
    return y


def _reduce(fn):
    def run(n, op, x, axes=None):
        axes = _axes(n, op, axes, 18 if n.op_type != "ReduceSum" else 13)
        keep = bool(attr(n, "keepdims", 1))
        return fn(x, axis=None if not axes else tuple(int(a) % x.ndim for a in axes), keepdims=keep)
    return run


def _gemm(n, op, a, b, c=None):
    a = a.T if attr(n, "transA", 0) else a
    b = b.T if attr(n, "transB", 0) else b
    y = attr(n, "alpha", 1.0) * (a @ b)
    if c is not None:
        y = y + attr(n, "beta", 1.0) * c
    return y.astype(np.float32)


def _constant(n, op):
    for name in ("value", "value_float", "value_floats", "value_int", "value_ints"):
        v = attr(n, name)
        if v is not None:
            if name == "value":
                return numpy_helper.to_array(v)
            return np.array(v, np.float32 if "float" in name else np.int64)
    raise UnsupportedOp("Constant without a value")


def _constant_of_shape(n, op, shape):
    value = attr(n, "value")
    v = numpy_helper.to_array(value) if value is not None else np.zeros(1, np.float32)
    return np.full([int(s) for s in shape], v.flatten()[0], v.dtype)


def _clip(n, op, x, lo=None, hi=None):
    if op < 11:
        lo, hi = attr(n, "min"), attr(n, "max")
    return np.clip(x, -np.inf if lo is None else lo, np.inf if hi is None else hi).astype(x.dtype)


def _shape(n, op, x):
    s = np.array(x.shape, np.int64)
    return s[attr(n, "start", 0):attr(n, "end", None)]


def _cast(n, op, x):
    return x.astype(np_dtype(attr(n, "to")))


def _f32(fn):
    return lambda n, op, *xs: np.asarray(fn(*xs)).astype(xs[0].dtype if np.issubdtype(xs[0].dtype, np.floating) else np.result_type(*xs))


OPS = {
    "Identity": lambda n, op, x: x,
    "Constant": _constant,
    "Shape": _shape,
    "Gather": lambda n, op, x, i: np.take(x, i.astype(np.int64), axis=attr(n, "axis", 0)),
    "Unsqueeze": _unsqueeze,
    "Squeeze": _squeeze,
    "Concat": lambda n, op, *xs: np.concatenate(xs, axis=attr(n, "axis")),
    "Split": _split,
    "Slice": _slice,
    "Reshape": _reshape,
    "Flatten": _flatten,
    "Transpose": lambda n, op, x: np.transpose(x, attr(n, "perm")),
    "Expand": lambda n, op, x, s: x * np.ones([int(v) for v in s], x.dtype),
    "Tile": lambda n, op, x, r: np.tile(x, [int(v) for v in r]),
    "Cast": _cast,
    "ConstantOfShape": _constant_of_shape,
    "Range": lambda n, op, s, l, d: np.arange(s, l, d, dtype=np.result_type(s, l, d)),
    "Add": _f32(np.add), "Sub": _f32(np.subtract), "Mul": _f32(np.multiply), "Div": _int_div,
    "Pow": _f32(np.power), "Neg": _f32(np.negative), "Abs": _f32(np.abs), "Sqrt": _f32(np.sqrt),
    "Exp": _f32(np.exp), "Log": _f32(np.log), "Floor": _f32(np.floor), "Ceil": _f32(np.ceil),
    "Reciprocal": _f32(lambda x: 1 / x),
    "Min": lambda n, op, *xs: np.minimum.reduce(xs), "Max": lambda n, op, *xs: np.maximum.reduce(xs),
    "Equal": lambda n, op, a, b: np.equal(a, b), "Less": lambda n, op, a, b: np.less(a, b),
    "Greater": lambda n, op, a, b: np.greater(a, b), "Not": lambda n, op, x: np.logical_not(x),
    "And": lambda n, op, a, b: np.logical_and(a, b), "Where": lambda n, op, c, a, b: np.where(c, a, b),
    "MatMul": lambda n, op, a, b: np.matmul(a, b),
    "Gemm": _gemm,
    "Relu": _f32(lambda x: np.maximum(x, 0)),
    "LeakyRelu": lambda n, op, x: np.where(x >= 0, x, x * np.float32(attr(n, "alpha", 0.01))).astype(x.dtype),
    "Sigmoid": _f32(lambda x: 1 / (1 + np.exp(-x))),
    "Tanh": _f32(np.tanh),
    "HardSigmoid": lambda n, op, x: np.clip(attr(n, "alpha", 0.2) * x + attr(n, "beta", 0.5), 0, 1).astype(x.dtype),
    "HardSwish": _f32(lambda x: x * np.clip(x / 6 + 0.5, 0, 1)),
    "Clip": _clip,
    "Softmax": _softmax_like(_softmax),
    "LogSoftmax": _softmax_like(_log_softmax),
    "Conv": _conv,
    "MaxPool": _pool("max", -np.inf),
    "AveragePool": _pool("avg", 0.0),
    "GlobalAveragePool": lambda n, op, x: x.mean(axis=(2, 3), keepdims=True),
    "Resize": _resize,
    "Upsample": _resize,
    "ReduceMean": _reduce(np.mean), "ReduceSum": _reduce(np.sum), "ReduceMax": _reduce(np.max),
    "ReduceMin": _reduce(np.min),
}


def evaluate_node(node, opset, args):
    """Outputs of one node as a list of arrays; UnsupportedOp if the operator is not implemented."""
    if node.domain not in ("", "ai.onnx"):
        raise UnsupportedOp(f"{node.domain}::{node.op_type}")
    fn = OPS.get(node.op_type)
    if fn is None:
        raise UnsupportedOp(node.op_type)
    r = fn(node, opset, *args)
    outs = list(r) if isinstance(r, tuple) else [r]
    return [np.asarray(v) for v in outs]


def run(model, feeds, outputs=None, keep_all=False):
    """Evaluates the graph on `feeds` (input name -> array). Returns name -> array for `outputs`
    (default: the graph outputs), or for every tensor with keep_all."""
    g = model.graph
    op = opset_of(model)
    values = {i.name: numpy_helper.to_array(i) for i in g.initializer}
    for name, v in feeds.items():
        values[name] = np.asarray(v)
    wanted = [o.name for o in g.output] if outputs is None else list(outputs)
    # Free tensors after their last use unless everything is kept (YOLO11m at 640 px is large).
    last_use = {}
    for k, n in enumerate(g.node):
        for i in n.input:
            last_use[i] = k
    keep = set(wanted) | set(feeds)
    for k, n in enumerate(g.node):
        missing = [i for i in n.input if i and i not in values]
        if missing:
            raise ValueError(f"node '{n.name}' ({n.op_type}): input '{missing[0]}' is not computed before it")
        args = [values[i] if i else None for i in n.input]
        while args and args[-1] is None:
            args.pop()
        outs = evaluate_node(n, op, args)
        for name, v in zip(n.output, outs):
            if name:
                values[name] = v
        if not keep_all:
            for i in n.input:
                if i and last_use.get(i) == k and i not in keep:
                    values.pop(i, None)
    if keep_all:
        return values
    return {name: values[name] for name in wanted}
