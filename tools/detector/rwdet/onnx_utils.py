"""Small ONNX graph clean-ups shared by the export and conversion tools."""
import onnx


def strip_identity(model):
    """Removes Identity nodes (torch emits them for de-duplicated initializers); OpenCV 4.6
    rejects an Identity whose input is an initializer."""
    g = model.graph
    outputs = {o.name for o in g.output}
    rename = {}
    keep = []
    for n in g.node:
        if n.op_type == "Identity" and n.output[0] not in outputs:
            rename[n.output[0]] = n.input[0]
        else:
            keep.append(n)

    def resolve(name):
        while name in rename:
            name = rename[name]
        return name

    for n in keep:
        for i, name in enumerate(n.input):
            n.input[i] = resolve(name)
    del g.node[:]
    g.node.extend(keep)
    return model


def set_metadata(model, entries):
    """Replaces metadata_props with `entries` (dict of str -> str), as Ultralytics writes them."""
    del model.metadata_props[:]
    for k, v in entries.items():
        p = model.metadata_props.add()
        p.key, p.value = str(k), str(v)
    return model


def get_metadata(model):
    return {p.key: p.value for p in model.metadata_props}
