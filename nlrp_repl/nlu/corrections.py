"""What a speaker takes back or sets aside, so that the passes after tagging never see it.

A correction ("up five no ten cm", "in the red no the blue bowl"), the alternative not meant ("on the tray
rather than on the plate", "put it down, not on the plate") and the robot called by name at the end ("give
me the cup, robot").
"""

from __future__ import annotations

from typing import Any

from nlrp_repl.nlu.mentions import Mention, Tokens
from nlrp_repl.nlu.tagging import SPOKEN_TO

_CORRECTIONS = {
    ("no",), ("sorry",), ("i", "mean"), ("i", "meant"), ("er",), ("erm",), ("uh",), ("um",), ("rather",), ("actually",)
}  # fmt: skip
_SAME_KIND = ("number", "directions", "objects", "units", "relations", "attributes", "regions")


def _alike(a: Mention, b: Mention) -> bool:
    return any(a.has(kind) and b.has(kind) for kind in _SAME_KIND)


_INSTEAD = (("rather", "than"), ("instead", "of"))
"""What brings in the alternative not meant: "put the mug on the tray rather than on the plate"."""


def alternative_at(doc: Any, k: int) -> range | None:
    """The tokens of the thing or place not meant after "rather than"/"instead of"/", not" at k.

    Up to a comma or a verb.
    """
    if k + 1 >= len(doc):
        return None
    after = doc[k + 2] if k + 2 < len(doc) else None
    thing = after is None or after.is_punct or after.pos_ in ("NOUN", "PROPN") or after.lower_ in ("one", "ones")
    pointed = (doc[k + 1].pos_ in ("ADP", "DET") and doc[k + 1].lower_ not in ("that", "this")) or (
        doc[k + 1].lower_ in ("this", "that", "these", "those") and thing
    )  # ", not this one"; not ", not that much"
    after_comma = doc[k].lower_ == "not" and k > 0 and doc[k - 1].text == "," and pointed  # ", not this one"
    if (doc[k].lower_, doc[k + 1].lower_) not in _INSTEAD and not after_comma:
        return None  # "put the cup down, not on the plate", "grab the bottle, not the mug": not meant
    end = k + 1 if after_comma else k + 2
    while end < len(doc) and not doc[end].is_punct and doc[end].pos_ not in ("VERB", "AUX", "CCONJ"):
        end += 1
    return range(k, end) if end > k + (1 if after_comma else 2) else None


def _without_name_at_end(doc: Any, mentions: list[Mention]) -> list[Mention]:
    """Mentions without the robot called by name at the end ("give me the cup, robot"): no thing to act on."""
    last = max((k for k in range(len(doc)) if not doc[k].is_punct), default=-1)
    return [
        m
        for m in mentions
        if not (m.end - 1 == last and m.start > 0 and doc[m.start - 1].text == "," and doc[last].lower_ in SPOKEN_TO)
    ]


def _without_alternatives(doc: Any, mentions: list[Mention]) -> list[Mention]:
    """Mentions without the thing or place said not to be meant (`alternative_at`).

    "rather than grabbing it" (a verb after it) is left to the negation.
    """
    spans = [r for k in range(len(doc)) if (r := alternative_at(doc, k)) is not None]
    return [m for m in mentions if not any(m.start in r for r in spans)]


def without_corrections(doc: Any, mentions: list[Mention]) -> list[Mention]:
    """Mentions without those a speaker took back: "up five no ten cm", "right er left", "5 cm, no, 3 cm".

    Before a correction word ("no", "sorry", "I mean", "er") and after it, the same shape of words
    (a number and its unit; a direction, a number and a unit; a relation and its object; a colour):
    the words before are dropped, the last thing said is meant ("in the red no the blue bowl").
    """
    mentions = _without_alternatives(doc, _without_name_at_end(doc, mentions))
    words = {t.lower_ for t in doc}
    if not any(c[-1] in words for c in _CORRECTIONS):
        return mentions  # the usual sentence: nothing taken back
    said = [  # past a comma; "mean" of "I mean" is no teaching word here
        x
        for x in mentions
        if not all(doc[j].is_punct for j in range(x.start, x.end)) and x.readings != (("trigger", "learn"),)
    ]
    dropped: set[int] = set()

    for k in range(1, len(said)):
        between = tuple(
            t.lower_ for t in doc[said[k - 1].end : said[k].start] if not t.is_punct and t.lower_ not in ("the", "a")
        )  # "the cup, sorry I meant the bowl"
        corrected = any(between[i : i + len(c)] == c for c in _CORRECTIONS for i in range(len(between)))
        if not corrected or len(between) > 3:
            continue
        for span in (3, 2, 1):  # the longest run before that is shaped like the run after
            before, after = said[max(0, k - span) : k], said[k : k + span]
            if len(before) == len(after) == span and all(_alike(x, y) for x, y in zip(before, after, strict=True)):
                dropped.update(id(x) for x in before)
                dropped.update(  # "in the box, no, the bowl": one clause, the comma no break between actions
                    id(x)
                    for x in mentions
                    if x.readings == (("trigger", "split"),) and said[k - 1].end <= x.start < said[k].start
                )
                if isinstance(doc, Tokens):
                    doc.taken_back.update(range(before[0].start, after[0].start))
                break
    return [m for m in mentions if id(m) not in dropped]
