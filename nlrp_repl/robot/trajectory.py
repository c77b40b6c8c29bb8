"""Joint trajectories θ(t), sampled at the control rate: minimum-jerk in joint space, straight Cartesian lines.

Every trajectory is an (N, 7) array of joint angles, one row per control tick, that starts at
the current configuration; durations are chosen so that no joint exceeds `SPEED_FRACTION` of
its velocity limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nlrp_repl.robot.kinematics import PandaKinematics

SPEED_FRACTION = 0.35
CARTESIAN_SPEED_M_S = 0.12
ROTATION_SPEED_RAD_S = 0.8
MIN_DURATION_S = 0.4
PEAK = 1.875  # the peak of d/dτ of the minimum-jerk profile


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk (quintic) time scaling s(τ), τ in [0, 1]: 0 to 1, at rest at both ends."""
    tau = np.clip(tau, 0.0, 1.0)
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def _times(duration_s: float, hz: int) -> np.ndarray:
    n = max(2, int(np.ceil(duration_s * hz)) + 1)
    return np.linspace(0.0, 1.0, n)


def joint_duration(q0: np.ndarray, q1: np.ndarray, velocity_limit: np.ndarray) -> float:
    """The shortest minimum-jerk duration [s] that keeps each joint under SPEED_FRACTION of its limit."""
    need = PEAK * np.abs(np.asarray(q1) - np.asarray(q0)) / (SPEED_FRACTION * velocity_limit)
    return float(max(MIN_DURATION_S, need.max()))


def joint_move(q0: np.ndarray, q1: np.ndarray, velocity_limit: np.ndarray, hz: int) -> np.ndarray:
    """A minimum-jerk joint-space trajectory from q0 to q1."""
    s = min_jerk(_times(joint_duration(q0, q1, velocity_limit), hz))[:, None]
    return np.asarray(q0)[None, :] + s * (np.asarray(q1) - np.asarray(q0))[None, :]


@dataclass(frozen=True)
class LinePlan:
    """A straight TCP line solved by IK at every tick; `worst_error_m` is the largest IK position error."""

    q: np.ndarray
    converged: bool
    worst_error_m: float
    worst_rotation_rad: float


def cartesian_line(
    kin: PandaKinematics,
    q0: np.ndarray,
    goal_position: np.ndarray,
    goal_rotation: np.ndarray,
    hz: int,
) -> LinePlan:
    """A straight TCP line from its pose at q0 to the goal pose (orientation slerped), minimum-jerk in time."""
    start = kin.fk(q0)
    distance = float(np.linalg.norm(goal_position - start.translation))
    angle = float(np.linalg.norm(pin.log3(start.rotation.T @ goal_rotation)))
    duration = max(MIN_DURATION_S, PEAK * distance / CARTESIAN_SPEED_M_S, PEAK * angle / ROTATION_SPEED_RAD_S)
    s = min_jerk(_times(duration, hz))
    rel = pin.log3(start.rotation.T @ goal_rotation)
    out = np.empty((len(s), kin.nq))
    q = np.asarray(q0, dtype=float)
    worst, worst_rot, ok = 0.0, 0.0, True
    for i, si in enumerate(s):
        position = start.translation + si * (goal_position - start.translation)
        rotation = start.rotation @ pin.exp3(si * rel)
        result = kin.ik(position, rotation, q, max_iterations=60)
        q = result.q
        out[i] = q
        worst = max(worst, result.position_error_m)
        worst_rot = max(worst_rot, result.rotation_error_rad)
        ok = ok and result.converged
    return LinePlan(out, ok, worst, worst_rot)


def hold(q: np.ndarray, duration_s: float, hz: int) -> np.ndarray:
    """Stay at q for a while (settling, or while the gripper acts)."""
    return np.repeat(np.asarray(q)[None, :], max(1, int(duration_s * hz)), axis=0)
