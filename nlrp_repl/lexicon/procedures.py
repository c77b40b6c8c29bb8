"""Taught procedures: a word that stands for a sequence of commands ("wiggle means move left 5 cm then ...").

A procedure is stored in the learned overlay like a word (same lock, fsync and rename), with its steps
as the typed commands: they are parsed again each time the procedure is used, so "it" in a step binds
to whatever the procedure is applied to ("stash means put it in the box"; "stash the cup").  In a
lexicon snapshot each procedure is an event entry of its own (`attrs["steps"]`), so the language core,
the completer and the speech grammar take it as a verb; the language core expands it.

The rules: the word obeys the teaching rules (no stop words, negations ...), is no base word and no
taught word, and no procedure may use itself, directly or through others.  A word or procedure that
another procedure uses cannot be forgotten while that one is taught.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from types import MappingProxyType

from nlrp_repl.domain import Taught
from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon.model import CATEGORIES, PROCEDURES, Entry, LearnedWord, Lexicon, phrase_key
from nlrp_repl.lexicon.store import LearnedOverlay

PARAMETERS = ("it", "them")
"""Words of a step that stand for the object the procedure is applied to."""
MAX_STEPS = 20


def takes_object(steps: Iterable[str]) -> bool:
    """Whether a procedure's steps say "it" or "them": then it is used on an object ("stash the cup")."""
    return any(token in PARAMETERS for step in steps for token in phrase_key(step))


def _entry(lw: LearnedWord) -> Entry:
    """The event entry that makes a procedure a verb of the language core."""
    param = takes_object(lw.steps)
    attrs = {"level": "task" if param else "action", "needs": ["object"] if param else [], "steps": lw.steps}
    return Entry("events", lw.word, (lw.word,), MappingProxyType(attrs), learned=(lw.word,))


def _contains(step: str, word: str) -> bool:
    """Whether the phrase `word` occurs, whole words, in `step`."""
    key, sub = phrase_key(step), phrase_key(word)
    return any(key[i : i + len(sub)] == sub for i in range(len(key) - len(sub) + 1))


def uses(steps: Iterable[str], words: Iterable[str]) -> list[str]:
    """Which of `words` (taught words or procedures) the steps say."""
    steps = tuple(steps)
    return [w for w in words if any(_contains(s, w) for s in steps)]


def cycle(word: str, steps: Iterable[str], procedures: Mapping[str, tuple[str, ...]]) -> list[str] | None:
    """The chain by which `word` with these steps would use itself (wiggle → shake → wiggle), or None."""
    graph = {w: uses(s, [*procedures, word]) for w, s in procedures.items() if w != word}
    graph[word] = uses(steps, [*procedures, word])
    path: list[str] = []
    seen: set[str] = set()

    def visit(w: str) -> bool:
        path.append(w)
        for nxt in graph.get(w, ()):
            if nxt == word:
                path.append(word)
                return True
            if nxt not in seen:
                seen.add(nxt)
                if visit(nxt):
                    return True
        path.pop()
        return False

    return path if visit(word) else None


def procedure_entries(
    procedures: Iterable[tuple[int, LearnedWord]], merged: dict[str, dict[str, Entry]]
) -> tuple[list[tuple[int, LearnedWord]], list[str]]:
    """Add the procedures read from the overlay to `merged` as event entries; (kept, why each other was ignored)."""
    known = {phrase_key(w) for c in CATEGORIES for e in merged[c].values() for w in (e.key, *e.words)}
    kept: list[tuple[int, LearnedWord]] = []
    problems: list[str] = []
    steps_of: dict[str, tuple[str, ...]] = {}
    for i, lw in procedures:
        if phrase_key(lw.word) in known:
            problems.append(f"words[{i}] is ignored: the procedure '{lw.word}' is already a word of the lexicon")
        elif not lw.steps or len(lw.steps) > MAX_STEPS:
            problems.append(f"words[{i}] is ignored: the procedure '{lw.word}' needs 1 to {MAX_STEPS} steps")
        elif (loop := cycle(lw.word, lw.steps, steps_of)) is not None:
            chain = " → ".join(loop)
            problems.append(f"words[{i}] is ignored: the procedure '{lw.word}' uses itself ({chain})")
        else:
            known.add(phrase_key(lw.word))
            steps_of[lw.word] = lw.steps
            merged["events"][lw.word] = _entry(lw)
            kept.append((i, lw))
    return kept, problems


def describe(steps: Iterable[str]) -> str:
    """A procedure's steps as one phrase: "move left 5 cm, then move right 5 cm"."""
    return ", then ".join(steps)


def teach_procedure(
    overlay: LearnedOverlay, lexicon: Lexicon, word: str, steps: tuple[str, ...], sentence: str
) -> tuple[Taught, Lexicon]:
    """Teach `word` as the procedure `steps` (each already understood as a command); the new snapshot."""
    from nlrp_repl.lexicon.teach import SINGULAR, check_new_word, clean_word

    word = clean_word(word)
    check_new_word(lexicon, word)
    if not steps or len(steps) > MAX_STEPS:
        raise LexiconError(f"a procedure has 1 to {MAX_STEPS} steps; '{word}' was given {len(steps)}")
    base = lexicon.with_learned(()) if lexicon.learned else lexicon
    found = base.lookup(word)
    if found:
        category, key = found[0]
        raise LexiconError(
            f"'{word}' is a base word ({key}, {SINGULAR.get(category, category)}) and cannot be redefined;"
            f" choose a new word, e.g. 'my {word}'"
        )

    def change(fresh: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        same = [w for w in fresh if phrase_key(w.word) == phrase_key(word)]
        if same:
            was = describe(same[0].steps) if same[0].category == PROCEDURES else same[0].key
            if same[0].category == PROCEDURES and same[0].steps == steps:
                return fresh
            raise LexiconError(
                f"'{word}' was taught as {was}, so it cannot also mean {describe(steps)};"
                f" forget it first with 'forget {word}'"
            )
        procedures = {w.word: w.steps for w in fresh if w.category == PROCEDURES}
        chain = cycle(word, steps, procedures)
        if chain is not None:
            raise LexiconError(
                f"'{word}' cannot be taught: it would use itself ({' → '.join(chain)}); a procedure may only use"
                " words and procedures that do not lead back to it"
            )
        when = datetime.now(UTC).isoformat(timespec="seconds")
        return (*fresh, LearnedWord(word, PROCEDURES, " then ".join(steps), when, sentence, steps))

    words = overlay.update(change)
    note = f"'{word}' already means {describe(steps)}" if words == lexicon.learned else None
    return Taught(word, None, PROCEDURES, note, steps), lexicon.with_learned(words)


def users(fresh: Iterable[LearnedWord], word: str) -> list[str]:
    """The taught procedures (other than `word`) whose steps say `word`."""
    return [w.word for w in fresh if w.category == PROCEDURES and w.word != word and uses(w.steps, [word])]


def category_rows(lexicon: Lexicon, category: str) -> list[tuple[str, str, str]]:
    """(key, its words, what of it was taught) of one category as listings show it; procedures with their steps."""
    if category == PROCEDURES:
        return [(w, describe(lw.steps), "taught") for w, lw in lexicon.procedures.items()]
    return [
        (key, ", ".join(entry.words), f"taught: {', '.join(entry.learned)}" if entry.learned else "")
        for key, entry in lexicon.category(category).items()
        if entry.get("steps") is None  # a procedure is listed under procedures
    ]
