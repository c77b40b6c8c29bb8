"""What a clause must have and what no arm on a table can do: the checks of a filled SDC before it is kept.

A mixin of the role filler: a missing mandatory role, a place no table holds ("go to the kitchen", "open the
front door"), a step no arm on a table makes ("move 5 metres forward"), carrying what things stand on ("lift
the table").  The controller checks this arm's reach and limits again, whatever the parser says.
"""

from __future__ import annotations

import re
from typing import Any

from nlrp_repl.domain import SDC
from nlrp_repl.errors import listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.nlu.mentions import Clause, Mention, State, kind_of
from nlrp_repl.nlu.wordnet import elsewhere, unit_of_measure

BEYOND = {"m": 2.5, "deg": 720.0}
"""The least step no arm fixed to a table can make, by unit: 2.5 m (the Panda reaches 0.855 m), two full turns."""
_AWAY = ("downstairs", "upstairs", "outside", "outdoors", "indoors", "elsewhere", "abroad", "overseas")
"""Where an arm fixed to its table cannot go ("go outside", "from upstairs")."""


_TWO_ARMS = re.compile(
    r"\b(?:(?:both|two) (?:of )?(?:your )?(?:hands|arms|grippers)|(?:left|right|other|second) arm|bimanual(?:ly)?"
    r"|with (?:one|a|the|your) hand\b.*\bwith the other|twist(?:ing)? (?:off|open))\b",
    re.IGNORECASE,
)
"""What only a robot with two arms does ("with both hands", "from the left arm to the right arm", "the cup with one
hand and the spoon with the other"; "twist off the cap": one hand holds the bottle while the other turns its cap)."""
_SCREWING = ("screw", "unscrew")
"""Verbs of the same: "unscrew the lid", "screw in the light bulb" (not "take the screw out")."""


def _elsewhere(doc: Any, c: Clause, text: str | None, key: str | None, known: bool) -> tuple[str, str] | None:
    """The words of a place no table holds ("front door", "kitchen") and what kind it is, else None.

    Only for a thing the lexicon does not know: the noun with the word that describes it ("the front
    door"), then the noun alone.
    """
    if key is None or known:
        return None
    head = (text or key).lower().split()[-1]
    tok = next((t for t in doc[c.start : c.end] if t.lower_ == head), None)
    before = [t for t in tok.lefts if t.dep_ in ("compound", "amod")][-1:] if tok is not None else []
    compound = any(t.dep_ == "compound" for t in before)
    phrases = [(" ".join([*(t.lower_ for t in before), head]), False)] if before else []
    phrases.append((head, compound))  # "the break room" is a room; "the energy bar" no bar room
    for phrase, every in phrases:
        kind = elsewhere(phrase, every)
        if kind is not None:
            return phrase, kind
    return None


def _unknown_noun(doc: Any, c: Clause, after: int, taken: set[int]) -> Any:
    for k in range(after, c.end):
        tok = doc[k]
        if k not in taken and tok.pos_ in ("NOUN", "PROPN", "X") and tok.is_alpha:
            return tok
    return None


class Checks:
    """The checks (see the module docstring); `doc`, `lex` and `state` are the filler's."""

    doc: Any
    lex: Lexicon
    state: State

    def _check(self, sdc: SDC, entry: Any, c: Clause, taken: set[int]) -> bool:
        needs = entry.get("needs") or ()
        st, lex = self.state, self.lex
        away = next(
            (
                t
                for t in self.doc[c.start : c.end]
                if t.lower_ in _AWAY
                and t.dep_ in ("advmod", "pobj")
                and not any(ch.dep_ in ("prep", "pobj") for ch in t.children)
            ),
            None,
        )  # not "move the cup outside of the bowl"
        if away is not None:  # "bring me the apple from the fridge downstairs", "go outside"
            st.fail(f"I cannot go {away.text.lower()} as I am an arm fixed to this table: I reach only what is on it")
            return False
        two = _TWO_ARMS.search(self.doc.text)  # "the cup with one hand and the spoon with the other": across clauses
        screwing = [t.text for t in self.doc if t.lower_ in _SCREWING and (t.pos_ == "VERB" or t.i == 0)]
        if two is not None or screwing:  # "lift the tray with both hands", "unscrew the lid"
            said = two.group(0) if two is not None else screwing[0]
            st.fail(f"'{said}': I have one arm and one hand, so a task for two is beyond me")
            return False
        reached = sdc.event in ("Reach", "Open", "Close")  # what is carried is no room; what is gone to may be
        thing = _elsewhere(self.doc, c, sdc.object_text, sdc.object, sdc.object_known) if reached else None
        far = thing or _elsewhere(self.doc, c, sdc.place_text, sdc.place, sdc.place_known)
        if far is not None:  # "go to the kitchen", "open the front door": no table holds a room or a house's door
            word, kind = far
            what = f"the {word}" + ("" if kind.endswith(f" {word}") else f", {kind},")
            verb = "reach" if thing and sdc.event != "Reach" else "go to"
            st.fail(f"I cannot {verb} {what} as I am an arm fixed to this table: I reach only what is on it")
            return False
        if not self._possible(sdc):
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

    def _unmeasured(self, bare_numbers: list[Mention]) -> bool:
        """Whether a number is an amount in a unit the arm takes none of ("squeeze it with 1000 newtons")."""
        for b in bare_numbers:
            unit = self.doc[b.end] if b.end < len(self.doc) else None
            named = unit is not None and unit.pos_ in ("NOUN", "PROPN") and not self.lex.lookup(unit.lower_)
            if named and unit is not None and unit_of_measure(unit.lower_):
                self.state.fail(
                    f"'{b.text} {unit.text}' is in a unit I cannot act on; I take lengths (cm, mm, m, inches)"
                    " and angles (degrees, radians, turns)"
                )
                return True
        return False

    def _possible(self, sdc: SDC) -> bool:
        """Whether an arm on a table could do it at all: no step past `BEYOND`, no carrying what things stand on.

        The controller checks this arm's reach and joint limits whatever the parser says; these say early and
        plainly what no such arm does ("move 5 metres forward", "spin joint 4 ten full turns", "lift the table").
        """
        if sdc.path is not None and abs(sdc.path.value) >= BEYOND.get(sdc.path.unit, float("inf")):
            limit = BEYOND[sdc.path.unit]
            self.state.fail(
                f"{sdc.path} in one step is more than an arm on a table can do (under {limit:g} {sdc.path.unit})"
            )
            return False
        moved = sdc.event == "Move" and sdc.place in self.lex.category("directions")  # not "go to the table's centre"
        carried = (sdc.event in ("Grab", "Give", "Push") or moved) and sdc.object is not None and sdc.level == "task"
        if carried and kind_of(self.lex, str(sdc.object)) == "surface":
            word = (sdc.object_text or str(sdc.object)).lower()
            self.state.fail(
                f"I cannot {sdc.event.lower()} the {word}: things are put on it; it is no thing I can carry or move"
            )
            return False
        return True

    def _example(self, event: str) -> str:
        words = self.lex.entry("events", event).words
        return f"{words[0] if words else event.lower()} the cup"
