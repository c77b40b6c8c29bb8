"""Teaching and forgetting words: the rules that keep the lexicon consistent."""

from __future__ import annotations

from datetime import UTC, datetime

from nlrp_repl.domain import Taught
from nlrp_repl.errors import LexiconError, listing
from nlrp_repl.lexicon.model import CATEGORIES, LearnedWord, Lexicon, phrase_key
from nlrp_repl.lexicon.procedures import describe, users
from nlrp_repl.lexicon.store import LearnedOverlay

_ARTICLES = ("a ", "an ", "the ", "to ")
SINGULAR = {
    "events": "action",
    "objects": "object",
    "directions": "direction",
    "relations": "relation",
    "units": "unit",
    "procedures": "procedure",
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


def check_new_word(lexicon: Lexicon, word: str) -> None:
    """Refuse a word the teaching rules forbid (a stop word, a negation, ...), naming the rule."""
    problem = lexicon.rules.problem(word)
    if problem is not None:
        raise LexiconError(problem)


def teach(overlay: LearnedOverlay, lexicon: Lexicon, word: str, meaning: str, sentence: str) -> tuple[Taught, Lexicon]:
    """Teach `word` the meaning of the known `meaning`; returns what was taught and the new snapshot."""
    word = clean_word(word)
    check_new_word(lexicon, word)
    category, key = resolve_meaning(lexicon, meaning)
    if lexicon.entry(category, key).get("steps") is not None:  # "shake means wiggle": a procedure of one step
        from nlrp_repl.lexicon.procedures import teach_procedure

        return teach_procedure(overlay, lexicon, word, (clean_word(meaning),), sentence)
    note: list[str] = []

    base = lexicon.with_learned(()) if lexicon.learned else lexicon
    phrase = phrase_key(word)

    def change(fresh: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        # what the word means now: in the base, or as taught (the freshest words on disk) — no rebuild
        if fresh == lexicon.learned and not lexicon.is_learned(word):
            taught = []  # the usual case: nobody else taught since this snapshot, and the word is new
        else:
            taught = [(w.category, w.key) for w in fresh if phrase_key(w.word) == phrase]
        existing = [*base.lookup(word), *taught]
        if (category, key) in existing:
            note.append(f"'{word}' already means {key}")
            return fresh
        if existing:
            other_cat, other_key = existing[0]
            origin = "was taught as" if taught and existing[0] in taught else "already means"
            hint = f"; forget it first with 'forget {word}'" if origin == "was taught as" else ""
            raise LexiconError(
                f"'{word}' {origin} {other_key} ({SINGULAR[other_cat]}), so it cannot also mean"
                f" {key} ({SINGULAR[category]}){hint}"
            )
        when = datetime.now(UTC).isoformat(timespec="seconds")
        return (*fresh, LearnedWord(word, category, key, when, sentence))

    words = overlay.update(change)
    taught = Taught(word, key, category, note[0] if note else None)
    if words[:-1] == lexicon.learned and not note:
        return taught, lexicon.with_word(words[-1])
    return taught, lexicon.with_learned(words)


def forget(overlay: LearnedOverlay, lexicon: Lexicon, word: str) -> tuple[Taught, Lexicon]:
    """Undo a taught word; base words cannot be forgotten."""
    word = clean_word(word)
    key = phrase_key(word)
    removed: list[LearnedWord] = []

    def change(fresh: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        keep = tuple(w for w in fresh if phrase_key(w.word) != key)
        removed.extend(w for w in fresh if phrase_key(w.word) == key)
        needed_by = users(keep, word) if removed else []
        if needed_by:
            raise LexiconError(
                f"'{word}' is used by the procedure{'s' if len(needed_by) > 1 else ''} {listing(needed_by)};"
                f" forget {'them' if len(needed_by) > 1 else 'it'} first ('forget {needed_by[0]}')"
            )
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
    was = describe(gone.steps) if gone.steps else gone.key
    return Taught(gone.word, None, gone.category, f"forgot '{gone.word}' (was {was})"), lexicon.with_learned(words)


__all__ = ["CATEGORIES", "forget", "resolve_meaning", "teach"]
