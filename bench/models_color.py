"""ColorDetector on ProDG: time per image and the scores of tests/models (boxes against the
annotations, what each object rests on), on the dataset and on changed copies of it.

    .venv/bin/python bench/models_color.py [--repeat N]

Prints one line per condition. Times are the median over N runs per image (after one warm-up
run), per 512x512 image, on whatever machine runs it: say how loaded it was."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "models"), str(ROOT / "tests" / "support")]

import cv2  # noqa: E402 (after the sys.path line)
import prodg  # noqa: E402
from vilain.models import ColorDetector  # noqa: E402


def phrases(domain: str) -> list[str]:
    with open(ROOT / "knowledge" / f"{domain}.toml", "rb") as f:
        return [o["phrase"] for o in tomllib.load(f)["object"]]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--core", action="store_true", help="also score objects and on-facts through the vilain binary"
    )
    ap.add_argument("--dump", type=Path, help="write every detection (all images, all conditions) as JSON here")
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
    print(
        f"time per 512x512 image: median {statistics.median(times) * 1000:.1f} ms, max {max(times) * 1000:.1f} ms"
    )
    dump: dict[str, list[list[object]]] = {}
    for kind in (None, *prodg.PERTURBATIONS):
        boxes, right = prodg.BoxScore(), 0
        for domain, i in prodg.PROBLEMS:
            img = cv2.imread(str(prodg.image_path(domain, i)))
            f = 1.0
            if kind is not None:
                img, f = prodg.perturb(img, kind)
            raw = det.detect(img, phrases(domain), color_order="bgr")
            dump[f"{kind or 'dataset'}/{domain}{i}"] = [[d.phrase, list(d.box), d.score] for d in raw]
            found = prodg.scaled(raw, 1 / f)
            truth = prodg.annotated_boxes(domain, i)
            if domain == "hanoi":
                boxes.add(found, truth)
            right += prodg.same_supports(found, truth)
        print(
            f"{kind or 'dataset':9s} hanoi boxes recall {boxes.recall:.3f} "
            f"precision {boxes.precision:.3f} (IoU 0.5); rests-on right {right}/20"
        )
    if args.dump:
        # Exact boxes, so that a change meant to be speed-only can be shown to change none.
        args.dump.write_text(json.dumps(dump, indent=0, sort_keys=True))
    if args.core:
        score_through_core(det)


def score_through_core(det: ColorDetector) -> None:
    """The ground truth's objects and on/ontable facts from the Rust core's naming of the boxes."""
    import tempfile

    import core
    from locate import vilain_binary

    exe = vilain_binary()
    if exe is None:
        print("core: no vilain binary (cargo build -p vilain-cli)")
        return
    objects_right, on_right, wrong = 0, 0, []
    with tempfile.TemporaryDirectory() as tmp:
        for domain, i in prodg.PROBLEMS:
            dets = det.detect(str(prodg.image_path(domain, i)), phrases(domain))
            reading = core.interpret(exe, domain, i, dets, Path(tmp))
            truth = prodg.truth_pddl(domain, i)
            ok_objects = reading.objects == prodg.truth_objects(truth)
            ok_on = prodg.on_facts(reading.names, dets) == prodg.truth_on_facts(truth)
            objects_right += ok_objects
            on_right += ok_on
            if not (ok_objects and ok_on):
                wrong.append(f"{domain}{i}")
    print(
        f"core: objects exact {objects_right}/20, on facts exact {on_right}/20; "
        f"wrong: {', '.join(wrong) or 'none'}"
    )


if __name__ == "__main__":
    main()
