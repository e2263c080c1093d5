#!/usr/bin/env python3
"""A/B two vilain binaries on a task list: median wall of N interleaved runs per task, plans compared."""
import subprocess, sys, time, statistics, json, os
B = "/work/shared/benchmarks"
bins = sys.argv[1].split(",")
tasks = [l.split() for l in open(sys.argv[2]) if l.strip()]
n = int(sys.argv[3]) if len(sys.argv) > 3 else 7
res = {b: [] for b in bins}
diff = []
for d, t in tasks:
    argv = lambda b: [b, "plan", (f"{B}/{d}/domain.pddl" if os.path.exists(f"{B}/{d}/domain.pddl") else f"{B}/{d}/{t}-domain.pddl"), f"{B}/{d}/{t}.pddl", "--json"]
    walls = {b: [] for b in bins}; plans = {}
    for i in range(n):
        for b in (bins if i % 2 == 0 else bins[::-1]):
            t0 = time.monotonic(); out = subprocess.run(argv(b), capture_output=True, text=True).stdout; w = time.monotonic() - t0
            walls[b].append(w)
            j = json.loads(out); o = j["outcome"]
            plans[b] = (o.get("status"), [(s["action"], s["args"]) for s in o.get("steps", [])])
    for b in bins: res[b].append(statistics.median(walls[b]))
    same = all(plans[b] == plans[bins[0]] for b in bins)
    if not same: diff.append((d, t))
    print(f"{d} {t} " + " ".join(f"{statistics.median(walls[b])*1e3:.1f}" for b in bins) + ("" if same else " PLAN-DIFFERS"), flush=True)
print("median of per-task medians (ms):", " ".join(f"{statistics.median(res[b])*1e3:.2f}" for b in bins))
for b in bins[1:]:
    r = [x / y for x, y in zip(res[b], res[bins[0]])]
    print(f"{b} / {bins[0]}: median per-task ratio {statistics.median(r):.3f}, geo-mean {statistics.geometric_mean(r):.3f}")
print("plans differ on:", diff)
