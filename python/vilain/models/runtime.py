"""What the neural models share: importing torch and transformers only when a model is built,
finding weights on this machine only (never the network), and choosing the device.

Weights come from `model_dir` when given (a folder written by `save_pretrained` or
`huggingface-cli download --local-dir`), else from the local Hugging Face cache. Every
`from_pretrained` gets `local_files_only=True`: that is the guarantee that no weights download
at run time. And while loading, `offline()` switches huggingface_hub's offline flag on, so that
it makes no request of its own either (tests/models/test_neural.py refuses every name lookup
and connect while a model loads from the cache).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .errors import DeviceError, MissingWeightsError, ModelsNotInstalledError

INSTALL = "pip install 'vilain[models]'  (torch, transformers, pillow)"


def import_models() -> tuple[Any, Any]:
    """(torch, transformers), or ModelsNotInstalledError saying how to install them."""
    try:
        import torch
        import transformers
    except ImportError as e:
        raise ModelsNotInstalledError(
            f"the neural models need torch and transformers ({e.name} is missing): {INSTALL}"
        ) from e
    return torch, transformers


def download_hint(model_id: str) -> str:
    return (
        f"on a machine with network access run `huggingface-cli download {model_id} --local-dir DIR`, "
        f"copy DIR here and pass --model-dir DIR (or model_dir=DIR); or fill this machine's Hugging Face cache "
        f"with `huggingface-cli download {model_id}`"
    )


def resolve_weights(model_id: str, model_dir: str | os.PathLike[str] | None) -> str:
    """The local folder or cached repo id to load `model_id` from; MissingWeightsError when absent."""
    if model_dir is not None:
        folder = Path(model_dir)
        if not (folder / "config.json").is_file():
            raise MissingWeightsError(
                f"no weights for {model_id} in `{folder}` (no config.json there): {download_hint(model_id)}"
            )
        return str(folder)
    try:
        from huggingface_hub import try_to_load_from_cache
    except ImportError as e:
        raise ModelsNotInstalledError(f"huggingface_hub is missing: {INSTALL}") from e
    found = try_to_load_from_cache(model_id, "config.json")
    if not isinstance(found, str):
        raise MissingWeightsError(
            f"no weights for {model_id} in the local Hugging Face cache: {download_hint(model_id)}"
        )
    return model_id


DEVICES = "auto, cpu, cuda or cuda:N"


@contextlib.contextmanager
def offline() -> Iterator[None]:
    """huggingface_hub's offline flag on while loading. `local_files_only=True` keeps the weights
    local, but the hub still makes requests of its own: building a request's headers fetches
    its registry of agent harnesses from huggingface.co (huggingface_hub 1.x; a name lookup, and a
    time-out where there is no network). The flag is read once, at import, from HF_HUB_OFFLINE
    into `huggingface_hub.constants.HF_HUB_OFFLINE`: setting the variable now would do nothing,
    so the constant is what is set here, and restored after."""
    try:
        from huggingface_hub import constants
    except ImportError:  # resolve_weights has said what to install before any load gets here
        yield
        return
    saved = constants.HF_HUB_OFFLINE
    constants.HF_HUB_OFFLINE = True
    try:
        yield
    finally:
        constants.HF_HUB_OFFLINE = saved


def pick_device(device: str | None) -> tuple[Any, Any]:
    """(torch.device, dtype): CUDA in half precision when present, else CPU in float32.
    `device` ("cpu", "cuda", "cuda:1", "auto"/None) overrides the choice; DeviceError for a
    string that is no device, a device type other than these, or a CUDA device this machine
    lacks (checked here, before any weights load)."""
    torch, _ = import_models()
    if device in (None, "auto"):
        device = "cuda" if torch.cuda.is_available() else "cpu"
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError, ValueError) as e:
        raise DeviceError(f"device `{device}` is not a device: expected {DEVICES}") from e
    if dev.type not in ("cpu", "cuda"):
        raise DeviceError(f"device `{device}` is not supported: expected {DEVICES}")
    if dev.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if count == 0:
            raise DeviceError(f"device `{device}`: CUDA is not available on this machine; use cpu (or auto)")
        if dev.index is not None and dev.index >= count:
            raise DeviceError(f"device `{device}`: this machine has {count} CUDA device(s), cuda:0 to cuda:{count - 1}")
    dtype = torch.float16 if dev.type == "cuda" else torch.float32
    return dev, dtype


def load_pretrained(cls: Any, model_id: str, model_dir: str | os.PathLike[str] | None, **kwargs: Any) -> Any:
    """`cls.from_pretrained` on local files only, with a MissingWeightsError naming the model."""
    source = resolve_weights(model_id, model_dir)
    with offline():
        try:
            return cls.from_pretrained(source, local_files_only=True, **kwargs)
        except OSError as e:
            raise MissingWeightsError(f"cannot load {model_id} from `{source}`: {e}; {download_hint(model_id)}") from e


class Pretrained:
    """A transformers processor and its model, loaded once from local files onto one device: what
    every neural detector and captioner does first (they subclass it).

    The classes are named as transformers exports them, so that building the subclass is the
    first moment torch is imported. `_inputs()` moves a processor's output to the model's device,
    floating-point tensors in the model's precision.
    """

    def __init__(
        self,
        processor_class: str,
        model_class: str,
        model_id: str,
        model_dir: str | os.PathLike[str] | None,
        device: str | None,
    ) -> None:
        self._torch, transformers = import_models()
        self.model_id = model_id
        self.device, self.dtype = pick_device(device)
        self.processor = load_pretrained(getattr(transformers, processor_class), model_id, model_dir)
        net = load_pretrained(getattr(transformers, model_class), model_id, model_dir)
        self.model = net.to(self.device, self.dtype).eval()

    def _inputs(self, batch: Any) -> dict[str, Any]:
        return {
            k: (v.to(self.device, self.dtype) if v.is_floating_point() else v.to(self.device)) for k, v in batch.items()
        }
