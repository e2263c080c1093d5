"""`python -m vilain.models detect` as `vilain interpret --image` runs it: a subprocess, its exit
status and the file it writes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import pytest

import prodg
from vilain.models import Detection, from_json


def detect(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    e = dict(os.environ, **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "vilain.models", "detect", *args], capture_output=True, text=True, env=e, timeout=120
    )


IMAGE = str(prodg.image_path("hanoi", 1))
KNOWLEDGE = str(prodg.ROOT / "knowledge" / "hanoi.toml")


def test_writes_the_detections_file_with_the_image_size(tmp_path: Path) -> None:
    out = tmp_path / "sub" / "det.json"
    r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE, "--out", str(out))
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["image_size"] == [512, 512]
    dets = from_json(out.read_text())
    assert sorted(d.phrase for d in dets) == sorted(["wooden stick"] * 3 + ["green disk", "blue disk", "pink disk"])
    truth = prodg.annotated_boxes("hanoi", 1)
    assert len(prodg.match(dets, truth)) == len(truth)


def test_stdout_without_out() -> None:
    r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["detections"]


def test_usage_errors_exit_2_and_name_the_file(tmp_path: Path) -> None:
    r = detect("--image", str(tmp_path / "none.jpg"), "--knowledge", KNOWLEDGE)
    assert r.returncode == 2 and "none.jpg" in r.stderr
    bad = tmp_path / "k.toml"
    bad.write_text("domain = 'x'\n[[object]]\nname = 'a'\n")
    r = detect("--image", IMAGE, "--knowledge", str(bad))
    assert r.returncode == 2 and "k.toml" in r.stderr and "phrase" in r.stderr
    r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE, "--detector", "yolo")
    assert r.returncode == 2 and "yolo" in r.stderr
    r = detect("--image", IMAGE)
    assert r.returncode == 2 and "--knowledge" in r.stderr


def test_missing_weights_exit_4_with_the_model_and_the_download_command(tmp_path: Path) -> None:
    r = detect(
        "--image", IMAGE, "--knowledge", KNOWLEDGE, "--detector", "grounding-dino", "--model-dir", str(tmp_path / "w")
    )
    assert r.returncode == 4, r.stderr
    # Either torch is not installed (the install command) or the weights are absent (the model).
    assert "pip install" in r.stderr or ("grounding-dino" in r.stderr and "huggingface-cli download" in r.stderr)


def test_missing_models_exit_4_with_the_install_command(tmp_path: Path) -> None:
    # A sitecustomize that hides torch: what a `vision`-only install sees.
    hide = tmp_path / "hide"
    hide.mkdir()
    (hide / "sitecustomize.py").write_text(
        "import sys\nclass _Hide:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('torch', 'transformers'):\n"
        "            raise ImportError(name=name)\n"
        "sys.meta_path.insert(0, _Hide())\n"
    )
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "vilain.models",
            "detect",
            "--image",
            IMAGE,
            "--knowledge",
            KNOWLEDGE,
            "--detector",
            "owlv2",
        ],
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(hide)),
        timeout=120,
    )
    assert r.returncode == 4, r.stderr
    assert "pip install 'vilain[models]'" in r.stderr


def test_importing_the_package_does_not_import_torch() -> None:
    code = (
        "import sys, vilain.models\n"
        "from vilain.models import ColorDetector, Detection\n"
        "ColorDetector().detect(sys.argv[1], ['green disk'])\n"
        "import vilain.models.cli, vilain.models.runtime\n"
        "assert 'torch' not in sys.modules and 'transformers' not in sys.modules, 'torch imported'\n"
    )
    r = subprocess.run([sys.executable, "-c", code, IMAGE], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr


def test_a_captioner_that_loses_boxes_is_a_model_error(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from vilain.models import cli

    class Short:
        def caption(self, image: object, detections: Sequence[Detection], color_order: str = "bgr") -> list[str]:
            return ["one caption"]  # for six boxes

    monkeypatch.setattr(cli, "make_captioner", lambda *args: Short())
    code = cli.main(["detect", "--image", IMAGE, "--knowledge", KNOWLEDGE, "--captioner", "blip2"])
    err = capsys.readouterr().err
    assert code == 4, err
    assert "error [model]: the captioner gave 1 captions for 6 boxes" in err
