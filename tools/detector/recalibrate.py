#!/usr/bin/python3
"""Fits the score calibration of trained weights again, on other calibration renders, without
training: the fit folded into <run>/final.pt is taken out (rwdet/calibrate.py undo), the
calibration sets are rendered into --work as train.py renders them, and the new fit is folded in
and exported. On the renders train.py used it gives train.py's fits and thresholds again.

    /usr/bin/python3 tools/detector/recalibrate.py /tmp/roadwork-train/final.pt --sim build/bin/roadwork-sim \\
        --work /tmp/recal --out /tmp/recal/models --per-class-calibration --calib-seeds 31,37
"""
import argparse
import json
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.calibrate import calibrate, folded, undo  # noqa: E402
from rwdet.export import export_all, load_checkpoint, save_checkpoint  # noqa: E402
from rwdet.render import RenderQueue  # noqa: E402
from train import (HOLDOUT, ROOT, THREADS, add_calibration_args, calibration_seeds, fit_options, log,  # noqa: E402
                   render_calibration, suite)


def folded_calibration(checkpoint, ck):
    """The calibration report of the weights: in the checkpoint (train.py, finalize.py) or, for runs
    from before it was kept there, in the training_summary.json beside it."""
    if ck.get("calibration"):
        return ck["calibration"]
    summary = os.path.join(os.path.dirname(os.path.abspath(checkpoint)), "training_summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            info = json.load(f).get("calibration")
        if info:
            return info
    raise SystemExit(f"{checkpoint}: no calibration report in the checkpoint or in {summary}; "
                     "give --uncalibrated if these weights were never calibrated")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint", help="final.pt of a training run (calibrated weights)")
    ap.add_argument("--sim", required=True, help="roadwork-sim executable used to render the calibration sets")
    ap.add_argument("--work", required=True, help="folder for the calibration renders and the new final.pt")
    ap.add_argument("--out", required=True, help="where the exported model goes")
    ap.add_argument("--stem", default="roadwork_yolo")
    ap.add_argument("--scenario-dir", default=os.path.join(ROOT, "scenarios"), help="the scenario suite")
    ap.add_argument("--holdout", default=",".join(HOLDOUT), help="scenarios (names) left out, as in train.py")
    ap.add_argument("--uncalibrated", action="store_true", help="the weights carry no fit (train.py --no-calibration)")
    ap.add_argument("--ultralytics-style", action="store_true", help="also write the Ultralytics head graph")
    ap.add_argument("--render-jobs", type=int, default=THREADS, help="renders run side by side")
    add_calibration_args(ap)
    a = ap.parse_args()
    calibration_seeds(a)
    if not os.path.isfile(a.checkpoint):
        raise SystemExit(f"{a.checkpoint}: no such checkpoint")
    if os.path.realpath(os.path.dirname(os.path.abspath(a.checkpoint))) == os.path.realpath(a.work):
        raise SystemExit(f"--work {a.work}: give another folder than the run's own, whose calibration renders and "
                         "final.pt this would overwrite")
    torch.set_num_threads(2)
    model, ck = load_checkpoint(a.checkpoint)
    if not a.uncalibrated:
        undo(model, folded(folded_calibration(a.checkpoint, ck), ck["names"]))
    os.makedirs(a.work, exist_ok=True)
    holdout = set(filter(None, a.holdout.split(",")))
    q = RenderQueue(a.sim, a.render_jobs, log)
    dirs = render_calibration(q, a.work, suite(a.scenario_dir, holdout, False), a)
    q.run()
    model, info = calibrate(model, dirs, log, names=ck["names"], **fit_options(a))
    if info is None:
        raise SystemExit("calibration failed: too few boxes on the calibration renders")
    written = export_all(model, a.out, a.stem, names=ck["names"], ultralytics_style=a.ultralytics_style)
    save_checkpoint(os.path.join(a.work, "final.pt"), model, ck["names"],
                    {"calibration": info, "from": os.path.abspath(a.checkpoint), "args": vars(a)})
    log("wrote " + ", ".join(written.values()))


if __name__ == "__main__":
    main()
