"""Contact and collision queries of the simulator, and the poses set for them between save and restore."""

from __future__ import annotations

from typing import Any

import numpy as np

LANDING_STEP_M = 0.003
"""A let-down object touching something this much above its lowest touch would not sit flat [m]."""


class Contacts:
    """Sim's part that says what touches what, now or were the arm or an object put elsewhere."""

    p: Any
    robot: int
    arm: list[int]
    tcp_link: int
    finger_links: list[int]
    bodies: dict[str, int]
    _body_names: dict[int, str]
    _robot_link_names: dict[int, str]

    def in_contact(self, a: int, b: int, link_a: int | None = None) -> bool:
        """Whether bodies a (optionally its link) and b touch now."""
        if link_a is None:
            return bool(self.p.getContactPoints(bodyA=a, bodyB=b))
        return bool(self.p.getContactPoints(bodyA=a, bodyB=b, linkIndexA=link_a))

    def fingers_touching(self, key: str) -> list[bool]:
        """For each finger, whether it touches the object `key` now."""
        body = self.bodies[key]
        return [self.in_contact(self.robot, body, link) for link in self.finger_links]

    def robot_hits(self, ignore: set[int], margin_m: float = 0.0) -> list[tuple[str, str]]:
        """(link, body) pairs of the robot closer than margin to other bodies, ignoring `ignore` bodies."""
        self.p.performCollisionDetection()
        hits = []
        names, links = self._body_names, self._robot_link_names
        for key, body in self.bodies.items():
            if body in ignore or body == self.robot:
                continue
            for pt in self.p.getClosestPoints(self.robot, body, margin_m):
                if pt[3] == -1:
                    continue  # the fixed base stands on the table
                hits.append((links.get(pt[3], str(pt[3])), names.get(body, key)))
        return hits

    def body_hits(self, key: str, ignore: set[int], margin_m: float = 0.0) -> list[str]:
        """The names of the bodies an object is closer than margin to (the robot and `ignore` bodies aside)."""
        self.p.performCollisionDetection()
        body = self.bodies[key]
        return [
            name
            for name, other in self.bodies.items()
            if other not in ignore
            and other not in (body, self.robot)
            and self.p.getClosestPoints(body, other, margin_m)
        ]

    def landing_hits(self, key: str, drop_m: float, ignore: set[int]) -> list[str]:
        """The bodies an object, let down `drop_m` from where it is, would touch above what it lands on.

        What it lands on is where the lowest touch is; a touch higher up (a box's wall, a neighbour's
        side) means it would not sit flat.  The object is moved: call between save and restore.
        """
        body = self.bodies[key]
        pos, orn = self.p.getBasePositionAndOrientation(body)
        self.p.resetBasePositionAndOrientation(body, [pos[0], pos[1], pos[2] - drop_m], orn)
        self.p.performCollisionDetection()
        touches = [
            (pt[6][2], name)
            for name, other in self.bodies.items()
            if other not in ignore and other not in (body, self.robot)
            for pt in self.p.getClosestPoints(body, other, 0.0)
        ]
        if not touches:
            return []
        floor = min(z for z, _ in touches)
        return sorted({name for z, name in touches if z > floor + LANDING_STEP_M})

    def touching(self, key: str) -> set[int]:
        """The bodies an object touches now (the robot aside)."""
        body = self.bodies[key]
        return {pt[2] for pt in self.p.getContactPoints(bodyA=body) if pt[2] != self.robot}

    def grip_of(self, key: str) -> tuple[Any, Any]:
        """How the hand holds an object now: the object's pose in the TCP's frame (position, quaternion)."""
        state = self.p.getLinkState(self.robot, self.tcp_link, computeForwardKinematics=True)
        inv_pos, inv_orn = self.p.invertTransform(state[4], state[5])
        pos, orn = self.p.getBasePositionAndOrientation(self.bodies[key])
        return self.p.multiplyTransforms(inv_pos, inv_orn, pos, orn)

    def carry(self, key: str, grip: tuple[Any, Any]) -> None:
        """Put an object where the hand, as it is now, holds it by `grip` (for checks: physics is not stepped)."""
        state = self.p.getLinkState(self.robot, self.tcp_link, computeForwardKinematics=True)
        pos, orn = self.p.multiplyTransforms(state[4], state[5], grip[0], grip[1])
        self.p.resetBasePositionAndOrientation(self.bodies[key], pos, orn)

    def pose_arm(self, q: np.ndarray) -> None:
        """Put the arm at q at once, with no physics and no motor targets (for checks between save and restore)."""
        for j, v in zip(self.arm, q, strict=True):
            self.p.resetJointState(self.robot, j, float(v))
