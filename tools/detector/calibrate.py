#!/usr/bin/python3
"""Score calibration of a training checkpoint (train.py runs it by itself; this is for a
checkpoint trained with --no-calibration or for re-fitting):

    /usr/bin/python3 tools/detector/calibrate.py final.pt --data calib_dir [more dirs] --out calibrated.pt
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.calibrate import calibrate  # noqa: E402
from rwdet.export import load_checkpoint, save_checkpoint  # noqa: E402
from train import THRESHOLDS, confidence_level  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--data", nargs="+", required=True, help="rendered sets (render-dataset output) not used for training")
    ap.add_argument("--out", required=True)
    ap.add_argument("--per-class", action="store_true", help="one fit per class instead of one for all")
    ap.add_argument("--precision", type=float, default=0.0,
                    help="precision the class thresholds keep on these sets (0: off; rwdet/calibrate.py precision_floor)")
    ap.add_argument("--confidence", type=confidence_level, default=0.0,
                    help="with --precision: the lower bound of the kept boxes' precision at this confidence must "
                         "reach it (0: the precision seen)")
    a = ap.parse_args()
    import torch
    torch.set_num_threads(2)
    model, ck = load_checkpoint(a.checkpoint)
    model, info = calibrate(model, a.data, names=ck["names"], per_class=a.per_class, thresholds=THRESHOLDS,
                            precision=a.precision or None, confidence=a.confidence)
    save_checkpoint(a.out, model, ck["names"], {"calibration": info})


if __name__ == "__main__":
    main()
