"""WordNet 3.0, shipped zipped with the package, read through NLTK only when first needed.

NLTK's reader maps WordNet onto itself at start-up (it needs `index.sense` and costs
seconds) and reads zip members a line at a time; both are skipped here, which brings the
load to about a second.
"""

from __future__ import annotations

import io
import warnings
from functools import lru_cache
from typing import Any

from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.paths import NLTK_DATA_DIR

POS_OF_CATEGORY = {"events": "v", "objects": "n", "directions": "r", "relations": "r", "units": "n"}


@lru_cache(maxsize=1)
def wordnet() -> Any:
    """The WordNet reader (loaded on first call, about 1 s)."""
    import nltk
    from nltk.corpus.reader.wordnet import WordNetCorpusReader

    class _Reader(WordNetCorpusReader):
        def map_wn(self, version: str = "wordnet") -> None:
            return None  # this is WordNet 3.0 already: no mapping (and no index.sense) needed

        def open(self, fileid: str) -> io.StringIO:
            with self._root.join(fileid).open() as fp:  # whole members: zip reads are slow per line
                return io.StringIO(fp.read().decode("ascii"))

    if str(NLTK_DATA_DIR) not in nltk.data.path:
        nltk.data.path.insert(0, str(NLTK_DATA_DIR))
    root = nltk.data.find("corpora/wordnet.zip/wordnet/")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "multilingual functions are not available": not needed
        return _Reader(root, None)


def _names(synset: Any) -> list[str]:
    return [name.replace("_", " ").lower() for name in synset.lemma_names()]


def first_sense_synonyms(word: str, pos: str | None = None) -> list[str]:
    """The other words of the first WordNet sense of `word` (verb/noun/adverb per `pos`)."""
    synsets = wordnet().synsets(word.replace(" ", "_"), pos=pos)
    if not synsets:
        return []
    return [w for w in _names(synsets[0]) if w != word.lower()]


def same_sense(word: str, lexicon: Lexicon, category: str = "events", senses: int = 1) -> tuple[str, str] | None:
    """A lexicon word that shares the first WordNet sense(s) of `word`: (that word, its key), if any.

    Only the commonest sense: "clean" shares a rarer sense with "pick" (as in picking a bird), and
    cleaning the room is no grab.
    """
    pos = "v" if category == "events" else "n"
    for synset in wordnet().synsets(word.replace(" ", "_"), pos=pos)[:senses]:
        for name in _names(synset):
            if name == word.lower():
                continue
            hit = [k for c, k in lexicon.lookup(name) if c == category]
            if hit:
                return name, hit[0]
    return None


def related_category(word: str, lexicon: Lexicon, pos: str = "v", senses: int = 3) -> tuple[str, str] | None:
    """The lexicon entry WordNet relates an unknown word to (same sense, or its direct hypernym), if any."""
    synsets = wordnet().synsets(word.replace(" ", "_"), pos=pos)[:senses]
    category = "events" if pos == "v" else "objects"
    for related in (lambda s: [s], lambda s: s.verb_groups() + s.similar_tos(), lambda s: s.hypernyms()):
        for synset in synsets:
            for other in related(synset):
                for name in _names(other):
                    if name == word.lower():
                        continue
                    hit = [m for m in lexicon.lookup(name) if m[0] == category]
                    if hit:
                        return hit[0]
    return None


def suggest(word: str, lexicon: Lexicon) -> tuple[str | None, list[str]]:
    """WordNet synonyms of a word or category key not yet in the lexicon: (what it was read as, words)."""
    known = lexicon.lookup(word)
    category_key = next(((c, k) for c, es in lexicon.entries.items() for k in es if k.lower() == word.lower()), None)
    if category_key is not None:
        category, key = category_key
        entry = lexicon.entry(category, key)
        seeds = [entry.words[0]] if entry.words else [key]
    elif known:
        category, key = known[0]
        seeds = [word]
    else:
        category, key, seeds = "", None, [word]
    pos = POS_OF_CATEGORY.get(category)
    out: list[str] = []
    for seed in seeds:
        for name in first_sense_synonyms(seed, pos):
            if not lexicon.lookup(name) and name not in out:
                out.append(name)
    return key, out


ELSEWHERE = {
    "room.n.01": "a room",
    "building.n.01": "a building",
    "establishment.n.04": "a building",
    "geographical_area.n.01": "a place",
    "way.n.06": "a way through a building or town",
    "porch.n.01": "a part of a house",
    "patio.n.01": "a part of a house",
    "floor.n.02": "a storey of a building",
}
"""WordNet senses of places an arm fixed to its table cannot go to or reach into (the kitchen, the garage)."""


@lru_cache(maxsize=256)
def elsewhere(word: str, every: bool = False) -> str | None:
    """What kind of place `word` is when its commonest sense as a thing is one of ELSEWHERE's ("a room"), else None.

    The commonest sense that is a thing: "the pharmacy" one goes to is the shop, not the science.  With
    `every`, each of its senses as a thing must be one ("the break room" is a room; "the energy bar" no bar room).
    """
    synsets = wordnet().synsets(word.replace(" ", "_"), pos="n")
    if not synsets or any(s.lexname() == "noun.shape" for s in synsets):
        return None  # "the pentagon" on a table is a shape, not the building
    if "collection.n.01" in {h.name() for p in synsets[0].hypernym_paths() for h in p}:
        return None  # "the top of the stack", "the pile": things put together, on the table as much as they are
    things = [s for s in synsets if "physical_entity.n.01" in {h.name() for p in s.hypernym_paths() for h in p}]
    kinds = [_elsewhere_kind(s) for s in (things or synsets)]
    if every:
        return kinds[0] if all(kinds) else None
    return kinds[0]


def _elsewhere_kind(synset: Any) -> str | None:
    above = {h.name() for path in synset.hypernym_paths() for h in path}
    return next((kind for name, kind in ELSEWHERE.items() if name in above), None)


_MEASURES = frozenset({"mass_unit.n.01", "volume_unit.n.01"})


@lru_cache(maxsize=512)
def _above(word: str) -> tuple[frozenset[str], ...]:
    """The names of everything above each noun sense of `word`, commonest sense first (its own name too)."""
    wn = wordnet()
    synsets = wn.synsets(wn.morphy(word, "n") or word, pos="n")
    return tuple(frozenset(h.name() for path in s.hypernym_paths() for h in path) for s in synsets)


def measure(word: str) -> bool:
    """Whether a noun is a unit of weight or volume ("5 kg", "two pounds", "a litre"): an amount, not a thing."""
    senses = _above(word)
    return bool(senses) and bool(senses[0] & _MEASURES)


def person(word: str) -> bool:
    """Whether a noun's commonest sense is a person ("my kid", "the nurse"), someone other than the robot."""
    senses = _above(word)
    return bool(senses) and "person.n.01" in senses[0]


def unit_of_measure(word: str) -> bool:
    """Whether a noun is a unit of some measure and no made thing ("1000 newtons", "5 volts"; not "3 cups")."""
    senses = _above(word)
    return any("unit_of_measurement.n.01" in a for a in senses) and not any("artifact.n.01" in a for a in senses)
