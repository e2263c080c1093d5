"""The typed results: what `check`, `plan`, `validate` and `Interpreter.interpret` return.

The native module hands back plain dicts (the Rust reports through serde); each class here
picks its fields from one with `_from_native`, so a field the core adds later does not break
them, and the full statistics and traces stay available as dicts.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, overload

from vilain._vilain import Action

Severity = Literal["error", "warning"]
Verdict = Literal["solved", "input-errors", "unsolvable", "limit-reached"]


@dataclass(frozen=True)
class Diagnostic:
    """One located message of the PDDL checker (or the plan validator).

    `code` is stable (`undefined-object`, `unclosed-paren`, ...); lines and columns are 1-based;
    `symbol` is the offending name as written, `help` a suggested fix ("did you mean ...?").
    """

    code: str
    severity: Severity
    message: str
    file: str
    line: int
    column: int
    end_line: int
    end_column: int
    symbol: str | None = None
    help: str | None = None
    notes: tuple[str, ...] = ()
    _rendered: str = field(default="", repr=False, compare=False)

    def render(self) -> str:
        """The rustc-style report with the source snippet, as `vilain check` prints it."""
        return self._rendered

    def __str__(self) -> str:
        return self._rendered.rstrip() or f"{self.file}:{self.line}:{self.column}: {self.message}"

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Diagnostic:
        return cls(
            code=d["code"],
            severity=d["severity"],
            message=d["message"],
            file=d["file"],
            line=d["line"],
            column=d["column"],
            end_line=d["end_line"],
            end_column=d["end_column"],
            symbol=d.get("symbol"),
            help=d.get("help"),
            notes=tuple(d.get("notes", ())),
            _rendered=d.get("rendered", ""),
        )


def _diagnostics(ds: Sequence[Mapping[str, Any]] | None) -> tuple[Diagnostic, ...]:
    return tuple(Diagnostic._from_native(d) for d in ds or ())


@dataclass(frozen=True)
class Report:
    """The checker's verdict: `ok` is "no errors" (warnings allowed; under `val_compat` every
    diagnostic is an error, as VAL counts them)."""

    ok: bool
    diagnostics: tuple[Diagnostic, ...]

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == "error")

    @property
    def warnings(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == "warning")

    def render(self) -> str:
        """Every diagnostic, rustc-style."""
        return "".join(d.render() for d in self.diagnostics)

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Report:
        return cls(ok=d["ok"], diagnostics=_diagnostics(d["diagnostics"]))


@dataclass(frozen=True)
class Plan(Sequence[Action]):
    """A plan: a sequence of `Action`s, its `cost` and the planner's `stats` (times in ms,
    state counts; the keys of `vilain plan --json`)."""

    actions: tuple[Action, ...]
    cost: int
    unit_cost: bool = True
    stats: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @overload
    def __getitem__(self, i: int) -> Action: ...
    @overload
    def __getitem__(self, i: slice) -> Sequence[Action]: ...
    def __getitem__(self, i: int | slice) -> Action | Sequence[Action]:
        return self.actions[i]

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[Action]:
        return iter(self.actions)

    def to_ipc(self) -> str:
        """IPC format: one `(action arg ...)` per line, then `; cost = N (unit cost)` (or
        `general cost`): the text `vilain plan --plan-file` writes. Built from `actions` and
        `cost`, so a plan made or changed in Python (`dataclasses.replace`) says what it holds."""
        kind = "unit cost" if self.unit_cost else "general cost"
        return "".join(f"{a}\n" for a in self.actions) + f"; cost = {self.cost} ({kind})\n"

    @classmethod
    def _from_native(cls, plan: Mapping[str, Any], stats: Mapping[str, Any] | None = None) -> Plan:
        if "actions" in plan:
            # `vilain.plan`'s own result: the tuple of Actions, built natively (equal steps are
            # one immutable object).
            actions = plan["actions"]
        else:  # a plan inside an interpreter result (JSON): one dict per step
            actions = tuple(Action(s["action"], tuple(s["args"])) for s in plan["steps"])
        return cls(
            actions=actions,
            cost=plan["cost"],
            unit_cost=plan["unit_cost"],
            stats=dict(stats or {}),
        )


@dataclass(frozen=True)
class Explanation:
    """Why a problem has no plan: a summary in problem terms and one reason per unreachable
    goal atom. `kind` is `goal-unreachable` or `exhausted`."""

    kind: str
    summary: str
    reasons: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "\n  ".join((self.summary, *self.reasons))

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Explanation:
        kind = d.get("kind", "")
        # A kind with data serializes as {"exhausted": {"states": N}}.
        name = next(iter(kind)) if isinstance(kind, Mapping) else str(kind)
        return cls(kind=name, summary=d.get("summary", ""), reasons=tuple(d.get("reasons", ())))


@dataclass(frozen=True)
class Failure:
    """The first thing that fails in a plan: its 1-based `step` (`None` when only the goal
    fails), the step as written, the deciding atoms, and a diagnostic located in the plan."""

    code: str
    step: int | None
    step_text: str | None
    message: str
    atoms: tuple[str, ...]
    diagnostic: Diagnostic

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class Validation:
    """The validator's verdict on a plan."""

    valid: bool
    cost: float
    steps_executed: int
    failure: Failure | None
    diagnostics: tuple[Diagnostic, ...] = ()

    def __bool__(self) -> bool:
        return self.valid

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Validation:
        f = d.get("failure")
        failure = None
        if f is not None:
            failure = Failure(
                code=f["code"],
                step=f.get("step"),
                step_text=f.get("step_text"),
                message=f["message"],
                atoms=tuple(f.get("atoms", ())),
                diagnostic=Diagnostic._from_native(f["diagnostic"]),
            )
        return cls(
            valid=d["valid"],
            cost=d["cost"],
            steps_executed=d["steps_executed"],
            failure=failure,
            diagnostics=_diagnostics(d.get("diagnostics")),
        )


@dataclass(frozen=True)
class Disagreement:
    """Where the LLM's initial state disagrees with what the scene's boxes show (the knowledge
    file's geometric `[init]` rules): `side` is `only-other` (the LLM wrote `atom`, the boxes do
    not show it; `line` and `column` locate it in the init as it stands in P) or
    `only-geometry` (the boxes show it, the LLM left it out; no location). `message` is in the
    scene's terms, as the corrective re-prompt gives it to the model."""

    atom: str
    side: Literal["only-other", "only-geometry"]
    line: int | None
    column: int | None
    message: str

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Disagreement:
        return cls(
            atom=d["atom"], side=d["side"], line=d.get("line"), column=d.get("column"), message=d["message"]
        )


@dataclass(frozen=True)
class Provenance:
    """Which source made a part of P (`objects`, `init`, `goal`): `knowledge rules`,
    `geometry`, `llm`, `pattern: ...`; `details` per atom or clause."""

    part: str
    source: str
    details: tuple[str, ...] = ()

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> Provenance:
        return cls(part=d["part"], source=d["estimator"], details=tuple(d.get("details", ())))

    def __str__(self) -> str:
        return f"{self.part}: {self.source}"


@dataclass(frozen=True)
class SceneObject:
    """A PDDL object of P and the box it came from: `detection` indexes the scene's
    detections (`None` for a fixed object of the knowledge file), `box` is that detection's
    pixel `[x1, y1, x2, y2]`."""

    name: str
    type: str | None
    detection: int | None
    box: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class PlanCheck:
    """The independent validator's verdict on the interpreter's plan."""

    valid: bool
    message: str = ""


@dataclass(frozen=True)
class Interpretation:
    """What the interpreter made of an instruction: the final problem P, its verdict, its plan
    when solved and the validator's verdict on it, the last feedback (diagnostics or
    explanation; empty when solved), which source made each part, the objects with the boxes
    they came from, and the full trace (every prompt, answer, attempt, timing and token count)
    as plain data. The same for every configuration, with an LLM or without."""

    problem: str
    verdict: Verdict
    plan: Plan | None
    feedback: str
    trace: Mapping[str, Any] = field(repr=False, compare=False)
    # The final P's disagreements with the boxes (each attempt's are in `trace["attempts"]`).
    disagreements: tuple[Disagreement, ...] = ()
    validation: PlanCheck | None = None
    provenance: tuple[Provenance, ...] = ()
    warnings: tuple[str, ...] = ()
    objects: tuple[SceneObject, ...] = ()
    timings: Mapping[str, float] = field(default_factory=dict, repr=False, compare=False)
    # The detections the objects were made from (the scene as dicts), for drawing.
    detections: tuple[Mapping[str, Any], ...] = field(default=(), repr=False, compare=False)

    @property
    def solved(self) -> bool:
        return self.verdict == "solved"

    @property
    def valid(self) -> bool:
        """Solved, and the validator accepts the plan."""
        return self.solved and self.validation is not None and self.validation.valid

    @classmethod
    def _from_native(cls, d: Mapping[str, Any], detections: Sequence[Mapping[str, Any]] = ()) -> Interpretation:
        plan = d.get("plan")
        trace = d.get("trace", {})
        v = d.get("validation")

        def box(i: int | None) -> tuple[float, float, float, float] | None:
            if i is None or i >= len(detections):
                return None
            x1, y1, x2, y2 = detections[i]["bbox"]
            return (float(x1), float(y1), float(x2), float(y2))

        objects = tuple(
            SceneObject(o["name"], o.get("ty"), o.get("detection"), box(o.get("detection")))
            for o in trace.get("objects", {}).get("objects", ())
        )
        return cls(
            problem=d["problem"],
            verdict=d["verdict"],
            plan=Plan._from_native(plan) if plan is not None else None,
            feedback=d.get("feedback", ""),
            trace=trace,
            disagreements=tuple(Disagreement._from_native(x) for x in d.get("disagreements", ())),
            validation=PlanCheck(bool(v["valid"]), v.get("message", "")) if v is not None else None,
            provenance=tuple(Provenance._from_native(p) for p in trace.get("provenance", ())),
            warnings=tuple(trace.get("warnings", ())),
            objects=objects,
            timings=dict(d.get("timings", {})),
            detections=tuple(detections),
        )
