"""ColorDetector and the offline chain on ProDG's two halves (issue 20): the calibration half (odd
problems, which scripts/fit_color_table.py fits on) and the evaluation half (even problems), and
changed copies of the evaluation half made here, deterministically.

    target/py-test-venv/bin/python bench/perception_split.py [--bin target/debug/vilain] [--out DIR]

For each condition and domain it writes a dataset copy with only that half's problems
(DIR/data/<condition>/<domain>/: domain, problems, instructions, annotated boxes; the images
changed), then prints one line per domain: the boxes against the annotations at IoU 0.5
(recall, precision; cooking's and hanoi's boxes are the annotated ones, blocksworld's are offset
from their blocks in most images, so its box figures mean little), the detector's median time
per image, and the scores of `vilain eval --offline --boxes color` on that copy (one generation
per problem: the offline chain is deterministic). Since eval scores every problem of the folder
it is given, a copy holding only the even problems is how the even half is scored. The raw eval
folders are DIR/eval/<condition>-<domain>/ (results.jsonl, summary.json).

`--halves` picks the halves and `--conditions` the changed copies made of each (default: the odd
half's own images, the even half under every condition). Calibration work reads the odd half
and its copies only (`--halves odd --conditions ...`); the even half is run once, at the end.
The conditions `noise`, `vignette` and `perspective` (sensor noise, a lens's fall-off of light
toward the corners, a mild rotation with a keystone) were added after the detector's robustness
work on the odd half's copies and were never run on either half before its final even-half run
(at 6785f8a): held-out conditions. Since then `noise` is a calibration condition (the detector's
denoising was chosen on the odd half's noise copies), and `shadow` (a soft-edged shadow over the
upper left of the scene, as a robot arm casts) is the held-out one added with that change, never
run on either half before its final even-half run. Not a JPEG copy: the tests' quality-35 copies
of every blocksworld and hanoi image, both halves, have been read since issue 11. (`vignette`
and `perspective` were never run on the odd half either, but their even-half scores were seen at
6785f8a's run.)
A changed copy moves its boxes with the image (`perspective`: the box of the moved corners).

Round 2 (issue 20), stated openly. Round 1's even-half results (24c259a's run) have been seen, so
from round 2 on the even half's copies under every condition above are calibration data like the
odd half's: round 2 diagnoses its failures on them. Round 2's held-out kinds are these six, added
and committed before any of them was run on any image, of either half, and run once, in round 2's
final run (`--halves even odd --conditions ...`):
- `jpeg60`: a JPEG re-encode at quality 60 (a common default of phone galleries and web uploads;
  the tests use 35, and quality 35 copies have been read since issue 11);
- `motion-blur`: a line kernel of 9 px per 512 px, 20 degrees from horizontal;
- `low-contrast`: every level halfway to mid grey, as haze or a flat light gives;
- `green-cast`: green at 1.12 of its level, red 0.86, blue 0.88 (a fluorescent cast, the axis of white balance
  `warm` and `cool` do not move along);
- `darker-noise`: 0.7 of the light, then Gaussian noise of sigma 6 (seed 21): two changes at once;
- `beige-background`: the low-chroma surroundings tinted warm beige, another hue than
  `tinted-background`'s blue-green.

Round 3 (issue 20), stated the same way. Round 2's final run (7e61a94) has been seen, so its six
kinds above are calibration data from round 3 on, on both halves, like every earlier condition.
Round 3's held-out kinds are these five, added and committed before any of them was run on any
image, of either half, and run once, in round 3's final run:
- `haze`: every level blended 40 % toward a light grey of 200 (fog, a dirty lens or window; not
  `low-contrast`'s pull toward mid grey: the blacks rise far more than the whites fall);
- `underexposed`: 2 stops under (0.25 of the light, rounded to 8 bits, so the levels are coarse),
  then pushed back 2 stops with clipping (x4), as a phone brightens a dark shot;
- `magenta-cast`: red 1.08, green 0.88, blue 1.06 (the opposite side of `green-cast`'s axis, at
  another strength);
- `blur-jpeg`: a Gaussian blur of sigma 1.0, then a JPEG re-encode at quality 45 (two changes);
- `desaturated`: every pixel's colour 30 % of the way to its own grey (luma), a washed-out photo.

Round 4 (issue 20), stated the same way. Round 3's final run (8777d70) has been seen, so its five
kinds above are calibration data from round 4 on, on both halves, like every earlier condition.
Round 4's held-out kinds are these six, added and committed before any of them was run on any
image, of either half, and run once, in round 4's final run:
- `tungsten`: a strong tungsten white balance left uncorrected: red 1.20, green 0.95, blue 0.62
  (far past `warm`'s 1.15 / 0.82);
- `side-light`: light falling off across the scene from one side, a linear gain from 1.10 at the
  left edge to 0.60 at the right (a window beside the table; `shadow` is a soft band, `vignette`
  radial);
- `down-up`: downscaled to 256 px (area) and upscaled back (bilinear), as a low-resolution camera
  or a thumbnail pipeline gives: soft edges without a blur kernel;
- `hot-pixels`: salt and pepper: 0.4 % of the pixels set to white and 0.4 % to black, each in
  one random channel or all three (seed 22), as a worn sensor's hot and dead pixels give;
- `crop-zoom`: another framing: 3 % cut off every side and the rest scaled back to the full size
  (x 1.064, bicubic); the boxes move with it, clipped to the frame;
- `chromatic-aberration`: a lens's lateral colour: the red channel scaled 1.008 and the blue
  0.992 about the centre (up to 2 px apart at a 512 px corner).

Round 5 (issue 20), stated the same way. Round 4's final run (a907f53) has been seen, so its six
kinds above are calibration data from round 5 on, on both halves, like every earlier condition.
Round 5's held-out kinds are these six, added and committed before any of them was run on any
image, of either half, and run once, in round 5's final run:
- `roll`: the camera rolled 6 degrees about its axis (clockwise in the image), edges filled by
  replication; the boxes move (the box of the moved corners), as `perspective`'s do;
- `wider-frame`: a 4:3 camera: the frame widened from 512 to 640 px (64 px added on each side, a
  dark grey wall of 45, 45, 45), the scene itself unscaled; the boxes move right by 64 px and the
  image's size changes, so every box is a different fraction of the frame;
- `low-light`: a dim scene pushed back by the camera: 0.35 of the light, shot noise (Poisson, at
  0.5 electrons per level) and read noise (Gaussian, sigma 2), rounded to 8 bits, then a gain of
  x2.6 with clipping (seed 23); not `darker-noise` (no gain) nor `underexposed` (no noise);
- `overexposed`: highlights clipped: every level x1.6, then clipped at 255 (a white bowl, light
  wood and a lit floor lose their detail; `brighter` is x1.3 + 10);
- `defocus`: a lens out of focus: a disc kernel of radius 3 px per 512 px (not the Gaussian of
  `blur`, nor `motion-blur`'s line);
- `sharpened`: a phone's over-sharpening: an unsharp mask, amount 1.2 of the detail at a Gaussian
  of sigma 2.0 px per 512 px, with halos at every edge.

VILAIN_PYTHON must be a Python with the vilain package and OpenCV (default: this one).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "models"), str(ROOT / "tests" / "support")]

import prodg  # noqa: E402 (after the sys.path line)
from vilain.models import ColorDetector, Detection  # noqa: E402
from vilain.models.phrases import knowledge_phrases  # noqa: E402

DOMAINS = ("hanoi", "cooking", "blocksworld")
HALVES = {"odd": (1, 3, 5, 7, 9), "even": (2, 4, 6, 8, 10)}
KEYS = ["r_syntax", "r_plan", "r_part_objects", "r_part_init", "r_part_goal", "r_all"]


Boxer = Callable[[list[float]], list[float]]


def _scale(f: float) -> Boxer:
    return lambda b: [x * f for x in b]


def change_boxes(bgr: np.ndarray, kind: str) -> tuple[np.ndarray, Boxer]:
    """A changed copy of an image and the map its boxes (x1, y1, x2, y2) go through.
    Deterministic (the noise is drawn from a fixed seed)."""
    if kind == "noise":  # a small sensor's noise: Gaussian, sigma 8 of 255, per channel
        rng = np.random.default_rng(20)
        noisy = bgr.astype(np.float32) + rng.normal(0.0, 8.0, bgr.shape).astype(np.float32)
        return np.clip(noisy, 0, 255).astype(np.uint8), _scale(1.0)
    if kind == "shadow":
        # An arm's shadow: a soft-edged band across the upper left of the scene at 55% of the light
        # (a local change of light, where every other copy changes the whole image alike).
        h, w = bgr.shape[:2]
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        inside = np.clip((0.9 - (xx / w + yy / h)) / 0.12, 0.0, 1.0)  # 1 inside, a 12% ramp
        gain = (1.0 - 0.45 * inside)[:, :, None]
        return np.clip(bgr.astype(np.float32) * gain, 0, 255).astype(np.uint8), _scale(1.0)
    if kind == "vignette":  # a wide lens's fall-off: the corners at 55% of the centre's light
        h, w = bgr.shape[:2]
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        r2 = ((xx - w / 2) / (w / 2)) ** 2 + ((yy - h / 2) / (h / 2)) ** 2  # 2 at the corners
        gain = (1.0 - 0.225 * r2)[:, :, None]
        return np.clip(bgr.astype(np.float32) * gain, 0, 255).astype(np.uint8), _scale(1.0)
    if kind == "perspective":
        # A camera turned 3 degrees about its axis and tilted: the top edge 6% narrower than
        # the bottom (a keystone), edges filled by replication.
        h, w = bgr.shape[:2]
        src = np.float32([[0, 0], [w, 0], [w, h], [0, h]])
        dst = np.float32([[0.03 * w, 0], [0.97 * w, 0], [w, h], [0, h]])
        m = cv2.getPerspectiveTransform(src, dst)
        m = np.vstack([cv2.getRotationMatrix2D((w / 2, h / 2), 3.0, 1.0), [0, 0, 1]]) @ m
        out = cv2.warpPerspective(bgr, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

        def moved(b: list[float]) -> list[float]:
            pts = np.float32([[b[0], b[1]], [b[2], b[1]], [b[2], b[3]], [b[0], b[3]]]).reshape(-1, 1, 2)
            q = cv2.perspectiveTransform(pts, m).reshape(-1, 2)
            return [float(q[:, 0].min()), float(q[:, 1].min()), float(q[:, 0].max()), float(q[:, 1].max())]

        return out, moved
    if kind in ROUND2:
        return round2(bgr, kind), _scale(1.0)
    if kind in ROUND3:
        return round3(bgr, kind), _scale(1.0)
    if kind == "crop-zoom":
        # Another framing: 3 % cut off every side, the rest scaled back to the full size.
        h, w = bgr.shape[:2]
        x0, y0 = round(0.03 * w), round(0.03 * h)
        crop = bgr[y0 : h - y0, x0 : w - x0]
        sx, sy = w / crop.shape[1], h / crop.shape[0]

        def zoomed(b: list[float]) -> list[float]:
            return [
                min(max((b[0] - x0) * sx, 0.0), w),
                min(max((b[1] - y0) * sy, 0.0), h),
                min(max((b[2] - x0) * sx, 0.0), w),
                min(max((b[3] - y0) * sy, 0.0), h),
            ]

        return cv2.resize(crop, (w, h), interpolation=cv2.INTER_CUBIC), zoomed
    if kind in ROUND4:
        return round4(bgr, kind), _scale(1.0)
    if kind in ROUND5:
        return round5(bgr, kind)
    img, f = change(bgr, kind)
    return img, _scale(f)


def round2(bgr: np.ndarray, kind: str) -> np.ndarray:
    """Round 2's held-out copies (see the docstring). Deterministic: fixed parameters, seed 21.
    None moves a box."""
    f = bgr.astype(np.float32)
    if kind == "jpeg60":
        # A re-encode at quality 60, a common default of phone galleries and web uploads; the tests
        # read quality 35 copies only, and the photos themselves are ProDG's JPEGs as given.
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, 60])
        assert ok
        return cv2.imdecode(buf, cv2.IMREAD_COLOR)
    if kind == "motion-blur":
        # A camera or scene moving during the exposure: a line of 9 pixels at 512 px (1.8 % of the
        # width), 20 degrees from horizontal. Not the Gaussian blur of `blur`.
        n = max(3, round(9 * bgr.shape[1] / 512)) | 1
        k = np.zeros((n, n), np.float32)
        k[n // 2, :] = 1.0
        k = cv2.warpAffine(k, cv2.getRotationMatrix2D(((n - 1) / 2, (n - 1) / 2), 20.0, 1.0), (n, n))
        return cv2.filter2D(bgr, -1, k / k.sum(), borderType=cv2.BORDER_REPLICATE)
    if kind == "low-contrast":
        # Haze or a flat, overcast light: every level pulled halfway to mid grey (128 + 0.5 (v - 128)).
        return np.clip(128.0 + 0.5 * (f - 128.0), 0, 255).astype(np.uint8)
    if kind == "green-cast":
        # A colour cast on the other axis of white balance (fluorescent light: green up, red and
        # blue down); `warm` and `cool` move along the red-blue axis only.
        return np.clip(f * np.array([0.88, 1.12, 0.86], np.float32), 0, 255).astype(np.uint8)
    if kind == "darker-noise":
        # Two changes at once, as a dim scene gives a noisy photo: 0.7 of the light, then Gaussian
        # noise of sigma 6 per channel (seed 21).
        rng = np.random.default_rng(21)
        noisy = f * 0.7 + rng.normal(0.0, 6.0, bgr.shape).astype(np.float32)
        return np.clip(noisy, 0, 255).astype(np.uint8)
    if kind == "beige-background":
        # The grey surroundings (low chroma) take a warm beige tint, another hue than
        # tinted-background's blue-green (a wooden table, a cream wall); coloured objects keep theirs.
        chroma = f.max(axis=2) - f.min(axis=2)
        mask = cv2.GaussianBlur((chroma < 40).astype(np.float32), (0, 0), 2.0)[:, :, None]
        tint = np.array([120, 170, 200], np.float32)  # BGR
        return np.clip(f * (1 - 0.35 * mask) + tint * 0.35 * mask, 0, 255).astype(np.uint8)
    raise ValueError(kind)


def round3(bgr: np.ndarray, kind: str) -> np.ndarray:
    """Round 3's held-out copies (see the docstring). Deterministic: fixed parameters, no noise.
    None moves a box."""
    f = bgr.astype(np.float32)
    if kind == "haze":
        # Fog or a dirty window: every level 40 % of the way to a light grey of 200.
        return np.clip(0.6 * f + 0.4 * 200.0, 0, 255).astype(np.uint8)
    if kind == "underexposed":
        # 2 stops under, stored in 8 bits (coarse levels), then pushed back 2 stops with clipping.
        dark = np.round(f * 0.25)
        return np.clip(dark * 4.0, 0, 255).astype(np.uint8)
    if kind == "magenta-cast":
        # The other side of green-cast's axis, at another strength: red and blue up, green down.
        return np.clip(f * np.array([1.06, 0.88, 1.08], np.float32), 0, 255).astype(np.uint8)
    if kind == "blur-jpeg":
        # Two changes at once: a Gaussian blur of sigma 1.0, then a JPEG re-encode at quality 45.
        ok, buf = cv2.imencode(".jpg", cv2.GaussianBlur(bgr, (0, 0), 1.0), [cv2.IMWRITE_JPEG_QUALITY, 45])
        assert ok
        return cv2.imdecode(buf, cv2.IMREAD_COLOR)
    if kind == "desaturated":
        # A washed-out photo: every pixel's colour 30 % of the way to its own luma.
        grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY).astype(np.float32)[:, :, None]
        return np.clip(0.7 * f + 0.3 * grey, 0, 255).astype(np.uint8)
    raise ValueError(kind)


def round4(bgr: np.ndarray, kind: str) -> np.ndarray:
    """Round 4's held-out copies but `crop-zoom` (see the docstring; `change_boxes` makes that one,
    since its boxes move). Deterministic: fixed parameters, seed 22. None of these moves a box."""
    f = bgr.astype(np.float32)
    h, w = bgr.shape[:2]
    if kind == "tungsten":
        # An uncorrected tungsten white balance, far past `warm`: red 1.20, green 0.95, blue 0.62.
        return np.clip(f * np.array([0.62, 0.95, 1.20], np.float32), 0, 255).astype(np.uint8)
    if kind == "side-light":
        # Light from one side: a linear gain from 1.10 at the left edge to 0.60 at the right.
        gain = np.linspace(1.10, 0.60, w, dtype=np.float32)[None, :, None]
        return np.clip(f * gain, 0, 255).astype(np.uint8)
    if kind == "down-up":
        # A low-resolution camera or a thumbnail pipeline: 256 px (area), then back (bilinear).
        small = cv2.resize(bgr, (256, 256), interpolation=cv2.INTER_AREA)
        return cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    if kind == "hot-pixels":
        # A worn sensor: 0.4 % of the pixels white and 0.4 % black, half of each in one random
        # channel only, half in all three (seed 22).
        rng = np.random.default_rng(22)
        out = bgr.copy()
        u = rng.random((h, w))
        one = rng.random((h, w)) < 0.5
        ch = rng.integers(0, 3, (h, w))
        for lo, hi, level in ((0.0, 0.004, 255), (0.004, 0.008, 0)):
            hit = (u >= lo) & (u < hi)
            out[hit & ~one] = level
            ys, xs = np.nonzero(hit & one)
            out[ys, xs, ch[ys, xs]] = level
        return out
    if kind == "chromatic-aberration":
        # Lateral colour: red scaled 1.008 and blue 0.992 about the centre (edges replicated).
        out = bgr.copy()
        for c, k in ((2, 1.008), (0, 0.992)):
            m = cv2.getRotationMatrix2D((w / 2, h / 2), 0.0, k)
            out[:, :, c] = cv2.warpAffine(
                bgr[:, :, c], m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
            )
        return out
    raise ValueError(kind)


def round5(bgr: np.ndarray, kind: str) -> tuple[np.ndarray, Boxer]:
    """Round 5's held-out copies (see the docstring) and the map their boxes go through.
    Deterministic: fixed parameters, seed 23."""
    f = bgr.astype(np.float32)
    h, w = bgr.shape[:2]
    if kind == "roll":
        # The camera rolled 6 degrees about its axis; the boxes become the box of their moved corners.
        m = cv2.getRotationMatrix2D((w / 2, h / 2), -6.0, 1.0)
        out = cv2.warpAffine(bgr, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

        def rolled(b: list[float]) -> list[float]:
            pts = np.float32([[b[0], b[1]], [b[2], b[1]], [b[2], b[3]], [b[0], b[3]]]).reshape(-1, 1, 2)
            q = cv2.transform(pts, m).reshape(-1, 2)
            return [
                float(max(q[:, 0].min(), 0.0)),
                float(max(q[:, 1].min(), 0.0)),
                float(min(q[:, 0].max(), w)),
                float(min(q[:, 1].max(), h)),
            ]

        return out, rolled
    if kind == "wider-frame":
        # A 4:3 camera: 64 px of a dark grey wall added on each side of a 512 px frame (scaled with
        # the width for other sizes); the scene unscaled, its boxes moved right.
        pad = round(64 * w / 512)
        out = cv2.copyMakeBorder(bgr, 0, 0, pad, pad, cv2.BORDER_CONSTANT, value=(45, 45, 45))
        return out, lambda b: [b[0] + pad, b[1], b[2] + pad, b[3]]
    if kind == "low-light":
        # 0.35 of the light, shot noise at 0.5 electrons per level and read noise of sigma 2, in 8
        # bits, then pushed back x2.6 with clipping.
        rng = np.random.default_rng(23)
        dark = f * 0.35
        shot = rng.poisson(np.maximum(dark, 0.0) * 0.5).astype(np.float32) / 0.5
        read = rng.normal(0.0, 2.0, bgr.shape).astype(np.float32)
        dark8 = np.clip(np.round(shot + read), 0, 255)
        return np.clip(dark8 * 2.6, 0, 255).astype(np.uint8), _scale(1.0)
    if kind == "overexposed":
        # Highlights clipped: x1.6, then clipped at 255.
        return np.clip(f * 1.6, 0, 255).astype(np.uint8), _scale(1.0)
    if kind == "defocus":
        # Out of focus: a disc of radius 3 px per 512 px, normalised.
        r = max(1, round(3 * w / 512))
        k = np.zeros((2 * r + 1, 2 * r + 1), np.float32)
        cv2.circle(k, (r, r), r, 1.0, -1)
        return cv2.filter2D(bgr, -1, k / k.sum(), borderType=cv2.BORDER_REPLICATE), _scale(1.0)
    if kind == "sharpened":
        # Over-sharpening: the image plus 1.2 of its detail above a Gaussian of sigma 2 px per 512 px.
        soft = cv2.GaussianBlur(f, (0, 0), 2.0 * w / 512)
        return np.clip(f + 1.2 * (f - soft), 0, 255).astype(np.uint8), _scale(1.0)
    raise ValueError(kind)


def change(bgr: np.ndarray, kind: str) -> tuple[np.ndarray, float]:
    """A changed copy of an image and the factor its boxes scale by. Deterministic."""
    if kind == "dataset":
        return bgr, 1.0
    if kind == "blur":
        return cv2.GaussianBlur(bgr, (0, 0), 1.5), 1.0
    if kind == "darker":
        return np.clip(bgr.astype(np.float32) * 0.6, 0, 255).astype(np.uint8), 1.0
    if kind == "brighter":
        return np.clip(bgr.astype(np.float32) * 1.3 + 10, 0, 255).astype(np.uint8), 1.0
    if kind == "gamma":
        lut = (((np.arange(256) / 255.0) ** 1.6) * 255).astype(np.uint8)
        return cv2.LUT(bgr, lut), 1.0
    if kind == "warm":  # about 1500 K warmer: red up, blue down
        return np.clip(bgr.astype(np.float32) * np.array([0.82, 1.0, 1.15], np.float32), 0, 255).astype(
            np.uint8
        ), 1.0
    if kind == "cool":
        return np.clip(bgr.astype(np.float32) * np.array([1.15, 1.0, 0.85], np.float32), 0, 255).astype(
            np.uint8
        ), 1.0
    if kind in ("384", "1024"):
        n = int(kind)
        interp = cv2.INTER_AREA if n < bgr.shape[1] else cv2.INTER_CUBIC
        return cv2.resize(bgr, (n, n), interpolation=interp), n / bgr.shape[1]
    if kind == "tinted-background":
        # The grey surroundings (low chroma) take a blue-green tint; coloured objects keep theirs.
        f = bgr.astype(np.float32)
        chroma = f.max(axis=2) - f.min(axis=2)
        mask = cv2.GaussianBlur((chroma < 40).astype(np.float32), (0, 0), 2.0)[:, :, None]
        tint = np.array([150, 120, 60], np.float32)  # BGR
        return np.clip(f * (1 - 0.35 * mask) + tint * 0.35 * mask, 0, 255).astype(np.uint8), 1.0
    raise ValueError(kind)


CONDITIONS = tuple("dataset blur darker brighter gamma warm cool 384 1024 tinted-background noise".split())
SEEN_HELD_OUT = ("vignette", "perspective", "shadow")  # held out in round 1; seen since (docstring)
# Round 2's held-out kinds: committed before any was run, on either half (docstring).
ROUND2 = ("jpeg60", "motion-blur", "low-contrast", "green-cast", "darker-noise", "beige-background")
# Round 3's held-out kinds: committed before any was run, on either half (docstring).
ROUND3 = ("haze", "underexposed", "magenta-cast", "blur-jpeg", "desaturated")
# Round 4's held-out kinds, seen since round 4's final run (a907f53; docstring).
ROUND4 = ("tungsten", "side-light", "down-up", "hot-pixels", "crop-zoom", "chromatic-aberration")
# Round 5's held-out kinds: committed before any was run, on either half (docstring).
ROUND5 = ("roll", "wider-frame", "low-light", "overexposed", "defocus", "sharpened")
# Every kind seen by now (calibration data, both halves), and round 5's held-out ones.
SEEN = (*CONDITIONS, *SEEN_HELD_OUT, *ROUND2, *ROUND3, *ROUND4)
HELD_OUT = (*SEEN_HELD_OUT, *ROUND2, *ROUND3, *ROUND4, *ROUND5)


def make_copy(out: Path, kind: str, domain: str, problems: tuple[int, ...]) -> tuple[Path, Boxer]:
    src = prodg.DATA / domain
    dst = out / "data" / kind / domain
    if dst.exists():
        shutil.rmtree(dst)
    for sub in ("problems", "instructions", "annotated_bboxes", "observations"):
        (dst / sub).mkdir(parents=True)
    shutil.copy(src / "domain.pddl", dst / "domain.pddl")
    f: Boxer = _scale(1.0)
    # eval reads problem1, problem2, ... up to the first missing one: the copy numbers its
    # problems from 1 in the half's order (even half: copy's problemK is ProDG's problem 2K),
    # as numbering.json records.
    for k, i in enumerate(problems, start=1):
        shutil.copy(src / "problems" / f"problem{i}.pddl", dst / "problems" / f"problem{k}.pddl")
        shutil.copy(src / "instructions" / f"problem{i}.txt", dst / "instructions" / f"problem{k}.txt")
        img, f = change_boxes(cv2.imread(str(src / "observations" / f"problem{i}.jpg")), kind)
        cv2.imwrite(str(dst / "observations" / f"problem{k}.png"), img)
        boxes = json.loads((src / "annotated_bboxes" / f"problem{i}.json").read_text())
        for v in boxes.values():
            v["bbox"] = f(v["bbox"])
        (dst / "annotated_bboxes" / f"problem{k}.json").write_text(json.dumps(boxes))
    (dst / "numbering.json").write_text(
        json.dumps({f"problem{k}": f"problem{i}" for k, i in enumerate(problems, 1)})
    )
    return dst.parent, f


def box_scores(data: Path, domain: str, problems: tuple[int, ...], f: Boxer) -> tuple[prodg.BoxScore, float]:
    det = ColorDetector()
    phrases = knowledge_phrases(ROOT / "knowledge" / f"{domain}.toml")
    score, times = prodg.BoxScore(), []
    for k, i in enumerate(problems, start=1):
        img = cv2.imread(str(data / domain / "observations" / f"problem{k}.png"))
        det.detect(img, phrases, color_order="bgr")  # warm-up: the lookup table
        runs = []
        for _ in range(3):
            t = time.perf_counter()
            found = det.detect(img, phrases, color_order="bgr")
            runs.append(time.perf_counter() - t)
        times.append(min(runs))
        truth = [Detection(d.phrase, tuple(f(list(d.box))), d.score) for d in prodg.annotated_boxes(domain, i)]
        score.add(found, truth)
    return score, statistics.median(times)


def run_eval(binary: Path, data: Path, domain: str, out: Path) -> dict[str, float] | str:
    if out.exists():
        shutil.rmtree(out)
    env = dict(os.environ)
    env.setdefault("VILAIN_PYTHON", sys.executable)
    cmd = [str(binary), "eval", "--offline", "--boxes", "color", "--data", str(data), "--domain", domain]
    cmd += ["--repeat", "1", "--json", "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        return f"failed: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}"
    metrics = json.loads(p.stdout)["steps"][0]["default"]["metrics"]
    return {k: metrics[k] for k in KEYS}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", type=Path, default=ROOT / "target" / "debug" / "vilain")
    ap.add_argument("--out", type=Path, default=ROOT / "target" / "perception-split")
    ap.add_argument("--halves", nargs="*", choices=list(HALVES), default=list(HALVES))
    ap.add_argument("--conditions", nargs="*", choices=[*CONDITIONS, *HELD_OUT], default=None)
    ap.add_argument("--domains", nargs="*", default=list(DOMAINS))
    args = ap.parse_args()
    print("| half | condition | domain | box recall | box precision | ms/image | " + " | ".join(KEYS) + " |")
    print("|---|---|---|---|---|---|" + "---|" * len(KEYS))
    for half in args.halves:
        problems = HALVES[half]
        default = list(CONDITIONS) if half == "even" else ["dataset"]
        for kind in default if args.conditions is None else args.conditions:
            for domain in args.domains:
                data, f = make_copy(args.out / half, kind, domain, problems)
                boxes, t = box_scores(data, domain, problems, f)
                ev = run_eval(args.bin, data, domain, args.out / "eval" / f"{half}-{kind}-{domain}")
                cells = ev if isinstance(ev, str) else " | ".join(f"{ev[k]:.2f}" for k in KEYS)
                row = f"| {half} | {kind} | {domain} | {boxes.recall:.3f} | {boxes.precision:.3f} | {t * 1000:.1f}"
                print(f"{row} | {cells} |", flush=True)


if __name__ == "__main__":
    main()
