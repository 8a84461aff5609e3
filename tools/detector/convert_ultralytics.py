#!/usr/bin/python3
"""Turns a standard Ultralytics YOLOv8/YOLO11 detection ONNX export into the raw head-map form
that Debian's OpenCV 4.6 DNN runs, keeping the metadata (names, imgsz, stride, ...):

    /usr/bin/python3 tools/detector/convert_ultralytics.py yolo11n.onnx yolo11n_raw.onnx [--imgsz 352,640]

1. fixes the input to a static [1, 3, H, W] (H, W from the file, --imgsz, or metadata `imgsz`),
2. constant-folds every shape computation (Shape -> Gather -> Concat -> Reshape chains, as in
   C2PSA attention and the Detect head) by evaluating them with numpy,
3. cuts the graph at the Detect head's per-level Concat outputs [1, 4*16 + nc, H/s, W/s]
   (s = 8, 16, 32 as a rule; 4 to 64 for the P2 and P6 variants), i.e. before the DFL decode
   whose 3-D Slice/Reshape OpenCV 4.6 cannot run,
4. drops what is no longer needed and checks the result.

The detector plugins decode the maps in C++ (docs/detector.md).
"""
import argparse
import ast
import sys

import numpy as np
import onnx
from onnx import helper, numpy_helper, shape_inference

REG_MAX = 16
# Strides a Detect head level may have: 8/16/32 in the standard models, 4 in the P2 and 64 in the
# P6 variants.
LEVEL_STRIDES = (4, 8, 16, 32, 64)


def attr(node, name, default=None):
    for a in node.attribute:
        if a.name == name:
            return helper.get_attribute_value(a)
    return default


def np_dtype(onnx_type):
    return onnx.mapping.TENSOR_TYPE_TO_NP_TYPE[onnx_type]


def _int_div(a, b):
    if np.issubdtype(a.dtype, np.integer) and np.issubdtype(b.dtype, np.integer):
        return (np.trunc(a / b)).astype(np.result_type(a, b))
    return a / b


def _slice(n, x, starts, ends, axes=None, steps=None):
    axes = list(range(len(starts))) if axes is None else [int(a) % x.ndim for a in axes]
    steps = [1] * len(starts) if steps is None else steps
    sl = [slice(None)] * x.ndim
    for s, e, a, st in zip(starts, ends, axes, steps):
        sl[a] = slice(int(s), int(e), int(st))
    return x[tuple(sl)]


def _unsqueeze(n, x, axes=None):
    axes = attr(n, "axes") if axes is None else axes
    out_rank = x.ndim + len(axes)
    for a in sorted(int(v) % out_rank for v in axes):
        x = np.expand_dims(x, a)
    return x


def _squeeze(n, x, axes=None):
    axes = attr(n, "axes") if axes is None else axes
    return np.squeeze(x, axis=None if axes is None else tuple(int(a) % x.ndim for a in axes))


def _reshape(n, x, shape):
    shape = [int(v) for v in shape]
    if not attr(n, "allowzero", 0):
        shape = [x.shape[i] if v == 0 else v for i, v in enumerate(shape)]
    return x.reshape(shape)


def _constant_of_shape(n, shape):
    value = attr(n, "value")
    v = numpy_helper.to_array(value) if value is not None else np.zeros(1, np.float32)
    return np.full([int(s) for s in shape], v.flatten()[0], v.dtype)


EVAL = {
    "Identity": lambda n, x: x,
    "Gather": lambda n, x, i: np.take(x, i.astype(np.int64), axis=attr(n, "axis", 0)),
    "Unsqueeze": _unsqueeze,
    "Squeeze": _squeeze,
    "Concat": lambda n, *xs: np.concatenate(xs, axis=attr(n, "axis")),
    "Cast": lambda n, x: x.astype(np_dtype(attr(n, "to"))),
    "Mul": lambda n, a, b: a * b,
    "Add": lambda n, a, b: a + b,
    "Sub": lambda n, a, b: a - b,
    "Div": lambda n, a, b: _int_div(a, b),
    "Neg": lambda n, x: -x,
    "Abs": lambda n, x: np.abs(x),
    "Floor": lambda n, x: np.floor(x),
    "Ceil": lambda n, x: np.ceil(x),
    "Sqrt": lambda n, x: np.sqrt(x),
    "Pow": lambda n, a, b: np.power(a, b).astype(a.dtype),
    "Min": lambda n, *xs: np.minimum.reduce(xs),
    "Max": lambda n, *xs: np.maximum.reduce(xs),
    "Equal": lambda n, a, b: np.equal(a, b),
    "Less": lambda n, a, b: np.less(a, b),
    "Greater": lambda n, a, b: np.greater(a, b),
    "Not": lambda n, x: np.logical_not(x),
    "Where": lambda n, c, a, b: np.where(c, a, b),
    "Slice": _slice,
    "Reshape": _reshape,
    "Transpose": lambda n, x: np.transpose(x, attr(n, "perm")),
    "ConstantOfShape": _constant_of_shape,
    "Range": lambda n, s, l, d: np.arange(s, l, d, dtype=np.result_type(s, l, d)),
    "Expand": lambda n, x, s: x * np.ones([int(v) for v in s], x.dtype),
}


def static_shapes(model):
    """name -> static shape of every tensor whose shape inference knows all dimensions."""
    inferred = shape_inference.infer_shapes(model)
    out = {}
    g = inferred.graph
    for vi in list(g.value_info) + list(g.input) + list(g.output):
        t = vi.type.tensor_type
        if not t.HasField("shape"):
            continue
        dims = [d.dim_value if d.HasField("dim_value") else None for d in t.shape.dim]
        if all(d is not None and d > 0 for d in dims) or (len(dims) == 0 and t.HasField("shape")):
            out[vi.name] = dims
    return out


def fold_constants(model, max_rounds=30):
    """Evaluates constant subgraphs (including Shape of statically shaped tensors) until none is left."""
    g = model.graph
    for _ in range(max_rounds):
        shapes = static_shapes(model)
        consts = {i.name: numpy_helper.to_array(i) for i in g.initializer}
        keep, changed = [], False
        for n in g.node:
            ins = [i for i in n.input]
            value = None
            if n.op_type == "Constant":
                value = [numpy_helper.to_array(attr(n, "value"))] if attr(n, "value") is not None else None
            elif n.op_type == "Shape" and ins[0] in shapes:
                s = np.array(shapes[ins[0]], np.int64)
                start, end = attr(n, "start", 0), attr(n, "end", None)
                value = [s[start:end]]
            elif n.op_type in EVAL and ins and all((i == "" or i in consts) for i in ins):
                args = [consts[i] if i else None for i in ins]
                while args and args[-1] is None:
                    args.pop()
                try:
                    r = EVAL[n.op_type](n, *args)
                    value = [np.asarray(r)]
                except Exception:  # leave it to the runtime
                    value = None
            if value is not None and len(value) == len(n.output):
                for name, v in zip(n.output, value):
                    consts[name] = v
                    g.initializer.append(numpy_helper.from_array(np.ascontiguousarray(v), name))
                changed = True
            else:
                keep.append(n)
        del g.node[:]
        g.node.extend(keep)
        if not changed:
            break
    prune(model, [o.name for o in g.output])
    return model


def prune(model, outputs):
    """Keeps only the nodes (and initializers) the given outputs depend on."""
    g = model.graph
    producer = {o: n for n in g.node for o in n.output}
    needed, stack, used = set(), list(outputs), set()
    while stack:
        t = stack.pop()
        if t in used:
            continue
        used.add(t)
        n = producer.get(t)
        if n is not None and id(n) not in needed:
            needed.add(id(n))
            stack.extend(i for i in n.input if i)
    nodes = [n for n in g.node if id(n) in needed]
    del g.node[:]
    g.node.extend(nodes)
    inits = [i for i in g.initializer if i.name in used]
    # keep one initializer per name (folding may add a name twice across rounds)
    seen, uniq = set(), []
    for i in inits:
        if i.name not in seen:
            seen.add(i.name)
            uniq.append(i)
    del g.initializer[:]
    g.initializer.extend(uniq)
    vis = [v for v in g.value_info if v.name in used]
    del g.value_info[:]
    g.value_info.extend(vis)


def set_static_input(model, h, w):
    inp = [i for i in model.graph.input if i.name not in {x.name for x in model.graph.initializer}][0]
    dims = inp.type.tensor_type.shape.dim
    if len(dims) != 4:
        raise SystemExit(f"input {inp.name} is not 4-D")
    for d, v in zip(dims, (1, 3, h, w)):
        d.Clear()
        d.dim_value = v
    # outputs may carry symbolic dims that no longer hold
    for o in model.graph.output:
        for d in o.type.tensor_type.shape.dim:
            if not d.HasField("dim_value"):
                d.Clear()
    return inp.name


def input_size(model, imgsz_arg):
    if imgsz_arg:
        h, w = (int(v) for v in imgsz_arg.split(","))
        return h, w
    inp = model.graph.input[0]
    dims = [d.dim_value if d.HasField("dim_value") else 0 for d in inp.type.tensor_type.shape.dim]
    if len(dims) == 4 and dims[2] > 0 and dims[3] > 0:
        return dims[2], dims[3]
    md = {p.key: p.value for p in model.metadata_props}
    if "imgsz" in md:
        v = ast.literal_eval(md["imgsz"])
        return (int(v[0]), int(v[1])) if isinstance(v, (list, tuple)) else (int(v), int(v))
    raise SystemExit("input size unknown: pass --imgsz H,W")


def find_head_maps(model, h, w, nc):
    """The per-level Concat outputs [1, 64 + nc, h/s, w/s] the final output depends on, finest first."""
    shapes = static_shapes(model)
    producer = {o: n for n in model.graph.node for o in n.output}
    ancestors, stack = set(), [o.name for o in model.graph.output]
    while stack:
        t = stack.pop()
        if t in ancestors:
            continue
        ancestors.add(t)
        if t in producer:
            stack.extend(i for i in producer[t].input if i)
    found = {}
    for n in model.graph.node:
        if n.op_type != "Concat" or attr(n, "axis") not in (1, -3):
            continue
        out = n.output[0]
        s = shapes.get(out)
        if out not in ancestors or s is None or len(s) != 4:
            continue
        if nc is not None and s[1] != 4 * REG_MAX + nc:
            continue
        if nc is None and s[1] <= 4 * REG_MAX:
            continue
        for stride in LEVEL_STRIDES:
            if s[2] == h // stride and s[3] == w // stride:
                found.setdefault(stride, []).append((out, s))
    if len(found) < 2:
        raise SystemExit(f"head Concats [1, 64+nc, H/s, W/s] found at strides {sorted(found) or 'none'} of {LEVEL_STRIDES}, "
                         f"for the {w}x{h} input: is this an Ultralytics detection export?")
    # The last one in topological order at each grid is the head's box+cls concat.
    maps = [found[stride][-1] for stride in sorted(found)]
    if len({m[1][1] for m in maps}) != 1:
        raise SystemExit(f"head maps disagree on channel count: {maps}")
    return maps


def convert(src, dst, imgsz=None, names=None):
    model = onnx.load(src)
    md = {p.key: p.value for p in model.metadata_props}
    nc = None
    if names:
        nc = len(names)
    elif "names" in md:
        nc = len(ast.literal_eval(md["names"]))
    h, w = input_size(model, imgsz)
    set_static_input(model, h, w)
    fold_constants(model)
    maps = find_head_maps(model, h, w, nc)
    g = model.graph
    del g.output[:]
    for name, shape in maps:
        g.output.append(helper.make_tensor_value_info(name, onnx.TensorProto.FLOAT, shape))
    prune(model, [m[0] for m in maps])
    fold_constants(model)
    # Identity nodes on initializers trip OpenCV 4.6's importer
    sys.path.insert(0, __file__.rsplit("/", 1)[0])
    from rwdet.onnx_utils import strip_identity
    strip_identity(model)
    md.update({"roadwork_layout": "raw", "roadwork_converted_from": "ultralytics decoded export", "imgsz": str([h, w])})
    if names:
        md["names"] = str({i: n for i, n in enumerate(names)})
    del model.metadata_props[:]
    for k, v in md.items():
        p = model.metadata_props.add()
        p.key, p.value = k, v
    onnx.checker.check_model(model)
    onnx.save(model, dst)
    return [m[1] for m in maps]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("src", help="Ultralytics detection export (.onnx)")
    ap.add_argument("dst", help="output: raw head-map ONNX")
    ap.add_argument("--imgsz", help="input H,W when the export is dynamic (default: from the file or metadata)")
    ap.add_argument("--names", help="comma-separated class names (default: the metadata's)")
    a = ap.parse_args()
    shapes = convert(a.src, a.dst, a.imgsz, a.names.split(",") if a.names else None)
    print(f"{a.dst}: outputs {shapes}")


if __name__ == "__main__":
    main()
