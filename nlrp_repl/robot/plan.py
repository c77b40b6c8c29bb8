"""Plans: what the controller hands the executor — a list of segments, each replannable from the current state.

Also `Release`, where a plan lets go of what the hand holds: the placing planner and the drawer's both offer them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Segment:
    """One piece of motion.

    kind: "joints" (minimum-jerk to `goal_q`), "line" (straight TCP line to `goal_position`/
    `goal_rotation`), "gripper" (drive the fingers to `opening_m` with `force_n`).
    `q` is the sampled trajectory (one row per tick), computed and checked at plan time;
    it is recomputed from the current state when a stopped plan resumes.
    `effect` is applied when the segment completes: "grasp:KEY", "release", "lift:KEY", "touch:KEY" (the fingers
    must still touch KEY: a handle the hand pulls).
    A held object that leaves the fingers during a segment that `lands` it where it goes is placed, not lost.
    """

    kind: str
    label: str
    q: np.ndarray | None = None
    goal_q: np.ndarray | None = None
    goal_position: np.ndarray | None = None
    goal_rotation: np.ndarray | None = None
    opening_m: float = 0.08
    force_n: float = 40.0
    effect: str | None = None
    lands: str | None = None
    """For a lowering to a place: what the held object rests on at its end ("Box", "Book", "Table")."""
    grasp_offset_m: float | None = None
    """For the closing of a grasp: the TCP's height above the object's bottom, once it is held [m]."""


@dataclass
class Plan:
    """The segments for one SDC, what it will change (for the reply), and follow-up SDCs to plan after it."""

    segments: list[Segment]
    summary: str
    followups: list[object] = field(default_factory=list)


@dataclass(frozen=True)
class Release:
    """Where to let go of the held object: the TCP there [m], how to say it, what the object then rests on."""

    tcp_m: np.ndarray
    words: str
    support: str
    yaw_rad: float | None = None
    """The hand's heading there, if the place needs one (a drawer: across its slide); else turns are tried."""
