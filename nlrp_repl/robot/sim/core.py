"""The simulator's core: the client, the table and the Panda, the arm's and fingers' motors, time and saved states."""

from __future__ import annotations

import contextlib
import math
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from nlrp_repl.errors import SceneError
from nlrp_repl.robot.safety import UnsafeTarget, check_target
from nlrp_repl.robot.sim.articulation import Articulation
from nlrp_repl.robot.sim.contacts import Contacts
from nlrp_repl.robot.sim.objects import Objects
from nlrp_repl.robot.sim.rendering import Rendering
from nlrp_repl.scene import Scene

HZ = 240
GRIPPER_FORCE_N = 40.0
FINGER_MAX_M = 0.04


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


class Sim(Objects, Articulation, Contacts, Rendering):
    """A headless pybullet world built from a Scene.

    Its parts (objects, articulation, contacts, rendering) are this package's other modules; only this
    package holds the pybullet client.
    """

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
