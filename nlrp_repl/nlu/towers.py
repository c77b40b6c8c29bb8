"""Towers: "build a tower of the red, green and blue blocks" — one Place per block, each on the one before.

A whole-sentence reading, tried before the sentence is split into clauses (its commas and "and" list the
tower's pieces, they do not join commands).  It reads:

- "build / make a tower (stack, pile) of A, B and C", "stack up a tower of ...";
- "stack A, B and C" (a stacking word and no place named);
- "put A, B and C on top of each other" (or "on each other", "one on another").

A piece is an object noun with the describing words before it ("the red block"), or a describing word of a
list that shares one noun ("the red, green and blue blocks": three pieces).  The first piece stays where it
is; the second goes on it, the third on the second ...  Which block each one is, is grounding's question.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

from nlrp_repl.domain import SDC
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.nlu.mentions import Mention, State, kind_of

TOWER_NOUNS = ("tower", "stack", "pile", "heap")
"""Nouns that name a tower, before "of" ("a tower of ...")."""
STACKING_VERBS = ("stack", "pile", "heap")
"""Words that build one out of what follows, with no place named ("stack the red, green and blue blocks")."""
EACH_OTHER = (("each", "other"), ("one", "another"))
"""'on top of each other': the pieces go on one another."""
MAX_PIECES = 8


@dataclass(frozen=True)
class Piece:
    """One piece of a tower: its lexicon kind, its words, and the words that tell it from others of its kind."""

    kind: str
    text: str
    attributes: tuple[str, ...]


def _separated(doc: object, a: Mention, b: Mention) -> bool:
    """Whether a comma or a conjunction stands between two mentions ("red, green and blue")."""
    return any(doc[k].lower_ in (",", "and", "&", "plus", "or") for k in range(a.end, b.start))  # type: ignore[index]


def _pieces(doc: object, mentions: Sequence[Mention], lexicon: Lexicon, start: int) -> list[Piece]:
    """The pieces listed after token `start`, in order: each describing word of a shared noun is one."""
    pieces: list[Piece] = []
    pending: list[list[Mention]] = []
    named = [m for m in mentions if m.start >= start and (m.has("attributes") or m.has("objects"))]
    ordered = sorted(named, key=lambda m: m.start)
    for n, m in enumerate(ordered):
        following = ordered[n + 1] if n + 1 < len(ordered) else None
        # "orange" is a colour and a fruit: a colour in a list of colours, or right before a noun
        colour = m.has("attributes") and (
            not m.has("objects")
            or bool(pending)
            or (following is not None and following.has("attributes"))
            or (following is not None and following.has("objects") and not _separated(doc, m, following))
        )
        if colour:
            if pending and not _separated(doc, pending[-1][-1], m):
                pending[-1].append(m)  # "the big red block": one piece, two describing words
            else:
                pending.append([m])
            continue
        if m.has("objects") and kind_of(lexicon, m.key("objects")) in ("scene", "container"):
            kind = m.key("objects")
            noun = lexicon.entry("objects", kind).words[0]  # one block each, however the list says it
            for group in pending or [[]]:
                pieces.append(Piece(kind, noun, tuple(a.key("attributes") for a in group)))
                for a in group:
                    a.role = "attribute"
            m.role = "object"
            pending = []
    return pieces


def _start_of_list(doc: object, mentions: Sequence[Mention], lexicon: Lexicon) -> int | None:
    """Where the list of pieces begins, if the sentence asks for a tower; None if it does not."""
    words = [t.lower_ for t in doc]  # type: ignore[attr-defined]
    for i, w in enumerate(words[:-1]):
        if w in TOWER_NOUNS and words[i + 1] == "of":
            return i + 2
    if any(tuple(words[i : i + 2]) in EACH_OTHER for i in range(len(words) - 1)):
        first = next((m for m in sorted(mentions, key=lambda m: m.start) if m.has("events")), None)
        return first.end if first is not None else 0
    first = min(mentions, key=lambda m: m.start, default=None)
    stacking = first is not None and first.has("events") and phrase_key(first.text) in {(v,) for v in STACKING_VERBS}
    if first is not None and stacking and not any(m.has("relations") for m in mentions):
        return first.end
    return None


def tower(doc: object, mentions: Sequence[Mention], lexicon: Lexicon, state: State) -> list[SDC] | None:
    """The Place clauses of a tower the sentence asks for; None if it asks for none (the usual rules read it).

    Too few pieces (or too many) is a problem recorded in `state`, and an empty list comes back.
    """
    lowers = [t.lower_ for t in doc]  # type: ignore[attr-defined]
    words = set(lowers)
    negation = [n for n in (phrase_key(w) for w in lexicon.triggers.negation) if n and n[0] in words]
    said = any(tuple(lowers[k : k + len(n)]) == n for n in negation for k in range(len(lowers)))
    if said or any(t.dep_ == "neg" for t in doc):  # type: ignore[attr-defined]
        return None  # "don't stack them", "never build a tower": a prohibition, the usual rules say so
    start = _start_of_list(doc, mentions, lexicon)
    if start is None:
        return None
    pieces = _pieces(doc, mentions, lexicon, start)
    if len(pieces) < 2:
        if len(pieces) == 1 and not any(w in words for w in TOWER_NOUNS):
            return None  # "stack the red block": the usual rules ask where to
        state.fail(
            "a tower needs at least two pieces, bottom first: e.g. 'build a tower of the red, green and blue blocks'",
            ["build a tower of the red, green and blue blocks", "stack the blue block on the red block"],
        )
        return []
    if len(pieces) > MAX_PIECES:
        state.fail(f"a tower of {len(pieces)} pieces is more than the {MAX_PIECES} I would stack; name fewer")
        return []
    clauses = []
    for below, above in itertools.pairwise(pieces):
        clauses.append(
            SDC(
                "Place",
                "task",
                object=above.kind,
                object_text=above.text,
                attributes=above.attributes,
                place=below.kind,
                relation="On",
                place_text=" ".join(
                    ["on the", *(lexicon.entry("attributes", a).words[0] for a in below.attributes), below.text]
                ),
                place_attributes=below.attributes,
            )
        )
    described = ", ".join(" ".join([*p.attributes, p.kind]) for p in pieces)
    state.note(described, "tower", f"a tower, bottom first: {len(clauses)} Place clauses, each on the one before")
    return clauses
