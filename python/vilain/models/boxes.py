"""Box arithmetic shared by the neural detectors (no torch: plain lists and numpy).

`keep_best` is the one place where a detector's raw boxes become a scene the core accepts
(crates/vilain-core/src/scene.rs rejects a box with x2 <= x1 or y2 <= y1 and a scene of more than
256 boxes): degenerate boxes dropped, overlapping boxes of one phrase merged by NMS, the best
`MAX_DETECTIONS` kept.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from .contract import BOX_DECIMALS, Box, Detection

MAX_DETECTIONS = 256
"""The core's limit (`MAX_DETECTIONS` in scene.rs): the best this many boxes are kept."""
NMS_IOU = 0.5
"""Two boxes of one phrase overlapping more than this (intersection over union) are one object."""


def cxcywh_to_pixels(
    boxes: Iterable[Sequence[float]], scale: tuple[float, float], clip: tuple[float, float]
) -> list[Box]:
    """Normalised (cx, cy, w, h) → pixel (x1, y1, x2, y2) of the original image.

    `scale` is the (width, height) that 1.0 stands for: the image itself for Grounding DINO, the
    padded square (the longer side twice) for OWLv2, which pads at the bottom or right. `clip` is
    the original (width, height): no box leaves the image.
    """
    sw, sh = scale
    cw, ch = clip
    out = []
    for cx, cy, w, h in boxes:
        x1, y1 = (cx - w / 2) * sw, (cy - h / 2) * sh
        x2, y2 = (cx + w / 2) * sw, (cy + h / 2) * sh
        out.append((min(max(x1, 0.0), cw), min(max(y1, 0.0), ch), min(max(x2, 0.0), cw), min(max(y2, 0.0), ch)))
    return out


def is_degenerate(box: Box) -> bool:
    """No area as the detections file writes it (rounded): a box wholly in OWLv2's padding,
    or thinner than the rounding, clips or rounds to x2 <= x1 or y2 <= y1."""
    x1, y1, x2, y2 = (round(float(v), BOX_DECIMALS) for v in box)
    return not (x2 > x1 and y2 > y1)


def nms(boxes: Sequence[Box], iou: float) -> list[int]:
    """Greedy non-maximum suppression over boxes already in priority order: the indices kept,
    each dropping the later boxes that overlap it by more than `iou`."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    alive: npt.NDArray[np.bool_] = np.ones(len(b), dtype=bool)
    keep: list[int] = []
    for i in range(len(b)):
        if not alive[i]:
            continue
        keep.append(i)
        rest = np.flatnonzero(alive[i + 1 :]) + i + 1
        w = np.clip(np.minimum(b[i, 2], b[rest, 2]) - np.maximum(b[i, 0], b[rest, 0]), 0.0, None)
        h = np.clip(np.minimum(b[i, 3], b[rest, 3]) - np.maximum(b[i, 1], b[rest, 1]), 0.0, None)
        inter = w * h
        alive[rest[inter > iou * (area[i] + area[rest] - inter)]] = False
    return keep


def keep_best(
    found: Iterable[Detection], nms_iou: float | None = NMS_IOU, limit: int = MAX_DETECTIONS
) -> list[Detection]:
    """Best first (ties by position, so one image always lists its boxes in one order), without
    degenerate boxes, with per-phrase NMS at `nms_iou` (`None`: none), at most `limit`."""
    ranked = sorted((d for d in found if not is_degenerate(d.box)), key=lambda d: (-d.score, d.box))
    if nms_iou is not None:
        by_phrase: dict[str, list[int]] = {}
        for i, d in enumerate(ranked):
            by_phrase.setdefault(d.phrase, []).append(i)
        kept: set[int] = set()
        for indices in by_phrase.values():
            kept.update(indices[j] for j in nms([ranked[i].box for i in indices], nms_iou))
        ranked = [d for i, d in enumerate(ranked) if i in kept]
    return ranked[:limit]
