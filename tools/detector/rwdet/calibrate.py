"""Score calibration (Platt scaling) of a trained detector.

Task-aligned training makes a class score track the box IoU it expects, so a far panel a few
pixels wide tops out near 0.6 even when it is certainly a panel, and the paper's thresholds
(0.75 / 0.70) would drop it. Calibration maps each class logit z to a*z + b, fitted so that the
score is the probability that the box is a true positive (same class, IoU >= MATCH_IOU, the
evaluation's matching rule) on renders of the training scenarios at another seed. a and b are
folded into the last 1x1 convolution of each class branch, so every export form carries them and
nothing changes at inference.

With per_class, each class c gets its own a_c, b_c (a class with too few boxes, or boxes all
right or all wrong, takes the common fit). It makes the thresholds mean the same for every
class and meets more frame-level targets (train.py fits per class by default).

With a precision target (precision_floor), each class's threshold is then tightened where the
calibration boxes it keeps fall short of that precision; with a confidence, where the lower
confidence bound of their precision falls short of it, so that the target also holds, with that
confidence, on drives the fit never saw.
"""
from statistics import NormalDist

import numpy as np
import torch

from .boxes import MATCH_IOU
from .data import Dataset
from .predict import HIT, IGNORED, frames, match, predict


@torch.no_grad()
def collect(model, roots, min_score=0.05, iou=MATCH_IOU, input_wh=(640, 352), every=1):
    """(logit, is_true_positive, class) of every box the model reports above min_score after NMS;
    boxes on unlabelled roadwork objects are left out. roots: render folders, or Dataset objects
    already loaded (the photographs held out of the training)."""
    model.eval()
    logits, hits, classes = [], [], []
    for root in roots:
        ds = root if isinstance(root, Dataset) else Dataset([root], *input_wh, log=lambda *_: None, every=every)
        for idx, images in frames(ds, batch=1):  # one frame at a time: the fit does not move with the batch size
            for j, (boxes, cls, score) in zip(idx, predict(model, images, min_score)):
                status, _ = match(boxes, cls, ds.labels[j], ds.ignores[j], iou)
                kept = status != IGNORED
                s = np.clip(score[kept].astype(np.float64), 1e-6, 1 - 1e-6)
                logits += list(np.log(s / (1 - s)))
                hits += list((status[kept] == HIT).astype(np.float64))
                classes += list(cls[kept])
    return np.array(logits, np.float64), np.array(hits, np.float64), np.array(classes, np.int64)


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


MIN_BOXES = 20


def fittable(hits):
    return len(hits) >= MIN_BOXES and hits.min() != hits.max()


@torch.no_grad()
def apply(model, ab):
    """ab: one (a, b) per class."""
    for head in model.heads:
        conv = head.cls[-1]
        for c, (a, b) in enumerate(ab):
            conv.weight[c].mul_(a)
            conv.bias[c] = conv.bias[c] * a + b
    return model


def undo(model, ab):
    """The inverse of apply: the class logits as they were before the fit ab was folded in
    (z = (z' - b) / a, itself an affine map to fold)."""
    return apply(model, [(1 / a, -b / a) for a, b in ab])


def folded(info, names):
    """The (a, b) per class that calibrate folded into a model, from its report."""
    return [(info["classes"][n]["a"], info["classes"][n]["b"]) for n in names]


def wilson_lower(true_positives, boxes, confidence):
    """One-sided lower bound, at `confidence`, of a precision seen as true_positives of boxes
    (Wilson score interval; elementwise)."""
    n = np.asarray(boxes, np.float64)
    p = np.asarray(true_positives, np.float64) / n
    z = NormalDist().inv_cdf(confidence)
    centre = p + z * z / (2 * n)
    spread = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - spread) / (1 + z * z / n)


def precision_floor(logits, hits, a, b, threshold, precision, confidence=0.0):
    """The class's b, lowered if needed so that the boxes the threshold keeps, sigmoid(a*z + b) >=
    threshold, have at least `precision` on these renders, keeping as many boxes as that allows.
    The Platt fit makes a score a probability; the precision a threshold yields also depends on how
    many boxes score above it, and this is the operating point the targets are set for. With a
    confidence (0.95, say), the lower bound of that precision at this confidence (wilson_lower)
    must reach `precision`, not the precision seen: a threshold that just reaches the target on
    these renders misses it on other drives about half the time. Never raises b (never keeps more
    boxes than the fit does). -> (b, report)."""
    if a <= 0:  # a fit that inverts the scores has no threshold to tighten
        return b, {"target": precision, "before": {"boxes": 0, "precision": None},
                   "after": {"boxes": 0, "precision": None}, "fitted_b": b, "unreachable": True,
                   "reason": f"inverted fit, a = {a:.3f}"}
    t = np.log(threshold / (1 - threshold))
    z_thr = (t - b) / a  # raw logit the threshold stands for
    order = np.argsort(-logits, kind="stable")
    z, y = logits[order], hits[order]
    n = np.arange(1, len(y) + 1)
    prec = np.cumsum(y) / n
    held = wilson_lower(np.cumsum(y), n, confidence) if confidence else prec  # what must reach the target
    kept = int((z >= z_thr).sum())

    def point(k):
        out = {"boxes": k, "precision": float(prec[k - 1]) if k else None}
        if confidence and k:
            out["lower_bound"] = float(held[k - 1])
        return out

    report = {"target": precision, "fitted_b": b, "before": point(kept)}
    if confidence:
        report["confidence"] = confidence
    if kept < MIN_BOXES or held[kept - 1] >= precision:
        report["after"] = report["before"]
        report["too_few"] = kept < MIN_BOXES
        return b, report
    # the most boxes (index i, in score order) that reach the precision, cut between two distinct logits
    ok = np.nonzero((held[:kept - 1] >= precision) & (z[:kept - 1] > z[1:kept]))[0]
    if not len(ok):
        report["after"] = report["before"]
        report["unreachable"] = True
        return b, report
    i = int(ok[-1])
    z_new = 0.5 * (z[i] + z[i + 1])
    report["after"] = point(i + 1)
    return float(t - a * z_new), report


def fit_per_class(logits, hits, classes, names, per_class=True, thresholds=None, precision=None, confidence=0.0):
    """One (a, b) per class, and what was fitted: a class whose boxes are not fittable (or every
    class, without per_class) takes the fit of all boxes together. With precision, each class's
    b is then lowered where needed so that its threshold (thresholds[c]) keeps boxes of at least that
    precision on these renders, or with confidence, of that lower bound (precision_floor)."""
    pooled = fit(logits, hits)
    info = {"boxes": int(len(hits)), "true_positives": int(hits.sum()), "pooled": {"a": pooled[0], "b": pooled[1]},
            "classes": {}}
    ab = []
    for c, name in enumerate(names):
        m = classes == c
        own = per_class and fittable(hits[m])
        a, b = fit(logits[m], hits[m]) if own else pooled
        entry = {"a": a, "b": b, "boxes": int(m.sum()), "true_positives": int(hits[m].sum()),
                 "fit": "own" if own else "pooled"}
        if precision:
            b, entry["precision_floor"] = precision_floor(logits[m], hits[m], a, b, thresholds[c], precision,
                                                          confidence)
            entry["b"] = b
        ab.append((a, b))
        info["classes"][name] = entry
    return ab, info


def _at(point, confidence):
    """' at 0.975 (lower 95% bound 0.968)' for a report point."""
    bound = f" (lower {confidence:.0%} bound {point['lower_bound']:.3f})" if "lower_bound" in point else ""
    return f" at {point['precision']:.3f}{bound}"


def log_floors(info, log):
    for name, c in info["classes"].items():
        f = c.get("precision_floor")
        if not f or f.get("too_few"):
            continue
        before, after, conf = f["before"], f["after"], f.get("confidence", 0.0)
        if f.get("unreachable"):
            what = "unreachable" + (f" ({f['reason']})" if "reason" in f else "")
        elif after is before:
            what = "kept"
        else:
            what = f"b {f['fitted_b']:.3f} -> {c['b']:.3f}, {after['boxes']} boxes{_at(after, conf)}"
        at = "" if before["precision"] is None else _at(before, conf)
        log(f"  precision floor {f['target']:.2f} {name}: {before['boxes']} boxes{at} above the threshold: {what}")


def calibrate(model, roots, log=print, every=1, iou=MATCH_IOU, names=None, per_class=False, thresholds=None,
              precision=None, confidence=0.0):
    """precision and confidence (with thresholds, one per class): see precision_floor."""
    logits, hits, classes = collect(model, roots, every=every, iou=iou)
    if not fittable(hits):
        log(f"calibration skipped: {len(hits)} boxes, {int(hits.sum())} true")
        return model, None
    ab, info = fit_per_class(logits, hits, classes, names or [str(c) for c in range(model.nc)], per_class,
                             thresholds, precision, confidence)
    p = info["pooled"]
    log_floors(info, log)
    if not per_class:
        log(f"score calibration: logit -> {p['a']:.3f} * logit + {p['b']:.3f} from {info['boxes']} boxes "
            f"({info['true_positives']} true positives)")
        return apply(model, ab), info
    for name, c in info["classes"].items():
        log(f"score calibration {name}: logit -> {c['a']:.3f} * logit + {c['b']:.3f} from {c['boxes']} boxes "
            f"({c['true_positives']} true positives){'' if c['fit'] == 'own' else ', too few: the fit of all classes'}")
    log(f"  (all classes together: {p['a']:.3f} * logit + {p['b']:.3f} from {info['boxes']} boxes, "
        f"{info['true_positives']} true positives)")
    return apply(model, ab), info
