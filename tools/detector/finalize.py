#!/usr/bin/python3
"""The last steps of train.py on a saved checkpoint (e.g. <work>/last.pt of an interrupted run):
BatchNorm statistics from full frames, score calibration, export of every form.

    /usr/bin/python3 tools/detector/finalize.py /tmp/roadwork-train/last.pt --work /tmp/roadwork-train --out models
"""
import argparse
import json
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.calibrate import calibrate  # noqa: E402
from rwdet.data import Dataset  # noqa: E402
from rwdet.export import export_all, load_checkpoint, save_checkpoint  # noqa: E402
from train import add_fit_args, calibration_dirs, fit_options, log, quick_eval, recalibrate_bn  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--work", required=True, help="the training folder (train/, val/ and the calibration sets calib*/)")
    ap.add_argument("--out", default="models")
    ap.add_argument("--stem", default="roadwork_yolo")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--ultralytics-style", action="store_true")
    add_fit_args(ap)
    a = ap.parse_args()
    torch.set_num_threads(2)
    rng = np.random.default_rng(a.seed)
    model, ck = load_checkpoint(a.checkpoint)
    calib = calibration_dirs(a.work)
    # BN statistics from full frames of the training scenarios (the calibration renders)
    recalibrate_bn(model, Dataset(calib, log=log, every=3), rng)
    model, info = calibrate(model, calib, log, names=ck["names"], **fit_options(a))
    val_dir = os.path.join(a.work, "val")
    val = quick_eval(model, Dataset([val_dir], log=log), model.nc) if os.path.isdir(val_dir) else None
    if val:
        log("val: " + ", ".join(f"{k} P {v['precision']:.3f} R {v['recall']:.3f}" for k, v in val.items()))
    written = export_all(model, a.out, a.stem, names=ck["names"], ultralytics_style=a.ultralytics_style)
    save_checkpoint(os.path.join(a.work, "final.pt"), model, ck["names"], {"calibration": info, "from": a.checkpoint,
                                                                           "epoch": ck.get("epoch")})
    with open(os.path.join(a.work, "finalize_summary.json"), "w") as f:
        json.dump({"checkpoint": a.checkpoint, "epoch": ck.get("epoch"), "calibration": info, "val": val,
                   "files": written}, f, indent=1)
    log("wrote " + ", ".join(written.values()))


if __name__ == "__main__":
    main()
