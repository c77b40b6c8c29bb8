"""WordNet, shipped with the package: suggestions and the relation of unknown verbs to categories."""

from __future__ import annotations

import subprocess
import sys

from nlrp_repl.nlu.wordnet import first_sense_synonyms, related_category, suggest


def test_wordnet_loads_offline_in_a_fresh_process() -> None:
    # how fast is the benchmark's figure (`./dev bench language`), not a timed test's
    code = "from nlrp_repl.nlu.wordnet import wordnet; w = wordnet(); print(len(w.synsets('grab', pos='v')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert int(out.stdout) >= 5  # WordNet 3.0 has nine verb senses of 'grab' ... and found them with no network


def test_first_sense_synonyms() -> None:
    assert "catch" in first_sense_synonyms("grab", "v")
    assert first_sense_synonyms("qwertyuiop") == []


def test_unknown_verbs_are_related_to_categories(base_lexicon) -> None:
    assert related_category("snatch", base_lexicon) == ("events", "Grab")
    assert related_category("qwertyuiop", base_lexicon) is None


def test_suggest_lists_only_words_not_yet_known(base_lexicon) -> None:
    key, words = suggest("Move", base_lexicon)
    assert key == "Move" and words and all(not base_lexicon.lookup(w) for w in words)
    key, words = suggest("grasp", base_lexicon)
    assert key == "Grab" and all(not base_lexicon.lookup(w) for w in words)


def test_not_understood_names_the_wordnet_category(parser) -> None:
    result = parser.parse("yank the cup").result  # WordNet: yank is a kind of pull (a Push word), not a sense of it
    assert result.kind == "not_understood"
    assert "WordNet relates it to Push" in (result.reason or "")
    assert "yank means push" in (result.reason or "")


def test_a_verb_of_the_same_wordnet_sense_is_read_as_that_word_and_said(parser) -> None:
    result = parser.parse("hoist the cup").result  # WordNet: hoist, lift, wind — one sense
    assert result.kind == "command" and result.clauses[0].event == "Grab" and result.clauses[0].object == "Cup"
    assert [i.to_json() for i in result.inferred] == [{"word": "hoist", "meaning": "Grab", "via": "wordnet"}]


def test_unambiguous_typing_slips_are_corrected_and_said(parser) -> None:
    for text, slip, read in (
        ("grap the cup", "grap", "grab"),
        ("move rigth 4 cm", "rigth", "right"),
        ("go forward 10 centimetrs", "centimetrs", "centimetre"),
    ):
        result = parser.parse(text).result
        assert result.kind == "command", text
        assert [(i.word, i.meaning, i.via) for i in result.inferred] == [(slip, read, "spelling")], text
    assert parser.parse("put the cap on the jar").result.clauses[0].object == "Lid"  # a real word: not 'cup'


def test_close_spellings_are_suggested_when_no_single_correction_fits(parser) -> None:
    result = parser.parse("plack the cup").result  # place? pack? pluck? — not one meaning
    assert result.kind == "not_understood" and "did you mean" in (result.reason or "")
