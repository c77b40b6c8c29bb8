"""Panda kinematics with Pinocchio: forward kinematics, frame Jacobians, damped-least-squares IK.

The model is built from the same URDF that pybullet loads; the finger joints are locked, so
configurations are the seven arm joints, in URDF order (the user's joints 1-7).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

IK_POSITION_TOL_M = 1e-6
IK_ROTATION_TOL_RAD = 1e-5


@dataclass(frozen=True)
class IKResult:
    """The outcome of one IK solve: the configuration, whether it converged, and its errors."""

    q: np.ndarray
    converged: bool
    position_error_m: float
    rotation_error_rad: float
    iterations: int


def rotation_top_down(yaw_rad: float) -> np.ndarray:
    """The TCP orientation that points the fingers straight down, turned by `yaw_rad` about z."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    rx = np.diag([1.0, -1.0, -1.0])
    return rz @ rx


class PandaKinematics:
    """Pinocchio model, data and the TCP frame, kept together."""

    def __init__(self, urdf: Path, tcp_frame: str, arm_joints: list[str]) -> None:
        full = pin.buildModelFromUrdf(str(urdf))
        lock = [full.getJointId(n) for n in full.names[1:] if n not in arm_joints]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        self.data = self.model.createData()
        if not self.model.existFrame(tcp_frame):
            names = [f.name for f in self.model.frames]
            raise ValueError(f"no frame '{tcp_frame}' in {urdf.name}; frames: {', '.join(names)}")
        self.tcp = self.model.getFrameId(tcp_frame)
        self.lower = np.array(self.model.lowerPositionLimit)
        self.upper = np.array(self.model.upperPositionLimit)
        self.velocity_limit = np.array(self.model.velocityLimit)
        self.nq = self.model.nq

    def fk(self, q: np.ndarray, frame: int | None = None) -> pin.SE3:
        """The pose of the TCP (or `frame`) in the base frame at configuration q."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.tcp if frame is None else frame].copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """The 6×7 TCP Jacobian in the local-world-aligned frame."""
        return pin.computeFrameJacobian(
            self.model, self.data, np.asarray(q, dtype=float), self.tcp, pin.LOCAL_WORLD_ALIGNED
        )

    def ik(
        self,
        position: np.ndarray,
        rotation: np.ndarray,
        q0: np.ndarray,
        max_iterations: int = 200,
        damping: float = 1e-3,
        restarts: int = 0,
    ) -> IKResult:
        """Damped least squares from q0 towards the TCP pose (position, rotation), within joint limits.

        With `restarts`, a solve that does not converge is tried again from seeded random
        configurations (deterministic), and the best result is returned.
        """
        target = pin.SE3(np.asarray(rotation, dtype=float), np.asarray(position, dtype=float))
        best = self._solve(target, np.asarray(q0, dtype=float), max_iterations, damping)
        rng = np.random.default_rng(0)
        for _ in range(restarts):
            if best.converged:
                break
            seed = rng.uniform(self.lower, self.upper)
            result = self._solve(target, seed, max_iterations, damping)
            if (not best.converged and result.converged) or result.position_error_m < best.position_error_m:
                best = result
        return best

    def _solve(self, target: pin.SE3, q0: np.ndarray, max_iterations: int, damping: float) -> IKResult:
        q = np.clip(q0.copy(), self.lower, self.upper)
        model, data = self.model, self.data
        pos_err = rot_err = float("inf")
        for it in range(max_iterations):
            pin.framesForwardKinematics(model, data, q)
            current = data.oMf[self.tcp]
            err = pin.log6(current.actInv(target)).vector
            pos_err = float(np.linalg.norm(target.translation - current.translation))
            rot_err = float(np.linalg.norm(err[3:]))
            if pos_err < IK_POSITION_TOL_M and rot_err < IK_ROTATION_TOL_RAD:
                return IKResult(q, True, pos_err, rot_err, it)
            jac = pin.computeFrameJacobian(model, data, q, self.tcp, pin.LOCAL)
            step = jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(6), err)
            q = np.clip(pin.integrate(model, q, step), self.lower, self.upper)
        return IKResult(q, False, pos_err, rot_err, max_iterations)
