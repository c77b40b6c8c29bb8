"""The facts of a transcript turn: what it produced, which are worth recording, whether one was reproduced.

What a turn produced: its status, clauses, what is held, where things are, the hand's pose.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

from nlrp_repl.commands import CommandResult
from nlrp_repl.domain import SDC, Reply

FACT_KEYS = (
    "status", "clause", "taught", "reason", "answer", "holding", "in", "on", "next_to",
    "tcp", "moved", "joint", "yaw", "gripper", "open", "output", "error",
)  # fmt: skip
"""The facts a transcript may expect (what `facts` produces)."""

_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_TOLERANCE = rf"(?:\s*±\s*{_NUMBER})?"
_NUMERIC_FACTS = {
    "tcp": (
        re.compile(rf"{_NUMBER}\s+{_NUMBER}\s+{_NUMBER}{_TOLERANCE}"),
        "x y z ±tolerance [m], e.g. 0.3 0 0.4 ±0.01",
    ),
    "moved": (re.compile(rf"{_NUMBER}\s+{_NUMBER}\s+{_NUMBER}{_TOLERANCE}"), "dx dy dz ±tolerance [m]"),
    "joint": (re.compile(rf"\d+\s+{_NUMBER}{_TOLERANCE}"), "JOINT angle ±tolerance [deg], e.g. 4 -125 ±1"),
    "yaw": (re.compile(rf"{_NUMBER}{_TOLERANCE}"), "angle ±tolerance [deg], e.g. 90 ±1"),
    "open": (
        re.compile(rf"\w+\s+{_NUMBER}{_TOLERANCE}"),
        "OBJECT share ±tolerance (0 shut, 1 open), e.g. Drawer 1 ±0.05",
    ),
}
TCP_TOLERANCE_M = 0.01
OPEN_TOLERANCE = 0.05
"""How near a drawer's expected opening (a share of its travel) the replay must come."""
ANGLE_TOLERANCE_DEG = 1.0


def fact_problem(key: str, value: str) -> str | None:
    """Why an expected fact cannot be checked (an unknown key, a number that is not one), or None."""
    if key not in FACT_KEYS:
        return f"'{key}' is not a fact a transcript checks; valid: {', '.join(FACT_KEYS)}"
    if key in _NUMERIC_FACTS:
        pattern, form = _NUMERIC_FACTS[key]
        if not pattern.fullmatch(value):
            return f"'{key}: {value}' is not {form}"
    return None


def clause_fact(c: SDC) -> str:
    """A clause as one fact line: the event and the fields that are set."""
    parts = [c.event]
    for name in ("object", "place", "relation", "joint"):
        value = getattr(c, name)
        if value is not None:
            parts.append(f"{name}={value}")
    if c.attributes:
        parts.append(f"attributes={','.join(c.attributes)}")
    if c.place_attributes:
        parts.append(f"place_attributes={','.join(c.place_attributes)}")
    if c.path is not None and "path" not in c.defaults:
        parts.append(f"path={c.path.value:.4g}{c.path.unit}")
    if c.absolute:
        parts.append("absolute")  # a target ("to 20 degrees"), not a step
    if not c.object_known:
        parts.append("object_known=false")
    if c.origin is not None:
        parts.append(f"from={c.origin}")  # a step of a taught procedure
    return " ".join(parts)


def facts(
    reply: Reply | None,
    result: CommandResult | None,
    world: dict[str, Any] | None,
    tcp_before: list[float] | None = None,
) -> list[tuple[str, str]]:
    """The facts compared for one turn (`moved` only when the TCP before the turn is given)."""
    out: list[tuple[str, str]] = []
    if result is not None and reply is None and result.lines:
        out.append(("output", result.lines[0]))
    if reply is not None:
        out.append(("status", reply.status))
        out.extend(("clause", clause_fact(c)) for c in reply.parse.clauses)
        taught = reply.parse.taught
        if reply.status in ("taught", "forgotten") and taught is not None:
            meaning = " then ".join(taught.steps) if taught.steps else taught.meaning
            value = f"{taught.word} = {meaning} ({taught.category})" if meaning else f"forgot {taught.word}"
            out.append(("taught", value))
        if reply.reason:
            out.append(("reason", "~" + reply.reason[:60]))
        if reply.answer:
            out.append(("answer", "~" + reply.answer[:60]))
    if world is not None:
        named = {c.object for c in reply.parse.clauses if c.object} if reply is not None else set()
        out.append(("holding", world["holding"] or "none"))
        for key, o in world["objects"].items():
            if o["in"]:
                out.append(("in", f"{key} {o['in']}"))
            elif o["on"] and (o["on"] != "Table" or key in named):
                out.append(("on", f"{key} {o['on']}"))
        for key in sorted(named & set(world["objects"])):
            out.extend(("next_to", f"{key} {other}") for other in world["objects"][key].get("next_to", []))
        for key, o in world["objects"].items():
            if "open" in o:  # an articulated thing: how far it is open
                out.append(("open", f"{key} {o['open']:.2f} ±{OPEN_TOLERANCE:g}"))
        out.extend(_commanded(reply.parse.clauses if reply is not None else [], world))
        x, y, z = world["tcp"]["position"]
        out.append(("tcp", f"{x:.3f} {y:.3f} {z:.3f} ±{TCP_TOLERANCE_M}"))
        if tcp_before is not None:
            dx, dy, dz = (a - b for a, b in zip(world["tcp"]["position"], tcp_before, strict=True))
            out.append(("moved", f"{dx:.3f} {dy:.3f} {dz:.3f} ±{TCP_TOLERANCE_M}"))
    return out


def _commanded(clauses: Sequence[SDC], world: dict[str, Any]) -> list[tuple[str, str]]:
    """What the clauses command, where it is not a position: a joint's angle, the hand's yaw, the gripper."""
    out: list[tuple[str, str]] = []
    for c in clauses:
        if c.joint is not None and 1 <= c.joint <= len(world["joints_deg"]):
            out.append(("joint", f"{c.joint} {world['joints_deg'][c.joint - 1]:.1f} ±{ANGLE_TOLERANCE_DEG:g}"))
        elif c.event == "Rotate":
            out.append(("yaw", f"{math.degrees(world['tcp']['rpy'][2]):.1f} ±{ANGLE_TOLERANCE_DEG:g}"))
        elif c.event in ("Open", "Close") and not _about_a_thing(c):
            opening = world["gripper_opening_m"]
            out.append(("gripper", "closed" if opening < 0.002 else "open" if opening > 0.075 else "partly open"))
    return out


def _about_a_thing(c: SDC) -> bool:
    """Whether an Open or Close is of a thing on the table ("open the drawer"), not of the gripper."""
    return c.object is not None and c.object not in ("Gripper", "Fingers")


def recorded(reply: Reply | None, turn_facts: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The facts worth writing down: no hand position after a task-level input (grab, put), nor a distance.

    Opening or closing a drawer is about the drawer too: what counts is how far it is open.
    """
    task = reply is not None and bool(reply.parse.clauses)
    task = task and all(c.level == "task" or _about_a_thing(c) for c in reply.parse.clauses)  # type: ignore[union-attr]
    return [(k, v) for k, v in turn_facts if k != "moved" and not (task and k == "tcp")]


def matches(key: str, expected: str, actual: list[str]) -> bool:
    """Whether an expected fact is among the actual values of its key (within its tolerance, for numbers)."""
    if key in ("reason", "answer") and expected.startswith("~"):
        return any(expected[1:].strip() in a.lstrip("~") for a in actual)
    if key == "output" and expected.startswith("~"):
        return any(expected[1:].strip() in a for a in actual)
    if key == "next_to":
        return expected in actual or " ".join(reversed(expected.split())) in actual
    if key in ("joint", "yaw"):
        return any(_angle_matches(expected, a, joint=key == "joint") for a in actual)
    if key == "open":
        return any(_open_matches(expected, a) for a in actual)
    if key in ("tcp", "moved"):
        want = [float(v) for v in expected.replace("±", " ").split()]
        tol = want[3] if len(want) > 3 else TCP_TOLERANCE_M
        for a in actual:
            got = [float(v) for v in a.replace("±", " ").split()[:3]]
            if all(abs(g - w) <= tol for g, w in zip(got, want[:3], strict=True)):
                return True
        return False
    return expected in actual


def _open_matches(expected: str, actual: str) -> bool:
    """`OBJECT share ±tol` against `OBJECT share`: the same object, the share within the tolerance."""
    want, got = expected.replace("±", " ").split(), actual.replace("±", " ").split()
    tolerance = float(want[2]) if len(want) > 2 else OPEN_TOLERANCE
    return want[0] == got[0] and abs(float(got[1]) - float(want[1])) <= tolerance


def _angle_matches(expected: str, actual: str, joint: bool) -> bool:
    """`[N] angle ±tol` against `[N] angle` [deg]: the same joint (if `joint`), the angle within the tolerance."""
    want, got = expected.replace("±", " ").split(), actual.replace("±", " ").split()
    if joint and want[:1] != got[:1]:
        return False
    i = 1 if joint else 0
    tol = float(want[i + 1]) if len(want) > i + 1 else ANGLE_TOLERANCE_DEG
    diff = (float(got[i]) - float(want[i]) + 180.0) % 360.0 - 180.0  # a heading is the same a turn later
    return abs(diff) <= tol
