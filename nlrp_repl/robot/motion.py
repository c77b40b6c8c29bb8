"""The checked motions every planner is built of: a straight TCP line, a joint move, an IK solve.

Each is checked before it is offered — reach from the shoulder, the table top, joint limits, and
collisions of the arm and of what the hand holds with the table and the objects, sampled along the
path — and refused with a reason in the user's terms otherwise.  The world is left as it was.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import trajectory as traj
from nlrp_repl.robot.plan import Segment
from nlrp_repl.robot.safety import REACH_M

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

APPROACH_M = 0.12
"""The hand comes down onto a grasp or a place from this far above it [m]."""
SHOULDER = np.array([0.0, 0.0, 0.333])
"""Where the arm's reach is measured from, in the base frame [m]."""
MIN_TCP_Z_M = 0.008
"""The TCP keeps at least this far above the table top [m]."""
IK_TOLERANCE_M = 1e-3
"""A line whose IK leaves the path by more than this is out of reach [m]."""
CHECK_EVERY = 6
"""A motion is checked for collisions every this many ticks (and at its end)."""


def fmt_m(value: float) -> str:
    """A length as a user reads it: '5 cm', '1.20 m'."""
    return f"{value * 100:.0f} cm" if abs(value) < 1 else f"{value:.2f} m"


def fmt_amount_m(value: float) -> str:
    """An amount as the user gave it: 37.5 cm, not 38 cm."""
    return f"{round(value * 100, 1):g} cm" if abs(value) < 1 else f"{value:.2f} m"


def check(
    ctrl: Controller, q: np.ndarray, what: str, ignore: tuple[str, ...] = (), load_ignore: tuple[str, ...] | None = None
) -> None:
    """Joint limits and collisions along a sampled trajectory; Unreachable names the first problem.

    What the hand holds is carried along and checked too (unless `ignore` names it: it is let go of
    first), against everything but `load_ignore` (default: `ignore`) and what it touches already.
    """
    sim, holding = ctrl.sim, ctrl.hand.holding
    lower, upper = sim.lower, sim.upper
    bad = np.where((q < lower - 1e-6) | (q > upper + 1e-6))
    if bad[0].size:
        j = int(bad[1][0])
        raise Unreachable(
            f"{what} would take joint {j + 1} to {math.degrees(q[bad[0][0], j]):.0f}°, past its limits"
            f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°)"
        )
    ignore_ids = {sim.bodies[k] for k in ignore if k in sim.bodies}
    if holding:
        ignore_ids.add(sim.bodies[holding])
    # what already touches the hand (just let go of, or leaning on it) is where the motion starts, not a collision
    ignore_ids |= {
        sim.bodies[k]
        for k in sim.object_keys()
        if any(sim.in_contact(sim.robot, sim.bodies[k], link) for link in (*sim.finger_links, sim.hand_link))
    }
    load = holding if holding in sim.bodies and holding not in ignore else None
    load_ignore_ids: set[int] = set()
    if load is not None:
        names = ignore if load_ignore is None else load_ignore
        load_ignore_ids = {sim.bodies[k] for k in names if k in sim.bodies} | sim.touching(load)
        grip = sim.grip_of(load)
    state = sim.save()
    try:
        for i in [*range(0, len(q), CHECK_EVERY), len(q) - 1]:
            sim.pose_arm(q[i])
            hits = sim.robot_hits(ignore_ids)
            if hits:
                link, body = hits[0]
                where = "the table" if body == "Table" else f"the {body}"
                raise Unreachable(f"{what} would hit {where} (with {link}); nothing moved")
            if load is not None:
                sim.carry(load, grip)
                knocked = sim.body_hits(load, load_ignore_ids)
                if knocked:
                    where = "the table" if knocked[0] == "Table" else f"the {knocked[0]}"
                    raise Unreachable(f"{what} would knock the {load} in the hand against {where}; nothing moved")
    finally:
        sim.restore(state)
        sim.forget(state)


def reachable(position: np.ndarray, what: str) -> None:
    """Unreachable if the TCP cannot be at `position` [m]: too far from the shoulder, in or too near the table."""
    distance = float(np.linalg.norm(position - SHOULDER))
    if distance > REACH_M:
        raise Unreachable(
            f"{what} is out of reach: that point is {distance:.2f} m from the shoulder and the arm reaches about"
            f" {REACH_M:.2f} m"
        )
    if position[2] < 0:
        raise Unreachable(
            f"{what} would go through the table: the hand would end {fmt_m(-position[2])} below the table top"
        )
    if position[2] < MIN_TCP_Z_M:
        raise Unreachable(
            f"{what} would take the hand to {fmt_amount_m(position[2])} above the table top; it keeps at least"
            f" {fmt_amount_m(MIN_TCP_Z_M)} above it"
        )


def line(
    ctrl: Controller,
    q0: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    what: str,
    ignore: tuple[str, ...] = (),
    load_ignore: tuple[str, ...] | None = None,
) -> Segment:
    """A checked straight TCP line from the arm at `q0` to `position` [m] and `rotation`."""
    reachable(position, what)
    path = traj.cartesian_line(ctrl.kin, q0, position, rotation, ctrl.sim.hz)
    if path.worst_error_m > IK_TOLERANCE_M or path.worst_rotation_rad > 0.02:
        raise Unreachable(
            f"{what} is out of reach along a straight line: the arm's joint limits stop it"
            f" {fmt_m(path.worst_error_m)} short of the path"
        )
    check(ctrl, path.q, what, ignore, load_ignore)
    return Segment("line", what, q=path.q, goal_position=position, goal_rotation=rotation)


def joints_to(
    ctrl: Controller, q0: np.ndarray, q1: np.ndarray, what: str, ignore: tuple[str, ...] = (), speed: float = 1.0
) -> Segment:
    """A checked joint-space move from `q0` to `q1` [rad], at `speed` (a share of the joints' top speeds)."""
    q = traj.joint_move(q0, q1, ctrl.kin.velocity_limit * speed, ctrl.sim.hz)
    check(ctrl, q, what, ignore)
    return Segment("joints", what, q=q, goal_q=q1)


def ik(ctrl: Controller, position: np.ndarray, rotation: np.ndarray, q0: np.ndarray, what: str) -> np.ndarray:
    """An arm configuration [rad] that puts the TCP at `position` [m] and `rotation`: near `q0`, else near home."""
    reachable(position, what)
    for seed, restarts in ((q0, 0), (ctrl.sim.named_pose("home"), 4)):
        result = ctrl.kin.ik(position, rotation, seed, restarts=restarts)
        if result.converged:
            return result.q
    raise Unreachable(f"{what} is out of reach: no arm configuration puts the hand there within the joint limits")


def turned_about_vertical(rotation: np.ndarray, turn_rad: float) -> np.ndarray:
    """An orientation turned about the base frame's vertical by `turn_rad`."""
    c, s = math.cos(turn_rad), math.sin(turn_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rotation
