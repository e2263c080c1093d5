"""Tests of vilain.models (python/vilain/models), imported from the installed wheel: the package
lives inside `vilain`, whose checkout copy has no native module (scripts/test.sh, or `maturin
develop`, installs it). A missing prerequisite (a model, the Rust `vilain` binary) skips outside
CI and fails in CI (`prereq.need`, shared with tests/ through tests/support)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "support"))

# Imported for pytest to register the fixtures here: the autouse one keeps a developer's
# OPENAI_* / VILAIN_LLM_CACHE* out of every test and of the `vilain` processes they start.
from prereq import _no_llm_environment, rust_vilain  # noqa: E402, F401
