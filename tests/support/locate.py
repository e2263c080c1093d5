"""Where the checkout and the Rust `vilain` binary are: for the tests and for bench/ scripts
(no pytest here)."""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def vilain_binary() -> Path | None:
    """The Rust `vilain` binary: $VILAIN_BIN, else target/{release,debug}/vilain. Never PATH,
    where the wheel's console script of the same name may be."""
    candidates = [os.environ.get("VILAIN_BIN", ""), ROOT / "target" / "release" / "vilain"]
    candidates.append(ROOT / "target" / "debug" / "vilain")
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    return None
