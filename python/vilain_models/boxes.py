"""Box arithmetic shared by the neural detectors (no torch: plain lists and numpy)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

Box = tuple[float, float, float, float]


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
