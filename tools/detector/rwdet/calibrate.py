"""Score calibration (Platt scaling) of a trained detector.

Task-aligned training makes a class score track the box IoU it expects, so a far panel a few
pixels wide tops out near 0.6 even when it is certainly a panel, and the paper's thresholds
(0.75 / 0.70) would drop it. Calibration maps each class logit z to a*z + b, fitted so that the
score is the probability that the box is a true positive (same class, IoU >= MATCH_IOU, the
evaluation's matching rule) on renders of the training scenarios at another seed. a and b are
folded into the last 1x1 convolution of each class branch, so every export form carries them and
nothing changes at inference.
"""
import numpy as np
import torch

from .boxes import MATCH_IOU
from .data import Dataset
from .predict import HIT, IGNORED, frames, match, predict


@torch.no_grad()
def collect(model, roots, min_score=0.05, iou=MATCH_IOU, input_wh=(640, 352), every=1):
    """(logit, is_true_positive) of every box the model reports above min_score after NMS; boxes
    on unlabelled roadwork objects are left out."""
    model.eval()
    logits, hits = [], []
    for root in roots:
        ds = Dataset([root], *input_wh, log=lambda *_: None, every=every)
        for idx, images in frames(ds, batch=1):  # one frame at a time: the fit does not move with the batch size
            for j, (boxes, cls, score) in zip(idx, predict(model, images, min_score)):
                status, _ = match(boxes, cls, ds.labels[j], ds.ignores[j], iou)
                s = np.clip(score[status != IGNORED].astype(np.float64), 1e-6, 1 - 1e-6)
                logits += list(np.log(s / (1 - s)))
                hits += list((status[status != IGNORED] == HIT).astype(np.float64))
    return np.array(logits, np.float64), np.array(hits, np.float64)


def fit(logits, hits):
    """Logistic regression hit ~ sigmoid(a * logit + b)."""
    z = torch.tensor(logits)
    y = torch.tensor(hits)
    p = torch.tensor([1.0, 0.0], dtype=torch.float64, requires_grad=True)
    opt = torch.optim.LBFGS([p], lr=0.5, max_iter=200)

    def closure():
        opt.zero_grad()
        loss = torch.nn.functional.binary_cross_entropy_with_logits(p[0] * z + p[1], y)
        loss.backward()
        return loss

    opt.step(closure)
    return float(p[0]), float(p[1])


@torch.no_grad()
def apply(model, a, b):
    for head in model.heads:
        conv = head.cls[-1]
        conv.weight.mul_(a)
        conv.bias.mul_(a).add_(b)
    return model


def calibrate(model, roots, log=print, every=1, iou=MATCH_IOU):
    logits, hits = collect(model, roots, every=every, iou=iou)
    if len(hits) < 20 or hits.min() == hits.max():
        log(f"calibration skipped: {len(hits)} boxes, {int(hits.sum())} true")
        return model, None
    a, b = fit(logits, hits)
    log(f"score calibration: logit -> {a:.3f} * logit + {b:.3f} from {len(hits)} boxes ({int(hits.sum())} true positives)")
    return apply(model, a, b), {"a": a, "b": b, "boxes": int(len(hits)), "true_positives": int(hits.sum())}
