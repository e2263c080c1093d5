"""`python -m vilain.models detect` on every input that is not what it should be: each ends with
the documented exit status (2 for a bad input, 4 for a model that cannot run) and one line on
stderr naming the file and the reason, never a traceback; `--out` never overwrites an input and
is written whole or not at all; SIGINT and SIGTERM end it cleanly."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import time
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

import prodg
from vilain.models import ImageError, cli, load_rgb

IMAGE = prodg.image_path("hanoi", 1)
PNG = cv2.imencode(".png", cv2.imread(str(IMAGE)))[1].tobytes()
KNOWLEDGE = prodg.ROOT / "knowledge" / "hanoi.toml"
USAGE, MODELS = 2, 4


def detect(
    *args: str | Path, env: dict[str, str] | None = None, timeout: float = 120
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vilain.models", "detect", *map(str, args)],
        capture_output=True,
        text=True,
        env=dict(os.environ, **(env or {})),
        timeout=timeout,
    )


def assert_one_line(r: subprocess.CompletedProcess[str], status: int, *words: str) -> str:
    """The exit status, and stderr is one `error...` line holding every word: no traceback."""
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert r.returncode == status and len(lines) == 1 and lines[0].startswith("error"), (r.returncode, r.stderr)
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# --- images that are not images ------------------------------------------------------------------


def jpeg_bytes(w: int = 8, h: int = 8) -> bytes:
    ok, buf = cv2.imencode(".jpg", np.full((8, 8, 3), 90, np.uint8))
    assert ok
    data = bytearray(buf.tobytes())
    sof = data.index(b"\xff\xc0")
    data[sof + 5 : sof + 9] = struct.pack(">HH", h, w)
    return bytes(data)


def png_bytes(w: int, h: int) -> bytes:
    """A well-formed PNG (its chunks' CRCs right) that declares w x h pixels: libpng reads it as
    far as the pixel data."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(bytes(64))) + chunk(b"IEND", b"")


def app_segment(size: int = 65533) -> bytes:
    return b"\xff\xe1" + struct.pack(">H", size + 2) + bytes(size)


def bad_images(d: Path) -> dict[str, tuple[Path, str]]:
    """name -> (file, what the message says)."""
    source = IMAGE.read_bytes()
    out: dict[str, tuple[bytes, str]] = {
        "empty.jpg": (b"", "an empty file"),
        "cut-early.jpg": (source[: source.index(b"\xff\xc0")], "declares no size"),
        # OpenCV 4.8 decodes these without a word, the missing rows gray; 5.x refuses them.
        "cut-half.jpg": (source[: len(source) // 2], "cut-short JPEG file: no end-of-image marker"),
        "cut-end.jpg": (source[:-40], "cut-short JPEG file: no end-of-image marker"),
        "cut-half.png": (PNG[: len(PNG) // 2], "a damaged or cut-short PNG file: its 'IDAT' chunk declares"),
        # OpenCV allocated what a damaged chunk length declares (900 MB here) before failing.
        "huge-chunk.png": (
            PNG[:33] + struct.pack(">I", 905969712) + b"PLTE" + bytes(300),
            "'PLTE' chunk declares 905969712",
        ),
        "text.jpg": (b"hello, not an image\n", "not an image OpenCV can decode"),
        "no-frame.jpg": (b"\xff\xd8" + app_segment(100) + b"\xff\xd9", "declares no size"),
        "bomb.png": (png_bytes(40000, 40000), "declares 40000x40000 = 1600000000 pixels"),
        "bomb-2-30.png": (png_bytes(1 << 15, (1 << 15) + 1), "more than the limit of 64000000"),
        "bomb.jpg": (jpeg_bytes(40000, 40000), "declares 40000x40000"),
        # The frame header after 128 KiB of metadata, beyond the first read.
        "bomb-late-frame.jpg": (
            jpeg_bytes(40000, 40000)[:2] + app_segment() * 2 + jpeg_bytes(40000, 40000)[2:],
            "declares 40000x40000",
        ),
        # Fill bytes and stray bytes before the frame header, which libjpeg skips.
        "bomb-fill.jpg": (
            jpeg_bytes(40000, 40000).replace(b"\xff\xc0", b"junk\xff\xff\xff\xc0", 1),
            "declares 40000x40000",
        ),
        "bomb.gif": (b"GIF89a" + struct.pack("<HH", 65535, 65535) + bytes(8), "declares 65535x65535"),
        "bomb.bmp": (b"BM" + bytes(12) + struct.pack("<Iii", 40, 40000, -40000) + bytes(30), "declares 40000x40000"),
        "bomb.webp": (
            b"RIFF" + bytes(4) + b"WEBPVP8X" + bytes(8) + b"\xff" * 6 + bytes(4),
            "declares 16777216x16777216",
        ),
    }
    files = {}
    for name, (data, why) in out.items():
        (d / name).write_bytes(data)
        files[name] = (d / name, why)
    os.mkfifo(d / "fifo.jpg")
    files["fifo.jpg"] = (d / "fifo.jpg", "not a regular file")
    (d / "folder.jpg").mkdir()
    files["folder.jpg"] = (d / "folder.jpg", "not a regular file")
    os.symlink(d / "loop-b.jpg", d / "loop-a.jpg")
    os.symlink(d / "loop-a.jpg", d / "loop-b.jpg")
    files["loop-a.jpg"] = (d / "loop-a.jpg", "Too many levels of symbolic links")
    os.symlink(d / "nowhere.jpg", d / "dangling.jpg")
    files["dangling.jpg"] = (d / "dangling.jpg", "no such image file")
    return files


NAMES = [
    "empty.jpg",
    "cut-early.jpg",
    "cut-half.jpg",
    "cut-end.jpg",
    "cut-half.png",
    "huge-chunk.png",
    "text.jpg",
    "no-frame.jpg",
    "bomb.png",
    "bomb-2-30.png",
    "bomb.jpg",
    "bomb-late-frame.jpg",
    "bomb-fill.jpg",
    "bomb.gif",
    "bomb.bmp",
    "bomb.webp",
    "fifo.jpg",
    "folder.jpg",
    "loop-a.jpg",
    "dangling.jpg",
]


@pytest.fixture(scope="module")
def bad(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, str]]:
    files = bad_images(tmp_path_factory.mktemp("bad"))
    assert sorted(files) == sorted(NAMES)
    return files


@pytest.mark.parametrize("name", NAMES)
def test_a_bad_image_is_one_line_and_exit_2(bad: dict[str, tuple[Path, str]], name: str, tmp_path: Path) -> None:
    path, why = bad[name]
    out = tmp_path / "boxes.json"
    t = time.monotonic()
    r = detect("--image", path, "--knowledge", KNOWLEDGE, "--out", out, timeout=60)
    assert time.monotonic() - t < 30, "refused before decoding (and a FIFO is never waited on)"
    assert_one_line(r, USAGE, name, why)
    assert not out.exists()


def test_the_worker_refuses_every_bad_image_naming_it_and_serves_on(bad: dict[str, tuple[Path, str]]) -> None:
    requests = [{"id": i, "image": str(bad[name][0]), "phrases": ["green disk"]} for i, name in enumerate(NAMES, 1)]
    requests.append({"id": len(NAMES) + 1, "image": str(IMAGE), "phrases": ["green disk"]})
    r = subprocess.run(
        [sys.executable, "-m", "vilain.models.worker", "--detector", "color"],
        input="".join(json.dumps(q) + "\n" for q in requests),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    answers = [json.loads(line) for line in r.stdout.splitlines()[1:]]
    assert len(answers) == len(requests), r.stdout
    for name, a in zip(NAMES, answers):
        path, why = bad[name]
        assert (a["ok"], a["code"]) == (False, "image-unreadable"), (name, a)
        assert str(path) in a["message"] and why in a["message"], (name, a["message"])
    assert answers[-1]["ok"] and answers[-1]["detections"], answers[-1]


@pytest.mark.parametrize("name", ["bomb.png", "bomb-2-30.png", "bomb-late-frame.jpg"])
def test_above_opencvs_own_limit_is_one_line_too(bad: dict[str, tuple[Path, str]], name: str) -> None:
    # With --max-pixels raised past 2^30, OpenCV's own limit refuses: an ImageError, not cv2.error.
    path, _ = bad[name]
    r = detect("--image", path, "--knowledge", KNOWLEDGE, "--max-pixels", str(1 << 40), timeout=60)
    assert_one_line(r, USAGE, name)


def test_max_pixels_is_an_option_and_must_be_positive(tmp_path: Path) -> None:
    r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE, "--max-pixels", "1000")
    assert_one_line(r, USAGE, "problem1.jpg", "512x512 = 262144 pixels, more than the limit of 1000")
    for value in ("0", "-5", "lots"):
        r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE, "--max-pixels", value)
        assert r.returncode == USAGE and "--max-pixels" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_an_unreadable_image_is_named_with_the_reason(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "secret.jpg"
    path.write_bytes(IMAGE.read_bytes())
    if os.geteuid() != 0:  # root reads it anyway
        path.chmod(0)
        assert_one_line(detect("--image", path, "--knowledge", KNOWLEDGE), USAGE, "secret.jpg", "Permission denied")
    real_open = os.open

    def denied(p: object, *args: object, **kwargs: object) -> int:
        if str(p) == str(path):
            raise PermissionError(13, "Permission denied", str(p))
        return real_open(p, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "open", denied)
    with pytest.raises(ImageError, match=r"secret.jpg: cannot read the image \(Permission denied\)"):
        load_rgb(path)


def test_a_late_frame_header_of_a_small_image_is_found_and_decoded(tmp_path: Path) -> None:
    _, buf = cv2.imencode(".jpg", np.full((30, 40, 3), 90, np.uint8))
    data = buf.tobytes()
    path = tmp_path / "exif.jpg"
    path.write_bytes(data[:2] + app_segment() * 3 + data[2:])
    assert load_rgb(path, max_pixels=1200).shape == (30, 40, 3)
    with pytest.raises(ImageError, match="40x30 = 1200 pixels, more than the limit of 1199"):
        load_rgb(path, max_pixels=1199)


# --- the knowledge file and the weights folders ---------------------------------------------------


def odd_paths(d: Path) -> dict[str, Path]:
    os.mkfifo(d / "fifo")
    (d / "folder").mkdir()
    os.symlink(d / "loop-b", d / "loop-a")
    os.symlink(d / "loop-a", d / "loop-b")
    (d / "file").write_text("not a folder")
    return {"fifo": d / "fifo", "folder": d / "folder", "loop": d / "loop-a", "absent": d / "absent"}


@pytest.mark.parametrize("kind", ["fifo", "folder", "loop", "absent"])
def test_an_odd_knowledge_path_is_a_usage_error_naming_it(tmp_path: Path, kind: str) -> None:
    path = odd_paths(tmp_path)[kind]
    r = detect("--image", IMAGE, "--knowledge", path, timeout=60)
    assert "Traceback" not in r.stderr and r.returncode == USAGE, r.stderr
    first = r.stderr.strip().splitlines()[0]
    assert first.startswith("error") and path.name in first, r.stderr


@pytest.mark.parametrize("kind", ["fifo", "file", "loop", "absent"])
def test_an_odd_model_dir_is_exit_4_naming_the_model(tmp_path: Path, kind: str) -> None:
    paths = odd_paths(tmp_path)
    path = paths.get(kind, tmp_path / "file")
    r = detect("--image", IMAGE, "--knowledge", KNOWLEDGE, "--detector", "owlv2", "--model-dir", path, timeout=300)
    # torch absent: the install command; present: no weights in that folder.
    line = assert_one_line(r, MODELS)
    assert "pip install" in line or path.name in line, line


# --- --out never overwrites an input --------------------------------------------------------------


@pytest.fixture
def inputs(tmp_path: Path) -> tuple[Path, Path]:
    image, knowledge = tmp_path / "scene.jpg", tmp_path / "scene.toml"
    image.write_bytes(IMAGE.read_bytes())
    knowledge.write_text(KNOWLEDGE.read_text())
    return image, knowledge


def clashes(tmp_path: Path, image: Path, knowledge: Path) -> dict[str, tuple[Path, str]]:
    (tmp_path / "sub").mkdir()
    os.symlink(image, tmp_path / "image-link.jpg")
    os.link(image, tmp_path / "image-hard.jpg")
    os.symlink(knowledge, tmp_path / "sub" / "knowledge-link.toml")
    weights = tmp_path / "weights"
    weights.mkdir()
    (weights / "config.json").write_text("{}")
    package = Path(cli.__file__).resolve().parent / "color_table.toml"
    return {
        "same path": (image, "the input image"),
        "another spelling": (tmp_path / "sub" / ".." / image.name, "the input image"),
        "symlink": (tmp_path / "image-link.jpg", "the input image"),
        "hard link": (tmp_path / "image-hard.jpg", "the input image"),
        "knowledge": (knowledge, "the knowledge file"),
        "knowledge symlink": (tmp_path / "sub" / "knowledge-link.toml", "the knowledge file"),
        "weights": (weights / "config.json", "inside the --model-dir folder"),
        "package": (package, "inside the vilain package's folder"),
    }


CLASHES = [
    "same path",
    "another spelling",
    "symlink",
    "hard link",
    "knowledge",
    "knowledge symlink",
    "weights",
    "package",
]


@pytest.mark.parametrize("case", CLASHES)
def test_out_never_overwrites_an_input(tmp_path: Path, inputs: tuple[Path, Path], case: str) -> None:
    image, knowledge = inputs
    out, what = clashes(tmp_path, image, knowledge)[case]
    before = {p: p.read_bytes() for p in (image, knowledge, out)}
    r = detect("--image", image, "--knowledge", knowledge, "--model-dir", tmp_path / "weights", "--out", out)
    assert_one_line(r, USAGE, "refusing to overwrite an input", what)
    assert {p: p.read_bytes() for p in before} == before


def test_out_through_a_symlink_to_a_new_file_writes_its_target(tmp_path: Path, inputs: tuple[Path, Path]) -> None:
    image, knowledge = inputs
    link, target = tmp_path / "boxes.json", tmp_path / "real" / "boxes.json"
    target.parent.mkdir()
    os.symlink(target, link)
    r = detect("--image", image, "--knowledge", knowledge, "--out", link)
    assert r.returncode == 0, r.stderr
    assert link.is_symlink() and '"detections"' in target.read_text()
    assert sorted(p.name for p in target.parent.iterdir()) == ["boxes.json"], "no temporary file left"


def test_out_is_written_whole_or_not_at_all(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "boxes.json"
    out.write_text("the old boxes")
    out.chmod(0o640)

    def interrupted(*args: object) -> None:
        raise cli.Interrupted(signal.SIGTERM)

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(cli.Interrupted):
        cli.write_whole(out, '{"detections": []}\n')
    assert out.read_text() == "the old boxes"
    assert [p.name for p in tmp_path.iterdir()] == ["boxes.json"], "the temporary file was removed"
    monkeypatch.undo()
    cli.write_whole(out, '{"detections": []}\n')
    assert out.read_text() == '{"detections": []}\n' and (out.stat().st_mode & 0o777) == 0o640
    fresh = tmp_path / "new" / "boxes.json"
    cli.write_whole(fresh, "{}\n")
    umask = os.umask(0)
    os.umask(umask)
    assert fresh.stat().st_mode & 0o777 == 0o666 & ~umask, "the mode a plain write gives"


# --- signals ---------------------------------------------------------------------------------------


def slow_detector(tmp_path: Path) -> tuple[dict[str, str], Path]:
    """An environment whose ColorDetector signals `started`, then takes a minute."""
    site = tmp_path / "site"
    site.mkdir()
    started = tmp_path / "started"
    (site / "sitecustomize.py").write_text(
        "import time\n"
        "import vilain.models.color_detector as cd\n"
        "def slow(self, *a, **k):\n"
        f"    open({str(started)!r}, 'w').close()\n"
        "    time.sleep(60)\n"
        "cd.ColorDetector.detect = slow\n"
    )
    private = tmp_path / "tmp"
    private.mkdir()
    return {"PYTHONPATH": str(site), "TMPDIR": str(private)}, started


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_detect_with_one_line_and_nothing_left(tmp_path: Path, sig: signal.Signals) -> None:
    env, started = slow_detector(tmp_path)
    out = tmp_path / "out" / "boxes.json"
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vilain.models",
            "detect",
            *("--image", IMAGE),
            *("--knowledge", KNOWLEDGE),
            "--out",
            out,
        ],
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, **env),
    )
    try:
        wait_for(started.exists, 60, "the detector started")
        p.send_signal(sig)
        _, err = p.communicate(timeout=10)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == -sig, (p.returncode, err)
    assert err.strip() == f"error: interrupted by {sig.name}", err
    assert not out.exists() and not out.parent.exists()
    assert list(Path(env["TMPDIR"]).iterdir()) == []


def wait_for(cond: Callable[[], bool], seconds: float, what: str) -> None:
    t = time.monotonic()
    while not cond():
        assert time.monotonic() - t < seconds, f"timed out waiting: {what}"
        time.sleep(0.05)


def test_main_in_process_returns_128_plus_the_signal(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def interrupted(*args: object, **kwargs: object) -> None:
        raise cli.Interrupted(signal.SIGINT)

    monkeypatch.setattr(cli, "knowledge_phrases", interrupted)
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    assert cli.main(["detect", "--image", str(IMAGE), "--knowledge", str(KNOWLEDGE)]) == 128 + signal.SIGINT
    assert capsys.readouterr().err.strip() == "error: interrupted by SIGINT"
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before, "the handlers are restored"


@pytest.mark.parametrize("phrases", ["green disk", b"green disk"])
def test_one_string_for_the_phrases_is_a_type_error_not_no_boxes(phrases: Any) -> None:
    # Issue 23, item 7: a str is a sequence of characters, so `detect(img, "green disk")` read ten
    # one-letter phrases and returned [] without a word. The image has green disks (hanoi 1), so
    # the list spelling of the same phrase finds them.
    from vilain.models import ColorDetector

    img = load_rgb(IMAGE)
    assert ColorDetector().detect(img, ["green disk"], color_order="rgb"), "the phrase in a list finds the disks"
    with pytest.raises(TypeError, match="expected a list of phrases"):
        ColorDetector().detect(img, phrases, color_order="rgb")
