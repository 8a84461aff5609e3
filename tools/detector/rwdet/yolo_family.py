"""YOLOv8 and YOLO11 detection networks as the public architecture descriptions give them (the
model tables per scale, the block definitions C2f, C3k2/C3k, SPPF, C2PSA with its attention, the
decoupled DFL head), written here so that the converter can be tested on networks of the real
families without Ultralytics, which cannot be installed here.

    net = build("yolo11", "n", nc=4)         # raw head maps [1, 64 + nc, H/s, W/s], s = 8, 16, 32
    UltralyticsDecoded(net, (352, 640))      # what `yolo export format=onnx` writes (decode.py)

Weights are random: the tests compare one runtime with another, not detections with truth. Module
and attribute names follow the descriptions (cv1, cv2, m, qkv, pe, proj, ffn, cv2/cv3 of the head),
so a reader who knows the originals finds their way; the code is this project's own. Conv and
SPPF come from `model.py`, whose network is built from the same YOLOv8 blocks.
"""
import math

import torch
import torch.nn as nn

# Conv (batch norm, SiLU or none, groups) and SPPF are YOLOv8's blocks as the project's own
# network already has them.
from .model import REG_MAX, SPPF, Conv, fuse_batch_norms

# scale -> (depth multiple, width multiple, max channels), per family.
SCALES = {
    "yolov8": {"n": (0.33, 0.25, 1024), "s": (0.33, 0.50, 1024), "m": (0.67, 0.75, 768)},
    "yolo11": {"n": (0.50, 0.25, 1024), "s": (0.50, 0.50, 1024), "m": (0.50, 1.00, 512)},
}


def _divisible(x, d=8):
    return int(math.ceil(x / d) * d)


def DWConv(c1, c2, k=1, s=1, act=True):
    return Conv(c1, c2, k, s, g=math.gcd(c1, c2), act=act)


class Bottleneck(nn.Module):
    def __init__(self, c1, c2, shortcut=True, k=(3, 3), e=0.5):
        super().__init__()
        c_ = int(c2 * e)
        self.cv1 = Conv(c1, c_, k[0])
        self.cv2 = Conv(c_, c2, k[1])
        self.add = shortcut and c1 == c2

    def forward(self, x):
        y = self.cv2(self.cv1(x))
        return x + y if self.add else y


class C2f(nn.Module):
    """Split in two halves, a chain of bottlenecks on the second, every intermediate concatenated."""

    def __init__(self, c1, c2, n=1, shortcut=False, e=0.5):
        super().__init__()
        self.c = int(c2 * e)
        self.cv1 = Conv(c1, 2 * self.c, 1)
        self.cv2 = Conv((2 + n) * self.c, c2, 1)
        self.m = nn.ModuleList(self._block(shortcut) for _ in range(n))

    def _block(self, shortcut):
        return Bottleneck(self.c, self.c, shortcut, k=(3, 3), e=1.0)

    def forward(self, x):
        y = list(self.cv1(x).chunk(2, 1))
        for m in self.m:
            y.append(m(y[-1]))
        return self.cv2(torch.cat(y, 1))


class C3k(nn.Module):
    """The C3 block (two 1x1 branches, bottlenecks on one) used inside C3k2."""

    def __init__(self, c1, c2, n=2, shortcut=True, e=0.5, k=3):
        super().__init__()
        c_ = int(c2 * e)
        self.cv1 = Conv(c1, c_, 1)
        self.cv2 = Conv(c1, c_, 1)
        self.cv3 = Conv(2 * c_, c2, 1)
        self.m = nn.Sequential(*(Bottleneck(c_, c_, shortcut, k=(k, k), e=1.0) for _ in range(n)))

    def forward(self, x):
        return self.cv3(torch.cat((self.m(self.cv1(x)), self.cv2(x)), 1))


class C3k2(C2f):
    """YOLO11's C2f whose inner blocks are bottlenecks or, with c3k, C3k blocks."""

    def __init__(self, c1, c2, n=1, c3k=False, e=0.5, shortcut=True):
        self.c3k = c3k
        super().__init__(c1, c2, n, shortcut, e)

    def _block(self, shortcut):
        return C3k(self.c, self.c, 2, shortcut) if self.c3k else Bottleneck(self.c, self.c, shortcut)


class Attention(nn.Module):
    """Multi-head self-attention over the H*W positions of a feature map, with a depthwise
    positional convolution on the values (C2PSA)."""

    def __init__(self, dim, num_heads=8, attn_ratio=0.5):
        super().__init__()
        self.num_heads = num_heads
        self.head_dim = dim // num_heads
        self.key_dim = int(self.head_dim * attn_ratio)
        self.scale = self.key_dim ** -0.5
        self.qkv = Conv(dim, dim + 2 * self.key_dim * num_heads, 1, act=False)
        self.proj = Conv(dim, dim, 1, act=False)
        self.pe = Conv(dim, dim, 3, g=dim, act=False)

    def forward(self, x):
        b, c, h, w = x.shape
        n = h * w
        q, k, v = self.qkv(x).view(b, self.num_heads, 2 * self.key_dim + self.head_dim, n).split(
            [self.key_dim, self.key_dim, self.head_dim], dim=2)
        attn = ((q.transpose(-2, -1) @ k) * self.scale).softmax(dim=-1)
        y = (v @ attn.transpose(-2, -1)).view(b, c, h, w) + self.pe(v.reshape(b, c, h, w))
        return self.proj(y)


class PSABlock(nn.Module):
    def __init__(self, c, attn_ratio=0.5, num_heads=4, shortcut=True):
        super().__init__()
        self.attn = Attention(c, num_heads=num_heads, attn_ratio=attn_ratio)
        self.ffn = nn.Sequential(Conv(c, 2 * c, 1), Conv(2 * c, c, 1, act=False))
        self.add = shortcut

    def forward(self, x):
        x = x + self.attn(x) if self.add else self.attn(x)
        return x + self.ffn(x) if self.add else self.ffn(x)


class C2PSA(nn.Module):
    def __init__(self, c1, c2, n=1, e=0.5):
        super().__init__()
        assert c1 == c2
        self.c = int(c1 * e)
        self.cv1 = Conv(c1, 2 * self.c, 1)
        self.cv2 = Conv(2 * self.c, c1, 1)
        self.m = nn.Sequential(*(PSABlock(self.c, attn_ratio=0.5, num_heads=max(self.c // 64, 1)) for _ in range(n)))

    def forward(self, x):
        a, b = self.cv1(x).split((self.c, self.c), dim=1)
        return self.cv2(torch.cat((a, self.m(b)), 1))


class Detect(nn.Module):
    """Decoupled head: per level a box branch (4 sides x 16 DFL bins) and a class branch, concatenated.
    YOLO11's class branch uses depthwise convolutions, YOLOv8's plain ones."""

    def __init__(self, nc, ch, depthwise_cls):
        super().__init__()
        c2 = max(16, ch[0] // 4, 4 * REG_MAX)
        c3 = max(ch[0], min(nc, 100))
        self.cv2 = nn.ModuleList(nn.Sequential(Conv(x, c2, 3), Conv(c2, c2, 3), nn.Conv2d(c2, 4 * REG_MAX, 1)) for x in ch)
        if depthwise_cls:
            self.cv3 = nn.ModuleList(nn.Sequential(nn.Sequential(DWConv(x, x, 3), Conv(x, c3, 1)),
                                                   nn.Sequential(DWConv(c3, c3, 3), Conv(c3, c3, 1)),
                                                   nn.Conv2d(c3, nc, 1)) for x in ch)
        else:
            self.cv3 = nn.ModuleList(nn.Sequential(Conv(x, c3, 3), Conv(c3, c3, 3), nn.Conv2d(c3, nc, 1)) for x in ch)

    def forward(self, xs):
        return [torch.cat((b(x), c(x)), 1) for b, c, x in zip(self.cv2, self.cv3, xs)]


class YoloFamilyNet(nn.Module):
    """Backbone, PAN neck and Detect head of one family and scale; returns the raw head maps
    like `model.RoadworkYolo`, so `decode.py`'s export wrappers apply unchanged."""

    def __init__(self, family, scale, nc=4):
        super().__init__()
        if family not in SCALES:
            raise ValueError(f"family '{family}': expected one of {', '.join(SCALES)}")
        if scale not in SCALES[family]:
            raise ValueError(f"scale '{scale}': expected one of {', '.join(SCALES[family])}")
        depth, width, max_ch = SCALES[family][scale]
        self.family, self.scale, self.nc, self.strides = family, scale, nc, (8, 16, 32)

        def ch(c):
            return _divisible(min(c, max_ch) * width)

        def rep(n):
            return max(round(n * depth), 1) if n > 1 else n

        v11 = family == "yolo11"
        c3k_everywhere = v11 and scale in "mlx"  # the larger YOLO11 scales use C3k inside every C3k2

        def block(c1, c2, n, shortcut, c3k=False, e=0.5):
            if not v11:
                return C2f(c1, c2, rep(n), shortcut)
            return C3k2(c1, c2, rep(n), c3k or c3k_everywhere, e, shortcut=True)

        c64, c128, c256, c512, c1024 = ch(64), ch(128), ch(256), ch(512), ch(1024)
        n_blocks = (2, 2, 2, 2) if v11 else (3, 6, 6, 3)
        self.b0 = Conv(3, c64, 3, 2)
        self.b1 = Conv(c64, c128, 3, 2)
        self.b2 = block(c128, c256 if v11 else c128, n_blocks[0], True, e=0.25)
        c_p2 = c256 if v11 else c128
        self.b3 = Conv(c_p2, c256, 3, 2)
        self.b4 = block(c256, c512 if v11 else c256, n_blocks[1], True, e=0.25)
        c_p3 = c512 if v11 else c256
        self.b5 = Conv(c_p3, c512, 3, 2)
        self.b6 = block(c512, c512, n_blocks[2], True, c3k=True)
        self.b7 = Conv(c512, c1024, 3, 2)
        self.b8 = block(c1024, c1024, n_blocks[3], True, c3k=True)
        self.b9 = SPPF(c1024, c1024, 5)
        self.b10 = C2PSA(c1024, c1024, rep(2)) if v11 else nn.Identity()
        self.up = nn.Upsample(scale_factor=2, mode="nearest")
        n_head = 2 if v11 else 3
        # the neck's blocks have no shortcut in YOLOv8; C3k2 keeps its own default
        self.h13 = block(c1024 + c512, c512, n_head, False)
        self.h16 = block(c512 + c_p3, c256, n_head, False)
        self.h17 = Conv(c256, c256, 3, 2)
        self.h19 = block(c256 + c512, c512, n_head, False)
        self.h20 = Conv(c512, c512, 3, 2)
        self.h22 = block(c512 + c1024, c1024, n_head, False, c3k=True)
        self.detect = Detect(nc, (c256, c512, c1024), depthwise_cls=v11)

    def forward(self, x):
        p3 = self.b4(self.b3(self.b2(self.b1(self.b0(x)))))
        p4 = self.b6(self.b5(p3))
        p5 = self.b10(self.b9(self.b8(self.b7(p4))))
        n4 = self.h13(torch.cat((self.up(p5), p4), 1))
        o3 = self.h16(torch.cat((self.up(n4), p3), 1))
        o4 = self.h19(torch.cat((self.h17(o3), n4), 1))
        o5 = self.h22(torch.cat((self.h20(o4), p5), 1))
        return self.detect([o3, o4, o5])

    def fuse(self):
        return fuse_batch_norms(self)


def build(family, scale="n", nc=4, seed=0, input_hw=(352, 640)):
    """A network of the family with seeded random weights, in eval mode and fused as the export
    sees it. The weights are rescaled so that every convolution's output has unit spread on a
    picture-like input (one pass, layer by layer): untrained networks otherwise fade to near
    zero in depth, and a runtime that drops the attention's scale would go unnoticed on
    logits that small. Class biases spread the scores over 0..1."""
    torch.manual_seed(seed)
    net = YoloFamilyNet(family, scale, nc)
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, nn.BatchNorm2d):
                m.running_mean.uniform_(-0.1, 0.1)
                m.running_var.uniform_(0.5, 1.5)
    net = net.eval().fuse()
    _unit_spread(net, _picture(input_hw, seed))
    with torch.no_grad():
        for head in net.detect.cv3:
            head[-1].weight.mul_(2.0)
            head[-1].bias.uniform_(-3.0, 0.0)
    return net


def _picture(hw, seed):
    """Smooth blobs and edges in [0, 1]: closer to a photograph's statistics than white noise."""
    g = torch.Generator().manual_seed(seed)
    coarse = torch.rand(1, 3, hw[0] // 16, hw[1] // 16, generator=g)
    x = nn.functional.interpolate(coarse, size=hw, mode="bilinear", align_corners=False)
    return (x + 0.1 * torch.rand(1, 3, *hw, generator=g)).clamp(0, 1)


def _unit_spread(net, x):
    def rescale(conv, _inputs, out):
        s = out.std().clamp_min(1e-6)
        conv.weight.div_(s)
        conv.bias.div_(s)
        return out / s

    hooks = [m.register_forward_hook(rescale) for m in net.modules() if isinstance(m, nn.Conv2d)]
    with torch.no_grad():
        net(x)
    for h in hooks:
        h.remove()


def count_parameters(net):
    return sum(p.numel() for p in net.parameters())
