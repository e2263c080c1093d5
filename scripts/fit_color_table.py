"""Fits ColorDetector's colour table on ProDG's calibration half, and only on it.

    python scripts/fit_color_table.py            # prints the table it fits
    python scripts/fit_color_table.py --write    # writes it into python/vilain/models/color_table.toml
    python scripts/fit_color_table.py --check    # exit 1 when the shipped table differs

The protocol of issue 20: ProDG's images are split by problem number, the odd ones
(data/prodg/<domain>/observations/problem{1,3,5,7,9}.jpg) for calibration, the even ones for
evaluation. Everything this script fits (the brightness reference and every colour prototype)
comes from the odd images and their annotated boxes; the even images are never read here.

color_table.toml has two parts. Above the line `FITTED_MARK` it is written by hand (the pixel
thresholds, the colour words, the shape hints, the things); this script keeps it as it is. Below
the line it is this script's output, replaced as a whole by `--write`; `--check` (and
tests/models/test_color_fit.py) fails when the shipped file differs from what the data gives.

How a prototype is fitted (deterministic: no random draw anywhere):
1. Each calibration image is white-balanced on its background as the detector does it
   (`color_detector._white_balance`, with the table's hand-set `tint_offset`), and its V scaled
   so that its 99th percentile is the reference value: the median of that percentile over the
   calibration images.
2. Each annotated box whose phrase names a colour (a colour word, or a thing of the table such as
   `carrot`) gives one sample: the median HSV of the colourful pixels (chroma over the detector's
   floor) in the box's core (its middle 40% across and down), when at least half the core is
   colourful. A box half inside the box of another coloured object (a vegetable on the cutting
   board) gives none: its core mixes the two. ProDG's blocksworld boxes are often shifted
   sideways off their block (data/prodg/README.md); a box whose core is not colourful is slid
   sideways (at most two box widths) to the nearest place where half its core is, and on in that
   direction while more of it is.
3. A colour's samples are grouped (single linkage: two samples closer than `MERGE_DISTANCE` in the
   detector's own distance join one group); each group is one prototype, the median of its
   samples. A sample alone in its group that lies that close to a sample of another colour is
   that colour (a box on another object: a peg's core covered by a disk, a box annotated on the
   wrong block) and is left out.
4. White has no prototype but a rule (`[white]`): from the core of each annotated box whose
   phrase names white (cooking's bowl), the 90th percentile of its saturation and the median
   value of its brighter half (the lit face). A white pixel has a saturation at most
   `WHITE_SAT_MARGIN` times the first (medians over the samples) and a value at least
   `WHITE_VALUE_FRACTION` times the second (`min_value`), and is among the image's
   `top_fraction` brightest pixels: the median over the white samples' images of the part of
   the image that `min_value` leaves (a rank, which exposure, contrast and gamma do not move).
   `unsat_reference`: the median over those images of the 99th percentile of the normalised
   value of their unsaturated pixels (saturation at most `max_sat`): a scene whose unsaturated
   pixels are dimmer has `min_value` lowered in proportion (a tint over its whites).
   `WHITE_SHADE` is written as chosen by hand.
5. A thing seen by a part of it (`REACH`: the knife, by its wooden handle) has a `[reach]`:
   with the table fitted so far, the detector finds the part in each calibration image that
   has the thing annotated, and `along` is how many part lengths the annotated box reaches beyond
   it along the part's long side, `across` how many times the part's width it is across it
   (medians, the way `color_detector._reach` grows a box). Those boxes give no colour sample:
   their core is the part without colour (the blade).
6. Each prototype says which colours were in play (named by the domain's knowledge file) in the
   scenes its samples came from (`seen_with`): the detector leaves a prototype out against a
   colour in play that none of those scenes had, where that colour has a prototype within
   `max_distance` of it (`ColorTable.prototypes`: the calibration never showed the two apart).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "python" / "vilain" / "models" / "color_table.toml"
DATA = ROOT / "data" / "prodg"
DOMAINS = ("blocksworld", "cooking", "hanoi")
CALIBRATION = (1, 3, 5, 7, 9)  # the odd problems; the even ones are the evaluation half
FITTED_MARK = (
    "# ---- Below this line: written by scripts/fit_color_table.py from the calibration half. Do not edit. ----"
)
# Chosen by hand on the calibration half: a sample this close to a group (in units of the table's
# hue/sat/val scales) is the same colour seen again (odd images' disk samples of one colour lie
# within 0.6 of each other; lime and dark green disks, 1.9 apart, stay two prototypes).
MERGE_DISTANCE = 1.0
# Chosen by hand on the calibration half. The bowl's core pixels have a saturation of 30 or less
# at their 90th percentile (after the white balance; 60 or more is a cream or pale wood, cooking's
# knife handle at 80); its lit face has a value of 170 to 180, the grey table and steel of the
# cell 110 to 150: three quarters of the lit face's value keeps the bowl and drops most of them.
# Its side in shade is at 90 to 130, the black counter under it at 20 to 40: 0.4 of the lit
# face's value lies between.
WHITE_SAT_MARGIN = 1.5
WHITE_VALUE_FRACTION = 0.75
WHITE_SHADE = 0.4
# Things found by a part of them, whose box reaches beyond it (see step 5).
REACH = ("knife",)
VERBOSE = False  # print every sample (to stderr)
CORE = 0.3  # the core leaves this fraction of the box out on each side


def _detector_module():  # type: ignore[no-untyped-def]
    try:
        from vilain.models import color_detector
    except ImportError:  # a checkout without the wheel: the package's source
        sys.path.insert(0, str(ROOT / "python"))
        from vilain.models import color_detector
    return color_detector


def _balanced(cd, path: Path, tint: float, floor: float, ceiling: float):  # type: ignore[no-untyped-def]
    """The image's HSV after the detector's white balance, and its V's 99th percentile."""
    import cv2

    rgb = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    hsv0 = np.asarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), dtype=np.uint8)
    # The tone step leaves every calibration photo as it is (`tone_floor` is the darkest of their
    # shadows); it is run so that the fit reads what the detector reads.
    rgb, hsv0 = cd._lift(rgb, hsv0, ceiling)  # likewise (`black_ceiling` is the most of their blacks)
    rgb, hsv0 = cd._tone(rgb, hsv0, floor)
    hsv = np.asarray(cv2.cvtColor(cd._white_balance(rgb, hsv0, tint), cv2.COLOR_RGB2HSV), dtype=np.uint8)
    return hsv, max(cd._percentile99(hsv, 2), 1.0)


def _core(box: list[float], dx: float = 0.0) -> tuple[int, int, int, int]:
    x1, y1, x2, y2 = box
    w, h = x2 - x1, y2 - y1
    return round(x1 + dx + CORE * w), round(y1 + CORE * h), round(x2 + dx - CORE * w) + 1, round(y2 - CORE * h) + 1


def _inside(a: list[float], b: list[float]) -> float:
    """The part of box a's area inside box b."""
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    area = (a[2] - a[0]) * (a[3] - a[1])
    return max(iw, 0) * max(ih, 0) / area if area > 0 else 0.0


def _sample(hsv, colourful, box: list[float]):  # type: ignore[no-untyped-def]
    """The median HSV of the colourful core pixels, or None; slid sideways when off its object."""
    h, w = colourful.shape
    bw = box[2] - box[0]

    def at(dx: float) -> tuple[float, tuple[int, int, int, int]]:
        x1, y1, x2, y2 = _core(box, dx)
        x1, x2, y1, y2 = max(x1, 0), min(x2, w), max(y1, 0), min(y2, h)
        if x2 <= x1 or y2 <= y1:
            return 0.0, (0, 0, 0, 0)
        return float(colourful[y1:y2, x1:x2].mean()), (x1, y1, x2, y2)

    frac, core = at(0.0)
    if frac < 0.5:
        # The nearest shift where half the core is colourful, then on in that direction while it
        # gets more so (the object's middle).
        found = None
        for step in range(1, round(2 * bw) + 1):
            for sign in (-1, 1):
                if found is None and at(sign * step)[0] >= 0.5:
                    found = (sign, step)
            if found is not None:
                break
        if found is None:
            return None
        sign, step = found
        while step < 3 * bw and at(sign * (step + 1))[0] >= at(sign * step)[0]:
            step += 1
        frac, core = at(sign * step)
    x1, y1, x2, y2 = core
    px = hsv[y1:y2, x1:x2][colourful[y1:y2, x1:x2]]
    return px


def fit(domains: tuple[str, ...] = DOMAINS, problems: tuple[int, ...] = CALIBRATION) -> dict[str, object]:
    """The fitted values: {"reference_value": v, "colors": {name: ([prototype, ...], n_samples)}}."""
    import cv2  # noqa: F401 (fails early without OpenCV)

    cd = _detector_module()
    # The hand-written part alone: what an earlier fit wrote has no say in this one.
    table = cd.ColorTable.from_toml(TABLE.read_text(encoding="utf-8").split(FITTED_MARK)[0])
    px = table.pixel
    images = [(d, i) for d in domains for i in problems]
    tint = px.get("tint_offset", float("inf"))
    floor = _tone_floor(cd, images)
    ceiling = _black_ceiling(cd, images)
    balanced = {
        k: _balanced(cd, DATA / k[0] / "observations" / f"problem{k[1]}.jpg", tint, floor, ceiling) for k in images
    }
    reference = float(np.median([p99 for _, p99 in balanced.values()]))
    samples: dict[str, list[tuple[float, float, float]]] = {}
    sample_domains: dict[str, list[str]] = {}  # the domain of each sample, in the same order
    white: list[tuple[float, float]] = []
    whites = []  # the images of the white samples
    for d, i in images:
        hsv, p99 = balanced[(d, i)]
        chroma = cd._chroma(hsv)
        colourful = chroma >= max(px["min_chroma"], px["chroma_over_median"] * cd._median(chroma))
        boxes = json.loads((DATA / d / "annotated_bboxes" / f"problem{i}.json").read_text())
        parsed = [(v["bbox"], *table.parse_thing(v["phrase"])) for v in boxes.values()]
        named = [(b, c) for b, c, _, _ in parsed]
        for box, color, _, thing in parsed:
            if color is None or (thing is not None and thing.name in REACH):
                continue
            if any(o is not box and c is not None and _inside(box, o) >= 0.5 for o, c in named):
                continue
            if color == cd.WHITE:
                white.append(_white_sample(hsv, box, reference / p99))
                whites.append((hsv, p99))
                continue
            pix = _sample(hsv, colourful, box)
            if pix is None or len(pix) == 0:
                continue
            h = _circular_median(pix[:, 0].astype(np.float64))
            s = float(np.median(pix[:, 1]))
            v = min(float(np.median(pix[:, 2])) * reference / p99, 255.0)  # the detector clips V too
            samples.setdefault(color, []).append((h, s, v))
            sample_domains.setdefault(color, []).append(d)
            if VERBOSE:
                print(color, d, i, round(h), round(s), round(v), file=sys.stderr)
    colors: dict[str, tuple[list[list[int]], int]] = {}
    seen_with: dict[str, list[list[str]]] = {}
    in_play = {
        d: sorted({c for c in (table.parse(p)[0] for p in _knowledge_phrases(d)) if c is not None})
        for d in domains
    }
    for color in sorted(samples):
        ss = samples[color]
        groups = [[ss[k] for k in g] for g in _groups(ss, px)]
        doms = [[sample_domains[color][k] for k in g] for g in _groups(ss, px)]
        others = [s for c, ss in samples.items() if c != color for s in ss]
        kept = sorted(
            (
                [round(_circular_median(np.array([s[0] for s in g]))) % 180]
                + [round(float(np.median([s[k] for s in g]))) for k in (1, 2)],
                # The colours in play in the scenes of the group's samples (step 6).
                sorted({c for d in ds for c in in_play[d]}),
            )
            for g, ds in zip(groups, doms)
            if len(g) >= 2 or not any(_distance(g[0], o, px) < MERGE_DISTANCE for o in others)
        )
        if kept:
            colors[color] = ([p for p, _ in kept], len(samples[color]))
            seen_with[color] = [w for _, w in kept]
    fitted: dict[str, object] = {
        "reference_value": round(reference, 1),
        "tone_floor": floor,
        "black_ceiling": ceiling,
        "colors": colors,
        "seen_with": seen_with,
    }
    if white:
        min_value = round(WHITE_VALUE_FRACTION * float(np.median([w[1] for w in white])))
        # The part of each image at least that bright (V normalised as the detector does).
        tops = [
            float((np.minimum(hsv[:, :, 2].astype(np.float64) * reference / p99, 255.0) >= min_value).mean())
            for hsv, p99 in whites
        ]
        max_sat = round(WHITE_SAT_MARGIN * float(np.median([w[0] for w in white])))
        # The unsaturated pixels' brightness in each image (their normalised value's 99th
        # percentile, read as the detector reads it): `_white_value` scales `min_value` by a
        # scene's own over their median.
        levels = [
            cd._unsat_level(cd._normalised_value(hsv, reference), hsv[:, :, 1] <= max_sat) for hsv, _ in whites
        ]
        fitted["white"] = {
            "max_sat": max_sat,
            "min_value": min_value,
            "top_fraction": round(float(np.median(tops)), 3),
            "unsat_reference": round(float(np.median(levels)), 1),
            "shade": WHITE_SHADE,
            "samples": len(white),
        }
    fitted["reach"] = _fit_reach(cd, fitted, images)
    return fitted


def _black_ceiling(cd, images: list[tuple[str, int]]) -> float:  # type: ignore[no-untyped-def]
    """The most lifted black of the calibration photos (`color_detector._black_level`): the
    detector's lift step leaves them as they are."""
    import cv2

    def black(d: str, i: int) -> float:
        rgb = cv2.cvtColor(cv2.imread(str(DATA / d / "observations" / f"problem{i}.jpg")), cv2.COLOR_BGR2RGB)
        return float(cd._black_level(rgb))

    return max(black(d, i) for d, i in images)


def _tone_floor(cd, images: list[tuple[str, int]]) -> float:  # type: ignore[no-untyped-def]
    """The darkest shadows of the calibration photos (`color_detector._shadows`, rounded down to
    0.01 so that none of them is below it): the detector's tone step leaves them as they are."""
    import math

    import cv2

    def shadows(d: str, i: int) -> float:
        rgb = cv2.cvtColor(cv2.imread(str(DATA / d / "observations" / f"problem{i}.jpg")), cv2.COLOR_BGR2RGB)
        return float(cd._shadows(np.asarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), dtype=np.uint8)))

    return math.floor(100 * min(shadows(d, i) for d, i in images)) / 100


def _knowledge_phrases(domain: str) -> list[str]:
    try:
        from vilain.models.phrases import knowledge_phrases
    except ImportError:
        sys.path.insert(0, str(ROOT / "python"))
        from vilain.models.phrases import knowledge_phrases
    return knowledge_phrases(ROOT / "knowledge" / f"{domain}.toml")


def _white_sample(hsv, box: list[float], gain: float) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """(90th percentile of S, median normalised V of the brighter half) of a box's core."""
    x1, y1, x2, y2 = _core(box)
    core = hsv[max(y1, 0) : y2, max(x1, 0) : x2].reshape(-1, 3).astype(np.float64)
    value = np.minimum(core[:, 2] * gain, 255.0)
    lit = value[value >= np.median(value)]
    return float(np.percentile(core[:, 1], 90)), float(np.median(lit))


Reach = dict[str, tuple[float, float, int]]


def _fit_reach(cd, fitted: dict[str, object], images: list[tuple[str, int]]) -> Reach:  # type: ignore[no-untyped-def]
    """{thing: (along, across, samples)}: step 5 of the module's docstring."""
    import cv2

    shipped = TABLE.read_text(encoding="utf-8").split(FITTED_MARK)[0]
    partial = dict(fitted, reach={})
    table = cd.ColorTable.from_toml(shipped + "\n" + render(partial))
    det = cd.ColorDetector(table)
    out: Reach = {}
    for name in REACH:
        along, across = [], []
        for d, i in images:
            boxes = json.loads((DATA / d / "annotated_bboxes" / f"problem{i}.json").read_text())
            for v in boxes.values():
                thing = table.parse_thing(v["phrase"])[2]
                if thing is None or thing.name != name:
                    continue
                img = cv2.imread(str(DATA / d / "observations" / f"problem{i}.jpg"))
                # The domain's knowledge file's phrases, as the detector is given them: which
                # colours are in play decides which pixels are the part's.
                phrases = _knowledge_phrases(d)
                found = [f for f in det.detect(img, phrases, color_order="bgr") if f.phrase == v["phrase"]]
                ax1, ay1, ax2, ay2 = v["bbox"]
                if len(found) != 1 or _inside(list(found[0].box), v["bbox"]) < 0.5:
                    continue  # not found, or not the part of this box
                px1, py1, px2, py2 = found[0].box
                if px2 - px1 >= py2 - py1:  # the part's long side is across the image
                    along.append(((ax2 - ax1) - (px2 - px1)) / (px2 - px1))
                    across.append((ay2 - ay1) / (py2 - py1))
                else:
                    along.append(((ay2 - ay1) - (py2 - py1)) / (py2 - py1))
                    across.append((ax2 - ax1) / (px2 - px1))
                if VERBOSE:
                    print(name, d, i, found[0].box, v["bbox"], file=sys.stderr)
        if along:
            out[name] = (round(float(np.median(along)), 2), round(float(np.median(across)), 2), len(along))
    return out


def _circular_median(hue: np.ndarray) -> float:
    """The median of hues on OpenCV's 180-step circle: taken after turning the circle so that its
    emptiest stretch is the cut (reds sit on both sides of 0)."""
    hist = np.bincount(np.round(hue).astype(np.int64) % 180, minlength=180)
    window = np.convolve(np.concatenate([hist, hist[:29]]), np.ones(30), mode="valid")[:180]
    cut = (int(np.argmin(window)) + 15) % 180
    turned = (hue - cut) % 180
    return (float(np.median(turned)) + cut) % 180


def _distance(a: tuple[float, float, float], b: tuple[float, float, float], px: dict[str, float]) -> float:
    dh = abs(a[0] - b[0])
    dh = min(dh, 180 - dh)
    return float(
        np.sqrt(
            (dh / px["hue_scale"]) ** 2
            + ((a[1] - b[1]) / px["sat_scale"]) ** 2
            + ((a[2] - b[2]) / px["val_scale"]) ** 2
        )
    )


def _groups(samples: list[tuple[float, float, float]], px: dict[str, float]) -> list[list[int]]:
    """Single-linkage groups at MERGE_DISTANCE (the samples' indices), in the samples' order
    (deterministic)."""
    parent = list(range(len(samples)))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(len(samples)):
        for j in range(i):
            if _distance(samples[i], samples[j], px) < MERGE_DISTANCE:
                parent[root(i)] = root(j)
    out: dict[int, list[int]] = {}
    for i in range(len(samples)):
        out.setdefault(root(i), []).append(i)
    return list(out.values())


def render(fitted: dict[str, object]) -> str:
    colors = fitted["colors"]
    assert isinstance(colors, dict)
    lines = [
        FITTED_MARK,
        "# Calibration half: data/prodg/{blocksworld,cooking,hanoi}/observations/problem{1,3,5,7,9}.jpg and their",
        "# annotated boxes. The even problems are the evaluation half and are never read by the fit.",
        "",
        "[balance]",
        "# V's 99th percentile is scaled to this (the median of that percentile over the calibration images).",
        f"reference_value = {fitted['reference_value']}",
        "# The darkest shadows of the calibration images (log of V's 10th percentile over its 99th): a",
        "# photo whose shadows are darker is taken to have a steeper tone curve (`color_detector._tone`).",
        f"tone_floor = {fitted['tone_floor']}",
        "# The most lifted black of the calibration images (0.1th percentile of each pixel's least channel):",
        "# a photo whose black is higher has the excess taken off (`color_detector._lift`: low contrast).",
        f"black_ceiling = {fitted['black_ceiling']}",
    ]
    seen_with = fitted.get("seen_with", {})
    assert isinstance(seen_with, dict)
    for name, (protos, n) in colors.items():
        lines += [
            "",
            f"[color.{name}]",
            f"# {n} samples",
            f"prototypes = {json.dumps(protos).replace('],[', '], [')}",
        ]
        if name in seen_with:
            lines.append(f"seen_with = {json.dumps(seen_with[name])}")
    white = fitted.get("white")
    if isinstance(white, dict):
        lines += [
            "",
            "[white]",
            f"# {white['samples']} samples. A white pixel: saturation at most `max_sat`, normalised value at",
            "# least `min_value`, and among the image's `top_fraction` brightest (the median part of a",
            "# calibration image that `min_value` leaves); a white object's shaded side: `shade` times its",
            "# lit face's value (by hand).",
            f"max_sat = {white['max_sat']}",
            f"min_value = {white['min_value']}",
            f"top_fraction = {white['top_fraction']}",
            "# `min_value` is lowered by a scene's unsaturated brightness (their normalised value's 99th",
            "# percentile) over this, the median of the calibration images' (`color_detector._white_value`).",
            f"unsat_reference = {white['unsat_reference']}",
            f"shade = {white['shade']}",
        ]
    reach = fitted.get("reach")
    if isinstance(reach, dict):
        for name, (along, across, n) in reach.items():
            lines += [
                "",
                f"[reach.{name}]",
                f"# {n} samples: the annotated box against the part the detector finds.",
                f"along = {along}",
                f"across = {across}",
            ]
    return "\n".join(lines) + "\n"


def table_text(fitted: dict[str, object], shipped: str) -> str:
    head = shipped.split(FITTED_MARK)[0].rstrip("\n") + "\n\n"
    return head + render(fitted)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    shipped = TABLE.read_text(encoding="utf-8")
    text = table_text(fit(), shipped)
    if args.write:
        TABLE.write_text(text, encoding="utf-8")
    elif args.check:
        if text != shipped:
            print(
                f"{TABLE} differs from what scripts/fit_color_table.py fits: run it with --write", file=sys.stderr
            )
            return 1
    else:
        sys.stdout.write(render(fit()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
