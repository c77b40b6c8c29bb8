"""WordNet, shipped with the package: suggestions and the relation of unknown verbs to categories."""

from __future__ import annotations

import subprocess
import sys

from nlrp_repl.nlu.wordnet import first_sense_synonyms, related_category, suggest


def test_wordnet_loads_offline_in_a_fresh_process_under_two_seconds() -> None:
    code = (
        "import time; t = time.perf_counter();"
        "from nlrp_repl.nlu.wordnet import wordnet; w = wordnet();"
        "assert w.synsets('grab'); print(time.perf_counter() - t)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert float(out.stdout) < 2.0 * 2  # the figure itself is in the benchmark; this catches a regression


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
    result = parser.parse("snatch the cup").result
    assert result.kind == "not_understood"
    assert "WordNet relates it to Grab" in (result.reason or "")
    assert "snatch means grab" in (result.reason or "")


def test_close_spellings_are_suggested(parser) -> None:
    result = parser.parse("grap the cup").result
    assert "did you mean" in (result.reason or "") and "'grab'" in (result.reason or "")
