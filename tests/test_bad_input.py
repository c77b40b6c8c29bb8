"""Bad input gets a clear answer; nothing escapes the parser."""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path
from typing import get_args

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nlrp_repl.domain import Kind
from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon import load_lexicon
from nlrp_repl.paths import BASE_LEXICON_DIR

KINDS = get_args(Kind)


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
        ("1234567", "1234567"),  # the number named: too large to be an amount
        ("move forward 30 parsecs", "unit"),
        ("rotate the wrist 30 blorp", "'blorp' is no unit"),  # not the default 15° instead
        ("move the gripper up 10 zorks", "'zorks' is no unit"),
        ("move left 5 blorps", "'blorps' is no unit"),
        ("turn joint 4 by 2 notches", "'notches' is no unit"),
        ("keep the knife away from me", "over time"),  # no grab through WordNet's keep → hold
        ("keep the knife out of my reach", "over time"),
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
    assert result.kind in KINDS
    if result.kind in ("not_understood", "negated"):
        assert result.reason
    elif result.kind == "question":
        assert result.question is not None and not result.clauses  # answered, never acted on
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
    assert result.kind in KINDS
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


# -- issue 12: every bad input gets a clear error, not a traceback --------------------------------


def _cli(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], *argv: str, stdin: bytes = b""
) -> tuple[int, str, str]:
    import io
    import sys

    from nlrp_repl import cli

    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8"))
    code = cli.main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_parse_json_gives_one_object_per_input_line_exactly(monkeypatch, capsys, tmp_path: Path) -> None:
    junk = "grab the cup\rmove up\x0b2 cm\x0c\x1c\x1d\x1e\x85\u2028\u2029x\n\n   \nopen the gripper\r\n"
    code, out, _ = _cli(
        monkeypatch, capsys, "parse", "--json", "--lexicon-dir", str(tmp_path), "-", stdin=junk.encode()
    )
    assert code == 0
    lines = out.split("\n")
    assert lines[-1] == "" and len(lines) - 1 == 4  # four input lines, four answers, blank ones too
    objects = [json.loads(line) for line in lines[:-1]]
    assert objects[1]["kind"] == "not_understood" and objects[1]["text"] == ""
    assert objects[3]["text"] == "open the gripper"


def test_strict_json_never_holds_nan_or_infinity() -> None:
    from nlrp_repl.cli import strict_json

    text = strict_json({"a": math.inf, "b": [math.nan, 1.5, -math.inf], "c": "x"})
    assert json.loads(text) == {"a": None, "b": [None, 1.5, None], "c": "x"}
    assert "NaN" not in text and "Infinity" not in text


def test_deeply_nested_learned_file_is_a_warning_not_a_recursion_error(tmp_path: Path) -> None:
    (tmp_path / "learned.json").write_text("[" * 100_000)
    lexicon, warnings = load_lexicon(tmp_path)
    assert lexicon.learned == () and warnings and "learned.json:1: the learned-words file is damaged" in warnings[0]
    assert (tmp_path / "learned.json").read_text() == "[" * 100_000  # the file is kept


def test_a_newer_overlay_format_is_refused_and_not_rewritten(tmp_path: Path) -> None:
    from nlrp_repl.engine import Session

    word = {"word": "yank", "category": "events", "key": "Grab", "taught_at": "x", "sentence": "y"}
    body = json.dumps({"format": 99, "words": [word]})
    (tmp_path / "learned.json").write_text(body)
    session = Session(tmp_path)
    assert any("written by a newer nlrp (format 99" in w for w in session.language.warnings)
    reply = session.understand("snag means grab")
    assert reply.status == "not_understood" and "format 99" in (reply.reason or "")
    assert (tmp_path / "learned.json").read_text() == body


@pytest.mark.parametrize("make", ["file", "under_a_file"])
def test_an_unwritable_lexicon_dir_is_a_clear_message_and_nothing_is_taught(tmp_path: Path, make: str) -> None:
    from nlrp_repl.engine import Session

    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder")
    directory = blocker if make == "file" else blocker / "lexicon"
    reply = Session(directory).understand("yank means grab")
    assert reply.status == "not_understood"
    assert (
        reply.reason and f"cannot save taught words in {directory}" in reply.reason and "--lexicon-dir" in reply.reason
    )


def test_a_stray_temporary_file_from_a_killed_writer_is_cleaned(tmp_path: Path) -> None:
    from nlrp_repl.lexicon import LearnedOverlay
    from nlrp_repl.lexicon.model import LearnedWord

    (tmp_path / ".learned-abc123.tmp").write_text('{"format": 1, "wo')
    LearnedOverlay(tmp_path).update(lambda ws: (*ws, LearnedWord("yank", "events", "Grab", "t", "yank means grab")))
    assert not list(tmp_path.glob(".learned-*.tmp"))
    assert [w.word for w in LearnedOverlay(tmp_path).read()] == ["yank"]


@pytest.mark.parametrize("target", ["/dev/full", "a_file"])
def test_snapshots_into_something_unwritable_fail_before_anything_moves(
    monkeypatch, capsys, tmp_path: Path, target: str
) -> None:
    if target == "a_file":
        target = str(tmp_path / "a_file")
        Path(target).write_text("x")
    code, out, err = _cli(
        monkeypatch, capsys, "run", "--json", "--lexicon-dir", str(tmp_path), "--snapshots", target, "move up 2 cm"
    )
    assert code == 2 and out == ""  # no step ran: nothing moved
    assert f"--snapshots {target} is not a folder" in err


def test_a_snapshot_that_cannot_be_written_leaves_no_temporary_file(tmp_path: Path) -> None:
    import numpy as np

    from nlrp_repl.errors import NlrpError
    from nlrp_repl.robot.cameras import write_png

    (tmp_path / "0001-bird.png").mkdir()  # the rename cannot replace a folder
    with pytest.raises(NlrpError, match="cannot write the snapshot"):
        write_png(tmp_path / "0001-bird.png", np.zeros((4, 4, 3), dtype=np.uint8))
    assert not list(tmp_path.glob("*.tmp"))


def test_a_very_long_scene_name_is_a_clear_message(monkeypatch, capsys, tmp_path: Path) -> None:
    code, _, err = _cli(
        monkeypatch, capsys, "run", "--lexicon-dir", str(tmp_path), "--scene", "x" * 5000, "move up 1 cm"
    )
    assert code == 1 and "a scene name is 1 to 64 letters" in err and "available: " in err
    assert len(err) < 600


def test_a_scene_file_with_nan_is_rejected_with_file_and_line(tmp_path: Path) -> None:
    from nlrp_repl.errors import SceneError
    from nlrp_repl.paths import SCENES_DIR
    from nlrp_repl.scene import load_scene

    text = (SCENES_DIR / "tabletop.toml").read_text()
    lines = text.splitlines()
    n = next(i for i, line in enumerate(lines) if line.startswith("panda_joint4"))
    lines[n] = "panda_joint4 = nan"
    (tmp_path / "bad.toml").write_text("\n".join(lines))
    with pytest.raises(SceneError) as err:
        load_scene(tmp_path / "bad.toml")
    assert f"bad.toml:{n + 1}: poses.home.panda_joint4: is nan; must be a finite number of degrees" in str(err.value)


def test_a_mesh_object_without_a_urdf_is_named_not_a_crash(tmp_path: Path) -> None:
    from nlrp_repl.errors import SceneError
    from nlrp_repl.paths import SCENES_DIR
    from nlrp_repl.scene import load_scene

    text = (SCENES_DIR / "tabletop.toml").read_text()
    (tmp_path / "bad.toml").write_text(text.replace('shape = "box"', 'shape = "mesh"', 1))  # a box has no urdf
    with pytest.raises(SceneError) as err:
        load_scene(tmp_path / "bad.toml")
    assert ".urdf: a mesh object needs a URDF file name" in str(err.value)


@pytest.mark.parametrize(
    ("line", "needle"),
    [
        ("  tcp: abc", "'tcp: abc' is not x y z"),
        ("  tcp: nan 0 0", "'tcp: nan 0 0' is not x y z"),
        ("  colour: red", "'colour' is not a fact a transcript checks"),
        ("> move up 1 cm  [stop after 1.2.3 s]", "a stop marker is '[stop after SECONDS s]'"),
    ],
)
def test_bad_transcript_lines_are_rejected_with_file_and_line(tmp_path: Path, line: str, needle: str) -> None:
    from nlrp_repl.errors import NlrpError
    from nlrp_repl.transcript import parse

    path = tmp_path / "bad.nlrp"
    path.write_text(f"scene: tabletop\n\n> move up 1 cm\n  status: done\n{line}\n")
    with pytest.raises(NlrpError, match=re.escape(f"{path}:5: {needle}")):
        parse(path)


@pytest.mark.parametrize("text", ["", "# only a comment\n", "> move up 1 cm\n  status: done\n"])
def test_an_empty_transcript_or_one_without_a_scene_is_an_error_naming_the_file(
    monkeypatch, capsys, tmp_path: Path, text: str
) -> None:
    path = tmp_path / "empty.nlrp"
    path.write_text(text)
    code, out, err = _cli(monkeypatch, capsys, "replay", str(path))
    assert code == 1 and "ok" not in out
    assert str(path) in err and ("no 'scene:' line" in err or "no inputs to replay" in err)


def test_a_full_disk_under_the_lexicon_is_a_clear_message_and_the_old_words_stay(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import errno
    import os

    from nlrp_repl.engine import Session

    session = Session(tmp_path)
    assert session.understand("yank means grab").status == "taught"
    before = (tmp_path / "learned.json").read_text()

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    reply = session.understand("snag means grab")
    assert reply.status == "not_understood" and "No space left on device" in (reply.reason or "")
    assert (tmp_path / "learned.json").read_text() == before
    assert not list(tmp_path.glob(".learned-*.tmp"))


@pytest.mark.slow
def test_a_snapshot_failing_after_a_motion_still_prints_the_json_of_what_was_done(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    import nlrp_repl.robot as robot_module
    from nlrp_repl.errors import NlrpError

    def full(path: Path, rgb: object) -> None:
        raise NlrpError(f"cannot write the snapshot {path}: No space left on device")

    monkeypatch.setattr(robot_module, "write_png", full)
    shots = tmp_path / "shots"
    code, out, err = _cli(
        monkeypatch, capsys, "run", "--json", "--perception", "oracle", "--lexicon-dir", str(tmp_path),
        "--snapshots", str(shots), "move up 2 cm", "move up 2 cm",
    )  # fmt: skip
    assert code == 1 and "No space left on device" in err
    result = json.loads(out)
    assert [s["status"] for s in result["steps"]] == ["failed"]
    assert "No space left on device" in result["steps"][0]["reason"]
    assert not list(shots.glob("*.tmp"))


@pytest.mark.parametrize(
    ("head", "needle"),
    [("scene: attic", "no scene 'attic'"), ("scene: tabletop\nperception: magic", ":2: perception is 'net'")],
)
def test_a_transcript_naming_a_bad_scene_or_perception_is_an_error_naming_the_file(
    tmp_path: Path, head: str, needle: str
) -> None:
    from nlrp_repl.errors import NlrpError
    from nlrp_repl.replay import replay

    path = tmp_path / "t.nlrp"
    path.write_text(f"{head}\n\n> move up 1 cm\n  status: done\n")
    with pytest.raises(NlrpError, match=re.escape(str(path)) + ".*" + re.escape(needle)):
        replay(path)


def test_a_snapshot_that_fails_after_a_console_command_is_a_message(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import io

    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput
    from rich.console import Console

    import nlrp_repl.robot as robot_module
    from nlrp_repl.engine import Session
    from nlrp_repl.errors import NlrpError
    from nlrp_repl.shell import Shell

    def full(path: Path, rgb: object) -> None:
        raise NlrpError(f"cannot write the snapshot {path}: No space left on device")

    monkeypatch.setattr(robot_module, "write_png", full)
    with create_pipe_input() as pipe:
        out = io.StringIO()
        session = Session(tmp_path / "lex", snapshots=tmp_path / "shots", perception="oracle")
        shell = Shell(session, Console(file=out, width=110, color_system=None), pipe, DummyOutput(), background=False)
        assert shell.dispatch("move up 1 cm")
        shell.close()
    assert "error: cannot write the snapshot" in out.getvalue() and "internal error" not in out.getvalue()
