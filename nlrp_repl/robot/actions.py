"""The action level: open, close, home, recover — and the move to the viewing pose, to look first.

Opening while holding something lets go of it; closing on an object takes it (the executor finds
what the fingers closed on).  Recovering backs the hand off upwards if it can and returns to the safe
(home) pose.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import motion
from nlrp_repl.robot import trajectory as traj
from nlrp_repl.robot.grasping import OPENING_M
from nlrp_repl.robot.plan import Plan, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

HOLDING_SPEED = 0.3
"""The share of the joints' top speeds used to move to look while holding something."""


def open_hand(ctrl: Controller, sdc: SDC) -> Plan:
    """Open the fingers (letting go of what they hold); "open the bottle" (a cap, a lid) is refused."""
    _own_hand(ctrl, sdc, "open")
    effect = "release" if ctrl.holding else None
    what = f"let go of the {ctrl.holding}" if ctrl.holding else "gripper open"
    return Plan([Segment("gripper", "opening", opening_m=OPENING_M, effect=effect)], what)


def close_hand(ctrl: Controller, sdc: SDC) -> Plan:
    """Close the fingers; if they close on an object, the hand holds it (as after a grab)."""
    _own_hand(ctrl, sdc, "close")
    return Plan([Segment("gripper", "closing", opening_m=0.0, effect="close")], "gripper closed")


def _own_hand(ctrl: Controller, sdc: SDC, verb: str) -> None:
    """Unreachable unless the SDC opens or closes the hand itself (or, opening, lets go of what it holds).

    What opens or closes at the action level is the gripper: "open the bottle" or "close the box" asks for a cap
    or a lid, which this hand cannot work, and "let go of the cup" while holding the bottle must not drop it.
    """
    thing = sdc.object
    if thing is None or ctrl.kinds.get(thing) == "robot" or (verb == "open" and thing == ctrl.holding):
        return
    if verb == "open" and ctrl.holding is not None:
        raise Unreachable(f"the hand holds the {ctrl.holding}, not the {thing}; nothing moved")
    empty = "the hand holds nothing; " if verb == "open" else ""
    raise Unreachable(
        f"{empty}I can {verb} the gripper or a drawer, not the {thing} (a lid or a cap is beyond this hand); "
        "nothing moved"
    )


def home(ctrl: Controller, sdc: SDC) -> Plan:
    """The arm to the scene's home pose."""
    q0 = ctrl.sim.arm_q()
    return Plan([motion.joints_to(ctrl, q0, ctrl.sim.named_pose("home"), "going home")], "arm at home")


def view(ctrl: Controller) -> Plan:
    """To the scene's viewing pose, high over the table with the hand camera looking down (to look first)."""
    q0, q1 = ctrl.sim.arm_q(), ctrl.sim.named_pose("view")
    if ctrl.holding is None:
        return Plan([motion.joints_to(ctrl, q0, q1, "moving to look")], "looked from above")
    # holding something: slowly, or the swing shakes it loose
    return Plan([motion.joints_to(ctrl, q0, q1, "moving to look", (), HOLDING_SPEED)], "looked from above")


def recover(ctrl: Controller, sdc: SDC) -> Plan:
    """Back off upwards (if the arm can) and return to the safe pose, opening empty fingers."""
    sim = ctrl.sim
    segments = []
    if ctrl.holding is None and sim.gripper_opening_m() < OPENING_M - 0.005:
        segments.append(Segment("gripper", "opening", opening_m=OPENING_M))
    q0 = sim.arm_q()
    start = ctrl.kin.fk(q0)
    q = q0
    up = start.translation + np.array([0.0, 0.0, 0.08])
    try:
        seg = motion.line(ctrl, q0, up, start.rotation, "backing off upwards", ignore=tuple(sim.object_keys()))
        segments.append(seg)
        assert seg.q is not None
        q = seg.q[-1]
    except Unreachable:
        pass  # already high or at the edge of reach: go straight to the safe pose
    safe = sim.named_pose("home")
    path = traj.joint_move(q, safe, ctrl.kin.velocity_limit, sim.hz)
    segments.append(Segment("joints", "returning to the safe pose", q=path, goal_q=safe))
    return Plan(segments, "recovered: arm at the safe pose")
