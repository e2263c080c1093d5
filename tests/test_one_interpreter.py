"""One interpreter behind every front end: the same Interpretation from Python and from the
`vilain` command (the Rust CLI over the same core), for every ProDG problem in the offline
configuration and, per domain, with a scripted LLM; and the options' defaults, declared once in
the core, seen the same from Python and from `vilain interpret --help`."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest
import vilain
from conftest import PRODG, ROOT, section
from mock_llm import MockLlm, init_then_goal

DOMAINS = ("cooking", "blocksworld", "hanoi")
CASES = [(d, n) for d in DOMAINS for n in range(1, 11)]


def files(domain: str, n: int) -> tuple[Path, Path, Path, str]:
    d = PRODG / domain
    instruction = (d / "instructions" / f"problem{n}.txt").read_text().strip()
    boxes = d / "annotated_bboxes" / f"problem{n}.json"
    return d / "domain.pddl", ROOT / "knowledge" / f"{domain}.toml", boxes, instruction


def cli(binary: Path, *args: str) -> tuple[int, dict[str, Any]]:
    r = subprocess.run([str(binary), "interpret", *args, "--json"], capture_output=True, text=True, timeout=120)
    return r.returncode, json.loads(r.stdout) if r.stdout.strip() else {}


def same(py: vilain.Interpretation, js: dict[str, Any]) -> None:
    """The parts both front ends report, field by field (timings aside)."""
    assert py.problem == js["problem"]
    assert py.verdict == js["verdict"]
    assert (py.plan.to_ipc() if py.plan else None) == js["plan"]
    assert [str(p) for p in py.provenance] == [f"{p['part']}: {p['estimator']}" for p in js["provenance"]]
    assert list(py.warnings) == js["warnings"]
    assert (py.validation.valid if py.validation else None) == (js["validation"] or {}).get("valid")
    assert [(o.name, o.detection) for o in py.objects] == [
        (o["name"], o["detection"]) for o in js["trace"]["objects"]["objects"]
    ]


@pytest.mark.parametrize(("domain", "n"), CASES)
def test_offline_the_same_interpretation_from_python_and_the_cli(rust_vilain: Path, domain: str, n: int) -> None:
    dom, know, boxes, instruction = files(domain, n)
    interp = vilain.Interpreter(dom, know)  # no LLM: the offline configuration
    assert interp.sources == ("geometry", "grammar")
    args = ("--domain", str(dom), "--knowledge", str(know), "--detections", str(boxes), "--offline")
    status, js = cli(rust_vilain, *args, "--instruction", instruction)
    try:
        py = interp.interpret(boxes, instruction)
    except vilain.InstructionError as e:
        # blocksworld 7 names a block the scene lacks: both refuse, with the same code.
        assert (domain, n) == ("blocksworld", 7), str(e)
        assert status == 1 and e.code == "goal-unknown-word"
        return
    assert status == 0, js
    same(py, js)
    assert py.valid


@pytest.mark.parametrize("domain", DOMAINS)
def test_with_a_scripted_llm_the_same_interpretation(rust_vilain: Path, mock_llm: MockLlm, domain: str) -> None:
    # The server answers with the ground truth's init and goal: both front ends send the same
    # prompts (the same examples drawn by the same seed) and get the same problem back.
    dom, know, boxes, instruction = files(domain, 2)
    truth = (PRODG / domain / "problems" / "problem2.pddl").read_text()
    mock_llm.handler = init_then_goal(section(truth, "init"), section(truth, "goal"))
    llm = vilain.LLM("mock-model", base_url=mock_llm.base_url, max_attempts=1)
    interp = vilain.Interpreter(dom, know, llm, exclude_examples=["problem2"], cr_rounds=0)
    py = interp.interpret(boxes, instruction)
    status, js = cli(
        rust_vilain,
        *("--domain", str(dom), "--knowledge", str(know), "--detections", str(boxes)),
        *("--instruction", instruction, "--llm-url", mock_llm.base_url, "--model", "mock-model"),
        *("--exclude-example", "problem2", "--cr", "0"),
    )
    assert status == 0, js
    same(py, js)
    prompts = [r.body["messages"] for r in mock_llm.requests]
    assert len(prompts) == 4 and prompts[:2] == prompts[2:], "the same two prompts from each front end"


def test_the_python_and_cli_defaults_are_the_cores(rust_vilain: Path) -> None:
    core = vilain._vilain.interpret_defaults()
    sig = inspect.signature(vilain.Interpreter.__init__).parameters
    options = ("cr_rounds", "cot", "whole", "k", "seed", "time_limit", "max_diagnostics", "init_from", "goal_from")
    options += ("samples",)
    for name in options:
        assert sig[name].default == core[name], name
    text = subprocess.run([str(rust_vilain), "interpret", "--help"], capture_output=True, text=True).stdout
    flat = re.sub(r"\s+", " ", text)

    def default(flag: str) -> str:
        m = re.search(rf"--{flag}\b[^\[]*?\[default: ([^\]]+)\]", flat)
        assert m, f"--{flag} shows no default"
        return m.group(1)

    assert int(default("cr")) == core["cr_rounds"]
    assert float(default("time-limit")) == core["time_limit"]
    assert int(default("seed")) == core["seed"]
    assert int(default("samples")) == core["samples"]
    # The source names: the same lists in the core, --help and the stubs' Literal types.
    for flag, names in (("init-from", core["init_sources"]), ("goal-from", core["goal_sources"])):
        for name in names:
            assert f"`{name}`" in flat.split(f"--{flag}")[1].split("--")[0], (flag, name)
    assert set(core["init_sources"]) == set(vilain.InitFrom.__args__)  # type: ignore[attr-defined]
    assert set(core["goal_sources"]) == set(vilain.GoalFrom.__args__)  # type: ignore[attr-defined]


def test_every_literal_type_lists_the_cores_names() -> None:
    # The core declares each closed set once (pddl's SearchKind::ALL, HeuristicKind::ALL, the
    # LLM's CacheMode::ALL, the part sources); the Python types and the stubs spell the same.
    names = vilain._vilain.choices()
    assert list(vilain.Search.__args__) == names["search"]  # type: ignore[attr-defined]
    assert list(vilain.Heuristic.__args__) == names["heuristic"]  # type: ignore[attr-defined]
    assert list(vilain.InitFrom.__args__) == names["init_from"]  # type: ignore[attr-defined]
    assert list(vilain.GoalFrom.__args__) == names["goal_from"]  # type: ignore[attr-defined]
    stubs = (Path(vilain.__file__).parent / "_vilain.pyi").read_text()
    for key in ("search", "heuristic", "cache_mode", "constrain"):
        literal = "Literal[" + ", ".join(f'"{n}"' for n in names[key]) + "]"
        assert f"{key}: {literal}" in stubs, (key, literal)
    with pytest.raises(
        ValueError, match=r"search: unknown search `bfs` \(portfolio, lazy-gbfs, gbfs, astar, wastar, lama, bfws\)"
    ):
        vilain.plan(PRODG / "hanoi" / "domain.pddl", PRODG / "hanoi" / "problems" / "problem1.pddl", search="bfs")  # type: ignore[arg-type]


def test_no_llm_is_the_offline_chain_never_an_error_about_flags() -> None:
    dom, know, boxes, instruction = files("hanoi", 4)
    out = vilain.Interpreter(dom, know).interpret(boxes, instruction)
    assert out.valid and str(out.provenance[1]) == "init: geometry"
    # An LLM source without an LLM is a configuration error that names the option, not a flag.
    with pytest.raises(vilain.ConfigError, match="init_from `llm` needs an LLM") as e:
        vilain.Interpreter(dom, know, init_from="llm")
    assert "--" not in str(e.value) and isinstance(e.value, ValueError)
    with pytest.raises(ValueError, match="goal_from: `vlm` is not one of grammar, llm"):
        vilain.Interpreter(dom, know, goal_from="grammar,vlm")
    # Fallback lists: without an LLM only the offline sources are left.
    assert vilain.Interpreter(dom, know, init_from="geometry,llm", goal_from="grammar,llm").sources == (
        "geometry",
        "grammar",
    )


def test_the_grammars_refusal_is_a_typed_error_with_its_column() -> None:
    dom, know, boxes, _ = files("hanoi", 1)
    with pytest.raises(vilain.InstructionError) as e:
        vilain.Interpreter(dom, know).interpret(boxes, "Juggle the disks")
    assert (e.value.code, e.value.at) == ("goal-unknown-word", 1) and "`juggle`" in str(e.value)


def test_a_knowledge_str_is_toml_text_as_a_domain_str_is_pddl_text() -> None:
    dom, know, boxes, instruction = files("hanoi", 4)
    a = vilain.Interpreter(dom.read_text(), know.read_text()).interpret(boxes, instruction)
    b = vilain.Interpreter(dom, know).interpret(boxes, instruction)
    assert a.problem == b.problem
    with pytest.raises(vilain.KnowledgeError, match=r"pass pathlib\.Path"):
        vilain.Interpreter(dom, str(know))


@pytest.mark.parametrize("bad", [0, -1, 1e-12, 1e20, 1e300, float("nan"), float("inf")])
def test_time_limits_follow_the_one_rule_and_never_panic(rust_vilain: Path, bad: float) -> None:
    dom, know, _, _ = files("hanoi", 1)
    # At 2f3ca5f, LLM(timeout=1e20) and Interpreter(time_limit=1e20) raised PanicException, which
    # `except Exception` does not catch (issue 23).
    with pytest.raises(ValueError, match="timeout"):
        vilain.LLM("m", base_url="http://127.0.0.1:9/v1", timeout=bad)
    llm = vilain.LLM("m", base_url="http://127.0.0.1:9/v1")
    with pytest.raises(ValueError, match="time_limit"):
        vilain.Interpreter(dom, know, llm, time_limit=bad)
    with pytest.raises(ValueError, match="time_limit"):
        vilain.Interpreter(dom, know, time_limit=bad)
    with pytest.raises(ValueError, match="time_limit"):
        vilain.plan(dom, PRODG / "hanoi" / "problems" / "problem1.pddl", time_limit=bad)
    # The CLI refuses the same values with the same rule.
    problem = PRODG / "hanoi" / "problems" / "problem1.pddl"
    r = subprocess.run(
        [str(rust_vilain), "plan", str(dom), str(problem), f"--time-limit={bad!r}"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "time-limit" in r.stderr, r.stderr
