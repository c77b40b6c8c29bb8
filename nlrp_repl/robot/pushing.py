"""Contact pushing: "push the cup 10 cm to the left", "slide the book to the left side of the table".

Nothing is grasped: the fingers close, come down beside the object on the side away from the push,
push it along the table by the distance, back off a centimetre and lift away.  The fingers lean
into the push (`TILTS_RAD`) so that their tips, low on the object, touch it first, not the hand:
pushed low, a tall thing slides instead of tipping.  The sweep must stay on the table and clear of
the other objects seen; every motion goes through the controller's checks.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.robot import carrying, motion, regions
from nlrp_repl.robot.kinematics import rotation_top_down
from nlrp_repl.robot.plan import Plan, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

TILTS_RAD = (math.radians(30), math.radians(15), 0.0)
"""How far the closed fingers lean into the push from straight down, tried in order (near the base
the arm cannot lean them far; upright, the hand leads, which only a low object passes under)."""
FINGERS = np.array(
    [(sx * 0.0105, 0, 0.008) for sx in (1, -1)]
    + [(sx * 0.011, 0, -0.04) for sx in (1, -1)]
    + [(0, sy * 0.018, 0.008) for sy in (1, -1)]
    + [(0, sy * 0.028, -0.04) for sy in (1, -1)]
)
"""The closed fingers' outline in the TCP frame (z along the fingers) [m]: their tips, and where they meet the
hand (they widen upwards) — measured on the Panda's collision hull."""
TURNS_RAD = (0.0, math.pi, math.pi / 2, -math.pi / 2)
"""Headings of the hand tried, in order, about the push direction: its broad side across the push first
(the fingertips side by side), then along it (which suits low things: the hand passes over them)."""
TIP_HEIGHT_M = 0.012
"""The fingertips this high above the table while pushing [m]."""
GAP_M = 0.015
"""The fingertips start this far from the object's side [m]."""
SQUEEZE_M = 0.002
"""How much farther the hand goes than the distance: the contact gives a little [m]."""
BACK_OFF_M = 0.01
"""After the push, the hand backs off this much before it lifts (not to drag the object up) [m]."""
FINGERS_HALF_SPAN_M = 0.025
"""Half the width of the fingertips side by side, across the push [m]."""
TALL_M = 0.05
"""An object taller than this would meet the hand above the fingers, were it turned along the push [m]."""
NEARBY_M = 0.12
"""The hand comes down behind the object from above what stands this near its start [m]..."""
ABOVE_M = 0.08
"""... by this much [m]."""
SWEEP_STEP_M = 0.02
"""The sweep is checked for other objects every this much [m]."""


def reach_along(f: Footprint, direction: np.ndarray, strip_m: float = FINGERS_HALF_SPAN_M) -> float:
    """How far behind the object's centre, against a horizontal direction, the fingertips meet it [m].

    The fingertips sweep a strip `strip_m` either side of the line through the centre: a round object
    meets them at its radius; a box turned across the push meets them at the nearest point of its
    back within that strip (a corner, or its side where it crosses the centre line).
    """
    if f.wide_m - f.narrow_m < 0.01:
        return f.wide_m / 2
    narrow = np.array([math.cos(f.narrow_yaw_rad), math.sin(f.narrow_yaw_rad)])
    wide = np.array([-narrow[1], narrow[0]])
    half = np.array([f.narrow_m, f.wide_m]) / 2
    back = -np.array([direction[:2] @ narrow, direction[:2] @ wide])  # from the centre towards the hand
    across = np.array([-back[1], back[0]])
    reach = 0.0
    for s in np.linspace(-strip_m, strip_m, 9):
        origin = s * across
        if np.any(np.abs(origin) > half):
            continue  # the strip passes beside the box here
        exits = [(half[i] - origin[i] * np.sign(back[i])) / abs(back[i]) for i in range(2) if abs(back[i]) > 1e-9]
        reach = max(reach, min(exits))
    return reach


def pushing_rotation(direction: np.ndarray, turn_rad: float, tilt_rad: float) -> tuple[np.ndarray, float, float]:
    """The TCP orientation for a push (fingers down, leaning into it), and two distances from the TCP [m].

    How far the fingers lead it along the push, and how far their lowest point (a fingertip) is below it.
    Whether the hand above them would touch the object first is checked on the plan (`_hand_against`).
    """
    yaw = math.atan2(direction[1], direction[0]) + turn_rad
    yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
    axis = np.cross(np.array([0.0, 0.0, 1.0]), direction)
    rotation = pin.exp3(axis * tilt_rad) @ rotation_top_down(yaw)
    if rotation[:, 2] @ direction < 0:
        rotation = pin.exp3(-axis * tilt_rad) @ rotation_top_down(yaw)
    outline = FINGERS @ rotation.T
    return rotation, float(np.max(outline @ direction)), float(-np.min(outline[:, 2]))


def _direction(ctrl: Controller, sdc: SDC, key: str, f: Footprint) -> tuple[np.ndarray, float, str]:
    """The unit direction of the push, its length [m], and how to say it."""
    if sdc.place in ctrl.directions:
        axis = ctrl.directions[sdc.place]
        if abs(axis[2]) > 0.5:
            raise Unreachable(
                f"I can push the {key} along the table (left, right, forward, back), not {sdc.place.lower()}"
            )
        if sdc.path is not None and sdc.path.unit != "m":
            raise Unreachable(f"pushing the {key} needs a length (e.g. '10 cm'), not {sdc.path}")
        length = sdc.path.value if sdc.path is not None else carrying.default_length_m(ctrl.lexicon, "Push")
        if length < 0:
            axis, length = -axis, -length
        return axis / np.linalg.norm(axis), length, f"{motion.fmt_m(length)} {sdc.place.lower()}"
    if sdc.place in ctrl.regions:
        others = carrying.others_seen(ctrl, key)
        spot = regions.spot(ctrl, sdc.place, carrying.half_width_m(f), others)
        way = np.array([spot[0] - f.center[0], spot[1] - f.center[1], 0.0])
        length = float(np.linalg.norm(way))
        if length < 0.01:
            raise Unreachable(f"the {key} is at {regions.words(sdc.place)} already")
        return way / length, length, f"to {regions.words(sdc.place)}"
    flat = (k.lower() for k, a in ctrl.directions.items() if abs(a[2]) < 0.5)
    raise Unreachable(
        f"push the {key} which way? Give a direction ({listing(flat)})"
        " or a part of the table (its centre, a side or a corner, e.g. 'to the left side of the table')"
    )


def _check_sweep(ctrl: Controller, key: str, f: Footprint, direction: np.ndarray, length: float, way: str) -> None:
    """The object's path stays on the table and clear of the other objects seen."""
    radius = carrying.half_width_m(f)
    end = f.center[:2] + direction[:2] * length
    if not carrying.on_table(ctrl, end, radius):
        raise Unreachable(f"pushing the {key} {way} would push it off the table; nothing moved")
    others = carrying.others_seen(ctrl, key)
    steps = max(1, math.ceil(length / SWEEP_STEP_M))
    for i in range(1, steps + 1):
        blocked = carrying.in_the_way(f.center[:2] + direction[:2] * length * i / steps, radius, others)
        if blocked:
            raise Unreachable(f"pushing the {key} {way}: the {listing(blocked)} is in the way; nothing moved")


def _hand_against(ctrl: Controller, key: str, q: np.ndarray, shift: np.ndarray) -> str | None:
    """Which part of the arm but the fingers would touch the object at the push's end (None: only they do).

    Once the fingertips touch the object it moves with the hand, so where the two are at the end is where
    they were all along the push: one look there tells whether the hand, not the fingers, would shove it.
    """
    sim = ctrl.sim
    fingers = set(sim.scene.robot["finger_links"])
    state = sim.save()
    try:
        sim.pose_arm(q)
        sim.shift_object(key, shift)
        others = {b for k, b in sim.bodies.items() if k != key}
        return next((link for link, _ in sim.robot_hits(others, margin_m=0.003) if link not in fingers), None)
    finally:
        sim.restore(state)
        sim.forget(state)


def push(ctrl: Controller, sdc: SDC) -> Plan:
    """Push an object along the table with the closed fingers, by a distance that way or to a region."""
    key = ctrl.scene_object(sdc.object, "Push")
    if ctrl.holding is not None:
        what = f"the {key} is in the hand" if ctrl.holding == key else f"the hand holds the {ctrl.holding}"
        raise Unreachable(f"{what}: put it down first, pushing needs the hand free")
    if ctrl.sim.scene.object(key).fixed or ctrl.kinds.get(key) != "scene":
        raise Unreachable(f"the {key} cannot be pushed (it is fixed in place)")
    ctrl.surveyed()  # first: looking may move the arm
    f = ctrl.locate(key)
    direction, length, way = _direction(ctrl, sdc, key, f)
    _check_sweep(ctrl, key, f, direction, length, way)
    first: Unreachable | None = None
    tall = f.top_m - max(f.bottom_m, 0.0) > TALL_M
    turns = TURNS_RAD[:2] if tall else TURNS_RAD  # the hand along the push would run into a tall thing
    for tilt, turn in ((tilt, turn) for tilt in TILTS_RAD for turn in turns):
        try:
            segments = _pushing(ctrl, key, f, direction, length, way, turn, tilt)
        except Unreachable as exc:
            first = first or exc
            continue
        return Plan(segments, f"{key} pushed {way}")
    assert first is not None
    raise first


def _approach(
    ctrl: Controller,
    q0: np.ndarray,
    q_start: np.ndarray,
    start: np.ndarray,
    rotation: np.ndarray,
    rise: float,
    key: str,
) -> list[Segment]:
    """From where the arm is to the push's start: over it, then down in a straight line.

    Straight down, or back along the leaning fingers (away from the object as they rise); each planned
    upwards from the push's start and run backwards (so the arm arrives in the configuration found for
    the push), or downwards from above.  Near the base one of them may drift into a joint limit where
    another does not: the first that passes every check is taken.
    """
    label = f"coming down behind the {key}"
    back_up = -rotation[:, 2]
    first: Unreachable | None = None
    for way_up in (np.array([0.0, 0.0, 1.0]), back_up):
        above = start + way_up * rise / way_up[2]
        for upwards in (True, False):
            try:
                if upwards:
                    rows = motion.line(ctrl, q_start, above, rotation, label).q
                    assert rows is not None
                    rows = rows[::-1].copy()
                else:
                    q_above = motion.ik(ctrl, above, rotation, q_start, f"moving behind the {key}")
                    rows = motion.line(ctrl, q_above, start, rotation, label).q
                    assert rows is not None
                over = motion.joints_to(ctrl, q0, rows[0], f"moving behind the {key}")
            except Unreachable as exc:
                first = first or exc
                continue
            return [over, Segment("line", label, q=rows, goal_position=start, goal_rotation=rotation)]
    assert first is not None
    raise first


def _pushing(
    ctrl: Controller,
    key: str,
    f: Footprint,
    direction: np.ndarray,
    length: float,
    way: str,
    turn_rad: float,
    tilt_rad: float,
) -> list[Segment]:
    table_z = max(f.bottom_m, 0.0)
    rotation, lead, below = pushing_rotation(direction, turn_rad, tilt_rad)
    start = f.center.copy()
    start[:2] -= direction[:2] * (reach_along(f, direction) + GAP_M + lead)
    start[2] = table_z + TIP_HEIGHT_M + below
    nearby = [o.top_m for o in ctrl.surveyed().values() if carrying.distance_to_m(o, start) < NEARBY_M]
    rise = max([*nearby, f.top_m]) + ABOVE_M - start[2]
    q0 = ctrl.sim.arm_q()
    what = f"pushing the {key} {way}"
    segments = [Segment("gripper", "closing the fingers to push", opening_m=0.0)]
    # the arm's configuration there found by leaning the fingers step by step from straight down: solved
    # at once, the lean can land in a contorted one that has no room left to come down or push
    q_start = q0
    for share in (0.0, 0.5, 1.0):
        q_start = motion.ik(ctrl, start, pushing_rotation(direction, turn_rad, tilt_rad * share)[0], q_start, what)
    segments += _approach(ctrl, q0, q_start, start, rotation, rise, key)
    came_down = segments[-1].q
    assert came_down is not None
    end = start + direction * (GAP_M + length + SQUEEZE_M)
    # the fingertips touch it: checked below
    along = motion.line(ctrl, came_down[-1], end, rotation, what, ignore=(key,))
    segments.append(along)
    assert along.q is not None
    clash = _hand_against(ctrl, key, along.q[-1], direction * length)
    if clash is not None:
        raise Unreachable(f"{what} would press the {key} with the {clash}, not the fingertips; nothing moved")
    back = motion.line(ctrl, along.q[-1], end - direction * BACK_OFF_M, rotation, "backing off", ignore=(key,))
    segments.append(back)
    assert back.q is not None
    away = end - direction * BACK_OFF_M
    away[2] = max(f.top_m, end[2]) + 0.08
    segments.append(motion.line(ctrl, back.q[-1], away, rotation, f"lifting away from the {key}", ignore=(key,)))
    return segments
