"""Blip2Captioner: BLIP-2 through transformers, one caption per box.

Each box is cropped from the image and asked the paper's question, "Question: describe this
{phrase}? Answer:". Crops go through the model in batches of `batch_size`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from .contract import ColorOrder, Detection, ImageInput, load_rgb
from .runtime import Pretrained

DEFAULT_MODEL = "Salesforce/blip2-opt-2.7b"
PROMPT = "Question: describe this {phrase}? Answer:"


class Blip2Captioner(Pretrained):
    def __init__(
        self,
        model: str = DEFAULT_MODEL,
        *,
        model_dir: str | os.PathLike[str] | None = None,
        device: str | None = None,
        batch_size: int = 8,
        max_new_tokens: int = 30,
    ) -> None:
        super().__init__("Blip2Processor", "Blip2ForConditionalGeneration", model, model_dir, device)
        self.batch_size = max(1, batch_size)
        self.max_new_tokens = max_new_tokens
        # Left padding: the answers are generated after each prompt, so the prompts end together.
        self.processor.tokenizer.padding_side = "left"

    def caption(
        self,
        image: ImageInput,
        detections: Sequence[Detection],
        *,
        color_order: ColorOrder | None = None,
    ) -> list[str]:
        rgb = load_rgb(image, color_order)
        h, w = rgb.shape[:2]
        crops, prompts = [], []
        for d in detections:
            x1, y1 = max(0, int(d.box[0])), max(0, int(d.box[1]))
            x2, y2 = min(w, max(x1 + 1, round(d.box[2]))), min(h, max(y1 + 1, round(d.box[3])))
            crops.append(rgb[y1:y2, x1:x2])
            prompts.append(PROMPT.format(phrase=d.phrase.strip()))
        captions: list[str] = []
        for start in range(0, len(crops), self.batch_size):
            captions += self._batch(crops[start : start + self.batch_size], prompts[start : start + self.batch_size])
        return captions

    def _batch(self, crops: Sequence[object], prompts: Sequence[str]) -> list[str]:
        torch = self._torch
        inputs = self.processor(images=list(crops), text=list(prompts), return_tensors="pt", padding=True)
        inputs = self._inputs(inputs)
        with torch.inference_mode():
            out = self.model.generate(**inputs, max_new_tokens=self.max_new_tokens, do_sample=False)
        n = inputs["input_ids"].shape[1]
        # Some transformers versions return the prompt before the answer: drop it when present.
        if out.shape[1] > n and bool((out[:, :n] == inputs["input_ids"]).all()):
            out = out[:, n:]
        texts = self.processor.batch_decode(out, skip_special_tokens=True)
        return [t.strip() for t in texts]
