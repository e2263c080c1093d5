"""Per frame, warm: image -> validated plan with ColorDetector and no LLM, on ProDG's 512² images
(hanoi problem 4, blocksworld problem 3), the issue-19 measure.

    target/py-test-venv/bin/python bench/frame.py [--frames 50] [--warmup 3] [--cli-runs 10] \\
        [--out bench/results/frame.txt]

Needs the wheel installed in the running Python (`vilain`, OpenCV), and, unless skipped,
`target/release/examples/robot_loop` (`cargo build --release -p vilain-core --examples`) and
`target/release/vilain` (`cargo build --release -p vilain-cli`).

1. Python, one `vilain.Interpreter` per domain (offline), `--warmup` frames first, then per frame,
   interleaved so that the machine's load hits all three alike: (a) `interp.interpret(image,
   instruction)`, image -> validated plan in one call; (b) `interp.scene(image)`, the detector
   alone; (c) `interp.interpret(scene, instruction)` on (b)'s scene, the interpreter alone. The
   medians and the ratio a / (b + c): what the one call costs beyond its two parts.
2. Rust, `robot_loop IMG_DIR N --repeat FRAMES` (one perception worker session and one
   Interpreter, the first frame excluded), its `summary:` line: median detect, interpret, frame.
3. The CLI, `vilain interpret --image IMG --offline` as a process per image, `--cli-runs` times:
   what a caller that spawns the program per image pays (the worker's start included).

Everything printed also goes to `--out`, with the commit, the date and the load before and after.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = [("hanoi", 4), ("blocksworld", 3)]
ROBOT_LOOP = ROOT / "target" / "release" / "examples" / "robot_loop"
CLI = ROOT / "target" / "release" / "vilain"
SUMMARY = re.compile(
    r"summary: warm frames (\d+).*median detect ([\d.]+) ms, interpret ([\d.]+) ms, frame ([\d.]+) ms"
    r".*all solved and valid: (\w+)"
)


class Log:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, line: str = "") -> None:
        print(line, flush=True)
        self.lines.append(line)


def stamp() -> str:
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout.strip()
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    ).stdout.strip()
    date = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    up = subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    return f"commit {commit or 'unknown'}{' (tree modified)' if dirty else ''}, {date}, uptime: {up}"


def ms(t0: float) -> float:
    return (time.perf_counter() - t0) * 1000


def case_paths(domain: str, n: int) -> tuple[Path, Path, Path, str]:
    d = ROOT / "data" / "prodg" / domain
    image = d / "observations" / f"problem{n}.jpg"
    instruction = (d / "instructions" / f"problem{n}.txt").read_text()
    return d, d / "domain.pddl", image, instruction


def python_frames(log: Log, domain: str, n: int, frames: int, warmup: int) -> dict[str, float]:
    import vilain

    _, domain_file, image, instruction = case_paths(domain, n)
    interp = vilain.Interpreter(domain_file, ROOT / "knowledge" / f"{domain}.toml")
    a, b, c = [], [], []
    for i in range(warmup + frames):
        t = time.perf_counter()
        whole = interp.interpret(image, instruction)
        ta = ms(t)
        t = time.perf_counter()
        scene = interp.scene(image)
        tb = ms(t)
        t = time.perf_counter()
        alone = interp.interpret(scene, instruction)
        tc = ms(t)
        if not (whole.valid and alone.valid):
            raise SystemExit(f"{domain} {n}: frame {i}: not solved and valid ({whole.verdict}, {alone.verdict})")
        if i >= warmup:
            a.append(ta)
            b.append(tb)
            c.append(tc)
    steps = len(whole.plan) if whole.plan is not None else 0
    med = {k: statistics.median(v) for k, v in (("a", a), ("b", b), ("c", c))}
    ratio = med["a"] / (med["b"] + med["c"])
    log(f"python {domain} {n}: {frames} frames after {warmup} warm-up, plan {steps} steps, all valid")
    log(f"  (a) interpret(image):      median {med['a']:.2f} ms  (min {min(a):.2f}, max {max(a):.2f})")
    log(f"  (b) scene(image):          median {med['b']:.2f} ms  (min {min(b):.2f}, max {max(b):.2f})")
    log(f"  (c) interpret(scene):      median {med['c']:.2f} ms  (min {min(c):.2f}, max {max(c):.2f})")
    log(f"  a / (b + c) = {ratio:.3f}")
    return {**med, "ratio": ratio}


def rust_frames(log: Log, domain: str, n: int, frames: int, py: dict[str, float]) -> None:
    d, _, _, _ = case_paths(domain, n)
    cmd = [str(ROBOT_LOOP), str(d.relative_to(ROOT)), str(n), "--repeat", str(frames)]
    env = {**os.environ, "VILAIN_PYTHON": sys.executable}
    p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    m = SUMMARY.search(p.stdout)
    if m is None:
        log(f"rust {domain} {n}: no summary (exit {p.returncode}): {p.stdout[-500:]} {p.stderr[-500:]}")
        return
    warm, det, interp, frame, ok = m.groups()
    log(
        f"rust robot_loop {domain} {n} --repeat {frames} (exit {p.returncode}): "
        f"{warm} warm frames, all valid: {ok}"
    )
    first = next((line for line in p.stdout.splitlines() if line.startswith("frame   1")), "")
    log(f"  {p.stdout.splitlines()[0]}")
    log(f"  {first.strip()}")
    log(f"  median detect {det} ms, interpret {interp} ms, frame {frame} ms")
    ratio = float(frame) / (float(det) + float(interp))
    log(f"  frame / (detect + interpret) = {ratio:.3f} (the same frames: what the loop adds)")
    # The worker's detect includes the pipe, the JSON and the image read; against the detector
    # alone in process (Python's (b)) and the interpreter alone ((c)), timed in this run before.
    log(f"  frame / (python b + c) = {float(frame) / (py['b'] + py['c']):.3f}")


def cli_runs(log: Log, domain: str, n: int, runs: int) -> None:
    _, domain_file, image, instruction = case_paths(domain, n)
    cmd = [
        str(CLI),
        "interpret",
        "--domain",
        str(domain_file),
        "--knowledge",
        str(ROOT / "knowledge" / f"{domain}.toml"),
    ]
    cmd += ["--image", str(image), "--instruction", instruction, "--offline"]
    env = {**os.environ, "VILAIN_PYTHON": sys.executable}
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
        times.append(ms(t))
        if p.returncode != 0:
            log(f"cli {domain} {n}: exit {p.returncode}: {p.stderr[-500:]}")
            return
    shown = " ".join(f"{t:.0f}" for t in times)
    log(
        f"cli vilain interpret --image --offline {domain} {n}: "
        f"median {statistics.median(times):.0f} ms/image ({shown})"
    )


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--frames", type=int, default=50)
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--cli-runs", type=int, default=10)
    p.add_argument("--skip-rust", action="store_true")
    p.add_argument("--skip-cli", action="store_true")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "frame.txt")
    args = p.parse_args()
    log = Log()
    log(f"# bench/frame.py: {stamp()}")
    log(f"# python {platform.python_version()}, {os.cpu_count()} cpus, detector color, no LLM")
    py = {(domain, n): python_frames(log, domain, n, args.frames, args.warmup) for domain, n in CASES}
    if not args.skip_rust:
        for domain, n in CASES:
            rust_frames(log, domain, n, args.frames, py[domain, n])
    if not args.skip_cli:
        for domain, n in CASES:
            cli_runs(log, domain, n, args.cli_runs)
    log(f"# end: {stamp()}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(log.lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
