"""YOLOv8-style loss: task-aligned assignment, BCE class loss, CIoU box loss and DFL loss.

Targets may carry ignore rows (class -1): unlabelled roadwork objects (beyond 50 m, mostly hidden,
tiny). Anchors inside one that no label claims get no class loss ("don't care"): neither a
target nor background."""
import math

import torch
import torch.nn.functional as F

from .decode import flatten_maps, make_anchors
from .model import REG_MAX


def box_iou_pairwise(a, b, ciou=False, eps=1e-7):
    """IoU (or CIoU) of matching rows of a and b, xyxy, shape [..., 4] -> [...]."""
    ax1, ay1, ax2, ay2 = a.unbind(-1)
    bx1, by1, bx2, by2 = b.unbind(-1)
    w1, h1 = (ax2 - ax1).clamp(min=0), (ay2 - ay1).clamp(min=0) + eps
    w2, h2 = (bx2 - bx1).clamp(min=0), (by2 - by1).clamp(min=0) + eps
    inter = (torch.min(ax2, bx2) - torch.max(ax1, bx1)).clamp(min=0) * \
            (torch.min(ay2, by2) - torch.max(ay1, by1)).clamp(min=0)
    union = w1 * h1 + w2 * h2 - inter + eps
    iou = inter / union
    if not ciou:
        return iou
    cw = torch.max(ax2, bx2) - torch.min(ax1, bx1)
    ch = torch.max(ay2, by2) - torch.min(ay1, by1)
    c2 = cw ** 2 + ch ** 2 + eps
    rho2 = ((bx1 + bx2 - ax1 - ax2) ** 2 + (by1 + by2 - ay1 - ay2) ** 2) / 4
    v = (4 / math.pi ** 2) * (torch.atan(w2 / h2) - torch.atan(w1 / h1)).pow(2)
    with torch.no_grad():
        alpha = v / (v - iou + (1 + eps))
    return iou - (rho2 / c2 + v * alpha)


class TaskAlignedAssigner:
    """Assigns each ground-truth box its top-k anchors by score^alpha * IoU^beta among anchors
    whose centre lies in the box. Boxes smaller than a stride are widened for the centre test so
    that distant panels (a few pixels wide) still get candidates."""

    def __init__(self, topk=10, alpha=0.5, beta=6.0, eps=1e-9):
        self.topk, self.alpha, self.beta, self.eps = topk, alpha, beta, eps

    @torch.no_grad()
    def __call__(self, pd_scores, pd_boxes, anchors, strides, gt_labels, gt_boxes, gt_mask):
        b, a, nc = pd_scores.shape
        m = gt_boxes.shape[1]
        if m == 0:
            return (torch.zeros(b, a, 4), torch.zeros(b, a, nc), torch.zeros(b, a, dtype=torch.bool))
        # centre-in-box test with boxes widened to at least one stride
        cxy = (gt_boxes[..., :2] + gt_boxes[..., 2:]) / 2                      # [b, m, 2]
        half = ((gt_boxes[..., 2:] - gt_boxes[..., :2]) / 2).unsqueeze(2)      # [b, m, 1, 2]
        half = torch.max(half, strides.view(1, 1, a, 1) * 0.5)                 # [b, m, a, 2]
        delta = (anchors.view(1, 1, a, 2) - cxy.unsqueeze(2)).abs()
        in_gt = (delta < half).all(-1) & gt_mask.view(b, m, 1)                 # [b, m, a]

        overlaps = torch.zeros(b, m, a)
        scores = torch.zeros(b, m, a)
        bi, mi, ai = in_gt.nonzero(as_tuple=True)
        if bi.numel():
            overlaps[bi, mi, ai] = box_iou_pairwise(gt_boxes[bi, mi], pd_boxes[bi, ai]).clamp(min=0)
            scores[bi, mi, ai] = pd_scores[bi, ai, gt_labels[bi, mi]]
        metric = scores.pow(self.alpha) * overlaps.pow(self.beta)

        k = min(self.topk, a)
        top = torch.topk(metric, k, dim=-1).indices                             # [b, m, k]
        mask_top = torch.zeros(b, m, a, dtype=torch.bool)
        mask_top.scatter_(-1, top, True)
        mask_pos = mask_top & in_gt
        # an anchor claimed by several boxes keeps the one it overlaps most
        fg = mask_pos.sum(1)
        if (fg > 1).any():
            best = overlaps.argmax(1)                                            # [b, a]
            multi = (fg > 1).unsqueeze(1).expand(-1, m, -1)
            only_best = F.one_hot(best, m).permute(0, 2, 1).bool()
            mask_pos = torch.where(multi, only_best & in_gt, mask_pos)
        fg_mask = mask_pos.any(1)
        gt_idx = mask_pos.float().argmax(1)                                      # [b, a]

        batch = torch.arange(b).view(-1, 1)
        t_labels = gt_labels[batch, gt_idx]                                      # [b, a]
        t_boxes = gt_boxes[batch, gt_idx]                                        # [b, a, 4]
        metric = metric * mask_pos
        pos_metric_max = metric.amax(-1, keepdim=True)
        pos_overlap_max = (overlaps * mask_pos).amax(-1, keepdim=True)
        norm = (metric * pos_overlap_max / (pos_metric_max + self.eps)).amax(1)   # [b, a]
        t_scores = F.one_hot(t_labels.clamp(min=0), nc).float() * (norm * fg_mask).unsqueeze(-1)
        return t_boxes, t_scores, fg_mask


class DetectionLoss:
    def __init__(self, nc, strides, box_gain=7.5, cls_gain=0.5, dfl_gain=1.5):
        self.nc, self.strides = nc, tuple(strides)
        self.gains = (box_gain, cls_gain, dfl_gain)
        self.assigner = TaskAlignedAssigner()
        self.bins = torch.arange(REG_MAX, dtype=torch.float32)

    def __call__(self, maps, targets):
        """maps: list of [B, C, H, W]; targets: list (per image) of [n, 5] (cls, x1, y1, x2, y2 px),
        class -1 for ignore regions."""
        b = maps[0].shape[0]
        anchors, strides = make_anchors([m.shape[2:] for m in maps], self.strides)  # grid units
        flat = flatten_maps(maps)                                                # [b, a, c]
        box_logits, cls_logits = flat[..., : 4 * REG_MAX], flat[..., 4 * REG_MAX:]
        a = flat.shape[1]
        prob = box_logits.view(b, a, 4, REG_MAX).softmax(-1)
        dist = (prob * self.bins).sum(-1)                                         # stride units
        pts = anchors.unsqueeze(0)
        pd_boxes = torch.cat((pts - dist[..., :2], pts + dist[..., 2:]), -1) * strides  # pixels

        ignores = [t[t[:, 0] < 0, 1:5] if len(t) else t[:, 1:5] for t in targets]
        targets = [t[t[:, 0] >= 0] if len(t) else t for t in targets]
        m = max((len(t) for t in targets), default=0)
        gt_labels = torch.zeros(b, m, dtype=torch.long)
        gt_boxes = torch.zeros(b, m, 4)
        gt_mask = torch.zeros(b, m, dtype=torch.bool)
        for i, t in enumerate(targets):
            if len(t):
                gt_labels[i, : len(t)] = t[:, 0].long()
                gt_boxes[i, : len(t)] = t[:, 1:5]
                gt_mask[i, : len(t)] = True

        px_anchors = anchors * strides
        t_boxes, t_scores, fg = self.assigner(cls_logits.detach().sigmoid(), pd_boxes.detach(),
                                              px_anchors, strides.squeeze(-1), gt_labels, gt_boxes, gt_mask)
        score_sum = max(t_scores.sum().item(), 1.0)
        bce = F.binary_cross_entropy_with_logits(cls_logits, t_scores, reduction="none")
        dont_care = self.in_ignore(ignores, px_anchors, strides.squeeze(-1), b) & ~fg
        loss_cls = (bce * (~dont_care).unsqueeze(-1)).sum() / score_sum

        loss_box = torch.zeros(())
        loss_dfl = torch.zeros(())
        if fg.any():
            weight = t_scores.sum(-1)[fg]
            iou = box_iou_pairwise(pd_boxes[fg], t_boxes[fg], ciou=True)
            loss_box = ((1.0 - iou) * weight).sum() / score_sum
            s = strides.expand(b, a, 1)[fg]
            anc = pts.expand(b, a, 2)[fg]
            tb = t_boxes[fg] / s
            ltrb = torch.cat((anc - tb[:, :2], tb[:, 2:] - anc), -1).clamp(0, REG_MAX - 1 - 0.01)
            logits = box_logits[fg].view(-1, REG_MAX)
            tl = ltrb.view(-1).floor().long()
            wl = (tl + 1).float() - ltrb.view(-1)
            dfl = F.cross_entropy(logits, tl, reduction="none") * wl + \
                F.cross_entropy(logits, tl + 1, reduction="none") * (1 - wl)
            loss_dfl = (dfl.view(-1, 4).mean(-1) * weight).sum() / score_sum

        g = self.gains
        total = (g[0] * loss_box + g[1] * loss_cls + g[2] * loss_dfl) * b
        return total, torch.stack((loss_box.detach(), loss_cls.detach(), loss_dfl.detach()))

    @staticmethod
    def in_ignore(ignores, anchors, strides, b):
        """[b, a] anchors whose centre lies in an ignore box (widened to a stride, as the assigner's
        centre test, so that far objects a few pixels wide cover their anchors)."""
        out = torch.zeros(b, anchors.shape[0], dtype=torch.bool)
        for i, ig in enumerate(ignores):
            if not len(ig):
                continue
            c = (ig[:, :2] + ig[:, 2:]) / 2                                       # [m, 2]
            half = torch.max(((ig[:, 2:] - ig[:, :2]) / 2).unsqueeze(1), strides.view(1, -1, 1) * 0.5)  # [m, a, 2]
            out[i] = ((anchors.unsqueeze(0) - c.unsqueeze(1)).abs() < half).all(-1).any(0)
        return out
