"""A usage file for `mypy --strict` (tests/test_typing.py): the API as users type it.

Never run by pytest (no test_ prefix); it only has to type-check, so it calls everything.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import vilain


def plan_and_validate(domain: Path, problem: Path) -> float:
    d: vilain.Domain = vilain.Domain(domain)
    p: vilain.Problem = vilain.Problem(problem.read_text())
    report: vilain.Report = vilain.check(d, p, val_compat=False)
    for diag in report.diagnostics:
        line: int = diag.line
        code: str = diag.code
        print(line, code, diag.symbol or "", diag.render())
    try:
        plan: vilain.Plan = vilain.plan(d, p, search="astar", heuristic="max", time_limit=5.0, max_states=10_000)
    except vilain.Unsolvable as e:
        print(e.explanation.summary, *e.explanation.reasons)
        return -1.0
    except (vilain.LimitReached, vilain.CheckError, vilain.ParseError) as e:
        print(type(e).__name__, str(e))
        return -1.0
    first: vilain.Action = plan[0]
    names: list[str] = [a.name for a in plan] + list(first.args)
    again = vilain.Plan(actions=(vilain.Action(first.name, list(first.args)), *plan.actions[1:]), cost=plan.cost)
    assert again == plan and hash(first) == hash(again[0])
    print(names, plan.cost, plan.to_ipc(), plan.stats.get("total_ms"))
    v: vilain.Validation = vilain.validate(d, p, plan)
    if v.failure is not None:
        step: int | None = v.failure.step
        print(step, v.failure.atoms, v.failure.diagnostic.render())
    return v.cost


def perceive(knowledge: Path) -> list[tuple[str, str | None, int | None]]:
    k = vilain.Knowledge(knowledge)
    queries: list[str] = k.phrases
    scene = vilain.Scene.from_detections(
        [{"phrase": queries[0], "bbox": [0.0, 0.0, 10.0, 10.0], "score": 0.9, "caption": ""}],
        image_size=(512, 512),
    )
    return k.objects(scene)


async def interpret(domain: Path, knowledge: Path, boxes: Path) -> vilain.Interpretation:
    llm = vilain.LLM("gpt-4o", base_url="http://127.0.0.1:8000/v1", max_attempts=2)
    interp = vilain.Interpreter(domain, knowledge, llm, cr_rounds=2, cot=True)
    scene = vilain.Scene.load(boxes)
    sync: vilain.Interpretation = interp.interpret(scene, "Put the carrot in the bowl")
    if sync.plan is not None:
        print([str(a) for a in sync.plan])
    out = await interp.interpret_async(boxes, "Put the carrot in the bowl")
    verdict: vilain.Verdict = out.verdict
    print(verdict, out.trace["attempts"])
    return out


def errors() -> None:
    try:
        vilain.Domain(Path("missing.pddl"))
    except vilain.FileError as e:
        print(e.path, e.errno)
    except vilain.Error as e:
        print(e.message)
    try:
        vilain.Knowledge("k.toml")
    except vilain.KnowledgeError as e:
        print(e.path)
    try:
        vilain.LLM()
    except vilain.LlmError as e:
        print(e.status, e.retryable)


if __name__ == "__main__":
    asyncio.run(interpret(Path("d.pddl"), Path("k.toml"), Path("b.json")))
