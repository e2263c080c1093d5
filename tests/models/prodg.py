"""Scoring a detector on ProDG scenes: box recall/precision at an IoU and the support relations
(what each block or disk rests on) that the interpreter needs. Shared by the tests and
bench/models_color.py. Evaluation code only: naming objects is the Rust core's job, so names come
from `vilain` (see core.py), never from here.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from vilain.models import Detection

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "prodg"
PROBLEMS = [(d, i) for d in ("blocksworld", "hanoi") for i in range(1, 11)]
MOVABLE = ("block", "disk")  # phrases of things that rest on others; the rest are supports


def image_path(domain: str, i: int) -> Path:
    return DATA / domain / "observations" / f"problem{i}.jpg"


def annotated_boxes(domain: str, i: int) -> list[Detection]:
    doc = json.loads((DATA / domain / "annotated_bboxes" / f"problem{i}.json").read_text())
    return [Detection(v["phrase"], tuple(float(x) for x in v["bbox"])) for v in doc.values()]  # type: ignore[arg-type]


def truth_pddl(domain: str, i: int) -> str:
    return (DATA / domain / "problems" / f"problem{i}.pddl").read_text()


def iou(a: Sequence[float], b: Sequence[float]) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def match(found: Sequence[Detection], truth: Sequence[Detection], threshold: float = 0.5) -> dict[int, int]:
    """Greedy one-to-one matching of same-phrase boxes by IoU: {truth index: found index}."""
    pairs = sorted(
        (
            (iou(f.box, t.box), ti, fi)
            for ti, t in enumerate(truth)
            for fi, f in enumerate(found)
            if f.phrase == t.phrase
        ),
        reverse=True,
    )
    out: dict[int, int] = {}
    used: set[int] = set()
    for v, ti, fi in pairs:
        if v < threshold:
            break
        if ti not in out and fi not in used:
            out[ti] = fi
            used.add(fi)
    return out


@dataclass
class BoxScore:
    true_pos: int = 0
    found: int = 0
    truth: int = 0

    def add(self, found: Sequence[Detection], truth: Sequence[Detection], threshold: float = 0.5) -> None:
        self.true_pos += len(match(found, truth, threshold))
        self.found += len(found)
        self.truth += len(truth)

    @property
    def recall(self) -> float:
        return self.true_pos / max(self.truth, 1)

    @property
    def precision(self) -> float:
        return self.true_pos / max(self.found, 1)


def supports(dets: Sequence[Detection]) -> dict[int, int | None]:
    """For each block or disk (by index), the index of what it rests on; None for the table.

    The box directly below that overlaps it horizontally; else, for a disk, the stick its centre
    is threaded on. Geometry read the way the knowledge files tell the LLM to read it.
    """
    movable = [i for i, d in enumerate(dets) if any(w in d.phrase for w in MOVABLE)]
    out: dict[int, int | None] = {}
    for i in movable:
        a = dets[i].box
        ah = a[3] - a[1]
        cx = (a[0] + a[2]) / 2
        below = []
        for j in movable:
            b = dets[j].box
            overlap = min(a[2], b[2]) - max(a[0], b[0])
            if j == i or overlap < 0.3 * min(a[2] - a[0], b[2] - b[0]):
                continue
            if (b[1] + b[3]) / 2 > (a[1] + a[3]) / 2 and abs(b[1] - a[3]) <= 0.6 * ah:
                below.append((b[1], j))
        if below:
            out[i] = min(below)[1]
            continue
        sticks = [j for j, d in enumerate(dets) if j not in movable and dets[j].box[0] - 2 <= cx <= dets[j].box[2] + 2]
        sticks += [j for j, d in enumerate(dets) if j not in movable and a[0] <= (d.box[0] + d.box[2]) / 2 <= a[2]]
        out[i] = sticks[0] if sticks else None
    return out


def same_supports(found: Sequence[Detection], truth: Sequence[Detection]) -> bool:
    """The rests-on relation of the detections equals the annotations' (boxes paired by phrase
    and overlap: IoU for fitting boxes, else the same phrase for a phrase that occurs once)."""
    pairing = match(found, truth, 0.3)
    for ti, t in enumerate(truth):
        if ti not in pairing:
            same = [fi for fi, f in enumerate(found) if f.phrase == t.phrase]
            if len(same) == 1 and sum(u.phrase == t.phrase for u in truth) == 1:
                pairing[ti] = same[0]
    if len(pairing) != len(truth) or len(found) != len(truth):
        return False
    ts, fs = supports(truth), supports(found)
    for ti, sup in ts.items():
        fsup = fs.get(pairing[ti])
        if (None if sup is None else pairing[sup]) != fsup:
            return False
    return True


def on_facts(names: dict[int, str], dets: Sequence[Detection]) -> set[tuple[str, str]]:
    """(x, y) for every block or disk x resting on y, y = 'table' when on the table."""
    return {(names[i], "table" if s is None else names[s]) for i, s in supports(dets).items()}


def truth_on_facts(pddl: str) -> set[tuple[str, str]]:
    init = pddl[pddl.index("(:init") : pddl.index("(:goal")]
    facts = {(m[0], m[1]) for m in re.findall(r"\(on\s+(\S+)\s+(\S+?)\)", init)}
    facts |= {(m, "table") for m in re.findall(r"\(ontable\s+(\S+?)\)", init)}
    return facts


def truth_objects(pddl: str) -> set[str]:
    body = pddl[pddl.index("(:objects") + len("(:objects") : pddl.index("(:init")]
    body = body[: body.index(")")]
    words = body.replace("\n", " ").split()
    out, skip = set(), False
    for w in words:
        if skip:
            skip = False
        elif w == "-":
            skip = True
        else:
            out.add(w)
    return out


# Changed copies of the dataset's own images (other light, white balance, blur, JPEG quality and
# size): they test robustness to those changes, not generalisation, since the detector was
# adjusted while these copies were in use (test_color_detector.py says what was fitted on what).
def perturb(bgr: npt.NDArray[np.uint8], kind: str) -> tuple[npt.NDArray[np.uint8], float]:
    """A changed copy and the factor by which its boxes scale."""
    import cv2

    if kind == "darker":
        return np.clip(bgr.astype(np.float32) * 0.6, 0, 255).astype(np.uint8), 1.0
    if kind == "brighter":
        return np.clip(bgr.astype(np.float32) * 1.35 + 10, 0, 255).astype(np.uint8), 1.0
    if kind == "gamma":
        lut = (((np.arange(256) / 255.0) ** 1.6) * 255).astype(np.uint8)
        return np.asarray(cv2.LUT(bgr, lut), dtype=np.uint8), 1.0
    if kind == "blur":
        return np.asarray(cv2.GaussianBlur(bgr, (5, 5), 1.5), dtype=np.uint8), 1.0
    if kind == "jpeg":
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, 35])
        assert ok
        return np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), dtype=np.uint8), 1.0
    if kind == "larger":
        return np.asarray(cv2.resize(bgr, (896, 896), interpolation=cv2.INTER_CUBIC), dtype=np.uint8), 896 / bgr.shape[
            1
        ]
    if kind == "smaller":
        return np.asarray(cv2.resize(bgr, (352, 352), interpolation=cv2.INTER_AREA), dtype=np.uint8), 352 / bgr.shape[1]
    if kind == "cool":  # a cooler white balance
        out = bgr.astype(np.float32) * np.array([1.12, 1.0, 0.88], np.float32)
        return np.clip(out, 0, 255).astype(np.uint8), 1.0
    if kind == "warm":  # a warmer white balance
        out = bgr.astype(np.float32) * np.array([0.85, 1.0, 1.12], np.float32)
        return np.clip(out, 0, 255).astype(np.uint8), 1.0
    raise ValueError(kind)


PERTURBATIONS = ("darker", "brighter", "gamma", "blur", "jpeg", "larger", "smaller", "warm", "cool")


def scaled(dets: Sequence[Detection], f: float) -> list[Detection]:
    return [Detection(d.phrase, tuple(v * f for v in d.box), d.score) for d in dets]  # type: ignore[arg-type]
