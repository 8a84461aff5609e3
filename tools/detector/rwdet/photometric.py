"""Photometric domain randomisation of training windows: what a real camera does to an image and
the renderer does not (exposure, white balance, gamma, sensor noise, motion blur, defocus, JPEG
artefacts, haze, rain).

It runs on each training window after the geometric augmentation rather than once in the
renderer: every step then draws afresh, a rendered frame is seen under many cameras over the
passes, and the real photographs of the mix get the same treatment. Each effect has its own
probability; the ranges are those of dashcams and phone cameras in daylight and dusk, not of
broken sensors. Boxes are unchanged by all of them."""
import cv2
import numpy as np


class Photometric:
    def __init__(self, rng, strength=1.0):
        """strength scales every probability (0 turns the whole stage off)."""
        self.rng, self.p = rng, strength
        # One tile of unit Gaussian noise, cut at a random offset each time: drawing fresh noise
        # for every window cost more than the rest of the stage together.
        self.noise = rng.normal(0.0, 1.0, (512, 768, 3)).astype(np.float32)

    def __call__(self, img):
        r, p = self.rng, self.p
        if p <= 0:
            return img
        out = self._tone(img) if r.random() < 0.7 * p else img
        if r.random() < 0.1 * p:
            out = self._haze(out)
        if r.random() < 0.08 * p:
            out = self._rain(out)
        if r.random() < 0.2 * p:
            out = self._motion_blur(out)
        elif r.random() < 0.15 * p:  # defocus
            k = int(r.choice([3, 5, 7]))
            out = cv2.GaussianBlur(out, (k, k), 0)
        if r.random() < 0.3 * p:
            out = self._sensor_noise(out)
        if r.random() < 0.2 * p:  # JPEG artefacts
            ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(r.integers(20, 70))])
            if ok:
                out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
        return out

    def _tone(self, img):
        """Exposure (-1 to +0.6 stops), white balance (per-channel gains) and gamma, as one lookup
        table per channel."""
        r = self.rng
        x = np.arange(256, dtype=np.float32)[:, None] / 255.0
        gain = np.ones(3, np.float32)
        if r.random() < 0.7:
            gain *= float(2.0 ** r.uniform(-1.0, 0.6))
        if r.random() < 0.7:
            gain *= r.uniform(0.85, 1.15, 3).astype(np.float32)
        y = np.clip(x * gain, 0, 1)
        if r.random() < 0.4:
            y = y ** float(r.uniform(0.7, 1.4))
        lut = np.clip(y * 255.0 + 0.5, 0, 255).astype(np.uint8).reshape(1, 256, 3)
        return cv2.LUT(img, lut)

    def _sensor_noise(self, img):
        r = self.rng
        h, w = img.shape[:2]
        if h > self.noise.shape[0] or w > self.noise.shape[1]:
            return img
        y0, x0 = int(r.integers(0, self.noise.shape[0] - h + 1)), int(r.integers(0, self.noise.shape[1] - w + 1))
        sigma = float(r.uniform(2.0, 10.0))
        return np.clip(img + sigma * self.noise[y0:y0 + h, x0:x0 + w], 0, 255).astype(np.uint8)

    def _haze(self, img):
        """Airlight blended in, more towards the top of the window (farther away on a road)."""
        r = self.rng
        h = img.shape[0]
        a = float(r.uniform(0.1, 0.45))
        ramp = (a * np.linspace(1.0, 0.4, h, dtype=np.float32))[:, None, None]
        light = np.float32(r.uniform(180, 235))
        return (img * (1 - ramp) + light * ramp).astype(np.uint8)

    def _rain(self, img):
        """Thin bright streaks at one slant, slightly blurred, and a little contrast lost."""
        r = self.rng
        h, w = img.shape[:2]
        layer = np.zeros((h, w), np.uint8)
        angle = float(r.uniform(-0.3, 0.3))
        length = int(r.integers(6, 16))
        for _ in range(int(r.integers(40, 160))):
            x0, y0 = int(r.integers(0, w)), int(r.integers(0, h))
            cv2.line(layer, (x0, y0), (int(x0 + angle * length), y0 + length), int(r.integers(30, 80)), 1)
        layer = cv2.GaussianBlur(layer, (3, 3), 0)
        dull = cv2.addWeighted(img, 0.9, img, 0.0, 20.0)
        return cv2.add(dull, cv2.merge((layer, layer, layer)))

    def _motion_blur(self, img):
        r = self.rng
        n = int(r.choice([3, 5, 7, 9]))
        k = np.zeros((n, n), np.float32)
        k[n // 2, :] = 1.0
        rot = cv2.getRotationMatrix2D(((n - 1) / 2, (n - 1) / 2), float(r.uniform(-30, 30)), 1.0)
        k = cv2.warpAffine(k, rot, (n, n))
        return cv2.filter2D(img, -1, k / max(k.sum(), 1e-6))
