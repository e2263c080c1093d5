"""Grounding DINO, OWLv2 and BLIP-2 built from the tiny random configs of tests/models, saved and
loaded through the users' code path: load time and per-image time on this machine's CPU (or the
GPU with --device cuda: the same code, in half precision). The tiny models measure the pipeline's
overhead (processor, post-processing, loading), not the real models' speed.

    .venv/bin/python bench/models_neural.py [--device cpu|cuda] [--repeat N]
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "models")]

import cv2  # noqa: E402 (after the sys.path line)
import tiny_models  # noqa: E402
from vilain.models import Blip2Captioner, GroundingDinoDetector, Owlv2Detector  # noqa: E402

PHRASES = ["green disk", "blue disk", "pink disk", "wooden stick"]


def timed(fn: Callable[[], object], repeat: int) -> float:
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    img = cv2.imread(str(ROOT / "data" / "prodg" / "hanoi" / "observations" / "problem1.jpg"))
    with tempfile.TemporaryDirectory() as tmp:
        for name, save, cls in (
            ("grounding-dino", tiny_models.save_grounding_dino, GroundingDinoDetector),
            ("owlv2", tiny_models.save_owlv2, Owlv2Detector),
            ("blip2", tiny_models.save_blip2, Blip2Captioner),
        ):
            folder = save(Path(tmp) / name)
            t = time.perf_counter()
            model = cls(model_dir=folder, device=args.device)
            load = time.perf_counter() - t
            if name == "blip2":
                boxes = GroundingDinoDetector(
                    model_dir=Path(tmp) / "grounding-dino",
                    box_threshold=0.0,
                    text_threshold=0.0,
                )
                dets = boxes.detect(img, PHRASES, color_order="bgr")[:6]
                run = timed(functools.partial(model.caption, img, dets, color_order="bgr"), args.repeat)
                what = f"per image ({len(dets)} boxes, one batch)"
            else:
                model.detect(img, PHRASES, color_order="bgr")
                run = timed(functools.partial(model.detect, img, PHRASES, color_order="bgr"), args.repeat)
                what = "per 512x512 image"
            print(
                f"{name:15s} load {load * 1000:7.1f} ms   {what} {run * 1000:7.1f} ms"
                f"   device {model.device} {model.dtype}"
            )


if __name__ == "__main__":
    main()
