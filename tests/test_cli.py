"""The wheel's `vilain` command is the Rust CLI: same exit codes and output on the fixtures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import FIXTURES, PRODG

COOKING = PRODG / "cooking"
HANOI = PRODG / "hanoi"


def fixture_args() -> list[list[str]]:
    """`check` on every checker fixture (problems against their domain), text and JSON."""
    out = []
    for f in sorted(FIXTURES.glob("*.pddl")):
        if f.name.startswith("_"):
            continue
        head = f.read_bytes()[:200].decode("utf-8", "replace")
        args = ["check", str(FIXTURES / "_domain.pddl"), str(f)] if "; domain:" in head else ["check", str(f)]
        out += [[*args, "--color", "never"], [*args, "--json"]]
    return out


def other_args(tmp: Path) -> list[list[str]]:
    unsolvable = tmp / "unsolvable.pddl"
    unsolvable.write_text(
        "(define (problem t) (:domain cooking) (:objects tomato - vegetable counter - location a_bot - robot)"
        " (:init (available tomato) (is-whole tomato) (at tomato counter) (free a_bot))"
        " (:goal (is-sliced tomato)))"
    )
    good_plan, bad_plan = tmp / "good.plan", tmp / "bad.plan"
    good_plan.write_text(
        "(pick a_bot cucumber counter)\n(place a_bot cucumber cutting_board)\n"
        "(slice b_bot cucumber knife cutting_board)\n(pick a_bot cucumber cutting_board)\n"
        "(place a_bot cucumber bowl)\n"
    )
    bad_plan.write_text("(slice b_bot cucumber knife cutting_board)\n")
    d, p1 = str(COOKING / "domain.pddl"), str(COOKING / "problems" / "problem1.pddl")
    hd, h10 = str(HANOI / "domain.pddl"), str(HANOI / "problems" / "problem10.pddl")
    return [
        [],
        ["--version"],
        ["--help"],
        ["plan", "--help"],
        ["frobnicate"],
        ["plan", d],
        ["plan", d, p1],
        ["plan", d, p1, "--search", "astar"],
        ["plan", d, str(unsolvable)],
        ["plan", d, str(unsolvable), "--json"],
        ["plan", hd, h10, "--max-states", "5", "--no-prepass"],
        ["plan", d, str(tmp / "missing.pddl")],
        ["plan", str(tmp), p1],
        ["check", d, p1, "--val-compat"],
        ["validate", d, p1, str(good_plan)],
        ["validate", d, p1, str(bad_plan), "--color", "never"],
        ["validate", d, p1, str(bad_plan), "--json"],
        ["interpret", "--domain", d, "--knowledge", "knowledge/cooking.toml", "--instruction", "x",
         "--detections", str(COOKING / "annotated_bboxes" / "problem1.json")],
    ]  # fmt: skip


def stable(text: str) -> str:
    """Output without the timing lines and fields, which differ run to run."""
    import re

    lines = [ln for ln in text.splitlines() if not ln.startswith(("; time:", "; task:"))]
    return re.sub(r'"[a-z_]*(_ms|_per_s)":[0-9.e+-]+', "T", "\n".join(lines))


def run(cmd: list[str], args: list[str]) -> subprocess.CompletedProcess[str]:
    root = Path(__file__).resolve().parent.parent
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=root, check=False, timeout=120)


def compare(rust: Path, wheel: list[str], args: list[str]) -> int:
    a, b = run([str(rust)], args), run(wheel, args)
    assert b.returncode == a.returncode, f"{args}: rust {a.returncode}, wheel {b.returncode}\n{b.stderr}"
    assert stable(b.stdout) == stable(a.stdout), args
    assert stable(b.stderr) == stable(a.stderr), args
    return a.returncode


def test_fixtures_give_the_same_exit_codes_and_output(rust_vilain: Path, wheel_vilain: list[str]) -> None:
    codes = {compare(rust_vilain, wheel_vilain, args) for args in fixture_args()}
    assert codes == {0, 1}, "the fixtures include clean and broken inputs"


def test_other_commands(rust_vilain: Path, wheel_vilain: list[str], tmp_path: Path) -> None:
    codes = [compare(rust_vilain, wheel_vilain, args) for args in other_args(tmp_path)]
    assert {0, 1, 2, 11, 12} <= set(codes), codes


@pytest.mark.parametrize("args", [["--version"], ["plan"], ["check", str(COOKING / "domain.pddl")]])
def test_python_dash_m_is_the_same_command(rust_vilain: Path, args: list[str]) -> None:
    compare(rust_vilain, [sys.executable, "-m", "vilain"], args)


def test_main_returns_the_status_in_process(capfd: pytest.CaptureFixture[str]) -> None:
    from vilain._cli import main

    assert main(["check", str(COOKING / "domain.pddl")]) == 0
    assert main(["plan", str(COOKING / "domain.pddl")]) == 2
    assert "Usage" in capfd.readouterr().err


def run_into_closed_pipe(cmd: list[str]) -> subprocess.CompletedProcess[str]:
    """`cmd` with its stdout a pipe whose reader is gone, as in `vilain plan ... | head -0`."""

    r, w = os.pipe()
    os.close(r)
    try:
        return subprocess.run(cmd, stdout=w, stderr=subprocess.PIPE, text=True, check=False, timeout=120)
    finally:
        os.close(w)


def test_a_closed_pipe_ends_the_command_as_it_ends_the_binary(rust_vilain: Path, wheel_vilain: list[str]) -> None:
    args = ["plan", str(COOKING / "domain.pddl"), str(COOKING / "problems" / "problem1.pddl")]
    rust, wheel = run_into_closed_pipe([str(rust_vilain), *args]), run_into_closed_pipe([*wheel_vilain, *args])
    assert rust.returncode == wheel.returncode == -13, (rust.returncode, wheel.returncode, wheel.stderr)


def test_a_closed_pipe_in_process_is_the_output_status_not_a_panic() -> None:
    # In-process `main` keeps Python's SIGPIPE handling (ignored), so the write fails with EPIPE:
    # the CLI never panics on output; it ends quietly, as Unix tools do, with status 4
    # (output failed) returned to the host.
    args = ["plan", str(COOKING / "domain.pddl"), str(COOKING / "problems" / "problem1.pddl")]
    code = f"import sys; from vilain._cli import main; sys.exit(main({args!r}))"
    out = run_into_closed_pipe([sys.executable, "-c", code])
    assert out.returncode == 4, (out.returncode, out.stderr)
    assert "PanicException" not in out.stderr and out.stderr == ""


def test_the_wheel_command_points_vilain_python_at_its_own_interpreter() -> None:
    # `vilain interpret --image` runs `$VILAIN_PYTHON -m vilain.models detect`: the wheel's own
    # environment unless the user chose another interpreter.
    code = "import os, sys; from vilain._cli import main; main(['--version']); print(os.environ['VILAIN_PYTHON'])"
    env = {k: v for k, v in os.environ.items() if k != "VILAIN_PYTHON"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.splitlines()[-1] == sys.executable
    env["VILAIN_PYTHON"] = "/opt/other/python"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.splitlines()[-1] == "/opt/other/python"
