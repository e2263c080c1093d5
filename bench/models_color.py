"""ColorDetector on ProDG: time per image and the scores of tests/models (boxes against the
annotations, what each object rests on), on the dataset and on changed copies of it.

    .venv/bin/python bench/models_color.py [--repeat N]

Prints one line per condition. Times are the median over N runs per image (after one warm-up
run), per 512x512 image, on whatever machine runs it: say how loaded it was."""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "python"), str(ROOT / "tests" / "models")]

import cv2  # noqa: E402 (after the sys.path line)
import prodg  # noqa: E402
from vilain_models import ColorDetector  # noqa: E402


def phrases(domain: str) -> list[str]:
    with open(ROOT / "knowledge" / f"{domain}.toml", "rb") as f:
        return [o["phrase"] for o in tomllib.load(f)["object"]]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    det = ColorDetector()
    times = []
    for domain, i in prodg.PROBLEMS:
        img = cv2.imread(str(prodg.image_path(domain, i)))
        det.detect(img, phrases(domain), color_order="bgr")  # warm-up: builds the lookup table
        runs = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            det.detect(img, phrases(domain), color_order="bgr")
            runs.append(time.perf_counter() - t)
        times.append(statistics.median(runs))
    print(f"time per 512x512 image: median {statistics.median(times) * 1000:.1f} ms, max {max(times) * 1000:.1f} ms")
    for kind in (None, *prodg.PERTURBATIONS):
        boxes, right = prodg.BoxScore(), 0
        for domain, i in prodg.PROBLEMS:
            img = cv2.imread(str(prodg.image_path(domain, i)))
            f = 1.0
            if kind is not None:
                img, f = prodg.perturb(img, kind)
            found = prodg.scaled(det.detect(img, phrases(domain), color_order="bgr"), 1 / f)
            truth = prodg.annotated_boxes(domain, i)
            if domain == "hanoi":
                boxes.add(found, truth)
            right += prodg.same_supports(found, truth)
        print(
            f"{kind or 'dataset':9s} hanoi boxes recall {boxes.recall:.3f} precision {boxes.precision:.3f} (IoU 0.5); "
            f"rests-on right {right}/20"
        )


if __name__ == "__main__":
    main()
