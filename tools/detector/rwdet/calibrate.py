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

from .boxes import MATCH_IOU, box_iou, nms
from .data import Dataset
from .decode import decode_maps


@torch.no_grad()
def collect(model, roots, min_score=0.05, iou=MATCH_IOU, input_wh=(640, 352), every=1):
    """(logit, is_true_positive) of every box the model reports above min_score after NMS."""
    model.eval()
    logits, hits = [], []
    for root in roots:
        ds = Dataset([root], *input_wh, log=lambda *_: None, every=every)
        for img, lab, ign in zip(ds.images, ds.labels, ds.ignores):
            x = torch.from_numpy(np.ascontiguousarray(img[:, :, ::-1].transpose(2, 0, 1)))[None].float() / 255
            o = decode_maps(model(x), model.nc)[0].T.numpy()  # [A, 4 + nc]
            cls = o[:, 4:].argmax(1)
            score = o[np.arange(len(o)), 4 + cls]
            m = score >= min_score
            o, cls, score = o[m], cls[m], score[m]
            boxes = np.stack((o[:, 0] - o[:, 2] / 2, o[:, 1] - o[:, 3] / 2, o[:, 0] + o[:, 2] / 2, o[:, 1] + o[:, 3] / 2), 1)
            keep = []
            for c in np.unique(cls):
                idx = np.nonzero(cls == c)[0]
                keep += list(idx[nms(boxes[idx], score[idx], 0.5)])
            keep = np.array(sorted(keep, key=lambda k: -score[k]), int)
            boxes, cls, score = boxes[keep], cls[keep], score[keep]
            used = np.zeros(len(lab), bool)
            gi = box_iou(boxes, lab[:, 1:5]) if len(lab) and len(boxes) else np.zeros((len(boxes), 0))
            ii = box_iou(boxes, ign) if len(ign) and len(boxes) else np.zeros((len(boxes), 0))
            for k in range(len(boxes)):
                best, bj = iou, -1
                for j in range(len(lab)):
                    if not used[j] and int(lab[j, 0]) == cls[k] and gi[k, j] >= best:
                        best, bj = gi[k, j], j
                if bj >= 0:
                    used[bj] = True
                    hit = 1.0
                elif ii.shape[1] and ii[k].max() >= iou:
                    continue  # a real object beyond the labelled range: neither
                else:
                    hit = 0.0
                s = float(np.clip(score[k], 1e-6, 1 - 1e-6))
                logits.append(np.log(s / (1 - s)))
                hits.append(hit)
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
