#!/usr/bin/python3
"""Writes a YOLOv8 or YOLO11 detection network of a given scale (rwdet/yolo_family.py, random
weights) as Ultralytics' `yolo export format=onnx opset=12` does: the decoded output
[1, 4 + nc, N] through the Detect head's own graph, a static input, the metadata keys it writes.
The conformance tests and the benchmarks use it to stand in for a team's own export.

    /usr/bin/python3 tools/detector/make_yolo_family.py --family yolo11 --scale m --out /tmp/y11m
      -> /tmp/y11m/yolo11m.onnx, and with --torchscript yolo11m.torchscript.pt (raw maps, LibTorch)

--reference BLOB... writes PyTorch's decoded output for each [1, 3, H, W] float32 input (raw
bytes, as the C++ tests write the plugin's own input blob) to BLOB.torch.f32: [4 + nc, N] float32.
"""
import argparse
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.decode import UltralyticsDecoded  # noqa: E402
from rwdet.export import RawMaps  # noqa: E402
from rwdet.model import CLASS_NAMES  # noqa: E402
from rwdet.onnx_utils import set_metadata  # noqa: E402
from rwdet.yolo_family import SCALES, build, count_parameters  # noqa: E402

OPSET = 12


def export(family, scale, out_dir, input_hw=(352, 640), names=CLASS_NAMES, seed=0, torchscript=False):
    """Writes <family><scale>.onnx (and .torchscript.pt); returns (paths, the decoded torch module)."""
    import onnx
    os.makedirs(out_dir, exist_ok=True)
    net = build(family, scale, len(names), seed, input_hw)
    decoded = UltralyticsDecoded(net, input_hw).eval()
    stem = os.path.join(out_dir, f"{family}{scale}")
    paths = {"onnx": stem + ".onnx"}
    x = torch.zeros(1, 3, *input_hw)
    with torch.no_grad():
        torch.onnx.export(decoded, x, paths["onnx"] + ".tmp", opset_version=OPSET, input_names=["images"],
                          output_names=["output0"], do_constant_folding=True)
    m = onnx.load(paths["onnx"] + ".tmp")
    set_metadata(m, {
        "description": f"{family}{scale} architecture with random weights (roadwork conformance network)",
        "author": "roadwork project", "version": "test", "task": "detect", "stride": "32", "batch": "1",
        "imgsz": str(list(input_hw)), "names": str({i: n for i, n in enumerate(names)}),
        "args": str({"batch": 1, "half": False, "int8": False, "dynamic": False, "opset": OPSET}),
    })
    onnx.save(m, paths["onnx"] + ".tmp")
    os.replace(paths["onnx"] + ".tmp", paths["onnx"])
    if torchscript:
        with torch.no_grad():
            ts = torch.jit.trace(RawMaps(net), x, check_trace=False)
        paths["torchscript"] = stem + ".torchscript.pt"
        ts.save(paths["torchscript"] + ".tmp", _extra_files={"names": str({i: n for i, n in enumerate(names)}),
                                                             "imgsz": str(list(input_hw))})
        os.replace(paths["torchscript"] + ".tmp", paths["torchscript"])
    return paths, decoded


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--family", choices=sorted(SCALES), required=True)
    ap.add_argument("--scale", default="n", help="n, s or m")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--imgsz", default="352,640", help="input H,W (352,640)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--torchscript", action="store_true", help="also write the raw-map TorchScript for LibTorch")
    ap.add_argument("--reference", metavar="BLOB", nargs="+", default=[],
                    help="raw float32 [1, 3, H, W] inputs: write PyTorch's output for each to BLOB.torch.f32")
    a = ap.parse_args()
    try:
        h, w = (int(v) for v in a.imgsz.split(","))
        if a.scale not in SCALES[a.family]:
            raise ValueError(f"scale '{a.scale}': expected one of {', '.join(SCALES[a.family])}")
    except ValueError as e:
        ap.error(str(e))
    paths, decoded = export(a.family, a.scale, a.out, (h, w), seed=a.seed, torchscript=a.torchscript)
    print(f"{paths['onnx']}: {count_parameters(decoded.model) / 1e6:.2f} M parameters")
    for blob in a.reference:
        x = np.fromfile(blob, np.float32)
        if x.size != 3 * h * w:
            ap.error(f"{blob}: {x.size} floats, expected 3 x {h} x {w}")
        with torch.no_grad():
            ref = decoded(torch.from_numpy(x.reshape(1, 3, h, w)))[0].numpy().astype(np.float32)
        ref.tofile(blob + ".torch.f32")
        print(f"{blob}.torch.f32: {list(ref.shape)}")


if __name__ == "__main__":
    main()
