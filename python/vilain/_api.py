"""The functions and the interpreter: argument conversion in Python, work in Rust."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, Literal, Union

from vilain import _vilain
from vilain._types import Interpretation, Plan, Report, Validation
from vilain._vilain import LLM, Domain, Knowledge, Problem, Scene

DomainLike = Union[str, "os.PathLike[str]", Domain]
"""PDDL text (`str`), a file (`os.PathLike`), or a parsed `Domain`."""
ProblemLike = Union[str, "os.PathLike[str]", Problem]
"""PDDL text (`str`), a file (`os.PathLike`), or a parsed `Problem`."""
PlanLike = Union[Plan, str, "os.PathLike[str]"]
"""A `Plan`, IPC plan text (`str`), or a plan file (`os.PathLike`)."""
SceneLike = Union[Scene, Sequence[dict[str, Any]], "os.PathLike[str]"]
"""A `Scene`, a list of detection dicts, or a detections JSON file (`os.PathLike`)."""


def check(domain: DomainLike, problem: ProblemLike | None = None, val_compat: bool = False) -> Report:
    """Parses and checks a domain and, if given, a problem against it.

    Never raises for errors in the PDDL: they are the report's `diagnostics`. With
    `val_compat=True`, `ok` is VAL's verdict (every diagnostic counts, VAL's type rules).
    Raises `ParseError` for a file that is not text, `FileError` for one that cannot be read.
    """
    return Report._from_native(_vilain.check(domain, problem, val_compat))


def plan(
    domain: DomainLike,
    problem: ProblemLike,
    *,
    search: str | None = None,
    heuristic: str | None = None,
    time_limit: float | None = None,
    max_states: int | None = None,
    weight: int | None = None,
    preferred: bool = True,
    improve: bool = True,
    prepass: bool = True,
) -> Plan:
    """Checks, then plans with the embedded planner; the same plan as `vilain plan`.

    `search`: `lazy-gbfs` (default), `gbfs`, `astar` or `wastar` (with `weight`, default 2);
    `heuristic`: `ff` (default), `add`, `max`, `goalcount`, `blind` (`max` by default for
    `astar`). `time_limit` in seconds and `max_states` stop the search. `preferred`, `improve`
    and `prepass` turn off helpful actions, plan shortening and the short optimal pre-pass.

    Raises `ParseError` / `CheckError` (with diagnostics) for bad inputs, `Unsolvable` (with
    the explanation) when no plan exists, `LimitReached` when a limit stops the search.
    """
    out = _vilain.plan(
        domain,
        problem,
        search=search,
        heuristic=heuristic,
        time_limit=time_limit,
        max_states=max_states,
        weight=weight,
        preferred=preferred,
        improve=improve,
        prepass=prepass,
    )
    return Plan._from_native(out["plan"], out["stats"])


def validate(domain: DomainLike, problem: ProblemLike, plan: PlanLike, *, val_compat: bool = False) -> Validation:
    """Simulates `plan` on the problem, VAL-style, independently of the planner.

    An invalid plan is a verdict (`valid` False, `failure` with the first failing step and the
    atom that fails), not an exception. Inputs that do not read or check raise `ParseError` /
    `CheckError`, as a plan file that is not `(action arg ...)` lines does.
    """
    text = plan.to_ipc() if isinstance(plan, Plan) else plan
    return Validation._from_native(_vilain.validate(domain, problem, text, val_compat=val_compat))


def _scene(scene: SceneLike) -> Scene:
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, os.PathLike):
        return Scene.load(scene)
    if isinstance(scene, (str, bytes)):
        raise TypeError("scene: expected vilain.Scene, a list of detection dicts or os.PathLike, got str")
    return Scene.from_detections(scene)


class Interpreter:
    """The ViLaIn interpreter: instruction + scene -> a PDDL problem that plans.

    Objects come from the scene by the knowledge file's rules; the LLM writes the initial state
    and the goal (or the whole problem with `whole=True`) from few-shot prompts; the checker's
    diagnostics and the planner's explanations go back to it for up to `cr_rounds` rounds of
    corrective re-prompting (with a chain-of-thought question first unless `cot=False`).
    `llm` defaults to `LLM()`, configured from the environment.

    When the knowledge file has geometric `[init]` rules and the scene has boxes, `init_from`
    says who decides the initial state: `"llm"` (the LLM's, cross-checked: disagreements with
    the boxes go back to it as located warnings and call for a round by themselves),
    `"geometry"` (the boxes'; the LLM is not asked for it), `"agreement"` (the atoms both give)
    or `"llm-only"` (the LLM's, not cross-checked: the paper's ViLaIn).
    The final problem's disagreements are `Interpretation.disagreements`.
    """

    def __init__(
        self,
        domain: DomainLike,
        knowledge: Knowledge | str | os.PathLike[str],
        llm: LLM | None = None,
        *,
        cr_rounds: int = 2,
        cot: bool = True,
        whole: bool = False,
        k: int | None = None,
        seed: int = 0,
        exclude_examples: Sequence[str] = (),
        time_limit: float = 10.0,
        max_diagnostics: int = 10,
        init_from: Literal["llm", "geometry", "agreement", "llm-only"] = "llm",
    ) -> None:
        # A str is a sequence of characters: `list("problem1")` would exclude "p", "r", ...
        if isinstance(exclude_examples, (str, bytes)):
            raise TypeError(
                f"exclude_examples: expected a sequence of example names, got {type(exclude_examples).__name__}"
            )
        self._native = _vilain.Interpreter(
            domain,
            knowledge,
            llm,
            cr_rounds=cr_rounds,
            cot=cot,
            whole=whole,
            k=k,
            seed=seed,
            exclude_examples=list(exclude_examples),
            time_limit=time_limit,
            max_diagnostics=max_diagnostics,
            init_from=init_from,
        )

    def interpret(self, scene: SceneLike, instruction: str) -> Interpretation:
        """Interprets `instruction` in `scene`, blocking (the GIL is released meanwhile).

        A problem that never plans is a verdict (`input-errors`, `unsolvable`,
        `limit-reached`), not an exception; an LLM that cannot be reached raises `LlmError`.
        """
        return Interpretation._from_native(self._native.interpret(_scene(scene), instruction))

    async def interpret_async(self, scene: SceneLike, instruction: str) -> Interpretation:
        """As `interpret`, awaitable: the work runs as a task on vilain's tokio runtime."""
        out = await self._native.interpret_async(_scene(scene), instruction)
        return Interpretation._from_native(out)

    def __repr__(self) -> str:
        return repr(self._native)
