#!/usr/bin/python3
"""Trains the embedded roadwork detector in one command, on CPU, with a fixed seed.

    /usr/bin/python3 tools/detector/train.py --sim build/bin/roadwork-sim --work /tmp/rw-train --out models

1. renders the training set with `roadwork-sim render-dataset` (skipped with --data DIR...),
2. trains the small YOLO-style network (rwdet/model.py) with task-aligned assignment, CIoU + DFL
   loss, AdamW, cosine schedule and an EMA of the weights,
3. exports the EMA weights as <stem>.onnx (decoded), <stem>_raw.onnx (raw maps) and
   <stem>.torchscript.pt into --out, with a training summary JSON beside them.
"""
import argparse
import copy
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rwdet.calibrate import calibrate  # noqa: E402
from rwdet.data import Augmenter, Dataset  # noqa: E402
from rwdet.decode import decode_maps  # noqa: E402
from rwdet.export import export_all, save_checkpoint  # noqa: E402
from rwdet.loss import DetectionLoss  # noqa: E402
from rwdet.model import CLASS_NAMES, RoadworkYolo, count_parameters  # noqa: E402

THRESHOLDS = (0.75, 0.70, 0.70, 0.70)
ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# Scenarios of the suite the model never sees in training (the evaluation's unseen drives).
HOLDOUT = ("left_lane_closure", "curve_barrier_closure", "intersection_blockage", "trap_red_white_posts")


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


def render(sim, out, args):
    if os.path.exists(os.path.join(out, "dataset.yaml")):
        log(f"reusing rendered set {out}")
        return
    cmd = [sim, "render-dataset", "--out", out] + args
    log("rendering: " + " ".join(cmd))
    subprocess.run(cmd, check=True)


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


def crop(img, lab, size, rng, object_bias=0.7):
    """A size=(w, h) window of the network-input-sized image, centred on a random object most of
    the time: objects keep their pixel scale while a step costs a fraction of a full frame."""
    cw, ch = size
    h, w = img.shape[:2]
    if len(lab) and rng.random() < object_bias:
        o = lab[int(rng.integers(len(lab)))]
        cx = (o[1] + o[3]) / 2 + rng.uniform(-0.4, 0.4) * cw
        cy = (o[2] + o[4]) / 2 + rng.uniform(-0.4, 0.4) * ch
        x0 = int(np.clip(cx - cw / 2, 0, w - cw))
        y0 = int(np.clip(cy - ch / 2, 0, h - ch))
    else:
        x0, y0 = int(rng.integers(0, w - cw + 1)), int(rng.integers(0, h - ch + 1))
    out = img[y0:y0 + ch, x0:x0 + cw]
    if len(lab):
        lab = lab.copy()
        area = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
        lab[:, [1, 3]] = (lab[:, [1, 3]] - x0).clip(0, cw)
        lab[:, [2, 4]] = (lab[:, [2, 4]] - y0).clip(0, ch)
        kept = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
        lab = lab[(kept > 0.4 * area) & (lab[:, 3] - lab[:, 1] >= 1.5) & (lab[:, 4] - lab[:, 2] >= 2.5)]
    return out, lab


def batches(ds, order, batch, aug, crop_size=None, rng=None):
    for i in range(0, len(order) - batch + 1, batch):
        imgs, targets = [], []
        for j in order[i:i + batch]:
            img, lab = aug(ds.images[j], ds.labels[j]) if aug else (ds.images[j], ds.labels[j])
            if crop_size:
                img, lab = crop(img, lab, crop_size, rng)
            imgs.append(img[:, :, ::-1].transpose(2, 0, 1))  # BGR HWC -> RGB CHW
            targets.append(torch.from_numpy(np.ascontiguousarray(lab)))
        x = torch.from_numpy(np.ascontiguousarray(np.stack(imgs))).float().div_(255.0)
        yield x, targets


@torch.no_grad()
def recalibrate_bn(model, ds, rng, frames=128, batch=8):
    """BatchNorm statistics from whole frames: training saw crops centred on objects, inference
    sees full frames (mostly sky and road)."""
    bns = [m for m in model.modules() if isinstance(m, torch.nn.BatchNorm2d)]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    model.train()
    idx = rng.permutation(len(ds))[:frames]
    for x, _ in batches(ds, idx, batch, None):
        model(x)
    model.eval()
    log(f"batch-norm statistics recomputed on {len(idx)} full frames")


def nms(boxes, scores, iou):
    order = scores.argsort(descending=True)
    keep = []
    while order.numel():
        i = order[0]
        keep.append(int(i))
        if order.numel() == 1:
            break
        b = boxes[order[1:]]
        xx1 = torch.max(boxes[i, 0], b[:, 0]); yy1 = torch.max(boxes[i, 1], b[:, 1])
        xx2 = torch.min(boxes[i, 2], b[:, 2]); yy2 = torch.min(boxes[i, 3], b[:, 3])
        inter = (xx2 - xx1).clamp(min=0) * (yy2 - yy1).clamp(min=0)
        a1 = (boxes[i, 2] - boxes[i, 0]) * (boxes[i, 3] - boxes[i, 1])
        a2 = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
        order = order[1:][inter / (a1 + a2 - inter + 1e-9) <= iou]
    return keep


def box_iou(a, b):
    x1 = np.maximum(a[:, None, 0], b[None, :, 0]); y1 = np.maximum(a[:, None, 1], b[None, :, 1])
    x2 = np.minimum(a[:, None, 2], b[None, :, 2]); y2 = np.minimum(a[:, None, 3], b[None, :, 3])
    inter = np.clip(x2 - x1, 0, None) * np.clip(y2 - y1, 0, None)
    aa = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1]); ab = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / (aa[:, None] + ab[None, :] - inter + 1e-9)


@torch.no_grad()
def quick_eval(model, ds, nc, batch=8):
    """Per-class precision/recall at the class thresholds, IoU 0.5 (a training-time indicator;
    the reference evaluation is roadwork-eval-detector)."""
    tp, fp, fn = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    order = list(range(len(ds)))
    for start in range(0, len(order), batch):
        idx = order[start:start + batch]
        x = torch.from_numpy(np.ascontiguousarray(np.stack([ds.images[j][:, :, ::-1].transpose(2, 0, 1) for j in idx]))).float() / 255
        out = decode_maps(model(x), nc).permute(0, 2, 1)
        for k, j in enumerate(idx):
            o = out[k]
            score, cls = o[:, 4:].max(1)
            thr = torch.tensor(THRESHOLDS[:nc])[cls]
            o, score, cls = o[score > thr], score[score > thr], cls[score > thr]
            xyxy = torch.cat((o[:, :2] - o[:, 2:4] / 2, o[:, :2] + o[:, 2:4] / 2), 1)
            preds = []
            for c in range(nc):
                m = cls == c
                if m.any():
                    keep = nms(xyxy[m], score[m], 0.5)
                    preds += [(c, *xyxy[m][i].tolist()) for i in keep]
            gt = ds.labels[j]
            used = np.zeros(len(gt), bool)
            if preds:
                p = np.array(preds, np.float32)
                ious = box_iou(p[:, 1:], gt[:, 1:5]) if len(gt) else np.zeros((len(p), 0))
                for pi in range(len(p)):
                    best, bi = 0.0, -1
                    for gi in range(len(gt)):
                        if not used[gi] and gt[gi, 0] == p[pi, 0] and ious[pi, gi] > best:
                            best, bi = ious[pi, gi], gi
                    if best >= 0.5:
                        used[bi] = True
                        tp[int(p[pi, 0])] += 1
                    else:
                        fp[int(p[pi, 0])] += 1
            for gi in range(len(gt)):
                if not used[gi]:
                    fn[int(gt[gi, 0])] += 1
    res = {}
    for c in range(nc):
        res[CLASS_NAMES[c]] = {"precision": tp[c] / max(tp[c] + fp[c], 1), "recall": tp[c] / max(tp[c] + fn[c], 1),
                               "tp": int(tp[c]), "fp": int(fp[c]), "fn": int(fn[c])}
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", help="roadwork-sim executable used to render the data")
    ap.add_argument("--work", default="/tmp/roadwork-train", help="folder for renders and checkpoints")
    ap.add_argument("--data", nargs="*", help="existing YOLO-format training folders (instead of rendering)")
    ap.add_argument("--val", nargs="*", help="existing validation folders (default: a rendered one)")
    ap.add_argument("--scenario-dir", default=os.path.join(ROOT, "scenarios"), help="the scenario suite")
    ap.add_argument("--holdout", default=",".join(HOLDOUT),
                    help="scenarios (names) never rendered for training: evaluation only")
    ap.add_argument("--render-args", default="--speeds 30,50,80 --every 3 --seed 11 --size full --background-fraction 0.6",
                    help="arguments for render-dataset (training set), besides --scenarios")
    ap.add_argument("--trap-render-args", default="--speeds 30,50,80 --every 4 --seed 11 --size full",
                    help="arguments for render-dataset for the drives without roadwork (all background frames)")
    ap.add_argument("--calib-render-args", default="--speeds 50 --every 9 --seed 31 --size full --background-fraction 0.6",
                    help="render-dataset arguments of the score-calibration set (training scenarios, another seed)")
    ap.add_argument("--calib-trap-render-args", default="--speeds 50 --every 12 --seed 31 --size full",
                    help="render-dataset arguments of the calibration frames of drives without roadwork")
    ap.add_argument("--no-calibration", action="store_true", help="skip the score calibration (rwdet/calibrate.py)")
    ap.add_argument("--val-render-args", default="--speeds 50 --every 7 --seed 23 --size full --background-fraction 0.6",
                    help="arguments for render-dataset (validation set: the held-out scenarios)")
    ap.add_argument("--out", default="models", help="where the exported model goes")
    ap.add_argument("--stem", default="roadwork_yolo")
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--crop", default="320,192", help="train on W,H windows of the input-sized frames ('' = full frames)")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--imgsz", default="352,640", help="network input H,W")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-minutes", type=float, default=0, help="stop early after this long (0: no limit)")
    ap.add_argument("--limit", type=int, default=0, help="use only the first N training images (smoke runs)")
    a = ap.parse_args()

    t0 = time.time()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(a.seed)
    in_h, in_w = (int(v) for v in a.imgsz.split(","))
    os.makedirs(a.work, exist_ok=True)

    if a.data:
        train_dirs = a.data
    else:
        if not a.sim:
            ap.error("give --sim (to render) or --data")
        holdout = set(filter(None, a.holdout.split(",")))
        train_dirs = [os.path.join(a.work, "train"), os.path.join(a.work, "traps")]
        scen = suite(a.scenario_dir, holdout, False)
        render(a.sim, train_dirs[0], ["--scenarios"] + [f for f in scen if has_sites(f)] + a.render_args.split())
        # Drives without roadwork: render-dataset sizes the background share per drive from its
        # labelled frames, which would keep none of these, so they are rendered on their own.
        traps = [f for f in scen if not has_sites(f)]
        if traps:
            render(a.sim, train_dirs[1], ["--scenarios"] + traps + a.trap_render_args.split())
    if a.val is not None:
        val_dirs = a.val
    elif a.sim:
        holdout = set(filter(None, a.holdout.split(",")))
        val_dirs = [os.path.join(a.work, "val")]
        render(a.sim, val_dirs[0], ["--scenarios"] + suite(a.scenario_dir, holdout, True) + a.val_render_args.split())
    else:
        val_dirs = []

    train = Dataset(train_dirs, in_w, in_h, log)
    if a.limit:
        train.images, train.labels = train.images[: a.limit], train.labels[: a.limit]
    val = Dataset(val_dirs, in_w, in_h, log) if val_dirs else None
    nc = len(CLASS_NAMES)

    model = RoadworkYolo(nc=nc)
    log(f"model: {count_parameters(model)} parameters, input {in_w}x{in_h}")
    ema = EMA(model)
    decay, no_decay = [], []
    for n, p in model.named_parameters():
        (no_decay if p.ndim <= 1 else decay).append(p)
    opt = torch.optim.AdamW([{"params": decay, "weight_decay": 5e-4}, {"params": no_decay, "weight_decay": 0.0}],
                            lr=a.lr, betas=(0.9, 0.999))
    loss_fn = DetectionLoss(nc)
    crop_size = tuple(int(v) for v in a.crop.split(",")) if a.crop else None
    aug = Augmenter(rng)
    steps_per_epoch = len(train) // a.batch
    total = steps_per_epoch * a.epochs
    warmup = min(300, total // 10)
    step = 0
    run, n_run, te = np.zeros(3), 0, time.time()
    history = []
    stopped_early = False
    for epoch in range(a.epochs):
        model.train()
        order = rng.permutation(len(train))
        for x, targets in batches(train, order, a.batch, aug, crop_size, rng):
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
                log(f"epoch {epoch + 1}/{a.epochs} step {step}/{total} lr {lr:.2e} box {r[0]:.3f} cls {r[1]:.3f} dfl {r[2]:.3f} "
                    f"({a.batch * n_run / (time.time() - te):.1f} img/s)")
                run[:] = 0
                n_run = 0
                te = time.time()
            if a.max_minutes and time.time() - t0 > a.max_minutes * 60:
                stopped_early = True
                break
        save_checkpoint(os.path.join(a.work, "last.pt"), ema.model, CLASS_NAMES, {"epoch": epoch + 1})
        entry = {"epoch": epoch + 1, "minutes": (time.time() - t0) / 60}
        if val is not None and (epoch + 1 == a.epochs or stopped_early or epoch == 0 or (epoch + 1) % 3 == 0):
            entry["val"] = quick_eval(ema.model, val, nc)
            log("val: " + ", ".join(f"{k} P {v['precision']:.3f} R {v['recall']:.3f}" for k, v in entry["val"].items()))
        history.append(entry)
        if stopped_early:
            log("time limit reached, stopping")
            break

    recalibrate_bn(ema.model, train, rng)
    calibration = None
    if a.sim and not a.no_calibration:
        holdout = set(filter(None, a.holdout.split(",")))
        scen = suite(a.scenario_dir, holdout, False)
        calib_dirs = [os.path.join(a.work, "calib"), os.path.join(a.work, "calib_traps")]
        render(a.sim, calib_dirs[0], ["--scenarios"] + [f for f in scen if has_sites(f)] + a.calib_render_args.split())
        traps = [f for f in scen if not has_sites(f)]
        if traps:
            render(a.sim, calib_dirs[1], ["--scenarios"] + traps + a.calib_trap_render_args.split())
        else:
            calib_dirs = calib_dirs[:1]
        _, calibration = calibrate(ema.model, calib_dirs, log)
    written = export_all(ema.model, a.out, a.stem, (in_h, in_w), CLASS_NAMES)
    if val is not None:
        history.append({"final_val": quick_eval(ema.model, val, nc)})
        log("final val: " + ", ".join(f"{k} P {v['precision']:.3f} R {v['recall']:.3f}" for k, v in history[-1]["final_val"].items()))
    summary = {"seed": a.seed, "epochs": a.epochs, "steps": step, "batch": a.batch, "lr": a.lr,
               "parameters": count_parameters(model), "train_dirs": train_dirs, "val_dirs": val_dirs,
               "train_images": len(train), "minutes": (time.time() - t0) / 60, "stopped_early": stopped_early,
               "history": history, "calibration": calibration, "files": written}
    with open(os.path.join(a.work, "training_summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    save_checkpoint(os.path.join(a.work, "final.pt"), ema.model, CLASS_NAMES)
    log(f"done in {summary['minutes']:.1f} min: " + ", ".join(written.values()))


if __name__ == "__main__":
    main()
