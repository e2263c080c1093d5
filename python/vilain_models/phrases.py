"""The detector queries of a knowledge file, without the bindings when they are not installed.

With `vilain` importable its `Knowledge(path).phrases` is the answer (the Rust core's reading).
Otherwise the file is read with tomllib for the queries only: `[detector] queries` when given,
else the `[[object]] phrase` entries in file order, as the core defaults them. Nothing else of
the schema is interpreted here.
"""

from __future__ import annotations

import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.9 and 3.10: the same parser, as a package
    import tomli as tomllib
from pathlib import Path

from .errors import KnowledgeError


def knowledge_phrases(path: str | Path) -> list[str]:
    path = Path(path)
    try:
        import vilain  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        return _read_phrases(path)
    try:
        return list(vilain.Knowledge(str(path)).phrases)
    except (vilain.KnowledgeError, vilain.FileError) as e:
        # The core's located message, as this package's error (a usage error of `detect`).
        raise KnowledgeError(str(e)) from e


def _read_phrases(path: Path) -> list[str]:
    """The queries by the file's TOML alone, for when the bindings are not installed."""
    try:
        doc = tomllib.loads(path.read_text("utf-8"))
    except OSError as e:
        raise KnowledgeError(f"{path}: cannot read the knowledge file: {e.strerror}") from e
    except tomllib.TOMLDecodeError as e:
        raise KnowledgeError(f"{path}: not TOML: {e}") from e
    queries = doc.get("detector", {}).get("queries") or []
    if not queries:
        for i, rule in enumerate(doc.get("object", [])):
            phrase = rule.get("phrase") if isinstance(rule, dict) else None
            if not isinstance(phrase, str) or not phrase.strip():
                raise KnowledgeError(f"{path}: [[object]] #{i + 1} has no `phrase`")
            queries.append(phrase)
    if not queries:
        raise KnowledgeError(f"{path}: no [[object]] phrases, so there is nothing to detect")
    return [str(q) for q in queries]
