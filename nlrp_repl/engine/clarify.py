"""The "which one?" dialogue: which scene object a clause's words mean, the question when several fit, its answer.

Grounding reads the words (`Language`), what "it" is (`Antecedent`) and the world (`Workspace`); the clarifier
owns the one piece of state the dialogue has: the command waiting for an answer (`pending`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from nlrp_repl.domain import SDC, Reply
from nlrp_repl.engine.language import Antecedent, Language
from nlrp_repl.engine.workspace import Workspace
from nlrp_repl.lexicon.model import phrase_key

InView = Callable[[], list[Any]]
"""What the cameras see now, as grounding candidates: surveyed on first call, then the same for one clause."""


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
    in_view: tuple[Any, ...]
    """What perception saw when the question was asked (`grounding.Candidate`s)."""
    noun: str
    reply: Any = None
    clause: int = 0
    role: str = "object"


class Clarifier:
    """Names a clause's object and place as scene objects, asks "which one?" when several fit, reads the answer."""

    def __init__(self, language: Language, antecedent: Antecedent, workspace: Workspace) -> None:
        self.language = language
        self.antecedent = antecedent
        self.workspace = workspace
        self.pending: Pending | None = None
        """A command waiting for the answer to "which one?"."""

    def _in_view(self) -> InView:
        """A fresh survey, taken at most once (looking may move the arm: one clause's roles share one look)."""
        lexicon, eyes = self.language.lexicon, self.workspace.eyes
        return functools.cache(lambda: eyes.candidates(lexicon))

    def every_one(self, clauses: list[SDC], start: int) -> list[SDC]:
        """Clauses about "all the blocks" / "both cups", one per such object seen, nearest the hand first."""
        robot, eyes = self.workspace.robot, self.workspace.eyes
        out: list[SDC] = []
        for n, sdc in enumerate(clauses):
            if n < start or "All" not in sdc.attributes or sdc.object is None:
                out.append(sdc)
                continue
            rest = tuple(a for a in sdc.attributes if a != "All")
            kinds = robot.controller.kinds
            place = sdc.place
            fits = [
                c
                for c in eyes.candidates(self.language.lexicon)
                if (c.key == sdc.object or (sdc.object == "Thing" and kinds.get(c.key) == "scene"))
                and c.name != place
                and eyes.kind_of(c.name) != place
            ]
            if not fits:
                out.append(replace(sdc, attributes=rest))  # grounding says there is none
                continue
            tcp = robot.world()["tcp"]["position"]
            fits.sort(key=lambda c: float((c.xy[0] - tcp[0]) ** 2 + (c.xy[1] - tcp[1]) ** 2))
            out.extend(replace(sdc, object=c.name, attributes=rest) for c in fits)
        return out

    def ground(self, sdc: SDC) -> SDC | Pending | str:
        """The clause with its object and place named as scene objects; a question, or why not (a refusal)."""
        in_view = self._in_view()
        for role in ("object", "place", "place_other"):
            key = getattr(sdc, role)
            attributes = sdc.attributes if role == "object" else sdc.place_attributes if role == "place" else ()
            text = {"object": sdc.object_text, "place": sdc.place_text}.get(role) or (key or "").lower()
            known = sdc.object_known if role == "object" else sdc.place_known if role == "place" else True
            if key and not known:
                return self.absent(text, key, in_view).reason
            found = self.which(key, text, attributes, in_view) if key else None
            if isinstance(found, Pending):
                return replace(found, role=role)
            if isinstance(found, Refusal):
                return found.reason
            if found is not None:
                sdc = named(sdc, role, found)
        return sdc

    def which(
        self, key: str, text: str, attributes: tuple[str, ...], in_view: InView
    ) -> str | Pending | Refusal | None:
        """The scene object `key` means; None to leave it as it is (a direction, a robot part, a lone object)."""
        from nlrp_repl.grounding import resolve

        robot, lexicon, it = self.workspace.robot, self.language.lexicon, self.antecedent.name
        kinds = robot.controller.kinds
        if key not in lexicon.category("objects") or kinds.get(key) not in ("scene", "container", "any"):
            return None
        instances = [
            o.key for o in robot.scene.objects if o.of == key or (key == "Thing" and kinds.get(o.key) == "scene")
        ]
        anaphora = {phrase_key(a) for a in lexicon.triggers.anaphora}
        if phrase_key(text) in anaphora and it in instances and "Other" not in attributes:
            return it
        held = robot.holding
        if held in instances and not attributes:
            return held  # "put the cup down": the one in the hand
        if len(instances) == 1 and not attributes:
            return instances[0]
        if not instances and key != "Thing":
            return self.absent(text, key, in_view)
        noun = (
            "object"
            if key == "Thing"
            else key.lower()
            if not text or phrase_key(text) in anaphora
            else text.split()[-1]
        )
        seen = in_view()
        found = resolve(key, noun, attributes, seen, lexicon, it, kinds)
        if found.chosen is not None:
            return found.chosen.name
        if found.question is not None:
            return Pending(question=found.question, matches=found.matches, in_view=tuple(seen), noun=noun)
        return Refusal(found.reason or f"I cannot tell which {noun}")

    def absent(self, text: str, key: str, in_view: InView) -> Refusal:
        """Why a kind the sentence names cannot be acted on here: none is seen (and what is, and how to teach)."""
        from nlrp_repl.answers import words_of
        from nlrp_repl.errors import listing
        from nlrp_repl.nlu.wordnet import related_category

        lexicon = self.language.lexicon
        anaphora = {phrase_key(a) for a in lexicon.triggers.anaphora}
        noun = key.lower() if phrase_key(text) in anaphora else text.split()[-1] if text else key.lower()
        kinds = sorted({c.key for c in in_view()})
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

        lexicon, pending = self.language.lexicon, self.pending
        assert pending is not None
        attributes, kind = answer_attributes(text, lexicon)
        if not attributes and kind is None:
            return None
        if self.language.understands(text, self.antecedent.key):
            return None  # a whole new command: the question is dropped
        matches = [c for c in pending.matches if kind in (None, "Thing", c.key)]
        fits = narrow(matches, attributes, lexicon, self.antecedent.name, pending.in_view)
        reply = pending.reply
        if len(fits) != 1:
            again = resolve(pending.matches[0].key, pending.noun, (), fits or list(pending.matches), lexicon)
            question = again.question or f"Which {pending.noun}?"
            self.pending = replace(
                pending, matches=tuple(fits) if len(fits) > 1 else pending.matches, question=question
            )
            return Reply(text, reply.parse, "asked", question), pending.clause
        clauses = list(reply.parse.clauses)
        clauses[pending.clause] = named(clauses[pending.clause], pending.role, fits[0].name)
        return replace(reply, text=text, parse=replace(reply.parse, clauses=tuple(clauses))), pending.clause
