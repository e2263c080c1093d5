"""Owlv2Detector: OWLv2 through transformers, with the same contract as GroundingDinoDetector.

OWLv2 scores each box against each phrase separately; a box takes its best phrase when that
score passes `box_threshold` (OWLv2's scores run lower than Grounding DINO's; 0.1 is the usual
cut). The processor pads the image to a square at the bottom and right, so the boxes are scaled
by the longer side, then clipped to the original image. `boxes.keep_best` then drops the boxes
left without area, merges one phrase's overlapping boxes (NMS at `nms_iou`; `None` turns it off)
and keeps the best 256, so the scene is one the core accepts.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from .boxes import NMS_IOU, cxcywh_to_pixels, keep_best
from .contract import ColorOrder, Detection, ImageInput, load_rgb
from .runtime import Pretrained

DEFAULT_MODEL = "google/owlv2-base-patch16-ensemble"


class Owlv2Detector(Pretrained):
    def __init__(
        self,
        model: str = DEFAULT_MODEL,
        *,
        model_dir: str | os.PathLike[str] | None = None,
        device: str | None = None,
        box_threshold: float = 0.1,
        nms_iou: float | None = NMS_IOU,
    ) -> None:
        super().__init__("Owlv2Processor", "Owlv2ForObjectDetection", model, model_dir, device)
        self.box_threshold = box_threshold
        self.nms_iou = nms_iou

    def detect(
        self,
        image: ImageInput,
        phrases: Sequence[str],
        *,
        color_order: ColorOrder | None = None,
        box_threshold: float | None = None,
    ) -> list[Detection]:
        """`box_threshold`, when given, replaces the detector's own for this call. OWLv2 has no text
        threshold: each box takes its best-scoring phrase."""
        if not phrases:
            return []
        box_min = self.box_threshold if box_threshold is None else box_threshold
        torch = self._torch
        rgb = load_rgb(image, color_order)
        h, w = rgb.shape[:2]
        queries = [[p.strip().lower() for p in phrases]]
        inputs = self.processor(text=queries, images=rgb, return_tensors="pt", padding=True)
        inputs = self._inputs(inputs)
        with torch.inference_mode():
            out = self.model(**inputs)
        probs = out.logits[0].float().sigmoid()  # (boxes, phrases)
        scores, labels = probs.max(dim=1)
        side = float(max(w, h))
        found = []
        for q in torch.nonzero(scores > box_min).flatten().tolist():
            (box,) = cxcywh_to_pixels([out.pred_boxes[0, q].float().tolist()], (side, side), (w, h))
            found.append(Detection(phrases[int(labels[q])], box, float(scores[q])))
        # One box per patch: thousands on a real image, many the same object or in the padding.
        return keep_best(found, self.nms_iou)
