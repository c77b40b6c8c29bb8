"""The amounts of a clause: a number with its unit, a vague amount ("a bit"), which quantity a step is.

A mixin of the clause walk (`scan.Scanning`): its handlers take a number or a vague amount; the filler asks
it for the way a clause goes with its distance (carried on from the clause before, or turned round).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

from nlrp_repl.domain import SDC, Quantity
from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon
from nlrp_repl.nlu.mentions import Clause, Mention, State, kind_of

if TYPE_CHECKING:
    from nlrp_repl.nlu.scan import Scan


def quantity_of(entry: Any, joint_level: bool) -> str:
    """Length or angle: joints turn, and so does an event whose defaults are angles only (Rotate)."""
    defaults = entry.get("default_path") or {}
    return "angle" if joint_level or ("angle" in defaults and "length" not in defaults) else "length"


def measures_the_arm(doc: Any, lex: Lexicon, c: Clause, b: Mention) -> bool:
    """Whether a number counting a word the lexicon lacks is an amount in a unit it lacks.

    So when the clause moves a part of the arm ("rotate the wrist 30 blorp") or the number follows a
    direction ("move left 5 blorps").
    """
    arm = any(m.has("objects") and kind_of(lex, m.key("objects")) in ROBOT_KINDS for m in c.mentions)
    arm = arm or any(doc[k].lower_ == "joint" for k in range(c.start, c.end))  # "joint" parsed as a verb
    after_way = any(m.has("directions") and m.end == b.start for m in c.mentions)
    return arm or after_way


def unknown_unit(state: State, number: Mention, unit: Mention) -> None:
    """Fail the clause: the number's unit word is none the arm knows (never a default amount instead)."""
    state.fail(
        f"'{number.text} {unit.text}': '{unit.text}' is no unit I know; I take lengths (cm, mm, m, inches) and"
        " angles (degrees, radians, turns)",
        [f"{number.text} cm", f"{number.text} degrees"],
    )


class Amounts:
    """The walk's handlers of amounts; `doc`, `lex` and `state` are the filler's."""

    doc: Any
    lex: Lexicon
    state: State

    def _amount(self, m: Mention, s: Scan) -> bool:
        """A number with its unit is the path; one without is kept for the checks."""
        if not m.has("number"):
            return False
        unit_m = next((x for x in s.c.mentions if x.start == m.end and x.role == ""), None)
        if unit_m is None or not unit_m.has("units"):
            s.bare_numbers.append(m)
            return True
        unit = self.lex.entry("units", unit_m.key("units"))
        assert m.value is not None
        q = self.lex.si(m.value, unit.key)
        unit_m.role = m.role = "path"
        if s.path is None or s.vague_path:  # a stated amount beats "a little" said before it
            s.path, s.vague_path = (q, self.doc[m.start : unit_m.end].text), False
            self.state.note(s.path[1], "path", f"{q}: a number followed by the unit '{unit_m.text}' ({unit.key})")
        return True

    def _vague_amount(self, m: Mention, s: Scan) -> bool:
        if not m.has("vague"):
            return False
        m.role = "path"
        if s.path is None:
            s.path, s.vague_path = (self._vague(s.entry, s.objects), m.text), True
            self.state.note(m.text, "path", f"{s.path[0]}: '{m.text}' is a vague amount, the lexicon's small step")
        return True

    def _vague(self, entry: Any, objects: list[tuple[Mention, str]]) -> Quantity:
        key = objects[0][1] if objects else ""
        is_joint = key in self.lex.category("objects") and self.lex.entry("objects", key).get("kind") == "joint"
        amount = self.lex.vague[quantity_of(entry, is_joint)]
        return self.lex.si(amount["value"], amount["unit"])

    def _way_of(
        self, way: str | None, path: tuple[Quantity, str] | None, last: SDC | None
    ) -> tuple[str | None, tuple[Quantity, str] | None]:
        """The way a clause goes, and its distance.

        The clause before's way carried on ("then another 1 cm"); a negative distance turned round ("move -10 mm
        along x": 10 mm backward).
        """
        directions = self.lex.category("directions")
        if last is not None and way is None and path is not None and last.place in directions:
            self.state.note("", "place", f"{last.place}: the way of the clause before, as its move carries on")
            way = last.place
        if path is not None and path[0].unit == "m" and path[0].value < 0 and way is not None and way in directions:
            return self._turned_round(way, path)
        return way, path

    def _turned_round(self, way: str, path: tuple[Quantity, str]) -> tuple[str, tuple[Quantity, str]]:
        """A negative distance along a way, as the opposite way and a positive distance (if it has one)."""
        directions = self.lex.category("directions")
        axis = [-a for a in directions[way].get("axis", ())]
        opposite = next((k for k, e in directions.items() if list(e.get("axis", ())) == axis and k != way), None)
        if opposite is None:
            return way, path
        self.state.note(
            path[1], "place", f"{opposite}: a negative distance {way.lower()} is a positive one {opposite.lower()}"
        )
        return opposite, (replace(path[0], value=-path[0].value), path[1])
