"""The "which one?" dialogue: which scene object a clause's words mean, the question when several fit, its answer.

Grounding reads the world through the session (`Grounds`); the clarifier owns the one piece of state
the dialogue has: the command waiting for an answer (`pending`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Protocol

from nlrp_repl.domain import SDC, Reply
from nlrp_repl.lexicon import Lexicon
from nlrp_repl.lexicon.model import phrase_key
from nlrp_repl.nlu import Parser


def named(sdc: SDC, role: str, name: str) -> SDC:
    """The clause with its object (or place, or the other side of a place between two) named as one scene object."""
    if role == "object":
        return replace(sdc, object=name)
    return replace(sdc, place=name) if role == "place" else replace(sdc, place_other=name)


@dataclass(frozen=True)
class Refusal:
    """Why a description fits no object on the table."""

    reason: str


@dataclass(frozen=True)
class Pending:
    """A command waiting for "which one?": the question, who fits, and where to go on."""

    question: str
    matches: tuple[Any, ...]
    seen: tuple[Any, ...]
    """What perception saw when the question was asked (`perception.Candidate`s)."""
    noun: str
    reply: Any = None
    clause: int = 0
    role: str = "object"


class Grounds(Protocol):
    """What grounding reads of a session: the words, what "it" is, the robot and its eyes."""

    lexicon: Lexicon
    parser: Parser
    previous_object: str | None
    previous_instance: str | None

    @property
    def robot(self) -> Any:
        """The simulated robot (its scene, controller kinds, what it holds, the world facts)."""

    @property
    def eyes(self) -> Any:
        """Perception on the robot's cameras."""


class Clarifier:
    """Names a clause's object and place as scene objects, asks "which one?" when several fit, reads the answer."""

    def __init__(self, session: Grounds) -> None:
        self.session = session
        self.pending: Pending | None = None
        """A command waiting for the answer to "which one?"."""

    def every_one(self, clauses: list[SDC], start: int) -> list[SDC]:
        """Clauses about "all the blocks" / "both cups", one per such object seen, nearest the hand first."""
        s = self.session
        out: list[SDC] = []
        for n, sdc in enumerate(clauses):
            if n < start or "All" not in sdc.attributes or sdc.object is None:
                out.append(sdc)
                continue
            rest = tuple(a for a in sdc.attributes if a != "All")
            kinds = s.robot.controller.kinds
            seen = s.eyes.candidates(s.lexicon)
            place = sdc.place
            fits = [
                c
                for c in seen
                if (c.key == sdc.object or (sdc.object == "Thing" and kinds.get(c.key) == "scene"))
                and c.name != place
                and s.eyes.kind_of(c.name) != place
            ]
            if not fits:
                out.append(replace(sdc, attributes=rest))  # grounding says there is none
                continue
            tcp = s.robot.world()["tcp"]["position"]
            fits.sort(key=lambda c: float((c.xy[0] - tcp[0]) ** 2 + (c.xy[1] - tcp[1]) ** 2))
            out.extend(replace(sdc, object=c.name, attributes=rest) for c in fits)
        return out

    def ground(self, sdc: SDC) -> SDC | Pending | str:
        """The clause with its object and place named as scene objects; a question, or why not (a refusal)."""
        for role in ("object", "place", "place_other"):
            key = getattr(sdc, role)
            attributes = sdc.attributes if role == "object" else ()
            text = {"object": sdc.object_text, "place": sdc.place_text}.get(role) or (key or "").lower()
            known = sdc.object_known if role == "object" else sdc.place_known if role == "place" else True
            if key and not known:
                return self.absent(text, key).reason
            found = self.which(key, text, attributes) if key else None
            if isinstance(found, Pending):
                return replace(found, role=role)
            if isinstance(found, Refusal):
                return found.reason
            if found is not None:
                sdc = named(sdc, role, found)
        return sdc

    def which(self, key: str, text: str, attributes: tuple[str, ...]) -> str | Pending | Refusal | None:
        """The scene object `key` means; None to leave it as it is (a direction, a robot part, a lone object)."""
        from nlrp_repl.grounding import resolve

        s = self.session
        scene = s.robot.scene
        kinds = s.robot.controller.kinds
        if key not in s.lexicon.category("objects") or kinds.get(key) not in ("scene", "container", "any"):
            return None
        instances = [o.key for o in scene.objects if o.of == key or (key == "Thing" and kinds.get(o.key) == "scene")]
        anaphora = {phrase_key(a) for a in s.lexicon.triggers.anaphora}
        if phrase_key(text) in anaphora and s.previous_instance in instances and "Other" not in attributes:
            return s.previous_instance
        held = s.robot.holding
        if held in instances and not attributes:
            return held  # "put the cup down": the one in the hand
        if len(instances) == 1 and not attributes:
            return instances[0]
        if not instances and key != "Thing":
            return self.absent(text, key)
        noun = (
            "object"
            if key == "Thing"
            else key.lower()
            if not text or phrase_key(text) in anaphora
            else text.split()[-1]
        )
        seen = s.eyes.candidates(s.lexicon)
        found = resolve(key, noun, attributes, seen, s.lexicon, s.previous_instance, kinds)
        if found.chosen is not None:
            return found.chosen.name
        if found.question is not None:
            return Pending(question=found.question, matches=found.matches, seen=tuple(seen), noun=noun)
        return Refusal(found.reason or f"I cannot tell which {noun}")

    def absent(self, text: str, key: str) -> Refusal:
        """Why a kind the sentence names cannot be acted on here: none is seen (and what is, and how to teach)."""
        from nlrp_repl.answers import words_of
        from nlrp_repl.errors import listing
        from nlrp_repl.nlu.wordnet import related_category

        lexicon = self.session.lexicon
        anaphora = {phrase_key(a) for a in lexicon.triggers.anaphora}
        noun = key.lower() if phrase_key(text) in anaphora else text.split()[-1] if text else key.lower()
        seen = self.session.eyes.candidates(lexicon)
        kinds = sorted({c.key for c in seen})
        there = f"; I see: {listing(words_of(lexicon, k) for k in kinds)}" if kinds else "; I see nothing"
        hint = ""
        related = related_category(noun, lexicon, "n")
        if related is not None and related[1] in kinds and related[1] != key:
            example = words_of(lexicon, related[1])
            hint = f" — if you mean the {example}, teach it: '{noun} means {example}'"
        return Refusal(f"there is no {noun} here{there}{hint}")

    def answer(self, text: str) -> tuple[Reply, int] | None:
        """Text read as the answer to "which one?" (there must be a `pending` command).

        The waiting command to carry on (status "parsed", from the clause it stopped at), or the
        question asked again (status "asked"); None if the text is no answer (a new command drops
        the question).
        """
        from nlrp_repl.grounding import answer_attributes, narrow, resolve

        s = self.session
        pending = self.pending
        assert pending is not None
        attributes, kind = answer_attributes(text, s.lexicon)
        if not attributes and kind is None:
            return None
        if s.parser.parse(text, s.previous_object).result.kind != "not_understood":
            return None  # a whole new command: the question is dropped
        matches = [c for c in pending.matches if kind in (None, "Thing", c.key)]
        fits = narrow(matches, attributes, s.lexicon, s.previous_instance, pending.seen)
        reply = pending.reply
        if len(fits) != 1:
            again = resolve(pending.matches[0].key, pending.noun, (), fits or list(pending.matches), s.lexicon)
            question = again.question or f"Which {pending.noun}?"
            self.pending = replace(
                pending, matches=tuple(fits) if len(fits) > 1 else pending.matches, question=question
            )
            return Reply(text, reply.parse, "asked", question), pending.clause
        clauses = list(reply.parse.clauses)
        clauses[pending.clause] = named(clauses[pending.clause], pending.role, fits[0].name)
        return replace(reply, text=text, parse=replace(reply.parse, clauses=tuple(clauses))), pending.clause
