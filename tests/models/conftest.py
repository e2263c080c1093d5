"""Tests of python/vilain_models. They import the package from python/ (no install needed) and
never need the `vilain` bindings unless they say so; those skip outside CI and fail in CI, the
project rule for a missing prerequisite (`prereq.need`, shared with tests/ through tests/support)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
# Appended, not prepended: an installed wheel (scripts/test.sh) wins over the checkout, whose
# `vilain` has no native module; without an install, python/ is found last.
sys.path.append(str(HERE.parents[1] / "python"))
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "support"))

# Imported for pytest to register the fixtures here: the autouse one keeps a developer's
# OPENAI_* / VILAIN_LLM_CACHE* out of every test and of the `vilain` processes they start.
from prereq import _no_llm_environment, rust_vilain  # noqa: E402, F401
