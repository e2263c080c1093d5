"""GroundingDinoDetector: Grounding DINO through transformers' zero-shot object detection classes.

The text query is the phrases joined as Grounding DINO and the paper write it ("green disk .
blue disk ."). A box is kept when its best token score passes `box_threshold`; it takes the
phrase whose tokens score highest, when that passes `text_threshold` (0.35 and 0.25, the paper's
defaults), so each box gives one detection with one of the given phrases, never a fragment or a
merge of two. Boxes come back in pixels of the original image, through `boxes.keep_best`:
without boxes that have no area, one phrase's overlapping boxes merged (NMS at `nms_iou`; `None`
turns it off), best first, at most 256.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from .boxes import NMS_IOU, cxcywh_to_pixels, keep_best
from .contract import ColorOrder, Detection, ImageInput, load_rgb
from .runtime import Pretrained

DEFAULT_MODEL = "IDEA-Research/grounding-dino-tiny"


def text_query(phrases: Sequence[str]) -> str:
    """`green disk . blue disk .`: lower case, each phrase closed by a full stop."""
    return " ".join(f"{p.strip().lower()} ." for p in phrases)


def phrase_token_spans(tokenizer: Any, phrases: Sequence[str]) -> list[tuple[int, int]]:
    """Where each phrase's tokens sit in the tokenized `text_query(phrases)` ([CLS] first)."""
    spans = []
    pos = 1  # after [CLS]
    for p in phrases:
        n = len(tokenizer(p.strip().lower(), add_special_tokens=False)["input_ids"])
        spans.append((pos, pos + n))
        pos += n + len(tokenizer(".", add_special_tokens=False)["input_ids"])
    return spans


class GroundingDinoDetector(Pretrained):
    def __init__(
        self,
        model: str = DEFAULT_MODEL,
        *,
        model_dir: str | os.PathLike[str] | None = None,
        device: str | None = None,
        box_threshold: float = 0.35,
        text_threshold: float = 0.25,
        nms_iou: float | None = NMS_IOU,
    ) -> None:
        super().__init__("AutoProcessor", "AutoModelForZeroShotObjectDetection", model, model_dir, device)
        self.box_threshold = box_threshold
        self.text_threshold = text_threshold
        self.nms_iou = nms_iou

    def detect(
        self,
        image: ImageInput,
        phrases: Sequence[str],
        *,
        color_order: ColorOrder | None = None,
        box_threshold: float | None = None,
        text_threshold: float | None = None,
    ) -> list[Detection]:
        """The thresholds, when given, replace the detector's own for this call (the worker passes
        the knowledge file's `[detector]` ones)."""
        if not phrases:
            return []
        box_min = self.box_threshold if box_threshold is None else box_threshold
        text_min = self.text_threshold if text_threshold is None else text_threshold
        torch = self._torch
        rgb = load_rgb(image, color_order)
        h, w = rgb.shape[:2]
        inputs = self.processor(images=rgb, text=text_query(phrases), return_tensors="pt")
        inputs = self._inputs(inputs)
        with torch.inference_mode():
            out = self.model(**inputs)
        probs = out.logits[0].float().sigmoid()  # (queries, tokens)
        boxes = out.pred_boxes[0].float()
        spans = phrase_token_spans(self.processor.tokenizer, phrases)
        n_tokens = probs.shape[1]
        keep = probs.max(dim=1).values > box_min
        found = []
        for q in torch.nonzero(keep).flatten().tolist():
            scores = [float(probs[q, a:b].max()) if a < min(b, n_tokens) else 0.0 for a, b in spans]
            best = max(range(len(phrases)), key=lambda i: (scores[i], -i))
            if scores[best] <= text_min:
                continue
            (box,) = cxcywh_to_pixels([boxes[q].tolist()], (w, h), (w, h))
            found.append(Detection(phrases[best], box, float(probs[q].max())))
        return keep_best(found, self.nms_iou)
