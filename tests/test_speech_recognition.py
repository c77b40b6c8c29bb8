"""Speech recognition end to end: espeak-ng says commands, pocketsphinx hears them, the language core
understands them — the CLI, the console and transcripts, with the real recogniser throughout."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import pytest
from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput
from rich.console import Console

from benchmarks.speech import DATA, evaluate, is_stop, meaning, spoken_commands
from nlrp_repl.engine import Session
from nlrp_repl.replay import replay
from nlrp_repl.shell import Shell
from nlrp_repl.speech.audio import read_wav
from nlrp_repl.speech.synth import Voice, espeak_available, say
from nlrp_repl.transcript import parse

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not espeak_available(), reason="espeak-ng makes the test speech: run ./dev start"),
]


@pytest.fixture(scope="module")
def spoken(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A few commands said once for the module's tests."""
    d = tmp_path_factory.mktemp("speech")
    texts = ["pick up the teddy bear", "move forward thirty centimetres", "snag the bottle", "open the gripper"]
    return {t: say(t, d / f"{i}.wav") for i, t in enumerate(texts)}


def nlrp(*args: str) -> subprocess.CompletedProcess[str]:
    """The command line, in this test's own $NLRP_HOME (see conftest)."""
    return subprocess.run([sys.executable, "-m", "nlrp_repl", *args], capture_output=True, text=True, timeout=300)


def test_forty_spoken_commands_mostly_mean_what_was_typed(tmp_path: Path) -> None:
    commands = spoken_commands(DATA / "spoken.txt")
    assert len(commands) >= 40
    results = evaluate(commands, tmp_path, "flite:slt")
    same = sum(r.same_sdc for r in results)
    # the benchmark's figures per voice are in the README (the aim is 90 %): fail on a real regression
    assert same >= 0.7 * len(results), [(r.said, r.heard.text) for r in results if not r.same_sdc]
    assert all(r.heard.text for r in results)
    assert sum(r.heard.source == "grammar" for r in results) >= 0.9 * len(results)  # decoded once, as a rule


def test_parse_audio_prints_the_typed_json_plus_what_was_heard(tmp_path: Path, spoken: dict[str, Path]) -> None:
    files = [str(spoken["pick up the teddy bear"]), str(spoken["move forward thirty centimetres"])]
    done = nlrp("parse", "--json", "--audio", *files)
    assert done.returncode == 0, done.stderr
    objs = [json.loads(line) for line in done.stdout.splitlines()]
    assert [o["heard"]["source"] for o in objs] == ["grammar", "grammar"]
    for o in objs:
        typed = json.loads(nlrp("parse", "--json", o["heard"]["text"]).stdout)
        heard = o.pop("heard")
        assert o == typed and 0 < heard["confidence"] <= 1
    assert objs[0]["clauses"][0]["event"] == "Grab" and objs[0]["clauses"][0]["object"] == "TeddyBear"
    assert objs[1]["clauses"][0]["place"] == "Forward" and objs[1]["clauses"][0]["path"]["value"] == pytest.approx(0.3)


def test_run_audio_carries_out_what_was_said(tmp_path: Path, spoken: dict[str, Path]) -> None:
    done = nlrp("run", "--json", "--audio", str(spoken["pick up the teddy bear"]))
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["steps"][0]["status"] == "done" and out["world"]["holding"] == "TeddyBear"
    assert out["steps"][0]["heard"]["text"] == "pick up the teddy bear"


def test_a_word_taught_by_text_is_heard_at_once(tmp_path: Path, spoken: dict[str, Path]) -> None:
    session = Session(tmp_path / "lex")
    audio = read_wav(spoken["snag the bottle"])
    assert "snag" not in session.recognizer.grammar.words
    assert session.understand("snag means grab").status == "taught"
    assert "snag" in session.recognizer.grammar.words  # regenerated on teaching
    heard = session.hear(audio)
    assert heard.text == "snag the bottle" and heard.certain
    clause = session.understand(heard.text).parse.clauses[0]
    assert (clause.event, clause.object) == ("Grab", "Bottle")
    reply = session.understand("zorblax means grab")  # not in the pronunciation dictionary
    assert "'zorblax' can be spoken (pronunciation from letter rules (rough))" in reply.changes


def test_bad_audio_files_get_a_clear_answer(tmp_path: Path) -> None:
    junk = tmp_path / "junk.wav"
    junk.write_bytes(b"not audio")
    done = nlrp("parse", "--json", "--audio", str(junk))
    assert done.returncode == 1 and "junk.wav is not a readable WAV file" in done.stderr and not done.stdout
    done = nlrp("run", "--audio", str(tmp_path / "missing.wav"))
    assert done.returncode == 1 and "no audio file" in done.stderr
    done = nlrp("parse")
    assert done.returncode == 2 and "--audio FILE.wav" in done.stderr


def make_shell(tmp_path: Path, pipe) -> tuple[Shell, io.StringIO]:
    out = io.StringIO()
    console = Console(file=out, width=110, color_system=None, force_terminal=False)
    shell = Shell(Session(tmp_path / "lex"), console=console, input=pipe, output=DummyOutput(), background=False)
    return shell, out


def test_console_hears_files_records_them_as_spoken_and_survives_no_microphone(
    tmp_path: Path, spoken: dict[str, Path]
) -> None:
    record = tmp_path / "spoken.nlrp"
    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        pipe.send_text(f":record {record}\r")
        pipe.send_text(f":hear {spoken['pick up the teddy bear']}\r")
        pipe.send_text(":listen\r")  # no microphone on this machine (or none in CI)
        pipe.send_text(f":hear {tmp_path / 'nothing.wav'}\r")
        pipe.send_text(f":hear {spoken['open the gripper']}\r")
        pipe.send_text("\x04")
        assert shell.run() == 0
    text = out.getvalue()
    assert "heard: pick up the teddy bear" in text and "holding TeddyBear" in text
    assert "error:" in text and ("no microphone" in text or "PortAudio" in text or "heard nothing" in text)
    assert "no audio file" in text and "let go of the TeddyBear" in text
    turns = parse(record).turns
    assert [t.spoken for t in turns] == [True, True]
    # what was heard is recorded, and means what was said (the exact words vary with the command model's draw:
    # on 2026-12-17 "open the gripper" in this voice came out "open hundred turn", which is the same Open)
    typed = Session(tmp_path / "typed")
    assert [meaning(typed, t.text) for t in turns] == [
        meaning(typed, w) for w in ("pick up the teddy bear", "open the gripper")
    ]
    typed.close()
    assert replay(record) == []  # replays without audio


def test_uncertain_speech_waits_on_the_prompt_for_a_yes(tmp_path: Path) -> None:
    from nlrp_repl.speech.recognizer import Heard

    with create_pipe_input() as pipe:
        shell, out = make_shell(tmp_path, pipe)
        assert shell._heard(Heard("move up two centimetres", "language_model", 0.3))
        assert shell.suggested == "move up two centimetres"
        assert not shell.session.workspace.has_world  # nothing was done
        pipe.send_text("\r\x04")  # Enter accepts the suggested text
        shell.run()
    assert "not sure" in out.getvalue() and "TCP moved 0.020 m up" in out.getvalue()


@pytest.mark.parametrize("voice", ["flite:slt", "flite:kal16", "espeak:en-us:150", "espeak:en-us:190"])
def test_spoken_stops_are_heard_as_stops_and_nothing_else_is(tmp_path: Path, voice: str) -> None:
    session = Session(tmp_path / "lex")
    said = {"stop": True, "halt": True, "freeze": True, "please stop": True, "stop the arm": True}
    said |= {"move up ten centimetres": False, "pick up the cup": False, "open the gripper": False, "go home": False}
    heard = {}
    for n, text in enumerate(said):
        h = session.hear(read_wav(say(text, tmp_path / f"{n}.wav", Voice.parse(voice))))
        heard[text] = (h.text, is_stop(session, h.text))
    assert {t: s for t, (_, s) in heard.items()} == said, heard
