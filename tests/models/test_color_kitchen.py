"""ColorDetector in ProDG's kitchen (issue 20): the white bowl by the white rule, the knife by its
wooden handle and the reach beyond it, a sliced vegetable by its pieces, on the calibration half
(the odd cooking problems, which scripts/fit_color_table.py fits `[white]` and `[reach.knife]`
on) and on synthetic scenes. Expected boxes are the dataset's annotated ones (IoU 0.5, the bar
of the box scores) or drawn here by hand. The even problems are the evaluation half:
bench/perception_split.py scores them, no test here reads them.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import prodg
from vilain.models import ColorDetector, ColorTable
from vilain.models.color_detector import _lateral_colour, _pieces, _reach
from vilain.models.phrases import knowledge_phrases

DETECTOR = ColorDetector()
ODD = (1, 3, 5, 7, 9)
MOVABLE = ("white bowl", "kitchen knife", "cucumber", "carrot", "tomato")


def detect(bgr: np.ndarray) -> list:  # type: ignore[type-arg]
    return DETECTOR.detect(bgr, knowledge_phrases(prodg.ROOT / "knowledge" / "cooking.toml"), color_order="bgr")


@pytest.mark.parametrize("i", ODD)
def test_each_movable_object_is_found_once_at_its_annotated_box(i: int) -> None:
    found = detect(np.asarray(cv2.imread(str(prodg.image_path("cooking", i))), dtype=np.uint8))
    truth = [t for t in prodg.annotated_boxes("cooking", i) if t.phrase in MOVABLE]
    assert {t.phrase for t in truth} >= {"white bowl", "kitchen knife"}
    for t in truth:
        mine = [f for f in found if f.phrase == t.phrase]
        # Once: the core names a second detection of a phrase `bowl2`, and the objects are wrong.
        assert len(mine) == 1, (i, t.phrase, [f.box for f in mine])
        assert prodg.iou(mine[0].box, t.box) >= 0.5, (i, t.phrase, mine[0].box, t.box)
    # Nothing movable that the scene does not hold: a vegetable found where there is none is an
    # object too many.
    assert {f.phrase for f in found if f.phrase in MOVABLE} == {t.phrase for t in truth}, i


# The changed copies that the calibration half's bowl and knife survive (prodg.perturb: other
# light, blur, JPEG quality, size). Gamma is not among them: a gamma of 1.6 saturates the cutting
# board's wood towards the carrot's orange, which no rule here tells apart.
@pytest.mark.parametrize("kind", ["darker", "brighter", "blur", "jpeg", "larger", "smaller", "warm", "cool"])
def test_bowl_and_knife_survive_changed_copies(kind: str) -> None:
    for i in ODD:
        bgr, f = prodg.perturb(np.asarray(cv2.imread(str(prodg.image_path("cooking", i))), dtype=np.uint8), kind)
        found = prodg.scaled(detect(bgr), 1 / f)
        for t in prodg.annotated_boxes("cooking", i):
            if t.phrase in ("white bowl", "kitchen knife"):
                mine = [d for d in found if d.phrase == t.phrase]
                assert len(mine) == 1 and prodg.iou(mine[0].box, t.box) >= 0.5, (kind, i, t.phrase, mine)


def test_the_shipped_table_has_the_fitted_white_rule_and_reach() -> None:
    table = ColorTable.default()
    assert table.white is not None
    assert table.things["knife"].reach is not None
    assert table.parse("white bowl")[0] == "white"
    assert table.parse("kitchen knife")[0] == "wooden"


def test_a_white_bowl_on_a_dark_counter_takes_in_its_shaded_side() -> None:
    img = np.full((400, 400, 3), 25, np.uint8)  # a black counter, BGR
    cv2.rectangle(img, (0, 0), (399, 120), (90, 90, 90), -1)  # a grey wall: not white enough
    cv2.rectangle(img, (120, 240), (280, 330), (150, 150, 150), -1)  # the bowl's side, in shade
    cv2.ellipse(img, (200, 240), (80, 35), 0, 0, 360, (235, 235, 235), -1)  # its lit rim and inside
    cv2.circle(img, (60, 300), 20, (30, 40, 200), -1)  # something red, so the image has colour
    found = DETECTOR.detect(img, ["white bowl"], color_order="bgr")
    assert len(found) == 1
    assert prodg.iou(found[0].box, (120, 205, 281, 331)) > 0.85, found[0].box


def test_a_knife_reaches_from_its_handle_into_the_image() -> None:
    reach = ColorTable.default().things["knife"].reach
    assert reach is not None
    along, across = reach
    # A handle at the right edge: the blade lies to its left; at the left edge, to its right.
    x1, y1, x2, y2 = _reach((450, 100, 500, 140), reach, (512, 512), (0, 0))
    assert x2 == 500 and x1 == pytest.approx(450 - along * 50) and y2 - y1 == pytest.approx(across * 40)
    x1, _, x2, _ = _reach((10, 100, 60, 140), reach, (512, 512), (0, 0))
    assert x1 == 10 and x2 == pytest.approx(60 + along * 50)
    # An upright handle reaches up or down; the box never leaves the image.
    _, y1, _, y2 = _reach((200, 400, 230, 480), reach, (512, 512), (0, 0))
    assert y2 == 480 and y1 == max(0.0, 400 - along * 80)


def test_pieces_lying_together_are_one_thing_and_a_lone_piece_is_none() -> None:
    mask = np.zeros((200, 200), np.uint8)
    mask[50:70, 40:70] = 1  # two slices, 10 px apart
    mask[52:72, 80:105] = 1
    boxes = _pieces(mask, 0.001, (200, 200))
    assert [b for b, _ in boxes] == [(40.0, 50.0, 105.0, 72.0)]
    lone = np.zeros((200, 200), np.uint8)
    lone[50:70, 40:70] = 1
    assert _pieces(lone, 0.001, (200, 200)) == []
    far = lone.copy()
    far[150:170, 150:180] = 1  # 80 px away: two things, not one cut up
    assert _pieces(far, 0.001, (200, 200)) == []


def test_a_handle_cut_by_the_frame_reaches_inward_across_the_image() -> None:
    # Issue 20, round 5: another framing cuts the handle at the right edge to a square (the seen
    # crop-zoom copies: 42 x 44 px); its box's aspect no longer tells its long side, the edge
    # does: the blade lies inward, across the image, as long as the part within the frame says.
    reach = ColorTable.default().things["knife"].reach
    assert reach is not None
    along, across = reach
    x1, y1, x2, y2 = _reach((470, 116, 512, 160), reach, (512, 512), (0, 0))
    assert x2 == 512 and x1 == pytest.approx(470 - along * 44) and y2 - y1 == pytest.approx(across * 44)
    # A part cut at the top reaches down; one in a crop is at the edge only where the image is.
    _, y1, _, y2 = _reach((200, 0, 240, 38), reach, (512, 512), (0, 0))
    assert y1 == 0 and y2 == pytest.approx(38 + along * 40)
    x1, _, x2, _ = _reach((270, 16, 312, 60), reach, (512, 512), (200, 100))
    assert x2 == 312 and x1 == pytest.approx(270 - along * 44)
    # An uncut handle reads as before.
    assert _reach((450, 100, 500, 140), reach, (512, 512), (0, 0))[0] == pytest.approx(450 - along * 50)


def _lateral(rgb: np.ndarray, red: float, blue: float) -> np.ndarray:  # type: ignore[type-arg]
    h, w = rgb.shape[:2]
    out = rgb.copy()
    for c, k in ((0, red), (2, blue)):
        m = cv2.getRotationMatrix2D((w / 2, h / 2), 0.0, k)
        out[:, :, c] = cv2.warpAffine(rgb[:, :, c], m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out


def test_lateral_colour_is_undone_and_a_photo_without_it_is_left_as_it_is() -> None:
    # Issue 20, round 5: red and blue imaged at another magnification than green (a lens's lateral
    # colour) are scaled back; a ProDG photo is returned as it is (the same array).
    photo = np.ascontiguousarray(cv2.imread(str(prodg.image_path("cooking", 1)))[:, :, ::-1])
    assert _lateral_colour(photo) is photo
    fringed = _lateral(photo, 1.008, 0.992)
    fixed = _lateral_colour(fringed)
    err = lambda a: float(np.abs(a.astype(np.int16) - photo.astype(np.int16))[40:-40, 40:-40].mean())  # noqa: E731
    assert err(fixed) < 0.5 * err(fringed), (err(fixed), err(fringed))


@pytest.mark.parametrize("i", ODD)
def test_the_knife_is_found_under_another_framing_and_lateral_colour(i: int) -> None:
    # The seen crop-zoom copies (3 % cut off every side, scaled back) and chromatic-aberration
    # copies of bench/perception_split.py, on the calibration half.
    bgr = np.asarray(cv2.imread(str(prodg.image_path("cooking", i))), dtype=np.uint8)
    (t,) = [t for t in prodg.annotated_boxes("cooking", i) if t.phrase == "kitchen knife"]
    h, w = bgr.shape[:2]
    x0, y0 = round(0.03 * w), round(0.03 * h)
    crop = bgr[y0 : h - y0, x0 : w - x0]
    sx, sy = w / crop.shape[1], h / crop.shape[0]
    zoomed = cv2.resize(crop, (w, h), interpolation=cv2.INTER_CUBIC)
    box = ((t.box[0] - x0) * sx, (t.box[1] - y0) * sy, min((t.box[2] - x0) * sx, w), (t.box[3] - y0) * sy)
    for image, truth in ((zoomed, box), (_lateral(bgr[:, :, ::-1], 1.008, 0.992)[:, :, ::-1], t.box)):
        mine = [d for d in detect(np.ascontiguousarray(image)) if d.phrase == "kitchen knife"]
        assert len(mine) == 1 and prodg.iou(mine[0].box, truth) >= 0.5, (i, mine, truth)
