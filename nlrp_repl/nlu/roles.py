"""Passes 3 and 4, roles: what each clause's words are, and the checks.

Per clause, the event (the root verb when it is a known event, else the first event word found by
scanning: the paper's rule), then objects, places, path and joint; the checks (mandatory roles, units,
anaphora) make anything missing a clear `not_understood`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC, Level, Quantity
from nlrp_repl.errors import listing
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.nlu.mentions import Clause, Mention, State, numbered, trigger_keys
from nlrp_repl.nlu.referents import Referents, Roles
from nlrp_repl.nlu.wordnet import elsewhere

_LINKING_POS = {"DET", "ADJ", "NUM", "PRON", "NOUN", "PROPN", "PART", "X"}
_CONTENT_POS = {"VERB", "NOUN", "PROPN", "ADJ", "X", "INTJ"}


def _event_mention(doc: Any, c: Clause) -> Mention | None:
    candidates = [m for m in c.mentions if m.has("events")]
    if not candidates:
        return None
    found = _root_or_first_event(doc, c, candidates)
    if doc[found.start].lemma_.lower() in _LIGHT_VERBS:  # "go put it on the plate", "come and take it"
        serial = next(
            (m for m in candidates if found.end <= m.start <= found.end + 2 and doc[m.start].pos_ == "VERB"), None
        )
        if serial is not None:
            serial.role, found.role = found.role, ""
            return serial
    return found


def _relative_clause(tok: Any) -> Any:
    """The verb of the relative clause a token belongs to ("that is on the tray"), if any."""
    return next((a for a in tok.ancestors if a.dep_ in ("relcl", "acl") and a.pos_ in ("VERB", "AUX")), None)


_LIGHT_VERBS = {"go", "come", "try"}
"""Verbs that only lead into the real one when another action word follows at once."""


def _root_or_first_event(doc: Any, c: Clause, candidates: list[Mention]) -> Mention:
    for m in candidates:  # the root verb of the clause, when it is a known event
        tok = doc[m.start]
        if tok.pos_ in ("VERB", "AUX") and (tok.dep_ == "ROOT" or not (c.start <= tok.head.i < c.end)):
            m.role = "event:root"
            return m
    unambiguous = [m for m in candidates if all(r[0] in ("events", "trigger") for r in m.readings)]
    for pool in (unambiguous, candidates):
        for m in pool:
            if doc[m.start].pos_ in ("VERB", "AUX"):
                m.role = "event:scan"
                return m
    m = (unambiguous or candidates)[0]
    m.role = "event:scan"
    return m


def _next_mention(c: Clause, m: Mention, doc: Any, gap: int = 3) -> Mention | None:
    """The mention right after m, if only determiners/adjectives (at most `gap` tokens) lie between."""
    later = [x for x in c.mentions if x.start >= m.end and x.role == ""]
    starts = {x.start for x in later if x.has("objects")}
    describing = [
        x
        for x in later
        if (x.has("attributes") and not x.has("objects") and not x.has("regions"))
        or (x.has("directions") and x.end in starts)  # "in the right bowl": a side telling which bowl
        or (x.has("number") and x.end in starts)  # "between the two bowls": a count
    ]
    while later:
        nxt = min(later, key=lambda x: x.start)
        between = [doc[k] for k in range(m.end, nxt.start)]
        if len(between) > gap or any(t.pos_ not in _LINKING_POS for t in between):
            return None
        if nxt not in describing:
            return nxt
        later.remove(nxt)  # "in the green bowl": the colour describes the object after it
        gap += nxt.end - nxt.start
    return None


def _unknown_noun(doc: Any, c: Clause, after: int, taken: set[int]) -> Any:
    for k in range(after, c.end):
        tok = doc[k]
        if k not in taken and tok.pos_ in ("NOUN", "PROPN", "X") and tok.is_alpha:
            return tok
    return None


class RoleFiller(Referents):
    """Fills one clause's SDC from its mentions (pass 3) and checks it (pass 4)."""

    def __init__(self, doc: Any, lexicon: Lexicon, state: State) -> None:
        self.doc, self.lex, self.state = doc, lexicon, state
        self.extra: list[SDC] = []
        """Clauses for further conjoined objects ("grab the bear and the bottle")."""
        self.unknown_word: str | None = None
        self._joint_text = ""
        self.negated: list[str] = []
        """Clauses dropped as prohibitions ("don't touch the bottle")."""
        self._recent: list[str] = []
        self._absolute = False
        self._place_other: str | None = None
        self._sides: list[str] = []

    def fill(self, c: Clause, recent: list[str]) -> SDC | None:
        """The clause's SDC, or None (a problem recorded in the state, or a prohibition dropped)."""
        doc, lex, st = self.doc, self.lex, self.state
        ev_m = _event_mention(doc, c)
        inherited = ev_m is None and c.inherit_event is not None
        if ev_m is None and c.inherit_event is not None:
            ev_m = c.inherit_event
        if ev_m is None:
            ev_m = self._bare_event(c)
        if ev_m is None:
            self._no_event(c)
            return None
        self._recent, self._absolute, self._place_other, self._sides = recent, False, None, []
        if not inherited and ev_m.role != "event:bare":
            negation = self._negation(c, ev_m)
            if negation is not None:
                self.negated.append(doc[c.start : c.end].text.strip(" ,."))
                st.note(negation, "negation", f"'{negation}' forbids '{ev_m.text}': this clause is not carried out")
                return None
            self._prefer_event(c, ev_m)
        event = ev_m.key("events")
        entry = lex.entry("events", event)
        previous_object = self._antecedent(recent, entry)
        if ev_m.role == "event:bare":
            st.note("", "event", f"{event}: no verb, but a direction — the lexicon's event for bare directions")
        elif inherited:
            st.note(ev_m.text, "event", f"{event}: no verb here, so the previous clause's event carries on")
        elif ev_m.role == "event:root":
            st.note(ev_m.text, "event", f"{event}: the root verb '{doc[ev_m.start].text}' is a {event} word")
        else:
            st.note(ev_m.text, "event", f"{event}: found by scanning the clause for a known action word")
        taken = set(range(ev_m.start, ev_m.end)) if ev_m.role.startswith("event") else set()
        implied = entry.get("implies") or {}
        implied_place = next((p for w, p in implied.items() if phrase_key(w) == phrase_key(ev_m.text)), None)
        if implied_place is None and not inherited:
            lemma = doc[ev_m.start].lemma_.lower()
            implied_place = next((p for w, p in implied.items() if phrase_key(w) == (lemma,)), None)

        roles = self._scan(c, ev_m, entry, previous_object)
        objects, place, direction, path, bare_numbers = (
            roles.objects,
            roles.place,
            roles.direction,
            roles.path,
            roles.bare_numbers,
        )
        joint: int | None = None
        resolved = self._resolve_object(c, roles)
        if resolved is None:
            return None
        obj_key, obj_text, obj_kind, joint = resolved
        attributes: tuple[str, ...] = ()
        if objects and obj_kind not in ("joint", "robot"):
            attributes, place, direction = self._attributes(c, ev_m, entry, objects[0][0], place, direction)
            attributes = (*attributes, *(s for s in self._sides if s not in attributes))
        is_joint = obj_kind == "joint"
        bare_numbers = [b for b in bare_numbers if not self._names_or_counts(c, b)]
        if bare_numbers and path is None and self._quantity(entry, is_joint) == "angle":
            b = bare_numbers.pop(0)  # a turn by a bare number: angles are said in degrees
            assert b.value is not None
            path = (lex.si(b.value, "deg"), b.text)
            st.note(b.text, "path", f"{b.value:g}°: a number with no unit in a turn is read in degrees")
        if bare_numbers:
            b = bare_numbers[0]
            st.fail(
                f"'{b.text}' has no unit: say e.g. '{b.text} cm', '{b.text} mm' or '{b.text} degrees'",
                [f"{b.text} cm", f"{b.text} degrees"],
            )
            return None
        if obj_key is None and entry.get("default_object"):
            obj_key = entry.get("default_object")
            st.note("", "object", f"{obj_key}: the default object of {event}")
        if obj_kind == "joint" and event not in ("Move", "Rotate"):
            st.note(ev_m.text, "event", f"Move: '{ev_m.text}' a joint moves it")  # "set the wrist to 90 degrees"
            event, entry = "Move", lex.entry("events", "Move")
        level: Level = entry.get("level")
        by_kind = (entry.get("object_levels") or {}).get(obj_kind)
        if by_kind and (by_kind != "task" or place is not None or direction is not None):
            level = by_kind
        # place: direction or relation+object; implied by the verb when absent
        pl_key: str | None = None
        rel: str | None = None
        pl_text: str | None = None
        if place is not None and (direction is None or entry.get("level") != "operational"):
            pl_key, rel, pl_text = (
                place[1],
                place[2],
                self.doc[place[3].start : place[0].end].text if place[3] else place[0].text,
            )
        elif direction is not None:
            pl_key, pl_text = direction[1], direction[0].text
        elif implied_place:
            pl_key, pl_text = implied_place, None
            st.note(ev_m.text, "place", f"{implied_place}: implied by the verb '{ev_m.text}'")
        sdc = SDC(
            event=event,
            level=level,
            object=obj_key,
            object_text=obj_text,
            place=pl_key,
            relation=rel,
            place_text=pl_text,
            path=path[0] if path else None,
            path_text=path[1] if path else None,
            joint=joint,
            attributes=attributes,
            absolute=self._absolute and path is not None and path[0].unit == "deg",
            speed=self._speed(c),
            object_known=obj_key is None or not any(m.unknown for m, _ in objects[:1]),
            place_known=not (place is not None and place[0].unknown),
            place_other=self._place_other if place is not None and place[2] == "Between" else None,
            place_attributes=self._place_attributes(c, place) if pl_key == (place[1] if place else None) else (),
        )
        sdc, entry = self._reinterpret(sdc, entry, c, ev_m)
        sdc = self._defaults(sdc, entry)
        if not self._check(sdc, entry, c, taken | {i for m in c.mentions for i in range(m.start, m.end)}):
            return None
        things = ("scene", "container", "any")
        alike = lambda k: (self._kind(k) in things) == (self._kind(objects[0][1]) in things)  # noqa: E731
        extra_objects = [key for _, key in objects[1:] if alike(key)] if self._conjoined(objects) else []
        self.extra = [replace(sdc, object=k, object_text=m.text) for (m, k) in objects[1:] if k in extra_objects]
        return sdc

    def _scan(self, c: Clause, ev_m: Mention, entry: Any, previous_object: str | None) -> Roles:
        """Walk the clause's mentions after the event: objects, places, paths, and numbers without units."""
        doc, lex, st = self.doc, self.lex, self.state
        event = entry.key
        objects: list[tuple[Mention, str]] = []
        place: tuple[Mention, str, str | None, Mention | None] | None = None  # (mention, key, relation, rel_m)
        direction: tuple[Mention, str] | None = None
        path: tuple[Quantity, str] | None = None
        bare_numbers: list[Mention] = []
        vague_path = False
        topic: Mention | None = None
        described: set[int] = set()
        ms = [m for m in c.mentions if m is not ev_m and m.role == ""]
        k = 0
        while k < len(ms):
            m = ms[k]
            k += 1
            if m.role:
                continue
            tok = doc[m.start]
            before = m.end <= ev_m.start
            aside = before and any(doc[j].is_punct for j in range(m.end, ev_m.start))
            context = m.has("objects") and (m.unknown or aside or self._kind(m.key("objects")) in ("robot", "surface"))
            if before and context:
                m.role = "ignored"  # "robot, grab the cup": who is spoken to; "the wrist is off, turn it"
                st.note(m.text, "ignored", "before the action word, not what it acts on")
                previous_object = m.key("objects")  # the latest thing named: what "it" means now
                if aside and not m.unknown:
                    topic = m  # "the bottle, you put in the box": what it acts on, if nothing after names it
                continue
            if aside and (m.has("vague") or m.has("number") or m.has("directions")):
                m.role = "ignored"
                continue
            if m.has("regions") and place is None:
                m.role = "place"
                place = (m, m.key("regions"), "At", None)
                st.note(m.text, "place", f"{m.key('regions')}: a part of the table")
                continue
            relative = _relative_clause(tok) if m.has("relations") else None
            if relative is not None and c.start <= relative.i < m.start and relative.i not in described:
                described.add(relative.i)  # its first relation describes the noun: "the block that's on the tray"
                m.role = "place-attribute"
                nxt = _next_mention(c, m, doc)
                if nxt is not None and (nxt.has("objects") or ("trigger", "anaphora") in nxt.readings):
                    nxt.role = "place-attribute"  # "... that has a spoon in it": 'it' is that noun
                continue
            if m.has("relations") and m.end < len(doc) and doc[m.end].lower_ in ("me", "us"):
                m.role = "ignored"  # "give to me the book": to whom, not where
                continue
            if m.has("relations") or (m.has("directions") and (m.has("relations"))):
                nxt = _next_mention(c, m, doc)
                if nxt is not None and nxt.has("regions") and place is None:
                    nxt.role, m.role = "place", "relation"
                    place = (nxt, nxt.key("regions"), m.key("relations"), m)
                    st.note(doc[m.start : nxt.end].text, "place", f"{nxt.key('regions')}: a part of the table")
                    continue
                if (
                    nxt is not None and nxt.has("number") and m.key("relations") == "To"
                    if m.has("relations")
                    else False
                ):
                    m.role = "relation"
                    self._absolute = True
                    st.note(m.text, "path", f"'{m.text}' before an amount: a target, not a step")
                    continue
                if nxt is not None and (nxt.has("objects") or ("trigger", "anaphora") in nxt.readings):
                    relation_key = m.key("relations")
                    nxt.role = "place"
                    m.role = "relation"
                    for x in c.mentions:
                        if m.end <= x.start < nxt.start and x.role == "":
                            x.role = "place-attribute"  # "from the left bowl": tells which bowl, not which block
                    place_key = (
                        self._place_antecedent(nxt, objects)
                        if ("trigger", "anaphora") in nxt.readings and objects
                        else self._object_key(nxt, previous_object, objects)
                    )
                    if place_key is not None and place is None:
                        place = (nxt, place_key, relation_key, m)
                        st.note(
                            doc[m.start : nxt.end].text,
                            "place",
                            f"{place_key} with relation {relation_key}: '{m.text}' is followed by an object",
                        )
                        if relation_key == "Between":
                            self._between(c, nxt)
                    continue
                if nxt is not None and nxt.has("directions") and not m.has("directions"):
                    m.role = "relation"
                    continue  # "towards the left": the direction carries the meaning
                if not m.has("directions"):
                    needs_place = "place" in (entry.get("needs") or ())
                    inside = m.key("relations") in ("In", "On") and place is None and needs_place
                    key = self._place_antecedent(m, objects, quiet=True) if inside else None
                    if key is not None:  # "open the drawer, put the pencil inside"
                        m.role = "place"
                        place = (m, key, m.key("relations"), None)
                        continue
                    st.note(m.text, "ignored", f"relation word '{m.text}' with no object after it")
                    m.role = "ignored"
                    continue
            if m.has("number"):
                unit_m = _next_mention(c, m, doc, gap=0)
                if unit_m is not None and unit_m.has("units"):
                    unit = lex.entry("units", unit_m.key("units"))
                    assert m.value is not None
                    q = lex.si(m.value, unit.key)
                    unit_m.role = m.role = "path"
                    if path is None or vague_path:  # a stated amount beats "a little" said before it
                        path, vague_path = (q, doc[m.start : unit_m.end].text), False
                        st.note(path[1], "path", f"{q}: a number followed by the unit '{unit_m.text}' ({unit.key})")
                    continue
                bare_numbers.append(m)
                continue
            if m.has("vague"):
                m.role = "path"
                if path is None:
                    path, vague_path = (self._vague(entry, objects), m.text), True
                    st.note(m.text, "path", f"{path[0]}: '{m.text}' is a vague amount, the lexicon's small step")
                continue
            if ("trigger", "anaphora") in m.readings and tok.lower_ in ("there", "here") and not m.has("objects"):
                m.role = "place"  # "put it there": the place named before
                key = self._place_antecedent(m, objects) if place is None else None
                if key is not None:
                    relation = "To" if event == "Move" else "In" if self._kind(key) == "container" else "On"
                    place = (m, key, relation, None)
                continue
            if m.has("objects") or ("trigger", "anaphora") in m.readings:
                if tok.pos_ == "VERB" and m.has("events") and not m.has("objects"):
                    continue
                key = self._object_key(m, previous_object, objects, held_ok=event in ("Place", "Open"))
                if key is None:
                    continue
                m.role = "object"
                objects.append((m, key))
                head = doc[m.end - 1]
                if m.has("objects"):
                    st.note(
                        m.text,
                        "object",
                        f"{key}: an object word, {head.dep_} of '{head.head.text}' ({head.pos_})",
                    )
                continue
            if m.has("directions"):
                if (
                    tok.dep_ == "prt"
                    and tok.head.i == ev_m.start
                    and "place" not in (entry.get("needs") or ())
                    and event != "Move"
                ):
                    m.role = "ignored"
                    st.note(m.text, "ignored", f"particle of '{ev_m.text}'")
                    continue
                noun_next = any(x.start == m.end and x.has("objects") for x in c.mentions)
                if noun_next and m.start > ev_m.start:
                    m.role = "attribute"  # "the leftmost can", "the nearest domino": which one, not which way
                    self._sides.append(m.key("directions"))
                    st.note(m.text, "attribute", f"{m.key('directions')}: tells which one (the one furthest that way)")
                    continue
                m.role = "place"
                if direction is None:
                    direction = (m, m.key("directions"))
                    st.note(m.text, "place", f"{direction[1]}: a direction word ({tok.pos_}, {tok.dep_})")
                continue
            if m.has("events"):
                m.role = "ignored"
                st.note(m.text, "ignored", f"a second action word; the clause's event is already {event}")
        if not objects and topic is not None and entry.get("level") == "task":
            topic.role = "object"
            objects.append((topic, topic.key("objects")))
        return Roles(objects, place, direction, path, bare_numbers)

    def _quantity(self, entry: Any, joint_level: bool) -> str:
        """Length or angle: joints turn, and so does an event whose defaults are angles only (Rotate)."""
        defaults = entry.get("default_path") or {}
        return "angle" if joint_level or ("angle" in defaults and "length" not in defaults) else "length"

    def _vague(self, entry: Any, objects: list[tuple[Mention, str]]) -> Quantity:
        key = objects[0][1] if objects else ""
        is_joint = key in self.lex.category("objects") and self.lex.entry("objects", key).get("kind") == "joint"
        amount = self.lex.vague[self._quantity(entry, is_joint)]
        return self.lex.si(amount["value"], amount["unit"])

    def _defaults(self, sdc: SDC, entry: Any) -> SDC:
        defaults = entry.get("default_path") or {}
        if sdc.path is not None or sdc.level not in ("operational", "joint") or not defaults:
            return sdc
        quantity = self._quantity(entry, sdc.level == "joint")
        if quantity not in defaults:
            return sdc
        q = self.lex.si(defaults[quantity]["value"], defaults[quantity]["unit"])
        self.state.note("", "path", f"{q}: no amount given, the default of {sdc.event}")
        return replace(sdc, path=q, defaults=(*sdc.defaults, "path"))

    def _check(self, sdc: SDC, entry: Any, c: Clause, taken: set[int]) -> bool:
        needs = entry.get("needs") or ()
        st, lex = self.state, self.lex
        key, known = (sdc.object, sdc.object_known) if sdc.event == "Reach" else (sdc.place, sdc.place_known)
        kind = elsewhere(key.lower()) if key is not None and not known else None
        if kind is not None:  # "go to the kitchen": a word the lexicon lacks, and no table holds a room
            st.fail(f"the {str(key).lower()} is {kind}: I am an arm fixed to this table and reach only what is on it")
            return False
        if "object" in needs and sdc.object is None:
            st.fail(f"{sdc.event} needs an object: which one? e.g. '{self._example(sdc.event)}'")
            return False
        if "place" in needs and sdc.place is None:
            tok = _unknown_noun(self.doc, c, c.start, taken)
            places = listing(lex.category("relations"))
            what = f"'{tok.text}' is not a place I know; " if tok is not None else ""
            st.fail(
                f"{what}{sdc.event} needs a place: where to? e.g. 'in the box', 'on the book' (relations: {places})"
            )
            return False
        if "direction_or_joint" in needs and sdc.place is None and sdc.joint is None:
            dirs = listing(lex.category("directions"))
            st.fail(f"{sdc.event} needs a direction: which way? e.g. 'forward 10 cm' ({dirs})", ["move forward 10 cm"])
            return False
        return True

    def _example(self, event: str) -> str:
        words = self.lex.entry("events", event).words
        return f"{words[0] if words else event.lower()} the cup"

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
        """Give a clause like "up a bit" (a direction, no verb, no unknown word) the bare event."""
        # a clause with a direction, no verb and no unknown word gets the bare event."""
        direction = next((m for m in c.mentions if m.has("directions")), None)
        joint = next((m for m in c.mentions if m.has("objects") and numbered(self.lex, m)), None)
        if direction is None and joint is not None and any(m.has("number") for m in c.mentions):
            direction = joint  # "joint 6 to minus 90 degrees"
        if direction is None or self._candidate_verb(c) is not None:
            return None
        bare = next((k for k, e in self.lex.category("events").items() if e.get("bare")), None)
        if bare is None:
            return None
        return Mention(direction.start, direction.start, (("events", bare),), "", role="event:bare")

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
