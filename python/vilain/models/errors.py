"""Closed set of perception errors, each with a stable code and the CLI exit status it maps to.
They are `vilain.Error`s: one hierarchy for the package, `except vilain.Error` catches them."""

from __future__ import annotations

from vilain.errors import Error
from vilain.errors import KnowledgeError as _CoreKnowledgeError


class ModelError(Error):
    """Base of the errors below; `code` is stable across releases, `exit_status` is the CLI's."""

    code = "model"
    exit_status = 4


class ModelsNotInstalledError(ModelError):
    """torch / transformers (the `models` extra) are not importable."""

    code = "models-not-installed"


class MissingWeightsError(ModelError):
    """A model's weights are neither in the given folder nor in the local Hugging Face cache."""

    code = "missing-weights"


class DeviceError(ModelError):
    """A `device` that is no device (`gpu`), or one this machine lacks (`cuda` without CUDA): a
    usage error, exit status 2 like a bad argument."""

    code = "bad-device"
    exit_status = 2


class KnowledgeError(_CoreKnowledgeError, ValueError):
    """A knowledge file that cannot be read for its phrases."""

    code = "knowledge"
