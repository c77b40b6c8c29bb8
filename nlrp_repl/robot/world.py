"""World facts for replies and transcripts: what is held, where things are, what is in or on what."""

from __future__ import annotations

from typing import Any

import numpy as np

from nlrp_repl.robot.sim import ObjectState, Sim

CONTAINER_KINDS = ("container",)
NEXT_TO_M = 0.06
"""Side by side: at most this far apart (between their boxes, horizontally) [m]."""


def _xy_inside(state: ObjectState, other: ObjectState, shrink_m: float = 0.0) -> bool:
    cx = (state.aabb_min[0] + state.aabb_max[0]) / 2
    cy = (state.aabb_min[1] + state.aabb_max[1]) / 2
    return (
        other.aabb_min[0] + shrink_m <= cx <= other.aabb_max[0] - shrink_m
        and other.aabb_min[1] + shrink_m <= cy <= other.aabb_max[1] - shrink_m
    )


def _gap_xy(a: ObjectState, b: ObjectState) -> float:
    """How far apart two objects' boxes are horizontally [m] (0 where they overlap)."""
    dx = max(a.aabb_min[0] - b.aabb_max[0], b.aabb_min[0] - a.aabb_max[0], 0.0)
    dy = max(a.aabb_min[1] - b.aabb_max[1], b.aabb_min[1] - a.aabb_max[1], 0.0)
    return float(np.hypot(dx, dy))


def _side_by_side(a: ObjectState, b: ObjectState) -> bool:
    overlap_z = min(a.aabb_max[2], b.aabb_max[2]) - max(a.aabb_min[2], b.aabb_min[2])
    return overlap_z > 0.005 and _gap_xy(a, b) <= NEXT_TO_M


def next_to(sim: Sim, rel: dict[str, dict[str, str | None]], holding: str | None) -> dict[str, list[str]]:
    """For each object: the objects beside it (neither in nor on the other, none of them held)."""
    states = {k: sim.object_state(k) for k in sim.object_keys()}
    out: dict[str, list[str]] = {k: [] for k in states}
    for key, s in states.items():
        for other, o in states.items():
            if holding in (key, other) or other == key:
                continue
            if key in (rel[other]["in"], rel[other]["on"]) or other in (rel[key]["in"], rel[key]["on"]):
                continue
            if _side_by_side(s, o):
                out[key].append(other)
    return out


def interior(sim: Sim, key: str) -> ObjectState:
    """What of a container things go in: the whole of it, or of a cabinet the drawer its slide moves."""
    state = sim.object_state(key)
    joints = sim.object_joints.get(key)
    if not joints:
        return state
    lo, hi = sim.link_box(key, sim.joint_link(key, next(iter(joints))))
    return ObjectState(state.position, state.orientation, (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))


def openings(sim: Sim) -> dict[str, float]:
    """How far each articulated object is open: its first joint's share of its travel (0 shut, 1 all the way)."""
    out = {}
    for key, joints in sim.object_joints.items():
        position, lower, upper = sim.joint_travel(key, next(iter(joints)))
        out[key] = round(min(max((position - lower) / (upper - lower), 0.0), 1.0), 2) if upper > lower else 0.0
    return out


def relations(sim: Sim, containers: set[str], holding: str | None) -> dict[str, dict[str, str | None]]:
    """For each object: the container it is in, and what it rests on (another object or the Table)."""
    states = {k: sim.object_state(k) for k in sim.object_keys()}
    insides = {k: interior(sim, k) for k in containers if k in states}
    out: dict[str, dict[str, str | None]] = {}
    for key, s in states.items():
        inside = on = None
        if key != holding:
            for other, o in insides.items():
                if other == key:
                    continue
                if _xy_inside(s, o, 0.005) and s.aabb_min[2] < o.aabb_max[2]:
                    inside = other
            candidates = [
                (abs(s.aabb_min[2] - o.aabb_max[2]), other)
                for other, o in states.items()
                if other != key
                and other not in containers
                and _xy_inside(s, o)
                and abs(s.aabb_min[2] - o.aabb_max[2]) < 0.015
            ]
            if inside is not None:
                on = inside
            elif candidates:
                on = min(candidates)[1]
            elif s.aabb_min[2] < 0.01:
                on = "Table"
        out[key] = {"in": inside, "on": on}
    return out


def rpy(rotation: np.ndarray) -> list[float]:
    """Roll, pitch, yaw [rad] of a rotation matrix (ZYX convention)."""
    r = rotation
    pitch = float(np.arcsin(-np.clip(r[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(r[2, 1], r[2, 2]))
    yaw = float(np.arctan2(r[1, 0], r[0, 0]))
    return [roll, pitch, yaw]


def world_facts(sim: Sim, containers: set[str], holding: str | None) -> dict[str, Any]:
    """The `world` object of `nlrp run --json` (positions in metres, base frame)."""
    position, rotation = sim.tcp_pose()
    rel = relations(sim, containers, holding)
    beside = next_to(sim, rel, holding)
    opened = openings(sim)
    objects: dict[str, dict[str, Any]] = {}
    for key in sim.object_keys():
        s = sim.object_state(key)
        center = [round((a + b) / 2, 4) for a, b in zip(s.aabb_min, s.aabb_max, strict=True)]
        objects[key] = {"position": center, **rel[key], "next_to": beside[key]}
        if key in opened:
            objects[key]["open"] = opened[key]
    return {
        "holding": holding,
        "gripper_opening_m": round(sim.gripper_opening_m(), 4),
        "tcp": {"position": [round(float(v), 4) for v in position], "rpy": [round(v, 4) for v in rpy(rotation)]},
        "joints_deg": [round(float(np.degrees(v)), 3) for v in sim.arm_q()],
        "objects": objects,
    }
