"""The detector / captioner contract that the interpreter consumes.

A detector takes an image and the knowledge file's phrases and returns `Detection`s: the phrase
that found the object, a pixel box `[x1, y1, x2, y2]` in the original image and a score. A
captioner takes an image and boxes and returns one caption per box. Phrases are never turned into
PDDL names here: the Rust core does that with the knowledge rules, so every detector (these ones
or a user's own) gives the same names for the same boxes.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol, Union, runtime_checkable

import numpy as np
import numpy.typing as npt

from vilain.errors import Error

from .errors import ModelError
from .header import MAX_PIXELS, declared_size

if TYPE_CHECKING:
    from PIL.Image import Image as PILImage

ColorOrder = Literal["bgr", "rgb"]
ImageInput = Union[str, "os.PathLike[str]", npt.NDArray[np.uint8], "PILImage"]
Box = tuple[float, float, float, float]
BOX_DECIMALS = 2
"""Pixel coordinates are written with this many decimals (`Detection.to_dict`)."""


class ImageError(Error, ValueError):
    """An image that cannot be read, or an array whose channel order was not said."""


@dataclass(frozen=True)
class Detection:
    """One object found on the image."""

    phrase: str
    box: Box
    score: float = 1.0
    caption: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The record `vilain interpret --detections` reads (crates/vilain-core/src/scene.rs)."""
        return {
            "phrase": self.phrase,
            "bbox": [round(float(v), BOX_DECIMALS) for v in self.box],
            "score": round(float(self.score), 4),
            "caption": self.caption,
        }


@runtime_checkable
class Detector(Protocol):
    """Finds the objects that the phrases name. `color_order` is required for numpy arrays."""

    def detect(
        self, image: ImageInput, phrases: Sequence[str], *, color_order: ColorOrder | None = None
    ) -> list[Detection]: ...


@runtime_checkable
class Captioner(Protocol):
    """Describes each box: one caption per detection, in the same order."""

    def caption(
        self,
        image: ImageInput,
        detections: Sequence[Detection],
        *,
        color_order: ColorOrder | None = None,
    ) -> list[str]: ...


def load_rgb(
    image: ImageInput, color_order: ColorOrder | None = None, *, max_pixels: int = MAX_PIXELS
) -> npt.NDArray[np.uint8]:
    """The image as an RGB uint8 array of shape (H, W, 3).

    A numpy array must say its channel order: OpenCV gives BGR, PIL and most others RGB, and
    guessing would silently swap red and blue. A file is read only when it is a regular file
    whose header declares at most `max_pixels` pixels (checked before decoding).
    """
    if isinstance(image, (str, os.PathLike)):
        return _read_path(Path(image), max_pixels)
    if isinstance(image, np.ndarray):
        if color_order not in ("bgr", "rgb"):
            raise ImageError("a numpy image needs color_order='bgr' (OpenCV) or color_order='rgb' (PIL, matplotlib)")
        arr = image
        if arr.dtype != np.uint8:
            raise ImageError(f"a numpy image must be uint8, got {arr.dtype}")
        if arr.ndim == 2:
            arr = np.repeat(arr[:, :, None], 3, axis=2)
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise ImageError(f"a numpy image must be (H, W, 3) or (H, W, 4), got {arr.shape}")
        if arr.shape[0] == 0 or arr.shape[1] == 0:
            raise ImageError(f"an empty image ({arr.shape[1]}x{arr.shape[0]} pixels)")
        if color_order == "bgr":
            return _bgr_to_rgb(arr)
        return np.ascontiguousarray(arr[:, :, :3])
    if hasattr(image, "convert") and hasattr(image, "size"):  # a PIL image, without importing PIL
        return np.ascontiguousarray(np.asarray(image.convert("RGB"), dtype=np.uint8))
    raise ImageError(f"unsupported image type {type(image).__name__}: give a path, a numpy array or a PIL image")


def _bgr_to_rgb(bgr: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """(H, W, 3 or 4) BGR(A) to contiguous RGB: OpenCV's conversion when it is installed (one
    pass, some 20 times faster on 512x512 than numpy's reversed view copied), else numpy's."""
    try:
        import cv2
    except ImportError:
        return np.ascontiguousarray(bgr[:, :, 2::-1])
    code = cv2.COLOR_BGR2RGB if bgr.shape[2] == 3 else cv2.COLOR_BGRA2RGB
    return np.asarray(cv2.cvtColor(np.ascontiguousarray(bgr), code), dtype=np.uint8)


def _read_path(path: Path, max_pixels: int) -> npt.NDArray[np.uint8]:
    import cv2

    try:
        mode = path.stat().st_mode
    except OSError as e:
        raise ImageError(f"{path}: no such image file ({e.strerror})") from e
    if not stat.S_ISREG(mode):
        raise ImageError(f"{path}: not a regular file (a folder, a FIFO or a device): no image is read from it")
    with open(path, "rb") as f:
        head = f.read(1 << 16)
    if not head:
        raise ImageError(f"{path}: an empty file, not an image")
    size = declared_size(head)
    if size is not None and size[0] * size[1] > max_pixels:
        w, h = size
        raise ImageError(
            f"{path}: the header declares {w}x{h} = {w * h} pixels, more than the limit of "
            f"{max_pixels} (max_pixels, the CLI's --max-pixels)"
        )
    # imdecode over bytes rather than imread: imread returns None silently on non-ASCII paths.
    data = np.fromfile(str(path), dtype=np.uint8)
    bgr = cv2.imdecode(data, cv2.IMREAD_COLOR)
    if bgr is None:
        raise ImageError(f"{path}: not an image OpenCV can decode")
    return _bgr_to_rgb(np.asarray(bgr, dtype=np.uint8))


def with_captions(
    captioner: Captioner | None, rgb: npt.NDArray[np.uint8], detections: Sequence[Detection]
) -> list[Detection]:
    """`detections` (on the RGB image `rgb`) with the captioner's caption on each, or as they
    are without a captioner. A captioner that loses or adds boxes is a `ModelError`."""
    if captioner is None or not detections:
        return list(detections)
    captions = captioner.caption(rgb, detections, color_order="rgb")
    # A length check, not zip(strict=True): that is Python 3.10+, the floor is 3.9.
    if len(captions) != len(detections):
        raise ModelError(f"the captioner gave {len(captions)} captions for {len(detections)} boxes")
    return [Detection(d.phrase, d.box, d.score, c) for d, c in zip(detections, captions)]


def to_json(detections: Sequence[Detection], image_size: tuple[int, int] | None = None) -> str:
    """vilain's detections file: `{"image_size": [w, h], "detections": [...]}`."""
    doc: dict[str, Any] = {}
    if image_size is not None:
        doc["image_size"] = [int(image_size[0]), int(image_size[1])]
    doc["detections"] = [d.to_dict() for d in detections]
    return json.dumps(doc, indent=2) + "\n"


class DetectionsError(Error, ValueError):
    """Text that is not a detections file; the message names the record at fault
    (`detections[3]` in vilain's layout, `box "bowl"` in ProDG's)."""

    code = "detections"


def from_json(text: str) -> list[Detection]:
    """Reads vilain's layout or ProDG's `{label: {bbox, phrase, caption}}`, in file order.
    DetectionsError for anything else, naming the record and the field."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise DetectionsError(f"not JSON: {e}") from e
    if isinstance(doc, dict) and isinstance(doc.get("detections"), list):
        records = [(f"detections[{i}]", r) for i, r in enumerate(doc["detections"])]
    elif isinstance(doc, dict):
        records = [(f"box {json.dumps(label)}", r) for label, r in doc.items()]
    else:
        raise DetectionsError("expected an object of boxes keyed by label, or {'detections': [...]}")
    return [_detection(where, r) for where, r in records]


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _detection(where: str, r: Any) -> Detection:
    if not isinstance(r, dict):
        raise DetectionsError(f"{where}: expected an object with `phrase` and `bbox`, got {type(r).__name__}")
    phrase, bbox, score, caption = r.get("phrase"), r.get("bbox"), r.get("score"), r.get("caption") or ""
    if not isinstance(phrase, str):
        raise DetectionsError(f"{where}: `phrase` must be a string, got {json.dumps(phrase)}")
    if not (isinstance(bbox, list) and len(bbox) == 4 and all(_number(v) for v in bbox)):
        raise DetectionsError(
            f"{where} ({phrase!r}): `bbox` must be 4 numbers [x1, y1, x2, y2], got {json.dumps(bbox)}"
        )
    if score is not None and not _number(score):
        raise DetectionsError(f"{where} ({phrase!r}): `score` must be a number, got {json.dumps(score)}")
    if not isinstance(caption, str):
        raise DetectionsError(f"{where} ({phrase!r}): `caption` must be a string, got {json.dumps(caption)}")
    x1, y1, x2, y2 = (float(v) for v in bbox)
    return Detection(phrase, (x1, y1, x2, y2), 1.0 if score is None else float(score), caption)
