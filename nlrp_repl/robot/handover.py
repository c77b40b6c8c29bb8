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
from nlrp_repl.robot import carrying
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

POSE = "handover"
HOLDING_SPEED = 0.3
"""The share of the joints' top speeds used to carry the object out (as for looking while holding)."""


def give(ctrl: Controller, sdc: SDC) -> Plan:
    """Grab the object unless it is in the hand, and hold it out at the hand-over pose."""
    key = ctrl._scene_object(sdc.object, "Give")
    try:
        pose = ctrl.sim.named_pose(POSE)
    except SceneError:
        raise Unreachable(
            f"scene '{ctrl.sim.scene.name}' has no hand-over pose to hold the {key} out at"
            f" (add [poses.{POSE}] to {ctrl.sim.scene.path.name}); nothing moved"
        ) from None
    if ctrl.holding == key and _at(ctrl, pose):
        return Plan([], f"already holding the {key} out at the hand-over pose")
    ctrl._seen()  # first, with the hand free: looking may move the arm
    held = carrying.take(ctrl, key)
    what = f"holding the {key} out"
    with carrying.holding_for_planning(ctrl, key, held.grasp_offset_m):
        rotation = ctrl.kin.fk(held.q).rotation
        out = ctrl.kin.fk(pose).translation
        try:
            q_out = ctrl._ik(out, rotation, pose, f"{what} at the hand-over pose")
        except Unreachable:
            q_out = pose  # the pose as written, if the grasp's orientation cannot be kept there
        load = (key,) if held.segments else ()  # not yet in the hand: left out of the checks
        segment = ctrl._joints_to(held.q, q_out, what, load, HOLDING_SPEED)
    return Plan([*held.segments, segment], f"holding the {key} out at the hand-over pose")


def _at(ctrl: Controller, pose: np.ndarray) -> bool:
    """Whether the TCP is (within a centimetre) where the pose puts it."""
    out = ctrl.kin.fk(pose).translation
    return bool(np.linalg.norm(out - ctrl.kin.fk(ctrl.sim.arm_q()).translation) < 0.01)
