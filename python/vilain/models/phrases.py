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
    except vilain.Error as e:
        # The core's located message, as this package's error (a usage error of `detect`):
        # `Knowledge` raises KnowledgeError, an unreadable file included; any vilain error of it
        # is about the knowledge file all the same.
        raise KnowledgeError(str(e)) from e


def _read_phrases(path: Path) -> list[str]:
    """The queries by the file's TOML alone, for when the bindings are not installed. Each entry
    it reads is type-checked: a wrong one is a KnowledgeError naming it, never a crash."""
    try:
        doc = tomllib.loads(path.read_text("utf-8"))
    except OSError as e:
        raise KnowledgeError(f"{path}: cannot read the knowledge file: {e.strerror}") from e
    except UnicodeDecodeError as e:
        raise KnowledgeError(f"{path}: not UTF-8 text (byte {e.start}): a knowledge file is TOML, UTF-8") from e
    except tomllib.TOMLDecodeError as e:
        raise KnowledgeError(f"{path}: not TOML: {e}") from e
    detector = doc.get("detector", {})
    if not isinstance(detector, dict):
        raise KnowledgeError(f"{path}: `detector` must be a table ([detector]), got {_kind(detector)}")
    queries = detector.get("queries", [])
    if not isinstance(queries, list):
        raise KnowledgeError(f"{path}: [detector] `queries` must be an array of phrases, got {_kind(queries)}")
    for i, q in enumerate(queries):
        if not isinstance(q, str) or not q.strip():
            raise KnowledgeError(f"{path}: [detector] queries[{i}] must be a non-empty string, got {_kind(q)}")
    if queries:
        return list(queries)
    rules = doc.get("object", [])
    if not isinstance(rules, list):
        raise KnowledgeError(f"{path}: `object` must be an array of tables ([[object]]), got {_kind(rules)}")
    phrases = []
    for i, rule in enumerate(rules):
        phrase = rule.get("phrase") if isinstance(rule, dict) else None
        if not isinstance(phrase, str) or not phrase.strip():
            raise KnowledgeError(f"{path}: [[object]] #{i + 1} has no `phrase`")
        phrases.append(phrase)
    if not phrases:
        raise KnowledgeError(f"{path}: no [[object]] phrases, so there is nothing to detect")
    return phrases


def _kind(value: object) -> str:
    """A TOML value's kind, as the message names it."""
    if isinstance(value, str):
        return f"the string {value!r}"
    return {bool: "a boolean", int: "an integer", float: "a float", list: "an array", dict: "a table"}.get(
        type(value), type(value).__name__
    )
