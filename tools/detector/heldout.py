#!/usr/bin/python3
"""Renders the held-out evaluation sets of the embedded detector (seed 99, never used in training):

    /usr/bin/python3 tools/detector/heldout.py --sim build/bin/roadwork-sim --out /tmp/heldout
    build/bin/roadwork eval-detector --data /tmp/heldout/sites_unseen --data /tmp/heldout/traps_unseen --out out/eval-detector/unseen
    build/bin/roadwork eval-detector --data /tmp/heldout/sites_seen --data /tmp/heldout/traps_seen --out out/eval-detector/seen

sites_unseen / traps_unseen: the scenarios train.py holds out (never rendered for training);
sites_seen / traps_seen: the training scenarios at this new seed (layouts, lighting, scenery and
distractors all differ from the training renders at seed 11).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.render import RenderQueue  # noqa: E402
from train import HELDOUT_SEED, HOLDOUT, ROOT, THREADS, log, render_split, suite  # noqa: E402

SITES = f"--speeds 50,80 --every 6 --seed {HELDOUT_SEED} --size full --background-fraction 0.6"
TRAPS = f"--speeds 50,80 --every 8 --seed {HELDOUT_SEED} --size full"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", required=True, help="roadwork-sim executable")
    ap.add_argument("--out", required=True)
    ap.add_argument("--scenario-dir", default=os.path.join(ROOT, "scenarios"))
    ap.add_argument("--render-jobs", type=int, default=THREADS, help="renders run side by side")
    a = ap.parse_args()
    q = RenderQueue(a.sim, a.render_jobs, log)
    for held_out, tag in ((True, "unseen"), (False, "seen")):
        render_split(q, os.path.join(a.out, "sites_" + tag), os.path.join(a.out, "traps_" + tag),
                     suite(a.scenario_dir, set(HOLDOUT), held_out), SITES, TRAPS)
    q.run()


if __name__ == "__main__":
    main()
