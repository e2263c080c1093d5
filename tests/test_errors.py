"""Every exception type, each raised by a real bad input, with its location and data."""

from __future__ import annotations

import asyncio
import copy
import multiprocessing
import os
import pickle
import re
import subprocess
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import pytest
import vilain
from conftest import PRODG, ROOT, python_child
from vilain import _vilain

COOKING = PRODG / "cooking" / "domain.pddl"
PROBLEM1 = PRODG / "cooking" / "problems" / "problem1.pddl"


def cooking_problem(init: str, goal: str) -> str:
    return f"""(define (problem t) (:domain cooking)
  (:objects tomato - vegetable counter bowl cutting_board - location a_bot - robot knife - tool)
  (:init {init})
  (:goal (and {goal})))"""


BASE_INIT = (
    "(available tomato) (is-whole tomato) (at tomato counter) (available knife) "
    "(at knife counter) (free a_bot) (is-workspace cutting_board)"
)


def test_parse_error_is_located() -> None:
    with pytest.raises(vilain.ParseError) as e:
        vilain.Domain("(define (domain x)\n  (:predicates (p ?x)\n")
    d = e.value.diagnostics[0]
    assert d.code == "unclosed-paren" and d.severity == "error"
    # The `(define` that never closes.
    assert (d.file, d.line, d.column, d.end_line, d.end_column) == ("<domain>", 1, 1, 1, 2)
    assert "unclosed-paren" in str(e.value) and "<domain>:1:1" in str(e.value)
    assert d.render().strip() in str(e.value)
    assert isinstance(e.value, vilain.Error)


def test_check_error_names_the_symbol_and_the_place() -> None:
    bad = PROBLEM1.read_text().replace("(at cucumber counter)", "(at cucumbr counter)")
    with pytest.raises(vilain.CheckError) as e:
        vilain.plan(COOKING, bad)
    d = next(d for d in e.value.diagnostics if d.code == "undefined-object")
    assert d.symbol == "cucumbr"
    line = next(i for i, t in enumerate(bad.splitlines(), 1) if "cucumbr" in t)
    assert (d.line, d.file) == (line, "<problem>")
    assert d.column == bad.splitlines()[line - 1].index("cucumbr") + 1
    assert d.end_line == line and d.end_column == d.column + len("cucumbr")
    assert f"<problem>:{line}:{d.column}" in str(e.value)
    # check() reports the same thing without raising.
    report = vilain.check(COOKING, bad)
    assert not report.ok and [x.code for x in report.errors] == ["undefined-object"]
    assert report.errors[0].help is None or "did you mean" in report.errors[0].help


def test_unsolvable_carries_the_explanation() -> None:
    with pytest.raises(vilain.Unsolvable) as e:
        vilain.plan(COOKING, cooking_problem(BASE_INIT, "(is-sliced tomato)"))
    ex = e.value.explanation
    assert ex.kind == "goal-unreachable"
    assert "(is-sliced tomato) is never reachable" in str(e.value)
    assert "(is-sliced tomato)" in ex.summary or any("is-sliced" in r for r in ex.reasons)
    assert e.value.stats["total_ms"] >= 0


def test_exhausted_search_is_unsolvable_too() -> None:
    dom = """(define (domain tok) (:predicates (token) (p) (q))
      (:action a :parameters () :precondition (token) :effect (and (not (token)) (p)))
      (:action b :parameters () :precondition (token) :effect (and (not (token)) (q))))"""
    prob = "(define (problem t) (:domain tok) (:init (token)) (:goal (and (p) (q))))"
    with pytest.raises(vilain.Unsolvable) as e:
        vilain.plan(dom, prob)
    assert e.value.explanation.kind == "exhausted"
    assert "all 3 reachable states explored" in str(e.value)


def test_limit_reached() -> None:
    d, p = PRODG / "hanoi" / "domain.pddl", PRODG / "hanoi" / "problems" / "problem10.pddl"
    with pytest.raises(vilain.LimitReached) as e:
        vilain.plan(d, p, max_states=5, prepass=False)
    assert e.value.limit == "states"
    assert "states limit" in str(e.value)


def test_knowledge_errors_name_the_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "k.toml"
    bad.write_text('domain = "cooking"\n[[object]]\nphrase = "x"\nnmae = "y"\n')
    with pytest.raises(vilain.KnowledgeError) as e:
        vilain.Knowledge(bad)
    assert e.value.path == str(bad)
    assert "nmae" in str(e.value) and "line 4" in str(e.value)
    with pytest.raises(vilain.KnowledgeError) as e:
        vilain.Knowledge(tmp_path / "missing.toml")
    assert e.value.path == str(tmp_path / "missing.toml")


def test_knowledge_for_another_domain() -> None:
    with pytest.raises(vilain.KnowledgeError, match="hanoi"):
        vilain.Interpreter(
            COOKING, ROOT / "knowledge" / "hanoi.toml", vilain.LLM("m", base_url="http://127.0.0.1:9/v1")
        )


def test_knowledge_that_does_not_fit_the_domain_names_the_entry_and_the_symbol(tmp_path: Path) -> None:
    text = (ROOT / "knowledge" / "cooking.toml").read_text()
    assert 'type = "vegetable"' in text
    bad = tmp_path / "cooking.toml"
    bad.write_text(text.replace('type = "vegetable"', 'type = "vegetabel"', 1))
    llm = vilain.LLM("m", base_url="http://127.0.0.1:9/v1")
    with pytest.raises(vilain.KnowledgeError) as e:
        vilain.Interpreter(COOKING, bad, llm)
    assert e.value.path is not None and e.value.path.endswith("cooking.toml")
    assert e.value.symbol == "vegetabel" and (e.value.entry or "").startswith("[[object]]"), str(e.value)
    assert "vegetabel" in str(e.value)


def test_llm_not_configured_and_unreachable() -> None:
    with pytest.raises(vilain.LlmError, match="no model is named"):
        vilain.LLM()
    llm = vilain.LLM("m", base_url="http://127.0.0.1:9/v1", max_attempts=1)
    interp = vilain.Interpreter(COOKING, ROOT / "knowledge" / "cooking.toml", llm)
    scene = vilain.Scene.load(PRODG / "cooking" / "annotated_bboxes" / "problem1.json")
    with pytest.raises(vilain.LlmError) as e:
        interp.interpret(scene, "Slice the cucumber.")
    assert "connection" in str(e.value).lower()


def test_scene_errors() -> None:
    with pytest.raises(vilain.SceneError, match=r"detections\[1\].*phrase"):
        vilain.Scene.from_detections([{"phrase": "a", "bbox": [0, 0, 1, 1]}, {"bbox": [0, 0, 1, 1]}])
    with pytest.raises(vilain.SceneError, match="not a detections file"):
        vilain.Scene.from_json("[1, 2]")


def test_a_box_no_detector_gives_is_a_scene_error_with_its_index() -> None:
    ok = {"phrase": "a", "bbox": [0, 0, 1, 1]}
    with pytest.raises(vilain.SceneError, match="not right of x1") as e:
        vilain.Scene.from_detections([ok, {"phrase": "b", "bbox": [5, 0, 2, 1]}])
    assert e.value.index == 1
    with pytest.raises(vilain.SceneError, match="finite") as e:
        vilain.Scene.from_detections([{"phrase": "b", "bbox": [0, 0, float("nan"), 1]}])
    assert e.value.index == 0
    with pytest.raises(vilain.SceneError, match="past the 10x10 image") as e:
        vilain.Scene.from_detections([ok, ok, {"phrase": "c", "bbox": [0, 0, 20, 5]}], image_size=(10, 10))
    assert e.value.index == 2
    with pytest.raises(vilain.SceneError, match="not right of x1") as e:
        vilain.Scene.from_json('{"detections": [{"phrase": "b", "bbox": [5, 0, 2, 1]}]}')
    assert e.value.index == 0 and e.value.path == "<scene>"


def test_non_utf8_missing_file_and_directory_name_the_path(tmp_path: Path) -> None:
    latin1 = tmp_path / "latin1.pddl"
    latin1.write_bytes(b"(define (domain caf\xe9))")
    with pytest.raises(vilain.ParseError) as e:
        vilain.Domain(latin1)
    assert e.value.path == str(latin1)
    assert e.value.diagnostics[0].code == "invalid-utf8" and e.value.diagnostics[0].file == str(latin1)
    assert str(latin1) in str(e.value)

    calls: list[Callable[[Path], object]] = [vilain.Domain, lambda p: vilain.plan(p, PROBLEM1), vilain.check]
    for path in (tmp_path / "missing.pddl", tmp_path):
        for call in calls:
            with pytest.raises(vilain.FileError) as f:
                call(path)
            assert f.value.path == str(path) and str(path) in str(f.value)
            assert isinstance(f.value, OSError)


@pytest.mark.parametrize(
    ("call", "param"),
    [
        (lambda: vilain.plan(42, PROBLEM1), "domain"),  # type: ignore[arg-type]
        (lambda: vilain.plan(COOKING, b"(define)"), "problem"),  # type: ignore[arg-type]
        (lambda: vilain.check(COOKING, 3.5), "problem"),  # type: ignore[arg-type]
        (lambda: vilain.validate(COOKING, PROBLEM1, 7), "plan"),  # type: ignore[arg-type]
        (lambda: vilain.Domain(None), "source"),  # type: ignore[arg-type]
        (lambda: vilain.Scene.from_detections("white bowl"), "detections"),  # type: ignore[arg-type]
        (lambda: vilain.Scene.from_detections([1]), "detections[0]"),  # type: ignore[list-item]
        (lambda: vilain.Interpreter(COOKING, 5), "knowledge"),  # type: ignore[arg-type]
        (lambda: vilain.Interpreter(COOKING, ROOT / "knowledge" / "cooking.toml", llm="gpt"), "llm"),  # type: ignore[arg-type]
        # A bare str is no list of names (it would be its characters).
        (
            lambda: vilain.Interpreter(
                COOKING,
                ROOT / "knowledge" / "cooking.toml",
                vilain.LLM("m", base_url="http://127.0.0.1:9/v1"),
                exclude_examples="problem1",
            ),
            "exclude_examples",
        ),
    ],
)
def test_wrong_types_name_the_parameter(call: Any, param: str) -> None:
    with pytest.raises(TypeError, match=rf"^{re.escape(param)}:"):
        call()


KNOWLEDGE = ROOT / "knowledge" / "cooking.toml"
OFFLINE_LLM = {"model": "m", "base_url": "http://127.0.0.1:9/v1"}


def interpreter() -> vilain.Interpreter:
    return vilain.Interpreter(COOKING, KNOWLEDGE, vilain.LLM(**OFFLINE_LLM))


def scene() -> vilain.Scene:
    return vilain.Scene.from_detections([{"phrase": "white bowl", "bbox": [0, 0, 10, 10]}], image_size=(512, 512))


# Every argument that the native module converts by itself (not through `source.rs`): pyo3's own
# message does not name the parameter (it adds a note, on Python >= 3.11 only), so each goes
# through `crates/vilain-py/src/args.rs`. One wrong type each, on every supported Python.
WRONG_TYPES: list[tuple[str, Any]] = [
    *[
        (kw, lambda kw=kw, v=v: vilain.plan(COOKING, PROBLEM1, **{kw: v}))
        for kw, v in [
            ("search", 5),
            ("heuristic", ["ff"]),
            ("time_limit", "10"),
            ("max_states", 1.5),
            ("weight", "2"),
            ("preferred", 1),
            ("improve", "yes"),
            ("prepass", None),
        ]
    ],
    ("val_compat", lambda: vilain.check(COOKING, PROBLEM1, val_compat="no")),
    ("val_compat", lambda: vilain.validate(COOKING, PROBLEM1, "(a)", val_compat=0)),
    ("path", lambda: vilain.Knowledge(5)),
    ("text", lambda: vilain.Knowledge.from_toml(b"x")),
    ("base_dir", lambda: vilain.Knowledge.from_toml("", base_dir=3)),
    ("scene", lambda: vilain.Knowledge(KNOWLEDGE).objects("white bowl")),
    ("image_size", lambda: vilain.Scene.from_detections([], image_size="512x512")),
    ("text", lambda: vilain.Scene.from_json({"detections": []})),
    ("path", lambda: vilain.Scene.load(None)),
    ("model", lambda: vilain.LLM(4)),
    *[
        (kw, lambda kw=kw, v=v: vilain.LLM(**{**OFFLINE_LLM, kw: v}))
        for kw, v in [
            ("base_url", 1),
            ("api_key", b"k"),
            ("cache_dir", 2),
            ("cache_mode", True),
            ("timeout", "5"),
            ("max_attempts", 2.0),
            ("max_concurrency", "4"),
        ]
    ],
    *[
        (kw, lambda kw=kw, v=v: vilain.Interpreter(COOKING, KNOWLEDGE, vilain.LLM(**OFFLINE_LLM), **{kw: v}))
        for kw, v in [
            ("cr_rounds", "2"),
            ("cot", 1),
            ("whole", "no"),
            ("k", 2.5),
            ("seed", "0"),
            ("exclude_examples", [1]),
            ("time_limit", "10"),
            ("max_diagnostics", None),
            ("init_from", 3),
        ]
    ],
    ("instruction", lambda: interpreter().interpret(scene(), 5)),
    ("instruction", lambda: asyncio.run(interpreter().interpret_async(scene(), None))),
    ("argv", lambda: _vilain.run_cli("vilain plan")),
]


@pytest.mark.parametrize(("param", "call"), WRONG_TYPES, ids=[f"{p}-{i}" for i, (p, _) in enumerate(WRONG_TYPES)])
def test_every_converted_argument_names_its_parameter(param: str, call: Any) -> None:
    with pytest.raises(TypeError, match=rf"^{re.escape(param)}: expected .*, got "):
        call()


@pytest.mark.parametrize(
    ("call", "param"),
    [
        (lambda: vilain.plan(COOKING, PROBLEM1, search="dfs"), "search"),
        (lambda: vilain.plan(COOKING, PROBLEM1, heuristic="lmcut"), "heuristic"),
        (lambda: vilain.plan(COOKING, PROBLEM1, time_limit=-1.0), "time_limit"),
        # Out of an integer's range: a ValueError that names it, not a bare OverflowError.
        (lambda: vilain.plan(COOKING, PROBLEM1, max_states=-1), "max_states"),
        (lambda: vilain.plan(COOKING, PROBLEM1, weight=2**40), "weight"),
        (lambda: vilain.Interpreter(COOKING, KNOWLEDGE, vilain.LLM(**OFFLINE_LLM), cr_rounds=-1), "cr_rounds"),
        (lambda: vilain.Interpreter(COOKING, KNOWLEDGE, vilain.LLM(**OFFLINE_LLM), seed=-1), "seed"),
        (lambda: vilain.LLM(**OFFLINE_LLM, max_attempts=-3), "max_attempts"),
        (lambda: vilain.Scene.from_detections([], image_size=(512, -1)), "image_size"),
    ],
)
def test_bad_values_name_the_parameter(call: Any, param: str) -> None:
    with pytest.raises(ValueError, match=rf"^{param}:"):
        call()


def test_plan_file_syntax_is_a_parse_error() -> None:
    with pytest.raises(vilain.ParseError) as e:
        vilain.validate(COOKING, PROBLEM1, "(pick a_bot cucumber counter)\npick a_bot\n")
    assert e.value.diagnostics[0].code == "plan-syntax"


def test_invalid_plan_is_a_verdict_with_step_and_atom() -> None:
    plan = "(slice b_bot cucumber knife cutting_board)\n"
    v = vilain.validate(COOKING, PROBLEM1, plan)
    assert not v.valid and v.failure is not None
    assert v.failure.step == 1 and v.failure.step_text == "(slice b_bot cucumber knife cutting_board)"
    assert v.failure.code == "precondition-violated"
    assert v.failure.atoms and all(a.startswith("(") for a in v.failure.atoms)
    assert v.failure.diagnostic.line == 1 and v.failure.diagnostic.file == "<plan>"


def test_paths_as_str_are_text_not_files() -> None:
    # A str is PDDL text: a path given as str does not read as a domain.
    with pytest.raises(vilain.ParseError):
        vilain.Domain(str(COOKING))
    assert vilain.Domain(COOKING).name == "cooking"


def test_text_that_is_not_utf8_is_a_located_parse_error() -> None:
    # A str with a lone surrogate (as os.fsdecode makes of a Latin-1 byte) is no UTF-8 text.
    with pytest.raises(vilain.ParseError) as e:
        vilain.Domain("(define (domain caf\udce9))")
    d = e.value.diagnostics[0]
    assert (d.code, d.file, d.line, d.column) == ("invalid-utf8", "<domain>", 1, 20)
    with pytest.raises(vilain.ParseError):
        vilain.plan(PRODG / "cooking" / "domain.pddl", "(define (problem \udc80))")


def raised(call: Callable[[], object]) -> vilain.Error:
    with pytest.raises(vilain.Error) as e:
        call()
    return e.value


def fields(e: BaseException) -> dict[str, Any]:
    return {**vars(e), "args": e.args, "str": str(e), "errno": getattr(e, "errno", None)}


# One of each class, raised by the native module (the base class is only constructed).
RAISED: dict[str, Callable[[], vilain.Error]] = {
    "Error": lambda: vilain.Error("plain"),
    "ParseError": lambda: raised(lambda: vilain.Domain("(define (domain x)")),
    "CheckError": lambda: raised(lambda: vilain.plan(COOKING, cooking_problem(BASE_INIT, "(is-sliced tomatoo)"))),
    "Unsolvable": lambda: raised(lambda: vilain.plan(COOKING, cooking_problem(BASE_INIT, "(is-sliced tomato)"))),
    "LimitReached": lambda: raised(
        lambda: vilain.plan(
            PRODG / "hanoi" / "domain.pddl",
            PRODG / "hanoi" / "problems" / "problem10.pddl",
            max_states=5,
            prepass=False,
        )
    ),
    "LlmError": lambda: raised(vilain.LLM),
    "KnowledgeError": lambda: raised(lambda: vilain.Knowledge(Path("/nonexistent/k.toml"))),
    "SceneError": lambda: raised(lambda: vilain.Scene.from_detections([{"phrase": "b", "bbox": [5, 0, 2, 1]}])),
    "FileError": lambda: raised(lambda: vilain.Domain(Path("/nonexistent/domain.pddl"))),
}


@pytest.mark.parametrize("name", sorted(RAISED))
def test_every_error_pickles_and_copies_with_its_fields(name: str) -> None:
    e = RAISED[name]()
    assert type(e).__name__ == name
    for back in (pickle.loads(pickle.dumps(e)), copy.copy(e), copy.deepcopy(e)):
        assert type(back) is type(e)
        assert fields(back) == fields(e)
    if isinstance(e, vilain.FileError):
        back = pickle.loads(pickle.dumps(e))
        assert back.filename == e.filename == "/nonexistent/domain.pddl" and back.errno == e.errno


def test_unsolvable_comes_back_from_a_process_pool() -> None:
    problem = cooking_problem(BASE_INIT, "(is-sliced tomato)")
    # spawn: a fresh interpreter (no fork of a process whose runtime threads are running).
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        future = pool.submit(vilain.plan, COOKING.read_text(), problem)
        with pytest.raises(vilain.Unsolvable) as e:
            future.result(timeout=120)
    assert e.value.explanation.kind == "goal-unreachable"
    assert "(is-sliced tomato) is never reachable" in str(e.value)
    assert e.value.stats["total_ms"] >= 0


# A child that awaits a task on the tokio runtime that panics (completed on a tokio thread).
AWAIT_A_PANIC = """
import asyncio
from vilain import _vilain

async def awaited():
    await _vilain._panic_for_tests("async")
"""


@pytest.mark.parametrize("place", ["held", "detached", "async"])
def test_a_rust_panic_is_a_python_exception_never_an_abort(place: str) -> None:
    # In a child process, so that an abort (a `panic = "abort"` profile, a panic that does not
    # unwind through pyo3 or the tokio runtime) would show as a signal, not take pytest down.
    # The child's exit is checked too (see the next test).
    out = python_child(
        AWAIT_A_PANIC
        + f"""
try:
    asyncio.run(awaited()) if {place!r} == "async" else _vilain._panic_for_tests({place!r})
except BaseException as e:
    print(type(e).__name__, "|", e, flush=True)
"""
    )
    assert out.returncode == 0, f"exit {out.returncode}: {out.stderr[-2000:]}"
    assert out.stdout.startswith("PanicException | a panic"), out.stdout + out.stderr


def test_the_program_ends_cleanly_after_a_tokio_thread_completed_an_awaitable() -> None:
    # A tokio thread completes the asyncio future and may still be inside Python as the program
    # ends; a thread that enters Python during finalization is unwound through the Rust frames
    # (an abort at exit). crates/vilain-py/src/runtime.rs orders the two through the package's
    # atexit hook. Each child ends right after its await, the moment the race needs, under the
    # conditions that made the race most frequent here: every core busy, the panic's backtrace
    # printed (RUST_BACKTRACE=1), stderr not read. So, without the hook, 21 of 30 children
    # aborted on this 2-core machine; with it, none of 30.
    code = (
        AWAIT_A_PANIC
        + """
try:
    asyncio.run(awaited())
except BaseException as e:
    print(type(e).__name__, flush=True)
"""
    )
    env = dict(os.environ, RUST_BACKTRACE="1")
    spinners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2)]
    try:
        for run in range(20):
            out = python_child(
                code, capture_output=False, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env
            )
            assert (out.returncode, out.stdout) == (0, "PanicException\n"), f"run {run}: exit {out.returncode}"
    finally:
        for spinner in spinners:
            spinner.kill()
            spinner.wait()


def test_no_async_call_starts_once_the_program_is_ending() -> None:
    # After the atexit hook has closed Python to the runtime's threads, an awaitable's result could
    # never be delivered: starting one is a RuntimeError, not an await that waits for ever.
    out = python_child(
        AWAIT_A_PANIC
        + """
_vilain._settle()
try:
    asyncio.run(awaited())
except RuntimeError as e:
    print(e, flush=True)
"""
    )
    assert (out.returncode, out.stdout) == (0, "the program is ending: no new async call can start\n"), out.stderr
