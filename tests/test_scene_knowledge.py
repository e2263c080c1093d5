"""Knowledge files and scenes: what the perception side (`vilain.models`) builds on."""

from __future__ import annotations

import json

import pytest
import vilain
from conftest import PRODG, ROOT


def test_phrases_are_the_detector_queries_in_file_order() -> None:
    k = vilain.Knowledge(ROOT / "knowledge" / "hanoi.toml")
    assert k.domain == "hanoi"
    assert k.phrases[:4] == ["wooden stick", "green disk", "blue disk", "pink disk"]
    assert 0 < k.box_threshold < 1 and 0 < k.text_threshold < 1


def test_objects_from_detections_follow_the_rules() -> None:
    k = vilain.Knowledge(ROOT / "knowledge" / "hanoi.toml")
    # Pegs are numbered left to right, whatever order the detector reports them in.
    scene = vilain.Scene.from_detections(
        [
            {"phrase": "wooden stick", "bbox": [300, 10, 310, 200], "score": 0.9},
            {"phrase": "wooden stick", "bbox": [100, 10, 110, 200], "score": 0.8, "caption": "a stick"},
            {"phrase": "green disk", "bbox": [80, 180, 130, 195]},
        ],
        image_size=(512, 512),
    )
    assert len(scene) == 3 and scene.image_size == (512, 512)
    # (name, type, index of the box that became it): the left stick is detections[1].
    objs = k.objects(scene)
    assert ("peg1", None, 1) in objs and ("peg2", None, 0) in objs and ("green_disk1", None, 2) in objs
    assert scene.detections[1]["caption"] == "a stick" and scene.detections[0]["score"] == 0.9
    assert list(scene.detections[0]["bbox"]) == [300.0, 10.0, 310.0, 200.0]


def test_prodg_json_round_trip_and_typed_objects() -> None:
    k = vilain.Knowledge(ROOT / "knowledge" / "cooking.toml")
    s = vilain.Scene.load(PRODG / "cooking" / "annotated_bboxes" / "problem1.json")
    again = vilain.Scene.from_json(s.to_json())
    assert again.detections == s.detections and again == s
    # ProDG's layout has no image size; vilain's keeps it.
    sized = vilain.Scene.from_detections(s.detections, image_size=(512, 512))
    assert vilain.Scene.from_json(sized.to_json()).image_size == (512, 512)
    assert vilain.Scene.from_json(s.to_prodg_json()).detections == s.detections
    objs = {name: ty for name, ty, _ in k.objects(s)}
    truth = vilain.Problem(PRODG / "cooking" / "problems" / "problem1.pddl")
    assert objs == dict(truth.objects)
    assert json.loads(s.to_json())


@pytest.mark.parametrize("score", [float("nan"), float("inf"), -0.1, 2.0])
def test_a_score_off_zero_to_one_is_a_scene_error(score: float) -> None:
    with pytest.raises(vilain.SceneError, match=r"the score .* is not a number in \[0, 1\]"):
        vilain.Scene.from_detections([{"phrase": "red cube", "bbox": [0, 0, 1, 1], "score": score}])


def test_knowledge_from_toml() -> None:
    k = vilain.Knowledge.from_toml('domain = "d"\n[[object]]\nphrase = "red cube"\nname = "cube"\n')
    assert k.phrases == ["red cube"] and k.domain == "d"
    s = vilain.Scene.from_detections([{"phrase": "Red Cube", "bbox": [0, 0, 1, 1]}])
    assert k.objects(s) == [("cube", None, 0)]


def test_with_fixtures_puts_the_calibrated_boxes_in_a_detectors_scene() -> None:
    # What `Interpreter.scene` gives an image, as the CLI's --image does: the detector's boxes
    # plus knowledge/cooking.toml's four [[fixture]] boxes (fractions of the image, read off the
    # file by hand: the counter is [0.1, 0.6488, 0.9337, 0.9993]), and a detector box for a
    # fixed phrase replaced by the fixture's.
    k = vilain.Knowledge(ROOT / "knowledge" / "cooking.toml")
    detected = [
        {"phrase": "red tomato", "bbox": [10, 20, 30, 40], "score": 0.9},
        {"phrase": "black countertop", "bbox": [0, 0, 5, 5], "score": 0.5},
    ]
    scene = k.with_fixtures(vilain.Scene.from_detections(detected, (1000, 500)))
    boxes = [(d["phrase"], [round(v, 1) for v in d["bbox"]], d.get("source")) for d in scene.detections]
    assert boxes[0] == ("red tomato", [10.0, 20.0, 30.0, 40.0], None)
    assert ("black countertop", [100.0, 324.4, 933.7, 499.6], "fixture") in boxes
    assert [b for b in boxes if b[0] == "black countertop"] == [
        ("black countertop", [100.0, 324.4, 933.7, 499.6], "fixture")
    ]
    assert sum(b[0] == "black robotic gripper" for b in boxes) == 2 and len(boxes) == 5
    # The fixtures become the objects the file's comments name them (`# counter`, `# a_bot`, ...).
    assert {name for name, _, _ in k.objects(scene)} >= {"a_bot", "b_bot", "counter", "cutting_board"}
    # Without an image size a fraction has nothing to scale to: the scene is as it was.
    bare = vilain.Scene.from_detections(detected)
    assert k.with_fixtures(bare) == bare


def test_the_provenance_says_how_each_fixture_box_was_obtained() -> None:
    # Issue 20: the objects' provenance names each fixture and says where its box came from: the
    # knowledge file's calibrated box in the camera's frame, scaled to the image, not located in
    # the image (so a reader knows it holds only for the framing it was calibrated in).
    d = PRODG / "cooking"
    k = vilain.Knowledge(ROOT / "knowledge" / "cooking.toml")
    fixed = {"counter", "cutting_board", "a_bot", "b_bot"}
    ann = json.loads((d / "annotated_bboxes" / "problem1.json").read_text())
    detected = [{"phrase": v["phrase"], "bbox": v["bbox"]} for label, v in ann.items() if label not in fixed]
    scene = k.with_fixtures(vilain.Scene.from_detections(detected, (512, 512)))
    instruction = (d / "instructions" / "problem1.txt").read_text().strip()
    out = vilain.Interpreter(d / "domain.pddl", ROOT / "knowledge" / "cooking.toml").interpret(scene, instruction)
    objects = out.trace["provenance"][0]
    assert objects["estimator"].startswith("knowledge rules; boxes from [[fixture]]: ")
    assert set(objects["estimator"].split(": ", 1)[1].split(", ")) == fixed
    assert len(objects["details"]) == 4
    for line in objects["details"]:
        assert line.startswith("fixture: ") and line.split(" ")[1] in fixed, line
        assert line.endswith(
            "(the knowledge file's calibrated box in the camera's frame, scaled to the image; not located in it)"
        )
