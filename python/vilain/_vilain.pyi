# Stubs of the native module (crates/vilain-py). Checked against it by stubtest in tests/.
import os
from collections.abc import Awaitable, Iterable, Sequence
from typing import Any, Literal, NoReturn, Protocol, Union, final

__version__: str
__all__ = [
    "LLM",
    "Action",
    "Domain",
    "Interpreter",
    "Knowledge",
    "Problem",
    "Scene",
    "__version__",
    "_panic_for_tests",
    "_settle",
    "check",
    "choices",
    "interpret_defaults",
    "plan",
    "run_cli",
    "validate",
]

# Union, not `|`: this alias is evaluated as an expression, and the stubs serve Python 3.9.
_Source = Union[str, os.PathLike[str]]  # noqa: UP007

class _HasToDict(Protocol):
    def to_dict(self) -> dict[str, Any]: ...

@final
class Action:
    """One plan step: the action's name and its arguments (object names).

    Immutable, hashable and picklable; equal when name and args are. `str(a)` is the step as a
    plan file writes it, `(move d1 peg1 peg2)`. A native class, not a dataclass: a changed copy
    is `Action(a.name, new_args)` (or `copy.replace(a, args=...)` on Python 3.13).
    """

    __match_args__ = ("name", "args")
    def __new__(cls, name: str, args: Iterable[str]) -> Action: ...
    @property
    def name(self) -> str: ...
    @property
    def args(self) -> tuple[str, ...]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __replace__(self, *, name: str | None = None, args: Iterable[str] | None = None) -> Action: ...
    def __reduce__(self) -> tuple[type[Action], tuple[str, tuple[str, ...]]]: ...

@final
class Domain:
    """A parsed PDDL domain (syntax checked; `check` and `plan` check its semantics).

    `Domain(text)` reads PDDL text, `Domain(path)` a file; raises `ParseError` (with
    diagnostics) for text that does not read, `FileError` for a file that cannot be read.
    """

    def __new__(cls, source: _Source) -> Domain: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str | None: ...
    @property
    def text(self) -> str: ...
    @property
    def types(self) -> list[str]: ...
    @property
    def predicates(self) -> list[str]: ...
    @property
    def actions(self) -> list[str]: ...

@final
class Problem:
    """A parsed PDDL problem (syntax checked; `check` and `plan` check it against a domain)."""

    def __new__(cls, source: _Source) -> Problem: ...
    @property
    def name(self) -> str: ...
    @property
    def domain_name(self) -> str: ...
    @property
    def path(self) -> str | None: ...
    @property
    def text(self) -> str: ...
    @property
    def objects(self) -> list[tuple[str, str | None]]: ...

# check, plan and validate take every parameter: vilain.check / plan / validate (_api.py) declare
# the signatures and their defaults once.
def check(domain: _Source | Domain, problem: _Source | Problem | None, val_compat: bool) -> dict[str, Any]: ...
def plan(
    domain: _Source | Domain,
    problem: _Source | Problem,
    *,
    search: Literal["portfolio", "lazy-gbfs", "gbfs", "astar", "wastar", "lama", "bfws"] | None,
    heuristic: Literal["ff", "add", "max", "goalcount", "blind"] | None,
    time_limit: float | None,
    max_states: int | None,
    weight: int | None,
    preferred: bool,
    improve: bool,
    prepass: bool,
) -> dict[str, Any]: ...
def validate(
    domain: _Source | Domain, problem: _Source | Problem, plan: _Source, *, val_compat: bool
) -> dict[str, Any]: ...

@final
class Knowledge:
    """A domain knowledge file (D_K): detector queries, object rules, facts, examples."""

    def __new__(cls, path: _Source) -> Knowledge: ...
    @staticmethod
    def from_toml(text: str, base_dir: _Source | None = None) -> Knowledge: ...
    @property
    def domain(self) -> str: ...
    @property
    def phrases(self) -> list[str]: ...
    @property
    def facts(self) -> list[str]: ...
    @property
    def characteristics(self) -> str: ...
    @property
    def box_threshold(self) -> float: ...
    @property
    def text_threshold(self) -> float: ...
    def objects(self, scene: Scene) -> list[tuple[str, str | None, int | None]]: ...
    def with_fixtures(self, scene: Scene) -> Scene: ...

@final
class Scene:
    """What the camera saw: detections (phrase, box, score, caption) and the image size.
    Made by `from_detections`, `from_json` or `load`: `Scene()` raises TypeError."""

    # No constructor at runtime: a parameter no value has makes `Scene()` a type error too.
    def __new__(cls, *, _no_constructor: NoReturn) -> Scene: ...
    @staticmethod
    def from_detections(
        detections: Sequence[dict[str, Any] | _HasToDict], image_size: tuple[int, int] | None = None
    ) -> Scene: ...
    @staticmethod
    def from_json(text: str) -> Scene: ...
    @staticmethod
    def load(path: _Source) -> Scene: ...
    @property
    def detections(self) -> list[dict[str, Any]]: ...
    @property
    def image_size(self) -> tuple[int, int] | None: ...
    def to_json(self) -> str: ...
    def to_prodg_json(self) -> str: ...
    def __len__(self) -> int: ...

@final
class LLM:
    """An OpenAI-compatible Chat Completions client; unset arguments come from the
    environment (OPENAI_BASE_URL, OPENAI_API_KEY, OPENAI_MODEL, VILAIN_LLM_CACHE...)."""

    def __new__(
        cls,
        model: str | None = None,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        cache_dir: _Source | None = None,
        cache_mode: Literal["off", "read-write", "record", "replay"] | None = None,
        timeout: float | None = None,
        max_attempts: int | None = None,
        max_concurrency: int | None = None,
        max_answer_mb: int | None = None,
        constrain: Literal["off", "auto", "json-schema", "grammar"] | None = None,
    ) -> LLM: ...
    @property
    def model(self) -> str: ...
    @property
    def base_url(self) -> str: ...

@final
class Interpreter:
    # Every option is required: vilain.Interpreter (_api.py) declares the one signature, its
    # defaults from interpret_defaults().
    def __new__(
        cls,
        domain: _Source | Domain,
        knowledge: Knowledge | _Source,
        llm: LLM | None,
        *,
        cr_rounds: int,
        cot: bool,
        whole: bool,
        k: int | None,
        seed: int,
        exclude_examples: Sequence[str],
        time_limit: float,
        max_diagnostics: int,
        init_from: str | None,
        goal_from: str | None,
        samples: int,
    ) -> Interpreter: ...
    @property
    def sources(self) -> tuple[str, str]: ...
    def interpret(self, scene: Scene, instruction: str) -> dict[str, Any]: ...
    def interpret_async(self, scene: Scene, instruction: str) -> Awaitable[dict[str, Any]]: ...

def interpret_defaults() -> dict[str, Any]: ...
def choices() -> dict[str, list[str]]: ...
def run_cli(argv: list[str]) -> int: ...

# For the test suite only: panics in Rust ("held", "detached" or "async"), to show that a panic
# becomes `pyo3_runtime.PanicException`, never an abort.
def _panic_for_tests(place: str) -> Any: ...

# The package's atexit hook (see crates/vilain-py/src/runtime.rs).
def _settle() -> None: ...
