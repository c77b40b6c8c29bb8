"""Targets, not steps: "move joint 3 to 45 degrees", "set the wrist to 90 degrees", "turn the gripper to 90 degrees".

An absolute SDC (`absolute=True`) names where a joint, or the gripper's heading about the vertical,
should end up; the relative planners of the controller then do the moving and the checking.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from nlrp_repl.domain import SDC, Quantity
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import motion, spaces
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

ALREADY_DEG = 0.5
"""Closer than this to the target, nothing needs to move [deg]."""


def _target_deg(ctrl: Controller, sdc: SDC) -> float:
    assert sdc.path is not None and sdc.path.unit == "deg", "the language core gives every target an angle"
    # "to 30 degrees clockwise": the sense of a direction word, as for a step
    return sdc.path.value * (ctrl.senses.get(sdc.place or "", 0.0) or 1.0)


def joint_to(ctrl: Controller, sdc: SDC) -> Plan:
    """One joint to an angle, the others still; refused outside that joint's limits (named in degrees)."""
    assert sdc.joint is not None
    j, target = sdc.joint - 1, _target_deg(ctrl, sdc)
    lower, upper = math.degrees(ctrl.sim.lower[j]), math.degrees(ctrl.sim.upper[j])
    q0 = ctrl.sim.arm_q()
    now = math.degrees(q0[j])
    if not lower <= target <= upper:
        raise Unreachable(
            f"joint {sdc.joint} cannot go to {target:.0f}°: it turns from {lower:.0f}° to {upper:.0f}°"
            f" (it is at {now:.0f}°); nothing moved"
        )
    if abs(target - now) < ALREADY_DEG:
        return Plan([], f"joint {sdc.joint} already at {target:.0f}°")
    q1 = q0.copy()
    q1[j] = math.radians(target)
    segment = motion.joints_to(ctrl, q0, q1, f"joint {sdc.joint} to {target:.0f}°")
    return Plan([segment], f"joint {sdc.joint} at {target:.1f}° (moved {target - now:+.1f}°)")


def gripper_yaw_deg(ctrl: Controller) -> float:
    """The gripper's heading about the vertical now [deg]: where the TCP's x axis points, seen from above."""
    rotation = ctrl.kin.fk(ctrl.sim.arm_q()).rotation
    return math.degrees(math.atan2(rotation[1, 0], rotation[0, 0]))


def yaw_to(ctrl: Controller, sdc: SDC) -> Plan:
    """The gripper turned about the vertical to a heading (0° = as at home, anticlockwise positive).

    The shorter way round first; if the wrist's range rules it out, the longer way.
    """
    target = _target_deg(ctrl, sdc)
    now = gripper_yaw_deg(ctrl)
    turn = (target - now + 180.0) % 360.0 - 180.0
    if abs(turn) < ALREADY_DEG:
        return Plan([], f"gripper already turned to {target:.0f}°")
    first: Unreachable | None = None
    for step in (turn, turn - math.copysign(360.0, turn)):
        relative = replace(sdc, path=Quantity(step, "deg"), place=None, absolute=False)
        try:
            plan = spaces.rotate(ctrl, relative)
        except Unreachable as exc:
            first = first or exc
            continue
        return Plan(plan.segments, f"gripper turned to {target:.0f}° ({step:+.1f}°)", plan.followups)
    assert first is not None
    raise Unreachable(f"the gripper cannot turn to {target:.0f}° from {now:.0f}°: {first}")
