"""Tests of python/vilain_models. They import the package from python/ (no install needed) and
never need the `vilain` bindings unless they say so; those skip outside CI and fail in CI, the
project rule for a missing prerequisite."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
# Appended, not prepended: an installed wheel (scripts/test.sh) wins over the checkout, whose
# `vilain` has no native module; without an install, python/ is found last.
sys.path.append(str(HERE.parents[1] / "python"))
sys.path.insert(0, str(HERE))


def require(condition: bool, why: str) -> None:
    """Skip (outside CI) or fail (CI set) when a prerequisite is missing."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"prerequisite missing in CI: {why}")
    pytest.skip(why)
