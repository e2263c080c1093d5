"""The GIL is released while Rust works: a thread in `vilain.plan` does not stop the others."""

from __future__ import annotations

import threading
import time

import vilain
from conftest import PRODG, hanoi

DOMAIN = PRODG / "hanoi" / "domain.pddl"


def test_a_planning_thread_does_not_block_another_python_thread() -> None:
    problem = hanoi(10)
    ticks: list[float] = []
    stop = threading.Event()

    def ticker() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    spans: list[tuple[float, float]] = []

    def planner() -> None:
        for _ in range(3):
            t0 = time.perf_counter()
            plan = vilain.plan(DOMAIN, problem, search="astar", heuristic="blind", prepass=False)
            spans.append((t0, time.perf_counter()))
            assert len(plan) == 2**10 - 1

    t = threading.Thread(target=ticker)
    t.start()
    time.sleep(0.01)
    p = threading.Thread(target=planner)
    p.start()
    p.join()
    stop.set()
    t.join()

    def ran_beside(t0: float, t1: float) -> bool:
        # With the GIL held for the call, the ticker could take no timestamp inside it but
        # at its very edges: one gap would span nearly the whole call.
        inside = [t0, *(x for x in ticks if t0 < x < t1), t1]
        return len(inside) >= 5 and max(b - a for a, b in zip(inside, inside[1:])) < 0.5 * (t1 - t0)

    # Best of three calls, so that one unlucky scheduling slice on a loaded machine is no failure.
    assert any(ran_beside(*s) for s in spans), [(round(1e3 * (b - a), 1)) for a, b in spans]


def test_two_threads_plan_different_problems_correctly() -> None:
    results: dict[int, int] = {}

    def work(n: int) -> None:
        results[n] = len(vilain.plan(DOMAIN, hanoi(n), search="astar", heuristic="blind"))

    threads = [threading.Thread(target=work, args=(n,)) for n in (6, 7)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert results == {6: 63, 7: 127}
