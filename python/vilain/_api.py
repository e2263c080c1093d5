"""The functions and the interpreter: argument conversion in Python, work in Rust."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal, Union

from vilain import _vilain
from vilain._types import Interpretation, Plan, Report, Validation
from vilain._vilain import LLM, Domain, Knowledge, Problem, Scene
from vilain.errors import KnowledgeError

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt
    from PIL.Image import Image as PILImage

    from vilain.models import Detection, Detector

DomainLike = Union[str, "os.PathLike[str]", Domain]
"""PDDL text (`str`), a file (`os.PathLike`), or a parsed `Domain`."""
ProblemLike = Union[str, "os.PathLike[str]", Problem]
"""PDDL text (`str`), a file (`os.PathLike`), or a parsed `Problem`."""
PlanLike = Union[Plan, str, "os.PathLike[str]"]
"""A `Plan`, IPC plan text (`str`), or a plan file (`os.PathLike`)."""
SceneLike = Union[Scene, Sequence[Union[dict[str, Any], "Detection"]], "os.PathLike[str]"]
"""A `Scene`, a list of detections (dicts or `vilain.models.Detection`), or a detections JSON
file (`os.PathLike`)."""
ImageLike = Union[str, "os.PathLike[str]", "npt.NDArray[np.uint8]", "PILImage"]
"""A camera image: a path with an image suffix, an array, or a PIL image."""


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
    search: Search | None = None,
    heuristic: Heuristic | None = None,
    time_limit: float | None = None,
    max_states: int | None = None,
    weight: int | None = None,
    preferred: bool = True,
    improve: bool = True,
    prepass: bool = True,
) -> Plan:
    """Checks, then plans with the embedded planner; the same plan as `vilain plan`.

    `search`: `portfolio` (default: `lazy-gbfs`, then width stages, within work budgets, then
    `lama`), `lazy-gbfs`, `gbfs`, `astar`, `wastar` (with `weight`, default 2), `lama` or `bfws`;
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


Search = Literal["portfolio", "lazy-gbfs", "gbfs", "astar", "wastar", "lama", "bfws"]
"""The planner's searches (`vilain plan --search`)."""
Heuristic = Literal["ff", "add", "max", "goalcount", "blind"]
"""The planner's heuristics (`vilain plan --heuristic`)."""

_DEFAULTS = _vilain.interpret_defaults()
"""The core's defaults (crates/vilain-core): the one place they are declared."""

InitFrom = Literal["geometry", "llm", "agreement", "llm-only"]
"""One initial-state source; `init_from` also takes a fallback list, `"geometry,llm"`."""
GoalFrom = Literal["grammar", "llm"]
"""One goal source; `goal_from` also takes a fallback list, `"grammar,llm"`."""

_IMAGE_SUFFIXES = frozenset({".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp"})


def _knowledge(knowledge: Knowledge | str | os.PathLike[str]) -> Knowledge:
    # As for PDDL: a `str` is the file's text, an `os.PathLike` the file.
    if isinstance(knowledge, Knowledge):
        return knowledge
    if isinstance(knowledge, os.PathLike):
        return Knowledge(knowledge)
    if isinstance(knowledge, str):
        try:
            return Knowledge.from_toml(knowledge)
        except KnowledgeError as e:
            if "\n" not in knowledge and os.path.isfile(knowledge):
                raise KnowledgeError(
                    f"{e} (a str is TOML text: pass pathlib.Path({knowledge!r}) for a file)", e.path
                ) from e
            raise
    raise TypeError(
        f"knowledge: expected vilain.Knowledge, str (TOML text) or os.PathLike, got {type(knowledge).__name__}"
    )


def _scene(scene: SceneLike) -> Scene:
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, os.PathLike):
        return Scene.load(scene)
    if isinstance(scene, (str, bytes)):
        raise TypeError("scene: expected vilain.Scene, a list of detection dicts or os.PathLike, got str")
    return Scene.from_detections(scene)


def _is_image(x: object) -> bool:
    """A camera image: an array (has `shape`), a PIL image, or a path with an image suffix."""
    if hasattr(x, "shape") or (hasattr(x, "size") and hasattr(x, "mode")):
        return True
    return isinstance(x, (str, os.PathLike)) and os.path.splitext(os.fspath(x))[1].lower() in _IMAGE_SUFFIXES


class Interpreter:
    """The ViLaIn interpreter: instruction + scene (or image) -> a PDDL problem that plans,
    its plan and the validator's verdict, in one call.

    Each part of P has a source. Objects come from the scene by the knowledge file's rules.
    `init_from`: `"geometry"` (the knowledge file's `[init]` rules over the boxes), `"llm"` (the
    LLM's, cross-checked by the boxes: disagreements go back to it as located warnings and call
    for a round by themselves), `"agreement"` (the boxes' atoms plus the LLM's they do not
    refute) or `"llm-only"` (the LLM's, not cross-checked: the paper's ViLaIn). `goal_from`:
    `"grammar"` (the instruction grammar; it refuses what it cannot read) or `"llm"`. Either
    takes a fallback list tried in order: `goal_from="grammar,llm"` asks the LLM only when the
    grammar refuses. Unset, both are `"llm"` with an LLM and `"geometry"` / `"grammar"` without:
    with `llm=None` this is the offline chain, no model needed. With `whole=True` the LLM writes
    the whole problem.

    Where an LLM made a part, the checker's diagnostics and the planner's explanations go back
    to it for up to `cr_rounds` rounds of corrective re-prompting (with a chain-of-thought
    question first unless `cot=False`). With `samples=K` each LLM part (or the whole problem) is
    asked K times (the server's `n`, else concurrent requests at temperature 1), each answer is
    checked and planned, and one is chosen without the ground truth: it plans, then it agrees
    with the boxes, then with the other samples; `trace["samples"]` and `trace["chosen"]` say
    how. CR then repairs the chosen one only when none plans. `detector` finds the knowledge file's objects on an
    image (default: `vilain.models.ColorDetector`, OpenCV only: the `vision` extra).
    """

    def __init__(
        self,
        domain: DomainLike,
        knowledge: Knowledge | str | os.PathLike[str],
        llm: LLM | None = None,
        *,
        detector: Detector | None = None,
        init_from: InitFrom | str | None = _DEFAULTS["init_from"],
        goal_from: GoalFrom | str | None = _DEFAULTS["goal_from"],
        cr_rounds: int = _DEFAULTS["cr_rounds"],
        cot: bool = _DEFAULTS["cot"],
        whole: bool = _DEFAULTS["whole"],
        k: int | None = _DEFAULTS["k"],
        seed: int = _DEFAULTS["seed"],
        exclude_examples: Sequence[str] = (),
        time_limit: float = _DEFAULTS["time_limit"],
        max_diagnostics: int = _DEFAULTS["max_diagnostics"],
        samples: int = _DEFAULTS["samples"],
    ) -> None:
        # A str is a sequence of characters: `list("problem1")` would exclude "p", "r", ...
        if isinstance(exclude_examples, (str, bytes)):
            raise TypeError(
                f"exclude_examples: expected a sequence of example names, got {type(exclude_examples).__name__}"
            )
        if detector is not None and not callable(getattr(detector, "detect", None)):
            raise TypeError(f"detector: expected an object with detect(), got {type(detector).__name__}")
        self.knowledge = _knowledge(knowledge)
        self._detector = detector
        self._native = _vilain.Interpreter(
            domain,
            self.knowledge,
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
            goal_from=goal_from,
            samples=samples,
        )

    @property
    def sources(self) -> tuple[str, str]:
        """The sources in force, `(init_from, goal_from)`, after the defaults."""
        return self._native.sources

    def scene(self, image: ImageLike, *, color_order: Literal["rgb", "bgr"] = "rgb") -> Scene:
        """The detector's scene of an image (a path, an RGB or BGR array, or a PIL image): the
        knowledge file's phrases, its thresholds, and the image size, with the file's
        `[[fixture]]` boxes (as `vilain interpret --image` makes it)."""
        from vilain.models import load_rgb

        rgb = load_rgb(image, color_order)
        if self._detector is None:
            from vilain.models import ColorDetector

            self._detector = ColorDetector()
        found = self._detector.detect(rgb, self.knowledge.phrases, color_order="rgb")
        return self.knowledge.with_fixtures(Scene.from_detections(found, (int(rgb.shape[1]), int(rgb.shape[0]))))

    def _input(self, scene: SceneLike | ImageLike, color_order: Literal["rgb", "bgr"]) -> Scene:
        if isinstance(scene, Scene):
            return scene
        if _is_image(scene):
            return self.scene(scene, color_order=color_order)  # type: ignore[arg-type]
        if isinstance(scene, str):
            raise TypeError(f"scene: a str is an image path with an image suffix, got {scene!r}")
        return _scene(scene)  # type: ignore[arg-type]

    def interpret(
        self, scene: SceneLike | ImageLike, instruction: str, *, color_order: Literal["rgb", "bgr"] = "rgb"
    ) -> Interpretation:
        """Interprets `instruction` in `scene`, blocking (the GIL is released meanwhile).

        `scene`: an image (a path with an image suffix, an array in `color_order`, a PIL
        image), run through the detector; a `Scene`; a list of detections (dicts or the
        detectors' `Detection`s); or a detections JSON file (`os.PathLike`). A problem that
        never plans is a verdict (`input-errors`, `unsolvable`, `limit-reached`), not an
        exception. Raises `InstructionError` when the instruction and scene make no problem
        (the grammar cannot read it and no LLM was given), `LlmError` when an LLM cannot be
        reached.
        """
        s = self._input(scene, color_order)
        return Interpretation._from_native(self._native.interpret(s, instruction), s.detections)

    async def interpret_async(
        self, scene: SceneLike | ImageLike, instruction: str, *, color_order: Literal["rgb", "bgr"] = "rgb"
    ) -> Interpretation:
        """As `interpret`, awaitable: the work runs as a task on vilain's tokio runtime (an
        image is detected first, in this thread)."""
        s = self._input(scene, color_order)
        out = await self._native.interpret_async(s, instruction)
        return Interpretation._from_native(out, s.detections)

    def __repr__(self) -> str:
        return repr(self._native)
