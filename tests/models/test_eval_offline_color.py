"""`vilain eval --offline --boxes color` end to end: the real ColorDetector (this environment's
python, OpenCV) runs once per hanoi scene through the Rust core, its boxes are cached in
OUT/detections/, the offline chain writes the problems, and the scores the run reports are those
that `vilain score` gives on the problems it wrote and that its results.jsonl records."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import locate
import prodg
from prereq import need
from vilain_models import from_json


def test_offline_eval_on_color_boxes(tmp_path: Path) -> None:
    exe = locate.vilain_binary()
    need(exe is not None, "the vilain binary is not built (cargo build -p vilain-cli)")
    assert exe is not None
    out = tmp_path / "results"
    # The detector runs in this interpreter; python/ last, so an installed wheel wins.
    pythonpath = os.pathsep.join(p for p in (os.environ.get("PYTHONPATH"), str(prodg.ROOT / "python")) if p)
    env = dict(os.environ, VILAIN_PYTHON=sys.executable, PYTHONPATH=pythonpath)
    for k in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL"):
        env.pop(k, None)
    args = [exe, "eval", "--offline", "--boxes", "color", "--data", str(prodg.DATA), "--domain", "hanoi"]
    args += ["--knowledge", str(prodg.ROOT / "knowledge" / "hanoi.toml"), "--repeat", "1", "--json", "--out", str(out)]
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=600, cwd=prodg.ROOT)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["config"]["model"] == "offline"
    assert summary["config"]["boxes"] == "color"

    # One cached detections file per scene, in the format vilain_models writes.
    for i in range(1, 11):
        cached = out / "detections" / f"problem{i}.json"
        assert cached.is_file(), cached
        assert len(from_json(cached.read_text())) > 0, cached

    # The run's own records: one line per generation, and the scores `vilain score` gives.
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert sorted(rec["k"] for rec in records) == list(range(1, 11))
    steps = summary["steps"]
    assert [s["step"] for s in steps] == ["plain"]
    metrics = steps[0]["default"]["metrics"]
    score_args = [exe, "score", "--data", str(prodg.DATA), "--domain", "hanoi", "--repeat", "1", "--json"]
    score_args += ["--generated", str(out / "plain" / "problems")]
    scored = subprocess.run(score_args, capture_output=True, text=True, timeout=600)
    assert scored.returncode == 0, scored.stderr
    assert json.loads(scored.stdout)["metrics"] == metrics
    solved = sum(rec["verdict"] == "solved" for rec in records)
    assert metrics["counts"]["plan_ok"] == solved
    # Measured (BENCHMARKS.md): ColorDetector finds every disk and peg (R_syntax and R_part(O)
    # 1.0), but its pink and blue disks come out near-equal in width (problems 5, 6, 7: no
    # `smaller` between them, unsolvable) or reversed (1, 2, 8): R_plan 0.7. A floor, so that a
    # better detector passes and a worse one fails.
    assert metrics["r_syntax"] == 1.0 and metrics["r_part_objects"] == 1.0, metrics
    assert metrics["r_plan"] >= 0.7, metrics

    # A rerun resumes with everything done and detects nothing again.
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "detections").iterdir()}
    again = subprocess.run(args, capture_output=True, text=True, env=env, timeout=600, cwd=prodg.ROOT)
    assert again.returncode == 0, again.stderr
    assert "10 generations, 10 already done" in again.stderr
    assert {p.name: p.stat().st_mtime_ns for p in (out / "detections").iterdir()} == stamps
    assert json.loads(again.stdout)["steps"] == steps
