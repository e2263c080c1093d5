"""The API on all 30 ProDG problems: check, plan and validate, and the plans the Rust CLI gives."""

from __future__ import annotations

import dataclasses
import json
import subprocess
from pathlib import Path

import pytest
import vilain
from conftest import PRODG, prodg_problems


def files(domain: str, n: int) -> tuple[Path, Path]:
    return PRODG / domain / "domain.pddl", PRODG / domain / "problems" / f"problem{n}.pddl"


@pytest.mark.parametrize(("domain", "n"), prodg_problems())
def test_check_plan_validate(domain: str, n: int) -> None:
    d, p = files(domain, n)
    report = vilain.check(d, p)
    assert report.ok, report.render()
    assert report.errors == ()

    plan = vilain.plan(d, p)
    assert len(plan) > 0
    assert plan.cost == len(plan), "ProDG domains are unit-cost"
    assert all(isinstance(a, vilain.Action) and a.name for a in plan)
    assert plan.stats["total_ms"] >= plan.stats["parse_ms"] >= 0
    # The parsed objects, the texts and the paths are the same inputs.
    dom, prob = vilain.Domain(d), vilain.Problem(p)
    assert vilain.plan(dom, prob) == plan
    assert vilain.plan(d.read_text(), p.read_text()) == plan

    verdict = vilain.validate(dom, prob, plan)
    assert verdict.valid and verdict.failure is None, verdict
    assert verdict.cost == plan.cost and verdict.steps_executed == len(plan)
    assert vilain.validate(d, p, plan.to_ipc()).valid

    # Dropping the last step breaks it, and the validator says where.
    cut = "\n".join(str(a) for a in plan.actions[:-1])
    broken = vilain.validate(d, p, cut)
    assert not broken.valid and broken.failure is not None
    assert broken.failure.code == "goal-not-reached" and broken.failure.atoms


@pytest.mark.parametrize(("domain", "n"), prodg_problems())
def test_plans_are_the_clis(domain: str, n: int, rust_vilain: Path) -> None:
    d, p = files(domain, n)
    out = subprocess.run(
        [str(rust_vilain), "plan", str(d), str(p), "--json"], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0, out.stderr
    cli = json.loads(out.stdout)["outcome"]
    assert cli["status"] == "solved"
    plan = vilain.plan(d, p)
    assert [(a.name, a.args) for a in plan] == [(s["action"], tuple(s["args"])) for s in cli["steps"]]
    assert plan.cost == cli["cost"]


@pytest.mark.parametrize(("domain", "n"), prodg_problems())
def test_to_ipc_is_the_clis_plan_file(domain: str, n: int, rust_vilain: Path, tmp_path: Path) -> None:
    d, p = files(domain, n)
    written = tmp_path / "plan.ipc"
    out = subprocess.run(
        [str(rust_vilain), "plan", str(d), str(p), "--plan-file", str(written)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert vilain.plan(d, p).to_ipc() == written.read_text()


def test_a_changed_plan_validates_as_what_it_holds() -> None:
    d, p = files("cooking", 1)
    plan = vilain.plan(d, p)
    cut = dataclasses.replace(plan, actions=plan.actions[:-1], cost=plan.cost - 1)
    assert cut.to_ipc().count("\n") == len(plan)  # the steps left and the cost line
    verdict = vilain.validate(d, p, cut)
    assert not verdict.valid and verdict.failure is not None
    assert verdict.failure.code == "goal-not-reached"


def test_a_plan_built_in_python_validates_its_actions() -> None:
    d, p = files("cooking", 1)
    planned = vilain.plan(d, p)
    built = vilain.Plan(actions=tuple(vilain.Action(a.name, a.args) for a in planned), cost=len(planned))
    assert built.to_ipc() == planned.to_ipc()
    verdict = vilain.validate(d, p, built)
    assert verdict.valid and verdict.steps_executed == len(planned), verdict
    # One step short of it is not valid (an empty plan would be a different failure).
    short = vilain.Plan(actions=built.actions[1:], cost=len(planned) - 1)
    verdict = vilain.validate(d, p, short)
    assert not verdict.valid and verdict.steps_executed == 0
