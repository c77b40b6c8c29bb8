"""Articulated objects in the simulator (a cabinet's drawer): their joints, links and travel."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nlrp_repl.errors import SceneError

JOINT_FRICTION_N = 3.0
"""What holds an object's joint (a drawer's slide) where it is left: a motor that resists with this much [N]."""


class Articulation:
    """Sim's part for objects with joints that move: looked up by URDF name, never by index."""

    p: Any
    robot: int
    bodies: dict[str, int]
    object_joints: dict[str, dict[str, int]]
    object_links: dict[str, dict[str, int]]
    _robot_link_names: dict[int, str]
    _object_link_names: dict[str, dict[int, str]]

    def _articulate(self, key: str) -> None:
        """Record an object's movable joints and links; each joint holds where it is left, against a little friction."""
        p, body = self.p, self.bodies[key]
        joints, links = {}, {"base": -1}
        for j in range(p.getNumJoints(body)):
            info = p.getJointInfo(body, j)
            links[info[12].decode()] = j
            if info[2] in (p.JOINT_PRISMATIC, p.JOINT_REVOLUTE):
                joints[info[1].decode()] = j
                p.setJointMotorControl2(body, j, p.VELOCITY_CONTROL, targetVelocity=0.0, force=JOINT_FRICTION_N)
        if joints:
            self.object_joints[key], self.object_links[key] = joints, links

    def _articulated(self, key: str, joint: str | None = None) -> tuple[int, dict[str, int]]:
        """The body and joints of an articulated object; SceneError naming the valid objects or joints."""
        if key not in self.object_joints:
            raise SceneError(
                f"the {key} has no joint that moves; objects that do: {', '.join(self.object_joints) or 'none'}"
            )
        joints = self.object_joints[key]
        if joint is not None and joint not in joints:
            raise SceneError(f"the {key} has no joint '{joint}'; its joints: {', '.join(joints)}")
        return self.bodies[key], joints

    def joint_travel(self, key: str, joint: str) -> tuple[float, float, float]:
        """Where an object's joint is, and its limits: (position, lower, upper) [m for a slide, rad for a hinge]."""
        body, joints = self._articulated(key, joint)
        info = self.p.getJointInfo(body, joints[joint])
        return float(self.p.getJointState(body, joints[joint])[0]), float(info[8]), float(info[9])

    def joint_axis(self, key: str, joint: str) -> np.ndarray:
        """The direction a joint moves its link, in the base frame (a unit vector; for a slide, opening it)."""
        body, joints = self._articulated(key, joint)
        info = self.p.getJointInfo(body, joints[joint])
        parent = info[16]
        orientation = (
            self.p.getBasePositionAndOrientation(body)[1]
            if parent == -1
            else self.p.getLinkState(body, parent, computeForwardKinematics=True)[5]
        )
        frame = self.p.multiplyTransforms([0, 0, 0], orientation, [0, 0, 0], info[15])[1]
        rotation = np.array(self.p.getMatrixFromQuaternion(frame)).reshape(3, 3)
        axis = rotation @ np.array(info[13], dtype=float)
        return axis / np.linalg.norm(axis)

    def joint_link(self, key: str, joint: str) -> str:
        """The link a joint of an articulated object moves (a drawer's slide moves the drawer), by URDF name."""
        _, joints = self._articulated(key, joint)
        return next(name for name, index in self.object_links[key].items() if index == joints[joint])

    def link_box(self, key: str, link: str) -> tuple[np.ndarray, np.ndarray]:
        """The axis-aligned box round one link of an articulated object now: (lowest corner, highest corner) [m]."""
        body, _ = self._articulated(key)
        links = self.object_links[key]
        if link not in links:
            raise SceneError(f"the {key} has no link '{link}'; its links: {', '.join(links)}")
        lo, hi = self.p.getAABB(body, links[link])
        return np.array(lo), np.array(hi)

    def set_joint(self, key: str, joint: str, position: float) -> None:
        """Put an object's joint at a position at once (for trials and data), within its limits (SceneError if not)."""
        body, joints = self._articulated(key, joint)
        _, lower, upper = self.joint_travel(key, joint)
        if not (math.isfinite(position) and lower - 1e-9 <= position <= upper + 1e-9):
            raise SceneError(f"the {key}'s joint '{joint}' goes from {lower:g} to {upper:g}, not to {position!r}")
        self.p.resetJointState(body, joints[joint], float(position))

    def hits_on_links(self, key: str, allowed: set[str], margin_m: float = 0.0) -> list[tuple[str, str]]:
        """(robot link, object link) pairs of the robot closer than margin to an articulated object's links.

        The links in `allowed` (a handle the hand takes) do not count.
        """
        body, _ = self._articulated(key)
        links = self.object_links[key]
        unknown = allowed - set(links)
        if unknown:
            raise SceneError(f"the {key} has no link {', '.join(sorted(unknown))}; its links: {', '.join(links)}")
        names, robot_links = self._object_link_names[key], self._robot_link_names
        self.p.performCollisionDetection()
        return [
            (robot_links.get(pt[3], str(pt[3])), names.get(pt[4], str(pt[4])))
            for pt in self.p.getClosestPoints(self.robot, body, margin_m)
            if names.get(pt[4]) not in allowed
        ]
