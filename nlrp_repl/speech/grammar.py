"""The recogniser's command model, generated from one lexicon snapshot (regenerated after teaching).

Sentence skeletons (lexicon/speech.toml `[rules]` and `[sentences]`) over classes of the lexicon's
words — an event's words, objects, directions, relations, units, numbers as people say them, taught
words and procedures — say what a command sounds like.  A line is  [filler] [manner] clause [manner]
with clauses joined by split words, or one sentence of `[sentences]` (teaching, questions); a
prohibition word may lead a clause ("don't open the gripper").  Lines drawn from the skeletons (each
alternative, class member and optional part by its probability) train a closed-vocabulary trigram
model (ARPA) that pocketsphinx searches.

Why not a finite-state grammar: built straight from these skeletons (no JSGF, null arcs removed), the
whole lexicon's grammar held 78 000 arcs, and pocketsphinx's FSG search, which builds a lexicon tree
per state with cross-word contexts, took 30-60 s to decode 2 s of speech (and JSGF blew up in its
null-transition closure before that).  The n-gram search shares one lexicon tree among all words and
decodes in a fraction of real time; the trigram keeps the vocabulary closed and the skeletons' word
order, and a class grows the model by its words, not by the places it is used in.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import random
import re
import tomllib
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from nlrp_repl.errors import SpeechError
from nlrp_repl.lexicon.model import Entry, Lexicon
from nlrp_repl.lexicon.procedures import takes_object
from nlrp_repl.numberwords import TENS, UNITS
from nlrp_repl.paths import BASE_LEXICON_DIR

_SPOKEN = re.compile(r"^[a-z][a-z' ]*$")
_TOKEN = re.compile(r"\d+\*|\[|\]|\(|\)|\||<\w+>|\{\w+\}|[a-z']+|\S")
SKIP = 0.5
"""The probability of leaving out an optional part."""
COMPOUND = 0.25
"""The probability that another clause follows one."""
SENTENCE_SHARE = 0.15
"""The share of the sentences of `[sentences]` (teaching, questions) beside commands."""
PRESENT = 8.0
"""How much more often a person names an object the scene holds than one it does not."""
FILLER, MANNER, PROHIBITION = 0.15, 0.08, 0.04
"""The probabilities of a filler before a clause, of a manner word before or after one, of a prohibition."""

SENTENCES = 24000
"""Lines drawn to train the trigram."""
DISCOUNT = 0.5
TRIGRAM_CUTOFF = 2
"""A trigram drawn fewer times than this is left to its bigram: four fifths of the 24 000 lines' trigrams are
drawn once; without them regenerating took 1.8 s, not 2.5 (pocketsphinx reads a smaller file), and the first
40 benchmark commands lost no more words (slt 7.5 -> 7.1 %, espeak 23.6 -> 20.3 %, en-gb 47.2 -> 42.9 %, kal16
9.9 % both, awb 6.1 -> 7.1 %)."""


@dataclass(frozen=True)
class Grammar:
    """The command model: the trigram model's ARPA text, its vocabulary, and how many lines trained it."""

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


def speech_settings() -> dict[str, Any]:
    """lexicon/speech.toml: teachable words, spoken fillers and the command model's rules and sentences."""
    with (BASE_LEXICON_DIR / "speech.toml").open("rb") as fp:
        return tomllib.load(fp)


def number_words(table: dict[str, int], *left_out: str) -> list[str]:
    """A number-word table's words in the order of their values ("zero" ... "nineteen"; "twenty" ... "ninety")."""
    return [w for w, _ in sorted(table.items(), key=lambda kv: kv[1]) if w not in left_out]


Members = list[tuple[str, float]]
"""A class: its phrases and their probabilities (summing to 1)."""


def _members(entries: Iterable[list[str]], first: Iterable[str] = (), weights: Iterable[float] = ()) -> Members:
    """A class's words and their probabilities, from its entries' words.

    Entries are equally likely (or as `weights` says); within one, its common (first) words far more
    likely than the rest.  Phrases in `first` (taught words) weigh as an entry's first word.
    """
    taught = set(first)
    out: dict[str, float] = {}
    groups = list(entries)
    given = list(weights)
    for ws, weight in zip(groups, given + [1.0] * (len(groups) - len(given)), strict=True):
        share = [1.0 if w in taught else 1.0 / (i + 1) for i, w in enumerate(ws)]
        for w, s in zip(ws, share, strict=True):
            out[w] = out.get(w, 0.0) + weight * s / sum(share)
    total = sum(out.values()) or 1.0
    return [(w, p / total) for w, p in out.items()]


def classes(
    lexicon: Lexicon, related: Iterable[str] = (), present: Iterable[str] = (), settings: dict[str, Any] | None = None
) -> dict[str, Members]:
    """Every `{class}` the patterns may name, from one lexicon snapshot (and speech.toml's `settings`).

    The objects `present` (lexicon keys of what the scene holds) are PRESENT times as likely as others.
    """
    settings = settings if settings is not None else speech_settings()
    taught = {w for lw in lexicon.learned for w in speakable([lw.word])}

    def entries(values: Iterable[Entry]) -> list[list[str]]:
        return [speakable(e.words) for e in values]

    def of_kind(*kinds: str) -> list[Entry]:
        return [e for e in lexicon.category("objects").values() if e.get("kind") in kinds]

    here = set(present)
    things = of_kind("scene", "container", "surface")
    units = lexicon.category("units").values()
    t = lexicon.triggers
    generic = {"joint", "axis", "motor", "servo"}
    procedures = lexicon.procedures
    out = {
        "object": _members(entries(things), taught, [PRESENT if e.key in here else 1.0 for e in things]),
        "part": _members(entries(of_kind("robot")), taught),
        "joint": _members([[w for w in ws if w not in generic] for ws in entries(of_kind("joint"))]),
        "direction": _members(entries(lexicon.category("directions").values()), taught),
        "relation": _members(entries(lexicon.category("relations").values()), taught),
        "region": _members(entries(lexicon.category("regions").values()), taught),
        "attribute": _members(entries(lexicon.category("attributes").values()), taught),
        "length_unit": _members(entries(u for u in units if u.get("quantity") == "length")),
        "angle_unit": _members(entries(u for u in units if u.get("quantity") == "angle")),
        "vague": _members([speakable(lexicon.vague.get("words", []))]),
        "stop": _members([[w] for w in speakable([*t.stop, *lexicon.category("events")["Stop"].words])]),
        "anaphora": _members([[w] for w in speakable(t.anaphora)]),
        "all": _members([speakable(t.all)]),
        "split": _members([[w] for w in speakable([*t.split, *t.reverse])]),
        "learn": _members([speakable(t.learn)]),
        "filler": _members([[w] for w in speakable([*settings.get("fillers", []), *t.filler])]),
        "manner": _members([speakable(t.slow), speakable(t.fast)]),
        "negation": _members([speakable(["don't", "do not", "never", "please don't", "please do not"])]),
        "unit": _members([[w] for w in number_words(UNITS, "oh")]),
        "tens": _members([[w] for w in number_words(TENS, "fourty")]),
        "digit": _members([[w] for w in number_words(UNITS, "oh")[:10]]),
        "new": _members([[w] for w in speakable([*settings.get("teachable", []), *taught, *related])]),
        "known": _members([[w] for w in speakable(lexicon.all_words())]),
        "procedure": _members([[w] for w in speakable(procedures)]),
        "procedure_object": _members(
            [[w] for w in speakable(w for w, lw in procedures.items() if takes_object(lw.steps))]
        ),
    }
    for key, entry in lexicon.category("events").items():
        out[key] = _members([speakable(entry.words)], taught)
    return out


Pattern = list[Any]
"""A parsed pattern: words, ("class", name), ("rule", name), ("opt", Pattern) and ("alt", [Pattern])."""


def parse_pattern(text: str) -> tuple[float, Pattern]:
    """A pattern's weight and its parsed form; SpeechError naming the pattern when it is malformed."""
    tokens = _TOKEN.findall(text)
    weight = 1.0
    if tokens and tokens[0].endswith("*"):
        weight = float(tokens.pop(0)[:-1])
    pos = 0

    def sequence(closers: str) -> list[Pattern]:
        nonlocal pos
        branches: list[Pattern] = [[]]
        while pos < len(tokens) and tokens[pos] not in closers:
            tok = tokens[pos]
            pos += 1
            if tok == "|":
                branches.append([])
            elif tok in "[(":
                inner = sequence("])")
                if pos >= len(tokens) or tokens[pos] != ("]" if tok == "[" else ")"):
                    raise SpeechError(f"speech pattern {text!r}: '{tok}' is never closed")
                pos += 1
                alt = inner[0] if len(inner) == 1 else [("alt", inner)]
                branches[-1].append(("opt", alt) if tok == "[" else ("alt", inner))
            elif tok[0] == "<":
                branches[-1].append(("rule", tok[1:-1]))
            elif tok[0] == "{":
                branches[-1].append(("class", tok[1:-1]))
            elif re.fullmatch(r"[a-z']+", tok):
                branches[-1].append(tok)
            else:
                valid = "words, {class}, <rule>, [ ], ( | )"
                raise SpeechError(f"speech pattern {text!r}: unexpected {tok!r} (valid: {valid})")
        return branches

    top = sequence("")
    if pos != len(tokens):
        raise SpeechError(f"speech pattern {text!r}: unmatched '{tokens[pos]}'")
    return weight, top[0] if len(top) == 1 else [("alt", top)]


class _Sampler:
    """Draws line skeletons from the rules: words, and "{class}" slots where a class's word goes.

    Each alternative and optional part is drawn by its probability.  The skeletons depend on speech.toml
    only, not on the lexicon: teaching a word refills the same skeletons (see `_fill`).
    """

    def __init__(self, rules: dict[str, list[tuple[float, Pattern]]], names: frozenset[str], rng: random.Random):
        self.rules = rules
        self.rng = rng
        for name, weighted in rules.items():
            for _, pattern in weighted:
                _check(pattern, name, rules, names)

    def sequence(self, pattern: Pattern, out: list[str], depth: int = 0) -> None:
        """Appends one draw of a pattern to `out`."""
        if depth > 12:
            raise SpeechError("speech rules refer to each other without end")
        for item in pattern:
            if isinstance(item, str):
                out.append(item)
                continue
            kind, what = item
            if kind == "class":
                out.append("{" + what + "}")
            elif kind == "rule":
                self.choice(self.rules[what], out, depth + 1)
            elif kind == "opt":
                if self.rng.random() >= SKIP:
                    self.sequence(what, out, depth + 1)
            else:
                self.sequence(self.rng.choice(what), out, depth + 1)

    def choice(self, weighted: list[tuple[float, Pattern]], out: list[str], depth: int = 0) -> None:
        pattern = self.rng.choices([p for _, p in weighted], [w for w, _ in weighted])[0]
        self.sequence(pattern, out, depth)

    def line(self) -> tuple[str, ...]:
        """One spoken line: a sentence, or clauses (each with its filler and manner words) joined by split words."""
        out: list[str] = []
        r = self.rng.random()
        if r < SENTENCE_SHARE:
            self.choice(self.rules["sentence"], out)
            return tuple(out)
        if r < SENTENCE_SHARE + PROHIBITION:
            out.append("{negation}")
        while True:
            for cls, p in (("filler", FILLER), ("manner", MANNER)):
                if self.rng.random() < p:
                    out.append("{" + cls + "}")
            self.choice(self.rules["clause"], out)
            if self.rng.random() < MANNER:
                out.append("{manner}")
            if self.rng.random() >= COMPOUND or len(out) > 30:
                return tuple(out)
            out.append("{split}")


def _check(pattern: Pattern, where: str, rules: dict[str, Any], names: frozenset[str]) -> None:
    """SpeechError naming the rule when a pattern names a class or rule that does not exist."""
    for item in pattern:
        if isinstance(item, str):
            continue
        kind, what = item
        if kind == "class" and what not in names:
            raise SpeechError(f"speech rule <{where}>: no class {{{what}}}; valid: {', '.join(sorted(names))}")
        if kind == "rule" and what not in rules:
            raise SpeechError(f"speech rule <{where}>: no rule <{what}>; valid: {', '.join(sorted(rules))}")
        for branch in [what] if kind == "opt" else what if kind == "alt" else []:
            _check(branch, where, rules, names)


def sentences(
    lexicon: Lexicon, related: Iterable[str] = (), n: int = SENTENCES, seed: int = 0, present: Iterable[str] = ()
) -> list[str]:
    """Lines drawn from the skeletons (reproducible from the seed).

    SpeechError when a pattern of lexicon/speech.toml is malformed or names a rule or class that does not exist.
    """
    settings = speech_settings()
    return _draw(settings, classes(lexicon, related, present, settings), n, seed)


def _draw(settings: dict[str, Any], members: dict[str, Members], n: int, seed: int) -> list[str]:
    """Lines (n of them): skeletons, drawn once per speech.toml (see `_skeletons`), filled with the classes' words."""
    rules = json.dumps([settings["rules"], settings["sentences"]["patterns"]])
    return _fill(_skeletons(rules, frozenset(members), n + n // 2, seed), members, n, seed)


@functools.lru_cache(maxsize=4)
def _skeletons(rules_json: str, names: frozenset[str], n: int, seed: int) -> tuple[tuple[str, ...], ...]:
    """Skeletons (n) of the rules (JSON of speech.toml's rules and sentence patterns), reproducible from the seed."""
    given, patterns = json.loads(rules_json)
    rules = {name: [parse_pattern(p) for p in ps] for name, ps in given.items()}
    rules["sentence"] = [parse_pattern(p) for p in patterns]
    sampler = _Sampler(rules, names, random.Random(seed))
    return tuple(sampler.line() for _ in range(n))


def _fill(skeletons: Iterable[tuple[str, ...]], members: dict[str, Members], n: int, seed: int) -> list[str]:
    """The first n skeletons whose classes all have words, each slot filled with a word drawn by its probability.

    A skeleton that needs an empty class (no procedure taught yet) is left out, as if never drawn.
    """
    usable = [s for s in skeletons if all(members[t[1:-1]] for t in s if t[0] == "{")][:n]
    slots = Counter(t[1:-1] for s in usable for t in s if t[0] == "{")
    rng = np.random.default_rng(seed)
    draws = {}
    for name, count in slots.items():
        words = [w for w, _ in members[name]]
        p = np.array([q for _, q in members[name]])
        draws[name] = iter([words[i] for i in rng.choice(len(words), size=count, p=p / p.sum())])
    return [" ".join(next(draws[t[1:-1]]) if t[0] == "{" else t for t in s) for s in usable]


def trigram_arpa(corpus: Iterable[str], vocabulary: Iterable[str] = (), cutoff: int = 1) -> tuple[str, frozenset[str]]:
    """A backoff trigram model (absolute discounting) in ARPA format, and its vocabulary.

    The words of `vocabulary` the corpus lacks are in the model as unigrams only (speakable, but never
    expected after anything in particular, nor at the start of a line); trigrams seen fewer than `cutoff`
    times are left out (their counts go to the backoff).

    Why not pocketsphinx's own `pocketsphinx.lm.ArpaBoLM`: it has one fixed discount mass, keeps every
    n-gram (no cutoff) and gives a word from its word file a count of at least 1 — the cutoff and the
    vocabulary-only unigrams are what the README's speech figures were measured with (the cutoff cut the
    espeak voices' errors); switching would need those figures measured again.
    """
    unigrams: Counter[str] = Counter({w: 0 for phrase in vocabulary for w in phrase.split()})
    bigrams: Counter[tuple[str, ...]] = Counter()
    trigrams: Counter[tuple[str, ...]] = Counter()
    for s in corpus:
        words = ["<s>", *s.split(), "</s>"]
        unigrams.update(words[1:])
        bigrams.update(itertools.pairwise(words))
        trigrams.update(zip(words, words[1:], words[2:], strict=False))
    vocab = sorted({*unigrams, "<s>"})
    total = sum(unigrams.values())
    predicted = len(vocab) - 1  # <s> is only ever a history
    probs: list[dict[tuple[str, ...], float]] = [
        {(w,): (unigrams.get(w, 0) + 0.5) / (total + 0.5 * predicted) for w in vocab if w != "<s>"},
        {},
        {},
    ]
    probs[0][("<s>",)] = 1.0
    backoff: list[dict[tuple[str, ...], float]] = [{}, {}]
    for n, grams in ((2, bigrams), (3, trigrams)):
        by_history: defaultdict[tuple[str, ...], list[tuple[tuple[str, ...], int]]] = defaultdict(list)
        for gram, c in grams.items():
            by_history[gram[:-1]].append((gram, c))
        lower, out = probs[n - 2], probs[n - 1]
        for h, followers in by_history.items():
            seen = sum(c for _, c in followers)
            kept = [(g, c) for g, c in followers if n < 3 or c >= cutoff]
            lam = (DISCOUNT * len(kept) + seen - sum(c for _, c in kept)) / seen  # left-out counts back off whole
            p_high = p_low = 0.0
            for gram, c in kept:
                low = lower.get(gram[1:], 0.0)
                out[gram] = p = (c - DISCOUNT) / seen + lam * low
                p_high += p
                p_low += low
            backoff[n - 2][h] = max(1e-9, 1 - p_high) / max(1e-9, 1 - p_low)
    lines = ["\\data\\", *(f"ngram {n}={len(probs[n - 1])}" for n in (1, 2, 3)), ""]
    for n in (1, 2, 3):
        lines.append(f"\\{n}-grams:")
        table, weights = probs[n - 1], backoff[n - 1] if n < 3 else {}
        for gram in sorted(table):
            logp = -99.0 if gram == ("<s>",) else math.log10(table[gram])
            bo = weights.get(gram)
            lines.append(f"{logp:.5f}\t{' '.join(gram)}" + (f"\t{math.log10(bo):.5f}" if bo else ""))
        lines.append("")
    lines.append("\\end\\")
    return "\n".join(lines) + "\n", frozenset(w for w in vocab if w not in ("<s>", "</s>"))


def build(lexicon: Lexicon, related: Iterable[str] = (), present: Iterable[str] = ()) -> Grammar:
    """The command model for a lexicon snapshot.

    `related` adds teachable words (e.g. WordNet synonyms); `present` is the lexicon keys of the scene's
    objects (expected more often than other objects).
    """
    settings = speech_settings()
    members = classes(lexicon, related, present, settings)
    corpus = _draw(settings, members, SENTENCES, 0)
    arpa, words = trigram_arpa(corpus, (w for m in members.values() for w, _ in m), TRIGRAM_CUTOFF)
    return Grammar(arpa, words, len(corpus))
