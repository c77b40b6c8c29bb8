"""Teaching and forgetting words: the rules that keep the lexicon consistent."""

from __future__ import annotations

import re
from datetime import UTC, datetime

from nlrp_repl.domain import Taught
from nlrp_repl.errors import LexiconError, listing
from nlrp_repl.lexicon.model import CATEGORIES, LearnedWord, Lexicon, phrase_key
from nlrp_repl.lexicon.store import LearnedOverlay

_WORD = re.compile(r"^[a-z][a-z'\-]*( [a-z][a-z'\-]*){0,3}$")
_ARTICLES = ("a ", "an ", "the ", "to ")
SINGULAR = {
    "events": "action",
    "objects": "object",
    "directions": "direction",
    "relations": "relation",
    "units": "unit",
}


def clean_word(text: str) -> str:
    """Normalise a taught word: lower case, single spaces, no quotes or end punctuation."""
    return " ".join(text.strip().strip("\"'`“”‘’.!?,;:").lower().split())


def _strip_articles(text: str) -> str:
    for art in _ARTICLES:
        if text.startswith(art):
            return text[len(art) :]
    return text


def resolve_meaning(lexicon: Lexicon, meaning: str) -> tuple[str, str]:
    """The (category, key) a known word or key means; LexiconError naming what is known if none."""
    text = clean_word(meaning)
    for candidate in (text, _strip_articles(text)):
        found = lexicon.lookup(candidate)
        if found:
            return found[0]
    raise LexiconError(
        f"'{meaning.strip()}' is not a word I know, so it cannot be taught as a meaning;"
        f" known actions: {listing(lexicon.category('events'))};"
        f" known objects: {listing(lexicon.category('objects'))}"
    )


def _check_new_word(lexicon: Lexicon, word: str) -> None:
    if not word:
        raise LexiconError("nothing to teach: say e.g. 'yank means grab'")
    if not _WORD.match(word):
        raise LexiconError(
            f"'{word}' cannot be taught: a taught word is one to four words of letters"
            " (hyphens and apostrophes allowed), e.g. 'yank' or 'pick up'"
        )
    key = phrase_key(word)
    triggers = lexicon.triggers
    for name in ("learn", "split", "reverse", "stop", "anaphora"):
        if key in {phrase_key(t) for t in getattr(triggers, name)}:
            raise LexiconError(f"'{word}' is a {name} trigger word and cannot be given another meaning")


def teach(overlay: LearnedOverlay, lexicon: Lexicon, word: str, meaning: str, sentence: str) -> tuple[Taught, Lexicon]:
    """Teach `word` the meaning of the known `meaning`; returns what was taught and the new snapshot."""
    word = clean_word(word)
    _check_new_word(lexicon, word)
    category, key = resolve_meaning(lexicon, meaning)
    note: list[str] = []

    def change(fresh: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        current = lexicon.with_learned(fresh)
        existing = current.lookup(word)
        if (category, key) in existing:
            note.append(f"'{word}' already means {key}")
            return fresh
        if existing:
            other_cat, other_key = existing[0]
            origin = "was taught as" if current.is_learned(word) else "already means"
            hint = f"; forget it first with 'forget {word}'" if current.is_learned(word) else ""
            raise LexiconError(
                f"'{word}' {origin} {other_key} ({SINGULAR[other_cat]}), so it cannot also mean"
                f" {key} ({SINGULAR[category]}){hint}"
            )
        when = datetime.now(UTC).isoformat(timespec="seconds")
        return (*fresh, LearnedWord(word, category, key, when, sentence))

    words = overlay.update(change)
    taught = Taught(word, key, category, note[0] if note else None)
    return taught, lexicon.with_learned(words)


def forget(overlay: LearnedOverlay, lexicon: Lexicon, word: str) -> tuple[Taught, Lexicon]:
    """Undo a taught word; base words cannot be forgotten."""
    word = clean_word(word)
    key = phrase_key(word)
    removed: list[LearnedWord] = []

    def change(fresh: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        keep = tuple(w for w in fresh if phrase_key(w.word) != key)
        removed.extend(w for w in fresh if phrase_key(w.word) == key)
        if not removed:
            base = lexicon.with_learned(()).lookup(word)
            if base:
                raise LexiconError(
                    f"'{word}' is in the base lexicon ({base[0][1]}); only taught words can be forgotten"
                )
            taught = listing(w.word for w in fresh) or "none yet"
            raise LexiconError(f"'{word}' was never taught; taught words: {taught}")
        return keep

    words = overlay.update(change)
    gone = removed[0]
    return Taught(gone.word, None, gone.category, f"forgot '{gone.word}' (was {gone.key})"), lexicon.with_learned(words)


__all__ = ["CATEGORIES", "forget", "resolve_meaning", "teach"]
