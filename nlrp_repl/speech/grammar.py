"""The recogniser's command grammar, generated from one lexicon snapshot (regenerated after teaching).

The grammar is the language core's templates — events with their objects, places, paths (numbers
as people say them, and units), compounds joined by split words, teaching ("yank means grab") and
forgetting — expanded into sentences and compiled into a closed-vocabulary trigram model (ARPA).

Why not JSGF: compiled to a finite-state grammar by pocketsphinx, the full lexicon's JSGF (hundreds
of phrases in chains of optional parts) makes its null-transition closure blow up, and decoding one
utterance did not finish in minutes.  A trigram over the same sentences keeps the vocabulary and
word order just as closed, and decodes in a fraction of real time.
"""

from __future__ import annotations

import math
import random
import re
import tomllib
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass

from nlrp_repl.lexicon.model import Entry, Lexicon
from nlrp_repl.lexicon.procedures import takes_object
from nlrp_repl.numberwords import TENS, UNITS
from nlrp_repl.paths import BASE_LEXICON_DIR

_SPOKEN = re.compile(r"^[a-z][a-z' ]*$")
SENTENCES = 30000
DISCOUNT = 0.5


@dataclass(frozen=True)
class Grammar:
    """The generated sentences' trigram model (ARPA text) and its vocabulary."""

    arpa: str
    words: frozenset[str]
    sentences: int


def speakable(phrases: Iterable[str]) -> list[str]:
    """The phrases that can be said as plain words (no symbols), lower case, de-duplicated."""
    out: list[str] = []
    for p in phrases:
        p = " ".join(p.lower().replace("-", " ").split())
        if _SPOKEN.match(p) and p not in out:
            out.append(p)
    return out


def speech_settings() -> dict[str, list[str]]:
    """lexicon/speech.toml: teachable words and spoken fillers."""
    with (BASE_LEXICON_DIR / "speech.toml").open("rb") as fp:
        data = tomllib.load(fp)
    return {"teachable": list(data.get("teachable", [])), "fillers": list(data.get("fillers", []))}


def spoken_number(rng: random.Random, low: int = 1, high: int = 99) -> str:
    """A number as people say it: "thirty", "twenty five", "minus fifteen", "one point five", "half a"."""
    n = rng.randint(low, high)
    units = {v: k for k, v in UNITS.items() if k != "oh"}
    tens = {v: k for k, v in TENS.items() if k != "fourty"}

    def say(k: int) -> str:
        if k < 20:
            return units[k]
        if k % 10 == 0:
            return tens[k]
        return f"{tens[k // 10 * 10]} {units[k % 10]}"

    words = say(n) if n < 100 else f"one hundred and {say(n - 100)}" if n > 100 else "one hundred"
    kind = rng.random()
    if kind < 0.08:
        return f"{units[rng.randint(1, 9)]} point {units[rng.randint(0, 9)]}"
    if kind < 0.12:
        return rng.choice(["half a", "a quarter of a", "a", "one and a half", "two and a half"])
    return words


Words = list[list[str]]
"""A category's entries, each its speakable words with the common one first."""


class _Templates:
    """Sentence templates over the lexicon's categories."""

    def __init__(self, lexicon: Lexicon, related: Iterable[str], rng: random.Random) -> None:
        settings = speech_settings()
        self.rng = rng
        objects = lexicon.category("objects")
        events = lexicon.category("events")

        def entries(values: Iterable[Entry]) -> Words:
            return [ws for ws in (speakable(e.words) for e in values) if ws]

        def of_kind(*kinds: str) -> Words:
            return entries(e for e in objects.values() if e.get("kind") in kinds)

        units = lexicon.category("units")
        self.by_event = {key: speakable(e.words) for key, e in events.items()}
        self.things = of_kind("scene", "container")
        self.places = of_kind("scene", "container", "surface")
        self.parts = of_kind("robot")
        self.joints = [[w for w in ws if w not in ("joint", "axis", "motor", "servo")] for ws in of_kind("joint")]
        self.joints = [ws for ws in self.joints if ws]
        self.directions = entries(lexicon.category("directions").values())
        self.attributes = entries(lexicon.category("attributes").values())
        self.relations = entries(lexicon.category("relations").values())
        self.lengths = entries(e for e in units.values() if e.get("quantity") == "length")
        self.angles = entries(e for e in units.values() if e.get("quantity") == "angle")
        self.vague = [speakable(lexicon.vague.get("words", []))]
        self.split = [speakable([*lexicon.triggers.split, *lexicon.triggers.reverse])]
        self.learn = [speakable(lexicon.triggers.learn)]
        self.fillers = [speakable(settings["fillers"])]
        self.anaphora = [speakable(lexicon.triggers.anaphora)]
        self.known = speakable(lexicon.all_words())
        self.new = speakable([*settings["teachable"], *(lw.word for lw in lexicon.learned), *related])

    def pick(self, words: Words) -> str:
        """An entry at random, then one of its words, the first (common) ones far more often."""
        options = self.rng.choice(words) if words else []
        if not options:
            return ""
        weights = [1.0 / (i + 1) for i in range(len(options))]
        return self.rng.choices(options, weights)[0]

    def event(self, *keys: str) -> str:
        return self.pick([self.by_event[k] for k in keys if self.by_event.get(k)])

    def det(self) -> str:
        return self.rng.choices(["the", "a", "that", "this", "my", "your"], [12, 2, 1, 1, 1, 1])[0]

    def thing(self) -> str:
        r = self.rng.random()
        if r < 0.15:
            return self.pick(self.anaphora)
        if r < 0.3:  # "the red cup", "the other one"
            return f"the {self.pick(self.attributes)} {self.pick(self.things) if self.rng.random() < 0.7 else 'one'}"
        if r < 0.35:  # "the cup on the left"
            return f"the {self.pick(self.things)} on the {self.rng.choice(['left', 'right'])}"
        return f"{self.det()} {self.pick(self.things)}"

    def length(self) -> str:
        if self.rng.random() < 0.15:
            return self.pick(self.vague)
        return f"{spoken_number(self.rng)} {self.pick(self.lengths)}"

    def angle(self) -> str:
        sign = "minus " if self.rng.random() < 0.2 else ""
        return f"{sign}{spoken_number(self.rng, 1, 180)} {self.pick(self.angles)}"

    def clause(self) -> str:
        r = self.rng.random()
        by = "by " if self.rng.random() < 0.4 else ""
        if r < 0.16:
            return f"{self.event('Grab')} {self.thing()}"
        if r < 0.32:
            where = f"{self.pick(self.relations)} {self.det()} {self.pick(self.places)}"
            return f"{self.event('Place', 'Move')} {self.thing()} {where}"
        if r < 0.48:
            part = f"the {self.pick(self.parts)} " if self.rng.random() < 0.3 else ""
            if self.rng.random() < 0.5:
                return f"{self.event('Move')} {part}{self.pick(self.directions)} {by}{self.length()}"
            return f"{self.event('Move')} {part}{by}{self.length()} {self.pick(self.directions)}"
        if r < 0.62:
            joint = (
                f"joint {spoken_number(self.rng, 1, 7)}" if self.rng.random() < 0.6 else f"the {self.pick(self.joints)}"
            )
            return f"{self.event('Move', 'Rotate')} {joint} {by}{self.angle()}"
        if r < 0.68:
            return f"{self.event('Rotate')} the {self.pick(self.parts)} {self.pick(self.directions)} {by}{self.angle()}"
        if r < 0.74:
            return f"{self.pick(self.directions)} {self.length()}"
        if r < 0.8:
            return f"{self.event('Move', 'Place')} {self.thing()} {self.pick(self.directions)}"
        if r < 0.88:
            return f"{self.event('Open', 'Close')} the {self.pick(self.parts)}"
        return self.event("Stop", "Start", "Recover", "Home", "Open", "Close")

    def sentence(self) -> str:
        r = self.rng.random()
        if r < 0.06:
            return f"{self.rng.choice(self.new)} {self.pick(self.learn)} {self.rng.choice(self.known)}"
        if r < 0.08:
            return f"forget {self.rng.choice(self.new)}"
        parts = [self.clause()]
        while self.rng.random() < 0.3 and len(parts) < 4:
            parts.append(f"{self.pick(self.split)} {self.clause()}")
        text = " ".join(parts)
        if self.rng.random() < 0.2:
            text = f"{self.pick(self.fillers)} {text}"
        return " ".join(text.split())


def sentences(lexicon: Lexicon, related: Iterable[str] = (), n: int = SENTENCES, seed: int = 0) -> list[str]:
    """Commands generated from the lexicon's templates (reproducible from the seed)."""
    templates = _Templates(lexicon, related, random.Random(seed))
    out = [templates.sentence() for _ in range(n)]
    # every word of every category, and every teachable word, at least once, so each one is speakable
    out.extend(templates.known)
    out.extend(f"{w} means grab" for w in templates.new)
    for word, lw in lexicon.procedures.items():  # a taught procedure is said like a verb: alone, repeated, on a thing
        used = [f"{word} {templates.thing()}" for _ in range(5)] if takes_object(lw.steps) else [word, f"{word} twice"]
        out.extend([*used, f"{used[0]} slowly", f"{templates.clause()} then {used[-1]}", f"forget {word}"])
    return out


def trigram_arpa(corpus: Iterable[str]) -> tuple[str, frozenset[str]]:
    """A backoff trigram model (absolute discounting) in ARPA format, and its vocabulary."""
    counts: list[Counter[tuple[str, ...]]] = [Counter(), Counter(), Counter()]
    for s in corpus:
        words = ["<s>", *s.split(), "</s>"]
        for n in (1, 2, 3):
            for i in range(len(words) - n + 1):
                gram = tuple(words[i : i + n])
                if n == 1 and gram == ("<s>",):
                    continue
                counts[n - 1][gram] += 1
    vocab = sorted({g[0] for g in counts[0]} | {"<s>"})
    total = sum(counts[0].values())
    probs: list[dict[tuple[str, ...], float]] = [{}, {}, {}]
    predicted = [w for w in vocab if w != "<s>"]  # <s> is only ever a history
    for w in predicted:
        probs[0][(w,)] = (counts[0].get((w,), 0) + 0.5) / (total + 0.5 * len(predicted))
    probs[0][("<s>",)] = 1.0
    for n in (2, 3):
        history_total: Counter[tuple[str, ...]] = Counter()
        followers: Counter[tuple[str, ...]] = Counter()
        for gram, c in counts[n - 1].items():
            history_total[gram[:-1]] += c
            followers[gram[:-1]] += 1
        for gram, c in counts[n - 1].items():
            h = gram[:-1]
            lam = DISCOUNT * followers[h] / history_total[h]
            lower = probs[n - 2].get(gram[1:], 0.0)
            probs[n - 1][gram] = (c - DISCOUNT) / history_total[h] + lam * lower
    backoff: list[dict[tuple[str, ...], float]] = [{}, {}]
    for n in (1, 2):
        seen: dict[tuple[str, ...], list[tuple[str, ...]]] = defaultdict(list)
        for gram in probs[n]:
            seen[gram[:-1]].append(gram)
        for h, grams in seen.items():
            p_high = sum(probs[n][g] for g in grams)
            p_low = sum(probs[n - 1].get(g[1:], 0.0) for g in grams)
            backoff[n - 1][h] = max(1e-9, 1 - p_high) / max(1e-9, 1 - p_low)
    lines = ["\\data\\", *(f"ngram {n}={len(probs[n - 1])}" for n in (1, 2, 3)), ""]
    for n in (1, 2, 3):
        lines.append(f"\\{n}-grams:")
        for gram, p in sorted(probs[n - 1].items()):
            logp = -99.0 if gram == ("<s>",) else math.log10(p)
            bo = backoff[n - 1].get(gram) if n < 3 else None
            lines.append(f"{logp:.5f}\t{' '.join(gram)}" + (f"\t{math.log10(bo):.5f}" if bo else ""))
        lines.append("")
    lines.append("\\end\\")
    return "\n".join(lines) + "\n", frozenset(w for w in vocab if w not in ("<s>", "</s>"))


def build(lexicon: Lexicon, related: Iterable[str] = ()) -> Grammar:
    """The command model for a lexicon snapshot; `related` adds teachable words (e.g. WordNet synonyms)."""
    corpus = sentences(lexicon, related)
    arpa, words = trigram_arpa(corpus)
    return Grammar(arpa, words, len(corpus))
