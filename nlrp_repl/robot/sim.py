"""The simulator facade: one pybullet client in DIRECT mode that owns the table, the Panda and the objects.

Bodies, joints and links are looked up by name, never by index.  Close it (or use it as a
context manager) to free the client.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nlrp_repl.domain import Footprint
from nlrp_repl.errors import SceneError
from nlrp_repl.robot.safety import UnsafeTarget, check_target
from nlrp_repl.scene import Scene, SceneObject

HZ = 240
GRIPPER_FORCE_N = 40.0
FINGER_MAX_M = 0.04
JOINT_FRICTION_N = 3.0
"""What holds an object's joint (a drawer's slide) where it is left: a motor that resists with this much [N]."""
LANDING_STEP_M = 0.003
"""A let-down object touching something this much above its lowest touch would not sit flat [m]."""
FILL_RAYS = 24
"""Rays per side of the grid that measures how much of its box an object's outline fills from above."""


@contextlib.contextmanager
def _quiet_c_output() -> Iterator[None]:
    """Silence what the C library prints on connect ("argv[0]=", the build time): stdout is the JSON channel."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def data_path() -> Path:
    """pybullet_data's folder (the Panda, the teddy bear, the tray)."""
    import pybullet_data

    return Path(pybullet_data.getDataPath())


@dataclass(frozen=True)
class ObjectState:
    """Where an object is: position [m], orientation (quaternion xyzw), and its AABB."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    aabb_min: tuple[float, float, float]
    aabb_max: tuple[float, float, float]


class Sim:
    """A headless pybullet world built from a Scene."""

    def __init__(self, scene: Scene, hz: int = HZ) -> None:
        with _quiet_c_output():
            import pybullet
            from pybullet_utils.bullet_client import BulletClient

            self.p: Any = BulletClient(connection_mode=pybullet.DIRECT)
        self.scene = scene
        self.hz = hz
        self.dt = 1.0 / hz
        self.pb = pybullet
        self.ticks = 0
        try:
            self._build()
        except BaseException:
            self.close()
            raise

    # -- construction ---------------------------------------------------------------------

    def _build(self) -> None:
        p, scene = self.p, self.scene
        p.setAdditionalSearchPath(str(data_path()))
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(self.dt)
        p.setPhysicsEngineParameter(numSolverIterations=150)
        sx, sy, sz = scene.table_size
        cx, cy = scene.table_center_xy
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sz / 2])
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sz / 2], rgbaColor=scene.table_colour)
        self.table = p.createMultiBody(0, shape, visual, [cx, cy, -sz / 2])
        p.changeDynamics(self.table, -1, lateralFriction=1.0)
        self.bodies: dict[str, int] = {"Table": self.table}
        self.local_box: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        """Per object, its box in its own frame at spawn: (centre offset from the base, edge lengths) [m]."""
        self.fill: dict[str, float] = {}
        """Per object, the share of that box's top its outline fills seen from above (π/4 round, 1 square)."""
        urdf = scene.robot["urdf"]
        self.urdf_path = data_path() / urdf
        self.robot = p.loadURDF(urdf, [0, 0, 0], useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        self.bodies["Robot"] = self.robot
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {"base": -1}
        for j in range(p.getNumJoints(self.robot)):
            info = p.getJointInfo(self.robot, j)
            self.joints[info[1].decode()] = j
            self.links[info[12].decode()] = j
        self.arm_joint_names = [
            p.getJointInfo(self.robot, j)[1].decode()
            for j in range(p.getNumJoints(self.robot))
            if p.getJointInfo(self.robot, j)[2] == p.JOINT_REVOLUTE
        ]
        self.arm = [self.joints[n] for n in self.arm_joint_names]
        self.fingers = [self._joint(n) for n in scene.robot["finger_joints"]]
        self.tcp_link = self._link(scene.robot["tcp_link"])
        self.hand_link = self._link(scene.robot["hand_link"])
        self.finger_links = [self._link(n) for n in scene.robot["finger_links"]]
        limits = [p.getJointInfo(self.robot, j) for j in self.arm]
        self.lower = np.array([i[8] for i in limits])
        self.upper = np.array([i[9] for i in limits])
        self.effort = np.array([i[10] for i in limits])
        for link in self.finger_links:
            p.changeDynamics(self.robot, link, lateralFriction=1.0, spinningFriction=0.001, frictionAnchor=True)
        self.object_joints: dict[str, dict[str, int]] = {}
        """Per articulated object (a cabinet's drawer), its movable joints by URDF name."""
        self.object_links: dict[str, dict[str, int]] = {}
        """Per articulated object, its links by URDF name (the base is "base")."""
        for obj in scene.objects:
            self.bodies[obj.key] = self._spawn(obj)
            self._articulate(obj.key)
        # names by pybullet index, for the collision queries of every checked motion (the scene's bodies are fixed)
        self._body_names = {v: k for k, v in self.bodies.items()}
        self._robot_link_names = {v: k for k, v in self.links.items()}
        self._object_link_names = {key: {v: k for k, v in links.items()} for key, links in self.object_links.items()}
        self.reset_arm(self.named_pose("home"))
        self.set_gripper(FINGER_MAX_M * 2)
        for _ in range(int(0.5 * self.hz)):
            self.p.stepSimulation()

    def _joint(self, name: str) -> int:
        if name not in self.joints:
            raise SceneError(f"the robot has no joint '{name}'; joints: {', '.join(self.joints)}")
        return self.joints[name]

    def _link(self, name: str) -> int:
        if name not in self.links:
            raise SceneError(f"the robot has no link '{name}'; links: {', '.join(self.links)}")
        return self.links[name]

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

    # -- state -----------------------------------------------------------------------------

    def named_pose(self, name: str) -> np.ndarray:
        """A named pose from the scene, as arm joint angles [rad] (joints by URDF name)."""
        poses = self.scene.poses_deg
        if name not in poses:
            raise SceneError(f"no pose '{name}' in scene '{self.scene.name}'; poses: {', '.join(poses)}")
        pose = poses[name]
        unknown = [n for n in pose if n not in self.arm_joint_names]
        if unknown:
            raise SceneError(f"pose '{name}' names unknown joints {unknown}; arm joints: {self.arm_joint_names}")
        return np.radians([pose.get(n, 0.0) for n in self.arm_joint_names])

    def arm_q(self) -> np.ndarray:
        """The arm's joint angles [rad], joints 1-7."""
        return np.array([s[0] for s in self.p.getJointStates(self.robot, self.arm)])

    def gripper_opening_m(self) -> float:
        """The distance between the fingers [m]."""
        return float(sum(s[0] for s in self.p.getJointStates(self.robot, self.fingers)))

    def reset_arm(self, q: np.ndarray) -> None:
        """Teleport the arm to q (no physics) and hold it there; UnsafeTarget if q is not finite or past the limits."""
        check_target(q, self.arm_q(), self.lower, self.upper)
        for j, v in zip(self.arm, q, strict=True):
            self.p.resetJointState(self.robot, j, float(v))
        self.command_arm(q)

    def command_arm(self, q: np.ndarray) -> None:
        """Position targets for the arm joints (the controller's command for this tick).

        Refused (UnsafeTarget) when not finite or past the joint limits, whatever the planner said:
        the arm then keeps its last safe target.
        """
        check_target(q, self.arm_q(), self.lower, self.upper)
        self.p.setJointMotorControlArray(
            self.robot,
            self.arm,
            self.pb.POSITION_CONTROL,
            targetPositions=list(map(float, q)),
            forces=list(self.effort * 2),
            positionGains=[0.3] * 7,
            velocityGains=[1.0] * 7,
        )

    def set_gripper(self, opening_m: float, force_n: float = GRIPPER_FORCE_N) -> None:
        """Drive both fingers towards a total opening [m], with at most `force_n` each (UnsafeTarget if not finite)."""
        if not (math.isfinite(opening_m) and math.isfinite(force_n)):
            raise UnsafeTarget(f"the simulator refused a gripper opening of {opening_m} m with {force_n} N")
        target = min(max(opening_m / 2, 0.0), FINGER_MAX_M)
        for j in self.fingers:
            self.p.setJointMotorControl2(
                self.robot, j, self.pb.POSITION_CONTROL, targetPosition=target, force=force_n, maxVelocity=0.1
            )

    def step(self, n: int = 1) -> None:
        """Advance physics n ticks."""
        for _ in range(n):
            self.p.stepSimulation()
        self.ticks += n

    @property
    def time_s(self) -> float:
        """Simulated time since the world was built [s]."""
        return self.ticks * self.dt

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The TCP position [m] and rotation matrix, from pybullet."""
        return self.link_pose(self.tcp_link)

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        """A robot link's frame now: its position [m] and rotation matrix (a camera's mount)."""
        state = self.p.getLinkState(self.robot, link, computeForwardKinematics=True)
        rot = np.array(self.p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]), rot

    def camera_image(
        self,
        size: tuple[int, int],
        view: tuple[list[float], list[float], list[float]],
        lens: tuple[float, float, float],
        light: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A TinyRenderer (CPU) image of `size` (width, height) from `view` (eye, target, up) through `lens`.

        lens: the vertical field of view [deg], near and far [m]; light: getCameraImage's light arguments.
        Returns RGBA (H×W×4 uint8), the depth buffer (H×W, 0-1), each pixel's body id and link index
        packed (H×W int64, -1 for none) and the view matrix (4×4, base frame to camera).
        """
        p = self.p
        width, height = size
        fov_deg, near, far = lens
        view_matrix = p.computeViewMatrix(*view)
        proj = p.computeProjectionMatrixFOV(fov_deg, width / height, near, far)
        _, _, rgba, depth, seg = p.getCameraImage(
            width,
            height,
            view_matrix,
            proj,
            renderer=self.pb.ER_TINY_RENDERER,
            flags=self.pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
            **(light or {}),
        )
        return (
            np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4)),
            np.reshape(np.asarray(depth, dtype=np.float64), (height, width)),
            np.reshape(np.asarray(seg, dtype=np.int64), (height, width)),
            np.array(view_matrix).reshape(4, 4).T,
        )

    def add_marker(self, half_extents_m: list[float] | None = None, radius_m: float | None = None) -> int:
        """A shape that is only seen (a box of half extents, else a ball of radius), out of sight; its body id."""
        p = self.p
        if half_extents_m is not None:
            shape = p.createVisualShape(p.GEOM_BOX, halfExtents=half_extents_m)
        else:
            shape = p.createVisualShape(p.GEOM_SPHERE, radius=radius_m)
        return int(p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape, basePosition=[0, 0, -1]))

    def put_body(self, body: int, position: list[float], yaw_rad: float) -> None:
        """Teleport a body (a marker) to a position [m], turned about the vertical."""
        self.p.resetBasePositionAndOrientation(body, position, self.p.getQuaternionFromEuler([0, 0, yaw_rad]))

    def set_colour(self, body: int, rgba: list[float]) -> None:
        """Colour a body (its base) as seen by the cameras."""
        self.p.changeVisualShape(body, -1, rgbaColor=rgba)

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

    def shift_object(self, key: str, offset: np.ndarray) -> None:
        """Move an object by an offset [m] at once, with no physics (for checks between save and restore)."""
        body = self.bodies[key]
        position, orientation = self.p.getBasePositionAndOrientation(body)
        self.p.resetBasePositionAndOrientation(body, (np.array(position) + offset).tolist(), orientation)

    def pose_arm(self, q: np.ndarray) -> None:
        """Put the arm at q at once, with no physics and no motor targets (for checks between save and restore)."""
        for j, v in zip(self.arm, q, strict=True):
            self.p.resetJointState(self.robot, j, float(v))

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

    def touching(self, key: str) -> set[int]:
        """The bodies an object touches now (the robot aside)."""
        body = self.bodies[key]
        return {pt[2] for pt in self.p.getContactPoints(bodyA=body) if pt[2] != self.robot}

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

    def save(self) -> int:
        """Save the whole physics state in memory; returns its id."""
        return int(self.p.saveState())

    def restore(self, state_id: int) -> None:
        """Restore a state saved with `save` (bodies, joints, velocities)."""
        self.p.restoreState(stateId=state_id)

    def forget(self, state_id: int) -> None:
        """Free a saved state."""
        self.p.removeState(state_id)

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        p = getattr(self, "p", None)
        if p is not None:
            with contextlib.suppress(Exception):  # already disconnected
                p.disconnect()
            self.p = None

    def __enter__(self) -> Sim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
