"""The lexicon as an immutable snapshot: categories, their entries, and a phrase index for matching."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from json.encoder import encode_basestring
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from nlrp_repl.domain import Quantity

if TYPE_CHECKING:
    from nlrp_repl.lexicon.rules import WordRules

_TOKEN = re.compile(r"[a-z0-9]+|[^\sa-z0-9]")

# Categories a word can belong to, in the order matching prefers when one phrase is in several.
CATEGORIES = ("events", "objects", "directions", "relations", "regions", "units", "attributes")
PROCEDURES = "procedures"
ROBOT_KINDS = ("robot", "joint")
"""The object kinds of the robot's own parts (the gripper, the arm, the wrist, joint 3): never things on the table."""
"""The category of taught procedures: a word that stands for a sequence of commands (`LearnedWord.steps`)."""


def phrase_key(text: str) -> tuple[str, ...]:
    """Normalise a word or phrase into the token tuple used for matching ("End-effector" -> end - effector)."""
    return _phrase_key(text) if len(text) < 64 else tuple(_TOKEN.findall(text.lower().replace("’", "'")))


@lru_cache(maxsize=8192)
def _phrase_key(text: str) -> tuple[str, ...]:
    # the parser asks for the same few hundred phrases' keys in every sentence
    return tuple(_TOKEN.findall(text.lower().replace("’", "'")))


@dataclass(frozen=True)
class Entry:
    """One canonical key of a category (events.Grab, objects.TeddyBear) and its words.

    `attrs` holds the category's own fields (level, default_path, kind, axis, scale ...).
    `learned` lists the words that came from the learned overlay, not the base files.
    """

    category: str
    key: str
    words: tuple[str, ...]
    attrs: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    learned: tuple[str, ...] = ()

    def get(self, name: str, default: Any = None) -> Any:
        """An attribute of the entry, or `default`."""
        return self.attrs.get(name, default)


@dataclass(frozen=True)
class LearnedWord:
    """A word taught in a session: what it means, when, and the sentence that taught it."""

    word: str
    category: str
    key: str
    taught_at: str
    sentence: str
    steps: tuple[str, ...] = ()
    """A procedure's commands, as typed ("move left 5 cm", "move right 5 cm"); empty for a word."""

    @cached_property
    def json_line(self) -> str:
        """`to_json` as one line of JSON, encoded once (rewriting 50 000 words then costs only a join)."""
        quoted = [encode_basestring(v) for v in (self.word, self.category, self.key, self.taught_at, self.sentence)]
        line = '{{"word": {}, "category": {}, "key": {}, "taught_at": {}, "sentence": {}'.format(*quoted)
        if self.steps:
            line += ', "steps": [{}]'.format(", ".join(encode_basestring(s) for s in self.steps))
        return line + "}"

    def to_json(self) -> dict[str, Any]:
        """The form stored in the learned overlay file ("steps" only for a procedure)."""
        out: dict[str, Any] = {
            "word": self.word,
            "category": self.category,
            "key": self.key,
            "taught_at": self.taught_at,
            "sentence": self.sentence,
        }
        if self.steps:
            out["steps"] = list(self.steps)
        return out


@dataclass(frozen=True)
class Triggers:
    """Trigger phrases: learn, split, reverse, stop, filler, anaphora, not_objects, manner, negation (triggers.toml)."""

    learn: tuple[str, ...]
    split: tuple[str, ...]
    reverse: tuple[str, ...]
    stop: tuple[str, ...]
    filler: tuple[str, ...]
    anaphora: tuple[str, ...]
    not_objects: tuple[str, ...]
    slow: tuple[str, ...] = ()
    fast: tuple[str, ...] = ()
    negation: tuple[str, ...] = ()
    all: tuple[str, ...] = ()
    shorthand: tuple[str, ...] = ()
    """"short = long" pairs: text-speak read as the words it stands for ("u = you", "fwd = forward")."""


def _index(
    entries: Mapping[str, Mapping[str, Entry]], triggers: Triggers, vague: Mapping[str, Any]
) -> dict[tuple[str, ...], tuple[tuple[str, str], ...]]:
    """Every phrase of the entries, the vague amounts and the triggers, to what it can mean."""
    index: dict[tuple[str, ...], list[tuple[str, str]]] = {}
    for category in CATEGORIES:
        for entry in entries[category].values():
            for word in (entry.key, *entry.words):
                k = phrase_key(word)
                if k and (category, entry.key) not in index.setdefault(k, []):
                    index[k].append((category, entry.key))
    for phrase in vague_phrases(vague):
        index.setdefault(phrase_key(phrase), []).append(("vague", "vague"))
    for trig_name in ("split", "reverse", "anaphora", "learn"):
        for phrase in getattr(triggers, trig_name):
            k = phrase_key(phrase)
            if k and ("trigger", trig_name) not in index.setdefault(k, []):
                index[k].append(("trigger", trig_name))
    return {k: tuple(v) for k, v in index.items()}


@dataclass(frozen=True)
class Lexicon:
    """An immutable snapshot of base plus learned words; rebuild (don't mutate) after teaching."""

    entries: Mapping[str, Mapping[str, Entry]]
    triggers: Triggers
    vague: Mapping[str, Any]
    learned: tuple[LearnedWord, ...] = ()
    index: Mapping[tuple[str, ...], tuple[tuple[str, str], ...]] = field(default_factory=dict, compare=False)
    max_phrase: int = field(default=1, compare=False)
    rejected: tuple[str, ...] = field(default=(), compare=False)
    """Why each learned word that breaks the teaching rules (or names no base key) was ignored."""

    @classmethod
    def build(
        cls,
        entries: Mapping[str, Mapping[str, Entry]],
        triggers: Triggers,
        vague: Mapping[str, Any],
        learned: Iterable[LearnedWord] = (),
    ) -> Lexicon:
        """Make a snapshot, folding the learned words into their entries and indexing every phrase.

        Learned words are screened by the teaching rules first (a hand-edited overlay cannot make
        "stop" grab): those that break them, or name a key the base no longer has, are left out and
        named in `rejected`.  Linear in the number of words.
        """
        from nlrp_repl.lexicon.rules import rules_of

        merged: dict[str, dict[str, Entry]] = {c: dict(entries.get(c, {})) for c in CATEGORIES}
        kept, rejected = rules_of(triggers, merged["events"]).screen(learned)
        procedures = [(i, lw) for i, lw in kept if lw.category == PROCEDURES]
        numbered: list[tuple[int, LearnedWord]] = []
        by_entry: dict[tuple[str, str], list[str]] = {}
        for i, lw in kept:
            if lw.category == PROCEDURES:
                continue
            if lw.key not in merged.get(lw.category, {}):
                rejected.append(f"words[{i}] is ignored: '{lw.word}' means {lw.category}.{lw.key}, which is not known")
                continue
            numbered.append((i, lw))
            by_entry.setdefault((lw.category, lw.key), []).append(lw.word)
        for (category, key), words in by_entry.items():
            entry = merged[category][key]
            merged[category][key] = replace(entry, words=(*entry.words, *words), learned=(*entry.learned, *words))
        if procedures:  # a procedure is a verb of its own: an event entry that the language core expands
            from nlrp_repl.lexicon.procedures import procedure_entries

            added, problems = procedure_entries(procedures, merged)
            numbered.extend(added)
            rejected.extend(problems)
            numbered.sort(key=lambda item: item[0])  # the file's order, so snapshots compare with what is on disk
        learned = [lw for _, lw in numbered]
        frozen = _index(merged, triggers, vague)
        longest = max((len(k) for k in frozen), default=1)
        return cls(
            entries=MappingProxyType({c: MappingProxyType(merged[c]) for c in CATEGORIES}),
            triggers=triggers,
            vague=vague,
            learned=tuple(learned),
            index=MappingProxyType(frozen),
            max_phrase=longest,
            rejected=tuple(rejected),
        )

    def with_learned(self, learned: Iterable[LearnedWord]) -> Lexicon:
        """A new snapshot of the same base with a different set of learned words."""
        base = {  # a procedure's entry comes from the learned words alone
            c: {k: _without_learned(e) for k, e in es.items() if e.get("steps") is None}
            for c, es in self.entries.items()
        }
        return Lexicon.build(base, self.triggers, self.vague, learned)

    def with_word(self, lw: LearnedWord) -> Lexicon:
        """A snapshot with one more learned word (what teaching does), without re-indexing the rest.

        The same as `with_learned((*self.learned, lw))`, in time independent of how many words are taught.
        """
        problem = self.rules.problem(lw.word)
        entry = self.entries.get(lw.category, {}).get(lw.key)
        if problem is not None or entry is None or lw.category == PROCEDURES:
            return self.with_learned((*self.learned, lw))  # the general path names why it is ignored
        entries = dict(self.entries)
        category = dict(entries[lw.category])
        category[lw.key] = replace(entry, words=(*entry.words, lw.word), learned=(*entry.learned, lw.word))
        entries[lw.category] = MappingProxyType(category)
        index = dict(self.index)
        k = phrase_key(lw.word)
        if k and (lw.category, lw.key) not in index.get(k, ()):
            index[k] = (*index.get(k, ()), (lw.category, lw.key))
        out = replace(
            self,
            entries=MappingProxyType(entries),
            learned=(*self.learned, lw),
            index=MappingProxyType(index),
            max_phrase=max(self.max_phrase, len(k)),
        )
        if "_learned_keys" in self.__dict__:  # carried over, not recomputed from every taught word
            out.__dict__["_learned_keys"] = self._learned_keys | {k}
        return out

    @property
    def rules(self) -> WordRules:
        """The rules every taught word obeys, and what stops the arm (`lexicon.rules`: one per base)."""
        from nlrp_repl.lexicon.rules import rules_of

        return rules_of(self.triggers, self.entries["events"])

    def category(self, name: str) -> Mapping[str, Entry]:
        """The entries of one category (events, objects, directions, relations, units)."""
        return self.entries[name]

    def entry(self, category: str, key: str) -> Entry:
        """One entry by category and canonical key (KeyError if absent)."""
        return self.entries[category][key]

    def si(self, value: float, unit: str) -> Quantity:
        """An amount in SI — lengths in metres, angles in degrees — from a unit's key or word ("cm", "degrees")."""
        units = self.entries["units"]
        entry = units.get(unit) or units[next(k for c, k in self.lookup(unit) if c == "units")]
        return Quantity(float(value) * float(entry.get("scale")), "m" if entry.get("quantity") == "length" else "deg")

    def lookup(self, phrase: str) -> tuple[tuple[str, str], ...]:
        """Every (category, key) a word or phrase means, e.g. 'grab' -> (('events', 'Grab'),)."""
        return tuple(m for m in self.index.get(phrase_key(phrase), ()) if m[0] in CATEGORIES)

    @cached_property
    def procedures(self) -> Mapping[str, LearnedWord]:
        """The taught procedures by word (each `steps` the commands it stands for)."""
        return MappingProxyType({lw.word: lw for lw in self.learned if lw.category == PROCEDURES})

    def words(self, category: str) -> list[str]:
        """Every word of a category, base and learned."""
        return [w for e in self.entries[category].values() for w in e.words]

    def all_words(self) -> list[str]:
        """Every word of every category (for completion, spelling suggestions and grammars)."""
        return [w for c in CATEGORIES for w in self.words(c)]

    def is_learned(self, word: str) -> bool:
        """Whether `word` came from the learned overlay."""
        return phrase_key(word) in self._learned_keys

    @cached_property
    def _learned_keys(self) -> frozenset[tuple[str, ...]]:
        return frozenset(phrase_key(lw.word) for lw in self.learned)


def _without_learned(entry: Entry) -> Entry:
    """The entry with its base words only."""
    if not entry.learned:
        return entry
    taught = set(entry.learned)
    return replace(entry, words=tuple(w for w in entry.words if w not in taught), learned=())


def vague_phrases(vague: Mapping[str, Any]) -> tuple[str, ...]:
    """The vague-amount phrases ("a bit", "slightly")."""
    return tuple(vague.get("words", ()))
