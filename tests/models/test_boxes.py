"""`boxes.keep_best`, where every neural detector's raw boxes become a scene the core accepts:
no box without area, one box per object and phrase (NMS), at most the core's 256."""

from __future__ import annotations

import json

from vilain.models import Detection, to_json
from vilain.models.boxes import MAX_DETECTIONS, is_degenerate, keep_best, nms


def test_boxes_without_area_as_written_are_dropped() -> None:
    flat = [
        Detection("disk", (5.0, 5.0, 5.0, 9.0)),  # zero width
        Detection("disk", (0.0, 120.0, 10.0, 120.0)),  # clipped to the bottom edge: zero height
        Detection("disk", (1.0, 1.0, 1.004, 5.0)),  # rounds to x2 == x1 in the file
        Detection("disk", (9.0, 1.0, 3.0, 5.0)),  # inverted
    ]
    thin = Detection("disk", (1.0, 1.0, 1.01, 5.0))
    assert all(is_degenerate(d.box) for d in flat) and not is_degenerate(thin.box)
    assert keep_best([*flat, thin]) == [thin]
    # What is kept writes boxes with x2 > x1 and y2 > y1.
    (written,) = json.loads(to_json(keep_best([*flat, thin])))["detections"]
    assert written["bbox"][2] > written["bbox"][0] and written["bbox"][3] > written["bbox"][1]


def test_nms_is_per_phrase_and_keeps_the_best_score() -> None:
    best = Detection("green disk", (10.0, 10.0, 50.0, 50.0), 0.9)
    same_object = Detection("green disk", (12.0, 12.0, 52.0, 52.0), 0.6)  # IoU ~0.82
    other_phrase = Detection("blue disk", (12.0, 12.0, 52.0, 52.0), 0.5)
    apart = Detection("green disk", (40.0, 10.0, 80.0, 50.0), 0.4)  # IoU 1/7 with `best`
    assert keep_best([same_object, apart, best, other_phrase]) == [best, other_phrase, apart]
    assert keep_best([same_object, apart, best, other_phrase], nms_iou=None) == [best, same_object, other_phrase, apart]
    # A box suppressed by a suppressed box survives: greedy NMS in priority order.
    assert nms([(0, 0, 10, 10), (0, 0, 10, 16), (0, 0, 10, 24)], 0.6) == [0, 2]


def test_at_most_the_cores_256_boxes_the_best_kept_deterministically() -> None:
    many = [Detection("disk", (i * 3.0, 0.0, i * 3.0 + 2.0, 2.0), (i * 7919 % 1000) / 1000) for i in range(1000)]
    kept = keep_best(many)
    assert len(kept) == MAX_DETECTIONS == 256
    cut = sorted((d.score for d in many), reverse=True)[255]
    assert all(d.score >= cut for d in kept)
    assert [d.score for d in kept] == sorted((d.score for d in kept), reverse=True)
    assert keep_best(list(reversed(many))) == kept
    assert len(keep_best(many, limit=10)) == 10
