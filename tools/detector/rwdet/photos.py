"""Real photographs in the training mix: YOLO-format folders of another labelling (a team's own
data, or the CC BY "traffic cones - v1" set), their classes mapped onto the model's by name.

A photo set labels its own things. Its data.yaml names them; a name that is one of the model's
classes (or a usual name of a traffic cone: "cone", "road-cone", ...) becomes that class, the same
rule as `roadwork eval-detector` (tools/eval-detector/dataset_classes.cpp). Boxes of the other
names (car, bicycle, plant, ...) are things the detector must not fire on: they stay plain
background for the loss and become "distractor" rows, so that training windows are centred on
them as on the renders' look-alikes.

Sets like the cone set leave many visible cones unlabelled. Taken as background, each would teach
the network that a cone is background. So every saturated red-orange blob of cone size that no
label covers becomes a "don't care" region (IGNORE rows, as the renders' unlabelled roadwork
objects): no positive, no negative. A blob inside another thing's box (a red car) stays background.
This can only make the loss more lenient on orange things the set did not label; it never adds a
label the set does not have."""
import hashlib
import os
import re

import cv2
import numpy as np
import yaml

from .boxes import box_iou
from .data import letterbox
from .model import CLASS_NAMES

CONE_NAMES = ("cone", "roadcone", "safetycone", "trafficcone", "pylon", "trafficpylon")
# Stock-agency photographs (the cone set holds a few, some watermarked): left out of training so
# that nothing the project ships learns from an agency's watermark. Matched on the file name.
STOCK = re.compile(r"stock-photo|istock|shutterstock|depositphotos|dreamstime|alamy|gettyimages|123rf|adobestock|"
                   r"__340", re.IGNORECASE)


def squash(name):
    return re.sub(r"[^0-9a-z]", "", str(name).lower())


def model_class(name):
    """The model class a set's class name stands for, or None."""
    n = squash(name)
    for c, own in enumerate(CLASS_NAMES):
        if n == squash(own):
            return c
    return 1 if n in CONE_NAMES else None


def find_data_yaml(folder):
    """folder/data.yaml, else the one beside the split folders (Roboflow and Ultralytics layout)."""
    folder = os.path.normpath(folder)
    for p in (os.path.join(folder, "data.yaml"), os.path.join(os.path.dirname(folder), "data.yaml")):
        if os.path.isfile(p):
            return p
    return None


def class_map(folder):
    """-> (set id -> model class or None, names, data.yaml path). Without a data.yaml the ids are
    taken as the model's own."""
    path = find_data_yaml(folder)
    if path is None:
        return {c: c for c in range(len(CLASS_NAMES))}, dict(enumerate(CLASS_NAMES)), None
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    names = doc.get("names")
    if isinstance(names, list):
        names = dict(enumerate(names))
    if not isinstance(names, dict) or not names:
        raise SystemExit(f"{path}: no `names:` list or map (the class names of a YOLO data.yaml)")
    return {int(k): model_class(v) for k, v in names.items()}, {int(k): str(v) for k, v in names.items()}, path


def evaluation_splits(path):
    """The folders a data.yaml names as its val and test splits (never trained on). Ultralytics
    reads the entries relative to the file; Roboflow writes "../test/images", meant relative to a
    split folder beside it: both readings count."""
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    base = os.path.dirname(os.path.abspath(path))
    out = set()
    for key in ("val", "test"):
        v = doc.get(key)
        for p in ([v] if isinstance(v, str) else v or []):
            for full in (os.path.join(base, p), os.path.join(base, "split", p)):
                full = os.path.normpath(full)
                out.add(os.path.dirname(full) if os.path.basename(full) == "images" else full)
    return out


def check_not_evaluation_split(folder):
    """Refuses a photo folder that its data.yaml names as a validation or test split."""
    path = find_data_yaml(folder)
    if path and os.path.normpath(os.path.abspath(folder)) in evaluation_splits(path):
        raise SystemExit(f"--photos {folder}: {path} names it as a validation or test split; those are for "
                         "`roadwork eval-detector` only, never for training")


def cone_coloured_blobs(img, min_area=40, max_aspect=5.0):
    """[k, 4] boxes of saturated red-orange regions of cone size in a BGR image: where an
    unlabelled traffic cone may be. The boxes are grown upwards and sideways a little, since a
    cone's white bands and its tip are not orange."""
    hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    mask = (((h <= 18) | (h >= 170)) & (s >= 150) & (v >= 120)).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, hh, area = stats[k]
        if area < min_area or max(w, hh) > max_aspect * min(w, hh):
            continue
        out.append((x - 0.15 * w, y - 0.35 * hh, x + 1.15 * w, y + 1.1 * hh))
    boxes = np.array(out, np.float32).reshape(-1, 4)
    if len(boxes):
        boxes[:, [0, 2]] = boxes[:, [0, 2]].clip(0, img.shape[1])
        boxes[:, [1, 3]] = boxes[:, [1, 3]].clip(0, img.shape[0])
    return boxes


def covered(boxes, by, share=0.5):
    """Mask of the boxes that have at least `share` of their area inside one of `by`."""
    if not len(boxes) or not len(by):
        return np.zeros(len(boxes), bool)
    x0 = np.maximum(boxes[:, None, 0], by[None, :, 0])
    y0 = np.maximum(boxes[:, None, 1], by[None, :, 1])
    x1 = np.minimum(boxes[:, None, 2], by[None, :, 2])
    y1 = np.minimum(boxes[:, None, 3], by[None, :, 3])
    inter = (x1 - x0).clip(0) * (y1 - y0).clip(0)
    area = ((boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])).clip(1e-6)
    return (inter / area[:, None]).max(1) >= share


def load_photo(img_path, lbl_path, ids, input_w, input_h):
    """One photograph letterboxed to the network input as at inference, with (labels, ignores,
    distractors) in input pixels, as rwdet.data.load_frame returns them, and the photograph's
    area (x0, y0, x1, y1) inside the letterbox bands."""
    img = cv2.imread(img_path, cv2.IMREAD_COLOR)
    if img is None:
        raise SystemExit(f"cannot read {img_path}")
    lb, (sx, sy, px, py) = letterbox(img, input_w, input_h)
    h, w = img.shape[:2]
    ours, others = [], []
    if os.path.exists(lbl_path):
        with open(lbl_path) as f:
            for n, line in enumerate(f, 1):
                parts = line.split()
                if len(parts) < 5:
                    continue
                c = int(parts[0])
                if c not in ids:
                    raise SystemExit(f"{lbl_path}:{n}: class id {c} is not named in the set's data.yaml")
                cx, cy, bw, bh = map(float, parts[1:5])
                box = ((cx - bw / 2) * w * sx + px, (cy - bh / 2) * h * sy + py,
                       (cx + bw / 2) * w * sx + px, (cy + bh / 2) * h * sy + py)
                (ours.append((ids[c],) + box) if ids[c] is not None else others.append(box))
    lab = np.array(ours, np.float32).reshape(-1, 5)
    dis = np.array(others, np.float32).reshape(-1, 4)
    blobs = cone_coloured_blobs(lb)
    if len(blobs):
        blobs = blobs[~covered(blobs, lab[:, 1:5]) & ~covered(blobs, dis)]
        if len(blobs) and len(lab):
            blobs = blobs[box_iou(blobs, lab[:, 1:5]).max(1) < 0.3]
    content = (px, py, px + int(round(w * sx)), py + int(round(h * sy)))
    return lb, lab, blobs, dis, content


def photo_group(path):
    """The photograph an image was made from: Roboflow exports write each augmented copy as
    <original>.rf.<hash>.jpg, and the copies of one photograph must stay on one side of a split."""
    name = os.path.basename(path)
    return name.split(".rf.")[0] if ".rf." in name else os.path.splitext(name)[0]


def held_out(group, share):
    """Whether a photograph group belongs to the held-out `share`: decided by a hash of its
    name, so the split is the same in every run and does not move when files are added."""
    if share <= 0:
        return False
    return int(hashlib.sha1(group.encode()).hexdigest()[:8], 16) / 0xFFFFFFFF < share


def list_photos(folder, exclude=STOCK):
    """(image, label) paths of a YOLO split folder (folder/images, folder/labels), without the
    stock-agency photographs; -> (kept, left out)."""
    img_dir = os.path.join(folder, "images")
    if not os.path.isdir(img_dir):
        raise SystemExit(f"--photos {folder}: no images/ folder (expected a YOLO split: images/ and labels/)")
    names = sorted(n for n in os.listdir(img_dir) if n.lower().endswith((".jpg", ".jpeg", ".png")))
    kept = [n for n in names if not (exclude and exclude.search(n))]
    return ([(os.path.join(img_dir, n), os.path.join(folder, "labels", os.path.splitext(n)[0] + ".txt")) for n in kept],
            len(names) - len(kept))
