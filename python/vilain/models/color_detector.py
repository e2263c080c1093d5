"""ColorDetector: coloured objects found with OpenCV alone, no weights.

The knowledge file's phrases say what to look for ("green disk", "wooden stick"): a colour word
picks the colour's prototypes and a shape word the shape hint, both read from `color_table.toml`.
A noisy photo is smoothed first (`_denoise`); one whose black is lifted above any calibration
photo's (low contrast, haze) has it taken off (`_lift`); one with a steeper tone curve than any calibration
photo (its shadows darker: a higher gamma) is then brought back (`_tone`). A pixel with less
colour than rounding gives in the photo as given is no object pixel, however far these steps
stretch it. The image is white-balanced on its background (its least colourful half) and its
brightness normalised. Each pixel then takes the nearest prototype
among the colours that the phrases name (so "pink" only has to be told apart from the colours
actually in play); a colour on the scene that no phrase names is taken for the nearest named
one, so a knowledge file names every colour its scenes show. Connected regions become boxes,
and the shape hint keeps the ones of a plausible form. Phrases without a colour word are not
this detector's to find and give no detection.

Every size is a fraction of the image, and brightness is normalised first, so the same table
works on other photo sizes and lighting. Objects that stack (disks) have their left and right
edges read to a fraction of a pixel at their widest rows, and a tower's near-equal widths are
ordered by its stacking (a legal tower is larger below: `_larger_below`). A thing's word
(`carrot`) names its colour and shape through the table's `[thing]` entries.

White has no hue: where a phrase names it, a white pixel is a bright one of little saturation
(`[white]`), and a white object's box takes in its side in shade below its lit top. A shape
marked `one` (a bowl, a knife's handle) is one object per scene: the best region of those that
fit is kept. A thing with a `[reach]` is seen by one part of it (a knife by its wooden handle;
its steel blade has no colour to find it by) and its box reaches beyond that part. A thing with
`pieces` may lie cut up (a sliced cucumber): its pieces together are one box when no region has
its shape.
"""

from __future__ import annotations

import math
import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.9 and 3.10: the same parser, as a package
    import tomli as tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import resources

import numpy as np
import numpy.typing as npt

from .contract import ColorOrder, Detection, ImageError, ImageInput, load_rgb

U8 = npt.NDArray[np.uint8]

GRAY_CHROMA = 2
"""An image none of whose pixels has a chroma (S*V/255, about max - min of R, G, B) above this is
grayscale: a gray picture saved as RGB, or decoded from a single-channel, gray palette,
gray+alpha or 16-bit gray file (OpenCV gives all of them three equal channels). The margin is
rounding: JPEG's colour conversion and the chroma's own. No pixel this grey is ever an object
pixel (the table's `min_chroma` is far above), so such an image can only give no boxes."""


WHITE = "white"
"""The colour without a hue: `[white]` in color_table.toml says what a white pixel is."""


class GrayscaleImageError(ImageError):
    """ColorDetector was given an image without colour: it would find nothing, and says so."""


@dataclass(frozen=True)
class Shape:
    name: str
    words: tuple[str, ...]
    min_aspect: float
    max_aspect: float
    min_area: float
    vertical: bool
    stacks: bool
    larger_below: bool = False
    min_elongation: float = 0.0
    max_elongation: float = math.inf
    min_fill: float = 0.0
    max_area: float = 1.0
    opening: float = 0.0
    one: bool = False
    min_stacked_height: float = 0.0


@dataclass(frozen=True)
class Thing:
    """A kind of object that a word names without a colour word (`carrot`): its colour and shape."""

    name: str
    words: tuple[str, ...]
    color: str
    shape: str
    reach: tuple[float, float] | None = None
    pieces: float = 0.0


@dataclass(frozen=True)
class White:
    """The white rule (see color_table.toml's `[white]`): a white object is not a hue but a
    bright, unsaturated region, lit on top and shaded on its sides."""

    max_sat: float
    min_value: float
    shade: float
    top_fraction: float = 1.0
    # The 99th percentile of the normalised value of the unsaturated pixels (saturation at most
    # `max_sat`) in the calibration images of white things (median): `_white_value` lowers
    # `min_value` by a scene's own over it.
    unsat_reference: float = math.inf


@dataclass(frozen=True)
class ColorTable:
    """The colour prototypes and shape hints (see color_table.toml for their meaning)."""

    colors: dict[str, tuple[tuple[float, float, float], ...]]
    color_words: dict[str, str]
    shapes: dict[str, Shape]
    shape_words: dict[str, str]
    pixel: dict[str, float]
    things: dict[str, Thing] = field(default_factory=dict)
    white: White | None = None
    # Per colour, per prototype: the colours in play in the scenes its samples came from (the
    # fit's `seen_with`); none where the table gives none.
    seen_with: dict[str, tuple[frozenset[str], ...]] = field(default_factory=dict)

    @classmethod
    def from_toml(cls, text: str) -> ColorTable:
        doc = tomllib.loads(text)
        colors: dict[str, tuple[tuple[float, float, float], ...]] = {}
        seen_with: dict[str, tuple[frozenset[str], ...]] = {}
        color_words: dict[str, str] = {}
        for name, entry in doc.get("names", {}).items():
            for w in [name, *entry.get("words", [])]:
                color_words[w] = name
        for name, entry in doc.get("color", {}).items():
            colors[name] = tuple((float(p[0]), float(p[1]), float(p[2])) for p in entry["prototypes"])
            if "seen_with" in entry:
                seen_with[name] = tuple(frozenset(w) for w in entry["seen_with"])
            for w in entry.get("words", [name]):
                color_words[w] = name
        shapes: dict[str, Shape] = {}
        shape_words: dict[str, str] = {}
        for name, entry in doc["shape"].items():
            shapes[name] = Shape(
                name,
                tuple(entry["words"]),
                float(entry["min_aspect"]),
                float(entry["max_aspect"]),
                float(entry["min_area"]),
                bool(entry.get("vertical", False)),
                bool(entry.get("stacks", False)),
                bool(entry.get("larger_below", False)),
                float(entry.get("min_elongation", 0.0)),
                float(entry.get("max_elongation", math.inf)),
                float(entry.get("min_fill", 0.0)),
                float(entry.get("max_area", 1.0)),
                float(entry.get("opening", 0.0)),
                bool(entry.get("one", False)),
                float(entry.get("min_stacked_height", 0.0)),
            )
            for w in entry["words"]:
                shape_words[w] = name
        things: dict[str, Thing] = {}
        reaches = doc.get("reach", {})
        for name, entry in doc.get("thing", {}).items():
            r = reaches.get(name)
            reach = (float(r["along"]), float(r["across"])) if r is not None else None
            words, color, shape = tuple(entry["words"]), str(entry["color"]), str(entry["shape"])
            thing = Thing(name, words, color, shape, reach, float(entry.get("pieces", 0.0)))
            for w in thing.words:
                things[w] = thing
        pixel = {k: float(v) for k, v in doc["pixel"].items()}
        pixel.update({k: float(v) for k, v in doc.get("balance", {}).items()})
        white = None
        if "white" in doc:
            wd = doc["white"]
            white = White(
                float(wd["max_sat"]),
                float(wd["min_value"]),
                float(wd["shade"]),
                float(wd.get("top_fraction", 1.0)),
                float(wd.get("unsat_reference", math.inf)),
            )
        return cls(colors, color_words, shapes, shape_words, pixel, things, white, seen_with)

    @classmethod
    def default(cls) -> ColorTable:
        return cls.from_toml(resources.files(__package__).joinpath("color_table.toml").read_text("utf-8"))

    def prototypes(self, color: str, in_play: Sequence[str]) -> tuple[tuple[float, float, float], ...]:
        """The colour's prototypes that a pixel is classified by when `in_play` are the colours
        the phrases name: a prototype is left out where a colour in play that none of its samples'
        scenes had in play (`seen_with`) has a prototype within `max_distance` of it, since the
        calibration never showed the two apart (hanoi's pink disks, H 3, were fitted in scenes
        without red; a blocksworld red block of S 200 lies between them and the red prototype).
        A colour keeps all its prototypes where that would leave it none."""
        protos = self.colors.get(color, ())
        seen = self.seen_with.get(color)
        if not seen or len(seen) != len(protos):
            return protos
        near = self.pixel["max_distance"]
        rivals = [c for c in in_play if c != color]

        def untested(p: tuple[float, float, float], w: frozenset[str]) -> bool:
            return any(
                c not in w and any(_hsv_distance(p, q, self.pixel) < near for q in self.colors.get(c, ()))
                for c in rivals
            )

        kept = tuple(p for p, w in zip(protos, seen) if not untested(p, w))
        return kept or protos

    def parse(self, phrase: str) -> tuple[str | None, Shape]:
        """The colour and shape a phrase names; the shape is `any` without a shape word. A thing's
        word (`carrot`) names both, unless the phrase names them itself."""
        color, shape, _ = self.parse_thing(phrase)
        return color, shape

    def parse_thing(self, phrase: str) -> tuple[str | None, Shape, Thing | None]:
        """`parse`, and the thing the phrase names (None without a thing's word)."""
        color = None
        shape = None
        thing = None
        for word in phrase.lower().replace("-", " ").split():
            if word in self.color_words and color is None:
                color = self.color_words[word]
            if word in self.shape_words:
                shape = self.shapes[self.shape_words[word]]
            if word in self.things and thing is None:
                thing = self.things[word]
        if thing is not None:
            color = color or thing.color
            shape = shape or self.shapes[thing.shape]
        return color, shape or self.shapes["any"], thing


class ColorDetector:
    """Finds the coloured objects that the phrases name. No weights; OpenCV and numpy only.

    It has no score thresholds: a knowledge file's `box_threshold` / `text_threshold` (which the
    worker passes to Grounding DINO and OWLv2) do not apply to it, and `detect` takes neither."""

    def __init__(self, table: ColorTable | None = None) -> None:
        self.table = table or ColorTable.default()
        # One lookup table per set of colours in play, built on first use and reused.
        self._luts: dict[tuple[str, ...], U8] = {}

    def detect(
        self, image: ImageInput, phrases: Sequence[str], *, color_order: ColorOrder | None = None
    ) -> list[Detection]:
        import cv2

        if isinstance(phrases, (str, bytes)):
            # A str is a sequence of characters: "green disk" would be read as 10 phrases.
            raise TypeError(f"phrases: expected a list of phrases, got {type(phrases).__name__} {phrases!r}")
        raw = load_rgb(image, color_order)
        parsed = [(p, *self.table.parse_thing(p)) for p in phrases]
        colors = sorted({c for _, c, _, _ in parsed if c is not None})
        if not colors:
            return []
        px = self.table.pixel
        raw = _denoise(raw, px.get("noise_sigma", math.inf), px.get("denoise_blur", 1.0))
        raw = _lateral_colour(raw)
        hsv = np.asarray(cv2.cvtColor(raw, cv2.COLOR_RGB2HSV), dtype=np.uint8)
        captured = _chroma(hsv)
        if int(captured.max()) <= GRAY_CHROMA:
            raise GrayscaleImageError(
                f"a grayscale image ({raw.shape[1]}x{raw.shape[0]}: red, green and blue are equal at every pixel): "
                "ColorDetector finds objects by their colour and cannot on it; give it a colour image, "
                "or use a detector that reads shapes (grounding-dino, owlv2)"
            )
        raw, hsv = _lift(raw, hsv, px.get("black_ceiling", math.inf))
        raw, hsv = _tone(raw, hsv, px.get("tone_floor", -math.inf))
        rgb = _white_balance(raw, hsv, px.get("tint_offset", math.inf))
        h, w = rgb.shape[:2]
        balanced = np.asarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), dtype=np.uint8)
        labels = self._classify(balanced, tuple(colors), captured, _level_step(hsv))
        value = _normalised_value(balanced, px["reference_value"])
        found: list[tuple[Detection, int]] = []
        upright: list[Detection] = []
        for phrase, color, shape, thing in parsed:
            if color is None:
                continue
            full = labels == colors.index(color) + 1
            # Work on the part of the image where the colour is, with a margin wider than any
            # kernel, so that the morphology gives what it gives on the whole image, faster.
            x0, y0, x9, y9 = _bounds(full, margin=_odd(max(0.08, shape.opening) * max(h, w)) + 4)
            if x9 <= x0:
                continue
            mask = full[y0:y9, x0:x9].astype(np.uint8)
            if shape.vertical:
                others = ((labels[y0:y9, x0:x9] != 0) & (mask == 0)).astype(np.uint8)
                boxes = _vertical_boxes(mask, others, shape, (h, w))
            elif shape.one:
                crop = (balanced[y0:y9, x0:x9], value[y0:y9, x0:x9])
                boxes = self._one_box(mask, shape, (h, w), color, thing, crop, (x0, y0))
            else:
                crop = (balanced[y0:y9, x0:x9], value[y0:y9, x0:x9])
                far = self._far(color, crop)
                boxes = _blob_boxes(mask, shape, (h, w), rgb[y0:y9, x0:x9] if shape.stacks else None, far)
                if not boxes and thing is not None and thing.pieces > 0:
                    boxes = _pieces(mask, thing.pieces, (h, w))
                elif len(boxes) > 1 and thing is not None and thing.pieces > 0:
                    boxes = _join_touching(boxes, px.get("pieces_gap", 0.0))
            for (x1, y1, x2, y2), score in ((_shift(b, x0, y0), sc) for b, sc in boxes):
                det = Detection(phrase, (float(x1), float(y1), float(x2), float(y2)), round(score, 4))
                if shape.vertical:  # behind the others by nature: not a fringe
                    upright.append(det)
                else:
                    found.append((det, round(score * (x2 - x1) * (y2 - y1))))
        kept = _one_per_place(found, (h, w))
        return upright + _larger_below(kept, [c for _, c, s, _ in parsed if s.larger_below], self.table)

    def _one_box(
        self,
        mask: U8,
        shape: Shape,
        size: tuple[int, int],
        color: str,
        thing: Thing | None,
        crop: tuple[U8, U8],
        origin: tuple[int, int],
    ) -> list[BoxScore]:
        """The one object of a `one` shape (a scene's bowl, its knife): of the regions of the
        colour that fit the shape, the one with the most pixels of the colour (area times fill)
        and the nearest to it (the region's median colour against the colour's prototypes: a
        greyish region that the nearest-colour rule gave the colour is a worse one). A white
        region then takes in its shaded side (`_shaded_side`); a thing with a `reach` (a knife
        seen by its handle) grows from the part seen (`_reach`)."""
        import cv2

        hsv, value = crop
        m = _open(mask, shape, size)
        n, lab, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
        best: tuple[float, int] | None = None
        protos = self.table.colors.get(color, ())
        for i in range(1, n):
            x, y, bw, bh, area = (int(v) for v in stats[i])
            piece = lab[y : y + bh, x : x + bw] == i
            if not _fits(shape, piece, area, size):
                continue
            d = 0.0
            if protos:
                px = self.table.pixel
                box_hsv = hsv[y : y + bh, x : x + bw][piece]
                vv = float(np.median(value[y : y + bh, x : x + bw][piece]))
                hh, ss = float(np.median(box_hsv[:, 0])), float(np.median(box_hsv[:, 1]))
                d = min(_hsv_distance((hh, ss, vv), p, px) for p in protos)
            rank = area * (area / (bw * bh)) * math.exp(-d * d)
            if best is None or rank > best[0]:
                best = (rank, i)
        if best is None:
            return []
        i = best[1]
        x, y, bw, bh, area = (int(v) for v in stats[i])
        box = (x, y, x + bw, y + bh)
        region = lab == i
        if color == WHITE and self.table.white is not None:
            box = _shaded_side(region, hsv[:, :, 1], value, box, self.table.white)
        fill = area / (bw * bh)
        if thing is not None and thing.reach is not None:
            out = _reach(box, thing.reach, size, origin)
            return [(out, min(1.0, fill))]
        return [((float(box[0]), float(box[1]), float(box[2]), float(box[3])), min(1.0, fill))]

    def _far(self, color: str, crop: tuple[U8, U8]) -> Callable[[npt.NDArray[np.bool_], int, int], bool] | None:
        """Whether a region (its mask over its box, at x, y in the crop) is too dim and grey to be
        an object of its colour: its median saturation and normalised value fall short of every
        prototype of the colour by more than the table's `max_region_distance` (in the units of
        `sat_scale` and `val_scale`; only a shortfall counts, so a more vivid or brighter colour
        than the prototypes', a synthetic one, and a region that takes in several objects of
        other colours when the phrases name one colour, all pass). Its pixels are each within
        `max_distance` of a prototype, but a glow of an object's colour on a dark glossy surface
        (a reflection on a black counter) is dim and greyish as a whole. None where the table
        sets no such distance, or the colour has no prototypes (white)."""
        px = self.table.pixel
        limit = px.get("max_region_distance", math.inf)
        protos = self.table.colors.get(color, ())
        if not math.isfinite(limit) or not protos:
            return None
        hsv, value = crop

        def far(piece: npt.NDArray[np.bool_], x: int, y: int) -> bool:
            ph, pw = piece.shape
            box_hsv = hsv[y : y + ph, x : x + pw][piece]
            ss = float(np.median(box_hsv[:, 1]))
            vv = float(np.median(value[y : y + ph, x : x + pw][piece]))
            short = (
                math.hypot(max(0.0, p[1] - ss) / px["sat_scale"], max(0.0, p[2] - vv) / px["val_scale"]) for p in protos
            )
            return min(short) > limit

        return far

    def _classify(self, hsv: U8, colors: tuple[str, ...], captured: U8, step: int = 1) -> U8:
        """Per pixel: 0 for background, else 1 + the index of the nearest colour in `colors`.
        `captured` is the chroma of the image as given (before `_tone` and the white balance):
        a pixel with less than the table's `min_captured_chroma` there has no colour to read,
        however far the tone step and the normalised value then stretch it (a near-black pixel's
        1 or 2 levels between channels, rounding, read as a saturated hue). `step` is the image's
        level step as given (`_level_step`): where its levels are coarse, rounding is as coarse,
        and the floor is that many times the table's."""
        px = self.table.pixel
        v_norm = _normalised_value(hsv, px["reference_value"])
        # The chroma of the normalised value: a darker exposure of a scene keeps its colours'
        # chroma, where the raw one falls under `min_chroma` (dark objects).
        chroma = _chroma(np.dstack([hsv[:, :, :2], v_norm]))
        floor = max(px["min_chroma"], px["chroma_over_median"] * _median(chroma))
        lut = self._luts.get(colors)
        if lut is None:
            lut = self._luts[colors] = _build_class_lut(self.table, colors)
        # Index (H, S/4, V/4) into the table; the S and V part fits 12 bits.
        sv = ((hsv[:, :, 1] >> 2).astype(np.uint16) << 6) | (v_norm >> 2)
        index = (hsv[:, :, 0].astype(np.int32) << 12) | sv
        labels = np.take(lut.ravel(), index)
        labels *= (chroma >= floor) & (captured >= step * px.get("min_captured_chroma", 0.0))
        white = self.table.white
        if WHITE in colors and white is not None:
            # White is no hue: a bright pixel of little saturation, whatever its chroma (which
            # can be over the floor: a warm white), when white is in play.
            unsat = hsv[:, :, 1] <= white.max_sat
            labels[unsat & (v_norm >= _white_value(v_norm, white, unsat))] = colors.index(WHITE) + 1
        return labels


def _level_step(hsv: U8) -> int:
    """The step between the image's levels as given: 1 for a photo, whose V takes every level
    in its range; more where only every k-th level occurs (an underexposed shot pushed back in 8
    bits: 2 stops, x4, leaves every 4th level). The median gap between the levels it has, and 1
    where it has fewer than 32 (a drawing or a palette file of a few flat colours). Issue 20,
    round 4: the seen copy 2 stops under and pushed back found purple blocks in blocksworld 2's
    dark corner, levels of 4 and 8 whose one step between channels passed the rounding floor
    `min_captured_chroma` of 4."""
    hist = _histogram(hsv, 2)
    occupied = np.flatnonzero(hist)
    if occupied.size < 32:  # a few flat colours (a drawing, a palette file): no step to tell
        return 1
    return max(1, round(float(np.median(np.diff(occupied)))))


def _white_value(v_norm: U8, white: White, unsat: npt.NDArray[np.bool_] | None = None) -> float:
    """The least normalised value of a white pixel: `min_value`, or more where more than
    `top_fraction` of the image is that bright. The second is the value's rank in the image,
    which no change of exposure, contrast or gamma moves (where they clip the highlights, as a
    brighter exposure does, the first would take the greys for white). The first is relative to
    the scene (issue 20, round 4): `min_value` times the scene's unsaturated brightness (`unsat`:
    the pixels of saturation at most `max_sat`; their normalised value's 99th percentile) over
    the calibration images' (`unsat_reference`), where that is less: a tint over the greys and
    whites of a scene dims them against its coloured objects, which the normalised value is
    scaled by (the seen tinted-background copies: cooking's bowl's lit face 134 to 143 against a
    `min_value` of 135, the scene's unsaturated 99th percentile 159 to 166 against 213)."""
    n = v_norm.shape[0] * v_norm.shape[1]
    ranked = _sorted_at(_histogram(v_norm), min(n - 1, max(0, round((1 - white.top_fraction) * n))))
    floor = white.min_value
    if unsat is not None and math.isfinite(white.unsat_reference):
        floor *= min(1.0, _unsat_level(v_norm, unsat) / white.unsat_reference)
    return max(floor, float(ranked))


def _unsat_level(v_norm: U8, unsat: npt.NDArray[np.bool_]) -> float:
    """The 99th percentile of the normalised value over the unsaturated pixels (`unsat`), from
    their histogram (the value at that rank); 255 where there are none."""
    import cv2

    count = int(np.count_nonzero(unsat))
    if count == 0:
        return 255.0
    hist = cv2.calcHist([v_norm], [0], unsat.view(np.uint8), [256], [0, 256]).ravel().astype(np.int64)
    return float(_sorted_at(hist, round(0.99 * (count - 1))))


def _normalised_value(hsv: U8, reference: float) -> U8:
    """V scaled so that its 99th percentile is `reference`: a darker or brighter photo of a
    scene gives the same values."""
    gain = reference / max(_percentile99(hsv, 2), 1.0)
    return cv2_lut(hsv[:, :, 2], np.clip(np.arange(256) * gain, 0, 255).astype(np.uint8))


def _hsv_distance(a: tuple[float, float, float], b: tuple[float, float, float], px: dict[str, float]) -> float:
    """The detector's distance between two colours (H, S, normalised V), in units of the table's
    scales: what `_build_class_lut` takes the nearest prototype by."""
    dh = abs(a[0] - b[0])
    dh = min(dh, 180 - dh)
    return math.sqrt(
        (dh / px["hue_scale"]) ** 2 + ((a[1] - b[1]) / px["sat_scale"]) ** 2 + ((a[2] - b[2]) / px["val_scale"]) ** 2
    )


def _open(mask: U8, shape: Shape, size: tuple[int, int]) -> U8:
    """The mask cleaned for a shape: a shape with an `opening` (a fraction of the image's smaller
    side) is opened with a disk that wide, which cuts a compact object (a tomato, a bowl) from
    the thin fringes of its colour that touch it; else `_clean`'s light opening and closing."""
    import cv2

    if shape.opening <= 0:
        return _clean(mask, size)
    k = _odd(shape.opening * min(size))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    return np.asarray(cv2.morphologyEx(mask, cv2.MORPH_OPEN, disk), dtype=np.uint8)


def _fits(shape: Shape, piece: npt.NDArray[np.bool_], area: int, size: tuple[int, int]) -> bool:
    """Whether a region (`piece`: its mask over its box) has the shape's size and form."""
    import cv2

    h, w = size
    ph, pw = piece.shape
    if area < shape.min_area * h * w or area > shape.max_area * h * w:
        return False
    if not shape.min_aspect <= pw / ph <= shape.max_aspect or area < shape.min_fill * pw * ph:
        return False
    if shape.min_elongation > 0 or math.isfinite(shape.max_elongation):
        (_, _), (rw, rh), _ = cv2.minAreaRect(cv2.findNonZero(piece.astype(np.uint8)))
        elong = max(rw, rh) / max(min(rw, rh), 1.0)
        if not shape.min_elongation <= elong <= shape.max_elongation:
            return False
    return True


def _pieces(mask: U8, min_piece: float, size: tuple[int, int]) -> list[BoxScore]:
    """A thing cut up (a sliced cucumber) when no region of its colour has its shape: its pieces,
    two or more regions of the colour of at least `min_piece` of the image each, lying together
    (each within its own size of another: single linkage), as one box. The group with the most
    pixels is the thing."""
    import cv2

    h, w = size
    n, _, stats, _ = cv2.connectedComponentsWithStats(_clean(mask, size), connectivity=8)
    parts = [tuple(int(v) for v in stats[i]) for i in range(1, n) if stats[i][4] >= min_piece * h * w]
    group = list(range(len(parts)))

    def root(i: int) -> int:
        while group[i] != i:
            i = group[i]
        return i

    for i, (xi, yi, wi, hi, _) in enumerate(parts):
        for j in range(i):
            xj, yj, wj, hj, _ = parts[j]
            gap = max(max(xi, xj) - min(xi + wi, xj + wj), max(yi, yj) - min(yi + hi, yj + hj))
            if gap <= max(wi, hi, wj, hj):
                group[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(parts)):
        groups.setdefault(root(i), []).append(i)
    best = max((g for g in groups.values() if len(g) >= 2), key=lambda g: sum(parts[i][4] for i in g), default=None)
    if best is None:
        return []
    x1 = min(parts[i][0] for i in best)
    y1 = min(parts[i][1] for i in best)
    x2 = max(parts[i][0] + parts[i][2] for i in best)
    y2 = max(parts[i][1] + parts[i][3] for i in best)
    area = sum(parts[i][4] for i in best)
    return [((float(x1), float(y1), float(x2), float(y2)), min(1.0, area / ((x2 - x1) * (y2 - y1))))]


def _join_touching(boxes: list[BoxScore], gap: float) -> list[BoxScore]:
    """A thing cut up whose pieces each have its shape (a tomato cut in halves, each round): the
    boxes that lie within `gap` times the smaller one's longer side of each other (single
    linkage) are one box, its score their scores weighted by area. Whole things of one kind lie
    apart; the pieces of one cut thing nearly touch."""
    group = list(range(len(boxes)))

    def root(i: int) -> int:
        while group[i] != i:
            i = group[i]
        return i

    for i, (a, _) in enumerate(boxes):
        for j in range(i):
            b = boxes[j][0]
            apart = max(max(a[0], b[0]) - min(a[2], b[2]), max(a[1], b[1]) - min(a[3], b[3]))
            side = min(max(a[2] - a[0], a[3] - a[1]), max(b[2] - b[0], b[3] - b[1]))
            if apart <= gap * side:
                group[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(boxes)):
        groups.setdefault(root(i), []).append(i)
    out: list[BoxScore] = []
    for g in groups.values():
        bs = [boxes[i][0] for i in g]
        areas = [(b[2] - b[0]) * (b[3] - b[1]) for b in bs]
        box = (min(b[0] for b in bs), min(b[1] for b in bs), max(b[2] for b in bs), max(b[3] for b in bs))
        out.append((box, sum(boxes[i][1] * a for i, a in zip(g, areas)) / max(sum(areas), 1e-9)))
    return out


def _shaded_side(
    region: npt.NDArray[np.bool_], sat: U8, value: U8, box: tuple[int, int, int, int], white: White
) -> tuple[int, int, int, int]:
    """A white object is lit from above: its top (a bowl's rim and inside) is what the white
    rule finds, its side below is as unsaturated but in shade. The box grows down over the
    unsaturated pixels under the region, in its columns, that are at least `shade` times as
    bright as the region (its median), connected to it: a dark support (a black counter) stops
    it."""
    import cv2

    x1, y1, x2, y2 = box
    floor = white.shade * float(np.median(value[region]))
    grow = ((sat[y1:, x1:x2] <= white.max_sat) & (value[y1:, x1:x2] >= floor)) | region[y1:, x1:x2]
    _, lab = cv2.connectedComponents(grow.astype(np.uint8), connectivity=8)
    ids = np.unique(lab[region[y1:, x1:x2]])
    rows = np.flatnonzero(np.isin(lab, ids[ids > 0]).any(axis=1))
    if rows.size == 0:
        return box
    return (x1, y1, x2, max(y2, y1 + int(rows[-1]) + 1))


def _reach(
    box: tuple[int, int, int, int], reach: tuple[float, float], size: tuple[int, int], origin: tuple[int, int]
) -> tuple[float, float, float, float]:
    """The box of a thing seen by one part of it (a knife by its wooden handle: the steel blade
    has no colour to find it by against a dark wall, or a steel one): the part's box, made
    `along` of its lengths longer along its long side and `across` times as wide across it,
    about its centre. The rest lies on the side of the part with the more room in the image (a
    handle at the image's edge has its blade inward). `origin` is where the crop that `box` is
    in lies in the image. scripts/fit_color_table.py fits `reach` with this same reading.

    A part cut by the frame (issue 20, round 5: the seen `crop-zoom` copies cut the knife's handle
    at the image's right edge to a square) shows less than its length, so its box's aspect
    cannot tell its long side: a part touching the left or right edge alone lies across the
    image, one touching the top or bottom alone lies up and down, and its length is then its
    box's longer side (the part within the frame). On the calibration photos the one handle
    that touches an edge is wider than tall already, so the fit reads it as before."""
    h, w = size
    along, across = reach
    x1, y1, x2, y2 = (float(v) for v in box)
    ox, oy = origin
    at_side = x1 + ox <= 0 or x2 + ox >= w
    at_end = y1 + oy <= 0 or y2 + oy >= h
    across_image = at_side if at_side != at_end else x2 - x1 >= y2 - y1
    length = max(x2 - x1, y2 - y1) if at_side != at_end else None
    if across_image:
        part = length if length is not None else x2 - x1
        thick = min(y2 - y1, part)
        half, cy = thick * across / 2, (y1 + y2) / 2
        if x1 + ox >= w - (x2 + ox):  # more room on the left
            x1 -= along * part
        else:
            x2 += along * part
        y1, y2 = cy - half, cy + half
    else:
        part = length if length is not None else y2 - y1
        thick = min(x2 - x1, part)
        half, cx = thick * across / 2, (x1 + x2) / 2
        if y1 + oy >= h - (y2 + oy):  # more room above
            y1 -= along * part
        else:
            y2 += along * part
        x1, x2 = cx - half, cx + half
    return (max(x1, -ox), max(y1, -oy), min(x2, w - ox), min(y2, h - oy))


def cv2_lut(channel: U8, table: npt.NDArray[np.uint8]) -> U8:
    import cv2

    return np.asarray(cv2.LUT(channel, table), dtype=np.uint8)


def _black_level(rgb: U8) -> float:
    """The image's black: the 0.1th percentile of each pixel's least channel (a level that every
    colour of the scene has added to it, as haze or a flat, low-contrast light gives). Since issue
    20's round 4 the 0.1th, not the 1st: a veil over the whole scene lifts every pixel, so even
    its darkest thousandth (the seen copies under low contrast, haze, a brighter exposure: 10 to
    80, the veil's own level), where a tint laid over the background alone leaves the objects'
    darkest pixels dark (the seen beige and tinted backgrounds: 8 or less at the 0.1th, 17 to
    43 at the 1st, which `_lift` took for a veil: it moved hanoi's orange disks toward pink)."""
    least = rgb.min(axis=2)
    n = least.shape[0] * least.shape[1]
    return float(_sorted_at(_histogram(np.ascontiguousarray(least)), round(0.001 * (n - 1))))


def _lift(rgb: U8, hsv: U8, ceiling: float) -> tuple[U8, U8]:
    """Undoes a lifted black (a low-contrast photo: every level pulled toward a grey, so that no
    pixel is dark and every chroma and saturation is less). Where the image's black
    (`_black_level`) lies above `ceiling` (the most the calibration photos reach: the fitted
    table's `black_ceiling`), the excess is taken off every channel and the rest stretched back
    to the full range; the colours' hues stay, their saturations come back, and the brightness
    is normalised later as any photo's. A tint laid over the background lifts its black too, and
    is lifted alike (the white balance then takes off what is left of it). Any other image, every
    calibration photo among them, is left as it is. `hsv` is `rgb` in HSV; both are returned
    (new ones where the image changes)."""
    import cv2

    if not math.isfinite(ceiling):
        return rgb, hsv
    excess = _black_level(rgb) - ceiling
    if excess <= 0:
        return rgb, hsv
    lut = np.clip(np.round((np.arange(256) - excess) * 255.0 / (255.0 - excess)), 0, 255).astype(np.uint8)
    out = np.asarray(cv2.LUT(rgb, lut), dtype=np.uint8)
    return out, np.asarray(cv2.cvtColor(out, cv2.COLOR_RGB2HSV), dtype=np.uint8)


def _tone(rgb: U8, hsv: U8, floor: float) -> tuple[U8, U8]:
    """Undoes a steeper tone curve (a camera's higher gamma or contrast, which crushes the
    shadows toward black and makes every colour more saturated: a pale wood reads orange). Its
    sign is the image's shadows: log(V's 10th percentile / its 99th), which no exposure moves and
    a gamma g multiplies by g. Where that lies below `floor` (the darkest the calibration photos
    reach: the fitted table's `tone_floor`), the image is taken to carry the extra gamma
    (its log ratio over the floor) and the channels are raised to its inverse; any other image,
    every calibration photo among them, is left as it is. `hsv` is `rgb` in HSV; both are
    returned (new ones where the tone is changed)."""
    import cv2

    if not math.isfinite(floor):
        return rgb, hsv
    shadows = _shadows(hsv)
    if shadows >= floor:
        return rgb, hsv
    g = shadows / floor
    lut = np.clip(np.round(255.0 * (np.arange(256) / 255.0) ** (1.0 / g)), 0, 255).astype(np.uint8)
    out = np.asarray(cv2.LUT(rgb, lut), dtype=np.uint8)
    return out, np.asarray(cv2.cvtColor(out, cv2.COLOR_RGB2HSV), dtype=np.uint8)


def _noise(rgb: U8) -> float:
    """The image's noise, the standard deviation of a Gaussian noise in grey levels (Immerkaer's
    estimate: the mean absolute response of a 3x3 mask that cancels planes and ramps, so mostly
    the noise and fine texture). On ProDG's calibration photos 0.1 to 2.6 (cooking's the most),
    on their copies with sigma-8 Gaussian noise per channel 5.3 to 6.5."""
    import cv2

    if min(rgb.shape[:2]) < 3:  # no pixel with a full 3x3 neighbourhood
        return 0.0
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float32)
    mask = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)
    response = np.abs(cv2.filter2D(grey, -1, mask))[1:-1, 1:-1]
    return math.sqrt(math.pi / 2) * float(response.mean()) / 6


def _denoise(rgb: U8, sigma: float, blur: float) -> U8:
    """A noisy image (`_noise` above `sigma`, the table's `noise_sigma`) smoothed by a Gaussian of
    `blur` pixels (`denoise_blur`) before any pixel is read: a sensor's noise scatters single
    pixels' hue and chroma, so that an object's region breaks up (the calibration half's copies
    with sigma-8 noise lost most cooking boxes and every cooking problem's plan). The blur is in pixels,
    not a fraction of the image: the noise is a pixel's own. Any other image, every calibration
    photo and its other copies among them, is left as it is."""
    import cv2

    if not math.isfinite(sigma) or _noise(rgb) <= sigma:
        return rgb
    return np.asarray(cv2.GaussianBlur(rgb, (0, 0), blur), dtype=np.uint8)


# `_lateral_colour`'s scales: red's and blue's magnification against green's, tried in steps
# of 0.002 up to 1.2 % either way; one under `LATERAL_MIN` from 1 is left alone. Chosen on seen
# data (issue 20, round 5): on every ProDG photo of both halves and their seen copies but one
# kind, each channel's best scale is 1.000; under the seen noise and darker-noise kinds hanoi's
# and blocksworld's come out at 0.998 or 1.002 (noise, not the lens: a warp's interpolation
# smooths a noisy channel), and on the seen chromatic-aberration copies (red x 1.008, blue x
# 0.992) exactly 1.008 and 0.992 in all 30. A minimum of 0.002 would move the noisy copies,
# 0.004 leaves them as they are.
LATERAL_SCALES = tuple(1.0 + 0.002 * i for i in range(-6, 7))
LATERAL_MIN = 0.004


def _lateral_colour(rgb: U8) -> U8:
    """Undoes a lens's lateral colour (chromatic aberration: red and blue imaged at another
    magnification than green about the centre, so that every edge away from the centre has a
    coloured fringe, and a small object near the image's edge loses its colour at its sides:
    the seen chromatic-aberration copies lost cooking's knife handle at the right edge). Each of
    red and blue is scaled back by the magnification, of `LATERAL_SCALES`, whose edges best
    agree with green's (the normalised sum of the products of their gradients, each channel
    smoothed by a Gaussian of 1 px first). An image whose channels agree best within
    `LATERAL_MIN` of 1, every ProDG photo among them, is left as it is."""
    import cv2

    h, w = rgb.shape[:2]

    def gradients(c: npt.NDArray[np.float32]) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        s = np.asarray(cv2.GaussianBlur(c, (0, 0), 1.0), dtype=np.float32)
        gx = np.asarray(cv2.Sobel(s, cv2.CV_32F, 1, 0, ksize=3), dtype=np.float32)
        return gx, np.asarray(cv2.Sobel(s, cv2.CV_32F, 0, 1, ksize=3), dtype=np.float32)

    gx, gy = gradients(rgb[:, :, 1].astype(np.float32))
    out = rgb
    for ch in (0, 2):
        channel = rgb[:, :, ch].astype(np.float32)
        best, best_score = 1.0, -math.inf
        for k in LATERAL_SCALES:
            m = cv2.getRotationMatrix2D((w / 2, h / 2), 0.0, 1.0 / k)
            moved = cv2.warpAffine(channel, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            cx, cy = gradients(np.asarray(moved, dtype=np.float32))
            norm = math.sqrt(float((cx * cx + cy * cy).sum()))
            score = float((gx * cx + gy * cy).sum()) / norm if norm > 0 else -math.inf
            if score > best_score:
                best, best_score = k, score
        if abs(best - 1.0) < LATERAL_MIN:
            continue
        if out is rgb:
            out = rgb.copy()
        m = cv2.getRotationMatrix2D((w / 2, h / 2), 0.0, 1.0 / best)
        out[:, :, ch] = cv2.warpAffine(
            rgb[:, :, ch], m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
        )
    return out


def _shadows(hsv: U8) -> float:
    """`_tone`'s sign of the tone curve: log(V's 10th percentile / its 99th)."""
    n = hsv.shape[0] * hsv.shape[1]
    low = max(float(_sorted_at(_histogram(hsv, 2), round(0.1 * (n - 1)))), 0.5)
    return math.log(low / max(_percentile99(hsv, 2), 1.0))


def _white_balance(rgb: U8, hsv: U8, tint: float = math.inf, passes: int = 2) -> U8:
    """Maps the channels so that the background (the least colourful half of the image) is grey:
    a warmer or cooler light, or a tinted background, then leaves the objects' hues where the
    table has them. Two parts, per channel. An offset: the colour of the background's darkest
    tenth (by V), taken off when one channel's is `tint` or more from their mean. A light's cast scales
    every level and leaves black nearly black; a tint laid over the background (a coloured cloth,
    coloured light on it alone) adds to every level, and a scaling fitted to it would carry the
    tint, multiplied, onto the objects that do not have it. Then a gain, which makes the rest of
    the background's mean grey (a light's cast). `hsv` is `rgb` in HSV. Which pixels are the
    least colourful depends on the cast itself (a cool light makes the bluish greys the
    colourful ones), so the background is chosen again on the balanced image and both refitted:
    `passes` rounds, one table for the result."""
    import cv2

    out = rgb
    for k in range(passes):
        if k > 0:
            hsv = np.asarray(cv2.cvtColor(out, cv2.COLOR_RGB2HSV), dtype=np.uint8)
        chroma = _chroma(hsv)
        background = (chroma <= _median(chroma)).view(np.uint8)
        count = int(np.count_nonzero(background))
        if count < 16:
            break
        # The darkest tenth by V (of a grey pixel, its level), read off the histogram of the
        # background's; the means by cv2.mean over a mask, without copying the pixels out.
        hist = cv2.calcHist([hsv], [2], background, [256], [0, 256]).ravel().astype(np.int64)
        dark = background & (hsv[:, :, 2] <= _sorted_at(hist, count // 10)).view(np.uint8)
        dark_mean = np.asarray(cv2.mean(rgb, mask=dark)[:3])
        offsets = dark_mean - dark_mean.mean()
        if float(np.abs(offsets).max()) < tint:
            offsets[:] = 0.0
        means = np.asarray(cv2.mean(rgb, mask=background)[:3]) - offsets + 1.0
        gains = np.clip(means.mean() / means, 0.6, 1.6)
        # One three-channel table: cv2.LUT maps each channel through its own column.
        lut = np.stack(
            [np.clip((np.arange(256) - o) * g, 0, 255).astype(np.uint8) for o, g in zip(offsets, gains)], axis=1
        )
        out = np.asarray(cv2.LUT(rgb, lut.reshape(1, 256, 3)), dtype=np.uint8)
    return out


def _chroma(hsv: U8) -> U8:
    """S*V/255 per pixel (rounded down), in uint8: `(x + (x >> 8) + 1) >> 8` is x // 255 for
    every x up to 255*255, without numpy's slower integer division."""
    x = hsv[:, :, 1].astype(np.uint16) * hsv[:, :, 2]
    # np.asarray names the result's dtype: numpy's stubs type the shifts of a uint16 array by a
    # Python int as a signed array, and their sum as Any.
    return np.asarray((x + (x >> 8) + 1) >> 8, dtype=np.uint8)


def _histogram(image: U8, channel: int = 0) -> npt.NDArray[np.int64]:
    """Pixel counts of one channel's 256 values (cv2.calcHist reads the channel in place; its
    float32 counts are exact below 2**24 pixels, numpy counts larger images)."""
    import cv2

    if image.shape[0] * image.shape[1] < 1 << 24:
        return cv2.calcHist([image], [channel], None, [256], [0, 256]).ravel().astype(np.int64)
    plane = image if image.ndim == 2 else image[:, :, channel]
    return np.bincount(plane.ravel(), minlength=256)


def _sorted_at(hist: npt.NDArray[np.int64], k: int) -> int:
    """The value at index k of the sorted pixels whose histogram is `hist`."""
    return int(np.searchsorted(np.cumsum(hist), k, side="right"))


def _median(image: U8, channel: int = 0) -> float:
    """np.median of one channel of a uint8 image, from its histogram (exact: the mean of the two
    middle values)."""
    hist = _histogram(image, channel)
    n = image.shape[0] * image.shape[1]
    return (_sorted_at(hist, (n - 1) // 2) + _sorted_at(hist, n // 2)) / 2


def _percentile99(image: U8, channel: int) -> float:
    """np.percentile of one channel at 99 (linear interpolation), read off the histogram when the
    two values it interpolates between are equal, as they nearly always are; else numpy's own."""
    hist = _histogram(image, channel)
    k = 0.99 * (image.shape[0] * image.shape[1] - 1)
    lo, hi = _sorted_at(hist, math.floor(k)), _sorted_at(hist, math.ceil(k))
    return float(lo) if lo == hi else float(np.percentile(image[:, :, channel], 99))


def _build_class_lut(table: ColorTable, colors: tuple[str, ...]) -> U8:
    """(H, S/4, V/4) → class, so that classifying an image is one table lookup per pixel."""
    px = table.pixel
    hue = np.arange(180, dtype=np.float32)[:, None, None]
    sat = (np.arange(64, dtype=np.float32) * 4 + 2)[None, :, None]
    val = (np.arange(64, dtype=np.float32) * 4 + 2)[None, None, :]
    best = np.full((180, 64, 64), np.inf, dtype=np.float32)
    label = np.zeros((180, 64, 64), dtype=np.uint8)
    for i, c in enumerate(colors):
        for ph, ps, pv in table.prototypes(c, colors):  # white has none: `_classify` finds it
            dh = np.abs(hue - ph)
            dh = np.minimum(dh, 180 - dh)
            d = np.sqrt(
                (dh / px["hue_scale"]) ** 2 + ((sat - ps) / px["sat_scale"]) ** 2 + ((val - pv) / px["val_scale"]) ** 2
            )
            closer = d < best
            best = np.where(closer, d, best)
            label = np.where(closer, np.uint8(i + 1), label)
    label[best > px["max_distance"]] = 0
    return label


BoxScore = tuple[tuple[float, float, float, float], float]


def _shift(b: tuple[float, float, float, float], x0: int, y0: int) -> tuple[float, float, float, float]:
    return (b[0] + x0, b[1] + y0, b[2] + x0, b[3] + y0)


def _odd(size: float) -> int:
    """A kernel size: odd, so that its anchor is its centre (an even kernel shifts the boxes)."""
    return max(1, round(size)) | 1


def _clean(mask: U8, size: tuple[int, int]) -> U8:
    import cv2

    k = _odd(min(size) / 170)
    kernel = np.ones((k, k), np.uint8)
    opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    return np.asarray(cv2.morphologyEx(opened, cv2.MORPH_CLOSE, kernel), dtype=np.uint8)


def _bounds(mask: npt.NDArray[np.bool_], margin: int) -> tuple[int, int, int, int]:
    """(x0, y0, x9, y9): the rows and columns holding `mask`, grown by `margin`, in the image."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return 0, 0, 0, 0
    h, w = mask.shape
    return (
        max(0, int(cols[0]) - margin),
        max(0, int(rows[0]) - margin),
        min(w, int(cols[-1]) + 1 + margin),
        min(h, int(rows[-1]) + 1 + margin),
    )


def _blob_boxes(
    mask: U8,
    shape: Shape,
    size: tuple[int, int],
    rgb: U8 | None = None,
    far: Callable[[npt.NDArray[np.bool_], int, int], bool] | None = None,
) -> list[BoxScore]:
    """The boxes of the regions of a colour that have the shape; `far` (see `ColorDetector._far`)
    drops a region whose colour as a whole is too far from the colour's."""
    import cv2

    h, w = size
    n, lab, stats, _ = cv2.connectedComponentsWithStats(_open(mask, shape, size), connectivity=8)
    out: list[BoxScore] = []
    for i in range(1, n):
        x, y, bw, bh, area = (int(v) for v in stats[i])
        if area < shape.min_area * h * w or area > shape.max_area * h * w:
            continue
        region = lab[y : y + bh, x : x + bw] == i
        if far is not None and far(region, x, y):
            continue
        pieces = [(x, y, bw, bh, area)]
        if shape.stacks:
            pieces = _split_stack(region, x, y, shape.max_aspect, shape.min_stacked_height)
        for px, py, pw, ph, parea in pieces:
            if parea < shape.min_area * h * w or not shape.min_aspect <= pw / ph <= shape.max_aspect:
                continue
            if parea < shape.min_fill * pw * ph:
                continue
            if shape.min_elongation > 0 or math.isfinite(shape.max_elongation):
                piece = (lab[py : py + ph, px : px + pw] == i).astype(np.uint8)
                (_, _), (rw, rh), _ = cv2.minAreaRect(cv2.findNonZero(piece))
                elong = max(rw, rh) / max(min(rw, rh), 1.0)
                if not shape.min_elongation <= elong <= shape.max_elongation:
                    continue
            x1, x2 = float(px), float(px + pw)
            if rgb is not None:
                x1, x2 = _edges(rgb, lab[py : py + ph, :] == i, py, (x1, x2), size)
            out.append(((x1, float(py), x2, float(py + ph)), min(1.0, parea / (pw * ph))))
    return out


def _edges(
    rgb: U8, rows: npt.NDArray[np.bool_], y0: int, box: tuple[float, float], size: tuple[int, int]
) -> tuple[float, float]:
    """The left and right edges of an object, to a fraction of a pixel, at its widest rows (a
    disk's side, not its top face): where the colour along the row is halfway between the
    object's own (the median of its pixels in those rows) and what lies beyond it. A halfway
    point does not move under a symmetric blur, where the mask's last pixel does. `rows` is the
    object's mask over its rows, in the image's (here: the crop's) columns."""
    any_row = rows.any(axis=1)
    if not any_row.any():
        return box
    first = np.where(any_row, np.argmax(rows, axis=1), 0)
    last = np.where(any_row, rows.shape[1] - 1 - np.argmax(rows[:, ::-1], axis=1), -1)
    extent = last - first + 1
    widest = np.flatnonzero(extent >= np.percentile(extent[any_row], 80))
    r = max(2, round(0.006 * max(size)))  # wider than a blur's spread; a fraction of the image
    wd = rgb.shape[1]
    own = np.median(rgb[y0 + widest][rows[widest]].astype(np.float32), axis=0)
    lefts: list[float] = []
    rights: list[float] = []
    for k in widest:
        line = rgb[y0 + k].astype(np.float32)
        dist = np.sqrt(((line - own) ** 2).sum(axis=1))
        for edge, step, into in ((int(first[k]), -1, lefts), (int(last[k]), 1, rights)):
            inner, outer = edge - step * r, edge + step * r
            if not (0 <= inner < wd and 0 <= outer < wd):
                continue
            xs = np.arange(inner, outer + step, step)
            prof = dist[xs]
            half = (prof[0] + prof[-1]) / 2
            if prof[-1] - prof[0] < 20:  # no contrast to tell an edge by
                continue
            above = np.flatnonzero(prof >= half)
            j = int(above[0])
            if j == 0:
                continue
            frac = (half - prof[j - 1]) / max(prof[j] - prof[j - 1], 1e-6)
            pos = xs[j - 1] + step * frac  # the halfway point between pixel centres
            into.append(pos + (0.5 if step < 0 else -0.5) + (0.0 if step < 0 else 1.0))
    x1 = float(np.median(lefts)) if lefts else box[0]
    x2 = float(np.median(rights)) if rights else box[1]
    return (x1, x2) if x2 > x1 else box


def _larger_below(found: list[Detection], colors: list[str | None], table: ColorTable) -> list[Detection]:
    """A legal tower is larger below: where the measured widths of a tower's objects (those of a
    `larger_below` shape, one above the other on one axis) are near-equal or out of order by
    less than `tower_tolerance`, the stacking orders them. The widths are moved the least (in
    log width) that makes each at least `tower_step` wider than the one above; the boxes keep
    their centres. A tower whose widths are out of order by more is left as measured: an illegal
    tower is what the image shows."""
    px = table.pixel
    step, tolerance = px.get("tower_step", 0.03), px.get("tower_tolerance", 0.1)
    idx = [
        k for k, d in enumerate(found) if table.parse(d.phrase)[1].larger_below and table.parse(d.phrase)[0] in colors
    ]
    towers: list[list[int]] = []
    for k in sorted(idx, key=lambda k: (found[k].box[0] + found[k].box[2]) / 2):
        b = found[k].box
        cx, wk = (b[0] + b[2]) / 2, b[2] - b[0]
        for t in towers:
            tb = found[t[-1]].box
            if abs(cx - (tb[0] + tb[2]) / 2) < 0.25 * min(wk, tb[2] - tb[0]):
                t.append(k)
                break
        else:
            towers.append([k])
    out = list(found)
    for t in towers:
        t.sort(key=lambda k: found[k].box[1] + found[k].box[3])
        widths = np.array([found[k].box[2] - found[k].box[0] for k in t], dtype=np.float64)
        if len(t) < 2 or (widths[1:] >= widths[:-1] * (1 + step)).all():
            continue
        if (widths[1:] < widths[:-1] * (1 - tolerance)).any():
            continue
        g = math.log1p(step)
        z = np.log(widths) - g * np.arange(len(t))
        fitted = np.exp(_isotonic(z) + g * np.arange(len(t)))
        for k, wnew in zip(t, fitted):
            b = found[k].box
            cx = (b[0] + b[2]) / 2
            out[k] = Detection(found[k].phrase, (cx - wnew / 2, b[1], cx + wnew / 2, b[3]), found[k].score)
    return out


def _isotonic(z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The non-decreasing sequence nearest to z in least squares (pool adjacent violators)."""
    blocks: list[list[float]] = []  # [sum, count]
    for v in z:
        blocks.append([float(v), 1.0])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] > blocks[-1][0] / blocks[-1][1]:
            s, c = blocks.pop()
            blocks[-1][0] += s
            blocks[-1][1] += c
    return np.concatenate([np.full(int(c), s / c) for s, c in blocks])


def _split_stack(
    region: npt.NDArray[np.bool_], x0: int, y0: int, max_aspect: float = math.inf, min_height: float = 0.0
) -> list[tuple[int, int, int, int, int]]:
    """A region of one colour that is several objects stacked (two disks of one colour on each
    other): split it at the row where its width steps up most, when even the widest rows above are
    narrower than the part below (a disk's own top face and hole do not make such a step), and
    the lowest object above the cut is at least `min_height` times as high as the highest one
    below it."""
    hgt = len(region)
    any_row = region.any(axis=1)
    first = np.where(any_row, np.argmax(region, axis=1), 0)
    last = np.where(any_row, region.shape[1] - 1 - np.argmax(region[:, ::-1], axis=1), -1)
    extent = (last - first + 1).astype(np.float64)
    lo, hi = round(0.25 * hgt), round(0.75 * hgt)
    if hgt >= 8 and hi > lo:
        step = max(1, round(0.08 * hgt))
        # Median width of the step+1 rows from each row on, minus that of the step+1 rows before
        # (lo and hi keep both windows inside the region).
        windows = np.median(np.lib.stride_tricks.sliding_window_view(extent, step + 1), axis=1)
        cuts = np.arange(lo, hi)
        jumps = windows[cuts] - windows[np.maximum(cuts - step - 1, 0)]
        cut = lo + int(np.argmax(jumps))
        # The widest rows above (a disk's top face is as wide as the disk) against the rows below.
        above, below = float(np.percentile(extent[:cut], 90)), float(np.median(extent[cut:]))
        # Neither part may be flatter than the shape allows: a disk's top face is not a disk.
        flat = max(extent[:cut].max() / cut, extent[cut:].max() / (hgt - cut)) > max_aspect
        # The disk below a stacked one is wider on both sides (they share a peg): a step on one
        # side alone is a fringe of another object's colour joined to one disk's side (seen on
        # the calibration half's copy at 384 px: hanoi 9's top disk, a blue fringe on its right).
        n = step + 1
        wider = float(np.median(first[cut - n : cut])) - float(np.median(first[cut : cut + n]))
        wider_right = float(np.median(last[cut : cut + n])) - float(np.median(last[cut - n : cut]))
        both = min(wider, wider_right) > 0
        if jumps.max() > 0 and above < 0.9 * below and not flat and both:
            upper = _split_stack(region[:cut], x0, y0, max_aspect, min_height)
            lower = _split_stack(region[cut:], x0, y0 + cut, max_aspect, min_height)
            # The object above a cut shows its top face and its side, the one right below it its
            # side alone (its top is under the one above): a part above lower than `min_height`
            # of the part right below is no object but a disk's own top face, narrower than its
            # side where the camera looks down at it (see color_table.toml's `min_stacked_height`).
            if upper and lower and upper[-1][3] >= min_height * lower[0][3]:
                return upper + lower
    ys, xs = np.nonzero(region)
    if ys.size == 0:
        return []
    x1, x2, y1, y2 = int(xs.min()), int(xs.max()) + 1, int(ys.min()), int(ys.max()) + 1
    return [(x0 + x1, y0 + y1, x2 - x1, y2 - y1, int(ys.size))]


def _one_per_place(found: list[tuple[Detection, int]], size: tuple[int, int]) -> list[Detection]:
    """Drops a detection whose box lies 80% or more inside boxes of larger detections, or
    overlaps one of them at IoU > 0.5: the fringe where two colours meet takes a third colour's
    hue (yellow over pink reads orange), and one object's lit and shaded faces can fall into two
    close colours. The larger region is the object. Stacked objects overlap far less than that."""
    h, w = size
    taken = np.zeros((h, w), dtype=bool)
    kept: list[int] = []
    for k in sorted(range(len(found)), key=lambda k: -found[k][1]):
        box = found[k][0].box
        x1, y1, x2, y2 = (round(v) for v in box)
        inside = taken[y1:y2, x1:x2]
        if inside.size and inside.mean() >= 0.8:
            continue
        if any(_iou(box, found[j][0].box) > 0.5 for j in kept):
            continue
        kept.append(k)
        taken[y1:y2, x1:x2] = True
    keep = set(kept)
    return [d for k, (d, _) in enumerate(found) if k in keep]


def _iou(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    iw, ih = min(a[2], b[2]) - max(a[0], b[0]), min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def _vertical_boxes(mask: U8, others: U8, shape: Shape, size: tuple[int, int]) -> list[BoxScore]:
    """Thin upright objects (pegs): what survives a vertical opening once the wide regions of the
    colour (their support, a base) are taken out. A part whose lower end meets another object
    continues behind it down to the support's top: a peg threaded through a stack of disks shows
    only its tip."""
    import cv2

    h, w = size
    mask = _clean(mask, size)
    wide = _odd(0.08 * w)
    horiz = np.asarray(cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((1, wide), np.uint8)), dtype=np.uint8)
    support_top = _support_top(horiz)
    grown = np.asarray(cv2.dilate(horiz, np.ones((3, 3), np.uint8)), dtype=np.uint8)
    stub = _odd(0.008 * h)
    cand = cv2.morphologyEx((mask & (1 - grown)).astype(np.uint8), cv2.MORPH_OPEN, np.ones((stub, 1), np.uint8))
    n, _, stats, _ = cv2.connectedComponentsWithStats(cand, connectivity=8)
    parts: list[list[int]] = []
    for i in range(1, n):
        x, y, bw, bh, area = (int(v) for v in stats[i])
        bottom = y + bh
        gap = max(2, round(0.01 * h))
        below = others[bottom : bottom + gap, x : x + bw]
        if support_top is not None and support_top > bottom and below.size and below.mean() > 0.5:
            # Down to the support's top, and at least through the objects it goes behind (in
            # its columns, across gaps of up to `gap` rows): where the support's top is read
            # too high, the lowest disk would not be threaded (the calibration half's copy 1.3x
            # brighter: hanoi 7's peg ended on its lowest disk's top row).
            bottom = max(support_top, _behind_end(others[:, x : x + bw], bottom, gap))
        parts.append([x, y, x + bw, bottom, area])
    # Pieces of one stick seen between occluders share their columns: one box for them.
    parts.sort()
    merged: list[list[int]] = []
    for p in parts:
        q = merged[-1] if merged else None
        if q is not None and min(p[2], q[2]) - max(p[0], q[0]) > 0.5 * min(p[2] - p[0], q[2] - q[0]):
            q[:] = [min(p[0], q[0]), min(p[1], q[1]), max(p[2], q[2]), max(p[3], q[3]), p[4] + q[4]]
        else:
            merged.append(p)
    out: list[BoxScore] = []
    for x1, y1, x2, y2, area in merged:
        bw, bh = x2 - x1, y2 - y1
        if bw * bh < shape.min_area * h * w or bw / bh > shape.max_aspect:
            continue
        out.append(((x1, y1, x2, y2), min(1.0, area / (bw * bh))))
    return out


def _behind_end(others: U8, start: int, gap: int) -> int:
    """The row below the run of rows from `start` down that are mostly other objects' pixels
    (`others`: the columns of a stick), gaps of up to `gap` rows bridged."""
    covered = others[start:].mean(axis=1) > 0.5
    end, miss = start, 0
    for k, c in enumerate(covered):
        if c:
            end, miss = start + k + 1, 0
        else:
            miss += 1
            if miss > gap:
                break
    return end


def _support_top(horiz: U8) -> int | None:
    """The row of the top edge of the largest wide region (median over its columns)."""
    import cv2

    n, lab, stats, _ = cv2.connectedComponentsWithStats(horiz, connectivity=8)
    if n < 2:
        return None
    i = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    cols = lab == i
    has = cols.any(axis=0)
    if not has.any():
        return None
    tops = np.argmax(cols, axis=0)[has]
    return math.floor(float(np.median(tops)))
