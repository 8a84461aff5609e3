"""Tests of the Python detector tools: the three decode forms agree, exports load in OpenCV, the
Ultralytics converter cuts the right tensors, the loss and one training step behave, ignore
regions reach the loss as "don't care", training windows find the look-alike distractors, the
random training layouts keep the ego lane open, hard negatives are scored and mined the way the
evaluation scores them and reach the training windows but not the loss, the score calibration's
precision floor holds its target (or its lower confidence bound does), a leaky-ReLU network
exports and keeps its activation, and the OpenMP threads spin only on free cores."""
import argparse
import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np
import onnx
import torch

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "detector"))

from convert_ultralytics import convert  # noqa: E402
from rwdet import omp_wait  # noqa: E402
from rwdet.calibrate import apply as apply_calibration, fit_per_class, folded, precision_floor, undo, wilson_lower  # noqa: E402
from rwdet.data import Augmenter, Dataset, letterbox, letterbox_params  # noqa: E402
from rwdet.decode import OpenCVDecoded, UltralyticsDecoded, decode_maps  # noqa: E402
from rwdet.export import export_all, load_checkpoint, save_checkpoint  # noqa: E402
from rwdet.loss import DetectionLoss, TaskAlignedAssigner, box_iou_pairwise  # noqa: E402
from rwdet.layouts import write_layouts  # noqa: E402
from rwdet.model import CLASS_NAMES, RoadworkYolo, count_parameters  # noqa: E402
from rwdet.predict import FALSE, HIT, IGNORED, match  # noqa: E402
from rwdet.render import RenderError, RenderQueue  # noqa: E402
from rwdet.synth import make_dataset  # noqa: E402
from train import Sampler, calibration_dirs, confidence_level, crop, make_batch, render_more_traps  # noqa: E402

torch.set_num_threads(1)


LEVEL_SETS = {(8, 16, 32): ([[1, 68, 44, 80], [1, 68, 22, 40], [1, 68, 11, 20]], 4620),
              (4, 8, 16): ([[1, 68, 88, 160], [1, 68, 44, 80], [1, 68, 22, 40]], 18480)}


def tiny(strides=(8, 16, 32)):
    torch.manual_seed(3)
    return RoadworkYolo(width=(8, 16, 16, 24, 32), head=(16, 16), strides=strides).eval()


class DecodeForms(unittest.TestCase):
    def test_reference_opencv_and_ultralytics_forms_agree(self):
        for strides, (_, anchors) in LEVEL_SETS.items():
            with self.subTest(strides=strides):
                m = tiny(strides)
                x = torch.rand(1, 3, 352, 640)
                with torch.no_grad():
                    ref = decode_maps(m(x), 4, m.strides)
                    a = OpenCVDecoded(m, (352, 640))(x)
                    u = UltralyticsDecoded(m, (352, 640))(x)
                self.assertEqual(tuple(ref.shape), (1, 8, anchors))
                self.assertLess((ref - a).abs().max().item(), 1e-3)
                self.assertLess((ref - u).abs().max().item(), 1e-3)

    def test_shipped_size_is_within_the_brief(self):
        for strides in LEVEL_SETS:
            n = count_parameters(RoadworkYolo(strides=strides))
            self.assertGreater(n, 300_000)
            self.assertLess(n, 1_000_000)

    def test_unknown_level_sets_are_refused(self):
        with self.assertRaises(ValueError):
            RoadworkYolo(strides=(8, 16))


class Exports(unittest.TestCase):
    def test_exports_run_in_opencv_and_conversion_matches_raw(self):
        for strides in LEVEL_SETS:
            with self.subTest(strides=strides):
                self.check_exports(strides)

    def check_exports(self, strides):
        m = tiny(strides)
        with tempfile.TemporaryDirectory() as d:
            files = export_all(m, d, "t", ultralytics_style=True, torchscript=False)
            md = {p.key: p.value for p in onnx.load(files["decoded"]).metadata_props}
            self.assertEqual(md["names"], "{0: 'barrier', 1: 'traffic_cone', 2: 'panel_pass_left', 3: 'panel_pass_right'}")
            x = np.random.default_rng(0).random((1, 3, 352, 640), dtype=np.float32)
            with torch.no_grad():
                ref = decode_maps(m.fuse()(torch.from_numpy(x)), 4, m.strides).numpy()
            net = cv2.dnn.readNetFromONNX(files["decoded"])
            net.setInput(x)
            self.assertLess(np.abs(net.forward() - ref).max(), 1e-3)
            with self.assertRaises(cv2.error):
                cv2.dnn.readNetFromONNX(files["ultralytics"])  # what OpenCV 4.6 makes of the Ultralytics head
            conv = os.path.join(d, "conv.onnx")
            shapes = convert(files["ultralytics"], conv)
            self.assertEqual(shapes, LEVEL_SETS[strides][0])
            outs = []
            for f in (files["raw"], conv):
                net = cv2.dnn.readNetFromONNX(f)
                net.setInput(x)
                outs.append(sorted(net.forward(net.getUnconnectedOutLayersNames()), key=lambda a: -a.size))
            for a, b in zip(*outs):
                self.assertLess(np.abs(a - b).max(), 1e-4)
            conv_md = {p.key: p.value for p in onnx.load(conv).metadata_props}
            self.assertEqual(conv_md["names"], md["names"])
            self.assertEqual(conv_md["roadwork_layout"], "raw")


    def test_a_leaky_relu_model_exports_no_sigmoid_and_keeps_its_activation_in_the_checkpoint(self):
        torch.manual_seed(3)
        m = RoadworkYolo(width=(8, 16, 16, 24, 32), head=(16, 16), strides=(4, 8, 16), act="leaky_relu").eval()
        with tempfile.TemporaryDirectory() as d:
            files = export_all(m, d, "t", torchscript=False)
            ops = [n.op_type for n in onnx.load(files["raw"]).graph.node]
            self.assertEqual(ops.count("LeakyRelu"), sum(isinstance(k, torch.nn.LeakyReLU) for k in m.modules()))
            self.assertNotIn("Sigmoid", ops)  # what OpenCV 4.6 runs apart from the convolutions
            x = np.random.default_rng(0).random((1, 3, 352, 640), dtype=np.float32)
            net = cv2.dnn.readNetFromONNX(files["raw"])
            net.setInput(x)
            outs = sorted(net.forward(net.getUnconnectedOutLayersNames()), key=lambda a: -a.size)
            with torch.no_grad():
                ref = copy.deepcopy(m).fuse()(torch.from_numpy(x))
            for a, b in zip(outs, ref):
                self.assertLess(np.abs(a - b.numpy()).max(), 1e-4)
            save_checkpoint(os.path.join(d, "a.pt"), m, CLASS_NAMES)
            back, ck = load_checkpoint(os.path.join(d, "a.pt"))
            self.assertEqual((ck["act"], back.act), ("leaky_relu", "leaky_relu"))
            self.assertIsInstance(back.stem.act, torch.nn.LeakyReLU)
            del ck["act"]  # a checkpoint from before the choice: SiLU
            torch.save(ck, os.path.join(d, "old.pt"))
            self.assertIsInstance(load_checkpoint(os.path.join(d, "old.pt"))[0].stem.act, torch.nn.SiLU)
        with self.assertRaises(ValueError):
            RoadworkYolo(act="gelu")


class Calibration(unittest.TestCase):
    def test_each_class_gets_its_own_fit_unless_it_has_too_few_boxes(self):
        rng = np.random.default_rng(4)
        z = rng.normal(0, 2, 3000)
        cls = np.repeat([0, 1, 2], 1000)
        cls[:10] = 3  # ten boxes of class 3: too few for a fit of their own
        # class 0 is right less often than its logit says, class 1 more often
        p = 1 / (1 + np.exp(-np.where(cls == 0, 2 * z - 1, np.where(cls == 1, 0.5 * z + 1, z))))
        hits = (rng.random(3000) < p).astype(np.float64)
        ab, info = fit_per_class(z, hits, cls, ["a", "b", "c", "d"])
        self.assertAlmostEqual(ab[0][0], 2.0, delta=0.3)
        self.assertAlmostEqual(ab[0][1], -1.0, delta=0.3)
        self.assertAlmostEqual(ab[1][0], 0.5, delta=0.15)
        self.assertAlmostEqual(ab[1][1], 1.0, delta=0.25)
        self.assertEqual(info["classes"]["d"]["fit"], "pooled")
        self.assertEqual(ab[3], (info["pooled"]["a"], info["pooled"]["b"]))
        self.assertEqual(info["classes"]["a"]["boxes"], 990)
        # with a precision target, the fitted b is the one the floor returns for that class's threshold
        thr = (0.75, 0.70, 0.70, 0.70)
        ab_f, info_f = fit_per_class(z, hits, cls, ["a", "b", "c", "d"], thresholds=thr, precision=0.97)
        for c, name in enumerate("abcd"):
            m = cls == c
            b, rep = precision_floor(z[m], hits[m], ab[c][0], ab[c][1], thr[c], 0.97)
            self.assertEqual(ab_f[c], (ab[c][0], b))
            self.assertEqual(info_f["classes"][name]["precision_floor"], rep)
        self.assertLess(ab_f[2][1], ab[2][1])  # class c: the boxes above 0.70 are right well under 97% of the time

    def test_precision_floor_raises_a_lax_threshold_to_the_target_and_leaves_a_strict_one(self):
        rng = np.random.default_rng(5)
        z = rng.normal(0, 2, 4000)
        hits = (rng.random(4000) < 1 / (1 + np.exp(-z))).astype(np.float64)
        thr = 0.75
        t = np.log(thr / (1 - thr))

        def kept_precision(b):
            k = z + b >= t
            return hits[k].mean(), int(k.sum())
        b0 = 0.5  # lax: the threshold keeps boxes whose precision is well below 0.97
        p0, n0 = kept_precision(b0)
        self.assertLess(p0, 0.95)
        b, rep = precision_floor(z, hits, 1.0, b0, thr, 0.97)
        p, n = kept_precision(b)
        self.assertLess(b, b0)  # a lower b: a box needs a higher raw logit to pass
        self.assertGreaterEqual(p, 0.97)
        self.assertLess(n, n0)
        self.assertEqual((rep["after"]["boxes"], rep["after"]["precision"]), (n, p))
        # the most boxes that reach it: every longer run of the best boxes falls below the target
        prec = np.cumsum(hits[np.argsort(-z)]) / np.arange(1, len(z) + 1)
        self.assertLess(prec[n:n0].max(), 0.97)
        # a threshold already strict enough is left as it is
        b_strict, rep = precision_floor(z, hits, 1.0, b, thr, 0.90)
        self.assertEqual(b_strict, b)
        self.assertIs(rep["after"], rep["before"])
        # a target no cut reaches leaves b and says so
        b_none, rep = precision_floor(z, np.zeros_like(hits), 1.0, b0, thr, 0.97)
        self.assertEqual(b_none, b0)
        self.assertTrue(rep["unreachable"])
        # nor does a fit that inverts the scores (a <= 0)
        b_inv, rep = precision_floor(z, hits, -1.0, b0, thr, 0.97)
        self.assertEqual(b_inv, b0)
        self.assertTrue(rep["unreachable"])

    def test_wilson_lower_bound_covers_the_true_precision_at_its_confidence(self):
        # 97 of 100 at 95%: by hand, (0.97 + z^2/200 - z sqrt(0.97 * 0.03 / 100 + z^2 / 40000)) / (1 + z^2/100)
        self.assertAlmostEqual(float(wilson_lower(97, 100, 0.95)), 0.9273, places=3)
        self.assertLess(float(wilson_lower(97, 100, 0.95)), float(wilson_lower(970, 1000, 0.95)))  # more boxes, tighter
        self.assertLess(float(wilson_lower(97, 100, 0.99)), float(wilson_lower(97, 100, 0.95)))
        self.assertAlmostEqual(float(wilson_lower(0, 50, 0.95)), 0.0)
        # on draws of 500 boxes right 97% of the time, the bound is under 0.97 in about 95% of them
        rng = np.random.default_rng(3)
        right = rng.binomial(500, 0.97, 4000)
        covered = (wilson_lower(right, np.full(4000, 500), 0.95) <= 0.97).mean()
        self.assertGreater(covered, 0.92)
        self.assertLess(covered, 0.98)

    def test_calibration_confidence_is_off_or_a_level_above_one_half(self):
        self.assertEqual(confidence_level("0.95"), 0.95)
        self.assertEqual(confidence_level("0"), 0.0)
        for bad in ("1", "0.5", "1.2", "-0.9", "x", "nan"):
            with self.assertRaises(argparse.ArgumentTypeError):
                confidence_level(bad)

    def test_precision_floor_with_a_confidence_keeps_the_most_boxes_whose_bound_reaches_the_target(self):
        rng = np.random.default_rng(5)
        z = rng.normal(0, 2, 4000)
        hits = (rng.random(4000) < 1 / (1 + np.exp(-2 * z))).astype(np.float64)
        thr, b0 = 0.75, 0.5
        b_seen, seen = precision_floor(z, hits, 1.0, b0, thr, 0.97)
        b, rep = precision_floor(z, hits, 1.0, b0, thr, 0.97, confidence=0.95)
        self.assertLess(b, b_seen)  # stricter than the floor on the precision seen
        n = rep["after"]["boxes"]
        self.assertLess(n, seen["after"]["boxes"])
        k = z + b >= np.log(thr / (1 - thr))
        self.assertEqual(int(k.sum()), n)
        self.assertEqual(rep["after"]["precision"], hits[k].mean())
        self.assertGreaterEqual(rep["after"]["lower_bound"], 0.97)
        self.assertAlmostEqual(rep["after"]["lower_bound"], float(wilson_lower(hits[k].sum(), n, 0.95)))
        self.assertGreater(rep["after"]["precision"], 0.97)
        self.assertEqual(rep["confidence"], 0.95)
        # the most boxes that reach it: no longer run of the best boxes has a bound at the target
        y = hits[np.argsort(-z)]
        m = np.arange(1, len(y) + 1)
        self.assertLess(wilson_lower(np.cumsum(y), m, 0.95)[n:seen["before"]["boxes"]].max(), 0.97)
        # a threshold whose boxes' bound already reaches the target is left as it is
        b_kept, rep = precision_floor(z, hits, 1.0, b, thr, 0.95, confidence=0.95)
        self.assertEqual(b_kept, b)
        self.assertIs(rep["after"], rep["before"])
        # where the best boxes are too few or too mixed for the bound to reach the target, b stays and the
        # report says so, though their precision seen reaches it
        rng = np.random.default_rng(5)
        z = rng.normal(0, 2, 4000)
        mixed = (rng.random(4000) < 1 / (1 + np.exp(-z))).astype(np.float64)  # the best right about 98% of the time
        b_mixed, rep = precision_floor(z, mixed, 1.0, b0, thr, 0.97, confidence=0.95)
        self.assertEqual(b_mixed, b0)
        self.assertTrue(rep["unreachable"])
        self.assertFalse(precision_floor(z, mixed, 1.0, b0, thr, 0.97)[1].get("unreachable"))

    def test_folded_fits_map_each_class_logit(self):
        m = tiny()
        x = torch.rand(1, 3, 352, 640)
        ab = [(2.0, -1.0), (0.5, 0.25), (1.0, 0.0), (3.0, 2.0)]
        with torch.no_grad():
            before = [t[:, 64:] for t in m(x)]
            apply_calibration(m, ab)
            after = [t[:, 64:] for t in m(x)]
        for b, a in zip(before, after):
            for c, (k, d) in enumerate(ab):
                self.assertLess((a[:, c] - (k * b[:, c] + d)).abs().max().item(), 1e-4)

    def test_a_folded_fit_comes_out_again_from_its_report(self):
        m = tiny()
        x = torch.rand(1, 3, 352, 640)
        names = ["barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"]
        info = {"classes": {n: {"a": a, "b": b} for n, (a, b) in zip(names, [(2.0, -1.0), (0.5, 0.25), (1.0, 0.0),
                                                                              (3.0, 2.0)])}}
        with torch.no_grad():
            before = [t.clone() for t in m(x)]
            apply_calibration(m, folded(info, names))
            with tempfile.TemporaryDirectory() as d:
                save_checkpoint(os.path.join(d, "final.pt"), m, names, {"calibration": info})
                m2, ck = load_checkpoint(os.path.join(d, "final.pt"))
            undo(m2, folded(ck["calibration"], ck["names"]))
            after = m2(x)
        for b, a in zip(before, after):
            self.assertLess((a - b).abs().max().item(), 1e-4)  # box channels untouched, class logits restored

    def test_recalibrate_refuses_a_missing_report_bad_seeds_and_the_runs_own_folder(self):
        tool = os.path.join(ROOT, "tools", "detector", "recalibrate.py")
        with tempfile.TemporaryDirectory() as d:
            ck = os.path.join(d, "final.pt")
            save_checkpoint(ck, tiny(), ["barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"])
            base = [sys.executable, tool, ck, "--sim", "/nonexistent/roadwork-sim", "--work", os.path.join(d, "recal"),
                    "--out", os.path.join(d, "recal")]
            r = subprocess.run(base, capture_output=True, text=True, timeout=120)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("no calibration report", r.stderr)
            r = subprocess.run(base + ["--calib-seeds", "31,x"], capture_output=True, text=True, timeout=120)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("--calib-seeds", r.stderr)
            r = subprocess.run(base + ["--calib-render-args", "--speeds 50 --seed 4"], capture_output=True, text=True,
                               timeout=120)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("give the seeds with --calib-seeds", r.stderr)
            r = subprocess.run(base + ["--calib-seeds", "31,37,31"], capture_output=True, text=True, timeout=120)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("given twice", r.stderr)
            r = subprocess.run(base[:base.index("--work") + 1] + [d] + base[base.index("--work") + 2:],
                               capture_output=True, text=True, timeout=120)  # the run's own folder
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("give another folder", r.stderr)
            r = subprocess.run([sys.executable, tool, os.path.join(d, "missing.pt")] + base[3:], capture_output=True,
                               text=True, timeout=120)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("no such checkpoint", r.stderr)

    def test_calibration_sets_are_found_first_seed_first_then_by_seed(self):
        with tempfile.TemporaryDirectory() as d:
            for n in ("calib_traps_41", "calib_41", "calib_traps", "calib", "calib_37", "calib_traps_37", "train",
                      "calibx"):
                os.makedirs(os.path.join(d, n))
            open(os.path.join(d, "calib_5"), "w").close()  # a file, not a set
            self.assertEqual([os.path.basename(p) for p in calibration_dirs(d)],
                             ["calib", "calib_traps", "calib_37", "calib_traps_37", "calib_41", "calib_traps_41"])


class Letterbox(unittest.TestCase):
    def test_matches_the_cpp_mapping(self):
        self.assertEqual(letterbox_params(1820, 940, 640, 352)[1:], (640, 331, 0, 10))
        img = np.full((940, 1820, 3), 200, np.uint8)
        out, (sx, sy, px, py) = letterbox(img, 640, 352)
        self.assertEqual(out.shape, (352, 640, 3))
        self.assertTrue((out[:10] == 114).all() and (out[341:] == 114).all() and (out[10:341] == 200).all())
        self.assertAlmostEqual(sy, 331 / 940)


class Loss(unittest.TestCase):
    def test_ciou_of_identical_boxes_is_one(self):
        b = torch.tensor([[10.0, 20.0, 50.0, 80.0]])
        self.assertAlmostEqual(box_iou_pairwise(b, b, ciou=True).item(), 1.0, places=5)

    def test_small_boxes_still_get_anchors(self):
        a = TaskAlignedAssigner(topk=10)
        anchors = torch.tensor([[4.0 + 8 * i, 4.0] for i in range(10)])
        strides = torch.full((10,), 8.0)
        scores = torch.full((1, 10, 4), 0.5)
        boxes = torch.tensor([[[12.0, 0.0, 20.0, 8.0]]]).repeat(1, 10, 1).view(1, 10, 4)
        gt = torch.tensor([[[13.0, 1.0, 15.5, 7.0]]])  # 2.5 px wide, no anchor centre inside
        _, t_scores, fg = a(scores, boxes, anchors, strides, torch.tensor([[2]]), gt, torch.tensor([[True]]))
        self.assertTrue(fg.any())
        self.assertEqual(int(t_scores[0][fg[0]].argmax(-1)[0]), 2)

    def test_a_training_step_lowers_the_loss_on_a_fixed_batch(self):
        torch.manual_seed(0)
        m = RoadworkYolo(width=(8, 16, 16, 24, 32), head=(16, 16), strides=(4, 8, 16)).train()
        x = torch.rand(2, 3, 192, 320)
        t = [torch.tensor([[0, 40.0, 60.0, 120.0, 100.0]]), torch.tensor([[3, 200.0, 50.0, 212.0, 110.0]])]
        loss_fn = DetectionLoss(4, m.strides)
        opt = torch.optim.AdamW(m.parameters(), lr=3e-3)
        first = None
        for _ in range(15):
            loss, _ = loss_fn(m(x), t)
            first = first if first is not None else loss.item()
            opt.zero_grad()
            loss.backward()
            opt.step()
        self.assertLess(loss.item(), 0.7 * first)


class Augment(unittest.TestCase):
    def test_flip_swaps_panel_directions_and_boxes_stay_inside(self):
        rng = np.random.default_rng(5)
        aug = Augmenter(rng, flip=1.0, blur=0.0, erase=0.0, scale=(1.0, 1.0), translate=0.0)
        img = np.zeros((352, 640, 3), np.uint8)
        lab = np.array([[2, 100, 100, 110, 150], [0, 300, 100, 400, 140]], np.float32)
        _, out = aug(img, lab)
        self.assertEqual(out[:, 0].tolist(), [3, 0])
        self.assertAlmostEqual(float(out[0, 1]), 640 - 110)
        self.assertTrue((out[:, 1:] >= 0).all() and (out[:, [1, 3]] <= 640).all())


class IgnoreRegions(unittest.TestCase):
    def test_anchors_in_an_ignore_box_get_no_class_loss_but_labels_keep_theirs(self):
        torch.manual_seed(1)
        maps = [torch.randn(1, 68, 24, 40), torch.randn(1, 68, 12, 20), torch.randn(1, 68, 6, 10)]
        for m in maps:
            m[:, 64:] = 3.0  # confident everywhere: every anchor pays background loss
        loss_fn = DetectionLoss(4, (8, 16, 32))
        empty = torch.zeros(0, 5)
        ignore = torch.tensor([[-1, 100.0, 40.0, 220.0, 150.0]])
        label = torch.tensor([[0, 120.0, 60.0, 180.0, 120.0]])
        _, bg = loss_fn(maps, [empty])
        _, ign = loss_fn(maps, [ignore])
        self.assertLess(ign[1].item(), 0.8 * bg[1].item())
        self.assertEqual(ign[0].item(), 0.0)
        _, both = loss_fn(maps, [torch.cat((label, ignore))])
        _, alone = loss_fn(maps, [label])
        self.assertGreater(both[0].item(), 0.0)
        self.assertAlmostEqual(both[0].item(), alone[0].item(), places=5)  # the label's box loss is untouched
        self.assertLess(both[1].item(), alone[1].item())

    def test_dataset_reads_unlabelled_truth_as_ignore_boxes(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "images"))
            os.makedirs(os.path.join(d, "labels"))
            cv2.imwrite(os.path.join(d, "images", "f1.jpg"), np.full((940, 1820, 3), 90, np.uint8))
            with open(os.path.join(d, "labels", "f1.txt"), "w") as f:
                f.write("2 0.5 0.5 0.01 0.05\n")
            truth = [{"class_id": 2, "box": [900.9, 446.5, 919.1, 493.5]},      # the label
                     {"class_id": 0, "box": [1200.0, 430.0, 1230.0, 460.0]},    # far barrier
                     {"class_id": -1, "box": [100.0, 400.0, 300.0, 600.0]}]     # a wall
            with open(os.path.join(d, "frames.jsonl"), "w") as f:
                f.write(json.dumps({"name": "f1", "image_width": 1820, "image_height": 940, "truth": truth}) + "\n")
            ds = Dataset([d], log=lambda *_: None)
            self.assertEqual(len(ds.labels[0]), 1)
            self.assertEqual(ds.ignores[0].shape, (1, 4))
            sx, sy = 640 / 1820, 331 / 940  # the letterbox: 640x331 at y 10
            np.testing.assert_allclose(ds.ignores[0][0], [1200 * sx, 430 * sy + 10, 1230 * sx, 460 * sy + 10], atol=0.01)
            t = ds.targets(0)
            self.assertEqual(t[:, 0].tolist(), [2, -1])
            flipped = Augmenter(np.random.default_rng(0), flip=1.0, blur=0.0, erase=1.0, scale=(1, 1), translate=0)(
                ds.images[0], t)[1]
            self.assertIn(-1, flipped[:, 0].tolist())

    def test_reading_threads_keep_the_order_and_the_pixels(self):
        with tempfile.TemporaryDirectory() as d:
            make_dataset(d, 12, seed=5)
            one, many = Dataset([d], log=lambda *_: None, workers=1), Dataset([d], log=lambda *_: None, workers=3)
            self.assertEqual(one.names, many.names)
            for field in ("images", "labels", "ignores", "distractors"):
                for a, b in zip(getattr(one, field), getattr(many, field)):
                    np.testing.assert_array_equal(a, b)

    def test_windows_of_background_frames_centre_on_distractors_that_stay_background(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "images"))
            cv2.imwrite(os.path.join(d, "images", "bg.jpg"), np.full((940, 1820, 3), 90, np.uint8))
            truth = [{"class_id": -1, "kind": "parked_car", "box": [1500.0, 600.0, 1600.0, 700.0], "distance": 15.0,
                      "visible_fraction": 1.0},
                     {"class_id": -1, "kind": "post", "box": [100.0, 430.0, 104.0, 460.0], "distance": 90.0,
                      "visible_fraction": 1.0}]                                     # too far: not a distractor
            with open(os.path.join(d, "frames.jsonl"), "w") as f:
                f.write(json.dumps({"name": "bg", "image_width": 1820, "image_height": 940, "truth": truth}) + "\n")
            ds = Dataset([d], log=lambda *_: None)
            self.assertEqual(len(ds.labels[0]), 0)
            self.assertEqual(ds.distractors[0].shape, (1, 4))
            self.assertEqual(ds.targets(0)[:, 0].tolist(), [])                  # not a target of the loss
            t = ds.targets(0, distractors=True)
            self.assertEqual(t[:, 0].tolist(), [-2])
            rng = np.random.default_rng(5)
            for _ in range(20):  # every centred window holds part of the car
                _, lab = crop(ds.images[0], t, (320, 192), rng, object_bias=1.0)
                self.assertEqual(lab[:, 0].tolist(), [-2])
            _, targets = make_batch(ds, [0, 0, 0], None, (320, 192), rng)
            self.assertTrue(all(len(x) == 0 for x in targets))                # background for the loss


class HardNegatives(unittest.TestCase):
    def test_matching_follows_the_evaluation_rule(self):
        labels = np.array([[0, 0, 0, 10, 10]], np.float32)
        ignores = np.array([[100, 100, 110, 110]], np.float32)
        boxes = np.array([[1, 1, 10, 10], [0, 0, 10, 10], [101, 100, 110, 110], [0, 0, 10, 10], [50, 50, 60, 60]],
                         np.float32)
        classes = np.array([0, 0, 0, 1, 1])
        status, used = match(boxes, classes, labels, ignores)
        # the first box takes the label; a duplicate is false; near an unlabelled object: neither;
        # the right place with the wrong class is false
        self.assertEqual(status.tolist(), [HIT, FALSE, IGNORED, FALSE, FALSE])
        self.assertEqual(used.tolist(), [True])

    def test_hard_windows_centre_on_mined_boxes_that_stay_background(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "images"))
            cv2.imwrite(os.path.join(d, "images", "bg.jpg"), np.full((940, 1820, 3), 90, np.uint8))
            ds = Dataset([d], log=lambda *_: None)
            ds.hard[0] = np.array([[600, 40, 610, 60]], np.float32)  # far from where objects are
            t = ds.targets(0, distractors=True)
            self.assertEqual(t[:, 0].tolist(), [-3])
            rng = np.random.default_rng(2)
            for _ in range(20):
                _, lab = crop(ds.images[0], t, (320, 192), rng, hard=True)
                self.assertEqual(lab[:, 0].tolist(), [-3])
            _, targets = make_batch(ds, [0, 0], None, (320, 192), rng, hard=2)
            self.assertTrue(all(len(x) == 0 for x in targets))

    def test_training_mines_resumes_and_exports(self):
        with tempfile.TemporaryDirectory() as d:
            data, work, out = (os.path.join(d, n) for n in ("data", "work", "out"))
            make_dataset(data, 4, 3)
            cmd = [sys.executable, os.path.join(ROOT, "tools", "detector", "train.py"), "--data", data, "--val", data,
                   "--work", work, "--out", out, "--steps", "6", "--batch", "4", "--mine-at", "0.5",
                   "--mine-score", "0.0001", "--eval-every", "0", "--threads", "1"]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            self.assertIn("hard negatives:", r.stdout)
            def summary_now():
                with open(os.path.join(work, "training_summary.json")) as f:
                    return json.load(f)
            summary = summary_now()
            self.assertEqual(summary["hard_negatives"]["step"], 3)
            self.assertGreater(summary["hard_negatives"]["boxes"], 0)
            self.assertTrue(os.path.exists(os.path.join(out, "roadwork_yolo.onnx")))
            st = torch.load(os.path.join(work, "resume.pt"))
            self.assertEqual(sum(len(h) for h in st["hard"]), summary["hard_negatives"]["boxes"])
            r = subprocess.run(cmd[:cmd.index("--steps") + 1] + ["8"] + cmd[cmd.index("--steps") + 2:] + ["--resume"],
                               capture_output=True, text=True, timeout=240)
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            self.assertIn("resumed at step 6", r.stdout)
            self.assertNotIn("hard negatives:", r.stdout)  # kept from the checkpoint, not mined again
            self.assertEqual(summary_now()["hard_negatives"]["boxes"], summary["hard_negatives"]["boxes"])


class Layouts(unittest.TestCase):
    def test_layouts_are_deterministic_and_never_close_the_ego_lane(self):
        import yaml
        with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
            p1 = write_layouts(d1, 12, 5, log=lambda *_: None)
            p2 = write_layouts(d2, 12, 5, log=lambda *_: None)
            self.assertEqual([open(p).read() for p in p1], [open(p).read() for p in p2])
            kinds = set()
            for p in p1:
                sc = yaml.safe_load(open(p))
                main = sc["roads"][0]
                nr, ego = main["lanes_right"], sc["route"]["lane"]
                self.assertTrue(1 <= ego <= nr)
                self.assertTrue(sc["sites"])
                for site in sc["sites"]:
                    kinds.add(site["generator"])
                    if site["generator"] in ("lane_closure", "cone_closure"):
                        k = site["lanes"]
                        self.assertTrue(ego > k if site["side"] == "right" else ego <= nr - k, p)
            self.assertIn("lane_closure", kinds)

    def test_a_prefix_names_the_files_and_scenarios_and_keeps_the_draw(self):
        import yaml
        with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
            plain = write_layouts(d1, 3, 5, log=lambda *_: None)
            dusk = write_layouts(d2, 3, 5, log=lambda *_: None, prefix="dusk_layout")
            self.assertEqual([os.path.basename(p) for p in dusk], [f"dusk_layout_{i:03d}.yaml" for i in range(3)])
            for p, q in zip(plain, dusk):
                a, b = yaml.safe_load(open(p)), yaml.safe_load(open(q))
                self.assertEqual(b["name"], os.path.basename(q)[:-5])
                a.pop("name"), b.pop("name")
                self.assertEqual(a, b)

    def test_parked_rows_stand_at_the_kerb_away_from_the_sites(self):
        import yaml
        with tempfile.TemporaryDirectory() as d:
            rows = 0
            for p in write_layouts(d, 10, 8, log=lambda *_: None, parked_rows=True):
                sc = yaml.safe_load(open(p))
                main = sc["roads"][0]
                lanes = (-main["lanes_right"] * main["lane_width"], main["lanes_left"] * main["lane_width"])
                for x in sc.get("distractors", []):
                    if x["class"] != "parked_car" or "from" not in x:
                        continue
                    rows += 1
                    self.assertLess(x["from"], x["to"])
                    self.assertTrue(x["d"] < lanes[0] or x["d"] > lanes[1], p)  # never in a lane
                    for site in sc["sites"]:
                        if "length" in site and site.get("road", "main") == "main":
                            self.assertTrue(x["to"] < site["from"] - 20 or x["from"] > site["from"] + site["length"] + 20, p)
            self.assertGreater(rows, 2)

    def test_parked_rows_overlap_no_other_distractor_and_max_sites_holds(self):
        # The simulator rejects overlapping objects, and a rejected layout is redrawn: rows that
        # overlapped would make the rows' layouts the ones thrown away.
        import yaml
        with tempfile.TemporaryDirectory() as d:
            rows = 0
            for p in write_layouts(d, 12, 9, log=lambda *_: None, parked_rows=True, max_sites=1,
                                   clear_rows=True):
                sc = yaml.safe_load(open(p))
                self.assertEqual(len(sc["sites"]), 1, p)
                xs = sc.get("distractors", [])
                for i, x in enumerate(xs):
                    if x["class"] != "parked_car" or "from" not in x:
                        continue
                    rows += 1
                    for j, y in enumerate(xs):
                        if j == i or abs(y["d"] - x["d"]) >= 2.5:
                            continue
                        y0, y1 = y.get("s", y.get("from")), y.get("to", y.get("s"))
                        self.assertTrue(y1 < x["from"] or y0 > x["to"], f"{p}: {x} overlaps {y}")
            self.assertGreater(rows, 12)  # one site leaves room for more than one row per layout

    def test_two_tone_rows_alternate_red_and_white_cars_that_do_not_touch(self):
        import yaml
        light, dark = {"white", "silver"}, {"red", "darkred"}
        with tempfile.TemporaryDirectory() as d:
            pairs = 0
            for p in write_layouts(d, 8, 9, log=lambda *_: None, parked_rows=True, max_sites=1, clear_rows=True,
                                   two_tone=True):
                cars = [x for x in yaml.safe_load(open(p)).get("distractors", []) if "color" in x]
                for a, b in zip(cars, cars[1:]):
                    if a["d"] != b["d"] or not 0 < b["s"] - a["s"] < 8:
                        continue  # the next row
                    pairs += 1
                    self.assertEqual({a["color"] in light, b["color"] in light}, {True, False}, p)
                    self.assertTrue({a["color"], b["color"]} <= light | dark, p)
                    self.assertGreaterEqual(b["s"] - a["s"], 5.0, p)  # 4.5 m cars: never overlapping
            self.assertGreater(pairs, 30)


FAKE_SIM = """#!/bin/sh
# render-dataset --out OUT ARGS...: the set "a" waits for "b" to have started (so only renders run
# side by side finish), "bad" fails, the others write their dataset.yaml at once.
out="$3"
mkdir -p "$out" && touch "$out/started"
echo "rendering $(basename "$out")"
case "$out" in
  */bad) echo "no such scenario"; exit 3 ;;
  */a) i=0; while [ ! -e "$(dirname "$out")/b/started" ]; do i=$((i + 1)); [ $i -gt 200 ] && exit 4; sleep 0.05; done ;;
esac
echo "$@" > "$out/args" && touch "$out/dataset.yaml"
"""


class Rendering(unittest.TestCase):
    def sim(self, d):
        path = os.path.join(d, "fake-sim")
        with open(path, "w") as f:
            f.write(FAKE_SIM)
        os.chmod(path, 0o755)
        return path

    def test_renders_run_side_by_side_and_a_rendered_set_is_reused(self):
        with tempfile.TemporaryDirectory() as d:
            logged = []
            q = RenderQueue(self.sim(d), 2, logged.append)
            for name in ("a", "b"):
                self.assertEqual(q.add(os.path.join(d, name), ["--speeds", "50"]), os.path.join(d, name))
            q.run()  # with one render at a time, "a" would give up waiting for "b"
            for name in ("a", "b"):
                self.assertTrue(os.path.exists(os.path.join(d, name, "dataset.yaml")))
            q.add(os.path.join(d, "a"), ["--speeds", "80"])
            q.run()
            self.assertIn(f"reusing rendered set {os.path.join(d, 'a')}", logged)
            with open(os.path.join(d, "a", "args")) as f:
                self.assertIn("--speeds 50", f.read())

    def test_a_failed_render_is_named_after_the_others_finish(self):
        with tempfile.TemporaryDirectory() as d:
            q = RenderQueue(self.sim(d), 2, lambda *_: None)
            q.add(os.path.join(d, "bad"), [])
            q.add(os.path.join(d, "c"), [])
            with self.assertRaises(RenderError) as e:
                q.run()
            self.assertIn(os.path.join(d, "bad"), str(e.exception))
            self.assertIn("no such scenario", str(e.exception))
            self.assertTrue(os.path.exists(os.path.join(d, "c", "dataset.yaml")))
            q = RenderQueue(os.path.join(d, "missing-sim"), 1, lambda *_: None)
            q.add(os.path.join(d, "e"), [])
            with self.assertRaises(RenderError) as e:
                q.run()
            self.assertIn("cannot run", str(e.exception))

    def test_more_trap_seeds_render_only_the_drives_without_roadwork_and_never_the_held_out_seed(self):
        with tempfile.TemporaryDirectory() as d:
            trap = os.path.join(ROOT, "scenarios", "trap_walls_parked_cars.yaml")
            site = os.path.join(ROOT, "scenarios", "urban_lane_closure.yaml")
            q = RenderQueue(self.sim(d), 2, lambda *_: None)
            dirs = render_more_traps(q, d, [site, trap], "--speeds 50 --seed 11", "12,13")
            self.assertEqual(dirs, [os.path.join(d, "traps_12"), os.path.join(d, "traps_13")])
            self.assertEqual(q.jobs[0][1], ["--scenarios", trap, "--speeds", "50", "--seed", "11", "--seed", "12"])
            self.assertEqual(render_more_traps(q, d, [site, trap], "", ""), [])
            for bad in ("12,99", "12,x", "12,12"):
                with self.assertRaises(SystemExit):
                    render_more_traps(q, d, [site, trap], "", bad)


class Sampling(unittest.TestCase):
    def test_each_pass_covers_the_set_once_and_resumes_where_it_stopped(self):
        a = Sampler(10, np.random.default_rng(4))
        first = a.take(7)
        st, rs = a.state(), a.rng.bit_generator.state
        rest = a.take(13)
        self.assertEqual(sorted(first + rest[:3]), list(range(10)))
        b = Sampler(10, np.random.default_rng(99))
        b.load(st)
        b.rng.bit_generator.state = rs
        self.assertEqual(b.take(13), rest)


class OmpWait(unittest.TestCase):
    def test_threads_sleep_only_when_other_work_leaves_too_few_cpus_and_the_environment_wins(self):
        n = os.cpu_count() or 1
        self.assertEqual(omp_wait.choose(1, env={}, busy=0.0)[0], "")
        self.assertEqual(omp_wait.choose(n + 1, env={}, busy=0.0)[0], "PASSIVE")
        self.assertEqual(omp_wait.choose(1, env={}, busy=n - 0.5)[0], "PASSIVE")
        self.assertEqual(omp_wait.choose(1, env={}, busy=None), ("", "CPU load unknown"))
        self.assertEqual(omp_wait.choose(1, env={"OMP_WAIT_POLICY": "ACTIVE"}, busy=n)[0], "ACTIVE")
        self.assertEqual(omp_wait.choose(n + 1, env={"OMP_WAIT_POLICY": "active"}, busy=n)[0], "active")

    def test_cpu_load_is_read_from_proc_stat_or_unknown(self):
        self.assertIsNone(omp_wait.busy_cpus(0.01, stat="/nonexistent/stat"))
        with tempfile.NamedTemporaryFile("w", suffix="stat") as f:
            f.write("cpu not numbers\n")
            f.flush()
            self.assertIsNone(omp_wait.busy_cpus(0.01, stat=f.name))
        if os.path.exists("/proc/stat"):
            busy = omp_wait.busy_cpus(0.2)
            self.assertIsNotNone(busy)
            self.assertGreaterEqual(busy, 0.0)
            self.assertLessEqual(busy, os.cpu_count() or 1)


if __name__ == "__main__":
    unittest.main()
