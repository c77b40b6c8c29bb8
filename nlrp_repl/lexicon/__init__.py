"""The lexicon: base files plus the learned overlay, as immutable snapshots."""

from __future__ import annotations

from pathlib import Path

from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon.model import CATEGORIES, Entry, LearnedWord, Lexicon, Triggers, phrase_key
from nlrp_repl.lexicon.schema import load_base
from nlrp_repl.lexicon.store import LearnedOverlay
from nlrp_repl.paths import BASE_LEXICON_DIR

__all__ = [
    "CATEGORIES",
    "Entry",
    "LearnedOverlay",
    "LearnedWord",
    "Lexicon",
    "Triggers",
    "load_lexicon",
    "phrase_key",
]


def load_lexicon(learned_dir: Path | None, base_dir: Path = BASE_LEXICON_DIR) -> tuple[Lexicon, list[str]]:
    """The base lexicon plus the words learned in `learned_dir`, and any warnings.

    A damaged learned overlay is a warning (the base lexicon still loads), and so is each learned
    word that breaks the teaching rules (it is ignored); a damaged base is a LexiconError.
    """
    entries, triggers, vague = load_base(base_dir)
    warnings: list[str] = []
    learned: tuple[LearnedWord, ...] = ()
    overlay = LearnedOverlay(learned_dir) if learned_dir is not None else None
    if overlay is not None:
        try:
            learned = overlay.read()
        except LexiconError as exc:
            warnings.append(str(exc))
    lexicon = Lexicon.build(entries, triggers, vague, learned)
    if overlay is not None:  # bad entries are named and ignored; the file is kept as it is
        warnings.extend(f"{overlay.path}: {problem}" for problem in lexicon.rejected)
    return lexicon, warnings
