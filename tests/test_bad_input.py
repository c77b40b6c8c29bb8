"""Bad input gets a clear answer; nothing escapes the parser."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon import load_lexicon
from nlrp_repl.paths import BASE_LEXICON_DIR


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "empty"),
        ("   \t  ", "empty"),
        ("x" * 10_000, "10000 characters"),
        ("grab " * 2500, "characters"),
        ("🤖🦾🧸", "action"),
        ("\x00\x01\x02\xff\ufffd", "action"),
        ("\x00\x01\x02\x7f", "empty"),
        ("grab the 🧸", "object"),
        ("???", "action"),
        ("1234567", "action"),
        ("move forward 30 parsecs", "unit"),
    ],
)
def test_bad_text_is_not_understood_with_a_reason(parser, text, needle) -> None:
    result = parser.parse(text).result
    assert result.kind == "not_understood"
    assert result.reason and needle in result.reason


def test_binary_junk_decoded_is_handled(parser) -> None:
    junk = bytes(range(256)).decode("utf-8", errors="replace")
    assert parser.parse(junk).result.kind in ("not_understood", "command")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=200))
def test_random_text_never_raises(parser, text: str) -> None:
    result = parser.parse(text).result
    assert result.kind in ("command", "teach", "not_understood")
    if result.kind == "not_understood":
        assert result.reason
    else:
        assert result.clauses or result.taught


WORDS = [
    "move",
    "grab",
    "the",
    "teddy",
    "bear",
    "then",
    "and",
    "it",
    "in",
    "box",
    "30",
    "cm",
    "joint",
    "3",
    "by",
    "degrees",
    "left",
    "up",
    "a",
    "bit",
    "before",
    "after",
    ",",
    "means",
    "put",
    "on",
    "half",
    "minus",
    "stop",
    "open",
    "gripper",
    "three",
    "of",
    "to",
    "next",
]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(WORDS), max_size=14))
def test_random_lexicon_word_salad_never_raises(parser, words: list[str]) -> None:
    result = parser.parse(" ".join(words)).result
    assert result.kind in ("command", "teach", "not_understood")
    for clause in result.clauses:
        assert clause.event and clause.level in ("task", "operational", "joint", "action")
        if clause.joint is not None:
            assert 1 <= clause.joint <= 7


def _copy_base(tmp_path: Path) -> Path:
    d = tmp_path / "base"
    shutil.copytree(BASE_LEXICON_DIR, d)
    return d


def test_base_syntax_error_names_file_and_line(tmp_path: Path) -> None:
    d = _copy_base(tmp_path)
    lines = (d / "events.toml").read_text().splitlines()
    lines[14] = "level = = broken"
    (d / "events.toml").write_text("\n".join(lines))
    with pytest.raises(LexiconError, match=r"events\.toml:15"):
        load_lexicon(None, d)


def test_base_unknown_key_and_bad_level_are_all_reported(tmp_path: Path) -> None:
    d = _copy_base(tmp_path)
    text = (d / "events.toml").read_text()
    text = text.replace('[Grab]\nlevel = "task"', '[Grab]\nlevel = "galactic"\ncolour = "red"')
    (d / "events.toml").write_text(text)
    with pytest.raises(LexiconError) as err:
        load_lexicon(None, d)
    message = str(err.value)
    assert "Grab.level: is 'galactic'; valid: task, operational, joint, action" in message
    assert "Grab.colour: unknown key" in message and "words" in message


def test_missing_base_file_is_named(tmp_path: Path) -> None:
    d = _copy_base(tmp_path)
    (d / "units.toml").unlink()
    with pytest.raises(LexiconError, match=r"units\.toml is missing"):
        load_lexicon(None, d)
