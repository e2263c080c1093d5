#!/usr/bin/env python3
"""Figures that BENCHMARKS.md quotes from compare.py's raw CSVs, with more digits than its summary.

    python3 bench/csv_stats.py CSV... [--pairs A:B,C:D]

Per planner: solved, median and slowest end-to-end wall on its solved tasks, plans checked and
rejected. Per pair A:B, on the tasks both solve: median per-task ratio A / B of wall time, of
search time and of expansions per second of search time (tasks whose search time is under 1 ms
left out of that one), the share of those tasks where A expands faster, and the total plan
lengths.
"""

from __future__ import annotations

import argparse
import csv
import statistics


def num(x: str) -> float | None:
    try:
        return float(x)
    except ValueError:
        return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--pairs", default="", help="comma-separated A:B planner pairs")
    args = ap.parse_args()
    rows: list[dict[str, str]] = []
    for path in args.csv:
        with open(path, newline="") as f:
            rows += list(csv.DictReader(f))
    by = {(r["planner"], r["suite"], r["domain"], r["task"]): r for r in rows}
    planners = sorted({r["planner"] for r in rows})
    for p in planners:
        mine = [r for r in rows if r["planner"] == p]
        solved = [r for r in mine if r["solved"] == "1"]
        walls = [float(r["wall_s"]) for r in solved]
        slow = max(solved, key=lambda r: float(r["wall_s"])) if solved else None
        checked = [r for r in solved if r["valid"] != ""]
        rejected = [r for r in checked if r["valid"] != "1"]
        line = f"{p}: solved {len(solved)}/{len(mine)}"
        if slow:
            line += (
                f", median wall {statistics.median(walls) * 1e3:.1f} ms,"
                f" slowest {float(slow['wall_s']) * 1e3:.0f} ms ({slow['domain']}/{slow['task']}),"
                f" plans checked {len(checked)}, rejected {len(rejected)}"
            )
        print(line)
    for pair in filter(None, args.pairs.split(",")):
        a, b = pair.split(":")
        keys = sorted(
            (k[1], k[2], k[3])
            for k, r in by.items()
            if k[0] == a and r["solved"] == "1" and by.get((b, *k[1:]), {}).get("solved") == "1"
        )
        wall, search, rate, faster = [], [], [], 0
        len_a = len_b = 0
        for k in keys:
            ra, rb = by[(a, *k)], by[(b, *k)]
            wall.append(float(ra["wall_s"]) / max(float(rb["wall_s"]), 1e-6))
            sa, sb = num(ra["search_s"]), num(rb["search_s"])
            if sa is not None and sb is not None and sb > 0:
                search.append(sa / sb)
            ea, eb = num(ra["expansions"]), num(rb["expansions"])
            if None not in (sa, sb, ea, eb) and sa >= 1e-3 and sb >= 1e-3:
                ratio = (ea / sa) / (eb / sb)
                rate.append(ratio)
                faster += ratio > 1
            len_a += int(ra["plan_length"])
            len_b += int(rb["plan_length"])
        med = lambda v: f"{statistics.median(v):.3g}" if v else "n/a"  # noqa: E731
        print(
            f"{a} / {b}: both solve {len(keys)}; median per-task ratio: wall {med(wall)}, search {med(search)}, "
            f"expansions per search second {med(rate)} on {len(rate)} tasks ({a} faster on {faster}); "
            f"total plan length {len_a} / {len_b}"
        )


if __name__ == "__main__":
    main()
