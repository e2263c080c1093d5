#!/usr/bin/env python3
"""Side-by-side benchmark: vilain against Fast Downward, LAPKT and pyperplan.

Runs every (planner, task) pair one process at a time (so wall times are comparable on a
small machine), each in a scratch directory holding copies of the domain and problem: Fast
Downward writes `output.sas` into its working directory and pyperplan writes `<problem>.soln`
beside the problem, and neither may touch the shared data. Raw results go to a CSV (one row per
run, flushed as it goes, so an interrupted run keeps what it measured); a markdown summary is
printed at the end. `--report CSV...` prints the summary of earlier runs without running anything.

See bench/README.md for setup and the exact planner configurations.
"""

import argparse
import csv
import json
import os
import re
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / "bench" / ".venv"
CORPUS = ROOT.parent / "shared" / "benchmarks"
PRODG = ROOT / "data" / "prodg"
VILAIN = ROOT / "target" / "release" / "vilain"

FIELDS = [
    "suite",
    "planner",
    "domain",
    "task",
    "solved",
    "status",
    "wall_s",
    "search_s",
    "plan_length",
    "plan_cost",
    "expansions",
    "valid",
    "time_limit_s",
    # CPU time of the search: Fast Downward's "Search time" is process CPU time (utils/timer.cc,
    # CLOCK_PROCESS_CPUTIME_ID), so for fd-* it is search_s again; vilain's search_cpu_ms (the
    # search thread's CPU clock), where its JSON has it. search_s stays each planner's own
    # figure (vilain's is wall-clock), as in the CSVs written before this column.
    "search_cpu_s",
]


def fd_script():
    """fast-downward.py ships inside the up_fast_downward package directory."""
    py = VENV / "bin" / "python"
    if not py.exists():
        return None
    # find_spec locates the package without importing it (importing needs unified_planning).
    out = subprocess.run(
        [
            str(py),
            "-c",
            "import importlib.util as u; print(u.find_spec('up_fast_downward').submodule_search_locations[0])",
        ],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        return None
    p = Path(out.stdout.strip()) / "downward" / "fast-downward.py"
    return p if p.exists() else None


# name -> function(domain, problem) -> argv; run in the scratch directory.
def planners(vilain):
    fd = fd_script()
    py = str(VENV / "bin" / "python")
    pyperplan = str(VENV / "bin" / "pyperplan")
    lapkt = str(VENV / "bin" / "lapkt_cmd.py")

    def lapkt_bfws(search):
        # LAPKT grounds with tarski, whose gringo is clingo's Python module; the plan goes to plan.ipc.
        return lambda d, p: [
            py,
            lapkt,
            "BFWS",
            "--search_type",
            search,
            "--plan_file",
            "plan.ipc",
            "-d",
            d,
            "-p",
            p,
        ]

    return {
        "vilain": lambda d, p: [str(vilain), "plan", d, p, "--json"],
        # LAMA's first iteration alone (lazy greedy, FF and landmark count alternating).
        "vilain-lama": lambda d, p: [str(vilain), "plan", d, p, "--json", "--search", "lama"],
        # Lazy FF within a work budget, then lama (a candidate default, issue 22 item 4).
        "vilain-portfolio": lambda d, p: [str(vilain), "plan", d, p, "--json", "--search", "portfolio"],
        # The configuration of FD's eager_greedy([ff()]): no preferred operators, no pre-pass,
        # no plan shortening; for expansions per second on the same search.
        "vilain-eager-ff": lambda d, p: [
            str(vilain),
            "plan",
            d,
            p,
            "--json",
            "--search",
            "gbfs",
            "--heuristic",
            "ff",
            "--no-preferred",
            "--no-prepass",
            "--no-improve",
        ],
        "fd-lama-first": lambda d, p: [py, str(fd), "--plan-file", "plan.txt", "--alias", "lama-first", d, p],
        "fd-eager-ff": lambda d, p: [
            py,
            str(fd),
            "--plan-file",
            "plan.txt",
            d,
            p,
            "--search",
            "eager_greedy([ff()])",
        ],
        # The reference for `vilain plan --search bfws`: LAPKT's Dual-BFWS (1-BFWS, then
        # BFWS(novelty, landmarks, h_FF)), and its BFWS(f5) alone.
        "vilain-bfws": lambda d, p: [str(vilain), "plan", d, p, "--json", "--search", "bfws"],
        "lapkt-dual-bfws": lapkt_bfws("DUAL-BFWS"),
        "lapkt-bfws-f5": lapkt_bfws("BFWS-f5"),
        # pyperplan's own default is `-s bfs` (blind breadth-first); GBFS with h_FF is the
        # configuration comparable with the others.
        "pyperplan-gbf-hff": lambda d, p: [pyperplan, "-s", "gbf", "-H", "hff", d, p],
    }


def corpus_tasks(root):
    """(suite, domain, task, domain file, problem file); psr-small has one domain per task."""
    out = []
    if not root.is_dir():
        return out
    for d in sorted(x for x in root.iterdir() if x.is_dir()):
        for p in sorted(d.glob("p*.pddl")):
            if "domain" in p.name:
                continue
            own = d / f"{p.stem}-domain.pddl"
            out.append(("corpus", d.name, p.stem, own if own.exists() else d / "domain.pddl", p))
    return out


def prodg_tasks(root):
    out = []
    for dom in ["blocksworld", "cooking", "hanoi"]:
        for k in range(1, 11):
            out.append(
                (
                    "prodg",
                    dom,
                    f"problem{k}",
                    root / dom / "domain.pddl",
                    root / dom / "problems" / f"problem{k}.pddl",
                )
            )
    return out


def limit_memory(mb):
    """Caps the address space of this process, and so of every planner it starts (children
    inherit the limit). Set once here rather than in a `preexec_fn`: a `preexec_fn` makes
    Python fork instead of vfork, which added 1.9 ms to every measured run (measured on the
    cooking problems: 4.5 ms against 2.6 ms end to end), more than vilain's own time."""
    _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    want = mb << 20
    if hard != resource.RLIM_INFINITY:
        want = min(want, hard)
    resource.setrlimit(resource.RLIMIT_AS, (want, hard))


def run_one(argv, cwd, time_limit):
    """(returncode or None on timeout, wall seconds, combined output).

    The wait blocks in waitpid: `Popen.wait(timeout=...)` polls with sleeps that grow to 50 ms,
    which would add up to 50 ms to every measured time. A timer kills the run at the limit.
    """
    log = cwd / "log.txt"
    with open(log, "wb") as f:
        t0 = time.monotonic()
        proc = subprocess.Popen(argv, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        killed = threading.Event()

        def kill():
            # The planner's own children (FD's translator and search) share its session.
            killed.set()
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        timer = threading.Timer(time_limit, kill)
        timer.start()
        rc = proc.wait()
        wall = time.monotonic() - t0
        timer.cancel()
        if killed.is_set():
            rc = None
    return rc, wall, log.read_text(errors="replace")


def plan_lines(text):
    return [ln.strip() for ln in text.splitlines() if ln.strip().startswith("(")]


FD_STATUS = {
    0: "solved",
    10: "translate-unsolvable",
    11: "unsolvable",
    12: "unsolvable-incomplete",
    22: "out-of-memory",
    23: "timeout",
    24: "timeout-and-memory",
}


def last(pattern, text, conv):
    """`conv` of the last match of `pattern`'s group in `text`, or "" (the CSV's empty cell)."""
    m = re.findall(pattern, text)
    return conv(m[-1]) if m else ""


def parse_result(planner, rc, out, cwd):
    """Fills solved/status/plan/expansions/search time from what the planner left behind."""
    r = {
        "solved": 0,
        "status": "timeout" if rc is None else f"rc={rc}",
        "plan": None,
        "expansions": "",
        "search_s": "",
        "search_cpu_s": "",
        "plan_cost": "",
    }
    if planner.startswith("fd-"):
        if rc is not None:
            r["status"] = FD_STATUS.get(rc, f"rc={rc}")
        r["expansions"] = last(r"Expanded (\d+) state", out, int)
        r["search_s"] = last(r"Search time: ([\d.]+)s", out, float)
        r["search_cpu_s"] = r["search_s"]
        r["plan_cost"] = last(r"Plan cost: ([\d.]+)", out, float)
        if rc == 0 and (cwd / "plan.txt").exists():
            r["plan"] = plan_lines((cwd / "plan.txt").read_text())
    elif planner.startswith("lapkt-"):
        # One block per search stage, each with its own counts: the run's figures are their sums.
        exp = [int(x) for x in re.findall(r"Nodes expanded during search: (\d+)", out)]
        secs = [float(x) for x in re.findall(r"search completed in ([\d.]+) secs", out)]
        r["expansions"] = sum(exp) if exp else ""
        r["search_s"] = sum(secs) if secs else ""
        cost = re.findall(r"Plan found with cost: ([\d.]+)", out)
        if rc == 0 and cost and (cwd / "plan.ipc").exists():
            r["plan"] = plan_lines((cwd / "plan.ipc").read_text())
            r["plan_cost"] = float(cost[-1])
            r["status"] = "solved"
        elif rc == 0:
            r["status"] = "unsolved"
    elif planner.startswith("pyperplan"):
        r["expansions"] = last(r"(\d+) Nodes expanded", out, int)
        r["search_s"] = last(r"Search time: ([\d.]+)", out, float)
        soln = cwd / "p.pddl.soln"
        if rc == 0 and soln.exists():
            r["plan"] = plan_lines(soln.read_text())
            r["status"] = "solved"
        elif rc == 0:
            r["status"] = "unsolved"
        elif rc is not None:
            # pyperplan parses STRIPS+typing only; its last line says what it choked on.
            m = re.findall(r"^([\w.]*Error): (.*)$", out, re.M)
            r["status"] = f"error: {m[-1][1][:60]}" if m else f"rc={rc}"
    elif planner.startswith("vilain"):
        # `vilain plan --json`: {"outcome": {"status", "steps", "cost", ...}, "stats": {...}},
        # or {"status": "input-errors", "diagnostics": [...]}.
        try:
            js = json.loads(out[out.find("{") :]) if "{" in out else None
        except ValueError:
            js = None
        if isinstance(js, dict):
            outcome, stats = js.get("outcome", js), js.get("stats", {})
            r["status"] = outcome.get("status", r["status"])
            if r["status"] == "solved":
                r["plan"] = ["(" + " ".join([s["action"], *s["args"]]) + ")" for s in outcome["steps"]]
                r["plan_cost"] = float(outcome["cost"])
            if "expanded" in stats:
                r["expansions"] = int(stats["expanded"])
            if "search_ms" in stats:
                r["search_s"] = stats["search_ms"] / 1000
            if "search_cpu_ms" in stats:
                r["search_cpu_s"] = stats["search_cpu_ms"] / 1000
    if r["plan"] is not None:
        r["solved"] = 1
    return r


def vilain_validates(vilain):
    if not vilain.exists():
        return False
    p = subprocess.run([str(vilain), "validate", "--help"], capture_output=True)
    return p.returncode == 0


def validate(vilain, d, p, plan, cwd):
    (cwd / "check.plan").write_text("\n".join(plan) + "\n")
    v = subprocess.run([str(vilain), "validate", d, p, "check.plan"], cwd=cwd, capture_output=True, timeout=120)
    return 1 if v.returncode == 0 else 0


def run(args):
    vilain = Path(args.vilain).resolve()  # the tasks run in scratch directories
    table = planners(vilain)
    for spec in args.vilain_as or []:
        # Another vilain binary's default (`plan --json`) under its own name, for an A/B run
        # interleaved per task with the others under the same load.
        name, _, binary = spec.partition("=")
        if not name.startswith("vilain-") or not binary or name in table:
            sys.exit(f"--vilain-as wants a new NAME=BIN with NAME starting with vilain-, got {spec}")
        other = Path(binary).resolve()
        if not other.exists():
            sys.exit(f"--vilain-as: {other} does not exist")
        table[name] = lambda d, p, b=other: [str(b), "plan", d, p, "--json"]
    wanted = args.planners.split(",") if args.planners else list(table)
    for name in wanted:
        if name not in table:
            sys.exit(f"unknown planner {name}; known: {', '.join(table)}")
    if any(n.startswith("fd-") for n in wanted) and fd_script() is None:
        sys.exit("Fast Downward not found: create bench/.venv first (see bench/README.md)")
    if not vilain.exists():
        for name in [n for n in wanted if n.startswith("vilain")]:
            print(f"note: {vilain} does not exist; skipping {name}", file=sys.stderr)
            wanted.remove(name)
    check = (not args.no_validate) and vilain_validates(vilain)
    tasks = []
    if "corpus" in args.suites:
        tasks += corpus_tasks(Path(args.corpus))
    if "prodg" in args.suites:
        tasks += prodg_tasks(PRODG)
    if args.domains:
        keep = set(args.domains.split(","))
        tasks = [t for t in tasks if t[1] in keep]
    if args.tasks:
        keep = set(args.tasks.split(","))
        tasks = [t for t in tasks if f"{t[1]}/{t[2]}" in keep]
    limit_memory(args.memory_mb)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rows = []
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for i, (suite, dom, task, dfile, pfile) in enumerate(tasks):
            # --alternate: the planners' order turns by one on each task (an A/B's second run
            # is not always the one after the first).
            turn = i % len(wanted) if args.alternate else 0
            for name in wanted[turn:] + wanted[:turn]:
                with tempfile.TemporaryDirectory(prefix="vilain-bench-") as tmp:
                    cwd = Path(tmp)
                    shutil.copy(dfile, cwd / "d.pddl")
                    shutil.copy(pfile, cwd / "p.pddl")
                    rc, wall, text = run_one(table[name]("d.pddl", "p.pddl"), cwd, args.time_limit)
                    r = parse_result(name, rc, text, cwd)
                    valid = ""
                    if check and r["plan"] is not None:
                        valid = validate(vilain, "d.pddl", "p.pddl", r["plan"], cwd)
                    if args.save_plans and r["plan"] is not None:
                        dest = Path(args.save_plans) / name / suite / dom / f"{task}.plan"
                        dest.parent.mkdir(parents=True, exist_ok=True)
                        cost = f"; cost = {r['plan_cost']:g}\n" if r["plan_cost"] != "" else ""
                        dest.write_text("\n".join(r["plan"]) + "\n" + cost)
                row = {
                    "suite": suite,
                    "planner": name,
                    "domain": dom,
                    "task": task,
                    "solved": r["solved"],
                    "status": r["status"],
                    "wall_s": f"{wall:.3f}",
                    "search_s": r["search_s"],
                    "plan_length": len(r["plan"]) if r["plan"] is not None else "",
                    "plan_cost": r["plan_cost"],
                    "expansions": r["expansions"],
                    "valid": valid,
                    "time_limit_s": args.time_limit,
                    "search_cpu_s": r["search_cpu_s"],
                }
                w.writerow(row)
                f.flush()
                rows.append(row)
                print(
                    f"{suite}/{dom}/{task} {name}: {r['status']} {wall:.2f}s "
                    f"len={row['plan_length']} exp={r['expansions']}",
                    file=sys.stderr,
                )
    print(summary(rows))


# ---------------------------------------------------------------- summary


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def summary(rows):
    planner_names = sorted({r["planner"] for r in rows}, key=lambda n: (n != "vilain", n))
    by = {}
    for r in rows:
        by[(r["planner"], r["suite"], r["domain"], r["task"])] = r
    tasks = sorted({(r["suite"], r["domain"], r["task"]) for r in rows}, key=natural)
    domains = sorted({(s, d) for s, d, _ in tasks})
    limits = sorted({r["time_limit_s"] for r in rows})
    lines = [f"Time limit per task: {', '.join(map(str, limits))} s", ""]
    base = [b for b in ("fd-lama-first", "fd-eager-ff") if b in planner_names]

    def solved(p, t):
        r = by.get((p, *t))
        return r is not None and str(r["solved"]) == "1"

    # Coverage.
    lines.append("| suite | domain | n | " + " | ".join(planner_names) + " |")
    lines.append("|---|---|---|" + "---|" * len(planner_names))
    total = {p: 0 for p in planner_names}
    for s, d in domains:
        ts = [t for t in tasks if t[:2] == (s, d)]
        cells = []
        for p in planner_names:
            c = sum(solved(p, t) for t in ts)
            total[p] += c
            cells.append(str(c))
        lines.append(f"| {s} | {d} | {len(ts)} | " + " | ".join(cells) + " |")
    lines.append(f"| all | | {len(tasks)} | " + " | ".join(str(total[p]) for p in planner_names) + " |")
    lines.append("")

    # Speed, expansions per second and plan length against each FD configuration.
    lines.append(
        "| planner | vs | both solve | median wall ratio | median search-time ratio | "
        "median plan length ratio | total plan length (planner / vs) | median expansions/s (planner) |"
    )
    lines.append("|---|---|---|---|---|---|---|---|")
    for p in planner_names:
        for b in base:
            if p == b:
                continue
            both = [t for t in tasks if solved(p, t) and solved(b, t)]
            if not both:
                continue
            wr = [fnum(by[(p, *t)]["wall_s"]) / max(fnum(by[(b, *t)]["wall_s"]), 1e-3) for t in both]
            lr = [fnum(by[(p, *t)]["plan_length"]) / max(fnum(by[(b, *t)]["plan_length"]), 1) for t in both]
            sr = [
                fnum(by[(p, *t)]["search_s"]) / max(fnum(by[(b, *t)]["search_s"]), 1e-4)
                for t in both
                if fnum(by[(p, *t)]["search_s"]) is not None and fnum(by[(b, *t)]["search_s"]) is not None
            ]
            srm = f"{statistics.median(sr):.2f}" if sr else "n/a"
            lp = sum(fnum(by[(p, *t)]["plan_length"]) for t in both)
            lb = sum(fnum(by[(b, *t)]["plan_length"]) for t in both)
            lines.append(
                f"| {p} | {b} | {len(both)} | {statistics.median(wr):.2f} | {srm} | "
                f"{statistics.median(lr):.2f} | {lp:.0f} / {lb:.0f} | {eps(by, p, both)} |"
            )
    lines.append("")
    for p in planner_names:
        ts = [t for t in tasks if solved(p, t)]
        if ts:
            walls = [fnum(by[(p, *t)]["wall_s"]) for t in ts]
            lines.append(
                f"- {p}: solved {len(ts)}, median wall {statistics.median(walls):.3f} s, "
                f"total wall on solved {sum(walls):.1f} s, median expansions/s {eps(by, p, ts)}"
            )
    invalid = [r for r in rows if str(r["valid"]) == "0"]
    checked = [r for r in rows if str(r["valid"]) in ("0", "1")]
    if checked:
        lines.append(
            f"- plans checked with `vilain validate`: {len(checked)}, rejected: {len(invalid)}"
            + "".join(f"\n  - {r['planner']} {r['domain']}/{r['task']}" for r in invalid)
        )
    lines.append("")

    # ProDG, per problem.
    prodg = [t for t in tasks if t[0] == "prodg"]
    if prodg:
        lines.append("| ProDG problem | " + " | ".join(f"{p} length | {p} wall s" for p in planner_names) + " |")
        lines.append("|---|" + "---|---|" * len(planner_names))
        for t in prodg:
            cells = []
            for p in planner_names:
                r = by.get((p, *t))
                if r is None:
                    cells += ["", ""]
                else:
                    cells += [str(r["plan_length"]) if solved(p, t) else r["status"].split(":")[0], r["wall_s"]]
            lines.append(f"| {t[1]}/{t[2]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def pair_stats(rows, pairs):
    """The figures BENCHMARKS.md quotes, with more digits than `summary`. Per planner: solved,
    median and slowest end-to-end wall on its solved tasks, plans checked and rejected. Per pair
    A:B, on the tasks both solve: median per-task ratio A / B of wall time, of search time and of
    expansions per second of search time (tasks under 1 ms of search left out of that one), how
    many of those tasks A expands faster on, and the total plan lengths."""
    by = {(r["planner"], r["suite"], r["domain"], r["task"]): r for r in rows}
    lines = []
    for p in sorted({r["planner"] for r in rows}):
        mine = [r for r in rows if r["planner"] == p]
        solved = [r for r in mine if r["solved"] == "1"]
        line = f"{p}: solved {len(solved)}/{len(mine)}"
        if solved:
            walls = [float(r["wall_s"]) for r in solved]
            slow = max(solved, key=lambda r: float(r["wall_s"]))
            checked = [r for r in solved if r["valid"] != ""]
            rejected = [r for r in checked if r["valid"] != "1"]
            line += (
                f", median wall {statistics.median(walls) * 1e3:.1f} ms,"
                f" slowest {float(slow['wall_s']) * 1e3:.0f} ms ({slow['domain']}/{slow['task']}),"
                f" plans checked {len(checked)}, rejected {len(rejected)}"
            )
        lines.append(line)
    for a, b in pairs:
        keys = sorted(
            k[1:]
            for k, r in by.items()
            if k[0] == a and r["solved"] == "1" and by.get((b, *k[1:]), {}).get("solved") == "1"
        )
        wall, search, rate, faster = [], [], [], 0
        cpu_rate, cpu_faster = [], 0
        len_a = len_b = 0
        for k in keys:
            ra, rb = by[(a, *k)], by[(b, *k)]
            wall.append(float(ra["wall_s"]) / max(float(rb["wall_s"]), 1e-6))
            sa, sb = fnum(ra["search_s"]), fnum(rb["search_s"])
            if sa is not None and sb is not None and sb > 0:
                search.append(sa / sb)
            ea, eb = fnum(ra["expansions"]), fnum(rb["expansions"])
            if None not in (sa, sb, ea, eb) and sa >= 1e-3 and sb >= 1e-3:
                ratio = (ea / sa) / (eb / sb)
                rate.append(ratio)
                faster += ratio > 1
            ca, cb = fnum(ra.get("search_cpu_s", "")), fnum(rb.get("search_cpu_s", ""))
            if None not in (ca, cb, ea, eb) and ca >= 1e-3 and cb >= 1e-3:
                ratio = (ea / ca) / (eb / cb)
                cpu_rate.append(ratio)
                cpu_faster += ratio > 1
            len_a += int(ra["plan_length"])
            len_b += int(rb["plan_length"])

        def med(v):
            return f"{statistics.median(v):.3g}" if v else "n/a"

        lines.append(
            f"{a} / {b}: both solve {len(keys)}; median per-task ratio: wall {med(wall)}, search {med(search)}, "
            f"expansions per search second {med(rate)} on {len(rate)} tasks ({a} faster on {faster}); "
            f"total plan length {len_a} / {len_b}"
            + (
                f"; expansions per search CPU second {med(cpu_rate)} on {len(cpu_rate)} tasks"
                f" ({a} faster on {cpu_faster})"
                if cpu_rate
                else ""
            )
        )
    return "\n".join(lines)


def natural(t):
    """problem2 before problem10."""
    return tuple((0, int(x), "") if x.isdigit() else (1, 0, x) for x in re.split(r"(\d+)", "/".join(t)))


def eps(by, p, ts):
    """Median expansions per second of search time (end-to-end wall where no search time is printed)."""
    vals = []
    for t in ts:
        r = by[(p, *t)]
        e = fnum(r["expansions"])
        s = fnum(r["search_s"]) or fnum(r["wall_s"])
        if e is not None and s:
            vals.append(e / max(s, 1e-4))
    return f"{statistics.median(vals):,.0f}" if vals else "n/a"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--time-limit", type=float, default=60, help="wall seconds per task (default 60)")
    ap.add_argument("--memory-mb", type=int, default=4096, help="address-space limit per run (default 4096)")
    ap.add_argument("--domains", help="comma-separated domain names to keep")
    ap.add_argument(
        "--planners", help="comma-separated: vilain,fd-lama-first,fd-eager-ff,lapkt-dual-bfws,pyperplan-gbf-hff"
    )
    ap.add_argument("--tasks", help="comma-separated domain/task names to keep (corpus: blocks/p01)")
    ap.add_argument("--suites", default="corpus,prodg", help="corpus and/or prodg (default both)")
    ap.add_argument("--corpus", default=str(CORPUS), help="benchmark corpus root")
    ap.add_argument("--vilain", default=str(VILAIN), help="vilain binary")
    ap.add_argument(
        "--vilain-as",
        action="append",
        metavar="NAME=BIN",
        help="add planner NAME (vilain-...): BIN's default, `BIN plan D P --json` (repeatable; for an A/B)",
    )
    ap.add_argument("--alternate", action="store_true", help="turn the planners' order by one on each task")
    ap.add_argument("--no-validate", action="store_true", help="do not check plans with `vilain validate`")
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "raw.csv"), help="raw CSV to write")
    ap.add_argument(
        "--save-plans", metavar="DIR", help="write every plan found to DIR/planner/suite/domain/task.plan"
    )
    ap.add_argument("--report", nargs="+", metavar="CSV", help="only summarise existing CSVs")
    ap.add_argument(
        "--pairs",
        metavar="A:B,...",
        help="with --report: instead of the summary, per-planner figures and per-pair ratios (pair_stats)",
    )
    args = ap.parse_args()
    if args.report:
        rows = []
        for path in args.report:
            with open(path, newline="") as f:
                rows += list(csv.DictReader(f))
        if args.pairs:
            print(pair_stats(rows, [tuple(p.split(":")) for p in args.pairs.split(",") if p]))
        else:
            print(summary(rows))
    elif args.pairs:
        ap.error("--pairs goes with --report")
    else:
        run(args)


if __name__ == "__main__":
    main()
