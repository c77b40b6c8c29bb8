"""Grasping: how to take an object ("grab the cup") — which grasps to try, best first, and the grab's plan.

An object is located (by the controller's sight), offered grasps across its narrow side near its top,
and taken by the first grasp whose approach, reach down and lift pass every check: from where the arm
is, or else from its home pose.  The plan's closing carries how the object will be held (the TCP's height
above its bottom), for the executor to tell the hand once the fingers close on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import motion, stacking
from nlrp_repl.robot.kinematics import rotation_top_down
from nlrp_repl.robot.plan import Plan, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

LIFT_M = 0.15
"""After a grasp, the hand lifts the object this far [m]."""
OPENING_M = 0.08
"""The fingers' widest opening [m]."""
SIDE_SHIFT_M = 0.01
"""A round(-ish) object may be taken this far off its middle, beside the fingers, when a neighbour is in the way [m]."""


@dataclass(frozen=True)
class GraspPose:
    """Where and how to grasp: TCP position [m], yaw [rad], the object's width across the fingers [m]."""

    position: np.ndarray
    yaw_rad: float
    width_m: float
    height_above_bottom_m: float


def grasp_poses(ctrl: Controller, key: str) -> list[GraspPose]:
    """Ways to grasp an object, best first: its middle, across its narrow side, near its top.

    An object that fits the opening whichever way it is taken (round, or round-ish like the teddy
    bear) can be taken at any yaw: every 30° is offered, the one with most room for the fingers
    first, and then each 1 cm off its middle beside the fingers, so that a neighbour in the way of the
    hand does not rule the grasp out.  A long one is also offered a little off its middle along
    its length.
    """
    f = ctrl.locate(key, lambda seen: stacking.own_extent(ctrl.sim.scene, key, seen))  # on a stack: not the table
    z = max(f.top_m - 0.03, (f.top_m + f.bottom_m) / 2, f.bottom_m + 0.012)
    round_ = f.wide_m - f.narrow_m < 0.01
    turns = range(6) if round_ or f.wide_m <= OPENING_M - 0.008 else range(1)
    along = np.array([-math.sin(f.narrow_yaw_rad), math.cos(f.narrow_yaw_rad), 0.0])
    reach = max(0.0, f.wide_m / 2 - 0.035)
    # off the middle: a long one along its length; one taken at any yaw beside the fingers (a chord)
    shifts = [0.0, SIDE_SHIFT_M, -SIDE_SHIFT_M] if len(turns) > 1 else [0.0] if reach < 0.01 else [0.0, reach, -reach]
    scored: list[tuple[bool, float, int, GraspPose]] = []
    for shift in shifts:
        for k in turns:
            turn = k * math.pi / 6  # the fingers close across the narrow side turned by this
            width = f.narrow_m if round_ else f.narrow_m * abs(math.cos(turn)) + f.wide_m * abs(math.sin(turn))
            room = (OPENING_M - width) / 2
            yaw = f.narrow_yaw_rad + math.pi / 2 + turn  # the fingers close along the TCP's y axis
            yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2  # the hand is symmetric: keep |yaw| <= 90°
            closing = f.narrow_yaw_rad + turn
            beside = np.array([-math.sin(closing), math.cos(closing), 0.0]) if len(turns) > 1 else along
            center = np.array([f.center[0], f.center[1], z]) + shift * beside
            pose = GraspPose(center, yaw, width, float(z - f.bottom_m))
            scored.append((shift != 0.0, -round(room, 4), len(scored), pose))
    return [pose for *_, pose in sorted(scored, key=lambda t: t[:3])]


def grasp_pose(ctrl: Controller, key: str) -> GraspPose:
    """The preferred grasp of an object."""
    return grasp_poses(ctrl, key)[0]


def grab(ctrl: Controller, sdc: SDC) -> Plan:
    """Take the object `sdc.object` with the first grasp the arm can make; Unreachable with the first refusal."""
    key = ctrl.scene_object(sdc.object, "Grab")
    holding = ctrl.holding
    if holding == key:
        raise Unreachable(f"already holding the {key}")
    if holding is not None:
        raise Unreachable(f"already holding the {holding}: put it down first (e.g. 'put it in the box')")
    kind = ctrl.kinds.get(key)
    if kind not in ("scene",) or ctrl.sim.scene.object(key).fixed:
        raise Unreachable(f"the {key} cannot be picked up (it is a {kind or 'fixed'} object)")
    poses = grasp_poses(ctrl, key)
    narrowest = min(p.width_m for p in poses)
    if narrowest > OPENING_M - 0.004:
        raise Unreachable(f"the {key} is {narrowest * 100:.1f} cm wide, too wide for the 8 cm opening")
    poses = [p for p in poses if p.width_m <= OPENING_M - 0.004]
    first_problem: Unreachable | None = None
    for g in poses:
        try:
            return _grab_with(ctrl, key, g)
        except Unreachable as exc:
            first_problem = first_problem or exc
    assert first_problem is not None
    raise first_problem


def grasp_offset_of(plan: Plan) -> float:
    """How a grab's plan will hold its object: the TCP's height above the object's bottom [m]."""
    offsets = [s.grasp_offset_m for s in plan.segments if s.grasp_offset_m is not None]
    assert offsets, "a grab's plan closes the fingers on its object"
    return offsets[-1]


def _grab_with(ctrl: Controller, key: str, g: GraspPose) -> Plan:
    """The grasp from an approach above it, the arm's configuration there found from where it is.

    Or else from its home pose: from a far pose, such as the viewing one, the nearest configuration
    may leave too little joint range to reach down and lift.
    """
    q0 = ctrl.sim.arm_q()
    try:
        return _grab_from(ctrl, key, g, q0)
    except Unreachable as first:
        home = ctrl.sim.named_pose("home")
        if np.allclose(q0, home, atol=0.05):
            raise
        try:
            return _grab_from(ctrl, key, g, home)
        except Unreachable:
            raise first from None


def _grab_from(ctrl: Controller, key: str, g: GraspPose, seed: np.ndarray) -> Plan:
    rotation = rotation_top_down(g.yaw_rad)
    above = g.position + np.array([0.0, 0.0, motion.APPROACH_M])
    q0 = ctrl.sim.arm_q()
    q_above = motion.ik(ctrl, above, rotation, seed, f"the approach above the {key}")
    segments = [motion.joints_to(ctrl, q0, q_above, f"moving above the {key}")]
    segments.append(Segment("gripper", "opening", opening_m=OPENING_M))
    down = motion.line(ctrl, q_above, g.position, rotation, f"reaching down to the {key}", ignore=(key,))
    segments.append(down)
    segments.append(
        Segment("gripper", "closing", opening_m=0.0, effect=f"grasp:{key}", grasp_offset_m=g.height_above_bottom_m)
    )
    lift_to = g.position + np.array([0.0, 0.0, LIFT_M])
    assert down.q is not None
    up = motion.line(ctrl, down.q[-1], lift_to, rotation, f"lifting the {key}", ignore=(key,))
    up.effect = f"lift:{key}"
    segments.append(up)
    return Plan(segments, f"holding {key}")
