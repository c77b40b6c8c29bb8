"""Mentions (what the tagger finds in a sentence), clauses, and what one extraction accumulates.

The state of an extraction is its explanation and its first problem.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, TypeVar

from nlrp_repl.domain import Step
from nlrp_repl.lexicon.model import Lexicon, Triggers, phrase_key

T = TypeVar("T")
Reading = tuple[str, str]  # (category, key)


@dataclass
class Mention:
    """A span of tokens that the lexicon (or the number reader) recognised."""

    start: int
    end: int
    readings: tuple[Reading, ...]
    text: str
    value: float | None = None
    role: str = ""
    unknown: bool = False
    """An object noun the lexicon has no kind for: its key is the head noun, capitalised ("Trowel")."""

    _categories: tuple[Any, frozenset[str]] | None = field(default=None, repr=False, compare=False)

    def has(self, category: str) -> bool:
        """Whether one reading of the mention is of `category` (asked thousands of times a sentence)."""
        cached = self._categories
        if cached is None or cached[0] is not self.readings:
            cached = self._categories = (self.readings, frozenset(c for c, _ in self.readings))
        return category in cached[1]

    def key(self, category: str) -> str:
        """The key of the mention's reading in `category`."""
        return next(k for c, k in self.readings if c == category)


@dataclass
class Clause:
    """The tokens of one clause and how it joined the one before it."""

    start: int
    end: int
    mentions: list[Mention]
    connector: Mention | None = None
    leading: Mention | None = None
    inherit_event: Mention | None = None


@dataclass
class State:
    """What one call of `extract` accumulates: the explanation and the first problem."""

    steps: list[Step] = field(default_factory=list)
    problem: str | None = None
    suggestions: list[str] = field(default_factory=list)

    def note(self, words: str, role: str, rule: str) -> None:
        """Add a line to the explanation: these words did this, by this rule."""
        self.steps.append(Step(words, role, rule))

    def fail(self, reason: str, suggestions: Sequence[str] = ()) -> None:
        """Record a problem (only the first counts: it is the one the reply names)."""
        if self.problem is None:
            self.problem = reason
            self.suggestions.extend(suggestions)


class Tokens:
    """A spaCy Doc whose tokens are made once: the passes index tokens thousands of times a sentence.

    `tokens[k]` is the k-th Token, `tokens[a:b]` a Span, as with the Doc itself.
    """

    def __init__(self, doc: Any) -> None:
        self.doc = doc
        self.text = doc.text
        self._tokens = list(doc)
        self.taken_back: set[int] = set()
        """Token indices the speaker took back ("in the red no the blue bowl": "red no"), set by tagging."""

    def __getitem__(self, k: Any) -> Any:
        return self._tokens[k] if isinstance(k, int) else self.doc[k]

    def __len__(self) -> int:
        return len(self._tokens)

    def __iter__(self) -> Any:
        return iter(self._tokens)


def per_index(build: Callable[[Any], T]) -> Callable[[Any], T]:
    """Cache what `build(thing)` derives from an unhashable, immutable thing (a lexicon's index), by identity.

    A new lexicon snapshot (after teaching) has a new index, so it gets its own entry; a few are kept.
    """
    cache: dict[int, tuple[Any, T]] = {}

    def cached(thing: Any) -> T:
        hit = cache.get(id(thing))
        if hit is not None and hit[0] is thing:
            return hit[1]
        if len(cache) > 8:
            cache.clear()
        value = build(thing)
        cache[id(thing)] = (thing, value)
        return value

    return cached


def phrase_at(lowers: Sequence[str], i: int, keys: frozenset[tuple[str, ...]], longest: int = 8) -> int:
    """How many of the words from `i` on say one of the phrase `keys` (the longest), else 0.

    The words are re-keyed as the lexicon keys its phrases, so that the tokens "there" "'s" say "there's".
    """
    first = phrase_key(lowers[i])[:1]
    if not first or first[0] not in _starts(keys):
        return 0  # no phrase begins with this word (the usual case: cheap)
    for length in range(min(longest, len(lowers) - i), 0, -1):
        words = lowers[i : i + length]
        said = words[0] + "".join(w if w.startswith(("'", "n't")) else " " + w for w in words[1:])  # is n't: isn't
        if phrase_key(said) in keys:
            return length
    return 0


def verb_stems(word: str) -> tuple[str, ...]:
    """The verbs an -ing form may be of ("passing": pass, passe, pas; "placing": plac, place), else none."""
    return (word[:-3], word[:-3] + "e", word[:-4]) if word.endswith("ing") and len(word) > 5 else ()


@lru_cache(maxsize=64)
def _starts(keys: frozenset[tuple[str, ...]]) -> frozenset[str]:
    """The words the phrase keys begin with, as a tokenizer splits them too ("don't": "don" and "do")."""
    firsts = {key[0] for key in keys if key}
    firsts |= {key[0][:-1] for key in keys if len(key) > 1 and key[0].endswith("n") and key[1] == "'"}
    return frozenset(firsts)


@lru_cache(maxsize=64)
def trigger_keys(triggers: Triggers, name: str) -> frozenset[tuple[str, ...]]:
    """The phrase keys of one list of trigger words (computed once per lexicon snapshot)."""
    return frozenset(phrase_key(w) for w in getattr(triggers, name))


def numbered(lexicon: Lexicon, m: Mention) -> bool:
    """Whether the mention is an object word that takes a number ("joint 3")."""
    entry = lexicon.category("objects").get(m.key("objects")) if m.has("objects") else None
    return entry is not None and bool(entry.get("numbered"))


def kind_of(lexicon: Lexicon, key: str) -> str:
    """An object key's kind: the lexicon's, "joint" for a numbered joint, "scene" for a kind it lacks."""
    if key in lexicon.category("objects"):
        return str(lexicon.entry("objects", key).get("kind"))
    return "joint" if key.startswith("Joint") and key[5:].isdigit() else "scene"
