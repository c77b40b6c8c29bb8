"""Reaching: "point at the cup", "go to the cup", "approach the book" — the hand above it, nothing grasped.

The operational planner's "move above the box" does the moving (a straight line, the hand's
orientation kept); a region of the table ("go to the centre of the table") is reached the same way.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.robot import motion, regions, spaces
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

ABOVE_REGION_M = 0.15
"""Height of the TCP over a region of the table reached [m]."""


def reach(ctrl: Controller, sdc: SDC) -> Plan:
    """The hand over the object (or a region, or the place's object), its fingers as they are."""
    if sdc.place in ctrl.regions:  # "go to the middle of the table": the region, not the table
        return _over_region(ctrl, sdc.place)
    target = sdc.object or sdc.place
    key = ctrl.scene_object(target, "Reach")
    if ctrl.holding == key:
        raise Unreachable(f"the {key} is in the hand already")
    seen = ctrl.surveyed(key)  # first: looking may move the arm
    if key not in seen:
        raise Unreachable(f"I cannot see the {key} to reach it; I see: {listing(sorted(seen)) or 'nothing I know'}")
    plan = spaces.translate(ctrl, SDC("Move", "operational", place=key, relation="Above"))
    return Plan(plan.segments, f"hand above the {key}")


def _over_region(ctrl: Controller, region: str) -> Plan:
    xy = regions.workable(ctrl, regions.nominal_xy(ctrl, region), 0.0)
    q0 = ctrl.sim.arm_q()
    start = ctrl.kin.fk(q0)
    tallest = max((f.top_m for f in ctrl.surveyed().values()), default=0.0)
    target = np.array([xy[0], xy[1], max(ABOVE_REGION_M, tallest + 0.1)])
    segment = motion.line(ctrl, q0, target, start.rotation, f"moving over {regions.words(region)}")
    return Plan([segment], f"hand over {regions.words(region)}")
