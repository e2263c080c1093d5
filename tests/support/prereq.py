"""What both test folders need from their surroundings: the skip-or-fail rule for a missing
prerequisite, the Rust `vilain` binary, and the fixtures every conftest imports (`rust_vilain`,
`mock_llm`, and the autouse one that keeps a developer's LLM configuration out of every test)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from locate import vilain_binary
from mock_llm import MockLlm

IN_CI = bool(os.environ.get("CI"))
# Everything the bindings and the binary read to reach an LLM or its cache.
LLM_ENVIRONMENT = (
    "OPENAI_BASE_URL",
    "OPENAI_API_KEY",
    "OPENAI_MODEL",
    "VILAIN_LLM_CACHE",
    "VILAIN_LLM_CACHE_MODE",
)


def need(condition: bool, why: str) -> None:
    """Skips outside CI when something a test needs is missing; fails in CI."""
    if not condition:
        if IN_CI:
            pytest.fail(f"{why} (CI is set, so this is a failure, not a skip)")
        pytest.skip(why)


@pytest.fixture(scope="session")
def rust_vilain() -> Path:
    """The Rust `vilain` binary, or skip (fail in CI) when it is not built."""
    found = vilain_binary()
    need(found is not None, "the Rust vilain binary is not built (cargo build -p vilain-cli, or set VILAIN_BIN)")
    assert found is not None
    return found


@pytest.fixture
def mock_llm() -> Iterator[MockLlm]:
    with MockLlm() as m:
        yield m


@pytest.fixture(autouse=True)
def _no_llm_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """No test reads the developer's LLM configuration, key or cache."""
    for k in LLM_ENVIRONMENT:
        monkeypatch.delenv(k, raising=False)
