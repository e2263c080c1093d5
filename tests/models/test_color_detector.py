"""ColorDetector on every ProDG blocksworld and hanoi image, and on changed copies of them (other
light, blur, JPEG quality, size) that `prodg.perturb` makes from the same images.

Half of these images is held out. Since issue 20 the colour prototypes in color_table.toml are
fitted by scripts/fit_color_table.py on the odd problems only (test_color_fit.py checks the shipped
table is its fit), so the even problems here are out of sample; the odd ones are not. The changed
copies are transforms of all twenty images, and the detector's white balance was added while they
were in use (issue 11); bench/perception_split.py scores the even half and its changed copies
apart.

The goals of issue 11: hanoi boxes recall and precision >= 0.95 at IoU 0.5 against the
annotations; what each block or disk rests on equal to the annotations' on >= 18 of 20 problems
(the offset blocksworld boxes still stack as the ground truth does)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import prodg
from vilain.models import ColorDetector, ColorTable, Detection
from vilain.models.color_detector import GrayscaleImageError
from vilain.models.phrases import knowledge_phrases

DETECTOR = ColorDetector()


def phrases(domain: str) -> list[str]:
    return knowledge_phrases(prodg.ROOT / "knowledge" / f"{domain}.toml")


def score(kind: str | None) -> tuple[prodg.BoxScore, int, list[str]]:
    boxes, right, wrong = prodg.BoxScore(), 0, []
    for domain, i in prodg.PROBLEMS:
        bgr = np.asarray(cv2.imread(str(prodg.image_path(domain, i))), dtype=np.uint8)
        f = 1.0
        if kind is not None:
            bgr, f = prodg.perturb(bgr, kind)
        found = prodg.scaled(DETECTOR.detect(bgr, phrases(domain), color_order="bgr"), 1 / f)
        truth = prodg.annotated_boxes(domain, i)
        if domain == "hanoi":
            boxes.add(found, truth)
        if prodg.same_supports(found, truth):
            right += 1
        else:
            wrong.append(f"{domain}{i}")
    return boxes, right, wrong


def test_prodg_images_meet_the_goals() -> None:
    """The bars are issue 11's goals (above), not values read off the detector."""
    boxes, right, wrong = score(None)
    assert boxes.recall >= 0.95 and boxes.precision >= 0.95, (boxes.recall, boxes.precision)
    assert right >= 18, wrong


# A regression pin: per changed copy, the hanoi boxes matched at IoU 0.5, found and annotated
# (recall = matched / annotated, precision = matched / found), and the problems whose rests-on
# relation differs from the annotations'. As measured at this commit (opencv 5.1.0 / numpy 2.4.6,
# Python 3.11). No bar here has an
# independent source: the copies come from the images the detector was fitted on (see the module
# docstring), so they show how its output moves with each change, not how it does on new
# photos. A change of the detector that moves a value updates the table, with the reason.
# jpeg: hanoi7 (a ten-disk tower) went wrong with the two-pass white balance (issue 20, for a
# cool light on cooking's knife handle): at JPEG quality 35 its second green disk takes in the
# lowest rows of the yellow disk above it.
# Moved at 6785f8a (issue 20: tone step, chroma on the normalised value, two-sided stack split,
# pegs through the disks they go behind; chosen on the odd half's copies), measured after the
# even half's single bench run: blocksworld7 (darker, gamma), hanoi3 (gamma) and hanoi7 (jpeg)
# now right; hanoi4 (darker, gamma), blocksworld6 (blur) and blocksworld2 (warm) now wrong; one
# more hanoi box found under darker, one more matched under gamma and jpeg.
# Unchanged at 24c259a (denoising over a noise estimate, a floor on the photo's own chroma; chosen
# on the odd half's copies), measured after the even half's single bench run: no copy here is
# noisy enough for the denoising (their noise estimates 0.4 at most, the gate 3.5), and the floor
# moves no box at IoU 0.5.
# Moved in issue 20's round 2 (a same-colour split needs a part above at least
# `min_stacked_height` as high as the disk below; a region too far from its colour as a whole is
# dropped; chosen on the odd half and round 1's seen copies of both halves), measured before
# round 2's final bench run: hanoi4 right under darker and gamma (its one green disk no longer cut
# at its top face's rim; one box fewer found), blocksworld2 right under warm (a dim corner read
# pink is dropped).
# Moved in issue 20's round 3 (a lifted black taken off, `_lift`; chosen on seen data), measured
# after round 3's final bench run: under brighter (x1.3 + 10, a black of 10 to 19 over the
# ceiling 7) hanoi7 is now right and one wrong box fewer is found.
# Moved in issue 20's round 4 (a prototype is left out against a colour in play that its samples'
# scenes never had, `ColorTable.prototypes`; chosen on seen data), measured before round 4's final
# bench run: blocksworld8 right under darker, brighter, blur, jpeg, larger and cool (its top red
# block, S about 200, had read pink by hanoi's pink prototype at H 3, fitted without red in play).
# Then (a block's mask opened at 0.02 of the image, [shape.block] `opening`): blocksworld6 right
# under blur (its pink block no longer ringed by purple joined to the purple block above).
CHANGED_COPIES = {
    "darker": (86, 86, 86, []),
    "brighter": (86, 86, 86, []),
    "gamma": (86, 86, 86, []),
    "blur": (85, 86, 86, ["hanoi8"]),
    "jpeg": (86, 86, 86, []),
    "larger": (86, 86, 86, []),
    "smaller": (86, 86, 86, []),
    "warm": (86, 86, 86, []),
    "cool": (86, 87, 86, ["hanoi4"]),
}


def test_every_changed_copy_is_pinned() -> None:
    assert sorted(CHANGED_COPIES) == sorted(prodg.PERTURBATIONS)


@pytest.mark.parametrize("kind", prodg.PERTURBATIONS)
def test_changed_photos_regression_pin(kind: str) -> None:
    matched, found, annotated, want_wrong = CHANGED_COPIES[kind]
    boxes, right, wrong = score(kind)
    assert (boxes.true_pos, boxes.found, boxes.truth) == (matched, found, annotated), (kind, boxes)
    assert boxes.recall == matched / annotated, (kind, boxes.recall)
    assert boxes.precision == matched / found, (kind, boxes.precision)
    assert wrong == want_wrong, (kind, wrong)
    assert right == len(prodg.PROBLEMS) - len(want_wrong) and len(prodg.PROBLEMS) == 20, (kind, right)


def test_phrases_without_a_colour_word_find_nothing() -> None:
    img = str(prodg.image_path("hanoi", 1))
    assert DETECTOR.detect(img, ["kitchen knife", "tomato"]) == []


def test_the_order_of_the_phrases_changes_nothing_but_the_order() -> None:
    img = str(prodg.image_path("hanoi", 7))
    forward = DETECTOR.detect(img, phrases("hanoi"))
    backward = DETECTOR.detect(img, phrases("hanoi")[::-1])
    key = lambda d: (d.phrase, d.box)  # noqa: E731
    assert sorted(forward, key=key) == sorted(backward, key=key)
    assert {d.phrase for d in forward} == set(phrases("hanoi"))


def test_a_synthetic_scene_gives_pixel_boxes_on_a_non_square_image() -> None:
    img = np.full((300, 640, 3), 30, np.uint8)  # dark background, BGR
    cv2.rectangle(img, (100, 150), (159, 209), (40, 40, 200), -1)  # red block 60x60
    cv2.rectangle(img, (400, 50), (449, 99), (200, 100, 20), -1)  # blue block 50x50
    found = DETECTOR.detect(img, ["red block", "blue block", "green block"], color_order="bgr")
    by = {d.phrase: d for d in found}
    assert set(by) == {"red block", "blue block"}
    assert prodg.iou(by["red block"].box, (100, 150, 160, 210)) > 0.9
    assert prodg.iou(by["blue block"].box, (400, 50, 450, 100)) > 0.9
    # The same pixels given as RGB are another scene: blue and red swap.
    swapped = {d.phrase for d in DETECTOR.detect(img, ["red block", "blue block"], color_order="rgb")}
    assert swapped == {"red block", "blue block"}
    rgb_found = DETECTOR.detect(img, ["red block"], color_order="rgb")
    assert prodg.iou(rgb_found[0].box, (400, 50, 450, 100)) > 0.9


def test_results_are_deterministic() -> None:
    img = str(prodg.image_path("hanoi", 7))
    assert DETECTOR.detect(img, phrases("hanoi")) == ColorDetector().detect(img, phrases("hanoi"))


def test_a_new_colour_is_data_not_code() -> None:
    toml = (prodg.ROOT / "python" / "vilain" / "models" / "color_table.toml").read_text()
    toml += "\n[color.teal]\nprototypes = [[88, 200, 200]]\n"
    det = ColorDetector(ColorTable.from_toml(toml))
    img = np.full((200, 200, 3), 25, np.uint8)
    hsv = np.array([[[88, 200, 200]]], dtype=np.uint8)
    bgr = np.asarray(cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR))[0, 0]
    img[50:110, 60:120] = bgr
    found = det.detect(img, ["teal block"], color_order="bgr")
    assert found and isinstance(found[0], Detection)
    assert prodg.iou(found[0].box, (60, 50, 120, 110)) > 0.9


@pytest.mark.parametrize("shape", [(1, 1), (3, 3), (2, 500), (500, 2), (64, 64)])
@pytest.mark.parametrize("fill", [(40, 40, 200), (200, 100, 20), (30, 30, 30)])
def test_degenerate_images_give_no_crash(shape: tuple[int, int], fill: tuple[int, int, int]) -> None:
    img = np.zeros((*shape, 3), np.uint8)
    img[:, :] = fill
    img[: shape[0] // 2, : shape[1] // 2] = (30, 30, 30)  # a gray corner, where there is room for one
    if fill == (30, 30, 30):
        with pytest.raises(GrayscaleImageError):
            DETECTOR.detect(img, ["red block", "wooden stick", "green disk"], color_order="bgr")
        return
    found = DETECTOR.detect(img, ["red block", "wooden stick", "green disk"], color_order="bgr")
    h, w = shape
    assert all(0 <= d.box[0] < d.box[2] <= w and 0 <= d.box[1] < d.box[3] <= h for d in found), found


def test_an_empty_image_is_a_clear_error() -> None:
    from vilain.models import ImageError

    with pytest.raises(ImageError, match="empty image"):
        DETECTOR.detect(np.zeros((0, 10, 3), np.uint8), ["red block"], color_order="bgr")


def test_histogram_statistics_equal_numpys() -> None:
    # The detector reads medians and the 99th percentile off histograms for speed: they must be
    # numpy's exact values, odd and even pixel counts, the interpolating branch included.
    from vilain.models import color_detector as cd

    rng = np.random.default_rng(7)
    for h, w in ((512, 512), (37, 51), (1, 3), (2, 2)):
        for high in (2, 40, 256):
            img = rng.integers(0, high, size=(h, w, 3), dtype=np.uint8)
            for c in range(3):
                plane = np.ascontiguousarray(img[:, :, c])
                assert cd._median(plane) == np.median(plane)
                assert cd._median(img, c) == np.median(plane)
                assert cd._percentile99(img, c) == float(np.percentile(plane, 99))
    x = np.arange(256, dtype=np.uint16)
    hsv = np.stack(np.meshgrid(x, x), axis=-1).astype(np.uint8)
    hsv = np.concatenate([np.zeros_like(hsv[:, :, :1]), hsv], axis=2)
    assert (cd._chroma(hsv) == hsv[:, :, 1].astype(np.uint16) * hsv[:, :, 2] // 255).all()


@pytest.mark.parametrize("channels", [3, 4])
def test_bgr_input_is_reversed_exactly(channels: int) -> None:
    from vilain.models.contract import load_rgb

    bgr = np.random.default_rng(3).integers(0, 256, size=(21, 34, channels), dtype=np.uint8)
    rgb = load_rgb(bgr, "bgr")
    assert rgb.flags.c_contiguous and rgb.shape == (21, 34, 3)
    assert (rgb == bgr[:, :, 2::-1]).all()
    assert (load_rgb(bgr[::2, ::3], "bgr") == bgr[::2, ::3, 2::-1]).all()


def test_the_tone_step_undoes_a_steeper_gamma_and_leaves_other_photos() -> None:
    """`_tone`: a photo whose shadows are no darker than the floor is left as it is (the same
    arrays); its copy under a gamma of 1.6 is brought back to within a few levels of it."""
    from vilain.models import color_detector as cd

    levels = np.linspace(20, 230, 256 * 256).reshape(256, 256)
    rgb = np.dstack([levels, levels * 0.8, levels * 0.6]).astype(np.uint8)
    hsv = np.asarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), dtype=np.uint8)
    floor = cd._shadows(hsv)
    same, same_hsv = cd._tone(rgb, hsv, floor)
    assert same is rgb and same_hsv is hsv
    lut = (((np.arange(256) / 255.0) ** 1.6) * 255).astype(np.uint8)
    steep = np.asarray(cv2.LUT(rgb, lut), dtype=np.uint8)
    back, _ = cd._tone(steep, np.asarray(cv2.cvtColor(steep, cv2.COLOR_RGB2HSV), dtype=np.uint8), floor)
    assert np.median(np.abs(steep.astype(int) - rgb)) > 20
    assert np.median(np.abs(back.astype(int) - rgb)) <= 3


def test_the_noise_step_smooths_a_noisy_photo_and_leaves_a_clean_one() -> None:
    """`_noise` reads a Gaussian noise's sigma (the same on the three channels: the grey image's
    own); `_denoise` returns a clean image itself and smooths one over the table's gate."""
    from vilain.models import color_detector as cd

    flat = np.full((120, 160, 3), 120, np.uint8)
    noise = np.random.default_rng(5).normal(0.0, 8.0, (120, 160, 1))
    noisy = np.clip(flat + noise, 0, 255).astype(np.uint8)
    assert cd._noise(flat) == 0.0 and 7.0 < cd._noise(noisy) < 9.0
    gate = DETECTOR.table.pixel["noise_sigma"]
    blur = DETECTOR.table.pixel["denoise_blur"]
    assert cd._denoise(flat, gate, blur) is flat
    assert cd._noise(cd._denoise(noisy, gate, blur)) < gate
    assert cd._noise(np.zeros((2, 9, 3), np.uint8)) == 0.0  # too small for the 3x3 mask


def test_a_near_black_pixel_has_no_colour_to_read() -> None:
    """Pixels a few levels apart between channels (rounding in a near-black cloth) are no object
    pixels however far the tone step stretches them (`min_captured_chroma`; without it this
    tinge is a blue block); the same block a few levels brighter is found."""
    img = np.full((200, 200, 3), 1, np.uint8)
    img[20:180, 20:180] = (40, 40, 40)  # grey: the image's light, with no colour
    img[130:170, 130:170] = (20, 20, 160)  # a red block: a colour photo
    img[60:100, 60:100] = (4, 2, 1)  # BGR: a blue tinge of 3 levels
    assert DETECTOR.detect(img, ["blue block"], color_order="bgr") == []
    img[60:100, 60:100] = (60, 25, 15)
    assert len(DETECTOR.detect(img, ["blue block"], color_order="bgr")) == 1
