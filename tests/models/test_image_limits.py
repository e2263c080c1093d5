"""Images are checked before they are decoded: the header's declared size against a pixel
limit, and only regular, non-empty files are read. A 656 KB PNG declaring 15000 x 15000 pixels
took the detector 32 s and 5.8 GB (issue 23)."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

import prodg
import vilain
from vilain.models import ColorDetector, ImageError, load_rgb
from vilain.models.header import MAX_PIXELS, declared_size


def png_header(w: int, h: int) -> bytes:
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + struct.pack(">II", w, h) + bytes(9)


@pytest.mark.parametrize("ext", [".png", ".jpg", ".bmp", ".webp", ".tiff"])
def test_the_declared_size_is_the_decoded_size(tmp_path: Path, ext: str) -> None:
    # Encoded by OpenCV (an independent writer), read back by the header alone.
    img = np.zeros((37, 53, 3), np.uint8)
    ok, buf = cv2.imencode(ext, img)
    assert ok
    head = buf.tobytes()[: 1 << 16]
    expected = None if ext == ".tiff" else (53, 37)  # TIFF is left to OpenCV's own limit
    assert declared_size(head) == expected


def test_a_prodg_jpeg_declares_its_size() -> None:
    with open(prodg.image_path("hanoi", 1), "rb") as f:
        assert declared_size(f.read(1 << 16)) == (512, 512)


def test_a_bomb_is_refused_before_decoding(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(png_header(15000, 15000))
    t = time.perf_counter()
    with pytest.raises(ImageError, match=r"15000x15000 = 225000000 pixels, more than the limit of 64000000"):
        load_rgb(bomb)
    assert time.perf_counter() - t < 5, "nothing was decoded"
    assert MAX_PIXELS == 64_000_000
    with pytest.raises(ImageError, match="more than the limit of 100"):
        load_rgb(prodg.image_path("hanoi", 1), max_pixels=100)
    # The same through the detector and the interpreter: a vilain.Error, not a traceback.
    with pytest.raises(vilain.Error):
        ColorDetector().detect(bomb, ["green disk"])


def test_empty_files_folders_and_fifos_are_named(tmp_path: Path) -> None:
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    with pytest.raises(ImageError, match="an empty file, not an image"):
        load_rgb(empty)
    with pytest.raises(ImageError, match="not a regular file"):
        load_rgb(tmp_path)
    fifo = tmp_path / "fifo.jpg"
    os.mkfifo(fifo)
    with pytest.raises(ImageError, match="not a regular file"):
        load_rgb(fifo)
    with pytest.raises(ImageError, match="no such image file"):
        load_rgb(tmp_path / "absent.jpg")


def test_the_worker_takes_the_limit_per_request(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(png_header(15000, 15000))
    lines = "\n".join(
        [
            f'{{"id": 1, "image": "{bomb}", "phrases": ["green disk"]}}',
            f'{{"id": 2, "image": "{prodg.image_path("hanoi", 1)}", "phrases": ["green disk"], "max_pixels": 10}}',
            f'{{"id": 3, "image": "{prodg.image_path("hanoi", 1)}", "phrases": ["green disk"], "max_pixels": 0}}',
        ]
    )
    r = subprocess.run(
        [sys.executable, "-m", "vilain.models.worker", "--detector", "color"],
        input=lines + "\n",
        capture_output=True,
        text=True,
        timeout=120,
    )
    answers = [__import__("json").loads(x) for x in r.stdout.splitlines()[1:]]
    assert [(a["id"], a["ok"], a.get("code")) for a in answers] == [
        (1, False, "image-unreadable"),
        (2, False, "image-unreadable"),
        (3, False, "bad-request"),
    ], answers
