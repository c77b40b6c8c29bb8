"""Carrying an object to a spot on the table: "move the cup 5 cm to the left", "put the cup in the centre".

One plan from where the arm is: the grab (unless the object is already in the hand), then a carry
high enough to clear what is on the table, a straight descent, letting go and backing away.  Every
piece goes through the controller's checks before anything moves; a spot off the table, out of reach
or taken by another object is refused with what is in the way.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.robot import grasping, motion
from nlrp_repl.robot.plan import Plan, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

RELEASE_ABOVE_M = 0.012
"""The object's bottom this far above the table when the fingers open [m]."""
CLEARANCE_M = 0.1
"""The held object's bottom clears the tallest thing on the table by this much while carried [m]."""
SPOT_GAP_M = 0.015
"""The least gap between the object put down and any other object [m]."""
TABLE_MARGIN_M = 0.02
"""The object put down stays this far inside the table's edge [m]."""
CARRY_SPEED = 0.4
"""The share of the joints' top speeds the object is carried at: faster, it tilts in the grip and stays so
(a round thing pivots about the line between the fingers), and lands a centimetre off."""
DEFAULT_LENGTH_M = 0.10
"""When neither the command nor the lexicon gives a length."""


def default_length_m(lexicon: Lexicon, event: str) -> float:
    """The default length of an event (its `default_path.length`, else Move's), in metres."""
    events = lexicon.category("events")
    for key in (event, "Move"):
        entry = events.get(key)
        length = (entry.get("default_path") or {}).get("length") if entry is not None else None
        if length:
            return lexicon.si(length["value"], length["unit"]).value
    return DEFAULT_LENGTH_M


@dataclass
class InHand:
    """The object to carry, once taken: the segments that take it, the arm's configuration after them."""

    key: str
    segments: list[Segment]
    q: np.ndarray
    grasp_offset_m: float
    """The TCP's height above the object's bottom [m]."""
    footprint: Footprint
    """Where the object stood (or hangs) when the plan began."""


def take(ctrl: Controller, key: str) -> InHand:
    """The object in hand: planned as a grab from here, or the hand's own when it already holds it."""
    if ctrl.holding == key:
        q = ctrl.sim.arm_q()
        tcp = ctrl.kin.fk(q).translation
        size = ctrl.size_of(key)  # its shape; it hangs below the TCP
        bottom = float(tcp[2] - ctrl.hand.grasp_offset_m)
        here = Footprint(
            np.array([tcp[0], tcp[1], bottom + (size.top_m - size.bottom_m) / 2]),
            size.narrow_yaw_rad,
            size.narrow_m,
            size.wide_m,
            bottom,
            bottom + size.top_m - size.bottom_m,
        )
        return InHand(key, [], q, ctrl.hand.grasp_offset_m, here)
    if ctrl.holding is not None:
        raise Unreachable(f"holding the {ctrl.holding}, not the {key}: put the {ctrl.holding} down first")
    grab = grasping.grab(ctrl, SDC("Grab", "task", object=key))
    last = grab.segments[-1].q
    assert last is not None, "a grab ends with a lift"
    return InHand(key, list(grab.segments), last[-1], grasping.grasp_offset_of(grab), ctrl.located[key])


def others_seen(ctrl: Controller, key: str) -> dict[str, Footprint]:
    """Everything seen on the table but the object being carried (and what the hand holds)."""
    return {k: f for k, f in ctrl.surveyed().items() if k != key}


def distance_to_m(f: Footprint, xy: np.ndarray) -> float:
    """How far a point (x, y) is from an object's footprint: its circle if round, else its turned box [m]."""
    offset = np.asarray(xy)[:2] - f.center[:2]
    if f.wide_m - f.narrow_m < 0.01:
        return max(0.0, float(np.linalg.norm(offset)) - f.wide_m / 2)
    narrow = np.array([math.cos(f.narrow_yaw_rad), math.sin(f.narrow_yaw_rad)])
    local = np.array([offset @ narrow, offset @ np.array([-narrow[1], narrow[0]])])
    outside = np.maximum(np.abs(local) - np.array([f.narrow_m, f.wide_m]) / 2, 0.0)
    return float(np.linalg.norm(outside))


def in_the_way(spot: np.ndarray, half_width_m: float, others: dict[str, Footprint]) -> list[str]:
    """The objects a round thing of that half-width put down at `spot` (x, y) would touch, or come too near."""
    return sorted(k for k, f in others.items() if distance_to_m(f, spot) < half_width_m + SPOT_GAP_M)


def on_table(ctrl: Controller, spot: np.ndarray, half_width_m: float) -> bool:
    """Whether a thing of that half-width at `spot` (x, y) stands wholly on the table, inside its margin."""
    scene = ctrl.sim.scene
    half = np.array(scene.table_size[:2]) / 2 - half_width_m - TABLE_MARGIN_M
    return bool(np.all(np.abs(np.asarray(spot[:2]) - np.array(scene.table_center_xy)) <= half))


def half_width_m(f: Footprint) -> float:
    """The radius of the circle round an object's footprint [m]."""
    return math.hypot(f.narrow_m, f.wide_m) / 2 if f.wide_m - f.narrow_m >= 0.01 else f.wide_m / 2


def put_down(ctrl: Controller, held: InHand, spot: np.ndarray, words: str) -> list[Segment]:
    """From the configuration after taking it: carry the object above `spot` (x, y), lower it, let go, back away.

    When the grab is still to come, the object is not yet where the hand will hold it: it is left out of
    the checks (the arm's own are made); when it is in the hand already, it is checked along with the arm.
    """
    load = (held.key,) if held.segments else ()
    with ctrl.hand.supposing(held.key, held.grasp_offset_m):
        q = held.q
        start = ctrl.kin.fk(q)
        rotation = start.rotation
        target = np.array([spot[0], spot[1], held.grasp_offset_m + RELEASE_ABOVE_M])
        tallest = max((f.top_m for f in others_seen(ctrl, held.key).values()), default=0.0)
        carry_z = max(start.translation[2], target[2] + motion.APPROACH_M, tallest + CLEARANCE_M + held.grasp_offset_m)
        segments: list[Segment] = []
        if carry_z > start.translation[2] + 0.01:
            up = start.translation.copy()
            up[2] = carry_z
            seg = motion.line(ctrl, q, up, rotation, f"lifting the {held.key}", ignore=load)
            segments.append(seg)
            assert seg.q is not None
            q = seg.q[-1]
        above = np.array([target[0], target[1], carry_z])
        q_above = motion.ik(ctrl, above, rotation, q, f"carrying the {held.key} {words}")
        segments.append(motion.joints_to(ctrl, q, q_above, f"carrying the {held.key} {words}", load, CARRY_SPEED))
        down = motion.line(ctrl, q_above, target, rotation, f"lowering the {held.key} {words}", ignore=load)
        down.lands = "Table"  # let down onto the table: leaving the fingers there is a put, not a slip
        segments.append(down)
        segments.append(Segment("gripper", "letting go", opening_m=0.08, effect="release"))
        assert down.q is not None
        retreat = target + np.array([0.0, 0.0, motion.APPROACH_M])
        segments.append(motion.line(ctrl, down.q[-1], retreat, rotation, "backing away", ignore=(held.key,)))
    return segments


SPOTS_TRIED = 6
"""Of the free spots offered, how many are planned before the first refusal stands."""


def carry_to(ctrl: Controller, key: str, spots_for: Callable[[InHand], tuple[list[np.ndarray], str]]) -> Plan:
    """Take the object (unless held), and put it down at the first of its spots the arm can reach.

    `spots_for` gives the spots (best first) and how to say where, from where the object was.
    """
    ctrl.surveyed()  # first, with the hand free: looking may move the arm, and the grab starts from there
    held = take(ctrl, key)
    spots, words = spots_for(held)
    first: Unreachable | None = None
    for spot in spots[:SPOTS_TRIED]:
        try:
            return Plan([*held.segments, *put_down(ctrl, held, spot, words)], f"{key} put down {words}")
        except Unreachable as exc:
            first = first or exc
    assert first is not None, "spots_for offers at least one spot or refuses"
    raise first


def move_by(ctrl: Controller, sdc: SDC) -> Plan:
    """Move an object by an offset ("move the cup 5 cm to the left"): the object ends that far that way."""
    key = ctrl.scene_object(sdc.object, "Move")
    if ctrl.sim.scene.object(key).fixed or ctrl.kinds.get(key) != "scene":
        raise Unreachable(f"the {key} cannot be moved (it is fixed in place)")
    assert sdc.place is not None
    axis = ctrl.directions[sdc.place]
    if abs(axis[2]) > 0.5:
        raise Unreachable(
            f"I can move the {key} along the table (left, right, forward, back), not {sdc.place.lower()};"
            f" to lift it, say 'lift the {key.lower()}'"
        )
    length = sdc.path.value if sdc.path is not None else default_length_m(ctrl.lexicon, "Move")
    if sdc.path is not None and sdc.path.unit != "m":
        raise Unreachable(f"moving the {key} needs a length (e.g. '5 cm'), not {sdc.path}")
    way = f"{motion.fmt_m(length)} {sdc.place.lower()}"

    def spot_for(held: InHand) -> tuple[list[np.ndarray], str]:
        spot = held.footprint.center[:2] + axis[:2] * length
        radius = half_width_m(held.footprint)
        if not on_table(ctrl, spot, radius):
            raise Unreachable(f"moving the {key} {way} would take it off the table; nothing moved")
        blocked = in_the_way(spot, radius, others_seen(ctrl, key))
        if blocked:
            raise Unreachable(
                f"moving the {key} {way} would put it on the {listing(blocked)}; try a shorter move or another way"
            )
        return [spot], way

    plan = carry_to(ctrl, key, spot_for)
    return Plan(plan.segments, f"{key} moved {way}")
