"""The typing contract: `mypy --strict` on a usage file, and stubtest on the native stubs."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

from prereq import need

HERE = Path(__file__).resolve().parent


def mypy(*args: str) -> subprocess.CompletedProcess[str]:
    need(importlib.util.find_spec("mypy") is not None, "mypy is not installed in this environment")
    # Run outside the checkout, so that the installed package (with py.typed) is what is checked.
    return subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, cwd=HERE.parent / "target", check=False
    )


def test_mypy_strict_accepts_the_usage_file() -> None:
    out = mypy("mypy", "--strict", "--no-incremental", str(HERE / "typing_usage.py"))
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_strict_rejects_a_wrong_use(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("import vilain\nplan: vilain.Plan = vilain.check('(define)')\nvilain.plan(1, 2)\n")
    out = mypy("mypy", "--strict", "--no-incremental", str(bad))
    assert out.returncode == 1 and "incompatible type" in out.stdout.lower(), out.stdout


def test_stubtest_finds_the_stubs_in_line_with_the_module() -> None:
    out = mypy("mypy.stubtest", "vilain._vilain")
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_strict_rejects_what_the_native_module_rejects(tmp_path: Path) -> None:
    # Each raises TypeError at runtime: a mapping that is not a dict, a bare str as argv (its
    # characters), and a Scene made without from_detections / from_json / load.
    bad = tmp_path / "bad_native.py"
    bad.write_text(
        "from types import MappingProxyType\n"
        "import vilain\n"
        "from vilain import _vilain\n"
        'vilain.Scene.from_detections([MappingProxyType({"phrase": "a", "bbox": [0, 0, 1, 1]})])\n'
        '_vilain.run_cli("vilain check")\n'
        "scene: vilain.Scene = vilain.Scene()\n"
    )
    out = mypy("mypy", "--strict", "--no-incremental", str(bad))
    lines = {int(line.split(":")[1]) for line in out.stdout.splitlines() if ": error:" in line}
    assert lines == {4, 5, 6}, out.stdout
