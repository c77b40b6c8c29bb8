"""The event of a clause without a known action word, or why it has none.

A direction's ("up a bit"), a put's ("cup -> box", "the cup goes on the plate"), a wish's ("I want the
cup"); else the word that may be an action the lexicon lacks.  A mixin of the role filler (through
`Readings`): it shares the filler's doc, lexicon and state.
"""

from __future__ import annotations

from typing import Any

from nlrp_repl.errors import listing
from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon
from nlrp_repl.nlu.clauses import bare_put
from nlrp_repl.nlu.mentions import Clause, Mention, State, kind_of, numbered, trigger_keys

_CONTENT_POS = {"VERB", "NOUN", "PROPN", "ADJ", "X", "INTJ"}
_WISHES = ("want", "need", "like")
"""What the speaker wants: "I want the cup", "we need the scissors", "I'd like the bear in the box"."""


class Verbless:
    """Events of clauses with no action word of the lexicon (see the module docstring)."""

    doc: Any
    lex: Lexicon
    state: State
    unknown_word: str | None

    def _candidate_verb(self, c: Clause) -> Any:
        """The first content word of a clause that the lexicon does not know (the likely verb)."""
        doc, lex = self.doc, self.lex
        fillers = trigger_keys(lex.triggers, "filler")
        taken = {i for m in c.mentions for i in range(m.start, m.end)}
        for k in range(c.start, c.end):
            tok = doc[k]
            if k in taken or (tok.lower_,) in fillers or not tok.is_alpha:
                continue
            if tok.pos_ in _CONTENT_POS:
                return tok
        return None

    def _bare_event(self, c: Clause) -> Mention | None:
        """The event of a clause with no action word: a wish's, a direction's ("up a bit"), or a put's.

        A wish or a belonging (`_wished`) has a verb the lexicon lacks; the others have no unknown word. A
        thing, a relation and another thing ("cup -> box", "pen next to notebook") say where to put it; a
        sentence with a subject ("I'll be back after lunch") has no bare event.
        """
        wished = self._wished(c)
        if wished is not None or self._candidate_verb(c) is not None:
            return wished
        if any(t.dep_ in ("nsubj", "expl") for t in self.doc[c.start : c.end]):
            return None  # "I'll be back after lunch": a sentence with its subject tells, no bare "back"
        direction = next((m for m in c.mentions if m.has("directions")), None)
        joint = next((m for m in c.mentions if m.has("objects") and numbered(self.lex, m)), None)
        if direction is None and joint is not None and any(m.has("number") for m in c.mentions):
            direction = joint  # "joint 6 to minus 90 degrees"
        events = self.lex.category("events")
        if direction is not None:
            event = next((k for k, e in events.items() if e.get("bare")), None)
        elif bare_put(self.doc, c):
            event = next((k for k, e in events.items() if "place" in (e.get("needs") or ())), None)
        else:
            return None
        start = (direction or c.mentions[0]).start
        return None if event is None else Mention(start, start, (("events", event),), "", role="event:bare")

    def _wished(self, c: Clause) -> Mention | None:
        """The event of "I want the cup" (a hand-over) or "I'd like the bear in the box" (a put), else None.

        The speaker's wish for a thing the lexicon knows, not negated ("I don't need the cup" asks nothing);
        or where a thing belongs ("the cup goes on the plate").
        """
        verb = self._candidate_verb(c)
        if verb is None or any(ch.dep_ == "neg" for ch in verb.children):
            return None
        if verb.lemma_.lower() in ("go", "belong"):
            return self._belongs(c, verb)
        if verb.lemma_.lower() not in _WISHES:
            return None
        if not any(ch.dep_ == "nsubj" and ch.lower_ in ("i", "we") for ch in verb.children):
            return None
        if verb.lemma_.lower() == "like" and not any(ch.lower_ in ("would", "'d", "should") for ch in verb.children):
            return None  # "I like the cup" says what someone likes
        thing = next((m for m in c.mentions if m.start > verb.i and m.has("objects") and not m.unknown), None)
        head = self.doc[thing.end - 1] if thing is not None else None
        wanted = head is not None and (  # the thing wanted, not "I want to know where the cup is"
            (head.dep_ in ("dobj", "ccomp") and head.head.i == verb.i)  # "I want the bear in the box" (a ccomp)
            or (head.head.lower_ == "please" and head.head.head.i == verb.i)  # "I need the scissors please"
        )
        if thing is None or not wanted:
            return None
        if kind_of(self.lex, thing.key("objects")) in ROBOT_KINDS:
            return None
        where = any(m.start >= thing.end and (m.has("relations") or m.has("regions")) for m in c.mentions)
        event = "Place" if where else "Give"
        return Mention(verb.i, verb.i + 1, (("events", event),), verb.text, role="event:bare")

    def _belongs(self, c: Clause, verb: Any) -> Mention | None:
        """A put said as where a thing belongs: "the cup goes on the plate", "the fork belongs in the drawer"."""
        subject = next((ch for ch in verb.children if ch.dep_ == "nsubj"), None)
        thing = next((m for m in c.mentions if subject is not None and m.start <= subject.i < m.end), None)
        if thing is None or not thing.has("objects") or kind_of(self.lex, thing.key("objects")) in ROBOT_KINDS:
            return None
        if not any(m.start > verb.i and m.has("relations") for m in c.mentions):
            return None
        return Mention(verb.i, verb.i + 1, (("events", "Place"),), verb.text, role="event:bare")

    def _no_event(self, c: Clause) -> None:
        candidate = self._candidate_verb(c)
        actions = listing(self.lex.category("events"))
        if candidate is None:
            words = self.doc[c.start : c.end].text.strip()
            self.state.fail(
                f"no action word in '{words}'; known actions: {actions}"
                if words
                else "nothing to do: the command is empty; try e.g. 'move forward 10 cm'",
                ["move forward 10 cm", "grab the teddy bear"],
            )
            return
        self.state.fail(f"'{candidate.text}' is not an action I know; known actions: {actions}")
        self.unknown_word = candidate.lower_
