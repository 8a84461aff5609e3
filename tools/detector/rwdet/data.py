"""YOLO-format detection dataset (images/ + labels/, docs/formats.md), letterboxed to the network
input once and kept in memory, with the training augmentations.

Besides the labels, every image has "ignore" boxes: roadwork objects in view that carry no label
(beyond 50 m, mostly hidden or cut off, tiny), from the set's frames.jsonl (render-dataset) or
ignore/<name>.txt (synth.py). Evaluation counts a detection there as neither hit nor false
positive; training treats them as "don't care" areas instead of background, so that a panel at
52 m does not teach the network to suppress the same panel at 48 m.

Look-alike distractors in view (parked cars, posts, bins, poles, walls from frames.jsonl) are kept
as "distractor" boxes: plain background for the loss, but places to centre training windows on,
so that the network sees red cars and red/white posts far more often than random windows would
show them (the paper's hard background frames, aimed at the objects that cause false positives).
The boxes a partly trained model draws on nothing (hard negatives, train.py) are kept the same way."""
import json
import os
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from .boxes import box_iou
from .model import CLASS_NAMES

PAD_VALUE = 114
# Mirroring an image mirrors a panel's stripe slant: pass-left becomes pass-right.
FLIP_CLASS = {0: 0, 1: 1, 2: 3, 3: 2, -1: -1, -2: -2, -3: -3}
# Target rows that are not labels: "don't care" areas, look-alikes, the model's own false positives.
IGNORE, DISTRACTOR, HARD = -1, -2, -3


def letterbox_params(src_w, src_h, dst_w, dst_h):
    """Uniform scale that fits the source into the input, centred; same maths as the C++ side."""
    scale = min(dst_w / src_w, dst_h / src_h)
    new_w, new_h = int(round(src_w * scale)), int(round(src_h * scale))
    pad_x, pad_y = (dst_w - new_w) // 2, (dst_h - new_h) // 2
    return scale, new_w, new_h, pad_x, pad_y


def letterbox(img, dst_w, dst_h):
    h, w = img.shape[:2]
    scale, new_w, new_h, pad_x, pad_y = letterbox_params(w, h, dst_w, dst_h)
    out = np.full((dst_h, dst_w, 3), PAD_VALUE, np.uint8)
    resized = cv2.resize(img, (new_w, new_h), interpolation=cv2.INTER_AREA) if (new_w, new_h) != (w, h) else img
    out[pad_y:pad_y + new_h, pad_x:pad_x + new_w] = resized
    # source pixel -> input pixel: x * sx + pad_x (sx = new_w / w, not `scale`, to match resize)
    return out, (new_w / w, new_h / h, pad_x, pad_y)


def read_yolo_labels(path, w, h):
    """-> [n, 5] float32 (cls, x1, y1, x2, y2) in source pixels."""
    if not os.path.exists(path):
        return np.zeros((0, 5), np.float32)
    rows = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 5:
                continue
            c, cx, cy, bw, bh = int(parts[0]), *map(float, parts[1:5])
            rows.append((c, (cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h))
    return np.array(rows, np.float32).reshape(-1, 5)


def read_truth_index(root):
    """name -> frames.jsonl record (empty when the set has none)."""
    path = os.path.join(root, "frames.jsonl")
    out = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                r = json.loads(line)
                out[r["name"]] = r
    return out


def truth_boxes(record, w, h, wanted):
    """Boxes of the frames.jsonl record's truth entries for which wanted(entry) holds, scaled from
    the truth image to a w x h image: a list of (x0, y0, x1, y1)."""
    sx = w / record.get("truth_image_width", record["image_width"])
    sy = h / record.get("truth_image_height", record["image_height"])
    return [(t["box"][0] * sx, t["box"][1] * sy, t["box"][2] * sx, t["box"][3] * sy)
            for t in record.get("truth", []) if wanted(t)]


def ignore_boxes(record, ignore_path, lab, w, h):
    """[m, 4] boxes (source pixels of a w x h image) of the roadwork objects that carry no label.
    A truth box matching a label (IoU > 0.9, as roadwork-eval-detector) is that label."""
    out = []
    if record:
        out = truth_boxes(record, w, h, lambda t: t.get("class_id", -1) >= 0)
    elif ignore_path and os.path.exists(ignore_path):
        out = [tuple(r[1:5]) for r in read_yolo_labels(ignore_path, w, h)]
    boxes = np.array(out, np.float32).reshape(-1, 4)
    if len(boxes) and len(lab):
        boxes = boxes[box_iou(boxes, lab[:, 1:5]).max(1) <= 0.9]
    return boxes


def distractor_boxes(record, w, h, max_distance=60.0, min_side=4.0, min_visible=0.3):
    """[k, 4] boxes (source pixels of a w x h image) of the look-alike distractors in view: near
    enough, big enough and visible enough to be what a false positive would be drawn on."""
    def wanted(t):
        b = t["box"]
        return (t.get("class_id", 0) < 0 and t.get("distance", 1e9) <= max_distance
                and t.get("visible_fraction", 0) >= min_visible and b[2] - b[0] >= min_side and b[3] - b[1] >= min_side)
    return np.array(truth_boxes(record, w, h, wanted) if record else [], np.float32).reshape(-1, 4)


def list_images(root):
    img_dir = os.path.join(root, "images")
    names = sorted(n for n in os.listdir(img_dir) if n.lower().endswith((".jpg", ".jpeg", ".png")))
    return [(os.path.join(img_dir, n), os.path.join(root, "labels", os.path.splitext(n)[0] + ".txt")) for n in names]


def load_frame(root, index, img_path, lbl_path, input_w, input_h):
    """One image of a set, letterboxed to the network input, with its labels, ignore and distractor
    boxes in input pixels: -> (image, labels, ignores, distractors)."""
    img = cv2.imread(img_path, cv2.IMREAD_COLOR)
    if img is None:
        raise RuntimeError(f"cannot read {img_path}")
    h, w = img.shape[:2]
    lab = read_yolo_labels(lbl_path, w, h)
    name = os.path.splitext(os.path.basename(img_path))[0]
    ign = ignore_boxes(index.get(name), os.path.join(root, "ignore", name + ".txt"), lab, w, h)
    dis = distractor_boxes(index.get(name), w, h)
    lb, (sx, sy, px, py) = letterbox(img, input_w, input_h)
    if len(lab):
        lab[:, [1, 3]] = lab[:, [1, 3]] * sx + px
        lab[:, [2, 4]] = lab[:, [2, 4]] * sy + py
    for boxes in (ign, dis):
        if len(boxes):
            boxes[:, [0, 2]] = boxes[:, [0, 2]] * sx + px
            boxes[:, [1, 3]] = boxes[:, [1, 3]] * sy + py
    return lb, lab, ign, dis


def load_workers():
    """Threads that read the images: decoding a PNG and resizing it release the interpreter lock,
    so the load of a set takes about half as long on two cores."""
    return min(4, os.cpu_count() or 1)


class Dataset:
    def __init__(self, roots, input_w=640, input_h=352, log=print, every=1, workers=None):
        """every: keep every n-th image of each folder (quick subsets); workers: reading threads
        (default load_workers()). The images keep the folders' order whatever the threads."""
        self.input_w, self.input_h = input_w, input_h
        self.images, self.labels, self.ignores, self.distractors, self.names = [], [], [], [], []
        self.hard = []  # hard negatives per image, [k, 4] input pixels: set by the training's mining
        # Per image: the photograph's area inside the letterbox for real photographs (add_photos),
        # None for renders.
        self.photo = []
        with ThreadPoolExecutor(max(1, workers or load_workers())) as pool:
            for root in roots:
                index = read_truth_index(root)
                files = list_images(root)[::every]
                loaded = pool.map(lambda f, r=root, ix=index: load_frame(r, ix, f[0], f[1], input_w, input_h), files)
                for (img_path, _), (lb, lab, ign, dis) in zip(files, loaded):
                    self._append(img_path, lb, lab, ign, dis, None)
        n_bg = sum(1 for l in self.labels if len(l) == 0)
        log(f"dataset: {len(self.images)} images from {roots}, {n_bg} background "
            f"({100.0 * n_bg / max(1, len(self.images)):.0f}%), "
            f"{sum(len(l) for l in self.labels)} objects, {sum(len(i) for i in self.ignores)} ignore regions, "
            f"{sum(len(d) for d in self.distractors)} distractors")

    def __len__(self):
        return len(self.images)

    def _append(self, name, image, labels, ignores, distractors, photo):
        """One image with its rows; photo: its area inside the letterbox, None for a render."""
        self.images.append(image)
        self.labels.append(labels)
        self.ignores.append(ignores)
        self.distractors.append(distractors)
        self.hard.append(np.zeros((0, 4), np.float32))
        self.photo.append(photo)
        self.names.append(name)

    def add_photos(self, folders, log=print, workers=None, keep=None):
        """Appends the real photographs of YOLO split folders (rwdet/photos.py: classes mapped by
        name, other things as distractors, unlabelled cone-coloured blobs as don't-care regions,
        stock-agency photos left out), those whose photo group keep(group) accepts where given;
        returns the indices of the added images."""
        from .photos import check_not_evaluation_split, class_map, list_photos, load_photo, photo_group
        start = len(self.images)
        with ThreadPoolExecutor(max(1, workers or load_workers())) as pool:
            for folder in folders:
                check_not_evaluation_split(folder)
                ids, names, source = class_map(folder)
                files, left_out = list_photos(folder)
                if keep is not None:
                    files = [f for f in files if keep(photo_group(f[0]))]
                loaded = pool.map(lambda f, ids=ids: load_photo(f[0], f[1], ids, self.input_w, self.input_h), files)
                n0, n_lab, n_ign, n_dis = len(self.images), 0, 0, 0
                for (img_path, _), (lb, lab, ign, dis, content) in zip(files, loaded):
                    self._append(img_path, lb, lab, ign, dis, content)
                    n_lab, n_ign, n_dis = n_lab + len(lab), n_ign + len(ign), n_dis + len(dis)
                mapped = ", ".join(f"{names[k]} -> {CLASS_NAMES[v] if v is not None else 'background'}"
                                   for k, v in sorted(ids.items()))
                log(f"photos: {len(self.images) - n0} from {folder} ({left_out} stock-agency photos left out; "
                    f"{source or 'no data.yaml: the model ids'}: {mapped}), {n_lab} objects, "
                    f"{n_ign} don't-care cone-coloured regions, {n_dis} other things as distractors")
        return list(range(start, len(self.images)))

    def keep(self, n):
        """Only the first n images (smoke runs)."""
        self.images, self.labels, self.ignores, self.distractors, self.hard, self.photo, self.names = (
            self.images[:n], self.labels[:n], self.ignores[:n], self.distractors[:n], self.hard[:n], self.photo[:n],
            self.names[:n])

    def targets(self, j, distractors=False):
        """Labels with the ignore boxes appended as class -1 rows (and with distractors, the
        distractor boxes as class -2 rows and the hard negatives as class -3 rows): [n, 5]
        (cls, x1, y1, x2, y2)."""
        rows = [self.labels[j]]
        extra = [(IGNORE, self.ignores[j])]
        if distractors:
            extra += [(DISTRACTOR, self.distractors[j]), (HARD, self.hard[j])]
        for c, boxes in extra:
            if len(boxes):
                rows.append(np.concatenate((np.full((len(boxes), 1), c, np.float32), boxes), 1))
        return rows[0] if len(rows) == 1 else np.concatenate(rows)


class Augmenter:
    """Brightness/hue/saturation, scale + translation, horizontal flip (with the panel class
    swap), blur and random erasing. Boxes that lose most of their area are dropped; ignore and
    distractor rows (class < 0) stay while any of them is left."""

    def __init__(self, rng, scale=(0.75, 1.5), translate=0.1, hsv=(0.015, 0.6, 0.4), flip=0.5,
                 blur=0.2, erase=0.3):
        self.rng, self.scale, self.translate, self.hsv = rng, scale, translate, hsv
        self.flip, self.blur, self.erase = flip, blur, erase

    def __call__(self, img, lab):
        r = self.rng
        h, w = img.shape[:2]
        lab = lab.copy()
        s = float(np.exp(r.uniform(np.log(self.scale[0]), np.log(self.scale[1]))))
        tx = r.uniform(-self.translate, self.translate) * w
        ty = r.uniform(-self.translate, self.translate) * h
        M = np.array([[s, 0, (1 - s) * w / 2 + tx], [0, s, (1 - s) * h / 2 + ty]], np.float32)
        img = cv2.warpAffine(img, M, (w, h), flags=cv2.INTER_LINEAR, borderValue=(PAD_VALUE,) * 3)
        if len(lab):
            area0 = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
            lab[:, [1, 3]] = lab[:, [1, 3]] * s + M[0, 2]
            lab[:, [2, 4]] = lab[:, [2, 4]] * s + M[1, 2]
            area_scaled = area0 * s * s
            lab[:, [1, 3]] = lab[:, [1, 3]].clip(0, w)
            lab[:, [2, 4]] = lab[:, [2, 4]].clip(0, h)
            area = (lab[:, 3] - lab[:, 1]) * (lab[:, 4] - lab[:, 2])
            keep = (area > 0.4 * area_scaled) & (lab[:, 3] - lab[:, 1] >= 1.5) & (lab[:, 4] - lab[:, 2] >= 2.5)
            lab = lab[keep | ((lab[:, 0] < 0) & (area > 0))]
        if r.random() < self.flip:
            img = img[:, ::-1].copy()
            if len(lab):
                x1 = w - lab[:, 3]
                x2 = w - lab[:, 1]
                lab[:, 1], lab[:, 3] = x1, x2
                lab[:, 0] = [FLIP_CLASS[int(c)] for c in lab[:, 0]]
        img = self._hsv(img)
        if r.random() < self.blur:
            k = int(r.choice([3, 5]))
            img = cv2.GaussianBlur(img, (k, k), 0)
        if r.random() < self.erase:
            img, lab = self._erase(img, lab)
        return img, lab

    def _hsv(self, img):
        r = self.rng
        gh, gs, gv = (r.uniform(-1, 1, 3) * np.array(self.hsv)) + 1
        hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
        x = np.arange(256, dtype=np.float32)
        lut_h = ((x * gh) % 180).astype(np.uint8)
        lut_s = np.clip(x * gs, 0, 255).astype(np.uint8)
        lut_v = np.clip(x * gv, 0, 255).astype(np.uint8)
        hsv = cv2.merge((cv2.LUT(hsv[..., 0], lut_h), cv2.LUT(hsv[..., 1], lut_s), cv2.LUT(hsv[..., 2], lut_v)))
        return cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)

    def _erase(self, img, lab):
        r = self.rng
        h, w = img.shape[:2]
        mask = np.zeros((h, w), np.uint8)
        for _ in range(int(r.integers(1, 4))):
            ew, eh = int(r.uniform(0.02, 0.15) * w), int(r.uniform(0.02, 0.2) * h)
            x0, y0 = int(r.integers(0, w - ew)), int(r.integers(0, h - eh))
            img[y0:y0 + eh, x0:x0 + ew] = r.integers(0, 256, 3)
            mask[y0:y0 + eh, x0:x0 + ew] = 1
        keep = []
        for row in lab:
            x1, y1, x2, y2 = (int(round(v)) for v in row[1:5])
            region = mask[max(0, y1):max(y1 + 1, y2), max(0, x1):max(x1 + 1, x2)]
            keep.append(row[0] < 0 or region.size == 0 or region.mean() < 0.5)
        return img, lab[np.array(keep, bool)] if len(lab) else lab
