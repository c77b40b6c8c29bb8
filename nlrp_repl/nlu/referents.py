"""What a clause's words refer to: its object and joint, and what "it", "one" and "there" stand for.

Also the other side of "between", and which words describe the object rather than the motion.  A
mixin of the role filler (over the whole-clause readings): it shares the filler's doc, lexicon, state
and the clause's context.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from nlrp_repl.domain import SDC, Quantity
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.nlu.amounts import measures_the_arm, unknown_unit
from nlrp_repl.nlu.mentions import Clause, Mention
from nlrp_repl.nlu.numbers import parse_ordinal
from nlrp_repl.nlu.readings import Readings


@dataclass
class Roles:
    """What the scan of one clause found, before joints, defaults and checks."""

    objects: list[tuple[Mention, str]]
    place: tuple[Mention, str, str | None, Mention | None] | None
    """(object mention, object key, relation, relation mention)."""
    direction: tuple[Mention, str] | None
    path: tuple[Quantity, str] | None
    bare_numbers: list[Mention]


class Referents(Readings):
    """Objects, antecedents and joints of a clause (see the module docstring)."""

    _recent: list[str]
    _joint_text: str
    _place_other: str | None

    def _attributes(
        self,
        c: Clause,
        ev_m: Mention,
        entry: Any,
        obj_m: Mention,
        place: tuple[Mention, str, str | None, Mention | None] | None,
        direction: tuple[Mention, str] | None,
    ) -> tuple[tuple[str, ...], Any, Any]:
        """What describes the object rather than the motion: returns (attributes, place, direction).

        Adjectives before the object's noun ("the red cup", "the biggest object", "the other one",
        "the left cup"), and — for an event that takes no place (Grab) — a place phrase after it ("the
        cup on the left", "the bottle next to the box").  A direction between the object and a real
        place also describes the object ("put the cup on the left in the box").
        """
        doc, st = self.doc, self.state
        found: list[str] = []

        def before_noun(m: Mention) -> bool:
            between = doc[m.end : obj_m.start]
            return (
                m.end <= obj_m.start
                and m.start >= ev_m.end
                and all(t.pos_ in ("DET", "ADJ", "ADV", "CCONJ") or t.dep_ == "compound" for t in between)
            )  # "blue chip bag", "the red and the blue blocks"

        quantifiers = {w for q in self.lex.triggers.all for w in phrase_key(q)} - {"the", "of"}
        span = range(max(c.start, ev_m.end), obj_m.start)
        if obj_m.text.lower() in quantifiers or any(doc[k].lower_ in quantifiers for k in span):
            found.append("All")  # "all the blocks", "both cups", "everything"
            st.note(obj_m.text, "attribute", f"All: every {obj_m.text} seen, one after the other")
        for m in c.mentions:
            if m.has("attributes") and before_noun(m) and m.role == "":
                m.role = "attribute"
                found.append(m.key("attributes"))
                st.note(m.text, "attribute", f"{m.key('attributes')}: describes the {obj_m.text}")
        takes_place = (
            "place" in (entry.get("needs") or ()) or bool(entry.get("object_levels")) or bool(entry.get("takes_place"))
        )
        if direction is not None and (
            before_noun(direction[0])
            or (not takes_place and direction[0].start >= obj_m.end)
            or (place is not None and obj_m.end <= direction[0].start < place[0].start)
        ):
            direction[0].role = "attribute"
            found.append(direction[1])
            st.note(direction[0].text, "attribute", f"{direction[1]}: tells which {obj_m.text} (the one that way)")
            direction = None
        source = place is not None and place[2] is not None and self.lex.entry("relations", place[2]).get("source")
        if place is not None and not takes_place and not source and place[0].start >= obj_m.end and place[2]:
            found.append(f"{place[2]}:{place[1]}")
            st.note(
                doc[(place[3] or place[0]).start : place[0].end].text,
                "attribute",
                f"{place[2]} {place[1]}: {entry.key} takes no place, so this tells which {obj_m.text}",
            )
            place = None
        return tuple(found), place, direction

    def _place_attributes(
        self, c: Clause, place: tuple[Mention, str, str | None, Mention | None] | None
    ) -> tuple[str, ...]:
        """What describes the place's object, as adjectives before its noun describe the object's.

        "in the pink bowl", "on top of the blue one": the describing words between the relation and the
        place's noun (with nothing but determiners and adjectives between them and the noun), which the scan
        set aside as describing the place.
        """
        if place is None or place[2] is None:
            return ()
        doc, st = self.doc, self.state
        place_m, relation_m = place[0], place[3]
        start = relation_m.end if relation_m is not None else c.start
        found: list[str] = []
        for m in c.mentions:
            between = doc[m.end : place_m.start]
            category = "attributes" if m.has("attributes") else "directions"  # "from the left bowl"
            if (
                m.has(category)
                and m.role in ("", "place-attribute")
                and start <= m.start
                and m.end <= place_m.start
                and all(t.pos_ in ("DET", "ADJ", "ADV") or t.dep_ in ("compound", "amod") for t in between)
            ):
                m.role = "attribute"
                found.append(m.key(category))
                st.note(m.text, "attribute", f"{m.key(category)}: describes the {place_m.text} (the place)")
        return tuple(found)

    def _resolve_object(self, c: Clause, roles: Roles) -> tuple[str | None, str | None, str | None, int | None] | None:
        """The clause's object (key, words, kind) and joint — "joint 3", "the third joint", "the wrist".

        None when a joint is named without a valid number (the problem is recorded).
        """
        lex, st = self.lex, self.state
        objects, bare_numbers = roles.objects, roles.bare_numbers
        joint: int | None = None
        obj_key, obj_text, obj_kind = None, None, None
        if objects:
            obj_m, obj_key = objects[0]
            obj_text = obj_m.text
            obj_kind = self._kind(obj_key)
            if obj_key in lex.category("objects"):
                oentry = lex.entry("objects", obj_key)
                obj_kind = oentry.get("kind")
                if oentry.get("numbered"):
                    joint = self._joint_number(c, obj_m, bare_numbers)
                    if joint is None:
                        st.fail(
                            f"which joint? say 'joint 1' to 'joint 7' — '{obj_m.text}' has no number",
                            ["move joint 3 by 15 degrees"],
                        )
                        return None
                    if not 1 <= joint <= 7:
                        st.fail(f"there is no joint {joint}: the Panda has joints 1 to 7", ["joint 1", "joint 7"])
                        return None
                    obj_key = f"Joint{joint}"
                    obj_text = self._joint_text
                    st.note(obj_text, "object", f"{obj_key}: a numbered joint")
                elif oentry.get("joint"):
                    joint = int(oentry.get("joint"))
                    st.note(obj_text, "object", f"{obj_key}: joint {joint} of the Panda")
            for extra, extra_key in objects[1:]:
                st.note(extra.text, "ignored", f"a second object ({extra_key}); one object per clause")
        return obj_key, obj_text, obj_kind, joint

    def _more_clauses(self, sdc: SDC, c: Clause, objects: list[tuple[Mention, str]]) -> tuple[SDC, list[SDC]]:
        """The clause's SDC and one more for each further thing it names, of the same sort.

        "grab the bear and the bottle" (conjoined objects), "the red and the blue blocks" (a plural noun's
        describing words listed: one clause each).
        """
        between = self.doc[objects[0][0].end : objects[1][0].start] if len(objects) > 1 else ()
        if any(t.lower_ in ("and", ",", "&", "plus") for t in between):
            things = ("scene", "container", "any")
            sort = self._kind(objects[0][1]) in things
            more = [(m, k) for m, k in objects[1:] if (self._kind(k) in things) == sort]
            return sdc, [replace(sdc, object=k, object_text=m.text) for m, k in more]
        if objects and len(sdc.attributes) > 1 and _listed(self.doc, c, objects[0][0]):
            one, *others = sdc.attributes
            return replace(sdc, attributes=(one,)), [replace(sdc, attributes=(a,)) for a in others]
        return sdc, []

    def _antecedent(self, recent: list[str], entry: Any) -> str | None:
        """What "it" means for this event: the latest object it can act on, else its default object."""
        acts_on = entry.get("acts_on")
        for key in reversed(recent):
            kind = self._kind(key)
            if acts_on is not None and kind not in acts_on:
                continue  # "open the drawer, put the spoon in, and close it": the drawer
            if entry.get("default_object") or entry.get("level") != "task" or kind in ("scene", "container"):
                return key
        return entry.get("default_object")

    def _between(self, c: Clause, first: Mention) -> None:
        """The second object of "between A and B": the next object named after A."""
        other = next((x for x in c.mentions if x.start >= first.end and x.has("objects") and x.role == ""), None)
        if other is None and self.doc[first.end - 1].tag_ in ("NNS", "NNPS"):
            self._place_other = first.key("objects")  # "between the two bowls": one bowl and the other
            return
        if other is None:
            example = "book" if first.text != "book" else "box"
            self.state.fail(f"between the {first.text} and what? e.g. 'between the {first.text} and the {example}'")
            return
        other.role = "place"
        self._place_other = other.key("objects")
        self.state.note(other.text, "place", f"{self._place_other}: the other side of 'between'")

    def _names_or_counts(self, c: Clause, b: Mention) -> bool:
        """Whether a bare number counts or names a thing rather than measuring: "two blocks", "shelf 3", "bin C"."""
        things = [
            m
            for m in c.mentions
            if m.has("objects") and self._kind(m.key("objects")) in ("scene", "container", "surface", "any")
        ]  # not the arm's parts: "rotate wrist 45" is an angle
        adjective_after = b.end < len(self.doc) and self.doc[b.end].pos_ == "ADJ"
        counted = [m for m in things if m.start == b.end or (0 < m.start - b.end <= 2 and adjective_after)]
        names = any(m.end == b.start for m in things)
        if counted and counted[0].unknown and measures_the_arm(self.doc, self.lex, c, b):
            unknown_unit(self.state, b, counted[0])
            return True
        if counted or names:
            b.role = "ignored"
            self.state.note(b.text, "ignored", "a count or a name of the thing, not an amount")
        return bool(counted) or names

    def _place_antecedent(self, m: Mention, objects: list[tuple[Mention, str]], quiet: bool = False) -> str | None:
        """What "it" means after a relation when the clause names its object ("put the bottle in it").

        The latest other object mentioned, a container first.
        """
        if m.text.lower() == "one" and objects:
            self.state.note(m.text, "place", f"{objects[0][1]}: 'one' is another of the kind just named")
            return objects[0][1]  # "stack the green block on the blue one"
        moved = {key for _, key in objects}
        others = [k for k in reversed(self._recent) if k not in moved and self._kind(k) in ("scene", "container")]
        if not others and m.text.lower() not in ("there", "here") and not quiet:  # "on top of it": a block too
            others = [k for k in reversed(self._recent) if self._kind(k) in ("scene", "container")]
        found = next((k for k in others if self._kind(k) == "container"), others[0] if others else None)
        if quiet and (found is None or self._kind(found) != "container"):
            return None  # "put the pencil inside": inside something named before, or nothing
        if found is None:
            self.state.fail(f"'{m.text}' refers to nothing yet: name the place, e.g. 'in the box'", ["in the box"])
            return None
        self.state.note(m.text, "place", f"{found}: '{m.text}' refers to an object named before")
        return found

    def _object_key(
        self, m: Mention, previous: str | None, objects: list[tuple[Mention, str]], held_ok: bool = False
    ) -> str | None:
        if m.has("objects"):
            return m.key("objects")
        if objects:
            return None  # "it" after an object already named refers to that one
        if previous is None and held_ok:
            self.state.note(m.text, "object", f"'{m.text}' with nothing named before: what the hand holds")
            return None  # "drop it", "let go of it": the held object, whatever it is
        if previous is None and _described_one(self.doc, m):
            self.state.note(m.text, "object", f"Thing: '{m.text}' with nothing named before is any object so described")
            return "Thing"  # "point at the one nearest you", "pick up the shiny one at the back"
        if previous is None:
            self.state.fail(
                f"'{m.text}' refers to nothing yet: name the object, e.g. 'grab the bottle'", ["grab the bottle"]
            )
            return None
        self.state.note(m.text, "object", f"{previous}: '{m.text}' refers to the previous clause's object")
        return previous

    def _joint_number(self, c: Clause, obj_m: Mention, numbers: list[Mention]) -> int | None:
        for b in list(numbers):
            if b.start in (obj_m.end, obj_m.end + 1) and b.value is not None and float(b.value).is_integer():
                numbers.remove(b)
                b.role = "joint"
                self._joint_text = self.doc[obj_m.start : b.end].text
                return int(b.value)
        for k in range(max(c.start, obj_m.start - 2), obj_m.start):
            word = self.doc[k].lower_
            ordinal = _last_joint(self.lex) if word == "last" else parse_ordinal(word)
            if ordinal is not None:
                self._joint_text = self.doc[k : obj_m.end].text
                return ordinal
        return None


def _last_joint(lexicon: Lexicon) -> int | None:
    """The highest joint number the lexicon's joints name ("the last axis": the wrist's, 7 on the Panda)."""
    numbers = [int(e.get("joint")) for e in lexicon.category("objects").values() if e.get("joint") is not None]
    return max(numbers, default=None)


def _described_one(doc: Any, m: Mention) -> bool:
    """Whether "one" is described as which thing it is ("the shiny one", "the one nearest you")."""
    tok = doc[m.start]
    if tok.lower_ not in ("one", "ones") or m.end - m.start != 1:
        return False
    if any(ch.dep_ in ("amod", "prep", "acl", "relcl", "advmod") for ch in tok.children):
        return True  # "the shiny one", "the one at the back"
    described_after = tok.i + 1 < len(doc) and doc[tok.i + 1].pos_ in ("ADJ", "ADV", "ADP")
    return described_after and any(ch.dep_ == "det" and ch.lower_ == "the" for ch in tok.children)


def _listed(doc: Any, c: Clause, obj_m: Mention) -> bool:
    """Whether a plural noun's describing words are a list, one thing each ("the red and the blue blocks")."""
    first = min((m.start for m in c.mentions if m.role == "attribute" and m.end <= obj_m.start), default=None)
    return (
        first is not None
        and doc[obj_m.end - 1].tag_ in ("NNS", "NNPS")
        and any(doc[k].pos_ == "CCONJ" for k in range(first, obj_m.start))
    )
