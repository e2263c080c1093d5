"""What `pip install` put in the environment: the wheel, with both packages and the command."""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path

import vilain
from conftest import ROOT
from prereq import need


def test_the_installed_wheel_is_under_test() -> None:
    need(bool(os.environ.get("VILAIN_EXPECT_WHEEL")), "VILAIN_EXPECT_WHEEL is unset (scripts/test.sh sets it)")
    here = Path(vilain.__file__).resolve()
    assert ROOT / "python" not in here.parents, f"testing the checkout ({here}), not the installed wheel"
    assert (here.parent / "py.typed").is_file() and (here.parent / "_vilain.pyi").is_file()
    assert (Path(sys.executable).parent / "vilain").is_file(), "the console script"
    if (ROOT / "python" / "vilain" / "models" / "__init__.py").is_file():
        models = importlib.import_module("vilain.models")  # shipped in the same wheel
        assert ROOT / "python" not in Path(str(models.__file__)).resolve().parents


def test_version() -> None:
    assert vilain.__version__.count(".") == 2
