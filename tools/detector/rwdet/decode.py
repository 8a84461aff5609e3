"""Decoding the raw head maps into boxes, in three forms that give the same numbers:

* `decode_maps`         reference maths used by training and evaluation (any batch size);
* `OpenCVDecoded`       export wrapper built only from ops OpenCV 4.6 DNN runs (4-D channel
                        slices, Softmax on axis 1, 1x1 convs, constant adds, one 4-D->3-D reshape);
* `UltralyticsDecoded`  export wrapper that reproduces the Ultralytics Detect head graph
                        (view to 3-D, transpose, softmax, split/chunk, shape-computing reshape):
                        what a real Ultralytics export looks like, for the conversion tool's test.

All produce [B, 4 + nc, N]: cx, cy, w, h in input pixels, then sigmoid class scores, anchors in
level order (finest stride first), row-major within a level.
"""
import torch
import torch.nn as nn

from .model import REG_MAX


def make_anchors(shapes, strides, offset=0.5, dtype=torch.float32):
    points, stride_col = [], []
    for (h, w), s in zip(shapes, strides):
        sy, sx = torch.meshgrid(torch.arange(h, dtype=dtype) + offset,
                                torch.arange(w, dtype=dtype) + offset, indexing="ij")
        points.append(torch.stack((sx, sy), -1).reshape(-1, 2))
        stride_col.append(torch.full((h * w, 1), float(s), dtype=dtype))
    return torch.cat(points), torch.cat(stride_col)


def dfl_expectation(box_logits):
    """[B, A, 4*REG_MAX] logits -> [B, A, 4] distances in stride units."""
    b, a, _ = box_logits.shape
    prob = box_logits.view(b, a, 4, REG_MAX).softmax(-1)
    bins = torch.arange(REG_MAX, dtype=prob.dtype, device=prob.device)
    return (prob * bins).sum(-1)


def flatten_maps(maps):
    """List of [B, C, H, W] -> [B, A, C]."""
    return torch.cat([m.flatten(2) for m in maps], 2).permute(0, 2, 1)


def decode_maps(maps, nc, strides):
    """Reference decode: [B, 4 + nc, A] like Ultralytics' output."""
    anchors, stride = make_anchors([m.shape[2:] for m in maps], strides)
    flat = flatten_maps(maps)
    dist = dfl_expectation(flat[..., : 4 * REG_MAX])
    lt, rb = dist[..., :2], dist[..., 2:]
    xy = (anchors + (rb - lt) / 2) * stride
    wh = (lt + rb) * stride
    scores = flat[..., 4 * REG_MAX:].sigmoid()
    return torch.cat((xy, wh, scores), -1).permute(0, 2, 1)


class OpenCVDecoded(nn.Module):
    """Raw maps -> [1, 4+nc, N] with 4-D tensors until the final flatten (OpenCV 4.6 safe)."""

    def __init__(self, model, input_hw):
        super().__init__()
        self.model = model
        self.nc = model.nc
        h, w = input_hw
        proj = torch.arange(REG_MAX, dtype=torch.float32).reshape(1, REG_MAX, 1, 1)
        self.register_buffer("proj", proj)
        self.levels = []
        for i, s in enumerate(model.strides):
            gh, gw = h // s, w // s
            sy, sx = torch.meshgrid(torch.arange(gh, dtype=torch.float32) + 0.5,
                                    torch.arange(gw, dtype=torch.float32) + 0.5, indexing="ij")
            # cx = (ax + (r - l)/2) * s, cy = (ay + (b - t)/2) * s, w = (l + r) * s, h = (t + b) * s
            offset = torch.stack((sx * s, sy * s, torch.zeros_like(sx), torch.zeros_like(sy))).unsqueeze(0)
            mix = torch.tensor([[-0.5, 0, 0.5, 0], [0, -0.5, 0, 0.5], [1, 0, 1, 0], [0, 1, 0, 1]],
                               dtype=torch.float32) * s
            self.register_buffer(f"offset{i}", offset)
            self.register_buffer(f"mix{i}", mix.reshape(4, 4, 1, 1))
            self.levels.append(gh * gw)

    def forward(self, x):
        boxes, scores = [], []
        for i, m in enumerate(self.model(x)):
            sides = []
            for k in range(4):
                p = m[:, k * REG_MAX:(k + 1) * REG_MAX].softmax(1)
                sides.append(nn.functional.conv2d(p, self.proj))
            d = torch.cat(sides, 1)
            b = nn.functional.conv2d(d, getattr(self, f"mix{i}")) + getattr(self, f"offset{i}")
            boxes.append(b.reshape(1, 4, self.levels[i]))
            scores.append(m[:, 4 * REG_MAX:].sigmoid().reshape(1, self.nc, self.levels[i]))
        return torch.cat((torch.cat(boxes, 2), torch.cat(scores, 2)), 1)


class UltralyticsDecoded(nn.Module):
    """The Ultralytics Detect head's export graph, op for op (3-D view/transpose/softmax,
    split, chunk, shape-derived reshape, anchors and strides as constants)."""

    def __init__(self, model, input_hw):
        super().__init__()
        self.model = model
        self.nc = model.nc
        self.no = model.nc + 4 * REG_MAX
        h, w = input_hw
        anchors, strides = make_anchors([(h // s, w // s) for s in model.strides], model.strides)
        self.register_buffer("anchors", anchors.transpose(0, 1).contiguous())  # [2, A]
        self.register_buffer("strides", strides.transpose(0, 1).contiguous())  # [1, A]
        self.dfl = nn.Conv2d(REG_MAX, 1, 1, bias=False).requires_grad_(False)
        self.dfl.weight.data[:] = torch.arange(REG_MAX, dtype=torch.float32).view(1, REG_MAX, 1, 1)

    def forward(self, x):
        xs = self.model(x)
        shape = xs[0].shape
        x_cat = torch.cat([xi.view(shape[0], self.no, -1) for xi in xs], 2)
        box, cls = x_cat.split((REG_MAX * 4, self.nc), 1)
        b, _, a = box.shape
        dist = self.dfl(box.view(b, 4, REG_MAX, a).transpose(2, 1).softmax(1)).view(b, 4, a)
        lt, rb = dist.chunk(2, 1)
        anchor = self.anchors.unsqueeze(0)
        x1y1 = anchor - lt
        x2y2 = anchor + rb
        dbox = torch.cat(((x1y1 + x2y2) / 2, x2y2 - x1y1), 1) * self.strides
        return torch.cat((dbox, cls.sigmoid()), 1)
