"""The knowledge file's detector queries as `vilain.models` reads them without the bindings (its
own TOML reader): each entry type-checked, every fault a KnowledgeError naming the file and the
entry, never a traceback or a query split into characters."""

from __future__ import annotations

from pathlib import Path

import pytest

from vilain.models import KnowledgeError
from vilain.models.phrases import _read_phrases


def knowledge(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "k.toml"
    path.write_text(text, "utf-8")
    return path


def test_queries_then_object_phrases(tmp_path: Path) -> None:
    both = '[detector]\nqueries = ["red disk", "peg"]\n[[object]]\nphrase = "block"\n'
    assert _read_phrases(knowledge(tmp_path, both)) == ["red disk", "peg"]
    objects = '[[object]]\nphrase = "red block"\n[[object]]\nphrase = "table"\n'
    assert _read_phrases(knowledge(tmp_path, objects)) == ["red block", "table"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[detector]\nqueries = "red disk"\n', r"\[detector\] `queries` must be an array of phrases, got the string"),
        ("detector = 1\n", r"`detector` must be a table \(\[detector\]\), got an integer"),
        ('[detector]\nqueries = ["red disk", 3]\n', r"\[detector\] queries\[1\] must be a non-empty string"),
        ('[detector]\nqueries = ["  "]\n', r"queries\[0\] must be a non-empty string, got the string '  '"),
        ('object = "red block"\n', r"`object` must be an array of tables \(\[\[object\]\]\), got the string"),
        ('[[object]]\nname = "a"\n', r"\[\[object\]\] #1 has no `phrase`"),
        ('domain = "hanoi"\n', "no \\[\\[object\\]\\] phrases"),
        ("[detector\n", "not TOML"),
    ],
)
def test_a_wrong_entry_names_the_file_and_the_entry(tmp_path: Path, text: str, message: str) -> None:
    path = knowledge(tmp_path, text)
    with pytest.raises(KnowledgeError, match=message) as e:
        _read_phrases(path)
    assert str(e.value).startswith(f"{path}: ")


def test_a_file_that_is_not_utf8_or_absent(tmp_path: Path) -> None:
    latin1 = tmp_path / "latin1.toml"
    latin1.write_bytes(b'[[object]]\nphrase = "caf\xe9"\n')
    with pytest.raises(KnowledgeError, match=r"latin1\.toml: not UTF-8 text \(byte 24\)"):
        _read_phrases(latin1)
    with pytest.raises(KnowledgeError, match=r"absent\.toml: cannot read the knowledge file"):
        _read_phrases(tmp_path / "absent.toml")
