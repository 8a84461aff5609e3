"""Export of one set of weights to every form the detector plugins read."""
import copy
import os

import onnx
import torch

from .decode import OpenCVDecoded, UltralyticsDecoded
from .model import ACT, CLASS_NAMES, STRIDES, RoadworkYolo
from .onnx_utils import set_metadata, strip_identity

OPSET = 12


class RawMaps(torch.nn.Module):
    """The three head maps [1, 4*16+nc, H, W], finest stride first."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, x):
        a, b, c = self.model(x)
        return a, b, c


def load_checkpoint(path):
    ck = torch.load(path, map_location="cpu")
    # Checkpoints from before the choice of level sets have no "strides": they are 8/16/32; from
    # before the choice of activation no "act": SiLU.
    model = RoadworkYolo(nc=len(ck["names"]), width=tuple(ck["width"]), head=tuple(ck["head"]),
                         strides=tuple(ck.get("strides", STRIDES)), act=ck.get("act", ACT))
    model.load_state_dict(ck["state_dict"])
    return model.eval(), ck


def save_checkpoint(path, model, names, extra=None):
    ck = {"state_dict": model.state_dict(), "names": list(names), "width": list(model.width),
          "head": list(model.head_width),
          "strides": list(model.strides), "act": model.act}
    ck.update(extra or {})
    tmp = path + ".tmp"
    torch.save(ck, tmp)
    os.replace(tmp, path)


def metadata(names, input_hw, layout, extra=None, strides=STRIDES):
    md = {
        "description": "roadwork detector (barrier, traffic cone, vertical panels), trained on simulator renders",
        "author": "roadwork project",
        "task": "detect",
        "stride": str(max(strides)),
        "batch": "1",
        "imgsz": str(list(input_hw)),
        "names": str({i: n for i, n in enumerate(names)}),
        "roadwork_layout": layout,
        "reg_max": "16",
    }
    md.update(extra or {})
    return md


def _onnx_export(module, path, input_hw, output_names, md, dynamic=False):
    x = torch.zeros(1, 3, *input_hw)
    tmp = path + ".tmp"
    kw = {}
    if dynamic:
        kw["dynamic_axes"] = {"images": {0: "batch"}, output_names[0]: {0: "batch"}}
    torch.onnx.export(module, x, tmp, opset_version=OPSET, input_names=["images"],
                      output_names=output_names, do_constant_folding=True, **kw)
    m = onnx.load(tmp)
    strip_identity(m)
    set_metadata(m, md)
    m.producer_name = "roadwork"
    onnx.checker.check_model(m)
    onnx.save(m, tmp)
    os.replace(tmp, path)
    return path


def export_all(model, out_dir, stem, input_hw=(352, 640), names=CLASS_NAMES, ultralytics_style=False,
               torchscript=True, extra_md=None):
    """Writes <stem>.onnx (decoded [1, 4+nc, N], OpenCV-friendly), <stem>_raw.onnx (three raw
    maps), <stem>.torchscript.pt (raw maps), and with ultralytics_style <stem>_ultralytics.onnx
    (the Ultralytics Detect head graph, which OpenCV 4.6 cannot run before conversion)."""
    os.makedirs(out_dir, exist_ok=True)
    m = copy.deepcopy(model).eval().fuse()
    written = {}
    maps = [f"p{s.bit_length() - 1}" for s in m.strides]  # p3 for stride 8, as Ultralytics names levels

    def md(layout):
        return metadata(names, input_hw, layout, extra_md, m.strides)
    with torch.no_grad():
        written["decoded"] = _onnx_export(OpenCVDecoded(m, input_hw), os.path.join(out_dir, stem + ".onnx"),
                                          input_hw, ["output0"], md("decoded"))
        written["raw"] = _onnx_export(RawMaps(m), os.path.join(out_dir, stem + "_raw.onnx"), input_hw, maps, md("raw"))
        if ultralytics_style:
            written["ultralytics"] = _onnx_export(
                UltralyticsDecoded(m, input_hw), os.path.join(out_dir, stem + "_ultralytics.onnx"), input_hw,
                ["output0"], md("ultralytics"), dynamic=True)
        if torchscript:
            ts = torch.jit.trace(RawMaps(m), torch.zeros(1, 3, *input_hw), check_trace=False)
            path = os.path.join(out_dir, stem + ".torchscript.pt")
            files = {"names": str({i: n for i, n in enumerate(names)}), "imgsz": str(list(input_hw))}
            ts.save(path + ".tmp", _extra_files=files)
            os.replace(path + ".tmp", path)
            written["torchscript"] = path
    return written


def main():
    import argparse
    ap = argparse.ArgumentParser(description="Export a training checkpoint to ONNX (decoded + raw) and TorchScript.")
    ap.add_argument("checkpoint")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--stem", default="roadwork_yolo")
    ap.add_argument("--imgsz", default="352,640", help="input H,W")
    ap.add_argument("--ultralytics-style", action="store_true",
                    help="also write <stem>_ultralytics.onnx, the Ultralytics head graph")
    ap.add_argument("--no-torchscript", action="store_true")
    a = ap.parse_args()
    model, ck = load_checkpoint(a.checkpoint)
    hw = tuple(int(v) for v in a.imgsz.split(","))
    for k, v in export_all(model, a.out, a.stem, hw, ck["names"], a.ultralytics_style, not a.no_torchscript).items():
        print(f"{k}: {v}")


if __name__ == "__main__":
    main()
