#!/usr/bin/env python3
"""Optimal plan lengths and costs from Fast Downward, recorded for vilain's optimality test.

`crates/pddl/tests/planner_optimal.rs` asserts that vilain's A* (h_max and blind) finds plans of
exactly these costs. The reference must come from a planner that shares no code with vilain, so
this script runs Fast Downward's optimal configuration (A* with LM-cut, `--alias
seq-opt-lmcut`) outside the test and writes the table the test reads. Rerun it when the task list
changes:

    python3 -m venv .venv && .venv/bin/pip install up-fast-downward
    .venv/bin/python bench/optimal_reference.py            # writes the table below

Tasks: the 30 ProDG problems and the benchmark tasks named in BENCHMARK_TASKS (small enough
for a debug-build A* with blind search in the test).
"""

import argparse
import importlib.util
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
OUT = ROOT / "crates" / "pddl" / "tests" / "data" / "optimal_plans.tsv"
# Both optimal. LM-cut does not support conditional effects: those tasks get blind A*.
# (driver options before the files, search options after them)
LMCUT = (["--alias", "seq-opt-lmcut"], [])
BLIND = ([], ["--search", "astar(blind())"])

# domain -> instances: those where A* (h_max and blind) in a debug build takes at most a few
# seconds (ferry p01 and elevators p01 took 40-100 s, so they are not here).
BENCHMARK_TASKS = {
    "blocks": ["p01", "p02", "p03", "p04"],
    "blocks-typed": ["p01", "p02"],
    "briefcaseworld": ["p01"],
    "depots": ["p01"],
    "driverlog": ["p01", "p02"],
    "grid": ["p01"],
    "gripper": ["p01", "p02"],
    "hanoi": ["p01", "p02", "p03", "p04", "p05"],
    "logistics": ["p01"],
    "miconic": ["p01", "p02", "p03"],
    "miconic-simpleadl": ["p01", "p02"],
    "psr-small": ["p01", "p02"],
    "rovers": ["p01"],
    "satellite": ["p01"],
    "visitall": ["p01", "p02"],
    "zenotravel": ["p01", "p02"],
}


def driver():
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("up_fast_downward is not installed (pip install up-fast-downward)")
    return Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"


def version(fd):
    out = subprocess.run([sys.executable, str(fd), "--version"], capture_output=True, text=True).stdout
    return " ".join(line.strip() for line in out.splitlines() if line.strip())


def tasks():
    prodg = ROOT / "data" / "prodg"
    for dom in ["blocksworld", "cooking", "hanoi"]:
        for k in range(1, 11):
            yield (
                f"prodg/{dom}/problem{k}",
                prodg / dom / "domain.pddl",
                prodg / dom / "problems" / f"problem{k}.pddl",
            )
    for dom, insts in BENCHMARK_TASKS.items():
        for inst in insts:
            d = SHARED / "benchmarks" / dom
            own = d / f"{inst}-domain.pddl"
            yield f"benchmarks/{dom}/{inst}", own if own.exists() else d / "domain.pddl", d / f"{inst}.pddl"


def run_fd(fd, config, domain, problem, time_limit):
    # FD writes output.sas and the plan into its working directory: a scratch one per task.
    with tempfile.TemporaryDirectory(prefix="vilain-optref-") as tmp:
        cmd = [
            sys.executable,
            str(fd),
            "--overall-time-limit",
            f"{time_limit}s",
            "--plan-file",
            "plan.txt",
            *config[0],
            str(domain),
            str(problem),
            *config[1],
        ]
        p = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
        length = re.search(r"Plan length: (\d+) step", p.stdout)
        cost = re.search(r"Plan cost: (\d+)", p.stdout)
        if not (length and cost):
            return None, p.stdout + p.stderr
        return (int(length.group(1)), int(cost.group(1))), ""


def solve(fd, domain, problem, time_limit):
    """(length, cost, configuration): LM-cut, or blind A* where LM-cut does not apply."""
    r, out = run_fd(fd, LMCUT, domain, problem, time_limit)
    if r is None and "conditional effects" in out:
        r, out = run_fd(fd, BLIND, domain, problem, time_limit)
        return (*r, "blind") if r else None
    return (*r, "lmcut") if r else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--time-limit", type=int, default=300, help="seconds per task")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    if not (SHARED / "benchmarks").is_dir():
        sys.exit(f"{SHARED / 'benchmarks'} not found")
    fd = driver()
    rows = []
    for name, domain, problem in tasks():
        r = solve(fd, domain, problem, args.time_limit)
        if r is None:
            sys.exit(f"{name}: Fast Downward found no plan within {args.time_limit} s; drop the task")
        print(f"{name}\t{r[0]}\t{r[1]}\t{r[2]}", file=sys.stderr)
        rows.append(f"{name}\t{r[0]}\t{r[1]}\t{r[2]}")
    header = [
        "# Optimal plans, computed outside the tests by Fast Downward's optimal A*.",
        f"# Fast Downward: {version(fd)} (PyPI up-fast-downward 1.0.0)",
        "# config lmcut: fast-downward.py --plan-file plan.txt --alias seq-opt-lmcut DOMAIN PROBLEM",
        "# config blind (LM-cut rejects conditional effects): fast-downward.py --plan-file plan.txt"
        " DOMAIN PROBLEM --search 'astar(blind())'",
        "# Written by bench/optimal_reference.py; read by crates/pddl/tests/planner_optimal.rs.",
        "# cost is the metric's total-cost where the task has one, else the plan length.",
        "task\tlength\tcost\tconfig",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(header + rows) + "\n")
    print(f"wrote {args.out} ({len(rows)} tasks)", file=sys.stderr)


if __name__ == "__main__":
    main()
