"""The scene's objects in the simulator: spawning them, where they are, and arranging them (for trials and data)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nlrp_repl.domain import Footprint
from nlrp_repl.robot.sim.state import ObjectState
from nlrp_repl.scene import Scene, SceneObject

FILL_RAYS = 24
"""Rays per side of the grid that measures how much of its box an object's outline fills from above."""


class Objects:
    """Sim's part that puts the scene's objects into the world and reports where they are."""

    p: Any
    scene: Scene
    table: int
    bodies: dict[str, int]
    local_box: dict[str, tuple[np.ndarray, np.ndarray]]
    fill: dict[str, float]

    def _spawn(self, obj: SceneObject) -> int:
        p = self.p
        x, y = obj.position_xy
        orn = p.getQuaternionFromEuler([0, 0, math.radians(obj.yaw_deg)])
        if obj.shape == "mesh":
            assert obj.urdf is not None
            body = p.loadURDF(obj.urdf, [x, y, 0.2], [0, 0, 0, 1], globalScaling=obj.scale, useFixedBase=obj.fixed)
            p.changeVisualShape(body, -1, rgbaColor=obj.colour)
            if not obj.fixed:
                p.changeDynamics(body, -1, mass=obj.mass_kg)
        else:
            if obj.shape == "box":
                assert obj.size is not None
                half = [s / 2 for s in obj.size]
                col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
                vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=obj.colour)
            else:
                assert obj.radius_m is not None and obj.height_m is not None
                col = p.createCollisionShape(p.GEOM_CYLINDER, radius=obj.radius_m, height=obj.height_m)
                vis = p.createVisualShape(
                    p.GEOM_CYLINDER, radius=obj.radius_m, length=obj.height_m, rgbaColor=obj.colour
                )
            body = p.createMultiBody(0.0 if obj.fixed else obj.mass_kg, col, vis, [x, y, 0.2])
        pos, _ = p.getBasePositionAndOrientation(body)
        lo, hi = p.getAABB(body)
        self.local_box[obj.key] = ((np.array(lo) + np.array(hi)) / 2 - np.array(pos), np.array(hi) - np.array(lo))
        self.fill[obj.key] = self._fill_from_above(body)
        p.resetBasePositionAndOrientation(body, pos, orn)
        self._rest_on_table(body, (x, y))
        p.changeDynamics(
            body, -1, lateralFriction=obj.friction, spinningFriction=0.001, rollingFriction=0.0001, frictionAnchor=True
        )
        return body

    def _fill_from_above(self, body: int) -> float:
        """The share of the body's box (as it lies now, alone at its height) that rays straight down meet it in."""
        lo, hi = self.p.getAABB(body)
        share = (np.arange(FILL_RAYS) + 0.5) / FILL_RAYS
        xs, ys = np.meshgrid(lo[0] + share * (hi[0] - lo[0]), lo[1] + share * (hi[1] - lo[1]))
        starts = [(x, y, hi[2] + 0.01) for x, y in zip(xs.ravel(), ys.ravel(), strict=True)]
        ends = [(x, y, lo[2] - 0.001) for x, y, _ in starts]
        hits = self.p.rayTestBatch(starts, ends)
        return sum(h[0] == body for h in hits) / len(hits)

    def _rest_on_table(self, body: int, xy: tuple[float, float]) -> None:
        """Put the body's footprint centre at xy and its bottom on the table top."""
        pos, orn = self.p.getBasePositionAndOrientation(body)
        lo, hi = self.p.getAABB(body)
        dx, dy = xy[0] - (lo[0] + hi[0]) / 2, xy[1] - (lo[1] + hi[1]) / 2
        self.p.resetBasePositionAndOrientation(body, [pos[0] + dx, pos[1] + dy, pos[2] - lo[2] + 0.0005], orn)

    def move_object(self, key: str, xy: tuple[float, float], yaw_deg: float) -> None:
        """Teleport an object to stand on the table at xy with a yaw (for randomised trials and data)."""
        body = self.bodies[key]
        orn = self.p.getQuaternionFromEuler([0, 0, math.radians(yaw_deg)])
        self.p.resetBasePositionAndOrientation(body, [xy[0], xy[1], 0.3], orn)
        self.p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
        self._rest_on_table(body, xy)

    def surfaces(self, key: str) -> list[tuple[float, float]]:
        """The middles (x, y) of an object's parts, seen from above: its body, and each link (a drawer)."""
        body = self.bodies[key]
        out = []
        for link in range(-1, self.p.getNumJoints(body)):
            lo, hi = self.p.getAABB(body, link)
            out.append(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2))
        return out

    def drop_onto(self, key: str, xy: tuple[float, float], yaw_deg: float) -> None:
        """Teleport an object over xy and down onto whatever is under its footprint there (for randomised data).

        On a block it stands on the block, in a bowl, a tray or an open drawer on its floor, elsewhere on the
        table; the arm and anything not of the scene are looked through.
        """
        self.move_object(key, (5.0, 5.0), yaw_deg)  # out of its own way
        body = self.bodies[key]
        lo, hi = self.p.getAABB(body)
        half = (np.array(hi[:2]) - np.array(lo[:2])) / 2
        corners = ((0, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))
        floor = max(self._surface_below(np.array(xy) + 0.8 * half * np.array(c)) for c in corners)
        self.move_object(key, xy, yaw_deg)
        pos, orn = self.p.getBasePositionAndOrientation(body)
        self.p.resetBasePositionAndOrientation(body, [pos[0], pos[1], pos[2] + floor], orn)

    def _surface_below(self, xy: np.ndarray, top_m: float = 1.5) -> float:
        """The height of the first surface of the table or a scene object under xy [m] (0: the table's)."""
        solid = {self.table, *(self.bodies[k] for k in self.object_keys())}
        z = top_m
        for _ in range(8):
            hit = self.p.rayTest([xy[0], xy[1], z], [xy[0], xy[1], -0.05])[0]
            if hit[0] < 0:
                return 0.0
            if hit[0] in solid:
                return max(0.0, float(hit[3][2]))
            z = float(hit[3][2]) - 0.001  # the arm or a distractor: look on below it
        return 0.0

    def shift_object(self, key: str, offset: np.ndarray) -> None:
        """Move an object by an offset [m] at once, with no physics (for checks between save and restore)."""
        body = self.bodies[key]
        position, orientation = self.p.getBasePositionAndOrientation(body)
        self.p.resetBasePositionAndOrientation(body, (np.array(position) + offset).tolist(), orientation)

    def object_state(self, key: str) -> ObjectState:
        """Where an object is now."""
        body = self.bodies[key]
        pos, orn = self.p.getBasePositionAndOrientation(body)
        lo, hi = self.p.getAABB(body)
        return ObjectState(tuple(pos), tuple(orn), tuple(lo), tuple(hi))

    def footprint(self, key: str) -> Footprint:
        """The object's horizontal extent and heading now, from its own box and orientation (upright or not)."""
        pos, orn = self.p.getBasePositionAndOrientation(self.bodies[key])
        rot = np.array(self.p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        offset, size = self.local_box[key]
        center = np.array(pos) + rot @ offset
        vertical = int(np.argmax(np.abs(rot[2, :])))
        horizontal = sorted((i for i in range(3) if i != vertical), key=lambda i: size[i])
        narrow = horizontal[0]
        direction = rot[:2, narrow]
        lo, hi = self.p.getAABB(self.bodies[key])
        return Footprint(
            center,
            float(math.atan2(direction[1], direction[0])),
            float(size[narrow]),
            float(size[horizontal[1]]),
            float(lo[2]),
            float(hi[2]),
            fill=self.fill[key],
        )

    def object_keys(self) -> list[str]:
        """The scene objects' lexicon keys."""
        return [o.key for o in self.scene.objects]
