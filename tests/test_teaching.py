"""Teaching and forgetting words: detection, persistence, conflicts, and use at once."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nlrp_repl.engine import Session
from nlrp_repl.lexicon import LearnedOverlay, load_lexicon


@pytest.mark.parametrize(
    ("sentence", "word", "meaning", "category"),
    [
        ("yank means grab", "yank", "Grab", "events"),
        ("teddy means teddy bear", "teddy", "TeddyBear", "objects"),
        ("scooch implies move", "scooch", "Move", "events"),
        ("pick up means grab", "pick up", "Grab", "events"),
        ("Yank means Grab.", "yank", "Grab", "events"),
        ("please, snatch means grab", "snatch", "Grab", "events"),
        ("'jar' means cup", "jar", "Cup", "objects"),
        ("wobble is the same as rotate", "wobble", "Rotate", "events"),
        ("thingy stands for the box", "thingy", "Box", "objects"),
        ("YANK MEANS GRAB", "yank", "Grab", "events"),
        ("skyward-ish means up", "skyward-ish", "Up", "directions"),
    ],
)
def test_teach_sentences_are_detected(parser, sentence, word, meaning, category) -> None:
    result = parser.parse(sentence).result
    assert result.kind == "teach", result.reason
    assert result.taught is not None
    assert (result.taught.word, result.taught.meaning, result.taught.category) == (word, meaning, category)


def test_taught_word_works_at_once_and_after_restart(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    assert s.understand("yank the bottle").status == "not_understood"
    reply = s.understand("yank means grab")
    assert reply.status == "taught"
    assert "yank → Grab, saved" in reply.changes
    assert s.understand("yank the bottle").parse.clauses[0].event == "Grab"
    assert s.understand("try yanking the bottle").parse.clauses[0].event == "Grab"  # inflections via the lemma
    assert s.understand("yanked the bottle").parse.clauses == ()  # the past tense tells what was done
    again = Session(lexicon_dir)  # a restart
    assert again.understand("yank the teddy bear").parse.clauses[0].object == "TeddyBear"
    data = json.loads((lexicon_dir / "learned.json").read_text())
    entry = data["words"][0]
    assert entry["word"] == "yank" and entry["key"] == "Grab" and entry["sentence"] == "yank means grab"
    assert entry["taught_at"].startswith("20")


def test_multi_word_teaching_is_used_whole(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    assert s.understand("snap up means grab").status == "taught"
    clause = s.understand("snap up the cup").parse.clauses[0]
    assert (clause.event, clause.object) == ("Grab", "Cup")


def test_taught_object_and_direction(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    assert s.understand("flagon means cup").status == "taught"
    assert s.understand("grab the flagon").parse.clauses[0].object == "Cup"
    assert s.understand("skyward-ish means up").status == "taught"
    assert s.understand("move skyward-ish 3 cm").parse.clauses[0].place == "Up"


def test_forget_undoes_a_taught_word(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    s.understand("yank means grab")
    reply = s.understand("forget yank")
    assert reply.status == "forgotten" and reply.parse.taught and reply.parse.taught.meaning is None
    assert s.understand("yank the bottle").status == "not_understood"
    assert Session(lexicon_dir).understand("yank the bottle").status == "not_understood"


def test_forget_a_base_word_is_refused(lexicon_dir: Path) -> None:
    reply = Session(lexicon_dir).understand("forget grab")
    assert reply.status == "not_understood"
    assert "'grab' is in the base lexicon" in (reply.reason or "")


def test_forget_an_unknown_word_names_the_taught_ones(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    s.understand("yank means grab")
    reply = s.understand("forget zorp")
    assert "'zorp' was never taught" in (reply.reason or "") and "yank" in (reply.reason or "")


def test_teaching_a_word_that_means_something_else_names_both(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    reply = s.understand("grab means move")
    assert reply.status == "not_understood"
    assert "'grab' already means Grab" in (reply.reason or "") and "Move" in (reply.reason or "")
    s.understand("yank means grab")
    reply = s.understand("yank means open")
    assert "'yank' was taught as Grab" in (reply.reason or "") and "forget yank" in (reply.reason or "")


def test_teaching_an_unknown_meaning_is_refused(lexicon_dir: Path) -> None:
    reply = Session(lexicon_dir).understand("yank means flurble")
    assert reply.status == "not_understood"
    assert "'flurble' is not a word I know" in (reply.reason or "")
    assert not (lexicon_dir / "learned.json").exists()


def test_teaching_the_same_meaning_twice_is_a_no_op(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    s.understand("yank means grab")
    reply = s.understand("yank means grab")
    assert reply.status == "taught" and "already means Grab" in reply.changes[0]
    assert len(LearnedOverlay(lexicon_dir).read()) == 1


@pytest.mark.parametrize(
    "bad", ["then means grab", "it means cup", "stop means grab", "123 means grab", "a b c d e means grab"]
)
def test_trigger_words_and_junk_cannot_be_taught(lexicon_dir: Path, bad: str) -> None:
    reply = Session(lexicon_dir).understand(bad)
    assert reply.status == "not_understood"
    assert reply.reason


def test_damaged_overlay_is_a_warning_naming_file_and_line(lexicon_dir: Path) -> None:
    (lexicon_dir / "learned.json").write_text('{"format": 1,\n "words": [\n  {"word": "yank",,}\n]}')
    lexicon, warnings = load_lexicon(lexicon_dir)
    assert len(warnings) == 1 and "learned.json:3" in warnings[0]
    assert lexicon.lookup("grab")  # the base lexicon still loads
    s = Session(lexicon_dir)
    assert s.language.warnings and s.understand("grab the cup").parse.clauses[0].event == "Grab"


def test_teach_and_forget_commands_take_the_words_as_given(lexicon_dir: Path) -> None:
    s = Session(lexicon_dir)
    refused = s.teach(["don't", "grab"])  # a word to refuse by its rule, not a sentence read as a negation
    assert refused.status == "not_understood" and "the negation" in (refused.reason or "")
    taught = s.teach(["tidy", "move left 5 cm then go home"])  # a whole command as the meaning: a procedure
    assert taught.status == "taught" and taught.text == "tidy means move left 5 cm then go home"
    assert [c.event for c in s.understand("tidy").parse.clauses] == ["Move", "Home"]
    forgotten = s.teach(["tidy"], forgetting=True)
    assert forgotten.status == "forgotten" and s.understand("tidy").status == "not_understood"
    assert [r.status for r in s.history] == ["not_understood", "taught", "forgotten"]  # kept, as typed lines are
