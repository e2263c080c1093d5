"""Image + instruction -> validated plan in one Python call, with nothing configured: the offline
`vilain.Interpreter` on all 30 ProDG camera images through its default detector (ColorDetector,
the `vision` extra only), checked against `vilain interpret --image --offline` (the Rust CLI and
its detector worker) image by image, and the README's five-line main job."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import prodg
import vilain
from vilain.models import draw

ROOT = prodg.ROOT
CASES = [(d, n) for d in ("cooking", "blocksworld", "hanoi") for n in range(1, 11)]
INTERPRETERS: dict[str, vilain.Interpreter] = {}


def interpreter(domain: str) -> vilain.Interpreter:
    # One per domain for the whole module: the detector and the checked domain stay loaded.
    if domain not in INTERPRETERS:
        INTERPRETERS[domain] = vilain.Interpreter(
            ROOT / "data" / "prodg" / domain / "domain.pddl", ROOT / "knowledge" / f"{domain}.toml"
        )
    return INTERPRETERS[domain]


@pytest.mark.parametrize(("domain", "n"), CASES)
def test_an_image_gives_the_clis_interpretation(rust_vilain: Path, domain: str, n: int) -> None:
    d = ROOT / "data" / "prodg" / domain
    image, instruction = prodg.image_path(domain, n), (d / "instructions" / f"problem{n}.txt").read_text().strip()
    r = subprocess.run(
        [
            str(rust_vilain),
            *("interpret", "--offline", "--json", "--image", str(image), "--instruction", instruction),
            *("--domain", str(d / "domain.pddl"), "--knowledge", str(ROOT / "knowledge" / f"{domain}.toml")),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**__import__("os").environ, "VILAIN_PYTHON": sys.executable},
    )
    try:
        out = interpreter(domain).interpret(image, instruction)
    except vilain.InstructionError as e:
        # The grammar refuses what the boxes do not show (cooking's objects, which ColorDetector
        # does not find): a typed refusal, the CLI's too (exit 1, the same code on stderr).
        assert r.returncode == 1 and f"error[{e.code}]" in r.stderr, (e, r.stderr)
        return
    assert r.returncode in (0, 11, 12), r.stderr
    js = json.loads(r.stdout)
    assert (out.problem, out.verdict) == (js["problem"], js["verdict"])
    assert (out.plan.to_ipc() if out.plan else None) == js["plan"]
    if out.solved:
        assert out.validation is not None and out.validation.valid, out.validation
    # Which box became which object: each named object's box is a detection of the scene.
    boxes = [tuple(float(v) for v in det["bbox"]) for det in out.detections]
    assert all(o.box in boxes for o in out.objects if o.detection is not None)
    assert isinstance(out.provenance[1], vilain.Provenance)


MAIN_JOB = """\
import vilain
from pathlib import Path
interp = vilain.Interpreter(Path("data/prodg/hanoi/domain.pddl"), Path("knowledge/hanoi.toml"))
out = interp.interpret("data/prodg/hanoi/observations/problem4.jpg", "Move all disks to the rightmost peg")
print(out.verdict, out.valid, out.plan.to_ipc())
"""


def test_the_readmes_python_main_job() -> None:
    # Five lines, nothing configured: the README shows exactly these, and they run from the
    # repository root as a user would run them (a fresh interpreter).
    assert f"```python\n{MAIN_JOB}```" in (ROOT / "README.md").read_text()
    r = subprocess.run([sys.executable, "-c", MAIN_JOB], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("solved True ") and "(move" in r.stdout


def test_draw_marks_every_named_box() -> None:
    image = prodg.image_path("hanoi", 4)
    out = interpreter("hanoi").interpret(image, "Move all disks to the rightmost peg")
    drawn = draw(image, out)
    plain = vilain.models.load_rgb(image)
    assert drawn.shape == plain.shape and drawn.dtype == np.uint8
    for o in out.objects:
        assert o.box is not None
        x1, y1, _, y2 = (round(v) for v in o.box)
        # The box's outline is painted over: its left edge differs from the photo there.
        assert (drawn[y1:y2, x1] != plain[y1:y2, x1]).any(), o.name
