"""Grounding: which object on the table a description means, from what perception sees.

"the red cup", "the cup on the left", "the bottle next to the box", "the biggest object", "the
other one": `resolve` narrows the seen objects of the named kind by the SDC's attributes: colour (the nearest
named colour of the object's pixels), relations to other objects, "other" (not the last one), then
superlatives — size, and directions ("on the left": the one furthest left).  One left: that one.
None: a reason that says what there is.  Several: a question that tells them apart, which an answer
("the blue one", "the left one") narrows with the same rules.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from nlrp_repl.errors import listing, with_article
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.perception.locate import Detection


@dataclass(frozen=True)
class Candidate:
    """One object perception sees: its scene name, lexicon kind, where it is, and its colour name."""

    name: str
    key: str
    detection: Detection
    colour: str | None

    @property
    def xy(self) -> np.ndarray:
        """Its centre on the table [m]."""
        return self.detection.center[:2]

    @property
    def size(self) -> float:
        """Its box volume [m³], for "biggest" and "smallest"."""
        d = self.detection
        return d.narrow_m * d.wide_m * max(d.top_m - d.bottom_m, 0.005)


@dataclass(frozen=True)
class Resolution:
    """Which object: `chosen`, or a `question` when several fit, or a `reason` when none does."""

    chosen: Candidate | None = None
    question: str | None = None
    reason: str | None = None
    matches: tuple[Candidate, ...] = ()


def colour_name(rgb: np.ndarray, lexicon: Lexicon) -> str | None:
    """The lexicon colour nearest an observed mean colour (0-255), compared in chromaticity and brightness."""

    def features(c: np.ndarray) -> np.ndarray:
        c = np.asarray(c, dtype=np.float64)
        total = c.sum() + 1e-6
        return np.array([c[0] / total, c[1] / total, 0.3 * c.max()])

    seen = features(np.asarray(rgb) / 255.0)
    best, best_d = None, np.inf
    for key, entry in lexicon.category("attributes").items():
        if entry.get("kind") == "colour":
            d = float(np.linalg.norm(features(np.array(entry.get("rgb"))) - seen))
            if d < best_d:
                best, best_d = key, d
    return best


def _lateral(c: Candidate, others: Sequence[Candidate]) -> str:
    """Where it is among the others: "on the left", "on the right" or "in the middle" (left is +y)."""
    ys = sorted(o.xy[1] for o in others)
    if len(ys) < 2:
        return ""
    if c.xy[1] >= ys[-1]:
        return "on the left"
    if c.xy[1] <= ys[0]:
        return "on the right"
    return "in the middle"


def describe(c: Candidate, among: Sequence[Candidate], noun: str | None = None) -> str:
    """How to tell `c` from the others: "the red one on the left" (or "the red cup ..." with a noun).

    The colour is named when the others are not all that colour; where it lies, when that differs.
    """
    words = ["the"]
    if c.colour and sum(o.colour == c.colour for o in among) < len(among):
        words.append(c.colour.lower())
    words.append(noun or "one")
    where = _lateral(c, among)
    if where and sum(_lateral(o, among) == where for o in among) == 1:
        words.append(where)
    return " ".join(words)


def _axis(lexicon: Lexicon, direction: str) -> np.ndarray:
    return np.array(lexicon.entry("directions", direction).get("axis"), dtype=np.float64)


def narrow(
    candidates: Sequence[Candidate],
    attributes: Sequence[str],
    lexicon: Lexicon,
    previous: str | None = None,
    everything: Sequence[Candidate] = (),
) -> list[Candidate]:
    """The candidates that fit every attribute (superlatives and directions pick one)."""
    out = list(candidates)
    attrs = lexicon.category("attributes")
    directions = lexicon.category("directions")
    picks: list[str] = []
    for a in attributes:
        if ":" in a:  # a relation to another object: "NextTo:Box"
            relation, other = a.split(":", 1)
            refs = [c for c in everything if other in (c.key, c.name)]
            if not refs or not out:
                return []
            ref = refs[0].xy
            side = {"LeftOf": (1, 1), "RightOf": (1, -1), "Behind": (0, 1), "InFrontOf": (0, -1)}.get(relation)
            if side is not None:
                out = [c for c in out if (c.xy[side[0]] - ref[side[0]]) * side[1] > 0]
            if out:
                nearest = min(float(np.linalg.norm(c.xy - ref)) for c in out)
                out = [c for c in out if float(np.linalg.norm(c.xy - ref)) <= nearest + 0.02]
        elif a in attrs and attrs[a].get("kind") == "colour":
            out = [c for c in out if c.colour == a]
        elif a in attrs and attrs[a].get("kind") == "other":
            out = [c for c in out if c.name != previous]
        else:
            picks.append(a)
    for a in picks:
        if not out:
            break
        if a in attrs and attrs[a].get("kind") == "size":
            pick = max if attrs[a].get("order") == "max" else min
            out = [pick(out, key=lambda c: c.size)]
        elif a in directions:
            axis = _axis(lexicon, a)
            if abs(axis[2]) > 0.5:
                continue  # "the upper cup": no use on a table
            out = [max(out, key=lambda c: float(c.xy @ axis[:2]))]
    return out


def resolve(
    kind: str,
    noun: str,
    attributes: Sequence[str],
    seen: Sequence[Candidate],
    lexicon: Lexicon,
    previous: str | None = None,
    kinds: dict[str, str] | None = None,
) -> Resolution:
    """Which seen object `noun` (of lexicon kind `kind`, or "Thing" for any) with these attributes means."""
    graspable = [c for c in seen if (kinds or {}).get(c.key, "scene") == "scene"]
    of_kind = graspable if kind == "Thing" else [c for c in seen if c.key == kind]
    if not of_kind:
        there = listing(sorted({c.key for c in seen})) if seen else "nothing I know"
        return Resolution(reason=f"I see no {noun} here; I see {there}")
    fits = narrow(of_kind, attributes, lexicon, previous, seen)
    if len(fits) == 1:
        return Resolution(chosen=fits[0], matches=tuple(fits))
    if not fits:
        there = ", ".join(_named(c, kind, noun) for c in of_kind)
        wanted = " ".join([*_words(attributes, lexicon), noun])
        return Resolution(reason=f"I see no {wanted}; there is {there}")
    fits = sorted(fits, key=lambda c: -float(c.xy[1]))  # left to right
    options = [describe(c, fits) for c in fits]
    question = f"Which {noun}: {', '.join(options[:-1])} or {options[-1]}?"
    return Resolution(question=question, matches=tuple(fits))


def _named(c: Candidate, kind: str, noun: str) -> str:
    """A seen object by its colour and kind: "a blue cup"."""
    colour = f"{c.colour.lower()} " if c.colour else ""
    return with_article(f"{colour}{c.key.lower() if kind == 'Thing' else noun}")


def _words(attributes: Sequence[str], lexicon: Lexicon) -> list[str]:
    out = []
    for a in attributes:
        if ":" in a:
            continue
        for category in ("attributes", "directions"):
            if a in lexicon.category(category):
                out.append(lexicon.entry(category, a).words[0])
    return out


def answer_attributes(text: str, lexicon: Lexicon) -> tuple[list[str], str | None]:
    """The attributes (and a lexicon object, if named) in a short answer: "the blue one", "the left cup"."""
    words = list(phrase_key(text))
    found: list[str] = []
    kind = None
    i = 0
    while i < len(words):
        for n in (3, 2, 1):
            readings = lexicon.lookup(" ".join(words[i : i + n])) if i + n <= len(words) else ()
            hit = next((r for r in readings if r[0] in ("attributes", "directions", "objects")), None)
            if hit is not None:
                if hit[0] == "objects":
                    kind = hit[1]
                else:
                    found.append(hit[1])
                i += n
                break
        else:
            i += 1
    return found, kind
