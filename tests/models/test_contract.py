from __future__ import annotations

import importlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from prereq import need
from vilain.models import (
    ColorDetector,
    Detection,
    DetectionsError,
    Detector,
    ImageError,
    from_json,
    load_rgb,
    to_json,
)


def test_a_numpy_image_must_say_its_channel_order() -> None:
    arr = np.zeros((4, 6, 3), np.uint8)
    with pytest.raises(ImageError, match="color_order"):
        load_rgb(arr)


def test_bgr_and_rgb_arrays_and_pil_give_the_same_rgb() -> None:
    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[..., 0] = 200  # red
    assert (load_rgb(rgb[..., ::-1].copy(), "bgr") == rgb).all()
    assert (load_rgb(rgb, "rgb") == rgb).all()
    need(importlib.util.find_spec("PIL") is not None, "pillow is not installed (the `models` extra)")
    pil = importlib.import_module("PIL.Image")
    assert (load_rgb(pil.fromarray(rgb)) == rgb).all()


def test_a_missing_or_broken_image_names_the_path(tmp_path: Path) -> None:
    with pytest.raises(ImageError, match="no such image"):
        load_rgb(tmp_path / "absent.jpg")
    bad = tmp_path / "bad.jpg"
    bad.write_bytes(b"not a jpeg")
    with pytest.raises(ImageError, match=r"bad\.jpg"):
        load_rgb(bad)


def test_detections_json_is_what_vilain_interpret_reads() -> None:
    dets = [Detection("wooden stick", (1.0, 2.0, 3.5, 4.25), 0.5, "a stick")]
    text = to_json(dets, (512, 384))
    doc = json.loads(text)
    assert doc == {
        "image_size": [512, 384],
        "detections": [{"phrase": "wooden stick", "bbox": [1.0, 2.0, 3.5, 4.25], "score": 0.5, "caption": "a stick"}],
    }
    assert from_json(text) == dets


def test_prodg_boxes_read_in_file_order() -> None:
    text = (
        '{"peg2": {"bbox": [5, 6, 7, 8], "phrase": "wooden stick", "caption": ""},'
        ' "peg1": {"bbox": [1, 2, 3, 4], "phrase": "wooden stick"}}'
    )
    assert [d.box for d in from_json(text)] == [(5, 6, 7, 8), (1, 2, 3, 4)]


def test_color_detector_meets_the_protocol() -> None:
    assert isinstance(ColorDetector(), Detector)


def test_a_user_detector_meets_the_protocol() -> None:
    class Mine:
        def detect(self, image: object, phrases: object, *, color_order: object = None) -> list[Detection]:
            return []

    assert isinstance(Mine(), Detector)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            '{"detections": [{"phrase": "a", "bbox": [0, 0, 1, 1]}, {"bbox": [0, 0, 1, 1]}]}',
            r"^detections\[1\]: `phrase`",
        ),
        ('{"detections": [{"phrase": "a", "bbox": [0, 0, 1]}]}', r"^detections\[0\] \('a'\): `bbox` must be 4 numbers"),
        ('{"detections": [{"phrase": "a", "bbox": [0, 0, "1", 2]}]}', r"^detections\[0\] \('a'\): `bbox`.*\"1\""),
        ('{"detections": [{"phrase": "a", "bbox": 7}]}', r"^detections\[0\] \('a'\): `bbox`.*got 7"),
        ('{"detections": [3]}', r"^detections\[0\]: expected an object"),
        ('{"bowl": {"phrase": "white bowl", "bbox": [0, 0, 1, 1], "score": "high"}}', r'^box "bowl" .*`score`'),
        ('{"bowl": {"phrase": "white bowl"}}', r'^box "bowl" \(\'white bowl\'\): `bbox`.*got null'),
        ('{"bowl": {"phrase": "b", "bbox": [0, 0, 1, 1], "caption": 5}}', r'^box "bowl" .*`caption`'),
        ("[1, 2]", "expected an object of boxes keyed by label"),
        ('{"detections": [', "^not JSON: "),
    ],
)
def test_a_bad_record_names_itself(text: str, message: str) -> None:
    with pytest.raises(DetectionsError, match=message):
        from_json(text)
    assert issubclass(DetectionsError, ValueError)
