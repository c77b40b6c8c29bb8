"""Putting things in round containers (bowls), and letting go of them without sweeping their neighbours.

A box is packed from a corner (see `placing.spots_inside`); a bowl has no corners.  Its first thing goes
in the middle, later ones on a ring round it, each as far as can be from what is in it already: a bowl
of the blocks scene's white size takes six 4 cm blocks so.  Spots between the ring's, and on a ring a little
wider, come after them all, for when the contents lie a few millimetres from where they were meant to.  Whether
the hand and what it holds fit at a spot is still the plan's checks' question (the floor of a bowl is smaller
than its rim).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from nlrp_repl.domain import Footprint
from nlrp_repl.errors import Unreachable

ROUND_M = 0.01
"""A round container's footprint is this close to square [m]."""
ROUND_FILL = 0.93
"""A round container's outline fills less than this share of the square round it (a disc π/4, seen as 0.81-0.89 in
pixels; a square tray 1.0-1.04)."""
RING_SHARE = 0.5
"""The ring of spots round the middle, as a share of the rim's radius."""
INNER_RING_SHARE = 0.28
WIDER_RING_SHARE = 0.58
"""A ring a little wider than the first, between its spots, tried after all the others."""
SPOT_GAP_M = 0.072
"""Spots on a ring at least this far apart: a 4 cm block turned any way, and the fingers beside it [m]."""
RELEASE_ROOM_M = 0.02
"""Letting go, the fingers open this much wider than what they hold, not all the way [m]."""
FULL_OPENING_M = 0.08


def is_round(container: Footprint) -> bool:
    """Whether a container is round (a bowl) rather than a box, from its footprint: square round it, not filling it."""
    return container.wide_m - container.narrow_m < ROUND_M and container.fill < ROUND_FILL


def ring(center: np.ndarray, radius_m: float, turn_rad: float = 0.0) -> list[np.ndarray]:
    """Spots round `center` (x, y) at `radius_m`, as many as fit SPOT_GAP_M apart."""
    count = int(2 * math.pi * radius_m // SPOT_GAP_M)
    if count < 3:
        return []
    step = 2 * math.pi / count
    return [
        center + radius_m * np.array([math.cos(turn_rad + k * step), math.sin(turn_rad + k * step)])
        for k in range(count)
    ]


def spots_in_round(container: Footprint, contents: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Where to let go of a thing in a bowl, best first: the middle, then the rings, away from its contents.

    `contents`: where what is in it already lies (x, y).  The ring's first spot points at the robot
    (towards the base frame's origin), where the arm reaches best.
    """
    center = np.asarray(container.center[:2], dtype=float)
    rim = container.wide_m / 2
    if not (np.all(np.isfinite(center)) and math.isfinite(rim) and rim > 0):
        raise Unreachable(
            f"the bowl is seen nowhere sensible (centre {center.tolist()}, {2 * rim} m across); nothing moved"
        )
    towards_robot = math.atan2(-center[1], -center[0])
    outer = ring(center, RING_SHARE * rim, towards_robot)
    candidates = [center, *outer]
    candidates += ring(center, INNER_RING_SHARE * rim, towards_robot + math.pi / 4)
    spare: list[np.ndarray] = []
    if outer:  # between the ring's spots, and a little wider: room the contents as they lie may leave
        between = towards_robot + math.pi / len(outer)
        spare = ring(center, RING_SHARE * rim, between) + ring(center, WIDER_RING_SHARE * rim, between)
    return farthest_first(candidates, contents) + farthest_first(spare, contents)


def farthest_first(
    spots: Sequence[np.ndarray], contents: Sequence[np.ndarray], decimals: int | None = 3
) -> list[np.ndarray]:
    """The spots (x, y, ...) ordered as one packs: farthest first from what is in the container already (x, y).

    Distances equal to `decimals` places of a metre (a millimetre) keep the spots' own order; `None`
    orders them unrounded (a box's spots always were).  With nothing in it, the spots as they are.
    """
    if not contents:
        return list(spots)

    def room(p: np.ndarray) -> float:
        nearest = min(float(np.linalg.norm(np.asarray(p)[:2] - np.asarray(c)[:2])) for c in contents)
        return nearest if decimals is None else round(nearest, decimals)

    return sorted(spots, key=lambda p: -room(p))


def release_opening_m(width_m: float) -> float:
    """How far to open the fingers to let go of a thing `width_m` across them [m]: a little, not all the way.

    Opened all the way, the fingers sweep 2 cm either side of a 4 cm block, into its neighbours in a
    bowl or off a tower's top.
    """
    if not math.isfinite(width_m) or width_m <= 0:
        return FULL_OPENING_M
    return min(FULL_OPENING_M, width_m + RELEASE_ROOM_M)
