"""Hand-over: "give me the bottle" — take it and hold it out at the scene's hand-over pose until "let go".

The pose is the scene's `[poses.handover]` (joint angles by URDF name, like home and view): the hand
goes where that pose puts the TCP, keeping the orientation it grasped with, so the object stays as
it was taken (upright).  It moves there slowly, as when looking while holding, so the swing does
not shake the object loose.  The hand keeps holding: a later Open ("let go") releases it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import SceneError, Unreachable
from nlrp_repl.robot import carrying, motion
from nlrp_repl.robot.actions import HOLDING_SPEED
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

POSE = "handover"


def give(ctrl: Controller, sdc: SDC) -> Plan:
    """Grab the object unless it is in the hand, and hold it out at the hand-over pose."""
    key = ctrl.scene_object(sdc.object, "Give")
    try:
        pose = ctrl.sim.named_pose(POSE)
    except SceneError:
        raise Unreachable(
            f"scene '{ctrl.sim.scene.name}' has no hand-over pose to hold the {key} out at"
            f" (add [poses.{POSE}] to {ctrl.sim.scene.path.name}); nothing moved"
        ) from None
    if ctrl.holding == key and _at(ctrl, pose):
        return Plan([], f"already holding the {key} out at the hand-over pose")
    ctrl.surveyed()  # first, with the hand free: looking may move the arm
    held = carrying.take(ctrl, key)
    what = f"holding the {key} out"
    with ctrl.hand.supposing(key, held.grasp_offset_m):
        rotation = ctrl.kin.fk(held.q).rotation
        out = ctrl.kin.fk(pose).translation
        try:
            q_out = motion.ik(ctrl, out, rotation, pose, f"{what} at the hand-over pose")
        except Unreachable:
            q_out = pose  # the pose as written, if the grasp's orientation cannot be kept there
        load = (key,) if held.segments else ()  # not yet in the hand: left out of the checks
        segment = motion.joints_to(ctrl, held.q, q_out, what, load, HOLDING_SPEED)
    return Plan([*held.segments, segment], f"holding the {key} out at the hand-over pose")


def _at(ctrl: Controller, pose: np.ndarray) -> bool:
    """Whether the TCP is (within a centimetre) where the pose puts it."""
    out = ctrl.kin.fk(pose).translation
    return bool(np.linalg.norm(out - ctrl.kin.fk(ctrl.sim.arm_q()).translation) < 0.01)
