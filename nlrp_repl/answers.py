"""Answers to questions, from what perception sees and the world facts; nothing here moves the arm."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from nlrp_repl.domain import Question
from nlrp_repl.errors import listing, with_article
from nlrp_repl.lexicon.model import Lexicon

ABOUT = (
    "I am a Franka Panda arm on a table. Tell me what to do in plain English: 'pick up the teddy bear', "
    "'put it in the box', 'move forward 10 cm', 'move joint 3 by 15 degrees', 'stop'; ask 'what do you see?'; "
    "teach me words with 'yank means grab'."
)


def words_of(lexicon: Lexicon, key: str) -> str:
    """How to say a lexicon kind (or a scene object of one) in English: "teddy bear"."""
    entry = lexicon.category("objects").get(key)
    return entry.words[0] if entry is not None and entry.words else key.lower()


def _side(xy: Sequence[float], table: Mapping[str, Any] | None) -> str:
    if not table:
        return f"at x = {xy[0]:.2f} m, y = {xy[1]:.2f} m"
    cx, cy = table["center"]
    hx, hy = table["half_extents"]
    fx, fy = (xy[0] - cx) / hx, (xy[1] - cy) / hy
    depth = "far" if fx > 0.33 else "near" if fx < -0.33 else ""
    side = "left" if fy > 0.33 else "right" if fy < -0.33 else ""
    where = f"{depth} {side} part" if depth and side else f"{depth or side} side" if depth or side else "middle"
    return f"on the {where} of the table (x = {xy[0]:.2f} m, y = {xy[1]:.2f} m)"


def answer(
    question: Question,
    lexicon: Lexicon,
    seen: Sequence[Any],
    world: Mapping[str, Any],
    kind_of: Callable[[str], str],
    can_reach: Callable[[str], str | None],
    table: Mapping[str, Any] | None = None,
) -> str:
    """The answer in a sentence.

    seen: grounding candidates (name, key, colour, xy); world: the world facts; kind_of: a scene
    object's lexicon kind; can_reach(name): None if the arm can grasp it, else why not.
    """
    topic = question.topic
    named = lambda c: f"{c.colour.lower()} {words_of(lexicon, c.key)}" if c.colour else words_of(lexicon, c.key)  # noqa: E731
    if topic == "seen":
        return f"I see {listing(with_article(named(c)) for c in seen)}." if seen else "I see nothing on the table."
    held = world.get("holding")
    if topic == "held":
        return _held(question, lexicon, held, kind_of)
    if topic in ("abilities", "chat"):
        return ABOUT if topic == "abilities" else "Hello! " + ABOUT
    matches = [c for c in seen if question.object in (c.key, c.name)]
    noun = question.object_text or (words_of(lexicon, question.object) if question.object else "that")
    if question.object is None:
        return "Which object do you mean? Name it, e.g. 'where is the cup?'"
    if not matches and held is not None and question.object in (held, kind_of(held)):
        return f"The {noun} is in my hand." if topic != "reach" else f"Yes: I am holding the {noun}."
    if not matches:
        there = f" I see {listing(with_article(named(c)) for c in seen)}." if seen else ""
        return f"I cannot see any {noun} here.{there}"
    objects = world.get("objects", {})
    if topic == "where":
        parts = [f"the {named(c)} is {_where(c, objects, held, lexicon, kind_of, table)}" for c in matches]
        return "; ".join(parts).capitalize() + "."
    if topic == "reach":
        why = can_reach(matches[0].name)
        return f"Yes, I can reach the {noun}." if why is None else f"No, I cannot reach the {noun}: {why}."
    if topic == "relation":
        return _related(question, noun, matches[0], objects.get(matches[0].name, {}), lexicon, kind_of, table)
    return ABOUT


def _held(question: Question, lexicon: Lexicon, held: str | None, kind_of: Callable[[str], str]) -> str:
    """What the hand holds, or whether it holds the thing asked about."""
    if held is None:
        if question.object is None:
            return "I am holding nothing."
        asked = question.object_text or words_of(lexicon, question.object)
        return f"No, I am not holding the {asked}; my hand is empty."
    what = words_of(lexicon, kind_of(held))
    if question.object is None or kind_of(held) == question.object:
        return f"Yes, I am holding the {what}." if question.object else f"I am holding the {what}."
    return f"No, I am holding the {what}."


def _where(
    c: Any,
    objects: Mapping[str, Any],
    held: str | None,
    lexicon: Lexicon,
    kind_of: Callable[[str], str],
    table: Mapping[str, Any] | None,
) -> str:
    """Where one seen thing is: in the hand, in or on another thing, and which part of the table."""
    if c.name == held:
        return "in my hand"
    facts = objects.get(c.name, {})
    where = _side(c.xy, table)
    if facts.get("in"):
        return f"in the {words_of(lexicon, kind_of(facts['in']))}, {where}"
    if facts.get("on") and facts["on"] != "Table":
        return f"on the {words_of(lexicon, kind_of(facts['on']))}, {where}"
    return where


def _related(
    question: Question,
    noun: str,
    c: Any,
    facts: Mapping[str, Any],
    lexicon: Lexicon,
    kind_of: Callable[[str], str],
    table: Mapping[str, Any] | None,
) -> str:
    """Whether a thing is in, on or next to another ("is the cup in the box?")."""
    place = question.place or ""
    relation = (question.relation or "").lower()
    if relation in ("in", "on"):
        yes = (facts.get("in") and kind_of(facts["in"]) == place) or (facts.get("on") and kind_of(facts["on"]) == place)
    elif relation == "nextto":
        yes = any(kind_of(n) == place for n in facts.get("next_to", []))
    else:
        side = _side(c.xy, table)
        return f"I can only tell whether something is in, on or next to something; the {noun} is {side}."
    where = words_of(lexicon, place)
    rel = {"in": "in", "on": "on", "nextto": "next to"}[relation]
    return f"Yes, the {noun} is {rel} the {where}." if yes else f"No, the {noun} is not {rel} the {where}."
