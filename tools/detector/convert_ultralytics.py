#!/usr/bin/python3
"""Turns a standard Ultralytics YOLOv8/YOLO11 detection ONNX export into the raw head-map form
that Debian's OpenCV 4.6 DNN runs right, keeping the metadata (names, imgsz, stride, ...), and
checks the result before it writes it:

    /usr/bin/python3 tools/detector/convert_ultralytics.py yolo11n.onnx yolo11n_raw.onnx \
        [--imgsz 352,640] [--images DIR_OR_FILE ...] [--torch yolo11n.torchscript]

1. refuses what cannot be made runnable (not an ONNX file, a quantized graph) with the reason,
2. fixes the input to a static [1, 3, H, W] (H, W from the file, --imgsz, or metadata `imgsz`),
3. constant-folds every shape computation (Shape -> Gather -> Concat -> Reshape chains, as in
   C2PSA attention and the Detect head) by evaluating them with numpy,
4. cuts the graph at the Detect head's per-level Concat outputs [1, 4*16 + nc, H/s, W/s]
   (s = 8, 16, 32 as a rule; 4 to 64 for the P2 and P6 variants), i.e. before the DFL decode
   whose 3-D Slice/Reshape OpenCV 4.6 cannot run,
5. rewrites what OpenCV 4.6 computes wrongly into equivalent graphs (rwdet/opencv46.py: the
   attention's scale after a MatMul of two computed tensors moves onto its first operand),
6. runs the result through OpenCV on sample inputs (--images, else synthetic pictures) and
   compares the decoded boxes with PyTorch (--torch) or with the source graph evaluated by
   numpy; beyond --box-tol px or --score-tol it names the first layer where they part, writes
   nothing and exits 3.

Exit status: 0 written and verified, 2 bad input or a graph it cannot convert, 3 verification
failed. The detector plugins decode the maps in C++ (docs/detector.md).
"""
import argparse
import ast
import os
import sys
import warnings

import numpy as np
import onnx
from google.protobuf.message import DecodeError
from onnx import helper, numpy_helper, shape_inference

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet import onnx_eval, opencv46, verify_onnx  # noqa: E402
from rwdet.onnx_utils import strip_identity  # noqa: E402

REG_MAX = 16
# Strides a Detect head level may have: 8/16/32 in the standard models, 4 in the P2 and 64 in the
# P6 variants.
LEVEL_STRIDES = (4, 8, 16, 32, 64)


attr = onnx_eval.attr


class ConversionError(Exception):
    """Bad input or a graph the converter cannot make runnable; the message says which and why."""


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


# Ops whose constant inputs are evaluated at conversion time: shape arithmetic and data movement,
# never the network's own layers on constant weights (Conv on an initializer stays a Conv).
FOLDABLE = {"Identity", "Gather", "Unsqueeze", "Squeeze", "Concat", "Cast", "Mul", "Add", "Sub", "Div", "Neg",
            "Abs", "Floor", "Ceil", "Sqrt", "Pow", "Min", "Max", "Equal", "Less", "Greater", "Not", "Where",
            "Slice", "Reshape", "Transpose", "ConstantOfShape", "Range", "Expand"}


def fold_constants(model, max_rounds=30):
    """Evaluates constant subgraphs (including Shape of statically shaped tensors) until none is left."""
    g = model.graph
    opset = onnx_eval.opset_of(model)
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
            elif n.op_type in FOLDABLE and ins and all((i == "" or i in consts) for i in ins):
                args = [consts[i] if i else None for i in ins]
                while args and args[-1] is None:
                    args.pop()
                try:
                    value = onnx_eval.evaluate_node(n, opset, args)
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
        raise ConversionError(f"input {inp.name} is not 4-D")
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
    raise ConversionError("input size unknown: pass --imgsz H,W")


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
    found = {}  # channel count -> stride -> [(name, shape)] in graph order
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
                found.setdefault(s[1], {}).setdefault(stride, []).append((out, s))
    # The head's levels share one channel count (64 + nc) over at least two strides; without nc
    # (no `names` metadata) a backbone Concat may share a grid, so the count whose Concats come
    # last in the graph wins. At each grid the last one is the head's box+cls concat.
    order = {n.output[0]: k for k, n in enumerate(model.graph.node)}
    groups = [g for g in found.values() if len(g) >= 2]
    if not groups:
        seen = sorted({st for g in found.values() for st in g})
        raise ConversionError(f"head Concats [1, 64+nc, H/s, W/s] found at strides {seen or 'none'} of {LEVEL_STRIDES}, "
                              f"for the {w}x{h} input: is this an Ultralytics detection export?")
    best = max(groups, key=lambda g: max(order[c[-1][0]] for c in g.values()))
    return [best[stride][-1] for stride in sorted(best)]


def load_source(path):
    """The ONNX model at `path`, or a ConversionError that says what the file is instead."""
    if not os.path.isfile(path):
        raise ConversionError(f"{path}: no such file")
    with open(path, "rb") as f:
        head = f.read(512)
    if not head:
        raise ConversionError(f"{path}: the file is empty")
    if head.startswith(b"PK\x03\x04") or head.startswith(b"\x80\x02") or head.startswith(b"\x80\x04"):
        raise ConversionError(f"{path}: a PyTorch file (checkpoint or TorchScript), not ONNX: export it first with "
                              "`yolo export model=FILE.pt format=onnx opset=12 imgsz=352,640`, then convert the .onnx "
                              "(the .pt can still be given as --torch for the check)")
    try:
        with warnings.catch_warnings(record=True) as caught:  # protobuf's "not all data was converted"
            warnings.simplefilter("always", RuntimeWarning)
            model = onnx.load(path)
        if any(issubclass(w.category, RuntimeWarning) for w in caught):
            raise ValueError(str(caught[0].message))
    except (DecodeError, ValueError) as e:
        raise ConversionError(f"{path}: not a valid ONNX file, truncated or not a protobuf ({e})") from None
    if model.ir_version <= 0 or not model.graph.node:
        raise ConversionError(f"{path}: not an ONNX model (no ir_version or an empty graph)")
    quant = opencv46.quantized_ops(model)
    if quant:
        raise ConversionError(f"{path}: a quantized (int8) graph ({', '.join(quant)}); OpenCV 4.6 DNN runs float "
                              "ONNX graphs only: export in float32 (leave out int8/quantization) and convert that")
    try:
        onnx.checker.check_model(model)
    except onnx.checker.ValidationError as e:
        first = str(e).strip().splitlines()[0][:300]
        raise ConversionError(f"{path}: the ONNX checker rejects the file, truncated or damaged? ({first})") from None
    return model


def convert_model(model, imgsz=None, names=None, log=print):
    """The converted model (raw head maps, rewritten for OpenCV 4.6), its (name, shape) maps, the
    class count and the input (h, w)."""
    md = {p.key: p.value for p in model.metadata_props}
    if md.get("roadwork_layout") == "raw" and "roadwork_converted_from" in md:
        raise ConversionError("this file is already converted (raw head maps): give it to the detector as it is")
    nc = None
    if names:
        nc = len(names)
    elif "names" in md:
        try:
            nc = len(ast.literal_eval(md["names"]))
        except (ValueError, SyntaxError):
            raise ConversionError(f"metadata 'names' is not a dict or list: {md['names'][:200]}") from None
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
    strip_identity(model)  # Identity nodes on initializers trip OpenCV 4.6's importer
    for line in opencv46.rewrite(model, static_shapes(model)):
        log(f"  rewritten for OpenCV 4.6: {line}")
    left = opencv46.wrongly_computed(model)
    if left:
        raise ConversionError("constructs OpenCV 4.6 computes wrongly are left after rewriting: " + "; ".join(left))
    md.update({"roadwork_layout": "raw", "roadwork_converted_from": "ultralytics decoded export", "imgsz": str([h, w])})
    if names:
        md["names"] = str({i: n for i, n in enumerate(names)})
    del model.metadata_props[:]
    for k, v in md.items():
        p = model.metadata_props.add()
        p.key, p.value = k, v
    onnx.checker.check_model(model)
    return model, maps, maps[0][1][1] - 4 * REG_MAX, (h, w)


def convert(src, dst, imgsz=None, names=None, images=(), torch_ref=None, verify=True, box_tol=0.1,
            score_tol=1e-3, log=print):
    """Converts `src`, checks it (unless verify is False) and writes `dst` atomically; returns the
    maps' shapes. Raises ConversionError for bad input, verify_onnx.VerificationError when OpenCV's
    results differ (nothing is written then)."""
    source = load_source(src)
    original = onnx.ModelProto()
    original.CopyFrom(source)
    model, maps, nc, (h, w) = convert_model(source, imgsz, names, log)
    if verify:
        try:
            reference = verify_onnx.TorchReference(torch_ref) if torch_ref else None
            inputs = verify_onnx.image_inputs(images, h, w) if images else verify_onnx.synthetic_inputs(h, w)
        except verify_onnx.VerificationError as e:  # a bad --torch or --images is bad input
            raise ConversionError(str(e)) from None
        if reference is None:
            set_static_input(original, h, w)
            reference = verify_onnx.OnnxReference(original)
        log(f"checking OpenCV's boxes against {reference.name} on {len(inputs)} input(s):")
        try:
            verify_onnx.verify(model, reference, inputs, (h, w), nc, box_tol, score_tol, log)
        except onnx_eval.UnsupportedOp as e:
            raise ConversionError(f"the numpy evaluator has no operator {e}: check against PyTorch with --torch, "
                                  "or skip the check with --no-verify") from None
    tmp = dst + ".tmp"
    onnx.save(model, tmp)
    os.replace(tmp, dst)
    return [m[1] for m in maps]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("src", help="Ultralytics detection export (.onnx)")
    ap.add_argument("dst", help="output: raw head-map ONNX")
    ap.add_argument("--imgsz", help="input H,W when the export is dynamic (default: from the file or metadata)")
    ap.add_argument("--names", help="comma-separated class names (default: the metadata's)")
    ap.add_argument("--images", nargs="+", default=[], metavar="PATH",
                    help="images (files or folders) to check on, letterboxed like the plugin; default: synthetic pictures")
    ap.add_argument("--torch", metavar="FILE", help="check against this network in PyTorch (TorchScript, or an "
                    "Ultralytics .pt where the ultralytics package is installed) instead of the ONNX graph itself")
    ap.add_argument("--box-tol", type=float, default=0.1, help="largest box difference accepted, input pixels (0.1)")
    ap.add_argument("--score-tol", type=float, default=1e-3, help="largest score difference accepted (0.001)")
    ap.add_argument("--no-verify", action="store_true", help="write without checking OpenCV's results")
    a = ap.parse_args(argv)
    try:
        shapes = convert(a.src, a.dst, a.imgsz, a.names.split(",") if a.names else None, a.images, a.torch,
                         not a.no_verify, a.box_tol, a.score_tol)
    except ConversionError as e:
        print(f"convert_ultralytics: {e}", file=sys.stderr)
        return 2
    except verify_onnx.VerificationError as e:
        print(f"convert_ultralytics: verification failed, {a.dst} not written: {e}", file=sys.stderr)
        return 3
    print(f"{a.dst}: outputs {shapes}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
