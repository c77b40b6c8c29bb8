"""Readings that depend on the whole clause, not on one word.

Which of a word's events is meant (a clause with no known verb: `verbless`; whether it is forbidden:
`prohibitions`), how fast, and what the clause amounts to (a hand-over, a reach, a take-to, a
part of the table).  A mixin of the role filler: it shares the filler's doc, lexicon and state.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.nlu.mentions import Clause, Mention, State, kind_of, phrase_at, trigger_keys
from nlrp_repl.nlu.verbless import Verbless

REGION_OF_SIDE = {"LeftOf": "TableLeft", "RightOf": "TableRight", "InFrontOf": "TableFront", "Behind": "TableBack"}
"""A side of the table named as a relation to it ("to the left of the table") is that part of the table."""


class Readings(Verbless):
    """Whole-clause readings (see the module docstring); `doc`, `lex`, `state` and `_recent` are the filler's."""

    doc: Any
    lex: Lexicon
    state: State
    _recent: list[str]
    unknown_word: str | None

    def _kind(self, key: str) -> str:
        return kind_of(self.lex, key)

    def _prefer_event(self, c: Clause, ev_m: Mention) -> None:
        """Of a word's several events ("lift": Move or Grab), the one the clause's roles fit.

        With a thing to act on (a graspable object, not a part of the arm), an event that needs an object
        ("lift the cup": Grab, "slide the cup": Push); without one, an event that moves the hand.
        """
        events = [k for cat, k in ev_m.readings if cat == "events"]
        if len(events) < 2:
            return
        latest = self._recent[-1] if self._recent else None  # what "it" stands for: "raise it" after the gripper
        it_is_a_thing = latest is None or self._kind(latest) in ("scene", "container", "any")
        thing = any(
            (m.has("objects") and self._kind(m.key("objects")) in ("scene", "container", "any"))
            or (("trigger", "anaphora") in m.readings and it_is_a_thing)
            for m in c.mentions
            if m is not ev_m and m.start >= ev_m.end
        )

        def fits(key: str) -> bool:
            needs = self.lex.entry("events", key).get("needs") or ()
            return ("object" in needs or "place" in needs) == thing

        best = next((k for k in events if fits(k)), events[0])
        ev_m.readings = (("events", best), *(r for r in ev_m.readings if r != ("events", best)))

    def _speed(self, c: Clause) -> float | None:
        """The speed the clause's manner words state (slowly 0.5, quickly 1.5), else None."""
        lowers = tuple(self.doc[k].lower_ for k in range(c.start, c.end))
        for name, speed in (("slow", 0.5), ("fast", 1.5)):
            keys = trigger_keys(self.lex.triggers, name)
            for k in range(len(lowers)):
                length = phrase_at(lowers, k, keys)
                if length:
                    said = " ".join(lowers[k : k + length])
                    self.state.note(said, "speed", f"{speed:g}× speed: '{said}' says how")
                    return speed
        return None

    def _another_action(self, sdc: SDC, c: Clause, ev_m: Mention, kind: str | None) -> tuple[SDC, Any] | None:
        """The action a clause means though its verb names another, if one.

        The state a push leaves ("push the drawer shut"), the motion "give" takes ("give the bottle a
        spin"), a robot part brought a way ("bring the claw down an inch"), a lift of nothing named ("lift up
        10 cm").
        """
        lex, st = self.lex, self.state
        ending = self._ending_state(c, ev_m) if sdc.event in ("Push", "Move") and sdc.object else None
        if ending is not None:
            st.note(ev_m.text, "event", f"{ending}: '{ev_m.text}' the {sdc.object} until it is {ending.lower()}")
            entry = lex.entry("events", ending)
            return replace(sdc, event=ending, level=entry.get("level"), place=None, relation=None, path=None), entry
        if sdc.event == "Give" and sdc.object:
            return self._action_given(sdc, c, ev_m, kind)
        home = [m for m in c.mentions if m is not ev_m and m.has("events") and m.key("events") == "Home"]
        homed = kind == "robot" and bool(home)
        if homed and sdc.event in ("Place", "Grab", "Move", "Give"):  # "bring the arm back home"
            st.note(ev_m.text, "event", f"Home: '{ev_m.text}' the {sdc.object} home")
            entry = lex.entry("events", "Home")
            return SDC("Home", entry.get("level")), entry
        robot_part = kind == "robot" and sdc.event in ("Place", "Grab") and sdc.relation is None
        if robot_part and (sdc.place in lex.category("directions") or (sdc.path and sdc.path.unit == "m")):
            st.note(ev_m.text, "event", f"Move: '{ev_m.text}' the {sdc.object} a way moves it there")
            verb = self.doc[ev_m.start]
            implied = (lex.entry("events", "Move").get("implies") or {}).get(verb.lemma_.lower())  # "raise": up
            particle = next(
                (k for ch in verb.children if ch.dep_ == "prt" for c, k in lex.lookup(ch.lower_) if c == "directions"),
                None,
            )
            moved = replace(sdc, event="Move", level="operational", place=sdc.place or implied or particle)
            return moved, lex.entry("events", "Move")  # "bring the claw down an inch", "take the arm up 3 cm"
        lifted = sdc.event == "Grab" and sdc.object is None and sdc.relation is None
        if lifted and (sdc.path is not None or sdc.place in lex.category("directions")):
            st.note(ev_m.text, "event", f"Move: '{ev_m.text}' with nothing named but a way or an amount moves the hand")
            raised = replace(sdc, event="Move", level="operational", place=sdc.place or "Up")
            return raised, lex.entry("events", "Move")
        return None

    def _ending_state(self, c: Clause, ev_m: Mention) -> str | None:
        """Open or Close, when the clause ends with the state a push or pull leaves the thing in ("... shut")."""
        last = max((k for k in range(c.start, c.end) if not self.doc[k].is_punct), default=None)
        ends = [m for m in c.mentions if m.start > ev_m.start and m.end == (last or 0) + 1 and m.has("events")]
        found = {k for m in ends for cat, k in m.readings if cat == "events"} & {"Open", "Close"}
        return found.pop() if len(found) == 1 else None

    def _action_given(self, sdc: SDC, c: Clause, ev_m: Mention, kind: str | None) -> tuple[SDC, Any] | None:
        """The motion named by a noun that "give" takes with its object: "give the bowl half a turn"."""
        for k in range(ev_m.end, c.end):
            tok = self.doc[k]
            article = any(self.doc[j].lower_ in ("a", "an", "another") for j in range(max(ev_m.end, k - 3), k))
            noun = tok.pos_ == "NOUN" or (tok.pos_ == "VERB" and tok.dep_ in ("dobj", "npadvmod"))  # "a quarter turn"
            if not noun or not article:  # "a spin", "a quarter turn"
                continue
            events = {key for cat, key in self.lex.index.get((tok.lemma_.lower(),), ()) if cat == "events"}
            for action in sorted(events & {"Rotate", "Push", "Grab"}):  # "a spin", "a push", "give the bear a lift"
                self.state.note(ev_m.text, "event", f"{action}: '{ev_m.text}' the {sdc.object} a {tok.text}")
                entry = self.lex.entry("events", action)
                level = (entry.get("object_levels") or {}).get(kind or "") or entry.get("level")
                way = next((a for a in sdc.attributes if a in self.lex.category("directions")), None)
                if way is not None and sdc.place is None:  # "give the cup a nudge to the left": the way it goes
                    sdc = replace(sdc, place=way, attributes=tuple(a for a in sdc.attributes if a != way))
                return replace(sdc, event=action, level="task" if action == "Push" else level), entry
        return None

    def _said_where(self, sdc: SDC, c: Clause, ev_m: Mention, kind: str | None) -> SDC:
        """Where, as many say it: "take the book of the table" (from it), "put the book over the box" (on it)."""
        source = self._of_source(sdc, c) if sdc.event == "Grab" and sdc.place is None else None
        if source is not None:
            self.state.note(
                ev_m.text, "place", f"{source} with relation From: 'of' after the thing taken says where from"
            )
            return replace(sdc, place=source, relation="From")
        if sdc.event == "Place" and sdc.relation == "Above" and kind != "robot":
            self.state.note(ev_m.text, "relation", "On: a thing put over another is let go on it")
            return replace(sdc, relation="On")
        if sdc.event == "Reach" and sdc.object is None and sdc.place in self.lex.category("objects"):
            self.state.note(ev_m.text, "object", f"{sdc.place}: the hand goes to what is named ('hover above the cup')")
            sdc = replace(sdc, object=sdc.place, object_text=sdc.place_text, object_known=sdc.place_known)
            return replace(sdc, place=None, relation=None, place_text=None, place_known=True)
        return sdc

    def _of_source(self, sdc: SDC, c: Clause) -> str | None:
        """The thing after "of" that a taken thing comes from ("the book of the table"), not a part ("one of")."""
        doc = self.doc
        taken = next((m for m in c.mentions if m.has("objects") and m.key("objects") == sdc.object), None)
        if taken is None or taken.end >= c.end or doc[taken.end].lower_ != "of":
            return None
        after = next((m for m in c.mentions if m.start > taken.end and m.has("objects")), None)
        between = doc[taken.end + 1 : after.start] if after is not None else ()
        if after is None or any(t.pos_ not in ("DET", "ADJ") for t in between):
            return None
        key = after.key("objects")
        return key if key != sdc.object and self._kind(key) in ("container", "surface") else None

    def _table_part(self, sdc: SDC) -> SDC:
        """A side of the table named as a relation to it ("on the left side of the table") is that part of it."""
        region = REGION_OF_SIDE.get(sdc.relation or "") if sdc.place == "Table" else None
        said = (sdc.place_text or "").lower()
        if region is not None and ("near" in said or "this side" in said or "far" in said):
            region = "TableFront" if "far" in said else "TableBack"  # "the near side of the table": by the robot
        if region is not None:
            sdc = replace(sdc, place=region, relation="At")
        return replace(sdc, relation="At") if sdc.place in self.lex.category("regions") else sdc

    def _reinterpret(self, sdc: SDC, entry: Any, c: Clause, ev_m: Mention) -> tuple[SDC, Any]:
        """Readings that depend on the whole clause: a hand-over, a reach, a take-to, a region as a place."""
        doc, lex, st = self.doc, self.lex, self.state
        words = {doc[k].lower_ for k in range(c.start, c.end)}
        kind = self._kind(sdc.object) if sdc.object else None
        thing = kind in ("scene", "container", "any")
        lemma = doc[ev_m.start].lemma_.lower()
        other = self._another_action(sdc, c, ev_m, kind)
        if other is not None:
            return other
        sdc = self._said_where(sdc, c, ev_m, kind)
        here = "here" in words and lemma in ("bring", "fetch", "get", "pass", "hand", "give", "carry")
        away = {"from", "away"}  # "move the knife away from me" is the opposite of a hand-over
        me = any(doc[k].lower_ in ("me", "us") and doc[k - 1].lower_ not in away for k in range(c.start + 1, c.end))
        to_me = (me or here) and sdc.event in ("Grab", "Place", "Give", "Move")
        if to_me and thing and (sdc.place is None or sdc.relation in ("To", None)):
            st.note(ev_m.text, "event", "Give: something is to be handed to the speaker ('me')")
            sdc = replace(sdc, event="Give", level="task", place=None, relation=None, place_text=None)
            return sdc, lex.entry("events", "Give")
        hand_put = sdc.event == "Place" and kind == "robot" and sdc.relation in ("To", "Above", "NextTo", "On")
        moved = sdc.event == "Move" and sdc.relation in ("To", "Above", "NextTo") and not thing
        reach = (moved or hand_put) and sdc.place  # "put your hand above the cup": the hand goes there
        if reach and (sdc.place in lex.category("objects") or not sdc.place_known):
            st.note(ev_m.text, "event", f"Reach: the hand goes to the {sdc.place}, nothing is grasped")
            sdc = replace(
                sdc,
                event="Reach",
                level="task",
                object=sdc.place,
                object_text=sdc.place_text,
                object_known=sdc.place_known,
                place=None,
                relation=None,
                place_text=None,
                place_known=True,
            )
            return sdc, lex.entry("events", "Reach")
        if sdc.event == "Grab" and sdc.relation in ("In", "On", "To", "At") and doc[ev_m.start].lemma_ == "take":
            st.note(ev_m.text, "event", "Place: 'take' with a destination carries the object there")
            return replace(sdc, event="Place", level="task"), lex.entry("events", "Place")
        home = next((m for m in c.mentions if m.has("events") and m.key("events") == "Home" and m is not ev_m), None)
        if (
            sdc.event in ("Move", "Recover")
            and home is not None
            and (doc[home.start - 1].lower_ in ("to", "the", "your", "its", "my") or home.start == ev_m.end)
        ):  # "go to your home pose", "head back to the start", "reset yourself to the starting position"
            st.note(home.text, "event", "Home: going to the home position")  # "go to your home pose"
            return SDC("Home", "action"), lex.entry("events", "Home")
        sdc = self._table_part(sdc)
        if sdc.event == "Place" and sdc.relation == "To" and sdc.place and self._kind(sdc.place) == "container":
            sdc = replace(sdc, relation="In")  # "put it to the basket"
        thing_moved = sdc.object is not None and self._kind(sdc.object) in ("scene", "container", "any")
        if sdc.event == "Move" and thing_moved and sdc.relation is not None and sdc.place:  # also to a region
            st.note(ev_m.text, "event", f"Place: moving the {sdc.object} {sdc.relation} the {sdc.place} puts it there")
            into = "In" if sdc.relation == "To" and self._kind(sdc.place) == "container" else sdc.relation
            return replace(sdc, event="Place", level="task", relation=into), lex.entry("events", "Place")
        if sdc.event in ("Reach", "Give", "Push") and sdc.object is not None:
            sdc = replace(sdc, level="task")
        return sdc, entry
