"""The Rust core's reading of a detections file, through the `vilain` binary: the objects it
makes and the name it gives each box (from the prompt it sends, which lists every box with its
name). The LLM is MockLlm answering with the ground truth's init and goal."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import prodg
from mock_llm import MockLlm, last_user
from vilain_models import Detection, to_json


def vilain_binary() -> str | None:
    if os.environ.get("VILAIN_BIN"):
        return os.environ["VILAIN_BIN"]
    for profile in ("release", "debug"):
        p = prodg.ROOT / "target" / profile / "vilain"
        if p.is_file():
            return str(p)
    return shutil.which("vilain")


def sections(pddl: str) -> tuple[str, str]:
    init = pddl[pddl.index("(:init") :]
    goal_at = init.index("(:goal")
    init_part, goal_part = init[:goal_at].strip(), init[goal_at:].strip()
    return init_part, goal_part[: goal_part.rindex(")")].strip()


@dataclass
class CoreReading:
    objects: set[str]
    names: dict[int, str]  # detection index -> object name
    verdict: str
    stdout: str


LINE = re.compile(r"label: (\S+), bounding box: \((-?\d+), (-?\d+), (-?\d+), (-?\d+)\)")


def interpret(binary: str, domain: str, i: int, dets: Sequence[Detection], tmp: Path, *extra: str) -> CoreReading:
    init, goal = sections(prodg.truth_pddl(domain, i))
    path = tmp / f"{domain}{i}.json"
    path.write_text(to_json(dets))
    with MockLlm(lambda m: init if "Write the initial state" in last_user(m) else goal) as llm:
        args = [binary, "interpret", "--domain", str(prodg.DATA / domain / "domain.pddl")]
        args += ["--knowledge", str(prodg.ROOT / "knowledge" / f"{domain}.toml"), "--detections", str(path)]
        args += ["--instruction", (prodg.DATA / domain / "instructions" / f"problem{i}.txt").read_text().strip()]
        args += ["--llm-url", llm.url, "--model", "mock", "--cr", "0", "--json", "--time-limit", "5"]
        args += ["--exclude-example", f"problem{i}", *extra]
        env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENAI_", "VILAIN_LLM"))}
        r = subprocess.run(args, capture_output=True, text=True, timeout=120, env=env, cwd=prodg.ROOT)
        prompts = [last_user(req["messages"]) for req in llm.requests]
    assert r.stdout, f"vilain interpret printed nothing (exit {r.returncode}): {r.stderr}"
    out = json.loads(r.stdout)
    names: dict[int, str] = {}
    target = next((p.split("Now the scene to describe:")[-1] for p in prompts if "Write the initial state" in p), "")
    by_box = {tuple(int(v) for v in d.box): k for k, d in enumerate(dets)}
    for m in LINE.finditer(target):
        k = by_box.get(tuple(int(v) for v in m.groups()[1:]))
        if k is not None:
            names[k] = m.group(1)
    return CoreReading(prodg.truth_objects(out["problem"]), names, out["verdict"], r.stdout)
