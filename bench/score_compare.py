#!/usr/bin/env python3
"""`vilain score` on the 300 plain-step outputs beside what a Python user runs for the same
verdicts: unified-planning's PDDL reader (R_syntax), its OneshotPlanner with Fast Downward
(R_plan) and its plan validator, one problem after another, in the same run on the same machine.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install unified-planning up-fast-downward
    cargo build --release -p vilain-cli
    bench/.venv/bin/python bench/score_compare.py [--limit N] [--time-limit S]

Prints one line per tool: wall seconds for all problems and the verdict counts, then the ratio.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GPT4 = ROOT.parent / "shared" / "prodg-gpt4-plain"
DOMAINS = ["cooking", "blocksworld", "hanoi"]


def vilain(binary: Path, time_limit: int) -> tuple[float, dict[str, list[int]]]:
    t0 = time.perf_counter()
    counts: dict[str, list[int]] = {}
    for d in DOMAINS:
        out = subprocess.run(
            [
                str(binary),
                "score",
                "--data",
                str(ROOT / "data/prodg"),
                "--domain",
                d,
                "--generated",
                str(GPT4 / d / "problems"),
                "--time-limit",
                str(time_limit),
                "--json",
            ],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        import json

        c = json.loads(out)["metrics"]["counts"]
        counts[d] = [c["syntax_ok"], c["plan_ok"]]
    return time.perf_counter() - t0, counts


def unified_planning(limit: int | None, time_limit: int) -> tuple[float, dict[str, list[int]]]:
    import unified_planning.shortcuts as up
    from unified_planning.engines import PlanGenerationResultStatus
    from unified_planning.io import PDDLReader

    env = up.get_environment()
    env.credits_stream = None
    # ProDG names a type and an object `robot` (blocksworld) and an action and ... `move` (hanoi);
    # unified-planning refuses that unless told otherwise.
    env.error_used_name = False
    import re
    import tempfile

    scratch = Path(tempfile.mkdtemp(prefix="score-compare-"))
    t0 = time.perf_counter()
    counts: dict[str, list[int]] = {}
    for d in DOMAINS:
        ok_syntax = ok_plan = 0
        # unified-planning's parser rejects cooking's empty `(:functions ;todo ...)` section: it
        # gets a copy without it (the only edit; the other domains are read as they are).
        text = (ROOT / "data/prodg" / d / "domain.pddl").read_text()
        text = re.sub(r"\(:functions[^()]*\)", "", text)
        domain = str(scratch / f"{d}.pddl")
        Path(domain).write_text(text)
        for k in range(1, (limit or 100) + 1):
            problem_path = str(GPT4 / d / "problems" / f"problem{k}.pddl")
            try:
                problem = PDDLReader().parse_problem(domain, problem_path)
            except Exception:
                continue
            ok_syntax += 1
            try:
                with up.OneshotPlanner(name="fast-downward") as planner:
                    result = planner.solve(problem, timeout=time_limit)
                if result.status not in (
                    PlanGenerationResultStatus.SOLVED_SATISFICING,
                    PlanGenerationResultStatus.SOLVED_OPTIMALLY,
                ):
                    continue
                with up.PlanValidator(problem_kind=problem.kind) as validator:
                    if validator.validate(problem, result.plan).status.name == "VALID":
                        ok_plan += 1
            except Exception:
                continue
        counts[d] = [ok_syntax, ok_plan]
    return time.perf_counter() - t0, counts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vilain", type=Path, default=ROOT / "target/release/vilain")
    ap.add_argument(
        "--limit", type=int, default=None, help="problems per domain for unified-planning (default: all 100)"
    )
    ap.add_argument("--time-limit", type=int, default=60)
    args = ap.parse_args()
    if not GPT4.is_dir():
        print(f"{GPT4} not found", file=sys.stderr)
        return 2
    tv, cv = vilain(args.vilain, args.time_limit)
    print(f"vilain score        {tv:8.2f} s  for 300 problems  (syntax_ok, plan_ok) {cv}")
    tu, cu = unified_planning(args.limit, args.time_limit)
    n = 3 * (args.limit or 100)
    print(f"unified-planning+FD {tu:8.2f} s  for {n} problems  (parsed, plan valid) {cu}")
    per_v, per_u = tv / 300, tu / n
    print(f"per problem: vilain {per_v * 1e3:.1f} ms, unified-planning {per_u * 1e3:.1f} ms: {per_u / per_v:.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
