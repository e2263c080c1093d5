"""Perception per image: a fresh `python -m vilain.models detect` process per image (how
`vilain interpret --image` and `eval --boxes` ran the detector before the worker) against one
`python -m vilain.models.worker` session serving every image (how they run it now).

    .venv/bin/python bench/perception_session.py [--detector color] [--rounds 3]

On the 10 hanoi scenes (data/prodg/hanoi/observations/problem*.jpg) with knowledge/hanoi.toml's
phrases. (a) times each whole `detect` process, from spawn to exit; (b) starts one worker (its
start, the models' load, is printed apart), then times each request line to its answer line, the
first image excluded as warm-up. Prints the median ms per image of both, over all rounds, on
whatever machine runs it: say how loaded it was.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KNOWLEDGE = ROOT / "knowledge" / "hanoi.toml"
IMAGES = [ROOT / "data" / "prodg" / "hanoi" / "observations" / f"problem{n}.jpg" for n in range(1, 11)]


def per_process(detector: str) -> list[float]:
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for image in IMAGES:
            out = Path(tmp) / "det.json"
            cmd = [sys.executable, "-m", "vilain.models", "detect", "--image", str(image)]
            cmd += ["--knowledge", str(KNOWLEDGE), "--detector", detector, "--out", str(out)]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            times.append((time.perf_counter() - t0) * 1000)
    return times


def per_session(detector: str, phrases: list[str]) -> tuple[float, list[float]]:
    """The worker's start (ms) and the ms per image, the first image (warm-up) excluded."""
    t0 = time.perf_counter()
    p = subprocess.Popen(
        [sys.executable, "-m", "vilain.models.worker", "--detector", detector],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert p.stdin is not None and p.stdout is not None
    ready = json.loads(p.stdout.readline())
    assert ready["ready"], ready
    start_ms = (time.perf_counter() - t0) * 1000
    times = []
    for i, image in enumerate(IMAGES, 1):
        t = time.perf_counter()
        p.stdin.write(json.dumps({"id": i, "image": str(image), "phrases": phrases}) + "\n")
        p.stdin.flush()
        answer = json.loads(p.stdout.readline())
        assert answer["id"] == i and answer["ok"], answer
        times.append((time.perf_counter() - t) * 1000)
    p.stdin.close()
    assert p.wait(timeout=30) == 0
    return start_ms, times[1:]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--detector", default="color")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    from vilain.models.phrases import knowledge_phrases

    phrases = knowledge_phrases(KNOWLEDGE)
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} cpus, load {os.getloadavg()[0]:.2f}")
    print(f"detector {args.detector}, {len(IMAGES)} hanoi images, {args.rounds} rounds")
    procs: list[float] = []
    starts: list[float] = []
    served: list[float] = []
    for r in range(args.rounds):
        a = per_process(args.detector)
        s, b = per_session(args.detector, phrases)
        procs += a
        starts.append(s)
        served += b
        print(f"round {r + 1}: per-process " + " ".join(f"{t:.0f}" for t in a) + " ms")
        print(f"round {r + 1}: session start {s:.0f} ms, per image " + " ".join(f"{t:.1f}" for t in b) + " ms")
    med_a, med_b = statistics.median(procs), statistics.median(served)
    print(f"(a) a process per image:   median {med_a:.1f} ms/image (n={len(procs)})")
    print(f"(b) one session, warm:     median {med_b:.1f} ms/image (n={len(served)}, first image excluded)")
    print(f"    session start (ready): median {statistics.median(starts):.0f} ms (n={len(starts)})")
    print(f"    speed-up per image:    {med_a / med_b:.1f}x")


if __name__ == "__main__":
    main()
