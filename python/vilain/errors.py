"""One exception hierarchy for everything vilain raises, each carrying structured data.

`str(e)` is the rendered, located message (for a `ParseError` or `CheckError`, the
rustc-style diagnostics). Wrong argument types are plain `TypeError`s and bad argument values
`ValueError`s, naming the parameter; everything about the inputs themselves is an `Error`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from vilain._types import Diagnostic, Explanation, Interpretation, _diagnostics


def _rebuild(cls: type[Error], args: tuple[Any, ...]) -> Error:
    """An error of `cls` with `args`, its `__init__` not run: pickle then sets the fields."""
    e = cls.__new__(cls, *args)
    e.args = args  # OSError.__new__ leaves them to an overriding __init__ (FileError's)
    return e


class Error(Exception):
    """Base class of every vilain error.

    Every class pickles and copies with all its fields (so a `plan` in a process pool raises
    the same `Unsolvable` in the parent): `__init__`s take more than `args` holds, so the
    default reduction (`cls(*args)`) cannot rebuild them.
    """

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self.args), self._state())

    def _state(self) -> dict[str, Any]:
        return dict(self.__dict__)


class ParseError(Error):
    """The input does not read: not PDDL (syntax), not text (invalid UTF-8), or a plan file
    line that is not `(action arg ...)`. `.diagnostics` locates each problem."""

    def __init__(self, message: str, diagnostics: Sequence[Diagnostic] = (), path: str | None = None) -> None:
        super().__init__(message)
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        self.path = path


class CheckError(Error):
    """The input reads but does not check (undefined names, wrong arity, type mismatches...).
    `.diagnostics` locates each problem."""

    def __init__(self, message: str, diagnostics: Sequence[Diagnostic] = ()) -> None:
        super().__init__(message)
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)


class Unsolvable(Error):
    """The planner proved that the problem has no plan; `.explanation` says why."""

    def __init__(self, message: str, explanation: Explanation, stats: Mapping[str, Any] | None = None) -> None:
        super().__init__(message)
        self.explanation = explanation
        self.stats: Mapping[str, Any] = dict(stats or {})


class LimitReached(Error):
    """A time, state or memory limit stopped the planner before it decided the problem.
    `.limit` is `time`, `states`, `generated`, `memory` or `cancelled`."""

    def __init__(self, message: str, limit: str, stats: Mapping[str, Any] | None = None) -> None:
        super().__init__(message)
        self.limit = limit
        self.stats: Mapping[str, Any] = dict(stats or {})


class LlmError(Error):
    """The LLM is not configured, cannot be reached, or kept failing after its retries.
    `.status` is the last HTTP status, when there was one. When it failed in a corrective
    re-prompting round, `.partial` is what the earlier rounds made (problem, verdict, plan,
    trace), else `None`."""

    def __init__(
        self,
        message: str,
        status: int | None = None,
        retryable: bool = False,
        partial: Interpretation | None = None,
    ) -> None:
        super().__init__(message)
        self.status = status
        self.retryable = retryable
        self.partial = partial


class KnowledgeError(Error):
    """A knowledge file (or the examples it names) cannot be read, is not TOML, or breaks the
    schema; or it is for another domain, or names what the domain lacks. `.path` is the file,
    when known; for a name the domain lacks, `.entry` is the entry (`[[object]] #2`,
    `facts[0]`...) and `.symbol` the name, else both are `None`."""

    def __init__(
        self, message: str, path: str | None = None, entry: str | None = None, symbol: str | None = None
    ) -> None:
        super().__init__(message)
        self.path = path
        self.entry = entry
        self.symbol = symbol


class SceneError(Error):
    """Detections that are not a scene (a bad JSON file, a detection without a phrase, a box
    no detector can give, too many boxes). `.index` is the box at fault, when one is."""

    def __init__(self, message: str, path: str | None = None, index: int | None = None) -> None:
        super().__init__(message)
        self.path = path
        self.index = index


class FileError(Error, OSError):
    """A PDDL input path (a domain, problem or plan file) that cannot be read: missing, a
    directory, no permission. Also an `OSError`. A knowledge or detections file that cannot be
    read is a `KnowledgeError` / `SceneError` (with its `.path`), as its other faults are."""

    def __init__(self, message: str, path: str, errno: int | None = None) -> None:
        super().__init__(message)
        self.path = path
        self.filename = path
        self.errno = errno

    def __str__(self) -> str:
        return self.message

    def _state(self) -> dict[str, Any]:
        # `errno` and `filename` are OSError's slots, not in `__dict__`.
        return {**self.__dict__, "errno": self.errno, "filename": self.filename}


class ConfigError(Error, ValueError):
    """Options that cannot run together: a source that needs an LLM when none is given, `whole`
    without one, `init_from="geometry"` with a knowledge file that has no `[init]` rules. A
    `ValueError` too, as a bad argument value is."""

    def __init__(self, message: str, code: str = "config") -> None:
        super().__init__(message)
        self.code = code


class InstructionError(Error):
    """The instruction and the scene make no problem: the instruction grammar cannot read the
    instruction (and no LLM was given to ask), or no source gives an initial state. `code` is
    stable (`goal-unread`, `no-init`, ...); `at` is the character the grammar stopped at, when
    it says."""

    def __init__(self, message: str, code: str = "", at: int | None = None) -> None:
        super().__init__(message)
        self.code = code
        self.at = at


def _from_native(kind: str, message: str, data: Mapping[str, Any]) -> Error:
    """The exception for a failure of the native module (`crates/vilain-py/src/errors.rs`)."""
    if kind == "parse":
        return ParseError(message, _diagnostics(data.get("diagnostics")), data.get("path"))
    if kind == "check":
        return CheckError(message, _diagnostics(data.get("diagnostics")))
    if kind == "unsolvable":
        return Unsolvable(message, Explanation._from_native(data.get("explanation", {})), data.get("stats"))
    if kind == "limit":
        return LimitReached(message, str(data.get("limit", "")), data.get("stats"))
    if kind == "llm":
        partial = data.get("partial")
        return LlmError(
            message,
            data.get("status"),
            bool(data.get("retryable", False)),
            Interpretation._from_native(partial) if partial is not None else None,
        )
    if kind == "knowledge":
        return KnowledgeError(message, data.get("path"), data.get("entry"), data.get("symbol"))
    if kind == "scene":
        return SceneError(message, data.get("path"), data.get("index"))
    if kind == "file":
        return FileError(message, str(data.get("path", "")), data.get("errno"))
    if kind == "config":
        return ConfigError(message, str(data.get("code", "config")))
    if kind == "instruction":
        return InstructionError(message, str(data.get("code", "")), data.get("at"))
    return Error(message)
