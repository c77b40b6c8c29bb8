"""The base lexicon's declared models: each problem is named with its file and line, the bad value and what is valid."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon import load_lexicon
from nlrp_repl.lexicon.schema import load_base
from nlrp_repl.paths import BASE_LEXICON_DIR


def _problems(tmp_path: Path, edits: dict[str, tuple[str, str]]) -> list[str]:
    d = tmp_path / "base"
    shutil.copytree(BASE_LEXICON_DIR, d)
    for name, (old, new) in edits.items():
        text = (d / name).read_text()
        assert old in text, old
        (d / name).write_text(text.replace(old, new, 1))
    with pytest.raises(LexiconError) as err:
        load_lexicon(None, d)
    return [line.strip() for line in str(err.value).splitlines()[1:]]


def _line(name: str, text: str) -> int:
    """The line of the copy's `name` where `text` is (they are edited in place, line for line)."""
    return next(n for n, line in enumerate((BASE_LEXICON_DIR / name).read_text().splitlines(), 1) if text in line)


def test_every_problem_is_named_with_file_line_value_and_what_is_valid(tmp_path: Path) -> None:
    problems = _problems(
        tmp_path,
        {
            "objects.toml": ('[TeddyBear]\nkind = "scene"', '[TeddyBear]\nkind = "scene"\njoint = 9'),
            "events.toml": ("bare = true", 'bare = "yes"'),
            "attributes.toml": ("rgb = [0.85, 0.15, 0.15]", "rgb = [0.85, 1.5, 0.15]"),
            "units.toml": ('length = { value = 2, unit = "cm" }', "length = { value = 2 }"),
        },
    )
    bare = _line("events.toml", "bare = true")
    objects = _line("objects.toml", "[TeddyBear]") + 2  # the added line
    said = "\n".join(problems)
    assert f"events.toml:{bare}: Move.bare: is 'yes'; must be true or false\n" in said
    assert f"objects.toml:{objects}: TeddyBear.joint: is 9; must be a joint number 1-7\n" in said
    assert "Red.rgb.1: is 1.5; must be three numbers from 0 to 1 (red, green, blue)" in said
    assert f"units.toml:{_line('units.toml', 'length = { value = 2')}: vague.length: missing 'unit'" in said
    assert len(problems) == 4, problems  # every one, and each once


def test_an_unknown_table_or_trigger_lists_the_valid_ones(tmp_path: Path) -> None:
    problems = _problems(
        tmp_path,
        {"places.toml": ("[directions.Forward]", "[colours.Red]\nwords = ['red']\n\n[directions.Forward]")},
    )
    where = tmp_path / "base" / "places.toml"
    assert problems == [f"{where}:5: colours: unknown key; valid: directions, regions, relations"]


def test_the_base_lexicon_reads_as_its_files_say(tmp_path: Path) -> None:
    entries, triggers, vague = load_base(BASE_LEXICON_DIR)
    assert entries["events"]["Move"].get("default_path")["length"] == {"value": 10, "unit": "cm"}  # as written
    assert entries["events"]["Move"].get("takes_place") is None  # no model default is added
    assert "stop" in triggers.stop and vague["length"]["unit"] == "cm"
