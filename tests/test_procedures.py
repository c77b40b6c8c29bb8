"""Taught procedures: "wiggle means move left 5 cm then move right 5 cm", used as a verb, persisted, kept safe."""

from __future__ import annotations

import json
import random
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nlrp_repl.engine import Session
from nlrp_repl.lexicon import LearnedOverlay, load_lexicon
from nlrp_repl.lexicon.model import LearnedWord

WIGGLE = "wiggle means move left 5 cm then move right 5 cm"
STASH = "stash means put it in the box"


@pytest.fixture
def session(tmp_path: Path) -> Session:
    s = Session(tmp_path)
    for sentence in (WIGGLE, STASH):
        assert s.understand(sentence).status == "taught"
    return s


def _steps(session: Session, text: str) -> list[tuple[str, str | None, str | None, str | None]]:
    reply = session.understand(text)
    assert reply.status == "parsed", reply.reason
    return [(c.event, c.object, c.place, c.origin) for c in reply.parse.clauses]


def test_teaching_a_procedure_reports_its_steps(tmp_path: Path) -> None:
    reply = Session(tmp_path).understand(WIGGLE)
    assert reply.status == "taught"
    assert reply.parse.to_json()["taught"] == {
        "word": "wiggle",
        "category": "procedures",
        "steps": ["move left 5 cm", "move right 5 cm"],
    }
    assert reply.changes[0] == "wiggle → move left 5 cm, then move right 5 cm, saved"


def test_a_call_is_expanded_into_its_steps_each_marked_from_the_procedure(session: Session) -> None:
    reply = session.understand("wiggle")
    clauses = reply.parse.to_json()["clauses"]
    assert [(c["event"], c["place"], c["path"], c["from"]) for c in clauses] == [
        ("Move", "Left", {"value": 0.05, "unit": "m"}, "wiggle"),
        ("Move", "Right", {"value": 0.05, "unit": "m"}, "wiggle"),
    ]
    assert any(step.role == "procedure" and step.words == "wiggle" for step in reply.parse.explanation)


def test_repetition_and_manner_apply_to_the_whole_procedure(session: Session) -> None:
    assert [p for _, _, p, _ in _steps(session, "wiggle twice")] == ["Left", "Right"] * 2
    assert [p for _, _, p, _ in _steps(session, "wiggle three times")] == ["Left", "Right"] * 3
    assert [p for _, _, p, _ in _steps(session, "wiggle 2 times")] == ["Left", "Right"] * 2
    assert [p for _, _, p, _ in _steps(session, "wiggle one time")] == ["Left", "Right"]
    slow = session.understand("wiggle slowly").parse.clauses
    assert [c.speed for c in slow] == [0.5, 0.5]
    refused = session.understand("wiggle 50 times")
    assert refused.status == "not_understood" and "1 to 20 times" in (refused.reason or "")


def test_repetition_works_for_any_command(session: Session) -> None:
    clauses = session.understand("move up 2 cm twice").parse.clauses
    assert [(c.event, c.place, c.path.value if c.path else None) for c in clauses] == [("Move", "Up", 0.02)] * 2


def test_it_in_a_step_is_the_object_the_procedure_is_used_on(session: Session) -> None:
    assert _steps(session, "stash the cup") == [("Place", "Cup", "Box", "stash")]
    red = session.understand("stash the red cup").parse.clauses[0]
    assert (red.object, red.attributes, red.object_text) == ("Cup", ("Red",), "cup")
    assert _steps(session, "stash the bottle and the scissors") == [
        ("Place", "Bottle", "Box", "stash"),
        ("Place", "Scissors", "Box", "stash"),
    ]
    compound = _steps(session, "grab the cup then stash it")
    assert compound == [("Grab", "Cup", None, None), ("Place", "Cup", "Box", "stash")]


def test_a_procedure_used_without_its_object_says_what_it_needs(session: Session) -> None:
    reply = session.understand("stash")
    assert reply.status == "not_understood"
    assert "stash needs an object" in (reply.reason or "") and "stash the cup" in (reply.reason or "")
    reply = session.understand("wiggle the cup")
    assert reply.status == "not_understood" and "'wiggle' takes no object" in (reply.reason or "")


def test_procedures_may_use_procedures(session: Session) -> None:
    assert session.understand("shake means wiggle then move up 2 cm").status == "taught"
    assert _steps(session, "shake") == [
        ("Move", None, "Left", "shake"),
        ("Move", None, "Right", "shake"),
        ("Move", None, "Up", "shake"),
    ]


def test_a_procedure_that_uses_itself_is_refused_with_the_cycle_named(session: Session) -> None:
    reply = session.understand("loop means move left 5 cm then loop")
    assert reply.status == "not_understood"
    assert "'loop' cannot be taught: it would use itself (loop → loop)" in (reply.reason or "")
    assert "loop" not in session.lexicon.procedures


def test_a_cycle_in_a_hand_edited_overlay_is_named_and_ignored(tmp_path: Path) -> None:
    overlay = LearnedOverlay(tmp_path)
    rows = [
        LearnedWord("ping", "procedures", "pong", "now", "ping means pong", ("move left 1 cm", "pong")),
        LearnedWord("pong", "procedures", "ping", "now", "pong means ping", ("ping",)),
    ]
    overlay.update(lambda ws: (*ws, *rows))
    lexicon, warnings = load_lexicon(tmp_path)
    assert list(lexicon.procedures) == ["ping"]  # the first is kept; the one that closes the loop is not
    assert any("'pong' uses itself (pong → ping → pong)" in w for w in warnings), warnings
    reply = Session(tmp_path).understand("ping")
    assert reply.status == "not_understood"
    assert "step 2 of 'ping' ('pong') cannot be done" in (reply.reason or ""), reply.reason


@pytest.mark.parametrize(
    ("sentence", "why"),
    [
        ("grab means move left 5 cm", "'grab' is a base word (Grab, action) and cannot be redefined"),
        ("halt means move left 5 cm", "it is the stop word 'halt'"),
        ("never mind means move left 5 cm", "the negation 'never'"),
        ("blorp means move 5 cm", "is not a command I can do"),
        ("blorp means do not grab the cup", "is not a command I can do"),
    ],
)
def test_bad_definitions_are_refused_and_nothing_is_saved(tmp_path: Path, sentence: str, why: str) -> None:
    s = Session(tmp_path)
    reply = s.understand(sentence)
    assert reply.status == "not_understood"
    assert why in (reply.reason or ""), reply.reason
    assert LearnedOverlay(tmp_path).read() == ()


def test_a_procedure_cannot_be_retaught_while_it_stands(session: Session) -> None:
    reply = session.understand("stash means grab the cup")
    assert reply.status == "not_understood" and "forget it first" in (reply.reason or "")
    assert session.lexicon.procedures["stash"].steps == ("put it in the box",)


def test_forgetting_what_another_procedure_uses_says_which(session: Session) -> None:
    assert session.understand("shake means wiggle twice").status == "taught"
    reply = session.understand("forget wiggle")
    assert reply.status == "not_understood"
    assert "'wiggle' is used by the procedure shake" in (reply.reason or "")
    assert "wiggle" in session.lexicon.procedures
    assert session.understand("forget shake").status == "forgotten"
    forgotten = session.understand("forget wiggle")
    assert forgotten.status == "forgotten" and "was move left 5 cm, then move right 5 cm" in forgotten.changes[0]
    assert session.understand("wiggle").status == "not_understood"


def test_a_word_a_procedure_uses_cannot_be_forgotten_either(tmp_path: Path) -> None:
    s = Session(tmp_path)
    assert s.understand("yank means grab").status == "taught"
    assert s.understand("snag means yank it then move up 5 cm").status == "taught"
    reply = s.understand("forget yank")
    assert reply.status == "not_understood" and "used by the procedure snag" in (reply.reason or "")


def test_procedures_persist_and_are_listed(session: Session, tmp_path: Path) -> None:
    again = Session(tmp_path)
    assert again.lexicon.procedures["wiggle"].steps == ("move left 5 cm", "move right 5 cm")
    assert _steps(again, "stash the book") == [("Place", "Book", "Box", "stash")]
    rows = again.registry.run(":lexicon procedures").table
    assert ("procedures.wiggle", "move left 5 cm, then move right 5 cm (taught)") in rows
    events = again.registry.run(":lexicon events").table
    assert not any(name == "events.wiggle" for name, _ in events)  # a procedure is no synonym of an event
    on_disk = json.loads((tmp_path / "learned.json").read_text())["words"]
    assert on_disk[0]["steps"] == ["move left 5 cm", "move right 5 cm"] and on_disk[0]["category"] == "procedures"


def test_procedures_complete_and_are_speakable(session: Session) -> None:
    from nlrp_repl.completion import completion_words
    from nlrp_repl.speech.grammar import sentences

    assert {"wiggle", "stash"} <= set(completion_words(session.lexicon, [], []))
    said = sentences(session.lexicon, n=4000)
    assert any(s.split()[0] == "wiggle" and "means" not in s for s in said)  # "wiggle", "wiggle twice" ...
    assert any(s.startswith(("stash the ", "stash it", "stash them")) for s in said)  # it takes an object
    assert not any(s.startswith(("wiggle the ", "wiggle it", "wiggle them")) for s in said)  # this one does not


def test_nlrp_parse_and_lexicon_list_from_the_shell(tmp_path: Path) -> None:
    def nlrp(*args: str) -> subprocess.CompletedProcess[str]:
        cmd = [sys.executable, "-m", "nlrp_repl", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120)

    out = nlrp("parse", "--json", "--lexicon-dir", str(tmp_path), WIGGLE, "wiggle twice")
    taught, used = (json.loads(line) for line in out.stdout.splitlines())
    assert taught["kind"] == "teach" and taught["taught"]["steps"] == ["move left 5 cm", "move right 5 cm"]
    assert used["kind"] == "command" and [c["from"] for c in used["clauses"]] == ["wiggle"] * 4
    listed = nlrp("lexicon", "list", "procedures", "--lexicon-dir", str(tmp_path))
    assert listed.stdout.strip() == "procedures.wiggle: move left 5 cm, then move right 5 cm  (taught)"
    ran = json.loads(nlrp("run", "--json", "--lexicon-dir", str(tmp_path), "wiggle").stdout)
    step = ran["steps"][0]
    assert step["status"] == "done" and [(c["place"], c["from"]) for c in step["clauses"]] == [
        ("Left", "wiggle"),
        ("Right", "wiggle"),
    ]


# -- in the world -----------------------------------------------------------------------------------------


@pytest.fixture
def world(tmp_path: Path) -> Session:
    s = Session(tmp_path, perception="oracle")
    for sentence in (WIGGLE, "reach out means move left 5 cm then move forward 2 m"):
        assert s.handle(sentence).status == "taught"
    return s


def _tcp(session: Session) -> list[float]:
    return list(session.world()["tcp"]["position"])


def test_a_procedure_moves_the_arm_step_by_step(world: Session) -> None:
    start = _tcp(world)
    reply = world.handle("wiggle")
    assert reply.status == "done", reply.reason
    assert len(reply.changes) == 2
    assert _tcp(world) == pytest.approx(start, abs=0.01)  # left 5 cm, then right 5 cm: back where it was


def test_a_refused_step_refuses_the_whole_call_and_nothing_moves(world: Session) -> None:
    start = _tcp(world)
    reply = world.handle("reach out")
    assert reply.status == "refused"
    assert "clause 2 of 2" in (reply.reason or "") and "nothing was done" in (reply.reason or "")
    assert _tcp(world) == pytest.approx(start, abs=1e-4)


def test_undo_takes_back_the_whole_procedure(world: Session) -> None:
    start = _tcp(world)
    assert world.handle("move up 5 cm then wiggle").status == "done"
    assert world.undo()
    assert _tcp(world) == pytest.approx(start, abs=1e-4)


# -- crash safety --------------------------------------------------------------------------------------------

TEACHER = r"""
import sys
from pathlib import Path
from nlrp_repl.lexicon import LearnedOverlay, load_lexicon
from nlrp_repl.lexicon.procedures import teach_procedure
directory = Path(sys.argv[1])
overlay = LearnedOverlay(directory)
lexicon = load_lexicon(directory)[0]
print("ready", flush=True)
for i in range(10_000):
    word = f"wiggle{chr(97 + i % 26)}{chr(97 + i // 26 % 26)}{chr(97 + i // 676 % 26)}"
    _, lexicon = teach_procedure(overlay, lexicon, word, ("move left 5 cm", "move right 5 cm"), f"{word} means ...")
    print("ack", word, flush=True)
"""


@pytest.mark.slow
def test_killing_a_teacher_of_procedures_at_any_instant_loses_no_acknowledged_one(tmp_path: Path) -> None:
    rng = random.Random(20261215)
    for attempt in range(10):
        d = tmp_path / f"run{attempt}"
        proc = subprocess.Popen([sys.executable, "-c", TEACHER, str(d)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.05, 0.6))
        proc.kill()  # SIGKILL: no handler, no flush, no cleanup
        out, _ = proc.communicate()
        acked = {f[1] for f in (line.split() for line in out.split("\n")[:-1]) if f[:1] == ["ack"] and len(f) == 2}
        if not (d / "learned.json").exists():
            assert not acked
            continue
        lexicon, warnings = load_lexicon(d)  # never a torn file: every procedure loads, none is ignored
        assert warnings == []
        assert acked <= set(lexicon.procedures), f"attempt {attempt}: lost {sorted(acked - set(lexicon.procedures))}"
        assert len(lexicon.procedures) - len(acked) <= 1
        assert all(p.steps == ("move left 5 cm", "move right 5 cm") for p in lexicon.procedures.values())


def test_a_word_taught_as_a_procedure_is_a_procedure_of_one_step(session: Session, tmp_path: Path) -> None:
    from nlrp_repl.lexicon.teach import teach

    taught, lexicon = teach(session.language.overlay, session.lexicon, "jiggle", "wiggle", "jiggle means wiggle")
    assert (taught.category, taught.steps) == ("procedures", ("wiggle",))
    assert lexicon.procedures["jiggle"].steps == ("wiggle",)
    again, warnings = load_lexicon(tmp_path)  # it survives a reload: not a synonym of an event that is no base key
    assert warnings == [] and again.procedures["jiggle"].steps == ("wiggle",)


# -- the console and speech ----------------------------------------------------------------------------------


def test_the_console_completes_shows_and_lists_a_procedure_at_once(tmp_path: Path) -> None:
    import io

    from prompt_toolkit.document import Document
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput
    from rich.console import Console

    from nlrp_repl.shell import Shell

    out = io.StringIO()
    with create_pipe_input() as pipe:
        shell = Shell(
            Session(tmp_path / "lex"),
            console=Console(file=out, width=110, color_system=None, force_terminal=False),
            input=pipe,
            output=DummyOutput(),
            history_path=tmp_path / "history",
        )
        complete = lambda text: [c.text for c in shell.completer.get_completions(Document(text), None)]  # noqa: E731
        assert "wiggle" not in complete("wig")
        shell.dispatch(WIGGLE)
        assert "wiggle" in complete("wig")
        shell.dispatch("wiggle?")  # explained, not done
        shell.dispatch(":lexicon procedures")
        shell.close()
    text = out.getvalue()
    assert "taught: wiggle → move left 5 cm, then move right 5 cm, saved" in text
    assert "(from wiggle)" in text  # the SDC table marks each step
    assert "'wiggle' is a taught procedure: move left 5 cm, then move right 5 cm" in text  # the explanation
    assert "procedures.wiggle" in text


@pytest.mark.slow
def test_a_procedure_can_be_spoken_once_taught(tmp_path: Path) -> None:
    from nlrp_repl.speech.audio import read_wav
    from nlrp_repl.speech.synth import espeak_available, say

    if not espeak_available():
        pytest.skip("espeak-ng makes the test speech: run ./dev start")
    session = Session(tmp_path / "lex")
    assert "\tstash the\t" not in session.recognizer.grammar.arpa  # a teachable word: "stash means ..." only
    assert session.understand(STASH).status == "taught"
    assert "\tstash the\t" in session.recognizer.grammar.arpa  # regenerated, with lines that use the procedure
    heard = session.hear(read_wav(say("stash the bottle", tmp_path / "stash.wav")))
    assert heard.text == "stash the bottle" and heard.certain
    clauses = session.understand(heard.text).parse.clauses
    assert [(c.event, c.object, c.place, c.origin) for c in clauses] == [("Place", "Bottle", "Box", "stash")]


def test_procedures_of_procedures_cannot_grow_without_bound(tmp_path: Path) -> None:
    s = Session(tmp_path)
    assert s.understand("creep means move left 1 cm 20 times").status == "taught"
    assert s.understand("shuffle means creep 5 times").status == "taught"  # 100 clauses: allowed
    assert len(s.understand("shuffle").parse.clauses) == 100
    reply = s.understand("shuffle 3 times")
    assert reply.status == "not_understood" and "more than 200 clauses" in (reply.reason or "")
    taught = s.understand("dance means shuffle then shuffle then shuffle")  # 300: refused when taught
    assert taught.status == "not_understood" and "more than 200 clauses" in (taught.reason or "")
