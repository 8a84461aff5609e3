"""Rendered barriers and panels composited onto real photographs.

No real labelled photographs of German barriers and vertical panels exist here, so the network
would otherwise only ever see them in front of the renderer's roads, trees and sky, and could
learn "rendered background" as part of the class. Cutting them out of the renders by their
object masks (`roadwork-sim render-dataset --masks`) and pasting them into real street photos
shows the class in front of real backgrounds, and shows the real backgrounds' own clutter next to
it as what is not a barrier.

A sprite is one labelled object of a rendered frame: its pixels, its mask as alpha (edges
softened by a pixel) and its class, kept at the network input's scale. Pasting picks a sprite,
scales it, stands it on the ground part of the photograph (its bottom in the lower half), never
over a labelled object, and adds its label."""
import json
import os
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from .data import letterbox_params

COMPOSITE_CLASSES = (0, 2, 3)  # barrier, panel_pass_left, panel_pass_right: the classes without real photos


class SpriteBank:
    def __init__(self, roots, input_w=640, input_h=352, per_class=1500, frames=900, min_height=10, seed=0,
                 log=print):
        """Sprites of up to `per_class` objects per class, cut from up to `frames` random frames of
        the render folders that have masks/ (each frame read once)."""
        rng = np.random.default_rng(seed)
        candidates = []  # (root, record) of frames holding an object of a composited class
        for root in roots:
            if isinstance(root, str) and os.path.isdir(os.path.join(root, "masks")):
                index = os.path.join(root, "frames.jsonl")
                if not os.path.exists(index):
                    continue
                with open(index) as f:
                    for line in f:
                        rec = json.loads(line)
                        if any(t.get("class_id", -1) in COMPOSITE_CLASSES for t in rec.get("truth", [])):
                            candidates.append((root, rec))
        pick = [candidates[int(k)] for k in rng.permutation(len(candidates))[:frames]]
        with ThreadPoolExecutor(4) as pool:
            cut = list(pool.map(lambda c: self._cut_frame(*c, input_w, input_h, min_height), pick))
        self.sprites = []  # (class, BGR uint8, alpha float32 0..1)
        counts = {c: 0 for c in COMPOSITE_CLASSES}
        for sprites in cut:
            for s in sprites:
                if counts[s[0]] < per_class:
                    self.sprites.append(s)
                    counts[s[0]] += 1
        log(f"sprites for compositing: {counts} from {len(pick)} frames of {len(roots)} folders")

    def __len__(self):
        return len(self.sprites)

    @staticmethod
    def _cut_frame(root, rec, input_w, input_h, min_height):
        """The sprites of one frame: its whole, unoccluded objects of the composited classes."""
        name = rec["name"]
        img = cv2.imread(os.path.join(root, "images", name + ".jpg"), cv2.IMREAD_COLOR)
        if img is None:
            img = cv2.imread(os.path.join(root, "images", name + ".png"), cv2.IMREAD_COLOR)
        mask = cv2.imread(os.path.join(root, "masks", name + ".png"), cv2.IMREAD_UNCHANGED)
        if img is None or mask is None or mask.shape[:2] != img.shape[:2]:
            return []
        scale = letterbox_params(img.shape[1], img.shape[0], input_w, input_h)[0]
        out = []
        for t in rec.get("truth", []):
            # Only (nearly) whole objects: one cut by the image border or mostly hidden would
            # paste as a fragment with a full label.
            if (t.get("class_id", -1) not in COMPOSITE_CLASSES or t.get("visible_fraction", 1.0) < 0.85
                    or t.get("in_view_fraction", 1.0) < 0.99):
                continue
            alpha = (mask == int(t["object_id"])).astype(np.uint8)
            ys, xs = np.nonzero(alpha)
            if len(xs) < 20:
                continue
            x0, x1, y0, y1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
            if (y1 - y0) * scale < min_height:
                continue
            pad = 2
            x0, y0 = max(0, x0 - pad), max(0, y0 - pad)
            x1, y1 = min(img.shape[1], x1 + pad), min(img.shape[0], y1 + pad)
            size = (max(1, int(round((x1 - x0) * scale))), max(1, int(round((y1 - y0) * scale))))
            pix = cv2.resize(img[y0:y1, x0:x1], size, interpolation=cv2.INTER_AREA)
            a = cv2.resize(alpha[y0:y1, x0:x1].astype(np.float32), size, interpolation=cv2.INTER_AREA)
            out.append((int(t["class_id"]), pix, a))
        return out

    def paste(self, img, lab, rng, count, content=None):
        """Pastes `count` sprites into the input-sized BGR image (in place) and returns the labels
        with theirs appended. content: (x0, y0, x1, y1) of the photograph inside the letterbox."""
        h, w = img.shape[:2]
        cx0, cy0, cx1, cy1 = content or (0, 0, w, h)
        rows = [lab]
        taken = [r[1:5] for r in lab if r[0] >= 0]
        for _ in range(count):
            c, pix, alpha = self.sprites[int(rng.integers(len(self.sprites)))]
            s = float(np.exp(rng.uniform(np.log(0.7), np.log(3.0))))
            sw, sh = max(2, int(pix.shape[1] * s)), max(4, int(pix.shape[0] * s))
            if sw >= cx1 - cx0 or sh >= cy1 - cy0:
                continue
            p = cv2.resize(pix, (sw, sh), interpolation=cv2.INTER_LINEAR)
            a = cv2.GaussianBlur(cv2.resize(alpha, (sw, sh), interpolation=cv2.INTER_LINEAR), (3, 3), 0)[..., None]
            if rng.random() < 0.5:  # a mirrored panel is the other panel
                p, a = p[:, ::-1], a[:, ::-1]
                c = {2: 3, 3: 2}.get(c, c)
            for _try in range(6):
                x0 = int(rng.integers(cx0, cx1 - sw + 1))
                bottom = int(rng.uniform(cy0 + 0.5 * (cy1 - cy0), cy1))
                y0 = max(cy0, bottom - sh)
                box = np.array([x0, y0, x0 + sw, y0 + sh], np.float32)
                if all(box[2] <= t[0] or box[0] >= t[2] or box[3] <= t[1] or box[1] >= t[3] for t in taken):
                    break
            else:
                continue
            region = img[y0:y0 + sh, x0:x0 + sw].astype(np.float32)
            # The sprite takes on a little of the photograph's light: renders are evenly lit.
            gain = float(np.clip(region.mean() / max(p.mean(), 1.0), 0.6, 1.4)) ** 0.5
            blended = region * (1 - a) + np.clip(p.astype(np.float32) * gain, 0, 255) * a
            img[y0:y0 + sh, x0:x0 + sw] = blended.astype(np.uint8)
            ys, xs = np.nonzero(a[..., 0] > 0.5)
            if not len(xs):
                continue
            tight = np.array([x0 + xs.min(), y0 + ys.min(), x0 + xs.max() + 1, y0 + ys.max() + 1], np.float32)
            rows.append(np.concatenate(([c], tight)).astype(np.float32)[None])
            taken.append(tight)
        return np.concatenate(rows) if len(rows) > 1 else lab
