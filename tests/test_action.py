"""`vilain.Action`, the one result class made natively: it keeps what the frozen dataclass it
replaced gave (fields, equality, hashing, repr, pickling, `__match_args__`, weak references),
adds `__replace__`, and refuses bad arguments by name. It is not a dataclass (`dataclasses`
functions do not apply to it), which the last test pins down."""

from __future__ import annotations

import copy
import dataclasses
import pickle
import weakref
from typing import Any

import pytest
import vilain
from conftest import PRODG


def test_fields_str_and_repr() -> None:
    a = vilain.Action("move", ["d1", "peg1", "peg2"])  # any iterable of str, kept as a tuple
    assert a.name == "move" and a.args == ("d1", "peg1", "peg2")
    assert str(a) == "(move d1 peg1 peg2)"
    assert repr(a) == "Action(name='move', args=('d1', 'peg1', 'peg2'))"
    assert str(vilain.Action("noop", ())) == "(noop)"
    # Any str prints as given, a lone surrogate (from a file read with surrogateescape) included.
    assert str(vilain.Action("pick\udcff", ("x",))) == "(pick\udcff x)"


def test_equality_and_hash_are_by_value() -> None:
    a, b = vilain.Action("pick", ("x",)), vilain.Action("pick", iter(["x"]))
    assert a == b and not a != b and hash(a) == hash(b)
    assert a != vilain.Action("pick", ("y",)) and a != vilain.Action("put", ("x",))
    assert a != ("pick", ("x",)), "not equal to a tuple of the same fields"
    assert len({a, b, vilain.Action("pick", ("y",))}) == 2
    with pytest.raises(TypeError):
        _ = a < b  # type: ignore[operator]


def test_immutable() -> None:
    a = vilain.Action("pick", ("x",))
    with pytest.raises(AttributeError):
        a.name = "put"  # type: ignore[misc]


@pytest.mark.parametrize("clone", [lambda a: pickle.loads(pickle.dumps(a)), copy.copy, copy.deepcopy])
def test_pickles_and_copies(clone: Any) -> None:
    a = vilain.Action("slice", ("carrot", "knife"))
    back = clone(a)
    assert back == a and type(back) is vilain.Action and back.args == ("carrot", "knife")


def test_weak_references_and_replace() -> None:
    a = vilain.Action("move", ("d1", "peg1", "peg2"))
    assert weakref.ref(a)() is a
    moved = a.__replace__(args=("d1", "peg1", "peg3"))  # what copy.replace calls (Python 3.13)
    assert moved == vilain.Action("move", ("d1", "peg1", "peg3")) and a.args[2] == "peg2"
    assert a.__replace__(name="lift").name == "lift" and a.__replace__() == a
    with pytest.raises(TypeError, match=r"^args: expected an iterable of str, got str"):
        a.__replace__(args="d1")


def test_not_a_dataclass() -> None:
    # Documented in the class: `dataclasses.replace(action)` and `asdict` do not apply; a Plan
    # (still a dataclass) holds Actions as they are.
    a = vilain.Action("pick", ("x",))
    assert not dataclasses.is_dataclass(a)
    plan = vilain.Plan(actions=(a,), cost=1)
    assert dataclasses.asdict(plan)["actions"] == (a,)


def test_matches_by_position() -> None:
    # What `case Action(name, args)` reads (a match statement does not parse on Python 3.9).
    assert vilain.Action.__match_args__ == ("name", "args")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((1, ()), "name: expected str, got int"),
        (("move", "d1"), "args: expected an iterable of str, got str"),
        (("move", ["d1", 2]), "args[1]: expected str, got int"),
        (("move", None), "args: expected an iterable of str, got NoneType"),
    ],
)
def test_bad_arguments_are_type_errors_that_name_the_parameter(args: tuple[Any, Any], message: str) -> None:
    with pytest.raises(TypeError, match=message.replace("[", r"\[").replace("]", r"\]")):
        vilain.Action(*args)


def test_a_long_plans_equal_steps_are_one_object() -> None:
    # 10-disk hanoi: 1023 steps of 59 distinct moves; the conversion makes one Action per
    # distinct step, so equal steps are the same (immutable) object.
    plan = vilain.plan(PRODG / "hanoi" / "domain.pddl", PRODG / "hanoi" / "problems" / "problem8.pddl")
    assert len(plan) == 1023
    first: dict[vilain.Action, vilain.Action] = {}
    assert all(first.setdefault(a, a) is a for a in plan)
    assert len(first) == len({id(a) for a in plan}) < 100
