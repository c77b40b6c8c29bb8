"""Stop words are sacred: nothing taught can be or hold one, a hand-edited overlay cannot sneak one in, and
any line holding one stops a moving arm."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from prompt_toolkit.input import create_pipe_input

from nlrp_repl.engine import Session
from nlrp_repl.lexicon import load_lexicon


@pytest.mark.parametrize(
    ("sentence", "needle"),
    [
        ("stop now means grab", "stop word 'stop'"),
        ("stop it means grab", "stop word 'stop'"),
        ("e stop means grab", "stop word 'stop'"),
        ("stopping means grab", "stop word 'stopping'"),
        ("halted means grab", "stop word 'halted'"),
        ("stay put means grab", "stop word 'stay'"),
        ("please means grab", "the word 'please'"),
        ("not means grab", "negation 'not'"),
        ("never means grab", "negation 'never'"),
        ("forget means grab", "the word 'forget'"),
    ],
)
def test_a_taught_word_cannot_be_or_hold_a_stop_word_negation_or_function_word(
    lexicon_dir: Path, sentence: str, needle: str
) -> None:
    reply = Session(lexicon_dir).understand(sentence)
    assert reply.status == "not_understood", reply
    assert reply.reason and needle in reply.reason
    assert not (lexicon_dir / "learned.json").exists()


@pytest.mark.parametrize("word", ["don't", "dont", "no", "stop"])
def test_the_command_line_refuses_such_words_by_the_same_rules(lexicon_dir: Path, capsys, word: str) -> None:
    from nlrp_repl import cli

    code = cli.main(["lexicon", "teach", word, "grab", "--lexicon-dir", str(lexicon_dir)])
    out = capsys.readouterr().out
    assert code == 1 and out.startswith("not taught:") and "cannot be taught" in out
    assert "needs an object" not in out


def test_ordinary_words_are_still_taught(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    assert s.understand("yank means grab").status == "taught"
    assert s.understand("scooch means move").status == "taught"


def test_a_hand_edited_overlay_is_screened_by_the_same_rules_and_kept(lexicon_dir: Path) -> None:
    def entry(word: str, key: str = "Grab", category: str = "events") -> dict[str, str]:
        return {"word": word, "category": category, "key": key, "taught_at": "x", "sentence": f"{word} means grab"}

    words = [
        entry("stop"),
        entry("yank"),
        entry("please halt"),
        entry("zorp", key="NoSuchKey"),
        entry("x", "Grab", "moods"),
    ]
    body = json.dumps({"format": 1, "words": words})
    (lexicon_dir / "learned.json").write_text(body)
    lexicon, warnings = load_lexicon(lexicon_dir)
    assert [w.word for w in lexicon.learned] == ["yank"]
    text = "\n".join(warnings)
    assert "words[0] is ignored: 'stop' cannot be taught: it is the stop word 'stop'" in text
    assert "words[2] is ignored" in text and "words[3] is ignored" in text and "words[4] is ignored" in text
    assert ("events", "Grab") not in lexicon.lookup("stop")
    assert (lexicon_dir / "learned.json").read_text() == body  # the file is kept as it was
    session = Session(lexicon_dir)
    assert all(c.event != "Grab" for c in session.understand("stop the cup").parse.clauses)
    # teaching on top keeps the bad entries in the file, and still ignores them
    assert session.understand("snag means grab").status == "taught"
    assert [w["word"] for w in json.loads((lexicon_dir / "learned.json").read_text())["words"]][:1] == ["stop"]
    assert ("events", "Grab") not in session.lexicon.lookup("stop")


@pytest.mark.parametrize("line", ["stop moving", "please stop", "halt the robot", "stay", "freeze!", "stop stop"])
def test_any_line_with_a_stop_word_is_a_stop(base_lexicon, line: str) -> None:
    assert base_lexicon.rules.contains_stop(line)


@pytest.mark.parametrize("line", ["move up 2 cm", "grab the cup", "put it in the box"])
def test_other_lines_are_not(base_lexicon, line: str) -> None:
    assert not base_lexicon.rules.contains_stop(line)
    assert not base_lexicon.rules.holds_stop(line)


@pytest.mark.parametrize("line", ["stand, still", "hold now on", "please stop moving", "halt!"])
def test_a_stop_phrase_split_by_padding_or_punctuation_still_stops_the_moving_arm(base_lexicon, line: str) -> None:
    assert base_lexicon.rules.holds_stop(line)


@pytest.mark.slow
@pytest.mark.parametrize("line", ["stop moving", "halt the robot", "stay"])
def test_while_the_arm_moves_a_line_with_a_stop_word_stops_it(tmp_path: Path, line: str) -> None:
    import io

    from prompt_toolkit.output import DummyOutput
    from rich.console import Console

    from nlrp_repl.shell import Shell

    with create_pipe_input() as pipe:
        out = io.StringIO()
        session = Session(tmp_path / "lex")
        shell = Shell(session, Console(file=out, width=110, color_system=None), pipe, DummyOutput(), background=True)
        session.world()
        ticks: list[int] = []
        session.robot.executor.observers.append(lambda sim: ticks.append(1))
        shell.dispatch("move left 25 cm")
        deadline = time.monotonic() + 10
        while len(ticks) < 200 and time.monotonic() < deadline:
            time.sleep(0.002)
        assert shell.moving
        shell.dispatch(line)
        assert shell.worker is not None
        shell.worker.join(10)
        assert "stopping" in out.getvalue() and shell.motion == "stopped"
        assert "say 'stop' first" not in out.getvalue()
        shell.close()


@pytest.mark.slow
def test_loading_and_teaching_stay_fast_with_many_taught_words() -> None:
    from benchmarks.lexicon import measure

    load_s, first_s, next_s = measure(20_000)  # quadratic, this was 3.8 s to load and 14.8 s to teach
    assert load_s < 2.0 and first_s < 1.0 and next_s < 1.0, (load_s, first_s, next_s)


@pytest.mark.slow
def test_ctrl_c_while_the_arm_moves_still_stops_it(tmp_path: Path) -> None:
    import io
    import threading

    from prompt_toolkit.output import DummyOutput
    from rich.console import Console

    from nlrp_repl.shell import Shell

    with create_pipe_input() as pipe:
        out = io.StringIO()
        session = Session(tmp_path / "lex")
        shell = Shell(session, Console(file=out, width=110, color_system=None), pipe, DummyOutput(), background=True)
        session.world()
        ticks: list[int] = []
        session.robot.executor.observers.append(lambda sim: ticks.append(1))
        loop = threading.Thread(target=shell.run, daemon=True)
        loop.start()
        pipe.send_text("move left 25 cm\r")
        deadline = time.monotonic() + 15
        while len(ticks) < 200 and time.monotonic() < deadline:
            time.sleep(0.002)
        assert shell.moving
        pipe.send_text("\x03")  # Ctrl-C
        while shell.moving and time.monotonic() < deadline:
            time.sleep(0.01)
        assert "stopping" in out.getvalue() and shell.motion == "stopped"
        pipe.send_text("\x04")  # Ctrl-D leaves
        loop.join(10)
        assert not loop.is_alive()


@pytest.mark.slow
def test_a_stop_typed_before_the_worker_starts_still_halts_the_command(tmp_path: Path) -> None:
    import io

    from prompt_toolkit.output import DummyOutput
    from rich.console import Console

    from nlrp_repl.shell import Shell

    with create_pipe_input() as pipe:
        out = io.StringIO()
        session = Session(tmp_path / "lex")
        shell = Shell(session, Console(file=out, width=110, color_system=None), pipe, DummyOutput(), background=True)
        start = session.world()["tcp"]["position"]
        execute = session._execute

        def slow_to_start(*args: object, **kwargs: object) -> object:
            time.sleep(0.3)  # the worker thread is slow to get going (a busy machine)
            return execute(*args, **kwargs)  # type: ignore[arg-type]

        session._execute = slow_to_start  # type: ignore[method-assign]
        shell.dispatch("move left 25 cm")
        shell.dispatch("stop")  # at once: the worker has not even planned yet
        assert shell.worker is not None
        shell.worker.join(20)
        end = session.world()["tcp"]["position"]
        assert shell.motion == "stopped", out.getvalue()
        assert abs(end[1] - start[1]) < 0.05
        shell.close()
