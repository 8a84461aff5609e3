#!/usr/bin/python3
"""Writes the small fixture models of tests/detector/data: one set of random (seeded) weights of a
narrow network exported in every form (decoded, raw, Ultralytics-style, TorchScript), the same
for the 4/8/16 level set (tiny_p2*: decoded, raw, Ultralytics-style), plus a model whose output
fits no YOLO layout. Class biases are set so that scores spread over 0..1 and
the layout comparisons see many candidates. (Untrained, the network scores large areas almost
identically, so the tests compare these fixtures box by box before NMS, where ties cannot
reorder anything, and compare whole detection lists on the trained model in models/.)"""
import argparse
import os
import sys

import onnx
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.export import export_all  # noqa: E402
from rwdet.model import RoadworkYolo  # noqa: E402
from rwdet.onnx_utils import set_metadata  # noqa: E402


class NotYolo(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.conv = torch.nn.Conv2d(3, 4, 3, 2)

    def forward(self, x):
        return self.conv(x).mean((2, 3))  # [1, 4]


def fixture(seed, strides):
    torch.manual_seed(seed)
    model = RoadworkYolo(width=(8, 16, 16, 24, 32), head=(16, 16), strides=strides)
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.1, 0.1)
                m.running_var.uniform_(0.5, 1.5)
        for h in model.heads:
            h.cls[-1].bias.data.uniform_(-1.0, 1.0)
    return model.eval()


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "..", "tests", "detector", "data"))
    a = ap.parse_args()
    md = {"description": "test fixture: random weights, not a detector"}
    files = export_all(fixture(1234, (8, 16, 32)), a.out, "tiny", (352, 640), ultralytics_style=True, extra_md=md)
    p2 = export_all(fixture(4321, (4, 8, 16)), a.out, "tiny_p2", (352, 640), ultralytics_style=True,
                    torchscript=False, extra_md=md)
    for k, v in list(files.items()) + list(p2.items()):
        print(k, v, os.path.getsize(v))
    # same weights, metadata naming 3 classes (class-count mismatch)
    m = onnx.load(files["decoded"])
    md = {p.key: p.value for p in m.metadata_props}
    md["names"] = "{0: 'barrier', 1: 'traffic_cone', 2: 'panel_pass_left'}"
    set_metadata(m, md)
    onnx.save(m, os.path.join(a.out, "tiny_names3.onnx"))
    torch.onnx.export(NotYolo(), torch.zeros(1, 3, 352, 640), os.path.join(a.out, "not_yolo.onnx"), opset_version=12,
                      input_names=["images"], output_names=["output0"])


if __name__ == "__main__":
    main()
