"""vilain: a robot instruction and a camera image in, a checked PDDL problem, a plan and its
proof out (a reimplementation of ViLaIn, Shirai et al., ICRA 2024).

The checker, planner, validator and interpreter are Rust (`vilain._vilain`); this package
gives them typed Python results and one exception hierarchy:

>>> import vilain
>>> plan = vilain.plan(pathlib.Path("domain.pddl"), pathlib.Path("problem.pddl"))  # doctest: +SKIP
>>> [str(a) for a in plan], plan.cost  # doctest: +SKIP
"""

import atexit

from vilain import _vilain
from vilain._api import (
    DomainLike,
    GoalFrom,
    Heuristic,
    ImageLike,
    InitFrom,
    Interpreter,
    PlanLike,
    ProblemLike,
    SceneLike,
    Search,
    check,
    plan,
    validate,
)
from vilain._types import (
    Diagnostic,
    Disagreement,
    Explanation,
    Failure,
    Interpretation,
    Plan,
    PlanCheck,
    Provenance,
    Report,
    SceneObject,
    Severity,
    Validation,
    Verdict,
)
from vilain._vilain import LLM, Action, Domain, Knowledge, Problem, Scene, __version__
from vilain.errors import (
    CheckError,
    ConfigError,
    Error,
    FileError,
    InstructionError,
    KnowledgeError,
    LimitReached,
    LlmError,
    ParseError,
    SceneError,
    Unsolvable,
)

# No tokio thread may enter Python once it finalizes (crates/vilain-py/src/runtime.rs): this
# hook waits for those inside to leave and keeps the others out.
atexit.register(_vilain._settle)

__all__ = [
    "LLM",
    "Action",
    "CheckError",
    "ConfigError",
    "Diagnostic",
    "Disagreement",
    "Domain",
    "DomainLike",
    "Error",
    "Explanation",
    "Failure",
    "FileError",
    "GoalFrom",
    "Heuristic",
    "ImageLike",
    "InitFrom",
    "InstructionError",
    "Interpretation",
    "Interpreter",
    "Knowledge",
    "KnowledgeError",
    "LimitReached",
    "LlmError",
    "ParseError",
    "Plan",
    "PlanCheck",
    "PlanLike",
    "Problem",
    "ProblemLike",
    "Provenance",
    "Report",
    "Scene",
    "SceneError",
    "SceneLike",
    "SceneObject",
    "Search",
    "Severity",
    "Unsolvable",
    "Validation",
    "Verdict",
    "__version__",
    "check",
    "plan",
    "validate",
]
