"""The operational-space and joint-space planners: "move forward 30 cm", "rotate the gripper 45 degrees".

Also "move above the box" and "move joint 3 by 15 degrees".  Operational moves are straight TCP lines
(the hand's orientation kept) or turns of the gripper about the vertical (in pieces of at most 90°, so that
a long turn winds the wrist); a joint move turns one joint, the others still.  Each is refused with the
range it leaves, before anything moves.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.robot import motion, placing
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller


def translate(ctrl: Controller, sdc: SDC) -> Plan:
    """The TCP along a direction by a length, or over (or next to) a seen object, on a straight line."""
    if sdc.relation is not None and sdc.place in ctrl.sim.bodies:
        found, _ = ctrl.surveyed_place(sdc.place)  # first: looking may move the arm
        target = np.array([found.center[0], found.center[1], found.top_m + motion.APPROACH_M])
        what = f"moving {placing.rel_words(sdc.relation)} the {sdc.place}"
        if sdc.relation == "NextTo":
            target = placing.beside(ctrl, sdc.place, "NextTo", 0.03) + np.array([0, 0, motion.APPROACH_M])
        q0 = ctrl.sim.arm_q()
        segment = motion.line(ctrl, q0, target, ctrl.kin.fk(q0).rotation, what)
        return Plan([segment], f"TCP moved above the {sdc.place}")
    q0 = ctrl.sim.arm_q()
    start = ctrl.kin.fk(q0)
    if sdc.place not in ctrl.directions:
        raise Unreachable(f"Move needs a direction: {listing(ctrl.directions)}")
    assert sdc.path is not None and sdc.path.unit == "m", "the language core gives every Move a length"
    axis = ctrl.directions[sdc.place]
    goal = start.translation + axis * sdc.path.value
    what = f"{sdc.place.lower()} {motion.fmt_amount_m(sdc.path.value)}"
    segment = motion.line(ctrl, q0, goal, start.rotation, what)
    return Plan([segment], f"TCP moved {sdc.path.value:.3f} m {sdc.place.lower()}")


def rotate(ctrl: Controller, sdc: SDC) -> Plan:
    """Turn the gripper about the vertical, in pieces of at most 90° so that a long turn winds the wrist.

    A turn the wrist's range cannot take from where it is is refused with that range.
    """
    assert sdc.path is not None and sdc.path.unit == "deg"
    angle = math.radians(sdc.path.value) * (ctrl.senses.get(sdc.place or "", 0.0) or 1.0)
    q0 = ctrl.sim.arm_q()
    start = ctrl.kin.fk(q0)
    what = f"turning the gripper {math.degrees(angle):+.0f}°"
    if abs(angle) < 1e-9:
        raise Unreachable(f"{what} would not move anything; give a turn, e.g. 'rotate the gripper 30 degrees'")
    # the wrist turns the other way when the hand looks down (the TCP's z axis points down)
    sense = -1.0 if start.rotation[2, 2] < 0 else 1.0
    wrist, lo, hi = q0[6], ctrl.sim.lower[6], ctrl.sim.upper[6]
    turns = sorted(((lo - wrist) * sense, (hi - wrist) * sense))
    range_words = (
        f"the wrist (joint 7) turns from {math.degrees(lo):.0f}° to {math.degrees(hi):.0f}° and is at"
        f" {math.degrees(wrist):.0f}°, so from here the gripper turns between {math.degrees(turns[0]):+.0f}°"
        f" and {math.degrees(turns[1]):+.0f}°"
    )
    if not turns[0] - 0.02 <= angle <= turns[1] + 0.02:
        raise Unreachable(f"{what} is past the wrist's range: {range_words}; nothing moved")
    pieces = max(1, math.ceil(abs(angle) / math.radians(90)))
    segments, q, rotation = [], q0, start.rotation
    for _ in range(pieces):
        rotation = motion.turned_about_vertical(rotation, angle / pieces)
        try:
            segment = motion.line(ctrl, q, start.translation, rotation, what)
        except Unreachable as exc:
            raise Unreachable(f"{exc} ({range_words})") from None
        assert segment.q is not None
        segments.append(segment)
        q = segment.q[-1]
    return Plan(segments, f"gripper turned {math.degrees(angle):+.1f}°")


def joint(ctrl: Controller, sdc: SDC) -> Plan:
    """One joint by an angle, the others still; refused past that joint's limits (named in degrees)."""
    assert sdc.joint is not None and sdc.path is not None
    angle = math.radians(sdc.path.value) * (ctrl.senses.get(sdc.place or "", 0.0) or 1.0)
    q0 = ctrl.sim.arm_q()
    q1 = q0.copy()
    j = sdc.joint - 1
    q1[j] += angle
    lower, upper = ctrl.sim.lower, ctrl.sim.upper
    if not lower[j] <= q1[j] <= upper[j]:
        raise Unreachable(
            f"joint {sdc.joint} by {math.degrees(angle):+.0f}° would reach {math.degrees(q1[j]):.0f}°,"
            " past its limits"
            f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°;"
            f" it is at {math.degrees(q0[j]):.0f}°)"
        )
    segment = motion.joints_to(ctrl, q0, q1, f"joint {sdc.joint} by {math.degrees(angle):+.0f}°")
    return Plan([segment], f"joint {sdc.joint} moved {math.degrees(angle):+.1f}°")
