"""`vilain.Action`, the one result class made natively: it must behave as the frozen dataclass it
replaced (fields, equality, hashing, repr, pickling, `__match_args__`) and refuse bad arguments
by name."""

from __future__ import annotations

import copy
import pickle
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
