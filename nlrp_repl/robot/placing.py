"""Placing: where to put what the hand holds ("put the cup in the box", "next to the book", "between ...").

A place is turned into releases — where the TCP may be to let go, best first, and how to say it — and the
first release (and turn of the held object about the vertical) whose carry, lowering, letting go and
backing away pass every check is planned.  Naming an object not in the hand grabs it first: the place is
made sure of before (in reach, as if the object were held), and planned in full once it is in the hand.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.robot import articulated, containers, grasping, motion, stacking
from nlrp_repl.robot.plan import Plan, Release, Segment

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

RELEASE_GAP_M = 0.012
"""The held object's bottom is this far above where it goes when the fingers open [m]."""
CONTAINER_FLOOR_M = 0.012
"""A container's floor above its bottom [m]."""
PLACE_TURNS_RAD = (0.0, math.pi / 2, -math.pi / 2)
"""Turns of the held object about the vertical tried, in order, when it would not fit where it goes as held."""
RELATION_WORDS = {
    "In": "into",
    "On": "onto",
    "NextTo": "next to",
    "LeftOf": "left of",
    "RightOf": "right of",
    "InFrontOf": "in front of",
    "Behind": "behind",
    "Above": "above",
    "To": "to",
    "Below": "below",
}


def rel_words(relation: str) -> str:
    """How a relation is said before a place: 'into', 'next to', 'in front of'."""
    return RELATION_WORDS.get(relation, relation.lower())


def place(ctrl: Controller, sdc: SDC) -> Plan:
    """Put what the hand holds at the SDC's place (or grab the named object first, the place as its follow-up)."""
    holding = ctrl.holding
    if sdc.object is not None and sdc.object == sdc.place:
        into = rel_words(sdc.relation or "On")
        raise Unreachable(f"the {sdc.object} cannot be put {into} itself; name another place, e.g. 'on the table'")
    if sdc.object is not None and sdc.object != holding and ctrl.kinds.get(sdc.object) == "scene":
        if holding is not None:
            raise Unreachable(f"holding the {holding}, not the {sdc.object}: put the {holding} down first")
        precheck(ctrl, sdc, sdc.object)  # first: looking may move the arm, the grab starts from there
        grab = grasping.grab(ctrl, SDC("Grab", "task", object=sdc.object))
        grab.followups.append(sdc)
        return grab
    if holding is None:
        raise Unreachable("the hand holds nothing to put down; grab something first (e.g. 'grab the cup')")
    held = holding
    releases = release_targets(ctrl, sdc, held)
    where = sdc.place if sdc.place in ctrl.sim.bodies else None  # not 'Down', 'Table'
    inside = contents(ctrl, where) if where is not None and ctrl.kinds.get(where) == "container" else ()
    # Where the hand touches nothing, if there is such a spot; else (a small box with a tall thing in it)
    # where only the hand brushes what is in the box.  What the hand holds touches nothing either way.
    problem: Unreachable | None = None
    for brushed in ((), inside) if inside else ((),):
        problem = None
        for release in releases:
            for turn in PLACE_TURNS_RAD if release.yaw_rad is None else articulated.turns_to(ctrl, release.yaw_rad):
                try:
                    return _place_at(ctrl, held, where, release, turn, brushed)
                except Unreachable as exc:
                    problem = problem or exc
    assert problem is not None
    raise problem


def release_target(ctrl: Controller, sdc: SDC, held: str) -> Release:
    """Where the TCP must be to let go of the held object for this SDC, and how to say it."""
    return release_targets(ctrl, sdc, held)[0]


def release_targets(ctrl: Controller, sdc: SDC, held: str) -> list[Release]:
    """Where the TCP may be to let go of the held object for this SDC, best first, and how to say it."""
    size = ctrl.size_of(held)
    half_width = max(size.narrow_m, size.wide_m) / 2
    tcp = ctrl.kin.fk(ctrl.sim.arm_q()).translation
    relation, where = sdc.relation, sdc.place
    lift = ctrl.hand.grasp_offset_m + RELEASE_GAP_M
    if where in ("Down", "Table") or (relation is None and where is None):
        return [Release(np.array([tcp[0], tcp[1], lift]), "onto the table", "Table")]
    if where in ctrl.directions:
        raise Unreachable(f"put it where? '{where.lower()}' is a direction; say e.g. 'in the box' or 'on the book'")
    assert where is not None
    if where not in ctrl.sim.bodies:
        raise Unreachable(f"there is no {where} here; on the table: {listing(ctrl.sim.object_keys())}")
    if where == held:
        raise Unreachable(f"the {held} cannot be put {rel_words(relation or 'On')} itself")
    kind = ctrl.kinds.get(where)
    if relation in ("To", None):
        relation = "In" if kind == "container" else "NextTo"
    if relation in ("Below", "From"):
        raise Unreachable(f"cannot put the {held} {rel_words(relation)} the {where}; try 'on', 'in' or 'next to'")
    if articulated.is_articulated(ctrl, where) and relation in ("In", "On", "Above"):
        return articulated.releases_into(ctrl, held, where, lift)  # a drawer: shut, or open enough?
    if relation in ("In", "On", "Above"):
        if relation == "In" and kind != "container":
            relation = "On"
        f = stacking.support(ctrl, held, size, where) if kind == "scene" else ctrl.surveyed_place(where)[0]
        if kind == "container":
            z = f.bottom_m + CONTAINER_FLOOR_M + lift
            return [Release(np.array([p[0], p[1], z]), f"into the {where}", where) for p in spots_inside(ctrl, where)]
        return [Release(np.array([f.center[0], f.center[1], f.top_m + lift]), f"onto the {where}", where)]
    if relation == "Between":
        spot = _between(ctrl, sdc, half_width)
        words = f"between the {where} and the {sdc.place_other}"
        return [Release(np.array([spot[0], spot[1], lift]), words, "Table")]
    spot = beside(ctrl, where, relation, half_width)
    return [Release(np.array([spot[0], spot[1], lift]), f"{rel_words(relation)} the {where}", "Table")]


def precheck(ctrl: Controller, sdc: SDC, key: str) -> None:
    """Check, before grabbing in order to place, that the place exists and is in reach.

    The full check of the place follows the grab, from where the arm then is.
    """
    if sdc.place in ctrl.sim.bodies:
        ctrl.surveyed(sdc.place)  # first, with the hand still free: looking may move the arm
    with ctrl.hand.supposing(key, grasping.grasp_pose(ctrl, key).height_above_bottom_m):
        release = release_target(ctrl, sdc, key)
        motion.reachable(release.tcp_m + np.array([0.0, 0.0, motion.APPROACH_M]), f"putting the {key} {release.words}")


def contents(ctrl: Controller, container: str) -> tuple[str, ...]:
    """What lies in a container now, as seen (the hand may brush it when putting another thing in)."""
    box, seen = ctrl.surveyed_place(container)
    return tuple(k for k, f in seen.items() if k != container and box.holds(f.center) and f.bottom_m < box.top_m)


def spots_inside(ctrl: Controller, container: str) -> list[np.ndarray]:
    """Points of the container's floor to let go above, best first.

    As one packs a box: the first thing towards a corner (the one nearest the robot first), so that
    the rest of the floor stays free; later ones as far as can be from what is already in it.  Spots
    at 0.4 and 0.2 of the way to each corner and side, and the middle; those where the hand or
    what it holds would touch the box or its contents are ruled out by the plan's checks.
    """
    box, seen = ctrl.surveyed_place(container)
    center, half = box.center[:2], box.half_extents()
    inside = [seen[k].center[:2] for k in contents(ctrl, container)]
    if containers.is_round(box):  # a bowl: the middle first, then rings round it
        return containers.spots_in_round(box, inside)
    ways = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))
    candidates = [center + half * share * np.array(d) for share in (0.4, 0.2) for d in ways] + [center]
    if not inside:
        return sorted(
            candidates, key=lambda p: (-round(float(np.linalg.norm(p - center)), 3), float(np.linalg.norm(p)))
        )
    return containers.farthest_first(candidates, inside, decimals=None)


def beside(ctrl: Controller, key: str, relation: str, half_width: float) -> np.ndarray:
    """A free spot on the table (x, y, 0) that way of the object `key`, for a thing of that half-width [m]."""
    found, seen = ctrl.surveyed_place(key)
    center = np.array([found.center[0], found.center[1], 0.0])
    half = found.half_extents()
    gap = 0.03 + half_width
    offsets = {
        "LeftOf": [np.array([0.0, half[1] + gap, 0.0])],
        "RightOf": [np.array([0.0, -(half[1] + gap), 0.0])],
        "InFrontOf": [np.array([-(half[0] + gap), 0.0, 0.0])],
        "Behind": [np.array([half[0] + gap, 0.0, 0.0])],
    }
    candidates = offsets.get(relation) or [
        np.array([0.0, half[1] + gap, 0.0]),
        np.array([0.0, -(half[1] + gap), 0.0]),
        np.array([-(half[0] + gap), 0.0, 0.0]),
        np.array([half[0] + gap, 0.0, 0.0]),
    ]
    others = [f for k, f in seen.items() if k != key]
    for offset in candidates:
        spot = center + offset
        if not any(f.holds(spot, half_width) for f in others):
            return spot
    raise Unreachable(f"there is no free spot {rel_words(relation)} the {key}")


def _between(ctrl: Controller, sdc: SDC, half_width: float) -> np.ndarray:
    """The middle of the gap between the place and the other object, if the held object fits there."""
    assert sdc.place is not None
    if sdc.place_other is None or sdc.place_other not in ctrl.sim.bodies:
        raise Unreachable(f"between the {sdc.place} and what? Say e.g. 'between the {sdc.place} and the box'")
    a, seen = ctrl.surveyed_place(sdc.place)
    b, _ = ctrl.surveyed_place(sdc.place_other)
    line = b.center[:2] - a.center[:2]
    length = float(np.linalg.norm(line))
    direction = line / length if length > 1e-6 else np.array([1.0, 0.0])
    reach = lambda f: float(np.abs(f.half_extents() @ np.abs(direction)))  # noqa: E731 - half its extent along the line
    gap = length - reach(a) - reach(b)
    if gap < 2 * half_width + 0.02:
        raise Unreachable(
            f"there is no room between the {sdc.place} and the {sdc.place_other}: {gap * 100:.0f} cm apart,"
            f" and the object needs {(2 * half_width + 0.02) * 100:.0f} cm"
        )
    middle = a.center[:2] + direction * (reach(a) + gap / 2)
    spot = np.array([middle[0], middle[1], 0.0])
    others = [f for k, f in seen.items() if k not in (sdc.place, sdc.place_other)]
    if any(f.holds(spot, half_width) for f in others):
        raise Unreachable(f"the gap between the {sdc.place} and the {sdc.place_other} is taken")
    return spot


def _place_at(
    ctrl: Controller, held: str, where: str | None, release: Release, turn_rad: float, brushed: tuple[str, ...]
) -> Plan:
    """Carry the held object above the target, turned about the vertical by `turn_rad`, lower it, let go.

    The hand may brush the `brushed` objects (what is in the box) on the way down and back up; what it
    holds touches nothing on its way.
    """
    target, words = release.tcp_m, release.words
    q0 = ctrl.sim.arm_q()
    current = ctrl.kin.fk(q0)
    tallest = max((f.top_m for f in ctrl.surveyed(where).values()), default=0.0)
    carry_z = max(current.translation[2], target[2] + motion.APPROACH_M, tallest + 0.1 + ctrl.hand.grasp_offset_m)
    rotation = motion.turned_about_vertical(current.rotation, turn_rad)
    lowering = f"lowering the {held} {words}"
    walls = (*articulated.walls(ctrl, where), *brushed)
    # first, cheaply, whether the hand and what it holds fit there at all (most spots that fail, fail there)
    q_there = motion.ik(ctrl, target, rotation, q0, lowering)
    motion.check(ctrl, q_there[None, :], lowering, ignore=walls, load_ignore=())
    _sits_flat(ctrl, held, q_there, lowering)
    segments: list[Segment] = []
    q = q0
    if carry_z > current.translation[2] + 0.01:
        up = current.translation.copy()
        up[2] = carry_z
        seg = motion.line(ctrl, q, up, current.rotation, f"lifting the {held}")
        segments.append(seg)
        assert seg.q is not None
        q = seg.q[-1]
    above = np.array([target[0], target[1], carry_z])
    q_above = motion.ik(ctrl, above, rotation, q, f"carrying the {held} {words}")
    segments.append(motion.joints_to(ctrl, q, q_above, f"carrying the {held} {words}"))
    down = motion.line(ctrl, q_above, target, rotation, lowering, ignore=walls, load_ignore=())
    down.lands = release.support
    segments.append(down)
    # a little wider than what the fingers hold across (not its length: opened all the way for a pair of
    # scissors, a finger may pin them against a box's wall and lift them out again)
    across = max(ctrl.size_of(held).narrow_m, ctrl.sim.gripper_opening_m())
    opening = containers.release_opening_m(across)
    segments.append(Segment("gripper", "letting go", opening_m=opening, effect="release"))
    assert down.q is not None
    retreat = target + np.array([0.0, 0.0, motion.APPROACH_M])
    away = motion.line(ctrl, down.q[-1], retreat, rotation, "backing away", ignore=(held, where or "", *brushed))
    segments.append(away)
    return Plan(segments, f"{held} put {words}")


def _sits_flat(ctrl: Controller, held: str, q: np.ndarray, what: str) -> None:
    """Whether the held object, let go with the arm at q, would land flat (not on a wall or a neighbour's edge)."""
    sim = ctrl.sim
    grip = sim.grip_of(held)
    state = sim.save()
    try:
        sim.pose_arm(q)
        sim.carry(held, grip)
        leans_on = sim.landing_hits(held, RELEASE_GAP_M + 0.002, set())
    finally:
        sim.restore(state)
        sim.forget(state)
    if leans_on:
        raise Unreachable(f"{what}: let go there, the {held} would lean on the {leans_on[0]}; nothing moved")
