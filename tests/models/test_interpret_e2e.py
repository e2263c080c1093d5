"""What the interpreter needs, through the Rust core (the `vilain` binary, found as VILAIN_BIN
or target/{release,debug}/vilain; skips without it outside CI): ColorDetector's boxes
give the ground truth's `(:objects ...)` by the knowledge rules, and what each block or disk rests
on equals the ground truth's `on`/`ontable` facts, on >= 18 of the 20 problems. And one run end to
end: image -> `python -m vilain.models detect` -> `vilain interpret` -> a solved, planned problem,
against a Chat Completions server on 127.0.0.1."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import core
import prodg
from mock_llm import MockLlm, init_then_goal
from prereq import LLM_ENVIRONMENT
from test_color_detector import DETECTOR, phrases
from vilain.models import from_json


def test_objects_and_on_facts_through_the_core(tmp_path: Path, rust_vilain: Path) -> None:
    exe = rust_vilain
    objects_right, on_right, wrong = 0, 0, []
    for domain, i in prodg.PROBLEMS:
        dets = DETECTOR.detect(str(prodg.image_path(domain, i)), phrases(domain))
        reading = core.interpret(exe, domain, i, dets, tmp_path)
        truth = prodg.truth_pddl(domain, i)
        objects_ok = reading.objects == prodg.truth_objects(truth)
        on_ok = len(reading.names) == len(dets) and prodg.on_facts(reading.names, dets) == prodg.truth_on_facts(truth)
        objects_right += objects_ok
        on_right += on_ok
        if not (objects_ok and on_ok):
            wrong.append(f"{domain}{i}")
    assert objects_right >= 18 and on_right >= 18, (objects_right, on_right, wrong)


def test_image_to_plan_end_to_end(tmp_path: Path, rust_vilain: Path) -> None:
    exe = str(rust_vilain)
    image = prodg.image_path("hanoi", 1)
    knowledge = prodg.ROOT / "knowledge" / "hanoi.toml"
    boxes = tmp_path / "detections.json"
    env = dict(os.environ)
    r = subprocess.run(
        [
            *[sys.executable, "-m", "vilain.models", "detect", "--image", str(image), "--knowledge", str(knowledge)],
            *["--detector", "color", "--out", str(boxes)],
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert len(from_json(boxes.read_text())) == 6
    init, goal = core.sections(prodg.truth_pddl("hanoi", 1))
    with MockLlm(handler=init_then_goal(init, goal)) as llm:
        args = [exe, "interpret", "--domain", str(prodg.DATA / "hanoi" / "domain.pddl"), "--knowledge", str(knowledge)]
        args += [
            "--detections",
            str(boxes),
            "--instruction",
            (prodg.DATA / "hanoi" / "instructions" / "problem1.txt").read_text(),
        ]
        # The mock answers only the two first questions. ColorDetector swaps the widths of hanoi
        # 1's pink and blue disks (BENCHMARKS.md), so the geometric cross-check would send the
        # mock's right init back for repair: these tests are about image -> boxes -> problem.
        args += ["--llm-url", llm.base_url, "--model", "mock", "--json", "--exclude-example", "problem1"]
        args += ["--init-from", "llm-only"]
        out = subprocess.run(args, capture_output=True, text=True, timeout=120, cwd=prodg.ROOT)
        assert llm.requests, "the interpreter asked the LLM"
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["verdict"] == "solved" and "(move" in doc["plan"]
    assert prodg.truth_objects(doc["problem"]) == prodg.truth_objects(prodg.truth_pddl("hanoi", 1))


def test_interpret_image_in_one_step(tmp_path: Path, rust_vilain: Path) -> None:
    """`vilain interpret --image IMG --detector color --out DIR`: the Rust side runs
    `python -m vilain.models detect` and writes the detections it used into DIR."""
    exe = str(rust_vilain)
    init, goal = core.sections(prodg.truth_pddl("hanoi", 1))
    out_dir = tmp_path / "run"
    # The binary runs the detector with VILAIN_PYTHON (the wheel's command sets it to its own
    # interpreter); here it is this test's interpreter, which has the models installed.
    env = dict(os.environ, VILAIN_PYTHON=sys.executable)
    with MockLlm(handler=init_then_goal(init, goal)) as llm:
        args = [exe, "interpret", "--domain", str(prodg.DATA / "hanoi" / "domain.pddl")]
        args += ["--knowledge", str(prodg.ROOT / "knowledge" / "hanoi.toml")]
        args += ["--image", str(prodg.image_path("hanoi", 1)), "--detector", "color", "--out", str(out_dir)]
        args += ["--instruction", (prodg.DATA / "hanoi" / "instructions" / "problem1.txt").read_text()]
        # The mock answers only the two first questions. ColorDetector swaps the widths of hanoi
        # 1's pink and blue disks (BENCHMARKS.md), so the geometric cross-check would send the
        # mock's right init back for repair: these tests are about image -> boxes -> problem.
        args += ["--llm-url", llm.base_url, "--model", "mock", "--json", "--exclude-example", "problem1"]
        args += ["--init-from", "llm-only"]
        r = subprocess.run(args, capture_output=True, text=True, timeout=180, cwd=prodg.ROOT, env=env)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["verdict"] == "solved"
    written = list(out_dir.glob("*detections*.json"))
    assert written and len(from_json(written[0].read_text())) == 6


def test_no_llm_configuration_of_the_developer_reaches_these_tests() -> None:
    # The autouse fixture of tests/support/prereq.py (imported by this folder's conftest): with
    # OPENAI_API_KEY or VILAIN_LLM_CACHE set in the shell, the `vilain` runs above would send the
    # key to the mock or answer from the developer's cache.
    leaked = [k for k in LLM_ENVIRONMENT if k in os.environ]
    assert leaked == []
