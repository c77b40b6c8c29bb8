"""Stacking: one thing on another ("stack the blue block on the red block"), only where the stack would stand.

What it is put on must be seen, with nothing on it already (a block under another is named with the one
on top), have a top wide enough to stand on, and the stack must not grow too tall for its width: a stack
that would topple is refused before anything moves, with what would do instead.  The place itself (the
middle of the support's top) is the controller's, as for any put "on" a thing.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from nlrp_repl.domain import Footprint
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot.motion import fmt_m
from nlrp_repl.scene import Scene, SceneObject

if TYPE_CHECKING:
    from nlrp_repl.robot.controller import Controller

MIN_TOP_M = 0.03
"""A top narrower than this is no place to stand a thing on [m]."""
MAX_OVERHANG = 2.0
"""What is put on a thing may be at most this many times as wide as the thing's top is narrow."""
MAX_HEIGHT_TO_WIDTH = 4.5
"""A stack may be at most this many times as tall as its narrowest piece is wide (four 4 cm blocks, not five)."""
COVERED_M = 0.03
"""A seen thing whose middle is this near the place's, and higher, stands on it [m]."""


def _declared(scene: Scene, key: str) -> SceneObject | None:
    """The scene file's object `key`, or None for something it does not declare."""
    return next((o for o in scene.objects if o.key == key), None)


def declared_height_m(scene: Scene, key: str) -> float | None:
    """How tall the scene file says an object is (a box's or a cylinder's height) [m]; None for a mesh."""
    obj = _declared(scene, key)
    if obj is None:
        return None
    if obj.shape == "box" and obj.size is not None:
        return obj.size[2]
    return obj.height_m if obj.shape == "cylinder" else None


def narrowest_m(scene: Scene, key: str, seen: Footprint) -> float:
    """How narrow an object is: as the scene file says (a stack seen from above looks wider), else as seen [m]."""
    obj = _declared(scene, key)
    if obj is not None and obj.shape == "box" and obj.size is not None:
        return min(obj.size[0], obj.size[1])
    if obj is not None and obj.shape == "cylinder" and obj.radius_m is not None:
        return 2 * obj.radius_m
    return seen.narrow_m


def own_extent(scene: Scene, key: str, seen: Footprint) -> Footprint:
    """An object as seen, with its bottom where it really is when it stands on something.

    From above, a camera sees an object's top, and takes its bottom for the table: a block on two others
    would seem 12 cm tall, grasped 9 cm above its "bottom" and let go that high over the next.  Where the
    scene file says how tall the object is, its bottom is that far below the top seen.
    """
    height = declared_height_m(scene, key)
    if height is None or seen.top_m - seen.bottom_m <= height + 0.01:
        return seen
    return dataclasses.replace(seen, bottom_m=seen.top_m - height)


def covering(ctrl: Controller, place: str, seen: dict[str, Footprint]) -> str | None:
    """What stands on `place`, hiding it from the cameras: the seen thing over it, or None.

    Which body is under which is the simulator's bookkeeping (as which body a detection is).
    """
    if place not in ctrl.sim.bodies:
        return None
    under = ctrl.sim.footprint(place)
    over = [
        (f.top_m, k)
        for k, f in seen.items()
        if k != place
        and float(np.linalg.norm(f.center[:2] - under.center[:2])) < COVERED_M
        and f.top_m > under.top_m + 0.005
    ]
    return min(over)[1] if over else None


def support(ctrl: Controller, held: str, held_size: Footprint, place: str) -> Footprint:
    """The thing to put `held` on, as seen, if the stack would stand; Unreachable saying why not otherwise."""
    seen = ctrl.surveyed(place)
    cover = covering(ctrl, place, seen)
    if cover is not None:
        raise Unreachable(
            f"the {cover} is on the {place}: put the {held} on the {cover}, or take the {cover} off first;"
            " nothing moved"
        )
    top, _ = ctrl.surveyed_place(place)
    if top.narrow_m < MIN_TOP_M:
        raise Unreachable(
            f"the {place}'s top is only {fmt_m(top.narrow_m)} across: the {held} would fall off it; nothing moved"
        )
    wide = max(held_size.narrow_m, held_size.wide_m)
    if wide > MAX_OVERHANG * top.narrow_m:
        raise Unreachable(
            f"the {held} ({fmt_m(wide)} wide) would topple off the {place} ({fmt_m(top.narrow_m)} across); put it on"
            " something wider or on the table; nothing moved"
        )
    height = top.top_m + (held_size.top_m - held_size.bottom_m)
    base = min(narrowest_m(ctrl.sim.scene, place, top), narrowest_m(ctrl.sim.scene, held, held_size))
    if height > MAX_HEIGHT_TO_WIDTH * base:
        raise Unreachable(
            f"a stack {fmt_m(height)} high on a {fmt_m(base)} base would topple (at most"
            f" {fmt_m(MAX_HEIGHT_TO_WIDTH * base)}); put the {held} somewhere else; nothing moved"
        )
    return top
