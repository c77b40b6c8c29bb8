"""Parts of the table as places: "put the cup in the centre", "push the book to the left side of the table".

A region is a point given as fractions (-1..1) of the table's half-extents from its centre, along x
(front = +x, away from the robot) and y (left = +y): lexicon/places.toml `[regions.TableFrontLeft]
at = [0.8, 0.8]`, read from the "regions" category, or `DEFAULT_REGIONS` while a lexicon has none.
The spot is computed from the scene's table, then kept where the arm works (no nearer the base
than `NEAR_M`, no farther than `FAR_M`), on the table, and clear of the objects seen there.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.robot import carrying, placing
from nlrp_repl.robot.plan import Plan

if TYPE_CHECKING:
    from nlrp_repl.domain import Footprint
    from nlrp_repl.robot.controller import Controller

DEFAULT_REGIONS: Mapping[str, tuple[float, float]] = {
    "TableCentre": (0.0, 0.0),
    "TableLeft": (0.0, 0.8),
    "TableRight": (0.0, -0.8),
    "TableFront": (0.8, 0.0),
    "TableBack": (-0.8, 0.0),
    "TableFrontLeft": (0.8, 0.8),
    "TableFrontRight": (0.8, -0.8),
    "TableBackLeft": (-0.8, 0.8),
    "TableBackRight": (-0.8, -0.8),
}
NEAR_M = 0.25
"""No spot nearer the robot's base axis than this [m] (the arm folds no closer to put something down)."""
FAR_M = 0.72
"""No spot farther from the base axis than this [m] (the arm's reach to the table top, with a margin)."""
SEARCH_RINGS_M = (0.04, 0.08, 0.12)
"""When the spot is taken: the rings round it searched for a free one [m]."""
RELATIONS = (None, "At", "To", "In", "On")
"""Relations that put a thing at a region ("at the centre", "to the left side", "in the corner")."""


def from_lexicon(lexicon: Lexicon) -> dict[str, tuple[float, float]]:
    """The regions a lexicon defines (key -> `at` fractions), or the default nine if it defines none."""
    try:
        entries = lexicon.category("regions")
    except KeyError:
        entries = {}
    found = {}
    for key, entry in entries.items():
        at = entry.get("at")
        if isinstance(at, list | tuple) and len(at) == 2:
            found[key] = (float(at[0]), float(at[1]))
    return found or dict(DEFAULT_REGIONS)


def words(region: str) -> str:
    """How a region is said: 'the centre of the table', 'the left side of the table', 'the front left corner'."""
    parts = [p.lower() for p in re.findall(r"[A-Z][a-z]*", region.removeprefix("Table"))]
    if parts in (["centre"], ["center"], ["middle"]):
        return "the centre of the table"
    if len(parts) == 1:
        return f"the {parts[0]} side of the table"
    return f"the {' '.join(parts)} corner of the table"


def nominal_xy(ctrl: Controller, region: str) -> np.ndarray:
    """The region's point on the scene's table, before it is kept within the arm's reach [m]."""
    scene = ctrl.sim.scene
    at = np.array(ctrl.regions[region])
    return np.array(scene.table_center_xy) + at * np.array(scene.table_size[:2]) / 2


def workable(ctrl: Controller, xy: np.ndarray, half_width_m: float) -> np.ndarray:
    """The point moved onto the table and into the ring the arm works in (nearer points go forward)."""
    scene = ctrl.sim.scene
    center, half = np.array(scene.table_center_xy), np.array(scene.table_size[:2]) / 2
    inner = np.maximum(half - half_width_m - carrying.TABLE_MARGIN_M, 0.0)
    x, y = np.clip(xy, center - inner, center + inner)
    r = math.hypot(x, y)
    if r < NEAR_M:  # beside the base: forward, away from it, not behind it
        x = math.sqrt(NEAR_M**2 - y**2)
        r = NEAR_M
    if r > FAR_M:
        x, y = x * FAR_M / r, y * FAR_M / r
    return np.array([x, y])


def _allowed(ctrl: Controller, xy: np.ndarray, half_width_m: float) -> bool:
    return carrying.on_table(ctrl, xy, half_width_m) and NEAR_M - 1e-6 <= math.hypot(*xy) <= FAR_M + 1e-6


def spot(ctrl: Controller, region: str, half_width_m: float, others: Mapping[str, Footprint]) -> np.ndarray:
    """Where a thing of that half-width goes in the region: its point, or the nearest free one round it."""
    return spots(ctrl, region, half_width_m, others)[0]


def spots(ctrl: Controller, region: str, half_width_m: float, others: Mapping[str, Footprint]) -> list[np.ndarray]:
    """The free spots for a thing of that half-width in the region, best first: its point, then rings round it."""
    center = workable(ctrl, nominal_xy(ctrl, region), half_width_m)
    candidates = [center]
    for ring in SEARCH_RINGS_M:
        turns = 8 if ring < 0.1 else 12
        angles = np.arange(turns) * 2 * math.pi / turns
        candidates += [center + ring * np.array([math.cos(a), math.sin(a)]) for a in angles]
    blocked: set[str] = set()
    free = []
    for xy in candidates:
        if not _allowed(ctrl, xy, half_width_m):
            continue
        hits = carrying.in_the_way(xy, half_width_m, dict(others))
        if not hits:
            free.append(xy)
        blocked.update(hits)
    if free:
        return free
    raise Unreachable(f"there is no free spot at {words(region)}: the {listing(blocked)} is in the way; nothing moved")


def place(ctrl: Controller, sdc: SDC) -> Plan:
    """Put the object (the held one, or the named one, grabbed first) at a region of the table."""
    assert sdc.place is not None and sdc.place in ctrl.regions
    if sdc.relation not in RELATIONS:
        where = words(sdc.place)
        raise Unreachable(f"cannot put anything {placing.rel_words(sdc.relation or '')} {where}; say e.g. 'at {where}'")
    key = sdc.object if sdc.object is not None and ctrl.kinds.get(sdc.object) == "scene" else ctrl.holding
    if key is None:
        raise Unreachable("the hand holds nothing to put down; name the object (e.g. 'put the cup in the centre')")
    key = ctrl.scene_object(key, sdc.event)
    region = sdc.place

    def spots_for(held: carrying.InHand) -> tuple[list[np.ndarray], str]:
        free = spots(ctrl, region, carrying.half_width_m(held.footprint), carrying.others_seen(ctrl, key))
        return free, f"at {words(region)}"

    plan = carrying.carry_to(ctrl, key, spots_for)
    said = f"{key} moved to {words(region)}" if sdc.event == "Move" else f"{key} put at {words(region)}"
    return Plan(plan.segments, said, plan.followups)
