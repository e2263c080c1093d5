"""`python -m vilain.models detect`: an image and a knowledge file in, a detections JSON out.

    python -m vilain.models detect --image IMG --knowledge K.toml \\
        [--detector color|grounding-dino|owlv2] [--captioner none|blip2] \\
        [--model-dir DIR] [--captioner-dir DIR] [--device auto|cpu|cuda] [--out detections.json]

Writes vilain's detections file (`{"image_size": [w, h], "detections": [{"phrase", "bbox",
"score", "caption"}]}`) to `--out`, or to stdout without it; `vilain interpret --detections`
reads it back, so a run can be repeated on the same boxes. The Rust `vilain interpret --image`
runs this command and then reads the file.

Exit status: 0 written; 2 usage error (bad arguments, unreadable image or knowledge file, a
`--device` that is no device or that this machine lacks);
4 the chosen model cannot run here: torch/transformers not installed, or its weights are not on
this machine. The message on stderr says which and the command that fixes it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .contract import Captioner, Detector, ImageError, load_rgb, to_json, with_captions
from .errors import KnowledgeError, ModelError
from .phrases import knowledge_phrases

OK, USAGE, MODELS = 0, 2, 4
DETECTORS = ("color", "grounding-dino", "owlv2")
CAPTIONERS = ("none", "blip2")


def make_detector(name: str, model_dir: str | None, device: str | None) -> Detector:
    if name == "color":
        from .color_detector import ColorDetector

        return ColorDetector()
    if name == "grounding-dino":
        from .grounding_dino import GroundingDinoDetector

        return GroundingDinoDetector(model_dir=model_dir, device=device)
    from .owlv2 import Owlv2Detector

    return Owlv2Detector(model_dir=model_dir, device=device)


def make_captioner(name: str, model_dir: str | None, device: str | None) -> Captioner | None:
    if name == "none":
        return None
    from .blip2 import Blip2Captioner

    return Blip2Captioner(model_dir=model_dir, device=device)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m vilain.models", description="Perception for vilain.")
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("detect", help="detect the knowledge file's objects on an image, write detections JSON")
    d.add_argument("--image", required=True, type=Path)
    d.add_argument("--knowledge", required=True, type=Path)
    d.add_argument("--detector", choices=DETECTORS, default="color")
    d.add_argument("--captioner", choices=CAPTIONERS, default="none")
    d.add_argument("--model-dir", help="local folder with the detector's weights (default: the HF cache)")
    d.add_argument("--captioner-dir", help="local folder with the captioner's weights (default: the HF cache)")
    d.add_argument("--device", default="auto", help="auto (CUDA when present), cpu, cuda, cuda:N")
    d.add_argument("--out", type=Path, help="where to write the detections JSON (default: stdout)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = parser().parse_args(argv)
    except SystemExit as e:  # argparse prints its own message; keep our exit status contract
        return OK if e.code == 0 else USAGE
    try:
        phrases = knowledge_phrases(args.knowledge)
        rgb = load_rgb(args.image)
    except (KnowledgeError, ImageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return USAGE
    try:
        detector = make_detector(args.detector, args.model_dir, args.device)
        detections = detector.detect(rgb, phrases, color_order="rgb")
        captioner = make_captioner(args.captioner, args.captioner_dir, args.device)
        detections = with_captions(captioner, rgb, detections)
    except ModelError as e:
        print(f"error [{e.code}]: {e}", file=sys.stderr)
        return e.exit_status
    text = to_json(detections, (rgb.shape[1], rgb.shape[0]))
    if args.out is None:
        sys.stdout.write(text)
    else:
        try:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            args.out.write_text(text, "utf-8")
        except OSError as e:
            print(f"error: cannot write `{args.out}`: {e.strerror}", file=sys.stderr)
            return USAGE
    return OK
