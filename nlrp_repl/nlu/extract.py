"""The grammar: a parsed sentence and the lexicon in, a Command (SDCs) or a clear reason out.

`extract(doc, lexicon)` is pure.  It works in four passes over the spaCy tokens, each a module:

1. **tag** (`tagging`) — longest-match lexicon phrases (surface words first, lemmas when those fail),
   numbers (digits and words), and triggers become *mentions*;
2. **split** (`clauses`) — split and reverse triggers cut the sentence into clauses; a clause without an
   event either inherits the previous event (ellipsis: "up 5 cm and left 3 cm") or, holding
   only objects, joins the previous clause ("grab the bear and the bottle");
3. **fill** (`roles`, with whole-clause `readings`) — per clause: the event is the root verb when
   it is in the lexicon, else the first event word found by scanning (the paper's rule); then
   objects, places (directions, or a relation followed by an object), path and joint;
4. **check** (`roles`) — mandatory roles, units, anaphora; anything missing or unknown becomes
   `not_understood` with what would be valid.  Nothing is guessed silently: defaults are
   recorded in `SDC.defaults` and shown by explanations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from nlrp_repl.domain import SDC, ParseResult, TreeToken
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.nlu.clauses import order, split
from nlrp_repl.nlu.corrections import without_corrections
from nlrp_repl.nlu.mentions import Clause, Mention, State, Tokens
from nlrp_repl.nlu.numbers import unreadable
from nlrp_repl.nlu.procedures import MAX_CLAUSES, expand, repeats, too_long, without_repeat_counts
from nlrp_repl.nlu.roles import RoleFiller
from nlrp_repl.nlu.tagging import tag
from nlrp_repl.nlu.towers import tower


@dataclass(frozen=True)
class Extraction:
    """The result of `extract`, plus the unknown word (if any) for suggestions."""

    result: ParseResult
    unknown_word: str | None = None
    last_object: str | None = None


def extract(doc: Any, lexicon: Lexicon, text: str | None = None, previous_object: str | None = None) -> Extraction:
    """Turn a parsed sentence into SDCs (see the module docstring for the rules)."""
    text = doc.text if text is None else text
    doc = Tokens(doc)
    state = State()
    mentions = without_corrections(doc, without_repeat_counts(doc, tag(doc, lexicon)))
    for tok in doc:
        why = unreadable(tok.lower_)
        if why is not None:  # a number was given: read it exactly or refuse it, never fall back to a default
            state.fail(why, ["move forward 10 cm"])
            break
    towered = tower(doc, mentions, lexicon, state) if state.problem is None else None
    if towered is not None:  # "build a tower of the red, green and blue blocks": its commas list the pieces
        tree = tree_tokens(doc, mentions)
        if state.problem is not None:
            return Extraction(_not_understood(text, state, tree))
        result = ParseResult(text, "command", tuple(towered), explanation=tuple(state.steps), tree=tree)
        return Extraction(result, last_object=towered[-1].object)
    clauses = split(doc, mentions, lexicon)
    if len(clauses) > 1:
        state.note(
            " | ".join(doc[c.start : c.end].text for c in clauses),
            "split",
            "the compound was split at the split words: "
            + ", ".join(repr(c.connector.text) for c in clauses if c.connector is not None),
        )
    filler = RoleFiller(doc, lexicon, state)
    recent = [previous_object] if previous_object else []
    sdcs = _fill_all(doc, clauses, filler, recent)
    obj = next((o for o in reversed(recent) if filler._kind(o) in ("scene", "container")), previous_object)
    ignored = [
        doc[k].text for k in range(len(doc)) if not any(m.start <= k < m.end for m in mentions) and not doc[k].is_punct
    ]
    if ignored:
        state.note(" ".join(ignored), "ignored", "not in the lexicon and not needed by any rule")
    tree = tree_tokens(doc, mentions)
    if state.problem is not None:
        return Extraction(_not_understood(text, state, tree), unknown_word=filler.unknown_word)
    steps = tuple(state.steps)
    if filler.negated:
        dropped = "; ".join(f"'{n}'" for n in filler.negated)
        if not sdcs:
            reason = f"{dropped} says not to: nothing was done"
            return Extraction(ParseResult(text, "negated", reason=reason, explanation=steps, tree=tree))
        reason = f"not done, as told: {dropped}"
        return Extraction(
            ParseResult(text, "command", tuple(sdcs), reason=reason, explanation=steps, tree=tree), last_object=obj
        )
    return Extraction(ParseResult(text, "command", tuple(sdcs), explanation=steps, tree=tree), last_object=obj)


def _not_understood(text: str, state: State, tree: tuple[TreeToken, ...]) -> ParseResult:
    return ParseResult(
        text,
        "not_understood",
        reason=state.problem,
        suggestions=tuple(state.suggestions),
        explanation=tuple(state.steps),
        tree=tree,
    )


def _acted_on_last(c: Clause) -> list[str]:
    """The things a clause names, the one it acts on (its first) last: what "it" most likely means.

    In a clause run before it: "put the mug on the plate after grabbing it" grabs the mug, not the plate.
    """
    named = [m.key("objects") for m in c.mentions if m.has("objects")]
    return [*named[1:], *named[:1]]


def _fill_all(doc: Any, clauses: list[Clause], filler: RoleFiller, recent: list[str]) -> list[SDC]:
    """Every clause's SDCs in execution order, until one fails; `recent` gathers what they name ("it")."""
    state, lexicon = filler.state, filler.lex
    sdcs: list[SDC] = []
    done: list[Clause] = []
    for c in order(clauses, state, doc):
        filler.extra = []
        negated = len(filler.negated)
        # a clause run before one written ahead of it ("close the drawer after you put the fork in it") may
        # point back at what that one names
        written_before = [d for d in clauses if d.start < c.start and d not in done]
        ahead = [key for d in written_before for key in _acted_on_last(d)]
        done.append(c)
        sdc = filler.fill(c, [*recent, *ahead] if ahead else recent)
        if sdc is None and len(filler.negated) > negated and state.problem is None:
            thing = next((m.key("objects") for m in c.mentions if m.has("objects")), None)
            recent.extend([thing] if thing else [])  # "don't put the cup on the plate, put it on the tray": the cup
            continue  # a prohibition: dropped, the rest goes on
        if sdc is None:
            break
        produced = _called(doc, c, [sdc, *filler.extra], lexicon, state)
        if produced is None:
            break
        for s in produced:
            if s.event == "Place" and s.object is None and sdcs and sdcs[-1].event == "Grab" and sdcs[-1].object:
                # "take the ball and put to basket": what is put is what was just taken
                s = replace(s, object=sdcs[-1].object, object_text=sdcs[-1].object_text)
            if (
                s.event == "Grab"
                and s.path is not None
                and sdcs
                and sdcs[-1].event == "Grab"
                and sdcs[-1].object == s.object
            ):
                state.note(s.path_text or "", "event", f"Move: the {s.object} is held, so raising it moves the hand up")
                s = replace(s, event="Move", level="operational", object=None, object_text=None, place="Up")
            if _said_again_exactly(s, sdcs):
                state.note(s.path_text or "", "path", f"{s.place}: said again with its amount, one move")
                sdcs.pop()  # "go back, 5 cm back", "down, lower 2 cm": the amount says how far, once
            opened = next((d.object for d in reversed(sdcs) if d.event == "Open" and d.object), None)
            opened = opened if opened and filler._kind(opened) not in ("robot", "joint") else None
            if s.event == "Grab" and s.place is None and opened and _taken_out(doc, c):
                state.note("out", "place", f"{opened} with relation From: taken out of what was just opened")
                s = replace(s, place=opened, relation="From", place_text="out")
            sdcs.append(s)
            if s.place is not None and s.relation is not None and s.place not in lexicon.category("regions"):
                recent.append(s.place)
            if s.object is not None and s.object_text is not None:
                recent.append(s.object)
    return sdcs


def _said_again_exactly(s: SDC, sdcs: list[SDC]) -> bool:
    """Whether `s` moves (or turns) as the one just before it did, which had no amount, with one of its own.

    "go back, 5 cm back", "spin the bottle! rotate the bottle 180 degrees": the amount says how far, once.
    """
    before = sdcs[-1] if sdcs else None
    return (
        before is not None
        and s.event == before.event
        and s.event in ("Move", "Rotate")
        and s.level == before.level
        and (s.place, s.object) == (before.place, before.object)
        and "path" in before.defaults
        and s.path is not None
        and "path" not in s.defaults
    )


def _taken_out(doc: Any, c: Clause) -> bool:
    """Whether a clause takes something out ("take out the apple", "take it out") of a thing, not the gripper."""
    return any(doc[k].lower_ == "out" and doc[k].dep_ in ("prt", "advmod", "prep") for k in range(c.start, c.end))


def _called(doc: Any, c: Clause, sdcs: list[SDC], lexicon: Lexicon, state: State) -> list[SDC] | None:
    """The clause's SDCs with taught procedures expanded into their steps, repeated as the clause says."""
    times = repeats(doc, c, state)
    if times is None:
        return None
    out: list[SDC] = []
    for sdc in sdcs:
        steps = expand(sdc, lexicon, state)
        if steps is None:
            return None
        out.extend(steps)
    if len(out) * times > MAX_CLAUSES:
        state.fail(too_long(doc[c.start : c.end].text.strip()))
        return None
    return out * times


def tree_tokens(doc: Any, mentions: Sequence[Mention]) -> tuple[TreeToken, ...]:
    """The parse as plain data, each token marked with the lexicon category that recognised it."""
    label: dict[int, str] = {}
    used = {"event": "events", "object": "objects", "relation": "relations", "joint": "number"}
    for m in mentions:
        if m.role in ("", "ignored") and not any(c == "trigger" for c, _ in m.readings):
            continue  # recognised, but no rule used it ("by" before a number is no relation)
        wanted = used.get(m.role.split(":")[0])
        if m.role == "place":
            wanted = "directions" if m.has("directions") else "objects"
        elif m.role == "path":
            wanted = "number" if m.has("number") else "units" if m.has("units") else "vague"
        reading = next((r for r in m.readings if r[0] == wanted), None) or next(
            (r for r in m.readings if r[0] != "trigger"), m.readings[0]
        )
        name = reading[0] if reading[0] in ("number", "vague") else f"{reading[0]}:{reading[1]}"
        for k in range(m.start, m.end):
            label[k] = name
    return tuple(TreeToken(t.i, t.text, t.pos_, t.dep_, t.head.i, label.get(t.i)) for t in doc)
