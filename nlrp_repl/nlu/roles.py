"""Passes 3 and 4, roles: what each clause's words are, and the checks.

Per clause, the event (the root verb when it is a known event, else the first event word found by
scanning: the paper's rule), then objects, places, path and joint; the checks (mandatory roles, units,
anaphora) make anything missing a clear `not_understood`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC, Level, Quantity
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.nlu.amounts import quantity_of
from nlrp_repl.nlu.checks import Checks
from nlrp_repl.nlu.goals import goal, hint
from nlrp_repl.nlu.mentions import Clause, Mention, State
from nlrp_repl.nlu.prohibitions import forbidding
from nlrp_repl.nlu.scan import Scanning
from nlrp_repl.nlu.tagging import stated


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


_LIGHT_VERBS = {"go", "come", "try"}
"""Verbs that only lead into the real one when another action word follows at once."""


def _told(doc: Any, lexicon: Lexicon, c: Clause) -> Any:
    """The action word of a clause that tells what was done, not what to do ("my kid put it there"), else None."""
    for tok in doc[c.start : c.end]:
        keys = ((tok.lower_,), (tok.lemma_.lower(),))
        if (
            tok.pos_ == "VERB"
            and stated(tok)
            and any(cat == "events" for k in keys for cat, _ in lexicon.index.get(k, ()))
        ):
            return tok
    return None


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


class RoleFiller(Checks, Scanning):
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
        self._last: SDC | None = None
        """The SDC of the clause before ("..., then another 1 cm" carries on its way, its joint)."""
        self._last_length_unit: str | None = None
        """The length unit of the last amount said in this sentence ("... then forward five" reads it)."""

    def fill(self, c: Clause, recent: list[str]) -> SDC | None:
        """The clause's SDC, or None (a problem recorded in the state, or a prohibition dropped)."""
        found = self._event_of(c, recent)
        if found is None:
            return None
        ev_m, inherited = found
        event, entry = ev_m.key("events"), self.lex.entry("events", ev_m.key("events"))
        previous_object = self._antecedent(recent, entry)
        self._note_event(ev_m, event, inherited)
        taken = set(range(ev_m.start, ev_m.end)) if ev_m.role.startswith("event") else set()
        roles = self._scan(c, ev_m, entry, previous_object)
        resolved = self._resolve_object(c, roles)
        if resolved is None:
            return None
        obj_key, obj_text, obj_kind, joint = resolved
        last = self._last if inherited and self._last is not None and self._last.event == event else None
        if last is not None and obj_key is None and joint is None and last.joint is not None:
            obj_key, obj_kind, joint = self._joint_carried(last)
        objects, place, direction = roles.objects, roles.place, roles.direction
        attributes: tuple[str, ...] = ()
        if objects and obj_kind not in ("joint", "robot"):
            attributes, place, direction = self._attributes(c, ev_m, entry, objects[0][0], place, direction)
            attributes = (*attributes, *(s for s in self._sides if s not in attributes))
        bare_numbers = [b for b in roles.bare_numbers if not self._names_or_counts(c, b)]
        path = self._path_of(entry, obj_kind == "joint", roles.path, bare_numbers)
        if bare_numbers:
            return None
        if obj_key is None:
            obj_key, obj_text = self._unnamed_object(ev_m, entry, previous_object, inherited)
        if obj_kind == "joint" and event not in ("Move", "Rotate"):
            self.state.note(ev_m.text, "event", f"Move: '{ev_m.text}' a joint moves it")  # "set the wrist to 90°"
            event, entry = "Move", self.lex.entry("events", "Move")
        pl_key, rel, pl_text = self._place_of(entry, ev_m, inherited, place, direction)
        pl_key, path = self._way_of(pl_key, path, last)
        sdc = SDC(
            event=event,
            level=self._level(entry, obj_kind, pl_key),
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
        sdc, self.extra = self._more_clauses(sdc, c, objects)
        self._last = sdc
        return sdc

    def _level(self, entry: Any, obj_kind: str | None, place: str | None) -> Level:
        """The event's level, or the one for its object's kind ("rotate joint 3": joint; "raise the cup": task)."""
        by_kind = (entry.get("object_levels") or {}).get(obj_kind)
        if by_kind and (by_kind != "task" or place is not None):  # "raise the cup": a way the verb implies
            return by_kind
        return entry.get("level")

    def _joint_carried(self, last: SDC) -> tuple[str | None, str, int | None]:
        """The joint of the clause before, as its turn carries on ("... by 15 degrees, then by another 15")."""
        self.state.note("", "object", f"{last.object}: the joint of the clause before, as its turn carries on")
        return last.object, "joint", last.joint

    def _unnamed_object(
        self, ev_m: Mention, entry: Any, previous_object: str | None, inherited: bool
    ) -> tuple[str | None, str | None]:
        """(key, words) of the object a clause does not name.

        "it" inside the action's own phrase ("hand it over"), the previous clause's object when its action
        carries on ("push the box left 5 cm, then right 3 cm"), else the event's default.
        """
        if previous_object and {"it", "them"} & set(ev_m.text.lower().split()):
            self.state.note(ev_m.text, "object", f"{previous_object}: 'it' in '{ev_m.text}' is the latest thing named")
            return previous_object, "it"  # "grab the orange and hand it over"
        handed = self._last is not None and self._last.event == "Grab" and entry.key == "Give"
        if previous_object and handed:  # "take the teddy bear and give to me": what was just taken
            self.state.note(ev_m.text, "object", f"{previous_object}: what the clause before took, handed over")
            return previous_object, None
        if previous_object and inherited and "object" in (entry.get("needs") or ()):
            self.state.note("", "object", f"{previous_object}: the previous clause's, as its action carries on")
            return previous_object, None
        default = entry.get("default_object")
        if default:
            self.state.note("", "object", f"{default}: the default object of {entry.key}")
        return default, None

    def _event_of(self, c: Clause, recent: list[str]) -> tuple[Mention, bool] | None:
        """The clause's event mention and whether it carries on the previous clause's; None if it has none.

        None too for a prohibition ("don't touch the bottle"), which is noted and dropped.
        """
        ev_m = goal(self.doc, self.lex, c) or hint(self.doc, self.lex, c) or _event_mention(self.doc, c)
        told = _told(self.doc, self.lex, c) if ev_m is None else None
        if told is not None:  # "..., my daughter set it up like that": no verb carried on, no bare move
            self.state.fail(f"'{told.text}' tells what was done here, not what to do, so there is nothing to do")
            return None
        inherited = ev_m is None and c.inherit_event is not None
        if ev_m is None:
            ev_m = c.inherit_event if c.inherit_event is not None else self._bare_event(c)
        if inherited and ev_m is not None and not self.lex.entry("events", ev_m.key("events")).get("default_path"):
            bare = self._bare_event(c)  # "close the gripper, then up 4 cm": closing goes no way, moving does
            if bare is not None and any(m.has("directions") for m in c.mentions):
                ev_m, inherited = bare, False
        if (
            ev_m is None
            and self._candidate_verb(c) is not None
            and any(t.dep_ == "neg" for t in self.doc[c.start : c.end])
        ):  # "don't just stand there, grab the box": a verb the lexicon lacks, forbidden all the same
            self.negated.append(self.doc[c.start : c.end].text.strip(" ,."))
            return None
        if ev_m is None:
            self._no_event(c)
            return None
        self._recent, self._absolute, self._place_other, self._sides = recent, False, None, []
        if not inherited and ev_m.role != "event:bare":
            negation = forbidding(self.doc, self.lex, c, ev_m)
            if negation is not None:
                self.negated.append(self.doc[c.start : c.end].text.strip(" ,."))
                rule = f"'{negation}' forbids '{ev_m.text}': this clause is not carried out"
                self.state.note(negation, "negation", rule)
                return None
            self._prefer_event(c, ev_m)
        return ev_m, inherited

    def _note_event(self, ev_m: Mention, event: str, inherited: bool) -> None:
        st = self.state
        if ev_m.role == "event:bare":
            st.note("", "event", f"{event}: no verb, but a direction — the lexicon's event for bare directions")
        elif inherited:
            st.note(ev_m.text, "event", f"{event}: no verb here, so the previous clause's event carries on")
        elif ev_m.role == "event:root":
            st.note(ev_m.text, "event", f"{event}: the root verb '{self.doc[ev_m.start].text}' is a {event} word")
        else:
            st.note(ev_m.text, "event", f"{event}: found by scanning the clause for a known action word")

    def _path_of(
        self, entry: Any, is_joint: bool, path: tuple[Quantity, str] | None, bare_numbers: list[Mention]
    ) -> tuple[Quantity, str] | None:
        """The path; a bare number in a turn is degrees; one left over fails the clause (kept in bare_numbers)."""
        fraction = next((b for b in bare_numbers if b.value and abs(b.value) < 1 and b.text.isalpha()), None)
        if fraction is not None and path is None:  # "rotate the wrist by half": half of what?
            unit = "turn" if quantity_of(entry, is_joint) == "angle" else "centimetre"
            self.state.fail(
                f"'{fraction.text}' of what? say e.g. '{fraction.text} a {unit}'", [f"{fraction.text} a {unit}"]
            )
            return path
        if bare_numbers and path is None and quantity_of(entry, is_joint) == "angle":
            b = bare_numbers.pop(0)  # a turn by a bare number: angles are said in degrees
            assert b.value is not None
            path = (self.lex.si(b.value, "deg"), b.text)
            self.state.note(b.text, "path", f"{b.value:g}°: a number with no unit in a turn is read in degrees")
        if bare_numbers and path is None and self._last_length_unit is not None:
            b = bare_numbers.pop(0)  # "up two centimetres, then forward five": the unit said before
            assert b.value is not None
            path = (self.lex.si(b.value, self._last_length_unit), b.text)
            self.state.note(b.text, "path", f"{path[0]}: a number with no unit, in the unit said before it")
        if path is not None and path[0].unit == "m" and not bare_numbers:
            self._last_length_unit = self._unit_of(path[1]) or self._last_length_unit
        if bare_numbers and not self._unmeasured(bare_numbers):  # "with 1000 newtons": a unit the arm lacks
            b = bare_numbers[0]
            self.state.fail(
                f"'{b.text}' has no unit: say e.g. '{b.text} cm', '{b.text} mm' or '{b.text} degrees'",
                [f"{b.text} cm", f"{b.text} degrees"],
            )
        return path

    def _unit_of(self, words: str) -> str | None:
        """The length unit key a path's words end in ("2 cm" -> cm), if any."""
        found = self.lex.index.get(phrase_key(words)[-1:], ())
        return next((k for c, k in found if c == "units" and self.lex.si(1.0, k).unit == "m"), None)

    def _place_of(
        self,
        entry: Any,
        ev_m: Mention,
        inherited: bool,
        place: tuple[Mention, str, str | None, Mention | None] | None,
        direction: tuple[Mention, str] | None,
    ) -> tuple[str | None, str | None, str | None]:
        """(place key, relation, words): a relation and its object, else a direction, else what the verb implies."""
        if place is not None and (direction is None or entry.get("level") != "operational"):
            words = self.doc[place[3].start : place[0].end].text if place[3] else place[0].text
            return place[1], place[2], words
        if direction is not None:
            return direction[1], None, direction[0].text
        implied = entry.get("implies") or {}
        implied_place = next((p for w, p in implied.items() if phrase_key(w) == phrase_key(ev_m.text)), None)
        if implied_place is None and not inherited:
            lemma = self.doc[ev_m.start].lemma_.lower()
            implied_place = next((p for w, p in implied.items() if phrase_key(w) == (lemma,)), None)
        if implied_place:
            self.state.note(ev_m.text, "place", f"{implied_place}: implied by the verb '{ev_m.text}'")
        return implied_place, None, None

    def _defaults(self, sdc: SDC, entry: Any) -> SDC:
        defaults = entry.get("default_path") or {}
        if sdc.path is not None or sdc.level not in ("operational", "joint") or not defaults:
            return sdc
        quantity = quantity_of(entry, sdc.level == "joint")
        if quantity not in defaults:
            return sdc
        q = self.lex.si(defaults[quantity]["value"], defaults[quantity]["unit"])
        self.state.note("", "path", f"{q}: no amount given, the default of {sdc.event}")
        return replace(sdc, path=q, defaults=(*sdc.defaults, "path"))
