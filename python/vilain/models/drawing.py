"""The image with its named boxes: each object's box and PDDL name, as the eval report shows
them (one colour per phrase, the name above the box), so a user sees which box became which
object."""

from __future__ import annotations

import colorsys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .contract import ColorOrder, ImageInput, load_rgb

if TYPE_CHECKING:
    from vilain._types import Interpretation


def _colour(i: int) -> tuple[int, int, int]:
    """The i-th of well-separated hues (golden-ratio steps), as RGB."""
    r, g, b = colorsys.hsv_to_rgb((i * 0.618033988749895) % 1.0, 0.85, 0.95)
    return int(r * 255), int(g * 255), int(b * 255)


def draw(
    image: ImageInput,
    interpretation: Interpretation,
    *,
    color_order: ColorOrder | None = None,
    thickness: int = 2,
) -> npt.NDArray[np.uint8]:
    """A copy of `image` (RGB) with every object of `interpretation` that came from a box drawn:
    the box, and the object's name above it. Detections that became no object are drawn thin
    and unnamed. `color_order` is required for arrays, as for the detectors."""
    import cv2

    rgb = np.ascontiguousarray(load_rgb(image, color_order)).copy()
    detections: Sequence[Mapping[str, Any]] = interpretation.detections
    phrases = sorted({str(d["phrase"]) for d in detections})
    named = {o.detection: o.name for o in interpretation.objects if o.detection is not None}
    for i, d in enumerate(detections):
        x1, y1, x2, y2 = (round(float(v)) for v in d["bbox"])
        colour = _colour(phrases.index(str(d["phrase"])))
        name = named.get(i)
        cv2.rectangle(rgb, (x1, y1), (x2, y2), colour, thickness if name else 1)
        if name:
            (w, h), base = cv2.getTextSize(name, cv2.FONT_HERSHEY_SIMPLEX, 0.45, 1)
            top = max(y1 - h - base - 2, 0)
            cv2.rectangle(rgb, (x1, top), (x1 + w + 4, top + h + base + 2), colour, -1)
            cv2.putText(rgb, name, (x1 + 2, top + h + 1), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return np.asarray(rgb, dtype=np.uint8)
