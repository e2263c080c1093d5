"""vilain_models: perception for vilain (detectors and captioners)."""
from .color_detector import ColorDetector, ColorTable
from .contract import Captioner, Detection, Detector, ImageError, from_json, load_rgb, to_json

__all__ = ["Captioner", "ColorDetector", "ColorTable", "Detection", "Detector", "ImageError", "from_json", "load_rgb", "to_json"]
