"""Tests of the real-photograph mix of the training (rwdet/photos.py, rwdet/composite.py,
rwdet/photometric.py): class names map like the evaluation's, a data.yaml's evaluation splits are
refused, unlabelled cone-coloured blobs become don't-care regions and other things distractors,
sprites cut by their masks paste with labels that fit them, and the photometric stage keeps the
image's shape and varies it."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "detector"))

from rwdet.composite import SpriteBank  # noqa: E402
from rwdet.data import Dataset  # noqa: E402
from rwdet.photometric import Photometric  # noqa: E402
from rwdet.photos import check_not_evaluation_split, class_map, cone_coloured_blobs, held_out, model_class, photo_group  # noqa: E402
from rwdet.synth import make_dataset  # noqa: E402

ORANGE = (15, 100, 245)  # BGR of a traffic cone


def write_set(root, names_yaml, images):
    """A Roboflow-style set: root/data.yaml and root/train|test/{images,labels}. images: split ->
    [(name, BGR image, label lines)]."""
    os.makedirs(root, exist_ok=True)
    with open(os.path.join(root, "data.yaml"), "w") as f:
        f.write(names_yaml + "train: ../train/images\nval: ../valid/images\ntest: ../test/images\n")
    for split, items in images.items():
        os.makedirs(os.path.join(root, split, "images"), exist_ok=True)
        os.makedirs(os.path.join(root, split, "labels"), exist_ok=True)
        for name, img, lines in items:
            cv2.imwrite(os.path.join(root, split, "images", name + ".jpg"), img)
            with open(os.path.join(root, split, "labels", name + ".txt"), "w") as f:
                f.write("\n".join(lines) + "\n")


def street(w=400, h=400):
    img = np.full((h, w, 3), (110, 120, 120), np.uint8)
    img[h // 2:] = (70, 70, 72)
    return img


def cone(img, x, y, height):
    pts = np.array([[x, y], [x - height // 3, y + height], [x + height // 3, y + height]], np.int32)
    cv2.fillConvexPoly(img, pts, ORANGE)


class ClassNames(unittest.TestCase):
    def test_names_map_like_the_evaluation(self):
        for n in ("Cone", "cone", "road-cone", "Traffic Cone", "safety_cone", "traffic_cone"):
            self.assertEqual(model_class(n), 1, n)
        self.assertEqual(model_class("barrier"), 0)
        self.assertEqual(model_class("panel_pass_right"), 3)
        for n in ("car", "bicycle", "isolation-pile", "plant", "conveyor"):
            self.assertIsNone(model_class(n), n)

    def test_evaluation_splits_are_refused_and_the_train_split_is_not(self):
        with tempfile.TemporaryDirectory() as d:
            write_set(d, "names: [Cone, car]\n", {"train": [], "test": [], "valid": []})
            check_not_evaluation_split(os.path.join(d, "train"))
            for split in ("test", "valid"):
                with self.assertRaises(SystemExit) as e:
                    check_not_evaluation_split(os.path.join(d, split))
                self.assertIn("never for training", str(e.exception))
            ids, names, source = class_map(os.path.join(d, "train"))
            self.assertEqual(ids, {0: 1, 1: None})
            self.assertEqual(source, os.path.join(d, "data.yaml"))


class Photos(unittest.TestCase):
    def test_an_unlabelled_cone_is_dont_care_and_a_car_is_a_distractor(self):
        img = street()
        cone(img, 100, 220, 90)   # labelled
        cone(img, 300, 250, 60)   # not labelled
        cv2.rectangle(img, (180, 300), (260, 360), (200, 60, 30), -1)  # a blue car, labelled "car"
        labels = ["0 0.25 0.6625 0.16 0.235", "1 0.55 0.825 0.21 0.16"]
        with tempfile.TemporaryDirectory() as d:
            write_set(d, "names: [road-cone, car]\n", {"train": [("a", img, labels)]})
            ds = Dataset([], 640, 352, log=lambda *_: None)
            idx = ds.add_photos([os.path.join(d, "train")], log=lambda *_: None)
            self.assertEqual(idx, [0])
            lab, ign, dis = ds.labels[0], ds.ignores[0], ds.distractors[0]
            self.assertEqual(lab[:, 0].tolist(), [1.0])  # the cone, as traffic_cone; the car is no label
            self.assertEqual(len(dis), 1)
            # The photo is 400x400 letterboxed to 352x352 at x 144: the unlabelled cone lies at
            # about x 144 + 300 * 0.88 = 408, y 220-273.
            self.assertEqual(len(ign), 1, ign)
            x0, y0, x1, y1 = ign[0]
            self.assertLess(x0, 408)
            self.assertGreater(x1, 408)
            self.assertLess(y0, 225)
            self.assertGreater(y1, 265)
            self.assertEqual(ds.photo[0], (144, 0, 496, 352))

    def test_grey_and_brown_things_are_not_cone_coloured(self):
        img = street()
        cv2.rectangle(img, (50, 250), (120, 330), (40, 70, 110), -1)  # brown wood
        cv2.rectangle(img, (200, 250), (260, 330), (128, 128, 128), -1)
        self.assertEqual(len(cone_coloured_blobs(img)), 0)
        cone(img, 320, 250, 60)
        self.assertEqual(len(cone_coloured_blobs(img)), 1)


class Composite(unittest.TestCase):
    def test_a_sprite_is_cut_by_its_mask_and_pastes_with_a_tight_label(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "images"))
            os.makedirs(os.path.join(d, "masks"))
            img = np.full((940, 1820, 3), (200, 180, 150), np.uint8)
            mask = np.zeros((940, 1820), np.uint16)
            img[400:600, 800:900] = (30, 16, 200)  # a red board of 100 x 200 px
            mask[400:600, 800:900] = 7
            cv2.imwrite(os.path.join(d, "images", "f.jpg"), img)
            cv2.imwrite(os.path.join(d, "masks", "f.png"), mask)
            with open(os.path.join(d, "frames.jsonl"), "w") as f:
                f.write(json.dumps({"name": "f", "image_width": 1820, "image_height": 940, "truth": [
                    {"object_id": 7, "class_id": 2, "box": [800, 400, 900, 600], "visible_fraction": 1.0,
                     "in_view_fraction": 1.0},
                    {"object_id": 8, "class_id": 0, "box": [0, 0, 10, 10], "visible_fraction": 0.3}]}) + "\n")
            bank = SpriteBank([d], log=lambda *_: None)
            self.assertEqual(len(bank), 1)  # the half-hidden barrier is no sprite
            c, pix, alpha = bank.sprites[0]
            self.assertEqual(c, 2)
            # 200 px at the input's scale 640/1820 is about 70 px, plus the 2 px margin
            self.assertAlmostEqual(pix.shape[0], 72, delta=2)
            photo = np.full((352, 640, 3), 90, np.uint8)
            rng = np.random.default_rng(1)
            lab = bank.paste(photo, np.zeros((0, 5), np.float32), rng, 3, (144, 0, 496, 352))
            self.assertGreaterEqual(len(lab), 1)
            for cls, x0, y0, x1, y1 in lab:
                self.assertIn(cls, (2.0, 3.0))  # mirrored boards become the other panel
                self.assertGreaterEqual(x0, 144)
                self.assertLessEqual(x1, 496)
                inside = photo[int(y0) + 2:int(y1) - 2, int(x0) + 2:int(x1) - 2]
                self.assertGreater(inside[..., 2].mean(), 120)  # red inside the label
                self.assertGreaterEqual((y0 + y1) / 2, 352 * 0.25)  # stood on the lower part


class PhotometricStage(unittest.TestCase):
    def test_keeps_the_shape_and_varies_the_image(self):
        rng = np.random.default_rng(0)
        stage = Photometric(rng)
        img = street(320, 192)
        outs = [stage(img.copy()) for _ in range(20)]
        for o in outs:
            self.assertEqual(o.shape, img.shape)
            self.assertEqual(o.dtype, np.uint8)
        self.assertGreater(sum(not np.array_equal(o, img) for o in outs), 10)
        self.assertTrue(np.array_equal(Photometric(rng, 0.0)(img), img))


class HeldOutGroups(unittest.TestCase):
    def test_the_copies_of_one_photograph_stay_together_and_the_share_is_kept(self):
        self.assertEqual(photo_group("/x/IMG_1_jpg.rf.abc.jpg"), "IMG_1_jpg")
        self.assertEqual(photo_group("/x/IMG_1_jpg.rf.def.jpg"), "IMG_1_jpg")
        self.assertEqual(photo_group("/x/plain.jpg"), "plain")
        groups = [f"photo_{k}" for k in range(2000)]
        share = sum(held_out(g, 0.1) for g in groups) / len(groups)
        self.assertAlmostEqual(share, 0.1, delta=0.02)
        self.assertFalse(any(held_out(g, 0.0) for g in groups))


class Training(unittest.TestCase):
    def test_photos_mix_in_fine_tuning_starts_from_weights_and_four_forms_are_written(self):
        with tempfile.TemporaryDirectory() as d:
            data, work, out = (os.path.join(d, n) for n in ("data", "work", "out"))
            make_dataset(data, 4, 3)
            items = []
            for k in range(4):
                img = street()
                cone(img, 120 + 40 * k, 200, 100)
                items.append((f"p{k}_jpg.rf.{k}", img, [f"1 {(120 + 40 * k) / 400:.4f} 0.625 0.17 0.25"]))
            write_set(os.path.join(d, "photos"), "names: [car, road-cone]\n", {"train": items})
            train = os.path.join(ROOT, "tools", "detector", "train.py")
            cmd = [sys.executable, train, "--data", data, "--val", data, "--work", work, "--out", out, "--steps", "4",
                   "--batch", "4", "--eval-every", "0", "--threads", "1", "--photos", os.path.join(d, "photos", "train"),
                   "--photo-share", "0.5", "--ultralytics-style", "--sim-to-real"]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            self.assertIn("photos: 4 from", r.stdout)
            self.assertIn("road-cone -> traffic_cone", r.stdout)
            with open(os.path.join(work, "training_summary.json")) as f:
                summary = json.load(f)
            self.assertEqual(summary["photos"], 4)
            self.assertEqual(summary["args"]["photometric"], 1.0)  # on with --sim-to-real
            self.assertTrue(summary["args"]["render_args"].endswith("--randomise --masks"))
            self.assertTrue(summary["args"]["trap_render_args"].endswith("--randomise"))
            self.assertGreaterEqual(summary["photo_passes"], 1)  # 4 steps x 2 photos: every photo seen
            for stem in ("roadwork_yolo.onnx", "roadwork_yolo_raw.onnx", "roadwork_yolo.torchscript.pt",
                         "roadwork_yolo_ultralytics.onnx"):
                self.assertTrue(os.path.exists(os.path.join(out, stem)), stem)
            # Fine-tuning: the next run starts from the first one's weights.
            r = subprocess.run(cmd[:cmd.index("--work")] + ["--work", os.path.join(d, "work2"), "--out", out,
                                                            "--init", os.path.join(work, "final.pt")] +
                               cmd[cmd.index("--steps"):], capture_output=True, text=True, timeout=240)
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            self.assertIn("weights from " + os.path.join(work, "final.pt"), r.stdout)
            # A test split is refused.
            write_set(os.path.join(d, "photos"), "names: [car, road-cone]\n", {"test": items})
            bad = cmd[:cmd.index("--photos") + 1] + [os.path.join(d, "photos", "test")]
            r = subprocess.run(bad, capture_output=True, text=True, timeout=240)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("never for training", r.stderr)


if __name__ == "__main__":
    unittest.main()
