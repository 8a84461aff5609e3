#!/usr/bin/python3
"""Trains the embedded roadwork detector in one command, on CPU, with a fixed seed and a fixed
number of optimizer steps (a busy machine makes the run slower, never shorter).

    /usr/bin/python3 tools/detector/train.py --sim build/bin/roadwork-sim --work /tmp/rw-train --out models

1. renders the training set with `roadwork-sim render-dataset` (skipped with --data DIR...): the
   suite scenarios except the held-out ones, the drives without roadwork, random layouts
   (rwdet/layouts.py) for more barrier rows, curves and closures on either side, and more
   layouts all rendered at dusk and with rows of parked cars (the look-alikes of those drives),
   and with --parked-layouts N, N more with one site and rows of parked cars each; the validation
   and score-calibration sets are rendered in the same go, --render-jobs (2) renders at a time;
2. trains the small YOLO-style network (rwdet/model.py) with task-aligned assignment, CIoU + DFL
   loss, "don't care" regions on unlabelled roadwork objects, AdamW, cosine schedule over
   --steps and an EMA of the weights; <work>/resume.pt every 500 steps (--resume continues);
   with --photos, a --photo-share of every batch comes from real photographs in YOLO format
   (classes mapped by name, rwdet/photos.py), half of them with rendered barriers and panels
   pasted in (rwdet/composite.py); with --sim-to-real the training sets are rendered with
   --randomise and every window goes through the photometric domain randomisation
   (rwdet/photometric.py); --init starts from earlier weights (fine-tuning);
   with --mine-at F, after that fraction of the steps the boxes the EMA weights draw on nothing
   across the training set become hard negatives, and a quarter of each later batch is windows
   centred on them (off by default: it did not pay on these renders, models/README.md);
3. recomputes BatchNorm statistics on full frames, calibrates the scores (rwdet/calibrate.py) and
   exports the EMA weights as <stem>.onnx (decoded), <stem>_raw.onnx (raw maps) and
   <stem>.torchscript.pt into --out, with training_summary.json in --work.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet import omp_wait  # noqa: E402

# Spinning or sleeping OpenMP threads (rwdet/omp_wait.py), decided before torch loads; the tools
# that import this file for its helpers keep their own.
THREADS = 2
OMP_WAIT = None
if __name__ == "__main__":
    _threads = argparse.ArgumentParser(add_help=False)
    _threads.add_argument("--threads", type=int, default=THREADS)
    OMP_WAIT = omp_wait.apply(max(1, _threads.parse_known_args()[0].threads))

import copy  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from rwdet.calibrate import calibrate  # noqa: E402
from rwdet.composite import SpriteBank  # noqa: E402
from rwdet.data import DISTRACTOR, HARD, IGNORE, Augmenter, Dataset  # noqa: E402
from rwdet.export import export_all, load_checkpoint, save_checkpoint  # noqa: E402
from rwdet.layouts import write_layouts  # noqa: E402
from rwdet.loss import DetectionLoss  # noqa: E402
from rwdet.model import ACT, ACTIVATIONS, CLASS_NAMES, LEVEL_SETS, RoadworkYolo, count_parameters  # noqa: E402
from rwdet.photometric import Photometric  # noqa: E402
from rwdet.photos import held_out  # noqa: E402
from rwdet.predict import FALSE, HIT, frames, match, mine_false_positives, predict, to_tensor  # noqa: E402
from rwdet.render import RenderQueue  # noqa: E402

THRESHOLDS = (0.75, 0.70, 0.70, 0.70)
ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# Scenarios of the suite the model never sees in training (the evaluation's unseen drives).
HOLDOUT = ("left_lane_closure", "curve_barrier_closure", "intersection_blockage", "trap_red_white_posts")
# Variation seed of the held-out renders (heldout.py): no training or calibration render may use it.
HELDOUT_SEED = 99
# The training budget in optimizer steps, sized so that the whole command (rendering, training,
# calibration, export) takes at most an hour on 2 free cores (57.4 min measured, models/README.md).
STEPS = 6000
# Head levels (rwdet/model.py): 4,8,16 gives the elements of distant barrier rows anchor cells of
# their own, for about 1.6 times the cost of a step at 8,16,32 (models/README.md, "A stride-4 level").
LEVELS = "4,8,16"
# Leaky ReLU: the network runs in 0.65 times SiLU's time in OpenCV DNN (rwdet/model.py).
ACTIVATION = "leaky_relu"
# The drives without roadwork again at these seeds: more car colours on the parked-car trap, whose
# single cars the stride-4 weights trained without them confirmed as barriers (models/README.md).
MORE_TRAP_SEEDS = "12,13"
# Score calibration: per-class fits on four seeds' renders at 50 and 80 km/h, with a precision
# floor that the lower 95% bound of each class's precision must reach (models/README.md,
# "Training", "Calibration on more drives" and "A margin on the floor").
CALIB_SEEDS = "31,37,41,43"
CALIBRATION_PRECISION = 0.97
CALIBRATION_CONFIDENCE = 0.95
DESCRIPTION_WITH_PHOTOS = ("roadwork detector (barrier, traffic cone, vertical panels), trained on simulator renders "
                           "and real photographs: ")


def level_set(text):
    try:
        strides = tuple(int(v) for v in text.split(","))
    except ValueError:
        strides = None
    if strides not in LEVEL_SETS:
        raise argparse.ArgumentTypeError(f"'{text}': expected one of " + ", ".join(",".join(map(str, s)) for s in LEVEL_SETS))
    return strides


def has_sites(path):
    with open(path) as f:
        return any(line.startswith("sites:") for line in f)


def suite(scenario_dir, holdout, held_out):
    """Scenario files of the suite (those tagged `long` excluded), either the training part or the held-out part."""
    def tagged_long(path):
        with open(path) as f:
            return any(line.startswith("tags:") and "long" in line for line in f)
    names = sorted(f for f in os.listdir(scenario_dir)
                   if f.endswith(".yaml") and not tagged_long(os.path.join(scenario_dir, f)))
    keep = [f for f in names if (os.path.splitext(f)[0] in holdout) == held_out]
    return [os.path.join(scenario_dir, f) for f in keep]


def log(msg):
    print(time.strftime("%H:%M:%S"), msg, flush=True)


def render_layouts(q, work, name, count, seed, prefix, args, parked_rows=False, max_sites=3, clear_rows=False,
                   two_tone=False):
    """Writes `count` random layouts into <work>/<name> (kept for a later run) and queues their
    render into <work>/train_<name> on the RenderQueue q; returns that folder."""
    layout_dir, out = os.path.join(work, name), os.path.join(work, "train_" + name)
    if not os.path.exists(os.path.join(out, "dataset.yaml")):
        files = write_layouts(layout_dir, count, seed, validator(q.sim), log, prefix, parked_rows, max_sites,
                              clear_rows, two_tone)
    else:
        files = sorted(os.path.join(layout_dir, f) for f in os.listdir(layout_dir) if f.endswith(".yaml"))
    return q.add(out, ["--scenarios"] + files + args.split())


def render_split(q, sites_dir, traps_dir, scenarios, site_args, trap_args):
    """Queues the render of the scenarios with sites into sites_dir and of those without into
    traps_dir on the RenderQueue q, with their own arguments: render-dataset sizes the background
    share per drive from its labelled frames, which would keep none of a drive without roadwork.
    Returns the folders."""
    dirs = [q.add(sites_dir, ["--scenarios"] + [f for f in scenarios if has_sites(f)] + site_args.split())]
    traps = [f for f in scenarios if not has_sites(f)]
    if traps:
        dirs.append(q.add(traps_dir, ["--scenarios"] + traps + trap_args.split()))
    return dirs


def render_more_traps(q, work, scenarios, trap_args, seeds):
    """Queues the drives without roadwork again at each of `seeds` (comma separated) into
    <work>/traps_<seed>: the same roads and look-alikes with other car colours, light and
    scenery draws. Returns the folders."""
    traps = [f for f in scenarios if not has_sites(f)]
    seeds = parse_seeds(seeds, "--more-trap-seeds")
    if str(HELDOUT_SEED) in seeds:
        raise SystemExit(f"--more-trap-seeds: {HELDOUT_SEED} is the seed of the held-out renders (heldout.py)")
    return [q.add(os.path.join(work, f"traps_{seed}"), ["--scenarios"] + traps + trap_args.split() + ["--seed", seed])
            for seed in seeds if traps]


def add_calibration_args(ap):
    """The score-calibration options, shared with recalibrate.py."""
    ap.add_argument("--calib-seeds", default=CALIB_SEEDS,
                    help="variation seeds of the calibration renders, comma separated: one render of the training "
                         "scenarios per seed, each with its own scenery, light and jitter draws (the first into "
                         "<work>/calib and calib_traps, the others into calib_<seed> and calib_traps_<seed>)")
    ap.add_argument("--calib-render-args", default="--speeds 50,80 --every 9 --size full --background-fraction 0.6",
                    help="render-dataset arguments of the score-calibration set (training scenarios), "
                         "besides --scenarios and --seed")
    ap.add_argument("--calib-trap-render-args", default="--speeds 50,80 --every 12 --size full",
                    help="render-dataset arguments of the calibration frames of drives without roadwork")
    add_fit_args(ap)


def add_fit_args(ap):
    """How the calibration is fitted (shared with finalize.py, which renders nothing)."""
    ap.add_argument("--per-class-calibration", action=argparse.BooleanOptionalAction, default=True,
                    help="one calibration fit per class (default), or one for all (rwdet/calibrate.py)")
    ap.add_argument("--calibration-precision", type=float, default=CALIBRATION_PRECISION,
                    help="raise a class's calibrated threshold until the boxes it keeps on the calibration "
                         "renders have this precision (0: off; rwdet/calibrate.py precision_floor)")
    ap.add_argument("--calibration-confidence", type=confidence_level, default=CALIBRATION_CONFIDENCE,
                    help="with --calibration-precision: the lower bound of the kept boxes' precision at this "
                         "confidence must reach it, not the precision seen (0: the precision seen)")


def fit_options(a):
    """calibrate()'s fit options from the add_fit_args arguments."""
    return {"per_class": a.per_class_calibration, "thresholds": THRESHOLDS,
            "precision": a.calibration_precision or None, "confidence": a.calibration_confidence}


def confidence_level(text):
    """--calibration-confidence: 0 (off) or a level in (0.5, 1)."""
    try:
        v = float(text)
    except ValueError:
        v = None
    if v is None or not (v == 0 or 0.5 < v < 1):
        raise argparse.ArgumentTypeError(f"expected 0 (off) or a confidence between 0.5 and 1, got '{text}'")
    return v


def parse_seeds(text, option):
    """'31,37' -> ['31', '37']; a clear error for anything else or a seed given twice."""
    seeds = [s.strip() for s in text.split(",") if s.strip()]
    if not all(s.isdigit() for s in seeds):
        raise SystemExit(f"{option}: expected comma-separated integers, got '{text}'")
    if len(set(map(int, seeds))) != len(seeds):
        raise SystemExit(f"{option}: a seed given twice renders the same drives twice: '{text}'")
    return seeds


def calibration_seeds(a):
    seeds = parse_seeds(a.calib_seeds, "--calib-seeds")
    if not seeds:
        raise SystemExit(f"--calib-seeds: expected comma-separated integers, got '{a.calib_seeds}'")
    if str(HELDOUT_SEED) in seeds:
        raise SystemExit(f"--calib-seeds: {HELDOUT_SEED} is the seed of the held-out renders (heldout.py)")
    for name in ("calib_render_args", "calib_trap_render_args"):
        if "--seed" in getattr(a, name).split():
            raise SystemExit(f"--{name.replace('_', '-')}: give the seeds with --calib-seeds, not --seed")
    return seeds


def render_calibration(q, work, scenarios, a):
    """Queues the calibration sets on the RenderQueue q, one per seed of --calib-seeds; returns
    their folders."""
    dirs = []
    for i, seed in enumerate(calibration_seeds(a)):
        suffix = "" if i == 0 else f"_{seed}"
        dirs += render_split(q, os.path.join(work, "calib" + suffix), os.path.join(work, "calib_traps" + suffix),
                             scenarios, f"{a.calib_render_args} --seed {seed}", f"{a.calib_trap_render_args} --seed {seed}")
    return dirs


def calibration_dirs(work):
    """The calibration sets render_calibration wrote into work: the first seed's, then the others by seed."""
    found = []
    for n in os.listdir(work):
        m = re.fullmatch(r"calib(_traps)?(?:_(\d+))?", n)
        if m and os.path.isdir(os.path.join(work, n)):
            found.append(((-1 if m.group(2) is None else int(m.group(2))), m.group(1) is not None, n))
    return [os.path.join(work, n) for *_, n in sorted(found)]


class EMA:
    def __init__(self, model, decay=0.9995, tau=1000):
        self.model = copy.deepcopy(model).eval()
        self.decay, self.tau, self.updates = decay, tau, 0
        for p in self.model.parameters():
            p.requires_grad_(False)

    @torch.no_grad()
    def update(self, model):
        self.updates += 1
        d = self.decay * (1 - math.exp(-self.updates / self.tau))
        msd = model.state_dict()
        for k, v in self.model.state_dict().items():
            if v.dtype.is_floating_point:
                v.mul_(d).add_(msd[k].detach(), alpha=1 - d)
            else:
                v.copy_(msd[k])


def crop(img, lab, size, rng, object_bias=0.7, distractor_share=0.25, hard=False, whole_only=False):
    """A size=(w, h) window of the network-input-sized image, centred on something most of the
    time: objects keep their pixel scale while a step costs a fraction of a full frame. The
    centre is a random labelled object or, distractor_share of the time (always in a background
    frame), a random point of a look-alike distractor (rows of class -2): red cars and red/white
    posts are what false positives are made of, and a random window seldom holds one. With hard,
    the window is centred on one of the model's own false positives (rows of class -3)."""
    cw, ch = size
    h, w = img.shape[:2]
    objects = lab[lab[:, 0] >= 0] if len(lab) else lab
    distractors = lab[lab[:, 0] == DISTRACTOR] if len(lab) else lab
    negatives = lab[lab[:, 0] == HARD] if hard and len(lab) else lab[:0]
    use_distractor = len(distractors) and (not len(objects) or rng.random() < distractor_share)
    if len(negatives):
        d = negatives[int(rng.integers(len(negatives)))]
        cx = (d[1] + d[3]) / 2 + rng.uniform(-0.25, 0.25) * cw
        cy = (d[2] + d[4]) / 2 + rng.uniform(-0.25, 0.25) * ch
    elif (len(objects) or len(distractors)) and rng.random() < object_bias:
        if use_distractor:
            d = distractors[int(rng.integers(len(distractors)))]
            cx = rng.uniform(d[1], d[3]) + rng.uniform(-0.25, 0.25) * cw
            cy = rng.uniform(d[2], d[4]) + rng.uniform(-0.25, 0.25) * ch
        else:
            o = objects[int(rng.integers(len(objects)))]
            cx = (o[1] + o[3]) / 2 + rng.uniform(-0.4, 0.4) * cw
            cy = (o[2] + o[4]) / 2 + rng.uniform(-0.4, 0.4) * ch
    else:
        cx = cy = None
    if cx is None:
        x0, y0 = int(rng.integers(0, w - cw + 1)), int(rng.integers(0, h - ch + 1))
    else:
        x0 = int(np.clip(cx - cw / 2, 0, w - cw))
        y0 = int(np.clip(cy - ch / 2, 0, h - ch))
    out = img[y0:y0 + ch, x0:x0 + cw]
    if len(lab):
        lab = lab.copy()
        area = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
        lab[:, [1, 3]] = (lab[:, [1, 3]] - x0).clip(0, cw)
        lab[:, [2, 4]] = (lab[:, [2, 4]] - y0).clip(0, ch)
        kept = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
        real = (kept > 0.4 * area) & (lab[:, 3] - lab[:, 1] >= 1.5) & (lab[:, 4] - lab[:, 2] >= 2.5)
        if whole_only:
            # A photographed object cut by the window is one the evaluation never shows cut: don't
            # care rather than a lesson that a part of a cone is a cone.
            cut = (lab[:, 0] >= 0) & (kept > 0) & (kept < 0.9 * area)
            lab[cut, 0] = IGNORE
            real &= ~cut
        lab = lab[real | ((lab[:, 0] < 0) & (kept > 0))]
    return out, lab


class Mix:
    """What training windows of real photographs get besides the renders' augmentation: their own
    geometric augmentation (a wider scale range: photographed cones are up to 300 px tall at the
    input, a window 192), rendered sprites pasted on a share of them (rwdet/composite.py), and
    the photometric stage for every window (rwdet/photometric.py)."""

    def __init__(self, photo_aug=None, sprites=None, composite_share=0.0, photometric=None):
        self.photo_aug, self.sprites, self.composite_share, self.photometric = (
            photo_aug, sprites, composite_share, photometric)


def make_batch(ds, idx, aug, crop_size=None, rng=None, hard=0, mix=None):
    """Images [B, 3, H, W] in 0..1 (RGB) and per-image targets with ignore rows (class -1). The
    first `hard` images get windows centred on their hard negatives."""
    imgs, targets = [], []
    for k, j in enumerate(idx):
        img, lab = (ds.images[j], ds.targets(j, distractors=bool(crop_size)))
        photo = ds.photo[j] if mix else None
        if photo is not None and mix.sprites and len(mix.sprites) and rng.random() < mix.composite_share:
            img = img.copy()
            lab = mix.sprites.paste(img, lab, rng, int(rng.integers(1, 4)), photo)
        if aug:
            img, lab = (mix.photo_aug if photo is not None and mix.photo_aug else aug)(img, lab)
        if crop_size:
            img, lab = crop(img, lab, crop_size, rng, hard=k < hard, whole_only=photo is not None)
            lab = lab[lab[:, 0] >= IGNORE]  # distractors and hard negatives: background for the loss
        if mix and mix.photometric:
            img = mix.photometric(img)
        imgs.append(img)
        targets.append(torch.from_numpy(np.ascontiguousarray(lab)))
    return to_tensor(imgs), targets


def batches(ds, order, batch, aug, crop_size=None, rng=None):
    for i in range(0, len(order) - batch + 1, batch):
        yield make_batch(ds, order[i:i + batch], aug, crop_size, rng)


class Sampler:
    """Endless passes over the training set, each in a fresh seeded order; its state (order,
    position) goes into the resume checkpoint with the generator's."""

    def __init__(self, n, rng):
        self.n, self.rng, self.order, self.pos, self.passes = n, rng, None, n, 0

    def take(self, k):
        out = []
        while len(out) < k:
            if self.pos >= self.n:
                self.order, self.pos = self.rng.permutation(self.n), 0
                self.passes += 1
            t = min(k - len(out), self.n - self.pos)
            out += list(self.order[self.pos:self.pos + t])
            self.pos += t
        return out

    def state(self):
        return {"order": None if self.order is None else self.order.tolist(), "pos": self.pos, "passes": self.passes}

    def load(self, st):
        self.order = None if st["order"] is None else np.array(st["order"])
        self.pos, self.passes = st["pos"], st["passes"]


@torch.no_grad()
def recalibrate_bn(model, ds, rng, n_frames=128, batch=8):
    """BatchNorm statistics from whole frames: training saw crops centred on objects, inference
    sees full frames (mostly sky and road)."""
    bns = [m for m in model.modules() if isinstance(m, torch.nn.BatchNorm2d)]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    model.train()
    idx = rng.permutation(len(ds))[:n_frames]
    for x, _ in batches(ds, idx, batch, None):
        model(x)
    model.eval()
    log(f"batch-norm statistics recomputed on {len(idx)} full frames")


@torch.no_grad()
def quick_eval(model, ds, nc):
    """Per-class precision/recall at the class thresholds, IoU MATCH_IOU (a training-time indicator;
    the reference evaluation is roadwork-eval-detector)."""
    model.eval()
    tp, fp, fn = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    for idx, images in frames(ds):
        for j, (boxes, cls, _) in zip(idx, predict(model, images, THRESHOLDS[:nc])):
            status, used = match(boxes, cls, ds.labels[j], ds.ignores[j])
            np.add.at(tp, cls[status == HIT], 1)
            np.add.at(fp, cls[status == FALSE], 1)
            np.add.at(fn, ds.labels[j][~used, 0].astype(int), 1)
    res = {}
    for c in range(nc):
        res[CLASS_NAMES[c]] = {"precision": tp[c] / max(tp[c] + fp[c], 1), "recall": tp[c] / max(tp[c] + fn[c], 1),
                               "tp": int(tp[c]), "fp": int(fp[c]), "fn": int(fn[c])}
    return res


def mine(ema_model, ds, rng, min_score):
    """Hard negatives for the rest of the training: what a copy of the EMA weights (batch-norm
    statistics from full frames, as at inference) draws on nothing across the training set.
    Stored in ds.hard; returns the indices of the images that have any."""
    t = time.time()
    m = copy.deepcopy(ema_model)
    recalibrate_bn(m, ds, rng)
    ds.hard = mine_false_positives(m, ds, min_score)
    with_hard = [j for j, h in enumerate(ds.hard) if len(h)]
    log(f"hard negatives: {sum(len(h) for h in ds.hard)} boxes at score >= {min_score} "
        f"in {len(with_hard)} of {len(ds)} training images ({time.time() - t:.0f} s)")
    return with_hard


def validator(sim):
    def ok(path):
        r = subprocess.run([sim, "validate", path], capture_output=True, text=True)
        return r.returncode == 0
    return ok


def phase(name, t0, c0, timings):
    timings[name] = {"wall_s": round(time.time() - t0, 1), "cpu_s": round(time.process_time() - c0, 1)}
    return time.time(), time.process_time()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", help="roadwork-sim executable used to render the data")
    ap.add_argument("--work", default="/tmp/roadwork-train", help="folder for renders and checkpoints")
    ap.add_argument("--data", nargs="*", help="existing YOLO-format training folders (instead of rendering)")
    ap.add_argument("--val", nargs="*", help="existing validation folders (default: a rendered one)")
    ap.add_argument("--scenario-dir", default=os.path.join(ROOT, "scenarios"), help="the scenario suite")
    ap.add_argument("--holdout", default=",".join(HOLDOUT),
                    help="scenarios (names) never rendered for training: evaluation only")
    ap.add_argument("--render-args", default="--speeds 30,50,80 --every 4 --seed 11 --size full --background-fraction 0.6",
                    help="arguments for render-dataset (training set), besides --scenarios")
    ap.add_argument("--trap-render-args", default="--speeds 30,50,80 --every 5 --seed 11 --size full",
                    help="arguments for render-dataset for the drives without roadwork (all background frames)")
    ap.add_argument("--more-trap-seeds", default=MORE_TRAP_SEEDS,
                    help="render the drives without roadwork again at these seeds (comma separated), into "
                         "<work>/traps_<seed>: more car colours and light on the same roads ('' for none)")
    ap.add_argument("--layouts", type=int, default=48, help="random training layouts (rwdet/layouts.py; 0: none)")
    ap.add_argument("--layout-seed", type=int, default=7)
    ap.add_argument("--layout-render-args", default="--speeds 40,70 --every 7 --seed 13 --size full --background-fraction 0.6",
                    help="arguments for render-dataset of the random layouts")
    ap.add_argument("--dusk-layouts", type=int, default=20,
                    help="more random layouts, all rendered at dusk and with rows of parked cars at the kerb "
                         "(0: none): dark tree lines against an orange sky, which the stock sky mix (15%% dusk) "
                         "seldom shows, and car rears, which dusk panels are otherwise confused with")
    ap.add_argument("--dusk-layout-seed", type=int, default=8)
    ap.add_argument("--dusk-render-args",
                    default="--speeds 40,70 --every 7 --seed 17 --size full --background-fraction 0.6 --sky-weights 0,0,1",
                    help="arguments for render-dataset of the dusk layouts")
    ap.add_argument("--parked-layouts", type=int, default=0,
                    help="more random layouts, one site each and rows of parked cars at the kerb, rendered with "
                         "the stock sky mix (0: none; 16 measured with --strides 4,8,16 in models/README.md: "
                         "they did not stop parked cars being confirmed as barriers)")
    ap.add_argument("--parked-layout-seed", type=int, default=9)
    ap.add_argument("--parked-render-args",
                    default="--speeds 50,90 --every 7 --seed 19 --size full --background-fraction 0.6",
                    help="arguments for render-dataset of the parked-car layouts")
    ap.add_argument("--parked-two-tone", action="store_true",
                    help="the parked-car layouts' rows alternate red and white cars (rwdet/layouts.py): the edge "
                         "between the two bodies 40-50 m ahead looks like a barrier's stripes (measured with "
                         "--strides 4,8,16 in models/README.md: fewer parked cars confirmed, worse frames)")
    ap.add_argument("--photos", nargs="*", default=[],
                    help="YOLO-format folders of real photographs to mix in (a split folder with images/ and "
                         "labels/, its data.yaml in it or beside it: classes mapped onto the model's by name, "
                         "rwdet/photos.py); a folder the data.yaml names as val or test is refused")
    ap.add_argument("--photo-share", type=float, default=0.25,
                    help="share of each batch drawn from --photos (the rest from the renders)")
    ap.add_argument("--photo-scale", default="0.35,1.2",
                    help="scale range of the photographs' augmentation (renders: 0.75,1.5)")
    ap.add_argument("--composite-share", type=float, default=0.5,
                    help="share of the photograph windows that get 1-3 rendered barriers or panels pasted in "
                         "(rwdet/composite.py; needs renders with masks/: render-dataset --masks)")
    ap.add_argument("--photometric", type=float, default=None,
                    help="strength of the photometric randomisation of every window (rwdet/photometric.py; 0: off; "
                         "default 1 with --sim-to-real, else 0)")
    ap.add_argument("--sim-to-real", action="store_true",
                    help="the sim-to-real recipe measured in models/README.md (\"A sim-to-real run\"): the training "
                         "sets rendered with --randomise (the sets with barriers and panels also with --masks, for "
                         "the composites) and the photometric randomisation on; give --photos with it")
    ap.add_argument("--photo-calibration-share", type=float, default=0.1,
                    help="share of the --photos photographs (whole groups: a photograph and its augmented copies) "
                         "held out of the training for the score calibration, beside the calibration renders")
    ap.add_argument("--init", help="start from these weights (a final.pt or last.pt of an earlier run) instead of "
                                   "from scratch: the fine-tuning path")
    ap.add_argument("--ultralytics-style", action="store_true",
                    help="also export <stem>_ultralytics.onnx (the Ultralytics head graph, the fourth form)")
    add_calibration_args(ap)
    ap.add_argument("--no-calibration", action="store_true", help="skip the score calibration (rwdet/calibrate.py)")
    ap.add_argument("--val-render-args", default="--speeds 50 --every 7 --seed 23 --size full --background-fraction 0.6",
                    help="arguments for render-dataset (validation set: the held-out scenarios)")
    ap.add_argument("--out", default="models", help="where the exported model goes")
    ap.add_argument("--stem", default="roadwork_yolo")
    ap.add_argument("--steps", type=int, default=STEPS, help="optimizer steps (the training budget)")
    ap.add_argument("--strides", default=LEVELS, type=level_set, help="head levels: 4,8,16 or 8,16,32 (rwdet/model.py)")
    ap.add_argument("--act", default=ACTIVATION, choices=sorted(ACTIVATIONS),
                    help="activation after each convolution (rwdet/model.py: leaky_relu runs faster in OpenCV DNN)")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--crop", default="320,192", help="train on W,H windows of the input-sized frames ('' = full frames)")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--imgsz", default="352,640", help="network input H,W")
    ap.add_argument("--threads", type=int, default=THREADS)
    ap.add_argument("--render-jobs", type=int, default=THREADS,
                    help="renders run side by side (the simulator renders on one core)")
    ap.add_argument("--mine-at", type=float, default=0.0,
                    help="after this fraction of the steps (e.g. 0.7), mine the model's false positives on the "
                         "training set and centre --hard-share of the windows on them (default 0: never; "
                         "measured in models/README.md)")
    ap.add_argument("--mine-score", type=float, default=0.3, help="score (before calibration) of a mined box")
    ap.add_argument("--hard-share", type=float, default=0.25, help="share of each batch spent on hard negatives")
    ap.add_argument("--eval-every", type=int, default=2000, help="quick validation every N steps (0: only at the end)")
    ap.add_argument("--resume", action="store_true", help="continue from <work>/resume.pt (same data and arguments)")
    ap.add_argument("--limit", type=int, default=0, help="use only the first N training images (smoke runs)")
    a = ap.parse_args()
    if a.sim_to_real:
        for name, extra in (("render_args", " --randomise --masks"), ("trap_render_args", " --randomise"),
                            ("layout_render_args", " --randomise --masks"), ("dusk_render_args", " --randomise --masks"),
                            ("parked_render_args", " --randomise --masks")):
            setattr(a, name, getattr(a, name) + extra)
    if a.photometric is None:
        a.photometric = 1.0 if a.sim_to_real else 0.0
    calibration_seeds(a)  # bad calibration options fail now, not after the training
    if OMP_WAIT:
        log(OMP_WAIT)

    t0, c0 = time.time(), time.process_time()
    tp, cp = t0, c0
    timings = {}
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(a.seed)
    in_h, in_w = (int(v) for v in a.imgsz.split(","))
    os.makedirs(a.work, exist_ok=True)
    holdout = set(filter(None, a.holdout.split(",")))

    q = RenderQueue(a.sim, a.render_jobs, log)
    seen = suite(a.scenario_dir, holdout, False) if a.sim else []  # the training part of the suite
    if a.data:
        train_dirs = a.data
    else:
        if not a.sim:
            ap.error("give --sim (to render) or --data")
        train_dirs = render_split(q, os.path.join(a.work, "train"), os.path.join(a.work, "traps"), seen,
                                  a.render_args, a.trap_render_args)
        train_dirs += render_more_traps(q, a.work, seen, a.trap_render_args, a.more_trap_seeds)
        # (count, layout seed, folder, name prefix, render arguments, parked rows, max sites, clear rows,
        #  two-tone rows)
        for count, seed, name, prefix, args, *draw in (
                (a.layouts, a.layout_seed, "layouts", "train_layout", a.layout_render_args, False, 3, False, False),
                (a.dusk_layouts, a.dusk_layout_seed, "dusk_layouts", "dusk_layout", a.dusk_render_args, True, 3, False,
                 False),
                (a.parked_layouts, a.parked_layout_seed, "parked_layouts", "parked_layout", a.parked_render_args,
                 True, 1, True, a.parked_two_tone)):
            if count:
                train_dirs.append(render_layouts(q, a.work, name, count, seed, prefix, args, *draw))
    if a.val is not None:
        val_dirs = a.val
    elif a.sim:
        val_dirs = [q.add(os.path.join(a.work, "val"),
                          ["--scenarios"] + suite(a.scenario_dir, holdout, True) + a.val_render_args.split())]
    else:
        val_dirs = []
    # The calibration sets are rendered now with the others, two at a time, not after the training.
    calib_dirs = render_calibration(q, a.work, seen, a) if a.sim and not a.no_calibration else []
    q.run()
    tp, cp = phase("render", tp, cp, timings)

    train = Dataset(train_dirs, in_w, in_h, log)
    if a.limit:
        train.keep(a.limit)
    n_renders = len(train)
    share = a.photo_calibration_share if calib_dirs else 0.0
    photo_idx = train.add_photos(a.photos, log, keep=lambda g: not held_out(g, share)) if a.photos else []
    calib_photos = None
    if a.photos and share > 0:
        calib_photos = Dataset([], in_w, in_h, log)
        calib_photos.add_photos(a.photos, log, keep=lambda g: held_out(g, share))
        if len(calib_photos):
            calib_dirs = calib_dirs + [calib_photos]
    if a.photos and not photo_idx:
        raise SystemExit(f"--photos {' '.join(a.photos)}: no photographs")
    mix = None
    if photo_idx or a.photometric > 0:
        lo, hi = (float(v) for v in a.photo_scale.split(","))
        sprites = SpriteBank(train_dirs, in_w, in_h, seed=a.seed, log=log) if photo_idx and a.composite_share > 0 else None
        mix = Mix(Augmenter(rng, scale=(lo, hi)) if photo_idx else None, sprites, a.composite_share,
                  Photometric(rng, a.photometric) if a.photometric > 0 else None)
    val = Dataset(val_dirs, in_w, in_h, log) if val_dirs else None
    nc = len(CLASS_NAMES)
    tp, cp = phase("load", tp, cp, timings)

    if a.init:
        model, ck = load_checkpoint(a.init)
        if tuple(ck["names"]) != tuple(CLASS_NAMES):
            raise SystemExit(f"--init {a.init}: its classes {ck['names']} are not {list(CLASS_NAMES)}")
        model.train()
        log(f"weights from {a.init}")
    else:
        model = RoadworkYolo(nc=nc, strides=a.strides, act=a.act)
    log(f"model: {count_parameters(model)} parameters, strides {model.strides}, {model.act}, input {in_w}x{in_h}")
    ema = EMA(model)
    decay, no_decay = [], []
    for n, p in model.named_parameters():
        (no_decay if p.ndim <= 1 else decay).append(p)
    opt = torch.optim.AdamW([{"params": decay, "weight_decay": 5e-4}, {"params": no_decay, "weight_decay": 0.0}],
                            lr=a.lr, betas=(0.9, 0.999))
    loss_fn = DetectionLoss(nc, model.strides)
    crop_size = tuple(int(v) for v in a.crop.split(",")) if a.crop else None
    aug = Augmenter(rng)
    sampler = Sampler(n_renders, rng)
    photo_sampler = Sampler(len(photo_idx), rng) if photo_idx else None
    n_photo = min(a.batch - 1, round(a.batch * a.photo_share)) if photo_idx else 0
    total = a.steps
    warmup = min(300, total // 10)
    step = 0
    history = []
    mine_step = round(a.mine_at * total) if a.mine_at > 0 else None
    hard_frames, mined = [], False
    resume_path = os.path.join(a.work, "resume.pt")
    if a.resume and os.path.exists(resume_path):
        st = torch.load(resume_path, map_location="cpu")
        if st.get("act", ACT) != a.act:  # the weights would load, and be wrong
            raise SystemExit(f"--resume: {resume_path} was trained with --act {st.get('act', ACT)}, not {a.act}")
        model.load_state_dict(st["model"])
        ema.model.load_state_dict(st["ema"])
        ema.updates = st["ema_updates"]
        opt.load_state_dict(st["opt"])
        rng.bit_generator.state = st["rng"]
        sampler.load(st["sampler"])
        if photo_sampler and st.get("photo_sampler"):
            photo_sampler.load(st["photo_sampler"])
        step, history = st["step"], st["history"]
        if st.get("hard") is not None:
            train.hard = [np.asarray(h, np.float32).reshape(-1, 4) for h in st["hard"]]
            hard_frames, mined = [j for j, h in enumerate(train.hard) if len(h)], True
        log(f"resumed at step {step}")
    run, n_run, te, ce = np.zeros(3), 0, time.time(), time.process_time()
    model.train()
    while step < total:
        if step == mine_step and not mined and crop_size:
            hard_frames, mined = mine(ema.model, train, rng, a.mine_score), True
            model.train()
        n_hard = min(a.batch, round(a.batch * a.hard_share)) if hard_frames else 0
        idx = [hard_frames[int(i)] for i in rng.integers(len(hard_frames), size=n_hard)] if n_hard else []
        idx += sampler.take(a.batch - n_hard - n_photo)
        if n_photo:
            idx += [photo_idx[i] for i in photo_sampler.take(n_photo)]
        x, targets = make_batch(train, idx, aug, crop_size, rng, hard=n_hard, mix=mix)
        lr = a.lr * (step / warmup if step < warmup else 0.01 + 0.99 * 0.5 * (1 + math.cos(math.pi * (step - warmup) / max(1, total - warmup))))
        for g in opt.param_groups:
            g["lr"] = lr
        loss, parts = loss_fn(model(x), targets)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        ema.update(model)
        run += parts.numpy()
        n_run += 1
        step += 1
        if step % 50 == 0:
            r = run / n_run
            log(f"step {step}/{total} pass {sampler.passes} lr {lr:.2e} box {r[0]:.3f} cls {r[1]:.3f} dfl {r[2]:.3f} "
                f"({(time.time() - te) / n_run:.2f} s/step, {(time.process_time() - ce) / n_run:.2f} cpu-s/step)")
            run[:] = 0
            n_run = 0
            te, ce = time.time(), time.process_time()
        if val is not None and a.eval_every and step % a.eval_every == 0 and step < total:
            res = quick_eval(ema.model, val, nc)
            history.append({"step": step, "minutes": (time.time() - t0) / 60, "val": res})
            log("val: " + ", ".join(f"{k} P {v['precision']:.3f} R {v['recall']:.3f}" for k, v in res.items()))
            model.train()
        if step % 500 == 0 or step == total:
            torch.save({"model": model.state_dict(), "ema": ema.model.state_dict(), "ema_updates": ema.updates,
                        "opt": opt.state_dict(), "rng": rng.bit_generator.state, "sampler": sampler.state(),
                        "photo_sampler": photo_sampler.state() if photo_sampler else None,
                        "step": step, "history": history, "hard": train.hard if mined else None, "act": a.act},
                       resume_path + ".tmp")
            os.replace(resume_path + ".tmp", resume_path)
            save_checkpoint(os.path.join(a.work, "last.pt"), ema.model, CLASS_NAMES, {"step": step})
    tp, cp = phase("train", tp, cp, timings)

    recalibrate_bn(ema.model, train, rng)
    calibration = None
    if calib_dirs:
        _, calibration = calibrate(ema.model, calib_dirs, log, names=CLASS_NAMES, **fit_options(a))
    # The description says what the weights saw; without photographs it is the one the shipped
    # weights carry, so that the recipe still writes them byte for byte.
    md = {"description": DESCRIPTION_WITH_PHOTOS + ", ".join(a.photos)} if photo_idx else None
    written = export_all(ema.model, a.out, a.stem, (in_h, in_w), CLASS_NAMES, ultralytics_style=a.ultralytics_style,
                         extra_md=md)
    if val is not None:
        history.append({"final_val": quick_eval(ema.model, val, nc)})
        log("final val: " + ", ".join(f"{k} P {v['precision']:.3f} R {v['recall']:.3f}" for k, v in history[-1]["final_val"].items()))
    tp, cp = phase("finish", tp, cp, timings)
    summary = {"seed": a.seed, "steps": step, "batch": a.batch, "crop": a.crop, "lr": a.lr,
               "hard_negatives": {"step": mine_step, "boxes": sum(len(h) for h in train.hard), "images": len(hard_frames)},
               "parameters": count_parameters(model), "train_dirs": train_dirs, "val_dirs": val_dirs,
               "train_images": len(train), "photos": len(photo_idx), "passes": sampler.passes,
               "photo_passes": photo_sampler.passes if photo_sampler else 0, "minutes": (time.time() - t0) / 60,
               "cpu_minutes": (time.process_time() - c0) / 60, "timings": timings, "omp_wait": OMP_WAIT,
               "history": history, "calibration": calibration, "files": written, "args": vars(a)}
    with open(os.path.join(a.work, "training_summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    save_checkpoint(os.path.join(a.work, "final.pt"), ema.model, CLASS_NAMES, {"calibration": calibration})
    log(f"done in {summary['minutes']:.1f} min ({summary['cpu_minutes']:.1f} CPU min): " + ", ".join(written.values()))


if __name__ == "__main__":
    main()
