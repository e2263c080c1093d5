#!/usr/bin/env python3
"""ColorDetector's CPU time per stage (process CPU, OpenCV on one thread), on the 20 ProDG
blocksworld and hanoi images: where a change to the detector should look first.

    .venv/bin/python bench/color_stages.py [ROOT]

ROOT (default: this checkout) is a tree with `tests/models` and `knowledge/`; the detector is
the installed `vilain.models`, so an older version is timed from a venv with its wheel. CPU time, not
wall time, so that a loaded machine still gives comparable figures (interleave old and new)."""

from __future__ import annotations

import collections
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import tomllib

ROOT = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "models")]

import cv2  # noqa: E402 (after the sys.path line)
import prodg  # noqa: E402
import vilain.models.color_detector as cd  # noqa: E402

STAGES = ("_white_balance", "_blob_boxes", "_vertical_boxes", "_one_per_place", "load_rgb", "_bounds")
spent: collections.Counter[str] = collections.Counter()


def timed(name: str, f: Callable[..., Any]) -> Callable[..., Any]:
    def g(*a: Any, **k: Any) -> Any:
        t = time.process_time()
        try:
            return f(*a, **k)
        finally:
            spent[name] += time.process_time() - t

    return g


def main() -> None:
    cv2.setNumThreads(1)
    for name in STAGES:
        if hasattr(cd, name):
            setattr(cd, name, timed(name, getattr(cd, name)))
    cd.ColorDetector._classify = timed("_classify", cd.ColorDetector._classify)  # type: ignore[method-assign]
    det = cd.ColorDetector()
    images = []
    for domain, i in prodg.PROBLEMS:
        with open(ROOT / "knowledge" / f"{domain}.toml", "rb") as f:
            phrases = [o["phrase"] for o in tomllib.load(f)["object"]]
        images.append((cv2.imread(str(prodg.image_path(domain, i))), phrases))
    for img, phrases in images:  # warm-up: the lookup tables
        det.detect(img, phrases, color_order="bgr")
    spent.clear()
    rounds = 5
    t = time.process_time()
    for _ in range(rounds):
        for img, phrases in images:
            det.detect(img, phrases, color_order="bgr")
    n = rounds * len(images)
    print(f"{ROOT}: {(time.process_time() - t) / n * 1e3:.2f} ms CPU per image")
    for name, s in spent.most_common():
        print(f"  {name:16s} {s / n * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
