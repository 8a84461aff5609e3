"""What Debian 12's OpenCV 4.6 DNN cannot run, or runs wrongly, in ONNX detection graphs, and the
equivalent graphs it runs right.

Measured here (tests/detector/python/test_byo_yolo.py holds the minimal cases):

* A MatMul of two computed tensors followed by an op that OpenCV treats as an activation (Mul or
  Div by a constant, Add or Sub of a constant, ReLU, Sigmoid, ...) loses that op: OpenCV fuses it
  into the MatMul layer, whose two-input path never applies a fused activation. YOLO11's C2PSA
  attention, `(q^T @ k) * scale` before its Softmax, is such a case; the result is off by the
  whole scale (1/0.177 = 5.66 times the logits). The same op after a Reshape, or a Softmax right
  after the MatMul, is computed right.
* Quantized graphs (QuantizeLinear, MatMulInteger, ...) do not import: 4.6 runs float graphs.
"""
import numpy as np
from onnx import helper, numpy_helper

# Ops that mark an int8 / quantized export.
QUANTIZED_OPS = {"QuantizeLinear", "DequantizeLinear", "DynamicQuantizeLinear", "MatMulInteger", "ConvInteger",
                 "QLinearConv", "QLinearMatMul", "QLinearAdd", "QLinearMul", "QLinearSigmoid",
                 "QLinearConcat", "QLinearAveragePool", "QLinearGlobalAveragePool", "QLinearLeakyRelu"}

# Ops the YOLO graphs need that OpenCV 4.6's ONNX importer handles (checked by importing them).
# Anything else in a converted graph is named when the import fails.
KNOWN_OPS = {"Conv", "Relu", "LeakyRelu", "Sigmoid", "Mul", "Add", "Sub", "Div", "Concat", "Split", "Slice",
             "Reshape", "Transpose", "Softmax", "MatMul", "MaxPool", "AveragePool", "GlobalAveragePool", "Resize",
             "Upsample", "Constant", "Flatten", "Gemm", "Identity", "Clip", "Tanh", "HardSigmoid", "HardSwish",
             "Pow", "Sqrt", "Exp", "Abs", "Neg", "Squeeze", "Unsqueeze", "Cast", "Gather", "Shape", "BatchNormalization",
             "Pad", "Expand", "ReduceMean", "ReduceMax", "ReduceSum", "ConvTranspose", "Elu", "PRelu"}

# Ops OpenCV may fuse into the layer before them as its activation.
_UNARY_FUSABLE = {"Relu", "LeakyRelu", "Sigmoid", "Tanh", "Clip", "Elu", "HardSigmoid", "HardSwish", "Exp", "Abs",
                  "Sqrt", "Neg", "Floor", "Ceil", "Log", "Softplus", "Mish", "PRelu"}
_BINARY_FUSABLE = {"Mul", "Div", "Add", "Sub", "Pow"}


def quantized_ops(model):
    return sorted({n.op_type for n in model.graph.node if n.op_type in QUANTIZED_OPS})


def unknown_ops(model):
    return sorted({(n.domain + "::" if n.domain not in ("", "ai.onnx") else "") + n.op_type
                   for n in model.graph.node if n.op_type not in KNOWN_OPS or n.domain not in ("", "ai.onnx")})


def _constants(model):
    """Names of initializers and Constant outputs -> their arrays."""
    out = {i.name: numpy_helper.to_array(i) for i in model.graph.initializer}
    for n in model.graph.node:
        if n.op_type == "Constant":
            for a in n.attribute:
                if a.name == "value":
                    out[n.output[0]] = numpy_helper.to_array(a.t)
    return out


def _matmul_activations(model):
    """(MatMul node, consumers that OpenCV would fuse into it and then drop) for every MatMul of two
    computed tensors."""
    g = model.graph
    consts = _constants(model)
    consumers = {}
    for n in g.node:
        for i in n.input:
            consumers.setdefault(i, []).append(n)
    found = []
    for n in g.node:
        if n.op_type != "MatMul" or any(i in consts for i in n.input):
            continue
        fused = []
        for c in consumers.get(n.output[0], []):
            others = [i for i in c.input if i != n.output[0]]
            if c.op_type in _UNARY_FUSABLE and all(i in consts or not i for i in others):
                fused.append(c)
            elif c.op_type in _BINARY_FUSABLE and others and all(i in consts for i in others):
                fused.append(c)
        if fused:
            found.append((n, fused))
    return found


def wrongly_computed(model):
    """Descriptions of the constructs in the graph that OpenCV 4.6 computes wrongly."""
    return [f"MatMul '{mm.name or mm.output[0]}' (two computed inputs) followed by {c.op_type} '{c.name or c.output[0]}'"
            for mm, fused in _matmul_activations(model) for c in fused]


def rewrite(model, static_shapes):
    """Rewrites the wrongly computed constructs into equivalent ones; returns what it did, one line
    each. `static_shapes`: tensor name -> shape, for the reshapes it inserts."""
    g = model.graph
    consts = _constants(model)
    done = []
    for mm, fused in _matmul_activations(model):
        out = mm.output[0]
        single = len([n for n in g.node if out in n.input]) == 1 and out not in {o.name for o in g.output}
        c = fused[0]
        scale_name = next((i for i in c.input if i != out), None)
        scale = consts.get(scale_name)
        if (single and len(fused) == 1 and (c.op_type == "Mul" or (c.op_type == "Div" and c.input[0] == out))
                and scale is not None and scale.size == 1):
            # (A @ B) * s == (A * s) @ B: the scale moves onto the first operand, and the MatMul takes
            # over the scaled op's output name, so nothing after it changes.
            a = mm.input[0]
            scaled = a + "/scaled_for_opencv46"
            pos = list(g.node).index(mm)
            g.node.insert(pos, helper.make_node(c.op_type, [a, scale_name], [scaled],  # A * s or A / s
                                                name=(c.name or scaled) + "/moved"))
            mm.input[0] = scaled
            mm.output[0] = c.output[0]
            g.node.remove(c)
            done.append(f"{c.op_type} '{c.name}' by {float(scale.flatten()[0]):.6g} after MatMul '{mm.name}' "
                        f"moved onto its first operand")
            continue
        shape = static_shapes.get(out)
        if shape is None:
            raise ValueError(f"MatMul '{mm.name}': its output has no static shape, so the {c.op_type} after it "
                             "cannot be kept from OpenCV's fusion")
        # A Reshape to the same shape keeps OpenCV from fusing the op into the MatMul.
        shape_name = out + "/shape_for_opencv46"
        barrier = out + "/unfused_for_opencv46"
        g.initializer.append(numpy_helper.from_array(np.array(shape, np.int64), shape_name))
        pos = list(g.node).index(mm)
        g.node.insert(pos + 1, helper.make_node("Reshape", [out, shape_name], [barrier], name=barrier))
        for f in fused:
            for k, i in enumerate(f.input):
                if i == out:
                    f.input[k] = barrier
        done.append(f"a same-shape Reshape after MatMul '{mm.name}' keeps "
                    f"{', '.join(f.op_type for f in fused)} from being fused into it")
    return done
