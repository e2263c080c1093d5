"""Shared fixtures: paths, the Rust `vilain` binary, and a scripted Chat Completions server.

The server is real HTTP on 127.0.0.1 (an ephemeral port), like
`crates/vilain-core/tests/support/mock_llm.rs` for the Rust tests: the bindings' client goes
through its whole stack (headers, JSON, retries). It answers from a script of replies, one per
request in order, or from a handler that looks at the request; every request is recorded.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any, Union

import pytest

ROOT = Path(__file__).resolve().parent.parent
PRODG = ROOT / "data" / "prodg"
DOMAINS = ("cooking", "blocksworld", "hanoi")
FIXTURES = ROOT / "crates" / "pddl" / "tests" / "fixtures"
IN_CI = bool(os.environ.get("CI"))


def prodg_problems() -> list[tuple[str, int]]:
    """The 30 ProDG problems as (domain, number)."""
    return [(d, n) for d in DOMAINS for n in range(1, 11)]


def need(condition: bool, why: str) -> None:
    """Skips outside CI when something a test needs is missing; fails in CI."""
    if not condition:
        if IN_CI:
            pytest.fail(f"{why} (CI is set, so this is a failure, not a skip)")
        pytest.skip(why)


@pytest.fixture(scope="session")
def rust_vilain() -> Path:
    """The Rust `vilain` binary: $VILAIN_BIN, else target/{release,debug}/vilain."""
    candidates: list[str | Path] = [os.environ.get("VILAIN_BIN", ""), ROOT / "target/release/vilain"]
    candidates.append(ROOT / "target/debug/vilain")
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    need(False, "the Rust vilain binary is not built (cargo build -p vilain-cli, or set VILAIN_BIN)")
    raise AssertionError("unreachable")


@pytest.fixture(scope="session")
def wheel_vilain() -> list[str]:
    """The wheel's `vilain` console script in this environment."""
    script = Path(sys.executable).parent / "vilain"
    found = str(script) if script.is_file() else shutil.which("vilain")
    need(found is not None, "the vilain console script is not installed in this environment")
    assert found is not None
    return [found]


# A reply: content (200), (status, message) for an error, or a handler's choice.
Reply = Union[str, tuple[int, str]]


@dataclass
class Recorded:
    path: str
    headers: dict[str, str]
    body: dict[str, Any]

    def last_user_message(self) -> str:
        users = [m["content"] for m in self.body.get("messages", []) if m.get("role") == "user"]
        return str(users[-1]) if users else ""


@dataclass
class MockLlm:
    """A Chat Completions server on 127.0.0.1 answering from `script` or `handler`."""

    script: list[Reply] = field(default_factory=list)
    handler: Callable[[Recorded], Reply] | None = None
    requests: list[Recorded] = field(default_factory=list)
    delay_s: float = 0.0
    _lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self._server.server_address[1]}/v1"

    def _next(self, req: Recorded) -> Reply:
        with self._lock:
            self.requests.append(req)
            if self.handler is not None:
                return self.handler(req)
            if not self.script:
                return (500, "mock script exhausted")
            return self.script.pop(0)

    def start(self) -> None:
        mock = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                n = int(self.headers.get("Content-Length", "0"))
                body = json.loads(self.rfile.read(n) or b"{}")
                req = Recorded(self.path, {k.lower(): v for k, v in self.headers.items()}, body)
                reply = mock._next(req)
                if mock.delay_s:
                    threading.Event().wait(mock.delay_s)
                if isinstance(reply, str):
                    status, payload = (
                        200,
                        {
                            "id": "mock",
                            "object": "chat.completion",
                            "model": body.get("model", "mock"),
                            "choices": [
                                {
                                    "index": 0,
                                    "message": {"role": "assistant", "content": reply},
                                    "finish_reason": "stop",
                                }
                            ],
                            "usage": {
                                "prompt_tokens": 10,
                                "completion_tokens": len(reply) // 4,
                                "total_tokens": 0,
                            },
                        },
                    )
                else:
                    status, payload = reply[0], {"error": {"message": reply[1]}}
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, format: str, *args: Any) -> None:
                pass

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._server.shutdown()
        self._server.server_close()


@pytest.fixture
def mock_llm() -> Iterator[MockLlm]:
    m = MockLlm()
    m.start()
    yield m
    m.stop()


@pytest.fixture(autouse=True)
def _no_llm_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """No test reads the developer's LLM configuration or key."""
    for k in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "VILAIN_LLM_CACHE_MODE"):
        monkeypatch.delenv(k, raising=False)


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
