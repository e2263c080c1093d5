"""The interpreter against a scripted Chat Completions server on 127.0.0.1: sync and async,
a corrective re-prompting round, secrets kept out of what comes back."""

from __future__ import annotations

import asyncio
import json
import os
import pickle
import subprocess
from pathlib import Path
from typing import Any

import pytest
import vilain
from conftest import PRODG, ROOT, python_child, section
from mock_llm import MockLlm, Recorded

COOKING = PRODG / "cooking"
INSTRUCTION = "Slice the cucumber and place the sliced cucumbers in a bowl."
TRUTH = (COOKING / "problems" / "problem1.pddl").read_text()
INIT, GOAL = section(TRUTH, "init"), section(TRUTH, "goal")
# An answer with a typo the checker catches: `is-slised` is no predicate of the domain.
BAD_GOAL = "(:goal (and (at cucumber bowl) (is-slised cucumber)))"
KEY = "sk-test-SECRET-42"


def interpreter(mock: MockLlm, **kw: Any) -> vilain.Interpreter:
    llm = vilain.LLM("mock-model", base_url=mock.base_url, api_key=KEY, max_attempts=1)
    return vilain.Interpreter(
        COOKING / "domain.pddl", ROOT / "knowledge" / "cooking.toml", llm, exclude_examples=["problem1"], **kw
    )


def scene() -> vilain.Scene:
    return vilain.Scene.load(COOKING / "annotated_bboxes" / "problem1.json")


def check_solved(out: vilain.Interpretation) -> None:
    assert out.verdict == "solved" and out.solved and out.feedback == ""
    assert out.plan is not None and any(a.name == "slice" for a in out.plan)
    assert vilain.validate(COOKING / "domain.pddl", out.problem, out.plan).valid


def test_first_attempt_solves(mock_llm: MockLlm) -> None:
    mock_llm.script = [INIT, GOAL]
    out = interpreter(mock_llm).interpret(scene(), INSTRUCTION)
    check_solved(out)
    assert [s["stage"] for s in out.trace["steps"]] == ["initial-state", "goal"]
    assert out.trace["model"] == "mock-model"
    assert len(mock_llm.requests) == 2
    assert mock_llm.requests[0].path == "/v1/chat/completions"
    assert mock_llm.requests[0].headers["authorization"] == f"Bearer {KEY}"
    assert KEY not in json.dumps(out.trace) and KEY not in repr(out)


def test_a_corrective_round_repairs_the_goal(mock_llm: MockLlm) -> None:
    # init, goal (bad), then the CR round: the chain-of-thought question, the rewrite.
    mock_llm.script = [INIT, BAD_GOAL, "The goal uses `is-slised`, which is not a predicate.", TRUTH]
    out = interpreter(mock_llm, cr_rounds=1).interpret(scene(), INSTRUCTION)
    check_solved(out)
    attempts = out.trace["attempts"]
    assert [a["verdict"] for a in attempts] == ["input-errors", "solved"]
    assert "is-slised" in attempts[0]["feedback"] and "undefined-predicate" in attempts[0]["feedback"]
    assert [s["stage"] for s in out.trace["steps"]] == ["initial-state", "goal", "analysis", "rewrite"]
    # The checker's diagnostic really went back to the model.
    assert "is-slised" in json.dumps(mock_llm.requests[2].body["messages"])


def test_no_rounds_left_is_a_verdict_not_an_exception(mock_llm: MockLlm) -> None:
    mock_llm.script = [INIT, BAD_GOAL]
    out = interpreter(mock_llm, cr_rounds=0).interpret(scene(), INSTRUCTION)
    assert out.verdict == "input-errors" and out.plan is None
    assert "is-slised" in out.feedback


def test_async_is_an_asyncio_future_and_solves(mock_llm: MockLlm) -> None:
    mock_llm.script = [INIT, BAD_GOAL, "The predicate name is misspelt.", TRUTH]
    mock_llm.delay_s = 0.05
    interp = interpreter(mock_llm, cr_rounds=1)

    async def main() -> tuple[vilain.Interpretation, int, bool]:
        ticks = 0
        done = asyncio.Event()

        async def ticker() -> None:
            nonlocal ticks
            while not done.is_set():
                ticks += 1
                await asyncio.sleep(0.005)

        t = asyncio.ensure_future(ticker())
        native = interp._native.interpret_async(scene(), INSTRUCTION)
        # A Rust future handed to asyncio, not a coroutine running a thread.
        is_future = isinstance(native, asyncio.Future)
        d = await native
        done.set()
        await t
        return vilain.Interpretation._from_native(d), ticks, is_future

    out, ticks, is_future = asyncio.run(main())
    check_solved(out)
    assert is_future
    assert ticks >= 5, "the event loop kept running while the interpreter waited on the server"
    assert len(out.trace["attempts"]) == 2


def test_async_wrapper_and_concurrent_interpretations(mock_llm: MockLlm) -> None:
    def reply(req: Recorded) -> str:
        last = req.last_user_message()
        return INIT if "Write the initial state" in last else GOAL

    mock_llm.handler = reply
    interp = interpreter(mock_llm)

    async def main() -> list[vilain.Interpretation]:
        return list(await asyncio.gather(*(interp.interpret_async(scene(), INSTRUCTION) for _ in range(3))))

    outs = asyncio.run(main())
    for out in outs:
        check_solved(out)
    assert len({o.problem for o in outs}) == 1, "deterministic"
    assert len(mock_llm.requests) == 6


def test_async_llm_error_raises_in_the_awaiting_task() -> None:
    llm = vilain.LLM("m", base_url="http://127.0.0.1:9/v1", max_attempts=1)
    interp = vilain.Interpreter(COOKING / "domain.pddl", ROOT / "knowledge" / "cooking.toml", llm)
    with pytest.raises(vilain.LlmError):
        asyncio.run(interp.interpret_async(scene(), INSTRUCTION))


def test_an_awaitable_left_by_a_closed_loop_ends_quietly() -> None:
    # A future nobody awaited, whose loop is closed when the task finishes: nobody can receive its
    # result, so it is dropped without a traceback (pyo3-async-runtimes printed "Event loop is
    # closed"), and the program ends normally. In a child, so that its stderr is its own.
    domain, knowledge = str(COOKING / "domain.pddl"), str(ROOT / "knowledge" / "cooking.toml")
    code = f"""
import asyncio, time, vilain
from pathlib import Path
llm = vilain.LLM("m", base_url="http://127.0.0.1:9/v1", max_attempts=1)
interp = vilain.Interpreter(Path({domain!r}), Path({knowledge!r}), llm)
scene = vilain.Scene.from_json(open({str(COOKING / "annotated_bboxes" / "problem1.json")!r}).read())

async def start():
    return interp._native.interpret_async(scene, "Slice the cucumber.")

future = asyncio.run(start())
time.sleep(1.0)  # the refused connection fails the task well within this
print(future.done(), flush=True)
"""
    out = python_child(code)
    assert (out.returncode, out.stdout, out.stderr) == (0, "False\n", "")


def test_cancelling_interpret_async_stops_its_llm_requests(mock_llm: MockLlm) -> None:
    # A server that is slow and then fails with a retryable status: uncancelled, the client
    # would retry. Cancelled (a timeout), the work must stop: no retry reaches the server.
    mock_llm.delay_s = 0.5
    mock_llm.script = [(500, "busy")] * 5
    llm = vilain.LLM("mock-model", base_url=mock_llm.base_url, api_key=KEY, max_attempts=3)
    interp = vilain.Interpreter(
        COOKING / "domain.pddl", ROOT / "knowledge" / "cooking.toml", llm, exclude_examples=["problem1"]
    )

    async def cancelled_then_wait() -> None:
        with pytest.raises(asyncio.TimeoutError):
            await asyncio.wait_for(interp.interpret_async(scene(), INSTRUCTION), 0.2)
        await asyncio.sleep(3.0)  # longer than the server's delay plus the client's retry backoff

    asyncio.run(cancelled_then_wait())
    assert len(mock_llm.requests) == 1, [r.path for r in mock_llm.requests]


def test_http_error_status_is_kept(mock_llm: MockLlm) -> None:
    mock_llm.script = [(401, "invalid api key")]
    with pytest.raises(vilain.LlmError) as e:
        interpreter(mock_llm).interpret(scene(), INSTRUCTION)
    assert e.value.status == 401 and not e.value.retryable
    assert KEY not in str(e.value)


def test_an_llm_failure_in_a_repair_round_keeps_the_earlier_work(mock_llm: MockLlm) -> None:
    mock_llm.script = [INIT, BAD_GOAL, (400, "no more")]
    with pytest.raises(vilain.LlmError) as e:
        interpreter(mock_llm, cr_rounds=2).interpret(scene(), INSTRUCTION)
    assert e.value.status == 400 and "CR round 1" in str(e.value)
    partial = e.value.partial
    assert partial is not None and partial.verdict == "input-errors" and "is-slised" in partial.problem
    assert [a["verdict"] for a in partial.trace["attempts"]] == ["input-errors"]


def test_an_llm_failure_before_any_problem_has_no_partial(mock_llm: MockLlm) -> None:
    mock_llm.script = [(400, "no")]
    with pytest.raises(vilain.LlmError) as e:
        interpreter(mock_llm).interpret(scene(), INSTRUCTION)
    assert e.value.partial is None


def test_scene_as_detections_list(mock_llm: MockLlm) -> None:
    mock_llm.script = [INIT, GOAL]
    dets = scene().detections
    out = interpreter(mock_llm).interpret(dets, INSTRUCTION)
    check_solved(out)


def test_llm_repr_hides_the_key() -> None:
    llm = vilain.LLM("m", base_url="http://user:pw@127.0.0.1:9/v1", api_key=KEY)
    assert KEY not in repr(llm) and "pw" not in repr(llm) and "pw" not in llm.base_url


BLOCKS = PRODG / "blocksworld"
BLOCKS_TRUTH = (BLOCKS / "problems" / "problem2.pddl").read_text()
# blocksworld 2: pink on purple on blue; this init has the stack upside down (and it plans).
REVERSED = (
    "(:init (ontable pink_block) (ontable red_block) (on blue_block purple_block) "
    "(on purple_block pink_block) (clear blue_block) (clear red_block) (handempty robot))"
)


def init_atoms(problem: str) -> set[str]:
    body = section(problem, "init").strip()[len("(:init") : -1]
    return {"(" + a.strip().lower() + ")" for a in body.replace(")", "(").split("(") if a.strip()}


def blocks(mock: MockLlm, **kw: Any) -> vilain.Interpretation:
    llm = vilain.LLM("mock-model", base_url=mock.base_url, api_key=KEY, max_attempts=1)
    interp = vilain.Interpreter(
        BLOCKS / "domain.pddl", ROOT / "knowledge" / "blocksworld.toml", llm, exclude_examples=["problem2"], **kw
    )
    scene = vilain.Scene.load(BLOCKS / "annotated_bboxes" / "problem2.json")
    return interp.interpret(scene, (BLOCKS / "instructions" / "problem2.txt").read_text())


def test_init_from_geometry_asks_no_init_and_uses_the_boxes(mock_llm: MockLlm) -> None:
    mock_llm.script = [section(BLOCKS_TRUTH, "goal")]
    out = blocks(mock_llm, init_from="geometry")
    assert out.solved
    assert len(mock_llm.requests) == 1 and "Write the goal" in mock_llm.requests[0].last_user_message()
    assert init_atoms(out.problem) == init_atoms(BLOCKS_TRUTH)
    assert out.trace["provenance"][1]["estimator"] == "geometry"
    assert str(out.provenance[1]) == "init: geometry" and str(out.provenance[2]) == "goal: llm"
    assert out.disagreements == ()


def test_init_from_llm_keeps_its_init_and_reports_where_the_boxes_disagree(mock_llm: MockLlm) -> None:
    mock_llm.script = [REVERSED, section(BLOCKS_TRUTH, "goal")]
    out = blocks(mock_llm, init_from="llm", cr_rounds=0)
    assert out.solved and "(on blue_block purple_block)" in init_atoms(out.problem)
    wrong = next(d for d in out.disagreements if d.atom == "(on blue_block purple_block)")
    assert isinstance(wrong, vilain.Disagreement) and wrong.side == "only-other" and wrong.line is not None
    assert wrong.message.startswith("you wrote (on blue_block purple_block) but blue_block's box is under")
    assert out.trace["attempts"][0]["repair_reason"] == "geometry-disagrees"


def test_init_from_an_unknown_policy_is_a_value_error(mock_llm: MockLlm) -> None:
    with pytest.raises(ValueError, match="init_from: `boxes` is not one of geometry, llm, agreement"):
        blocks(mock_llm, init_from="boxes")


def test_k_samples_one_chosen_without_the_ground_truth(mock_llm: MockLlm) -> None:
    # A server that ignores `n` (this mock sends one choice): the other sample is a request of
    # its own with seed 1. The first answer misspells a predicate, the second is the truth.
    broken = TRUTH.replace("is-whole", "is-hole")

    def reply(req: Recorded) -> str:
        return TRUTH if req.body.get("seed") == 1 else broken

    mock_llm.handler = reply
    out = interpreter(mock_llm, samples=2, whole=True, cr_rounds=0).interpret(scene(), INSTRUCTION)
    check_solved(out)
    assert len(mock_llm.requests) == 2
    assert {r.body.get("n") for r in mock_llm.requests} == {2, None}
    assert [s["verdict"] for s in out.trace["samples"]] == ["input-errors", "solved"]
    assert out.trace["chosen"].startswith("sample 1 of 2: it plans (1 of 2 plan)")
    with pytest.raises(ValueError, match="samples: 0"):
        interpreter(mock_llm, samples=0)


# A key as long as a real one, so that any 6-character piece of it left behind is found.
LONG_KEY = "sk-live-" + "Q7w2E9r4T1y8U3i6O5p0A9s8D7f6G5h4"


def holds_a_piece_of(text: str, secret: str, piece: int = 6) -> bool:
    return any(secret[i : i + piece] in text for i in range(len(secret) - piece + 1))


@pytest.mark.parametrize("offset", [985, 990, 995, 999, 1000, 1001])
def test_a_key_across_the_message_cut_reaches_neither_the_error_nor_its_pickle(
    mock_llm: MockLlm, rust_vilain: Path, tmp_path: Path, offset: int
) -> None:
    # Issue 23, item 1: the server's message was cut to 1000 characters before the key was
    # removed, so a key straddling the cut survived but its last character, in str(LlmError),
    # in its pickle and on the CLI's stderr. The offsets put the key across the cut and on both sides.
    message = "x" * offset + LONG_KEY + " was refused"
    llm = vilain.LLM("mock-model", base_url=mock_llm.base_url, api_key=LONG_KEY, max_attempts=1)
    interp = vilain.Interpreter(
        COOKING / "domain.pddl", ROOT / "knowledge" / "cooking.toml", llm, exclude_examples=["problem1"]
    )
    mock_llm.script = [(400, message)]
    with pytest.raises(vilain.LlmError) as e:
        interp.interpret(scene(), INSTRUCTION)
    assert e.value.status == 400
    for shown in (str(e.value), repr(e.value), pickle.dumps(e.value).decode("latin-1")):
        assert not holds_a_piece_of(shown, LONG_KEY), shown[-120:]
    assert "xxxx" in str(e.value), "the server's message is still shown, redacted"

    mock_llm.script = [(400, message)]
    args = ["--domain", str(COOKING / "domain.pddl"), "--knowledge", str(ROOT / "knowledge" / "cooking.toml")]
    args += ["--detections", str(COOKING / "annotated_bboxes" / "problem1.json"), "--instruction", INSTRUCTION]
    env = {**os.environ, "OPENAI_BASE_URL": mock_llm.base_url, "OPENAI_API_KEY": LONG_KEY}
    cli = subprocess.run(
        [str(rust_vilain), "interpret", *args, "--model", "mock-model"],
        capture_output=True, text=True, timeout=60, check=False, cwd=tmp_path, env=env,
    )  # fmt: skip
    assert cli.returncode == 3, cli.stderr
    assert "xxxx" in cli.stderr and not holds_a_piece_of(cli.stdout + cli.stderr, LONG_KEY), cli.stderr[-200:]
