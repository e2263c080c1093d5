"""Fixtures of the bindings' tests: paths, the wheel's console script, PDDL helpers. What
tests/models shares with them (the skip-or-fail rule, the Rust binary, the scripted LLM server,
the clean LLM environment) is in tests/support, put on sys.path here."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))

# Imported for pytest to register the fixtures here (and `need` for the tests that import it).
from prereq import _no_llm_environment, mock_llm, need, rust_vilain  # noqa: E402, F401

PRODG = ROOT / "data" / "prodg"
DOMAINS = ("cooking", "blocksworld", "hanoi")
FIXTURES = ROOT / "crates" / "pddl" / "tests" / "fixtures"


def prodg_problems() -> list[tuple[str, int]]:
    """The 30 ProDG problems as (domain, number)."""
    return [(d, n) for d in DOMAINS for n in range(1, 11)]


@pytest.fixture(scope="session")
def wheel_vilain() -> list[str]:
    """The wheel's `vilain` console script in this environment."""
    script = Path(sys.executable).parent / "vilain"
    found = str(script) if script.is_file() else shutil.which("vilain")
    need(found is not None, "the vilain console script is not installed in this environment")
    assert found is not None
    return [found]


def python_child(code: str, **kw: Any) -> subprocess.CompletedProcess[str]:
    """`code` run by this environment's Python in a process of its own (so that an abort, an
    exit status or stderr is the child's), output captured as text; `kw` overrides any of that."""
    options: dict[str, Any] = {"capture_output": True, "text": True, "timeout": 60, "check": False, **kw}
    return subprocess.run([sys.executable, "-c", code], **options)


def section(text: str, name: str) -> str:
    """`(:name ...)` cut out of a PDDL problem by parenthesis matching."""
    start = text.index(f"(:{name}")
    depth = 0
    for i in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[i], 0)
        if depth == 0:
            return text[start : i + 1]
    raise ValueError(f"unclosed (:{name}")


def hanoi(disks: int) -> str:
    """An n-disk problem of ProDG's hanoi domain (3^n states): big enough to take a while."""
    names = [f"d{i}" for i in range(1, disks + 1)]  # d1 the smallest
    pegs = ["peg1", "peg2", "peg3"]
    init = ["(clear d1)", "(clear peg2)", "(clear peg3)", f"(on d{disks} peg1)"]
    init += [f"(on d{i} d{i + 1})" for i in range(1, disks)]
    for i, big in enumerate(names):
        init += [f"(smaller {big} {small})" for small in names[:i]]
    init += [f"(smaller {p} {d})" for p in pegs for d in names]
    goal = [f"(on d{disks} peg3)"] + [f"(on d{i} d{i + 1})" for i in range(1, disks)]
    return (
        f"(define (problem hanoi{disks}) (:domain hanoi) (:objects {' '.join(pegs + names)})\n"
        f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))"
    )
