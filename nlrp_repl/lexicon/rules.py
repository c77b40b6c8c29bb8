"""The rules every taught word obeys, whether it is being taught or read back from the learned overlay.

Stop words are sacred: no taught word or phrase may be, or contain, a stop word (in any inflection:
"stopping", "halted"), a negation ("not", "don't", "never", "no"), a politeness or padding word
("please"), or a word of teaching and forgetting ("means", "forget") — else "stop" could be made
to grab, or a command could hide a "don't".  The same rules screen the overlay when it is loaded:
a bad entry is named and ignored, and the file is kept as it is.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Mapping

from nlrp_repl.lexicon.model import CATEGORIES, PROCEDURES, Entry, LearnedWord, Triggers, phrase_key

WORD = re.compile(r"^[a-z][a-z'\-]*( [a-z][a-z'\-]*){0,3}$")
"""A taught word: one to four words of letters (hyphens and apostrophes allowed)."""
NEGATIONS = ("not", "don't", "dont", "do not", "never", "no", "n't", "nor", "cannot", "can't", "won't", "none")
"""Negations refused in any taught phrase, beside the lexicon's own negation triggers."""
FORGET_WORDS = ("forget", "unlearn", "untrain")
"""The words that begin a "forget X" sentence (the language core's forget rule)."""
POLITE = ("please", "pls", "plz", "kindly", "thanks")
"""Politeness words refused anywhere in a taught phrase (other one-word fillers only as the whole word)."""
MAX_WORD_CHARS = 60


def _inflections(word: str) -> set[str]:
    """A word and its regular inflections: stop -> stops, stopped, stopping; halt -> halted, halting."""
    forms = {word, word + "s", word + "es", word + "ed", word + "d", word + "ing", word + "er"}
    if word and word[-1] not in "aeiouwxy":
        forms |= {word + word[-1] + "ed", word + word[-1] + "ing", word + word[-1] + "er"}
    if word.endswith("e"):
        forms |= {word[:-1] + "ing", word[:-1] + "ed"}
    return forms


def _spans(key: tuple[str, ...], longest: int) -> list[tuple[str, ...]]:
    """Every contiguous run of at most `longest` tokens of a key."""
    return [key[i : i + n] for n in range(1, longest + 1) for i in range(len(key) - n + 1)]


_LABELS = {
    "stop": ("the stop word", "stop words always stop the arm"),
    "negation": ("the negation", "a negation never becomes a command"),
    "function": ("the word", "it is a word of politeness, teaching or forgetting"),
}


class WordRules:
    """The forbidden words of one base lexicon, prepared once (checks are then cheap per word)."""

    def __init__(self, triggers: Triggers, stop_words: Iterable[str] = ()) -> None:
        stops = {*triggers.stop, *stop_words}
        self.stop = self._phrases(stops, inflect=True)
        """Stop words and phrases (and the inflections of one-word ones), as token tuples."""
        self.negation = self._phrases((*NEGATIONS, *getattr(triggers, "negation", ())), inflect=False)
        # a padding word of one token ("right", "so", "now") may be part of a phrase ("hard right"), not the word
        fillers = self._phrases(triggers.filler, inflect=False)
        lone = {f for f in fillers if len(f) == 1 and f[0] not in POLITE}
        self.function = self._phrases((*triggers.learn, *FORGET_WORDS, *POLITE), inflect=False) | (fillers - lone)
        self.whole = lone | {
            phrase_key(t) for name in ("split", "reverse", "anaphora") for t in getattr(triggers, name)
        }
        self.order = ("stop", "negation", "function")
        self.forbidden: dict[tuple[str, ...], str] = {}
        for kind, phrases in (("function", self.function), ("negation", self.negation), ("stop", self.stop)):
            self.forbidden.update(dict.fromkeys(phrases, kind))  # stop wins where a phrase is in several
        self.longest = max((len(k) for k in self.forbidden), default=1)
        self._tokens = {token for phrase in self.forbidden for token in phrase}
        self._stop_triggers = {phrase_key(s) for s in triggers.stop}
        self._one_word_fillers = {key[0] for key in fillers if len(key) == 1}
        self._problems: dict[str, str | None] = {}

    @staticmethod
    def _phrases(words: Iterable[str], inflect: bool) -> set[tuple[str, ...]]:
        out: set[tuple[str, ...]] = set()
        for word in words:
            key = phrase_key(word)
            if not key:
                continue
            out.add(key)
            if inflect and len(key) == 1:
                out |= {(form,) for form in _inflections(key[0])}
            if "'" in word:  # "don't" is also typed "dont"
                out.add(phrase_key(word.replace("'", "")))
        return out

    def problem(self, word: str) -> str | None:
        """Why `word` (already cleaned: lower case, single spaces) cannot be a taught word, or None."""
        if word not in self._problems:  # each snapshot screens every taught word again: remember them
            if len(self._problems) > 200_000:
                self._problems.clear()
            self._problems[word] = self._problem(word)
        return self._problems[word]

    def _problem(self, word: str) -> str | None:
        if not word:
            return "nothing to teach: say e.g. 'yank means grab'"
        if len(word) > MAX_WORD_CHARS or not WORD.match(word):
            shown = word if len(word) <= MAX_WORD_CHARS else word[:MAX_WORD_CHARS] + "…"
            return (
                f"'{shown}' cannot be taught: a taught word is one to four words of letters"
                " (hyphens and apostrophes allowed), e.g. 'yank' or 'pick up'"
            )
        key = phrase_key(word)
        variants = [key, phrase_key(word.replace("'", ""))] if "'" in word else [key]
        if not any(token in self._tokens for variant in variants for token in variant):
            variants = []  # no token of it is in any forbidden phrase: the usual case, decided at once
        found: list[tuple[int, tuple[str, ...], bool]] = []
        for variant in variants:
            for span in _spans(variant, self.longest):
                kind = self.forbidden.get(span)
                if kind is not None:
                    found.append((self.order.index(kind), span, span == variant))
        if found:
            rank, span, whole = min(found)
            label, why = _LABELS[self.order[rank]]
            shown = " ".join(span).replace(" ' ", "'")
            return f"'{word}' cannot be taught: it {'is' if whole else 'contains'} {label} '{shown}' ({why})"
        if key in self.whole:
            return f"'{word}' is a trigger word (it pads, splits or links commands) and cannot be given another meaning"
        return None

    def contains_stop(self, text: str) -> bool:
        """Whether a typed line holds a stop word anywhere ("stop moving", "please halt", "freeze!")."""
        return any(span in self.stop for span in _spans(phrase_key(text), self.longest))

    def holds_stop(self, text: str) -> bool:
        """Whether a line typed while the arm moves stops it.

        It holds a stop word anywhere, or is one but for padding and punctuation ("stand, still").
        """
        if self.contains_stop(text):
            return True
        words = tuple(w for w in phrase_key(text) if w.isalnum() and w not in self._one_word_fillers)
        return bool(words) and words in self._stop_triggers

    def screen(self, words: Iterable[LearnedWord]) -> tuple[list[tuple[int, LearnedWord]], list[str]]:
        """The learned words that obey the rules (with their places in the file), and why each other one is ignored."""
        kept: list[tuple[int, LearnedWord]] = []
        problems: list[str] = []
        for i, lw in enumerate(words):
            problem = self.problem(lw.word)
            if problem is None and lw.category not in CATEGORIES and lw.category != PROCEDURES:
                problem = f"'{lw.word}' has the category '{lw.category}'; valid: {', '.join((*CATEGORIES, PROCEDURES))}"
            if problem is None:
                kept.append((i, lw))
            else:
                problems.append(f"words[{i}] is ignored: {problem}")
        return kept, problems


def rules_of(triggers: Triggers, events: Mapping[str, Entry]) -> WordRules:
    """The rules of one base lexicon: its triggers and the Stop event's words (built once per lexicon base)."""
    stop = events.get("Stop")
    return _rules_for(triggers, stop.words if stop else ())


@functools.lru_cache(maxsize=8)
def _rules_for(triggers: Triggers, stop_words: tuple[str, ...]) -> WordRules:
    return WordRules(triggers, stop_words)
