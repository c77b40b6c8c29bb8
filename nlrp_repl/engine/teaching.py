"""Teaching applied: a sentence, or the words of `:teach` / `:forget` (and `nlrp lexicon teach|forget`).

A sentence is "yank means grab", a procedure "tidy means A then B", "forget yank"; the words of a command go
straight to the teaching rules.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

from nlrp_repl.domain import ParseResult, Reply, Status, Taught
from nlrp_repl.errors import NlrpError
from nlrp_repl.lexicon import LearnedOverlay, Lexicon
from nlrp_repl.lexicon.procedures import describe, teach_procedure
from nlrp_repl.lexicon.teach import clean_word, forget, teach
from nlrp_repl.nlu import Understanding

Applied = tuple[Reply, Lexicon | None, str | None]
"""The reply (saved in the overlay at once), the new lexicon (None when nothing was learned: the reply says
why, as "not_understood"), and the word that may now be spoken (None after forgetting)."""


def apply_teaching(overlay: LearnedOverlay, lexicon: Lexicon, text: str, understanding: Understanding) -> Applied:
    """A teaching sentence, as the language core read it."""
    result, word = understanding.result, understanding.forget
    taught = result.taught
    assert taught is not None
    if word is not None:
        return _applied(text, result, "forgotten", lambda: forget(overlay, lexicon, word))
    sentence, steps, meaning = text.strip(), taught.steps, taught.meaning
    if steps:
        return _applied(text, result, "taught", lambda: teach_procedure(overlay, lexicon, taught.word, steps, sentence))
    assert meaning is not None
    return _applied(text, result, "taught", lambda: teach(overlay, lexicon, taught.word, meaning, sentence))


def apply_words(overlay: LearnedOverlay, lexicon: Lexicon, words: Sequence[str], forgetting: bool) -> Applied:
    """`:teach WORD... MEANING` / `:forget WORD...`: the words as given, not read as a sentence.

    So "don't" is a word to refuse, not a negation.  The last word is the meaning: a known word, or a whole
    command (a procedure).
    """
    if forgetting:
        word = " ".join(words)
        sentence = f"forget {word}"
        return _applied(sentence, ParseResult(sentence, "teach"), "forgotten", lambda: forget(overlay, lexicon, word))
    word, meaning, sentence = " ".join(words[:-1]), words[-1], teaching_sentence(words)

    def learn() -> tuple[Taught, Lexicon]:
        if len(meaning.split()) > 1 and not lexicon.lookup(meaning):
            from nlrp_repl.nlu.procedures import read_steps

            return teach_procedure(overlay, lexicon, word, read_steps(lexicon, clean_word(word), meaning), sentence)
        return teach(overlay, lexicon, word, meaning, sentence)

    return _applied(sentence, ParseResult(sentence, "teach"), "taught", learn)


def _applied(text: str, result: ParseResult, status: Status, learn: Callable[[], tuple[Taught, Lexicon]]) -> Applied:
    try:
        taught, learned = learn()
    except NlrpError as exc:
        bad = replace(result, kind="not_understood", taught=None, reason=str(exc))
        return Reply(text, bad, "not_understood", str(exc)), None, None
    reply = Reply(text, replace(result, taught=taught), status, changes=(saved_note(taught),))
    return reply, learned, taught.word if _meaning(taught) else None


def teaching_sentence(words: Sequence[str]) -> str:
    """The sentence `:teach` and `nlrp lexicon teach` stand for: the last word is the meaning ("yank means grab")."""
    return f"{' '.join(words[:-1])} means {words[-1]}"


def saved_note(taught: Taught) -> str:
    """What a teaching saved, in one line ("yank → Grab, saved", "forgot 'yank', saved")."""
    meaning = _meaning(taught)
    return taught.note or (f"{taught.word} → {meaning}, saved" if meaning else f"forgot '{taught.word}', saved")


def _meaning(taught: Taught) -> str | None:
    return describe(taught.steps) if taught.steps else taught.meaning
