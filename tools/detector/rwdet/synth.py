"""A small stand-in dataset drawn with OpenCV: flat road through a pinhole camera, roadwork objects
and look-alike distractors. Used by the tests and for smoke runs of the training script; the
shipped model is trained on simulator renders (roadwork-sim render-dataset).

Writes the same layout as render-dataset (images/, labels/, dataset.yaml) plus ignore/ with the
boxes of roadwork objects beyond 50 m (neither a hit nor a false positive in evaluation)."""
import argparse
import os

import cv2
import numpy as np

from .model import CLASS_NAMES

W, H = 1820, 940
FX, CX, CY, CAM_H = 1580.0, 910.0, 440.0, 1.4
RED, WHITE, ORANGE, YELLOW = (30, 30, 200), (235, 235, 235), (0, 120, 255), (0, 220, 250)


def project(x, y, z):
    """Vehicle-like frame (x forward, y left, z up) -> pixel."""
    return CX - FX * y / x, CY + FX * (CAM_H - z) / x


def rect(x, y, z0, z1, half_w):
    u0, v1 = project(x, y + half_w, z0)
    u1, v0 = project(x, y - half_w, z1)
    return u0, v0, u1, v1


def draw_stripes(img, box, colors, slant, n):
    u0, v0, u1, v1 = box
    w, h = max(u1 - u0, 1), max(v1 - v0, 1)
    tile = np.zeros((int(h) + 1, int(w) + 1, 3), np.uint8)
    yy, xx = np.mgrid[0:tile.shape[0], 0:tile.shape[1]]
    phase = (yy / h) * n + slant * (xx / w) * n * (w / h) * 2
    tile[:] = np.where(((np.floor(phase) % 2) == 0)[..., None], colors[0], colors[1])
    x0, y0 = int(u0), int(v0)
    x1, y1 = min(x0 + tile.shape[1], W), min(y0 + tile.shape[0], H)
    if x1 <= max(x0, 0) or y1 <= max(y0, 0):
        return
    tile = tile[max(0, -y0):y1 - y0, max(0, -x0):x1 - x0]
    img[max(y0, 0):y1, max(x0, 0):x1] = tile


def render(rng):
    img = np.zeros((H, W, 3), np.uint8)
    sky = np.array([rng.uniform(160, 230), rng.uniform(130, 200), rng.uniform(90, 150)])
    img[: int(CY)] = sky
    img[int(CY):] = (rng.uniform(40, 80), rng.uniform(90, 140), rng.uniform(40, 80))
    road_half = rng.uniform(4, 8)
    pts = [project(200, road_half, 0), project(200, -road_half, 0), project(3, -road_half, 0), project(3, road_half, 0)]
    g = rng.uniform(70, 120)
    cv2.fillConvexPoly(img, np.array(pts, np.int32), (g, g, g))
    for k in range(3, 60, 6):
        a, b = project(k, 0, 0), project(k + 3, 0, 0)
        cv2.line(img, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), (220, 220, 220), 3)

    objects = []
    background = rng.random() < 0.6
    n = int(rng.integers(1, 8))
    for _ in range(n):
        x = rng.uniform(6, 70)
        y = rng.uniform(-road_half - 1, road_half + 1)
        if background:
            kind = rng.choice(["post", "bin", "wall", "car"])
        else:
            kind = rng.choice(["barrier", "panel_l", "panel_r", "cone", "post", "bin"], p=[0.3, 0.25, 0.25, 0.08, 0.06, 0.06])
        objects.append((x, y, kind))
    objects.sort(key=lambda o: -o[0])
    labels, ignore = [], []
    for x, y, kind in objects:
        cls = -1
        if kind == "barrier":
            box = rect(x, y, 0.7, 1.0, 0.9)
            draw_stripes(img, box, (RED, WHITE), 0.0, 1)
            u0, v0, u1, v1 = box
            # vertical stripes: draw as columns
            nst = 7
            for i in range(nst):
                c = RED if i % 2 == 0 else WHITE
                cv2.rectangle(img, (int(u0 + i * (u1 - u0) / nst), int(v0)), (int(u0 + (i + 1) * (u1 - u0) / nst), int(v1)), c, -1)
            for side in (-0.8, 0.8):
                f0, f1 = project(x, y + side, 0.0), project(x, y + side, 0.7)
                cv2.line(img, (int(f0[0]), int(f0[1])), (int(f1[0]), int(f1[1])), (40, 40, 40), max(1, int(3 * 20 / x)))
            full = (u0, v0, u1, project(x, y, 0.0)[1])
            cls = 0
        elif kind in ("panel_l", "panel_r"):
            box = rect(x, y, 0.2, 1.2, 0.14)
            draw_stripes(img, box, (RED, WHITE), 1.0 if kind == "panel_l" else -1.0, 5)
            f = project(x, y, 0.0)
            cv2.rectangle(img, (int(box[0]), int(box[3])), (int(box[2]), int(f[1])), (30, 30, 30), -1)
            full = (box[0], box[1], box[2], f[1])
            cls = 2 if kind == "panel_l" else 3
        elif kind == "cone":
            top, bl, br = project(x, y, 0.75), project(x, y + 0.18, 0), project(x, y - 0.18, 0)
            cv2.fillConvexPoly(img, np.array([top, bl, br], np.int32), ORANGE)
            m0, m1 = project(x, y + 0.1, 0.4), project(x, y - 0.1, 0.5)
            cv2.rectangle(img, (int(m0[0]), int(m1[1])), (int(m1[0]), int(m0[1])), WHITE, -1)
            full = (bl[0], top[1], br[0], bl[1])
            cls = 1
        elif kind == "post":
            box = rect(x, y, 0.0, 1.0, 0.05)
            for i in range(5):
                c = RED if i % 2 == 0 else WHITE
                v0 = box[1] + i * (box[3] - box[1]) / 5
                cv2.rectangle(img, (int(box[0]), int(v0)), (int(box[2]), int(v0 + (box[3] - box[1]) / 5)), c, -1)
        elif kind == "bin":
            box = rect(x, y, 0.0, 1.1, 0.3)
            cv2.rectangle(img, (int(box[0]), int(box[1])), (int(box[2]), int(box[3])), ORANGE, -1)
        elif kind == "wall":
            box = rect(x, y, 0.0, rng.uniform(1, 3), rng.uniform(2, 6))
            gg = rng.uniform(100, 200)
            cv2.rectangle(img, (int(box[0]), int(box[1])), (int(box[2]), int(box[3])), (gg, gg, gg), -1)
        else:
            box = rect(x, y, 0.2, 1.5, 0.9)
            cv2.rectangle(img, (int(box[0]), int(box[1])), (int(box[2]), int(box[3])), tuple(int(c) for c in rng.integers(0, 255, 3)), -1)
        if cls >= 0:
            b = np.clip(np.array(full), [0, 0, 0, 0], [W, H, W, H])
            if b[2] - b[0] < 1 or b[3] - b[1] < 1:
                continue
            (labels if x <= 50 else ignore).append((cls, *b))
    img = np.clip(img.astype(np.float32) * rng.uniform(0.6, 1.3) + rng.normal(0, 4, img.shape), 0, 255).astype(np.uint8)
    return img, labels, ignore


def write_yolo(path, rows):
    with open(path, "w") as f:
        for c, x0, y0, x1, y1 in rows:
            f.write(f"{c} {(x0 + x1) / 2 / W:.6f} {(y0 + y1) / 2 / H:.6f} {(x1 - x0) / W:.6f} {(y1 - y0) / H:.6f}\n")


def make_dataset(out, count, seed):
    rng = np.random.default_rng(seed)
    for sub in ("images", "labels", "ignore"):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
    for i in range(count):
        img, labels, ignore = render(rng)
        name = f"synth_{seed}_{i:05d}"
        cv2.imwrite(os.path.join(out, "images", name + ".jpg"), img, [cv2.IMWRITE_JPEG_QUALITY, 90])
        write_yolo(os.path.join(out, "labels", name + ".txt"), labels)
        write_yolo(os.path.join(out, "ignore", name + ".txt"), ignore)
    with open(os.path.join(out, "dataset.yaml"), "w") as f:
        f.write("path: .\ntrain: images\nval: images\nnames:\n")
        for i, n in enumerate(CLASS_NAMES):
            f.write(f"  {i}: {n}\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", required=True)
    ap.add_argument("--count", type=int, default=64)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    make_dataset(a.out, a.count, a.seed)


if __name__ == "__main__":
    main()
