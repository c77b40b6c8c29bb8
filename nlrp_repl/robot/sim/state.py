"""Where an object of the simulator is: a plain record."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ObjectState:
    """Where an object is: position [m], orientation (quaternion xyzw), and its AABB."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    aabb_min: tuple[float, float, float]
    aabb_max: tuple[float, float, float]
