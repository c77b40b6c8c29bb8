"""The console in-process (pipe input, dummy output) and in a real pseudo-terminal."""

from __future__ import annotations

import io
import os
import sys
import time
from pathlib import Path

import pexpect
import pytest
from prompt_toolkit.document import Document
from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput
from rich.console import Console

from nlrp_repl.engine import Session
from nlrp_repl.shell import Shell


def make_shell(tmp_path: Path, pipe, background: bool = False) -> tuple[Shell, io.StringIO]:
    out = io.StringIO()
    console = Console(file=out, width=110, color_system=None, force_terminal=False)
    session = Session(tmp_path / "lex")
    shell = Shell(
        session,
        console=console,
        input=pipe,
        output=DummyOutput(),
        history_path=tmp_path / "history",
        background=background,
    )
    return shell, out


def test_typing_commands_teaching_and_leaving(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        pipe.send_text("move up 2 cm\r")
        pipe.send_text("yank means grab\r")
        pipe.send_text("yank the bottle\r")
        pipe.send_text(":help\r")
        pipe.send_text("\x04")  # Ctrl-D
        assert shell.run() == 0
    text = out.getvalue()
    assert "Spatial Description Clauses" in text and "TCP moved 0.020 m up" in text
    assert "yank → Grab, saved" in text and "holding Bottle" in text
    for name in (":lexicon", ":teach WORD MEANING", ":record FILE", ":replay FILE", ":explain", ":svg [FILE]"):
        assert name in text
    assert not shell.session.workspace.has_world  # closed on exit
    history = (tmp_path / "history").read_text()
    assert "yank means grab" in history and "move up 2 cm" in history


def test_completion_is_refreshed_after_teaching(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, _ = make_shell(tmp_path, pipe)
        complete = lambda text: [c.text for c in shell.completer.get_completions(Document(text), None)]  # noqa: E731
        assert "yank" not in complete("ya")
        assert "teddy bear" in complete("grab the ted")
        assert ":lexicon" in complete(":le")
        shell.dispatch("yank means grab")
        assert "yank" in complete("ya")
        shell.dispatch(":forget yank")
        assert "yank" not in complete("ya")
        shell.close()


def test_completion_offers_what_perception_sees(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, _ = make_shell(tmp_path, pipe)
        complete = lambda text: [c.text for c in shell.completer.get_completions(Document(text), None)]  # noqa: E731
        shell.dispatch(":perception oracle")
        shell.dispatch(":scene two_cups")
        assert "cup" in complete("grab the c") and "red" in complete("grab the re")  # kinds and attributes
        shell.session.robot.sim.move_object("Bottle", (1.6, 0.0), 0.0)  # out of sight
        shell.dispatch(":objects")
        assert "cup" in complete("grab the c") and not any(w.startswith("bottle") for w in complete("grab the bo"))
        shell.close()


def test_ctrl_c_at_the_prompt_clears_the_line_and_goes_on(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        pipe.send_text("grab the bot\x03")  # Ctrl-C mid-line
        pipe.send_text("open the gripper\r")
        pipe.send_text(":quit\r")
        assert shell.run() == 0
    text = out.getvalue()
    assert "grab the bot" not in text.replace("grab the bottle", "")
    assert "gripper open" in text and "bye" in text


def test_stop_during_a_motion_then_resume(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe, background=True)
        shell.session.world()
        start = shell.session.world()["tcp"]["position"]
        ticks = []
        shell.session.robot.executor.observers.append(lambda sim: ticks.append(1))
        shell.dispatch("move left 25 cm")
        deadline = time.monotonic() + 10
        while len(ticks) < 300 and time.monotonic() < deadline:  # 1.25 s simulated: well under way
            time.sleep(0.002)
        assert shell.moving
        assert shell.dispatch("grab the cup")  # refused while moving: the loop goes on
        shell.dispatch("stop")
        shell.worker.join(10)
        assert "stopped" in out.getvalue() and shell.motion == "stopped"
        middle = shell.session.world()["tcp"]["position"]
        assert 0.005 < middle[1] - start[1] < 0.24
        shell.dispatch("resume")
        shell.worker.join(20)
        end = shell.session.world()["tcp"]["position"]
        assert end[1] - start[1] == pytest.approx(0.25, abs=0.003)
        assert "the arm is moving" in out.getvalue()
        shell.close()


def test_no_exception_kills_the_console_and_nothing_learned_is_lost(tmp_path: Path, monkeypatch) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        shell.dispatch("yank means grab")
        original = shell.session.understand
        calls = {"n": 0}

        def explode(text: str):
            calls["n"] += 1
            if calls["n"] == 1:
                raise RuntimeError("boom")
            return original(text)

        monkeypatch.setattr(shell.session, "understand", explode)
        pipe.send_text("grab the cup\r")
        pipe.send_text(":frobnicate\r")
        pipe.send_text(":tree maybe\r")
        pipe.send_text("yank the cup\r")
        pipe.send_text("\x04")
        assert shell.run() == 0
    text = out.getvalue()
    assert "internal error: RuntimeError('boom')" in text
    assert "unknown command ':frobnicate'" in text and ":tree takes 'on' or 'off'" in text
    assert "holding Cup" in text
    assert Session(tmp_path / "lex").understand("yank the cup").parse.clauses[0].event == "Grab"


def test_record_then_replay(tmp_path: Path) -> None:
    path = tmp_path / "session.nlrp"
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        for line in (
            f":record {path}",
            "yank means grab",
            "yank the teddy bear",
            "put it in the box",
            ":stop-recording",
        ):
            shell.dispatch(line)
        shell.dispatch(f":replay {path}")
        shell.close()
    text = path.read_text()
    assert "> yank the teddy bear" in text and "in: TeddyBear Box" in text and "taught: yank = Grab (events)" in text
    assert "replays exactly" in out.getvalue()


def test_explain_and_trailing_question_mark_do_not_execute(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        shell.dispatch("put the cup in the box then go home?")
        assert not shell.session.workspace.has_world  # nothing was executed
        text = out.getvalue()
        assert "How it was understood" in text and "compound was split" in text
        before = len(out.getvalue())
        shell.dispatch(":explain")  # the last command again, step by step
        assert "compound was split" in out.getvalue()[before:]
        assert not shell.session.workspace.has_world
        shell.close()


def test_a_question_is_answered_and_a_prohibition_refused_in_the_console(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        shell.session.workspace.set_perception("oracle")
        shell.dispatch("what do you see?")
        joints = shell.session.world()["joints_deg"]
        shell.dispatch("don't grab the bottle")
        after = shell.session.world()
        shell.close()
    text = out.getvalue()
    assert "answered: I see" in text and "teddy bear" in text
    assert "not done: 'don't grab the bottle' says not to" in text
    assert after["holding"] is None and after["joints_deg"] == joints


@pytest.mark.slow
def test_end_to_end_in_a_pseudo_terminal(tmp_path: Path) -> None:
    env = dict(os.environ, NLRP_HOME=str(tmp_path), TERM="xterm", COLUMNS="120", LINES="40")
    child = pexpect.spawn(
        sys.executable, ["-m", "nlrp_repl"], env=env, encoding="utf-8", timeout=60, dimensions=(40, 120)
    )
    try:
        child.expect("nlrp>")
        child.sendline("yank means grab")
        child.expect("saved")
        child.sendline("yank the bottle then put it in the box")
        child.expect("Spatial Description Clauses")
        child.expect(r"done: holding Bottle; Bottle put into the Box", timeout=90)
        child.sendline(":objects hand")  # the hand, just back from the box, looks into it
        child.expect("Bottle")
        child.sendline(":quit")
        child.expect(pexpect.EOF)
    finally:
        child.close()
    assert child.exitstatus == 0


def test_views_degrade_cleanly_narrow_and_without_colour(tmp_path: Path, parser) -> None:
    from nlrp_repl import views

    result = parser.parse("move forward by 30 centimetres then open the gripper").result
    out = io.StringIO()
    Console(file=out, width=40, color_system=None).print(views.parse_result(result))
    text = out.getvalue()
    assert "\x1b[" not in text  # no colour codes
    assert max(len(line) for line in text.splitlines()) <= 40 and "Forward" in text and "Open" in text


def test_preview_and_svg(tmp_path: Path) -> None:
    from nlrp_repl import views

    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        shell.dispatch(":preview on")
        shell.dispatch("move up 1 cm")
        svg = tmp_path / "tree.svg"
        shell.dispatch(f":svg {svg}")
        rgb = shell.session.robot.frames()["bird"].rgb
        shell.close()
    picture = views.half_block(rgb, 40)
    assert picture.plain.count("▀") == 40 * (len(picture.plain.splitlines()))
    assert "▀" in out.getvalue()
    assert svg.read_text().startswith("<svg") and "move" in svg.read_text()


def test_bad_paths_for_transcripts_are_clear_messages(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        shell.dispatch(f":replay {tmp_path / 'missing.nlrp'}")
        shell.dispatch(f":record {tmp_path / 'no' / 'such' / 'dir.nlrp'}")
        shell.dispatch(":scene attic")
        shell.close()
    text = out.getvalue()
    assert "error: cannot read transcript" in text and "error: cannot write transcript" in text
    assert "no scene 'attic'; available: blocks, clutter, heavy, kitchen, tabletop, two_cups" in text
    assert "internal error" not in text
