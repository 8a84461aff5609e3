"""What the network reports on input-sized frames, and how each report scores against the truth:
one implementation for the score calibration, the training-time validation and the mining of
hard negatives, with the plugin's post-processing (per-class NMS at IoU 0.5) and the evaluation's
matching rule (same class, IoU >= MATCH_IOU, unlabelled roadwork objects neither hit nor miss)."""
import numpy as np
import torch

from .boxes import MATCH_IOU, box_iou, nms
from .decode import decode_maps

HIT, FALSE, IGNORED = 1, 0, -1


def to_tensor(images):
    """Input-sized BGR uint8 HWC images -> [B, 3, H, W] RGB floats in 0..1."""
    return torch.from_numpy(np.ascontiguousarray(np.stack([im[:, :, ::-1].transpose(2, 0, 1) for im in images]))).float() / 255


@torch.no_grad()
def predict(model, images, min_score, nms_iou=0.5):
    """-> one (boxes [k, 4], classes [k], scores [k]) per image, highest score first: the best class
    of each anchor, at least min_score (a float or one per class), per-class NMS."""
    out = decode_maps(model(to_tensor(images)), model.nc, model.strides).permute(0, 2, 1).numpy()  # [B, A, 4 + nc]
    thr = np.broadcast_to(np.asarray(min_score, np.float32), (model.nc,))
    res = []
    for o in out:
        cls = o[:, 4:].argmax(1)
        score = o[np.arange(len(o)), 4 + cls]
        m = score >= thr[cls]
        o, cls, score = o[m], cls[m], score[m]
        boxes = np.stack((o[:, 0] - o[:, 2] / 2, o[:, 1] - o[:, 3] / 2, o[:, 0] + o[:, 2] / 2, o[:, 1] + o[:, 3] / 2), 1)
        keep = []
        for c in np.unique(cls):
            idx = np.nonzero(cls == c)[0]
            keep += list(idx[nms(boxes[idx], score[idx], nms_iou)])
        keep = np.array(sorted(keep, key=lambda k: -score[k]), int)
        res.append((boxes[keep].reshape(-1, 4), cls[keep], score[keep]))
    return res


def match(boxes, classes, labels, ignores, iou=MATCH_IOU):
    """Greedy matching in the given (score) order: -> (status per box: HIT, FALSE or IGNORED,
    matched per label row)."""
    used = np.zeros(len(labels), bool)
    gi = box_iou(boxes, labels[:, 1:5]) if len(labels) and len(boxes) else np.zeros((len(boxes), 0))
    ii = box_iou(boxes, ignores) if len(ignores) and len(boxes) else np.zeros((len(boxes), 0))
    status = np.full(len(boxes), FALSE, int)
    for k in range(len(boxes)):
        best, bj = iou, -1
        for j in range(len(labels)):
            if not used[j] and int(labels[j, 0]) == classes[k] and gi[k, j] >= best:
                best, bj = gi[k, j], j
        if bj >= 0:
            used[bj] = True
            status[k] = HIT
        elif ii.shape[1] and ii[k].max() >= iou:
            status[k] = IGNORED  # a real object beyond the labelled range
    return status, used


def frames(ds, batch=8):
    """(indices, images) of the dataset in batches."""
    for start in range(0, len(ds), batch):
        idx = list(range(start, min(start + batch, len(ds))))
        yield idx, [ds.images[j] for j in idx]


@torch.no_grad()
def mine_false_positives(model, ds, min_score, batch=8):
    """Boxes the model draws where there is nothing of their class: one [k, 4] array (input
    pixels) per image of the dataset. They are the hard negatives of the training set."""
    model.eval()
    out = [np.zeros((0, 4), np.float32) for _ in range(len(ds))]
    for idx, images in frames(ds, batch):
        for j, (boxes, cls, _) in zip(idx, predict(model, images, min_score)):
            status, _ = match(boxes, cls, ds.labels[j], ds.ignores[j])
            out[j] = boxes[status == FALSE].astype(np.float32)
    return out
