#!/usr/bin/env python3
"""Python-side measurements for the wheel (issue 10), printed as a markdown table.

1. Call overhead: `vilain.plan(Domain, Problem)` from Python vs the Rust library's
   `plan_sources` on the same in-memory sources (`crates/vilain-py/examples/plan_median.rs`
   in its own process), median of --reps calls per ProDG problem, one Rust call and one
   Python call in turn; then each Python call against the Rust call inside it (`call_ms`).
   Goal: Python <= 1.1 x Rust + 20 us. `--cpu` times both as the thread's CPU time.
2. What Python users run today: unified-planning's `OneshotPlanner(name="fast-downward")`
   (`pip install unified-planning up-fast-downward`), PDDL read + solve per problem, against
   `vilain.plan` on the same paths. Goal: vilain >= 100 x faster (median per problem).
3. Two threads planning different problems at once vs one thread: throughput ratio on the
   same work (goal >= 1.8 on 2 free cores), beside the same workload on Rust threads.

Run with the wheel installed (`pip install .`, or `maturin develop --release`):

    python bench/python_overhead.py                  # everything
    python bench/python_overhead.py --reps 5 --skip-up --threads-s 1   # a quick look

Numbers taken on a loaded machine are not final: rerun on an idle one for BENCHMARKS.md
(`--cpu` makes the per-call comparison usable on a busy one; the thread ratio needs idle cores).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import vilain

ROOT = Path(__file__).resolve().parent.parent
PRODG = ROOT / "data" / "prodg"
DOMAINS = ("cooking", "blocksworld", "hanoi")


def problems() -> list[tuple[str, Path, Path]]:
    return [
        (f"{d}/problem{n}", PRODG / d / "domain.pddl", PRODG / d / "problems" / f"problem{n}.pddl")
        for d in DOMAINS
        for n in range(1, 11)
    ]


# time.perf_counter (wall), or time.thread_time with --cpu (the example's --cpu on the Rust side).
CLOCK = time.perf_counter


# statistics.median, or min with --stat min (the example's --min on the Rust side).
STAT = statistics.median


def rust_example() -> Path:
    """Builds the Rust side once (release, the profile the wheel is built with) and returns it."""
    cmd = ["cargo", "build", "--quiet", "--release", "-p", "vilain-py", "--example", "plan_median"]
    subprocess.run(cmd, cwd=ROOT, check=True)
    return ROOT / "target" / "release" / "examples" / "plan_median"


class RustServer:
    """The Rust side in its own process (`plan_median --serve`): `call(k)` makes one
    `plan_sources` call on the k-th pair of sources, read once at start, and returns its µs;
    `threads(n, rounds)` runs the thread workload there."""

    def __init__(self, exe: Path, tasks: list[tuple[str, Path, Path]]) -> None:
        flags = ["--cpu"] if CLOCK is time.thread_time else []
        pairs = [str(x) for _, d, p in tasks for x in (d, p)]
        self.proc = subprocess.Popen(
            [str(exe), *flags, "--serve", *pairs], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )

    def call(self, k: int) -> float:
        return self._ask(str(k))

    def threads(self, n: int, rounds: int) -> float:
        """Seconds for `n` Rust threads to plan every pair `rounds` times in all."""
        return self._ask(f"threads {n} {rounds}")

    def _ask(self, line: str) -> float:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        return float(self.proc.stdout.readline())

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


@contextlib.contextmanager
def one_cpu() -> Iterator[None]:
    """Both sides of the per-call comparison on one CPU (this process and the Rust process it
    starts, which inherits the mask): on a VM, two vCPUs can differ in speed by what their
    hosts' other tenants do, and that difference would fall on one side only."""
    if not hasattr(os, "sched_setaffinity"):
        yield
        return
    cpus = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {max(cpus)})
    try:
        yield
    finally:
        os.sched_setaffinity(0, cpus)


def goal_table(title: str, rust: str, python: str, rows: Iterator[tuple[str, float, float]]) -> None:
    """Prints one row per (problem, Rust µs, Python µs) with the goal Python ≤ 1.1 x Rust + 20 µs."""
    print(f"## {title}\n")
    print(f"| problem | {rust} | {python} | ratio | added | goal ≤ 1.1xR + 20 µs |")
    print("|---|---:|---:|---:|---:|---|")
    met = total = 0
    for name, r, py in rows:
        ok = py <= 1.1 * r + 20
        met, total = met + ok, total + 1
        print(f"| {name} | {r:.0f} | {py:.0f} | {py / r:.3f} | {py - r:+.0f} | {'yes' if ok else 'no'} |")
    print(f"\ngoal met on {met}/{total} problems\n")


def warm(d: Path, p: Path) -> tuple[vilain.Domain, vilain.Problem]:
    """The parsed inputs, after one call to warm the caches."""
    dom, prob = vilain.Domain(d), vilain.Problem(p)
    vilain.plan(dom, prob)
    return dom, prob


def overhead(exe: Path, tasks: list[tuple[str, Path, Path]], reps: int) -> None:
    """Python's `vilain.plan` against the Rust library in a process of its own, one call each
    in turn (Rust, Python, Rust, ...), so that a change in the machine's speed falls on both
    sides: run one after the other, the two sides' medians swung by 30-50 % here, both ways."""
    server = RustServer(exe, tasks)

    def rows() -> Iterator[tuple[str, float, float]]:
        for k, (name, d, p) in enumerate(tasks):
            dom, prob = warm(d, p)
            server.call(k)  # its warm-up call
            rust, py = [], []
            for _ in range(reps):
                rust.append(server.call(k))
                t = CLOCK()
                vilain.plan(dom, prob)
                py.append((CLOCK() - t) * 1e6)
            yield name, STAT(rust), STAT(py)

    title = f"vilain.plan from Python vs the Rust library in its own process, in turn ({STAT.__name__} µs)"
    try:
        goal_table(title, "Rust plan_sources", "Python vilain.plan", rows())
    finally:
        server.close()


def in_call(tasks: list[tuple[str, Path, Path]], reps: int) -> None:
    """What the Python layer adds, measured inside each call: the wall time of `vilain.plan`
    (its two lines, `_vilain.plan` and `Plan._from_native`, written out so that the native
    result's `call_ms` can be read) against the wall time of the Rust library call
    `plan_sources` inside that same call, its frees included. Both clocks run over the same
    moment, so a neighbour that slows the machine slows both, which separate runs of the two
    sides cannot promise."""
    from vilain import _vilain
    from vilain._types import Plan

    def plan(dom: object, prob: object) -> tuple[object, float]:
        out = _vilain.plan(
            dom, prob, search=None, heuristic=None, time_limit=None, max_states=None, weight=None,
            preferred=True, improve=True, prepass=True,
        )  # fmt: skip
        return Plan._from_native(out["plan"], out["stats"]), float(out["call_ms"]) * 1e3

    def rows() -> Iterator[tuple[str, float, float]]:
        for name, d, p in tasks:
            dom, prob = warm(d, p)
            walls, inside = [], []
            for _ in range(reps):
                t = time.perf_counter()  # wall, like `call_ms`
                _, rust_us = plan(dom, prob)
                walls.append((time.perf_counter() - t) * 1e6)
                inside.append(rust_us)
            yield name, statistics.median(inside), statistics.median(walls)

    title = "vilain.plan: the Python call vs the Rust library call inside it (median µs)"
    goal_table(title, "Rust plan_sources (inside)", "Python call", rows())


def versus_up(tasks: list[tuple[str, Path, Path]]) -> None:
    try:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment
    except ImportError:
        print("unified-planning is not installed (pip install unified-planning up-fast-downward): skipped\n")
        return
    env = get_environment()
    env.credits_stream = None
    # ProDG as unified-planning can read it: hanoi's action `move` shares its name with a
    # predicate, and cooking's empty `(:functions)` section does not parse there.
    env.error_used_name = False
    scratch = Path(tempfile.mkdtemp(prefix="vilain-bench-up-"))
    up_s, vi_s, failed = [], [], []
    for name, d, p in tasks:
        up_d = scratch / f"{d.parent.name}-domain.pddl"
        up_d.write_text(re.sub(r"\(:functions[^()]*\)", "", d.read_text()))
        t = time.perf_counter()
        try:
            problem = PDDLReader().parse_problem(str(up_d), str(p))
            with OneshotPlanner(name="fast-downward") as planner:
                result = planner.solve(problem)
        except Exception as e:  # unified-planning's reader rejects some ProDG files
            failed.append(f"{name} ({type(e).__name__})")
            continue
        if result.plan is None:
            failed.append(f"{name} (no plan: {result.status})")
            continue
        up_s.append(time.perf_counter() - t)
        t = time.perf_counter()
        vilain.plan(d, p)
        vi_s.append(time.perf_counter() - t)
    if not up_s:
        print(f"unified-planning solved none of the problems: {', '.join(failed)}\n")
        return
    mu, mv = statistics.median(up_s), statistics.median(vi_s)
    print(f"## vs unified-planning OneshotPlanner(fast-downward), read + solve, {len(up_s)} ProDG problems\n")
    if failed:
        print(f"unified-planning failed on {len(failed)}: {', '.join(failed)}\n")
    print("| | median per problem | total |")
    print("|---|---:|---:|")
    print(f"| unified-planning + up-fast-downward | {mu * 1e3:.1f} ms | {sum(up_s):.2f} s |")
    print(f"| vilain.plan (paths) | {mv * 1e3:.2f} ms | {sum(vi_s):.3f} s |")
    print(f"\nmedian speed-up {mu / mv:.0f}x (goal ≥ 100x)\n")


def threads(exe: Path, tasks: list[tuple[str, Path, Path]], seconds: float, trials: int) -> None:
    """The same work both ways: every thread plans all the problems, in the same order from
    its own starting point (so two threads plan different problems at once), the same number
    of rounds; two threads do half the rounds each. The ratio is then time(1) / time(2), with
    no problem mix that differs between the runs and no thread idle while the other finishes
    a round of different length. The same workload runs in Rust without Python
    (`plan_median --serve`, `threads N ROUNDS`), interleaved with the Python runs, for what
    the machine itself gives at that moment."""
    parsed = [(vilain.Domain(d), vilain.Problem(p)) for _, d, p in tasks]
    for dp in parsed:  # warm-up: first-call costs (imports, allocator growth) out of the window
        vilain.plan(*dp)
    t = time.perf_counter()
    for dp in parsed:
        vilain.plan(*dp)
    # An even number of rounds of about `seconds` in total.
    rounds = max(2, 2 * round(seconds / (time.perf_counter() - t) / 2))

    def python(n_threads: int) -> float:
        # The clock starts once every thread has planned one untimed round: a new thread's
        # first calls also grow its allocator heap, which a long-lived worker pays once.
        ready = threading.Barrier(n_threads + 1)

        def work(i: int) -> None:
            start = i * len(parsed) // n_threads
            order = parsed[start:] + parsed[:start]
            for dp in order:
                vilain.plan(*dp)
            ready.wait()
            for _ in range(rounds // n_threads):
                for dp in order:
                    vilain.plan(*dp)

        ts = [threading.Thread(target=work, args=(i,)) for i in range(n_threads)]
        for th in ts:
            th.start()
        ready.wait()
        t0 = time.perf_counter()
        for th in ts:
            th.join()
        return time.perf_counter() - t0

    server = RustServer(exe, tasks)
    run = {"python": python, "rust": lambda n: server.threads(n, rounds)}
    times: dict[tuple[str, int], list[float]] = {(side, n): [] for side in run for n in (1, 2)}
    try:
        # Each trial runs one thread and two threads next to each other, in turns 1-2 then 2-1,
        # so that a drift in the machine's speed falls on both; the ratio is the median of the
        # trials' ratios.
        for trial in range(trials):
            for side in run:
                for n in (1, 2) if trial % 2 == 0 else (2, 1):
                    times[side, n].append(run[side](n))
    finally:
        server.close()
    plans = rounds * len(parsed)
    print(f"## Two threads planning at once ({rounds} rounds of the {len(parsed)} problems, {trials} trials)\n")
    print("| | 1 thread, plans/s (median) | 2 threads, plans/s (median) | ratio (median of the trials') |")
    print("|---|---:|---:|---:|")
    ratio = {}
    for side, label in (("python", "Python `vilain.plan`"), ("rust", "Rust `plan_sources`, no Python")):
        one, two = times[side, 1], times[side, 2]
        ratio[side] = statistics.median(a / b for a, b in zip(one, two))
        rates = plans / statistics.median(one), plans / statistics.median(two)
        print(f"| {label} | {rates[0]:.0f} | {rates[1]:.0f} | {ratio[side]:.2f} |")
    for side in run:
        trial_ratios = " ".join(f"{a / b:.2f}" for a, b in zip(times[side, 1], times[side, 2]))
        print(f"\n{side} trials' ratios: {trial_ratios}", end="")
    print(f"\n\nthroughput ratio {ratio['python']:.2f} (goal ≥ 1.8 on 2 free cores)\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=50, help="calls per problem for the medians")
    ap.add_argument("--skip-up", action="store_true", help="skip unified-planning")
    ap.add_argument("--threads-s", type=float, default=3.0, help="seconds of work per thread-throughput run")
    ap.add_argument(
        "--cpu",
        action="store_true",
        help="time per call as the thread's CPU time, both sides (for a loaded machine; not for the threads part)",
    )
    ap.add_argument(
        "--stat",
        choices=["median", "min"],
        default="median",
        help="per-call figure on both sides: the median, or the fastest call (the least disturbed)",
    )
    ap.add_argument("--skip-threads", action="store_true", help="skip the two-thread throughput run")
    ap.add_argument("--trials", type=int, default=5, help="interleaved runs per thread count (their median)")
    args = ap.parse_args()
    global CLOCK, STAT
    if args.cpu:
        CLOCK = time.thread_time
    if args.stat == "min":
        STAT = min
    tasks = problems()
    print(f"vilain {vilain.__version__}, Python {sys.version.split()[0]}\n")
    exe = rust_example()  # built before the pinning, on every core
    with one_cpu():
        overhead(exe, tasks, args.reps)
        in_call(tasks, args.reps)
    if not args.skip_up:
        versus_up(tasks)
    if not args.skip_threads:
        threads(exe, tasks, args.threads_s, args.trials)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
