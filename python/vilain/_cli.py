"""The `vilain` console script: the Rust CLI itself, run through the bindings."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Sequence

from vilain import _vilain


def main(argv: Sequence[str] | None = None) -> int:
    """Runs `vilain` on `argv` (default: `sys.argv[1:]`) and returns its exit status.

    Same flags, output and exit codes as the Rust binary: it is the same code
    (`vilain_cli::run_code`), called with the GIL released.
    """
    args = sys.argv[1:] if argv is None else list(argv)
    # `vilain interpret --image` runs `$VILAIN_PYTHON -m vilain.models detect`: by default the
    # interpreter of this environment, where the wheel put vilain.models and its models.
    os.environ.setdefault("VILAIN_PYTHON", sys.executable)
    # Python's buffered output first: the Rust side writes to the same descriptors.
    sys.stdout.flush()
    sys.stderr.flush()
    return _vilain.run_cli(["vilain", *args])


def console() -> int:
    """The `vilain` command and `python -m vilain`: `main` with the signal dispositions the Rust
    binary has, so that `vilain plan ... | head` ends quietly on SIGPIPE and Ctrl-C stops a long
    search at once (Python's own handlers would wait for the GIL)."""
    for name in ("SIGPIPE", "SIGINT"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_DFL)
    return main()
