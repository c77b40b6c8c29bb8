"""Articulated things: a cabinet's drawer — "open the drawer", "close the drawer", "put the mug in the drawer".

An articulated object is a scene object whose URDF has a joint that moves (the cabinet's prismatic
'drawer_slide') and a link named `handle`.  Opening: the hand takes the handle from above, the fingers
closing across its narrow side, pulls it straight along the joint's axis to the end of its travel, lets go
and backs away; closing pushes it back the same way.  The drawer's state (how far it is out) and where its
handle and inside are come from its model and its joint — as a robot knows the fixtures it works with —
not from the camera; what is in it, and what is held, are perception's and the controller's as ever.

Putting something in the drawer is refused while it is shut, or open too little for what is put there;
the hand then must not touch the cabinet at all (in a box the hand may brush its walls).  Taking something
out of a shut drawer is refused with what to do first.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import containers, grasping, motion, pacing
from nlrp_repl.robot.kinematics import rotation_top_down
from nlrp_repl.robot.motion import fmt_m
from nlrp_repl.robot.plan import Plan, Release, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

HANDLE_LINK = "handle"
APPROACH_M = 0.10
"""The hand comes down onto the handle from this far above it [m]."""
HANDLE_ROOM_M = 0.04
"""The fingers open this much wider than the handle to come down round it [m]."""
GRIP_INSET_M = 0.018
"""The fingers take the handle this far in from its outer end [m] (their pads are 2.8 cm across)."""
SHUT_M = 0.005
"""A drawer out less than this is shut [m]."""
FLOOR_M = 0.012
"""The drawer's floor above the bottom of its box [m]."""
CLEARANCE_M = 0.06
"""Putting something in, the open part of the drawer must be this much longer than the thing [m]."""
HAND_HALF_M = 0.04
"""Half the hand's thickness across its fingers' closing [m]: letting go deep in a drawer, it keeps this far from
the cabinet's front."""
WALL_ROOM_M = 0.015
"""What is let go near the drawer's front keeps this far from it [m] (held a little off, or swinging)."""
FINGER_REACH_M = 0.05
"""How far beyond what they hold the fingers reach, open to let go [m]."""
CHECK_EVERY = 6
"""The arm's configuration is checked against the cabinet every this many ticks of a motion."""
PULL_SPEED = 0.5
"""The share of the normal pace a drawer is pulled or pushed at (the fingers hold it by friction)."""


def slide_of(ctrl: Controller, key: str | None) -> str | None:
    """The joint that moves an articulated object (a drawer's slide), None for any other object."""
    joints = ctrl.sim.object_joints.get(key or "")
    return next(iter(joints)) if joints else None


def is_articulated(ctrl: Controller, key: str | None) -> bool:
    """Whether the scene object `key` has a joint that moves (a cabinet's drawer)."""
    return slide_of(ctrl, key) is not None


def walls(ctrl: Controller, place: str | None) -> tuple[str, ...]:
    """What the hand may touch lowering a thing into `place`: a box's walls, but nothing of a cabinet."""
    return () if place is None or is_articulated(ctrl, place) else (place,)


def _travel(ctrl: Controller, key: str) -> tuple[str, float, float, float]:
    joint = slide_of(ctrl, key)
    assert joint is not None
    position, lower, upper = ctrl.sim.joint_travel(key, joint)
    return joint, position, lower, upper


def _open_travel(ctrl: Controller, key: str) -> tuple[str, float, float, float]:
    """The drawer's travel (as `_travel`), refused while it is shut: nothing goes in or comes out of it then."""
    joint, position, lower, upper = _travel(ctrl, key)
    if position - lower < SHUT_M:
        raise Unreachable(f"the {key} is shut: open it first ('open the {key.lower()}'); nothing moved")
    return joint, position, lower, upper


def open_close(ctrl: Controller, sdc: SDC, opening: bool) -> Plan:
    """Open (pull to the end of its travel) or close (push all the way back) the drawer `sdc.object`."""
    key = sdc.object
    assert key is not None
    verb = "open" if opening else "close"
    if ctrl.holding is not None:
        raise Unreachable(
            f"holding the {ctrl.holding}: the hand needs to be free to {verb} the {key}; put the {ctrl.holding}"
            " down first"
        )
    joint, position, lower, upper = _travel(ctrl, key)
    target = upper if opening else lower
    if abs(target - position) < SHUT_M:
        return Plan([], f"the {key} is already {'open' if opening else 'shut'}")
    if not opening:
        _contents_fit(ctrl, key)
    sim = ctrl.sim
    lo, hi = sim.link_box(key, HANDLE_LINK)
    size = hi - lo
    axis = sim.joint_axis(key, joint)
    # near the handle's outer end, so that the hand stays clear of the cabinet's front
    handle = (lo + hi) / 2 + axis * max(0.0, float(np.abs(axis) @ size) / 2 - GRIP_INSET_M)
    # the fingers close along the TCP's y axis: across the handle's narrow horizontal side
    yaw = 0.0 if size[1] <= size[0] else -math.pi / 2
    width = float(min(size[0], size[1]))
    rotation = rotation_top_down(yaw)
    move = (target - position) * axis
    what = "opening" if opening else "closing"
    q0 = sim.arm_q()
    above = handle + np.array([0.0, 0.0, APPROACH_M])
    q_above = motion.ik(ctrl, above, rotation, q0, f"the approach above the {key}'s handle")
    segments = [motion.joints_to(ctrl, q0, q_above, f"moving above the {key}'s handle")]
    segments.append(Segment("gripper", "opening", opening_m=min(0.08, width + HANDLE_ROOM_M)))
    down = motion.line(ctrl, q_above, handle, rotation, f"reaching down to the {key}'s handle", ignore=(key,))
    segments.append(down)
    segments.append(Segment("gripper", "closing on the handle", opening_m=0.0, effect=f"touch:{key}"))
    assert down.q is not None
    riding = tuple(_contents(ctrl, key))  # they move with the drawer, not into the hand
    pull = motion.line(ctrl, down.q[-1], handle + move, rotation, f"{what} the {key}", ignore=(key, *riding))
    assert pull.q is not None
    pull.q, pull.effect = pacing.retimed(pull.q, PULL_SPEED), f"touch:{key}"
    segments.append(pull)
    segments.append(Segment("gripper", "letting go of the handle", opening_m=min(0.08, width + HANDLE_ROOM_M)))
    back = handle + move + np.array([0.0, 0.0, APPROACH_M])
    segments.append(motion.line(ctrl, pull.q[-1], back, rotation, "backing away", ignore=(key, *riding)))
    moving = {HANDLE_LINK, sim.joint_link(key, joint)}  # what the pull moves along with the hand
    for segment in segments:  # the lines leave the cabinet out of their checks: all of it but the handle, here
        if segment.q is not None:
            _clear_of(ctrl, key, segment.q, segment.label, moving if segment is pull else {HANDLE_LINK})
    return Plan(segments, f"the {key} {'opened' if opening else 'closed'} ({fmt_m(abs(target - position))})")


def _clear_of(ctrl: Controller, key: str, q: np.ndarray, what: str, allowed: set[str]) -> None:
    """Unreachable if the arm, along `q`, would touch the cabinet but for the `allowed` links (each few ticks)."""
    sim = ctrl.sim
    state = sim.save()
    try:
        for i in [*range(0, len(q), CHECK_EVERY), len(q) - 1]:
            sim.pose_arm(q[i])
            hits = sim.hits_on_links(key, allowed)
            if hits:
                link, part = hits[0]
                raise Unreachable(f"{what} would hit the {key}'s {part} (with {link}); nothing moved")
    finally:
        sim.restore(state)
        sim.forget(state)


def _contents(ctrl: Controller, key: str) -> dict[str, Footprint]:
    """What is seen in the drawer now (it moves with the drawer)."""
    joint = slide_of(ctrl, key)
    assert joint is not None
    lo, hi = ctrl.sim.link_box(key, ctrl.sim.joint_link(key, joint))
    return {
        name: f
        for name, f in ctrl.surveyed().items()
        if name != key and lo[0] <= f.center[0] <= hi[0] and lo[1] <= f.center[1] <= hi[1]
    }


def _contents_fit(ctrl: Controller, key: str) -> None:
    """Refuse to close a drawer over a thing too tall to go in under the cabinet's top."""
    cabinet = ctrl.sim.object_state(key)
    for name, f in _contents(ctrl, key).items():
        if f.top_m > cabinet.aabb_max[2] - 0.02:
            raise Unreachable(
                f"the {name} in the {key} stands {fmt_m(f.top_m)} high: too tall to close the {key} over it"
                f" (it takes things up to {fmt_m(cabinet.aabb_max[2] - 0.02)}); take it out first"
            )


def releases_into(ctrl: Controller, held: str, key: str, lift_m: float) -> list[Release]:
    """Where to let go of the held thing in the drawer: the open part's middle, then beside it."""
    joint, position, lower, _ = _open_travel(ctrl, key)
    sim = ctrl.sim
    axis = sim.joint_axis(key, joint)
    along = int(np.argmax(np.abs(axis[:2])))
    lo, hi = sim.link_box(key, sim.joint_link(key, joint))
    cabinet = sim.object_state(key)
    # the open part: from the drawer's front (its end along the axis) back to the cabinet's front
    if axis[along] < 0:
        start, end = lo[along] + 0.012, cabinet.aabb_min[along]
    else:
        start, end = cabinet.aabb_max[along], hi[along] - 0.012
    size = ctrl.size_of(held)
    needed = max(size.narrow_m, size.wide_m) + CLEARANCE_M
    if end - start < needed:
        raise Unreachable(
            f"the {key} is open {fmt_m(position - lower)}, with room for {fmt_m(max(end - start, 0.0))}: too little for"
            f" the {held} (it needs {fmt_m(needed)}); open it wider first; nothing moved"
        )
    across = 1 - along
    half = max(size.narrow_m, size.wide_m) / 2
    # along the slide: as deep in as the hand clears the cabinet's front, as far out as the drawer's front
    # allows, and between; across it, the middle, and each side if the fingers keep clear of its walls
    deep, out = end - max(half, HAND_HALF_M) - 0.005, start + half + WALL_ROOM_M
    if axis[along] > 0:
        deep, out = start + max(half, HAND_HALF_M) + 0.005, end - half - WALL_ROOM_M
    middle_across = (lo[across] + hi[across]) / 2
    room = (hi[across] - lo[across]) / 2 - 0.012 - half - FINGER_REACH_M
    spots = []
    for a in dict.fromkeys((deep, (deep + out) / 2, out)):
        for offset in (0.0, room, -room) if room > 0.01 else (0.0,):
            spot = np.zeros(3)
            spot[along], spot[across], spot[2] = a, middle_across + offset, lo[2] + FLOOR_M + lift_m
            spots.append(spot)
    ctrl.surveyed(key)  # making sure of the drawer
    inside = [f.center[:2] for f in _contents(ctrl, key).values()]
    spots = containers.farthest_first(spots, inside)  # as far as can be from what is in it already
    heading = 0.0 if along == 0 else -math.pi / 2  # the fingers close across the slide, the hand clear of the front
    return [Release(spot, f"into the {key}", key, heading) for spot in spots]


def turns_to(ctrl: Controller, yaw_rad: float) -> tuple[float]:
    """The turn about the vertical that brings the hand to a heading (either way round: the hand is symmetric)."""
    rotation = ctrl.kin.fk(ctrl.sim.arm_q()).rotation
    now = math.atan2(rotation[1, 0], rotation[0, 0])
    turn = (yaw_rad - now + math.pi / 2) % math.pi - math.pi / 2
    return (turn,)


def refuse_push(sdc: SDC) -> Plan:
    """A drawer is opened and closed by its handle, not pushed about: say how."""
    key = (sdc.object or "drawer").lower()
    raise Unreachable(f"the {sdc.object} moves only along its slide: say 'open the {key}' or 'close the {key}'")


def grab_from(ctrl: Controller, sdc: SDC) -> Plan:
    """A grab "out of the drawer": refused while the drawer is shut, else the usual grab."""
    assert sdc.place is not None
    _open_travel(ctrl, sdc.place)
    return grasping.grab(ctrl, sdc)
