"""Small anchor-free YOLO-style detector (YOLOv8-like head, DFL with reg_max 16).

Two level sets: strides 8/16/32 (the YOLOv8 layout) or 4/8/16, where a stride-4 level fed from
the backbone's stride-4 stage gives the elements of a distant barrier row, 6-12 px wide and
overlapping their neighbours, anchor cells of their own. The network returns its three raw head
maps [B, 4*reg_max + nc, H, W], finest first; decoding lives in `decode.py` so that every export
form shares the same weights and the same maths.

The activation is SiLU, as in YOLOv8, or leaky ReLU: OpenCV DNN 4.6 runs SiLU as a Sigmoid and a
Mul of their own after each convolution, and their exponentials are about a third of the
network's time there, where a (leaky) ReLU is folded into the convolution and costs nothing.
"""
import torch
import torch.nn as nn

CLASS_NAMES = ["barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"]
STRIDES = (8, 16, 32)  # the YOLOv8 level set: what checkpoints without "strides" hold (train.py trains 4,8,16)
LEVEL_SETS = ((8, 16, 32), (4, 8, 16))
REG_MAX = 16
ACTIVATIONS = {"silu": nn.SiLU, "leaky_relu": lambda: nn.LeakyReLU(0.1)}
ACT = "silu"  # what checkpoints without "act" hold (train.py trains leaky_relu)


class Conv(nn.Module):
    """Conv + BatchNorm + activation (SiLU until the model sets its own, or none with act=False);
    BN is folded into the conv before export. `g`: groups (depthwise when g = c1 = c2)."""

    def __init__(self, c1, c2, k=3, s=1, g=1, act=True):
        super().__init__()
        self.conv = nn.Conv2d(c1, c2, k, s, k // 2, groups=g, bias=False)
        self.bn = nn.BatchNorm2d(c2, eps=1e-3, momentum=0.03)
        self.act = nn.SiLU() if act else nn.Identity()

    def forward(self, x):
        return self.act(self.bn(self.conv(x)))

    def fuse(self):
        w = self.conv.weight
        std = (self.bn.running_var + self.bn.eps).sqrt()
        fused = nn.Conv2d(self.conv.in_channels, self.conv.out_channels, self.conv.kernel_size,
                          self.conv.stride, self.conv.padding, groups=self.conv.groups, bias=True)
        fused.weight.data = w * (self.bn.weight / std).reshape(-1, 1, 1, 1)
        fused.bias.data = self.bn.bias - self.bn.running_mean * self.bn.weight / std
        self.conv = fused
        self.bn = nn.Identity()


class Bottleneck(nn.Module):
    def __init__(self, c, shortcut=True):
        super().__init__()
        self.cv1 = Conv(c, c, 3)
        self.cv2 = Conv(c, c, 3)
        self.add = shortcut

    def forward(self, x):
        y = self.cv2(self.cv1(x))
        return x + y if self.add else y


class C2f(nn.Module):
    """CSP block with two halves, as in YOLOv8: cheap and exports to plain Conv/Concat."""

    def __init__(self, c1, c2, n=1, shortcut=True):
        super().__init__()
        self.c = c2 // 2
        self.cv1 = Conv(c1, 2 * self.c, 1)
        self.cv2 = Conv((2 + n) * self.c, c2, 1)
        self.m = nn.ModuleList(Bottleneck(self.c, shortcut) for _ in range(n))

    def forward(self, x):
        y = self.cv1(x)
        # Channel slicing instead of chunk(): both export the same, slicing is clearer in ONNX.
        parts = [y[:, : self.c], y[:, self.c:]]
        for m in self.m:
            parts.append(m(parts[-1]))
        return self.cv2(torch.cat(parts, 1))


class SPPF(nn.Module):
    def __init__(self, c1, c2, k=5):
        super().__init__()
        c_ = c1 // 2
        self.cv1 = Conv(c1, c_, 1)
        self.cv2 = Conv(c_ * 4, c2, 1)
        self.m = nn.MaxPool2d(k, 1, k // 2)

    def forward(self, x):
        x = self.cv1(x)
        y1 = self.m(x)
        y2 = self.m(y1)
        return self.cv2(torch.cat((x, y1, y2, self.m(y2)), 1))


class HeadLevel(nn.Module):
    """Decoupled box (DFL bins) and class branches of one level, concatenated like Ultralytics."""

    def __init__(self, c, nc, cbox, ccls):
        super().__init__()
        self.box = nn.Sequential(Conv(c, cbox, 3), Conv(cbox, cbox, 3), nn.Conv2d(cbox, 4 * REG_MAX, 1))
        self.cls = nn.Sequential(Conv(c, ccls, 3), Conv(ccls, ccls, 3), nn.Conv2d(ccls, nc, 1))

    def forward(self, x):
        return torch.cat((self.box(x), self.cls(x)), 1)


class LightHeadLevel(HeadLevel):
    """One 3x3 conv per branch: the stride-4 level has four times the cells of stride 8."""

    def __init__(self, c, nc, cbox, ccls):
        nn.Module.__init__(self)
        self.box = nn.Sequential(Conv(c, cbox, 3), nn.Conv2d(cbox, 4 * REG_MAX, 1))
        self.cls = nn.Sequential(Conv(c, ccls, 3), nn.Conv2d(ccls, nc, 1))


class RoadworkYolo(nn.Module):
    def __init__(self, nc=4, width=(16, 32, 48, 64, 96), head=(32, 48), strides=STRIDES, act=ACT):
        super().__init__()
        w0, w1, w2, w3, w4 = width
        strides = tuple(int(s) for s in strides)
        if strides not in LEVEL_SETS:
            raise ValueError(f"strides {strides}: expected one of {LEVEL_SETS}")
        if act not in ACTIVATIONS:
            raise ValueError(f"activation '{act}': expected one of {', '.join(ACTIVATIONS)}")
        self.nc = nc
        self.width, self.head_width, self.strides, self.act = tuple(width), tuple(head), strides, act
        self.stem = Conv(3, w0, 3, 2)
        self.s2 = nn.Sequential(Conv(w0, w1, 3, 2), C2f(w1, w1, 1))
        self.s3 = nn.Sequential(Conv(w1, w2, 3, 2), C2f(w2, w2, 1))
        self.s4 = nn.Sequential(Conv(w2, w3, 3, 2), C2f(w3, w3, 1))
        self.s5 = nn.Sequential(Conv(w3, w4, 3, 2), C2f(w4, w4, 1), SPPF(w4, w4))
        self.up = nn.Upsample(scale_factor=2, mode="nearest")
        self.td4 = C2f(w4 + w3, w3, 1, shortcut=False)
        self.td3 = C2f(w3 + w2, w2, 1, shortcut=False)
        self.down3 = Conv(w2, w2, 3, 2)
        self.bu4 = C2f(w2 + w3, w3, 1, shortcut=False)
        if strides[0] == 8:
            self.down4 = Conv(w3, w3, 3, 2)
            self.bu5 = C2f(w3 + w4, w4, 1, shortcut=False)
            self.heads = nn.ModuleList(HeadLevel(c, nc, head[0], head[1]) for c in (w2, w3, w4))
        else:
            # Stride 4: one more top-down step onto the stride-4 stage, the bottom-up path starts
            # there, and P5 only feeds context into the top-down path.
            c2 = w1 * 3 // 4
            self.td2 = C2f(w2 + w1, c2, 1, shortcut=False)
            self.down2 = Conv(c2, c2, 3, 2)
            self.bu3 = C2f(c2 + w2, w2, 1, shortcut=False)
            self.heads = nn.ModuleList([LightHeadLevel(c2, nc, c2, head[0]),
                                        HeadLevel(w2, nc, head[0], head[1]), HeadLevel(w3, nc, head[0], head[1])])
        for m in self.modules():
            if isinstance(m, Conv):
                m.act = ACTIVATIONS[act]()
        self._init_bias()

    def _init_bias(self):
        # Class prior as in YOLOv8: few objects per image, so start with low scores.
        import math
        for head, s in zip(self.heads, self.strides):
            head.box[-1].bias.data[:] = 1.0
            head.cls[-1].bias.data[:] = math.log(5 / self.nc / (640 / s) ** 2)

    def forward(self, x):
        p2 = self.s2(self.stem(x))
        p3 = self.s3(p2)
        p4 = self.s4(p3)
        p5 = self.s5(p4)
        n4 = self.td4(torch.cat((self.up(p5), p4), 1))
        if self.strides[0] == 8:
            o3 = self.td3(torch.cat((self.up(n4), p3), 1))
            o4 = self.bu4(torch.cat((self.down3(o3), n4), 1))
            o5 = self.bu5(torch.cat((self.down4(o4), p5), 1))
            levels = (o3, o4, o5)
        else:
            n3 = self.td3(torch.cat((self.up(n4), p3), 1))
            o2 = self.td2(torch.cat((self.up(n3), p2), 1))
            o3 = self.bu3(torch.cat((self.down2(o2), n3), 1))
            o4 = self.bu4(torch.cat((self.down3(o3), n4), 1))
            levels = (o2, o3, o4)
        return [h(f) for h, f in zip(self.heads, levels)]

    def fuse(self):
        return fuse_batch_norms(self)


def fuse_batch_norms(net):
    """Folds every Conv's batch norm into its convolution, as the export does; returns `net`."""
    for m in net.modules():
        if isinstance(m, Conv) and isinstance(m.bn, nn.BatchNorm2d):
            m.fuse()
    return net


def count_parameters(model):
    return sum(p.numel() for p in model.parameters())
