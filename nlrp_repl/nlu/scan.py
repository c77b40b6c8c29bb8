"""Pass 3's walk over one clause: after its event word, what each mention is — object, place, path or aside.

A mixin of the role filler (over the referents): each mention goes to the first handler that takes
it, in the order of `Scan.HANDLERS`; a handler that takes a mention gives it a role, and may give roles
to the mentions after it ("in the box": the relation and its object).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from nlrp_repl.domain import Quantity
from nlrp_repl.nlu.amounts import Amounts, measures_the_arm, unknown_unit
from nlrp_repl.nlu.mentions import Clause, Mention
from nlrp_repl.nlu.referents import Referents, Roles

_LINKING_POS = {"DET", "ADJ", "NUM", "PRON", "NOUN", "PROPN", "PART", "X", "CCONJ"}


def next_mention(c: Clause, m: Mention, doc: Any, gap: int = 3) -> Mention | None:
    """The mention right after m, if only determiners/adjectives (at most `gap` tokens) lie between."""
    back = getattr(doc, "taken_back", ())
    later = [x for x in c.mentions if x.start >= m.end and x.role == "" and x.start not in back]
    starts = {x.start for x in later if x.has("objects")}
    describing = [
        x
        for x in later
        if (x.has("attributes") and not x.has("objects") and not x.has("regions"))
        or (x.has("directions") and x.end in starts)  # "in the right bowl": a side telling which bowl
        or (x.has("number") and x.end in starts)  # "between the two bowls": a count
        or (x.has("regions") and x.end in starts)  # "on the middle peg": which peg
    ]
    describing += [  # "between the red and blue bowls": a list of describing words
        x for x in later if x.readings == (("trigger", "split"),) and any(y.start == x.end for y in describing)
    ]
    while later:
        nxt = min(later, key=lambda x: x.start)
        between = [doc[k] for k in range(m.end, nxt.start) if k not in back]
        if len(between) > gap or any(t.pos_ not in _LINKING_POS and t.dep_ != "amod" for t in between):
            return None
        if nxt not in describing:
            return nxt
        later.remove(nxt)  # "in the green bowl": the colour describes the object after it
        gap += nxt.end - nxt.start
    return None


_MOTION = ("into", "onto", "in to", "on to")


def _goal_after(first: Mention, then: Mention) -> bool:
    """Whether a relation of motion ("into") follows one of rest ("on"): the first told where the thing is."""
    resting = first.key("relations") not in ("From", "To")  # "from the bin into the box" goes from one to the other
    return then.text.lower() in _MOTION and first.text.lower() not in _MOTION and resting


def _relative_clause(tok: Any) -> Any:
    """The verb of the relative clause a token belongs to ("that is on the tray"), if any."""
    return next((a for a in tok.ancestors if a.dep_ in ("relcl", "acl") and a.pos_ in ("VERB", "AUX")), None)


def _copula(tok: Any) -> Any:
    """The "is" a relation word depends on when it tells where a thing is ("the mug is in the drawer"), if any.

    So too after "it", "this" or "that" opening the sentence: "it's on the table, put it in the box".
    """
    head = tok.head
    pointed = head.dep_ == "ROOT" and any(ch.lower_ in ("it", "this", "that", "they") for ch in head.children)
    thing = pointed or any(ch.dep_ == "nsubj" and ch.pos_ in ("NOUN", "PROPN") for ch in head.children)
    told = not any(ch.dep_ == "mark" for ch in head.children)  # not "move the phone so it's left of the book"
    return head if head.lemma_ == "be" and thing and told else None


def _named_after(doc: Any, c: Clause, there: Mention) -> bool:
    """Whether the place "there" points at is named right after it ("over there to the back right corner").

    Right after: at most a comma, "to" or "the" between, so no negation ("put it there, not on the plate").
    """
    after = next((x for x in c.mentions if x.start >= there.end), None)
    if after is None or not any(after.has(k) for k in ("relations", "regions", "directions")):
        return False
    return all(doc[k].lower_ in (",", "to", "the") for k in range(there.end, after.start))


def _anaphora(m: Mention) -> bool:
    return ("trigger", "anaphora") in m.readings


@dataclass
class Scan:
    """What the walk over one clause has found so far."""

    c: Clause
    ev_m: Mention
    entry: Any
    previous_object: str | None
    """The latest thing named: what "it" means now."""
    objects: list[tuple[Mention, str]] = field(default_factory=list)
    place: tuple[Mention, str, str | None, Mention | None] | None = None
    direction: tuple[Mention, str] | None = None
    path: tuple[Quantity, str] | None = None
    bare_numbers: list[Mention] = field(default_factory=list)
    vague_path: bool = False
    topic: Mention | None = None
    """A thing set before the action with a comma ("the bottle, you put in the box")."""
    described: set[int] = field(default_factory=set)
    """Relative clauses whose first relation already described a noun."""


class Scanning(Amounts, Referents):
    """The walk (see the module docstring)."""

    _absolute: bool
    _sides: list[str]

    def _scan(self, c: Clause, ev_m: Mention, entry: Any, previous_object: str | None) -> Roles:
        """Walk the clause's mentions after the event: objects, places, paths, and numbers without units."""
        s = Scan(c, ev_m, entry, previous_object)
        handlers = (
            self._before_event,
            self._region,
            self._relative,
            self._to_whom,
            self._relation,
            self._amount,
            self._vague_amount,
            self._there,
            self._thing,
            self._direction,
            self._second_event,
        )
        for m in [m for m in c.mentions if m is not ev_m and m.role == ""]:
            if not m.role:
                any(handle(m, s) for handle in handlers)
        if not s.objects and s.topic is not None and entry.get("level") == "task":
            s.topic.role = "object"
            s.objects.append((s.topic, s.topic.key("objects")))
        return Roles(s.objects, s.place, s.direction, s.path, s.bare_numbers)

    def _before_event(self, m: Mention, s: Scan) -> bool:
        """A thing or amount before the action word: who is spoken to, a topic, an aside."""
        doc, ev_m = self.doc, s.ev_m
        before = m.end <= ev_m.start
        aside = before and any(doc[j].is_punct for j in range(m.end, ev_m.start))
        context = m.has("objects") and (m.unknown or aside or self._kind(m.key("objects")) in ("robot", "surface"))
        if before and context:
            m.role = "ignored"  # "robot, grab the cup": who is spoken to; "the wrist is off, turn it"
            self.state.note(m.text, "ignored", "before the action word, not what it acts on")
            s.previous_object = m.key("objects")
            if aside and not m.unknown:
                s.topic = m  # "the bottle, you put in the box": what it acts on, if nothing after names it
            return True
        if aside and (m.has("vague") or m.has("number") or m.has("directions")):
            m.role = "ignored"
            return True
        return False

    def _region(self, m: Mention, s: Scan) -> bool:
        if not m.has("regions") or s.place is not None:
            return False
        m.role = "place"
        s.place = (m, m.key("regions"), "At", None)
        self.state.note(m.text, "place", f"{m.key('regions')}: a part of the table")
        return True

    def _relative(self, m: Mention, s: Scan) -> bool:
        """The first relation of a relative clause describes the noun: "the block that's on the tray".

        So does one after "is": "the mug is in the drawer, take it out" (where it is, not where to put it).
        """
        tok = self.doc[m.start]
        relative = (_relative_clause(tok) or _copula(tok)) if m.has("relations") else None
        if relative is None or not (s.c.start <= relative.i < m.start) or relative.i in s.described:
            return False
        if s.ev_m.start <= relative.i < s.ev_m.end:
            return False  # "take red block put in box": the clause's own verb, parsed as describing the block
        s.described.add(relative.i)
        m.role = "place-attribute"
        nxt = next_mention(s.c, m, self.doc)
        if nxt is not None and (nxt.has("objects") or _anaphora(nxt)):
            nxt.role = "place-attribute"  # "... that has a spoon in it": 'it' is that noun
        return True

    def _to_whom(self, m: Mention, s: Scan) -> bool:
        doc = self.doc
        if m.has("relations") and m.end < len(doc) and doc[m.end].lower_ in ("me", "us"):
            m.role = "ignored"  # "give to me the book": to whom, not where
            return True
        return False

    def _relation(self, m: Mention, s: Scan) -> bool:
        """A relation word and what follows it: a part of the table, an amount's target, an object, a direction."""
        if not m.has("relations"):
            return False
        doc, st = self.doc, self.state
        nxt = next_mention(s.c, m, doc)
        if nxt is not None and nxt.has("regions") and s.place is None:
            nxt.role, m.role = "place", "relation"
            s.place = (nxt, nxt.key("regions"), m.key("relations"), m)
            st.note(doc[m.start : nxt.end].text, "place", f"{nxt.key('regions')}: a part of the table")
            return True
        if nxt is not None and nxt.has("number") and m.key("relations") == "To":
            m.role = "relation"
            self._absolute = True
            st.note(m.text, "path", f"'{m.text}' before an amount: a target, not a step")
            return True
        deictic = nxt is not None and _anaphora(nxt) and doc[nxt.start].lower_ in ("there", "here")
        if nxt is not None and deictic and _named_after(doc, s.c, nxt):
            m.role = nxt.role = "ignored"  # "bring the cup over there to the back right corner": it is named
            st.note(doc[m.start : nxt.end].text, "ignored", f"'{nxt.text}' points at the place named after it")
            return True
        if nxt is not None and (nxt.has("objects") or _anaphora(nxt)):
            self._related_object(m, nxt, s)
            return True
        if nxt is not None and nxt.has("directions") and not m.has("directions"):
            m.role = "relation"
            return True  # "towards the left": the direction carries the meaning
        if m.has("directions"):
            return False  # "back": a direction after all
        needs_place = "place" in (s.entry.get("needs") or ())
        inside = m.key("relations") in ("In", "On") and s.place is None and needs_place
        key = self._place_antecedent(m, s.objects, quiet=True) if inside else None
        if key is not None:  # "open the drawer, put the pencil inside"
            m.role = "place"
            s.place = (m, key, m.key("relations"), None)
            return True
        st.note(m.text, "ignored", f"relation word '{m.text}' with no object after it")
        m.role = "ignored"
        return True

    def _related_object(self, m: Mention, nxt: Mention, s: Scan) -> None:
        """The object after a relation word is the place ("in the box"); words between describe it."""
        relation_key = m.key("relations")
        counted = next((x for x in s.c.mentions if x.has("number") and x.end == nxt.start), None)
        if counted is not None and nxt.unknown and measures_the_arm(self.doc, self.lex, s.c, counted):
            unknown_unit(self.state, counted, nxt)  # "turn joint 4 by 2 notches"
            return
        nxt.role, m.role = "place", "relation"
        for x in s.c.mentions:
            if m.end <= x.start < nxt.start and x.role == "":
                x.role = "place-attribute"  # "from the left bowl": tells which bowl, not which block
        place_key = (
            self._place_antecedent(nxt, s.objects)
            if _anaphora(nxt) and s.objects
            else self._object_key(nxt, s.previous_object, s.objects)
        )
        if place_key is not None and s.place is not None and s.place[3] is not None and _goal_after(s.place[3], m):
            where = self.doc[s.place[3].start : s.place[0].end].text  # "the block on top of the stack into the tray"
            self.state.note(where, "ignored", f"where the thing is now; '{m.text}' says where it goes")
            s.place = None
        if place_key is None or s.place is not None:
            return
        s.place = (nxt, place_key, relation_key, m)
        self.state.note(
            self.doc[m.start : nxt.end].text,
            "place",
            f"{place_key} with relation {relation_key}: '{m.text}' is followed by an object",
        )
        if relation_key == "Between":
            self._between(s.c, nxt)

    def _there(self, m: Mention, s: Scan) -> bool:
        """There or here ("put it there"): the place named before.

        None when it points at a place named right after it ("over there to the corner").
        """
        if not (_anaphora(m) and self.doc[m.start].lower_ in ("there", "here") and not m.has("objects")):
            return False
        if self.doc[m.start].lower_ == "there" and _named_after(self.doc, s.c, m):
            m.role = "ignored"  # "bring the cup over there to the back right corner": the place is named
            self.state.note(m.text, "ignored", "'there' points at the place named after it")
            return True
        m.role = "place"
        key = self._place_antecedent(m, s.objects) if s.place is None else None
        if key is not None:
            event = s.entry.key
            relation = "To" if event == "Move" else "In" if self._kind(key) == "container" else "On"
            s.place = (m, key, relation, None)
        return True

    def _thing(self, m: Mention, s: Scan) -> bool:
        """An object word or "it": what the clause acts on."""
        if not (m.has("objects") or _anaphora(m)):
            return False
        tok = self.doc[m.start]
        if tok.pos_ == "VERB" and m.has("events") and not m.has("objects"):
            return True
        e = s.entry
        if _anaphora(m) and e.get("level") == "action" and not (e.get("acts_on") or e.get("default_object")):
            m.role = "ignored"  # "stop it", "stop that": a stop acts on nothing
            self.state.note(m.text, "ignored", f"{e.key} acts on nothing: '{m.text}' names no object")
            return True
        key = self._object_key(m, s.previous_object, s.objects, held_ok=s.entry.key in ("Place", "Open"))
        if key is None:
            return True
        m.role = "object"
        s.objects.append((m, key))
        head = self.doc[m.end - 1]
        if m.has("objects"):
            self.state.note(m.text, "object", f"{key}: an object word, {head.dep_} of '{head.head.text}' ({head.pos_})")
        return True

    def _direction(self, m: Mention, s: Scan) -> bool:
        """A direction word: which way, or (before an object word) which one."""
        if not m.has("directions"):
            return False
        if m.role == "ignored":
            return True  # "furthest away": set aside with its superlative
        tok, ev_m, st = self.doc[m.start], s.ev_m, self.state
        needs = s.entry.get("needs") or ()
        if tok.lower_ == "back" and any(x.start == m.end and x.has("directions") for x in s.c.mentions):
            m.role = "ignored"  # "put it back down": again, not backwards
            st.note(m.text, "ignored", "'back' before another direction means again")
            return True
        if (
            tok.dep_ == "prt"
            and tok.head.i == ev_m.start
            and "place" not in needs
            and s.entry.key not in ("Move", "Push")  # "nudge the bottle back an inch": the particle is the way
        ):
            m.role = "ignored"
            st.note(m.text, "ignored", f"particle of '{ev_m.text}'")
            return True
        if tok.lower_ == "away" and s.entry.key == "Place" and tok.dep_ in ("prt", "advmod"):
            m.role = "ignored"  # "put the toys away": put them where they belong (which is to be said), not forward
            st.note(m.text, "ignored", "'put ... away' says to store it, not which way")
            return True
        noun_next = any(x.start == m.end and x.has("objects") for x in s.c.mentions)
        if noun_next and m.start > ev_m.start:
            m.role = "attribute"  # "the leftmost can", "the nearest domino": which one, not which way
            self._sides.append(m.key("directions"))
            st.note(m.text, "attribute", f"{m.key('directions')}: tells which one (the one furthest that way)")
            return True
        if self._side_of_thing(m, s):
            m.role = "attribute"  # "push the cup on the right to the left": which cup, then which way
            self._sides.append(m.key("directions"))
            st.note(m.text, "attribute", f"{m.key('directions')}: tells which one; another word says which way")
            return True
        m.role = "place"
        if s.direction is None:
            s.direction = (m, m.key("directions"))
            st.note(m.text, "place", f"{s.direction[1]}: a direction word ({tok.pos_}, {tok.dep_})")
        return True

    def _side_of_thing(self, m: Mention, s: Scan) -> bool:
        """Whether "on the right" after a thing tells which one, because a later direction says the way."""
        doc = self.doc
        before = [doc[k].lower_ for k in range(max(s.c.start, m.start - 2), m.start)]
        on_the = before[-2:] in (["on", "the"], ["at", "the"]) or before[-1:] in (["on"], ["at"])
        after_thing = any(x.end <= m.start and x.has("objects") and x.start > s.ev_m.start for x in s.c.mentions)
        later = [x for x in s.c.mentions if x.start >= m.end and x.has("directions")]
        tok = doc[m.start]
        superlative = tok.tag_ == "JJS" or tok.lower_.endswith("most")  # "the block closest to you", "furthest"
        if superlative and after_thing and later:
            beside = doc[m.end].lower_ if m.end < len(doc) else ""
            for x in later[:1] if beside in ("away", "off", "out") else []:
                x.role = "ignored"  # "the box that's furthest away towards me": "away" is of "furthest"
            return len(later) > (beside in ("away", "off", "out"))
        return on_the and after_thing and bool(later)

    def _second_event(self, m: Mention, s: Scan) -> bool:
        if not m.has("events"):
            return False
        m.role = "ignored"
        self.state.note(m.text, "ignored", f"a second action word; the clause's event is already {s.entry.key}")
        return True
