#!/usr/bin/env python3
"""A/B two vilain binaries on a task list: median wall of N interleaved runs per task, plans compared.

prepass-ab-script.py BIN_A,BIN_B TASKS [N]
"""

import json
import os
import statistics
import subprocess
import sys
import time

B = "/work/shared/benchmarks"


def argv(binary: str, folder: str, task: str) -> list:
    shared = f"{B}/{folder}/domain.pddl"
    domain = shared if os.path.exists(shared) else f"{B}/{folder}/{task}-domain.pddl"
    return [binary, "plan", domain, f"{B}/{folder}/{task}.pddl", "--json"]


def main() -> None:
    bins = sys.argv[1].split(",")
    with open(sys.argv[2]) as f:
        tasks = [line.split() for line in f if line.strip()]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 7
    res: dict = {b: [] for b in bins}
    diff = []
    for folder, task in tasks:
        walls: dict = {b: [] for b in bins}
        plans = {}
        for i in range(n):
            for b in bins if i % 2 == 0 else bins[::-1]:
                t0 = time.monotonic()
                out = subprocess.run(argv(b, folder, task), capture_output=True, text=True).stdout
                walls[b].append(time.monotonic() - t0)
                o = json.loads(out)["outcome"]
                plans[b] = (o.get("status"), [(s["action"], s["args"]) for s in o.get("steps", [])])
        for b in bins:
            res[b].append(statistics.median(walls[b]))
        same = all(plans[b] == plans[bins[0]] for b in bins)
        if not same:
            diff.append((folder, task))
        ms = " ".join(f"{statistics.median(walls[b]) * 1e3:.1f}" for b in bins)
        print(f"{folder} {task} {ms}" + ("" if same else " PLAN-DIFFERS"), flush=True)
    print("median of per-task medians (ms):", " ".join(f"{statistics.median(res[b]) * 1e3:.2f}" for b in bins))
    for b in bins[1:]:
        r = [x / y for x, y in zip(res[b], res[bins[0]])]
        print(
            f"{b} / {bins[0]}: median per-task ratio {statistics.median(r):.3f}, "
            f"geo-mean {statistics.geometric_mean(r):.3f}"
        )
    print("plans differ on:", diff)


if __name__ == "__main__":
    main()
