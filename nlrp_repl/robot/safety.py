"""Defence in depth at the robot's edge: small checks on targets, plans and the world, whatever the planner said.

The controller refuses a clause whose numbers are not finite or not physical before it plans; the
simulator refuses any arm target that is not finite or that leaves the joint limits (a target may
still lie outside them when the arm already is, as long as it is no farther out: recovery moves
back in); and after every command the world is checked — joints within limits, the TCP above the
table, no NaN — and a violation stops the arm.  Each check returns or raises a message in the
user's terms, naming the bad value and the valid range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from nlrp_repl.domain import SDC
from nlrp_repl.errors import Unreachable

REACH_M = 0.855
"""How far the TCP gets from the shoulder [m] (the Panda's reach)."""
LIMIT_TOLERANCE_RAD = math.radians(0.5)
"""How far past a joint limit the simulated arm may sag before the world is called unsafe [rad]."""
TABLE_TOLERANCE_M = 0.005
"""How far below the table top the TCP may read (fingers pressing on it) before the world is unsafe [m]."""
MAX_DISTANCE_M = 10.0
"""No straight move longer than this is ever meant: refused before any arithmetic on it (1e300 m, 10^400 cm)."""
MAX_TURN_DEG = 360.0
"""No joint or gripper turn of more than a full circle is ever meant (the joints' ranges are smaller)."""


class UnsafeTarget(Unreachable):
    """A target the simulator refuses: not finite, or past the joint limits; the arm keeps its last safe target."""


def finite_amount(value: float, what: str, unit: str, valid: str) -> float:
    """The value if it is a finite number; Unreachable naming it and what is valid otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise Unreachable(f"{what} {value} {unit}: {value} is not a finite number; {valid}; nothing moved")
    return float(value)


def check_distance_m(value: float, what: str) -> float:
    """A Cartesian distance [m]: finite and not absurd (shorter ones past the reach are the controller's to explain)."""
    valid = f"the arm reaches about {REACH_M:.2f} m"
    value = finite_amount(value, what, "m", valid)
    if abs(value) > MAX_DISTANCE_M:
        raise Unreachable(f"{what} {value:g} m is out of reach: {valid}; nothing moved")
    return value


def check_turn_deg(value: float, what: str, lower_rad: float | None = None, upper_rad: float | None = None) -> float:
    """A turn [deg]: finite and at most a full circle (the joint's range, when given, is named)."""
    if lower_rad is not None and upper_rad is not None:
        valid = f"it turns from {math.degrees(lower_rad):.0f}° to {math.degrees(upper_rad):.0f}°"
    else:
        valid = f"a turn is at most {MAX_TURN_DEG:.0f}°"
    value = finite_amount(value, what, "degrees", valid)
    if abs(value) > MAX_TURN_DEG:
        raise Unreachable(f"{what} {value:g}° is more than a full turn: {valid}; nothing moved")
    return value


def joint_name(index: int) -> str:
    """How a joint is named to the user: 'joint 4' (1-based)."""
    return f"joint {index + 1}"


def target_problem(
    target: np.ndarray | Sequence[float], current: np.ndarray | Sequence[float], lower: np.ndarray, upper: np.ndarray
) -> str | None:
    """Why an arm target [rad] is unsafe, or None.

    Not finite: always unsafe.  Past a limit: unsafe unless the joint is already at least that far
    out (then a target between it and the limit moves back in, never somewhere worse).
    """
    q = np.asarray(target, dtype=float)
    now = np.asarray(current, dtype=float)
    if q.shape != lower.shape:
        return f"a target of {q.size} joint angles for an arm of {lower.size} joints"
    for j in range(q.size):
        if not math.isfinite(q[j]):
            return f"a target of {q[j]} for {joint_name(j)} (not a number)"
        over = max(lower[j] - q[j], q[j] - upper[j])
        if over <= LIMIT_TOLERANCE_RAD:
            continue
        already = max(lower[j] - now[j], now[j] - upper[j]) if math.isfinite(now[j]) else math.inf
        same_side = (q[j] < lower[j]) == (now[j] < lower[j])
        if not (same_side and over <= already + 1e-9):
            return (
                f"a target of {math.degrees(q[j]):.0f}° for {joint_name(j)}, past its limits"
                f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°)"
            )
    return None


def check_target(
    target: np.ndarray | Sequence[float], current: np.ndarray | Sequence[float], lower: np.ndarray, upper: np.ndarray
) -> None:
    """UnsafeTarget when `target_problem` finds one."""
    problem = target_problem(target, current, lower, upper)
    if problem is not None:
        raise UnsafeTarget(f"the simulator refused {problem}; the arm holds its last safe position")


def check_trajectory(q: np.ndarray, start: np.ndarray, lower: np.ndarray, upper: np.ndarray, what: str) -> None:
    """Every row of a planned trajectory [rad] is finite and no worse than `start` with respect to the limits."""
    rows = np.asarray(q, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != lower.size:
        raise Unreachable(f"{what}: the plan is malformed (shape {rows.shape}); nothing moved")
    if not np.all(np.isfinite(rows)):
        raise Unreachable(f"{what}: the plan holds joint angles that are not numbers; nothing moved")
    start = np.asarray(start, dtype=float)
    over = np.maximum(lower - rows, rows - upper)
    start_over = np.where(np.isfinite(start), np.maximum(lower - start, start - upper), np.inf)
    same_side = (rows < lower) == (start < lower)
    bad = (over > LIMIT_TOLERANCE_RAD) & ~(same_side & (over <= start_over + 1e-9))
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise Unreachable(
            f"{what} would take {joint_name(j)} to {math.degrees(rows[i, j]):.0f}°, past its limits"
            f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°); nothing moved"
        )


def world_problems(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tcp_position_m: np.ndarray,
    object_positions: Mapping[str, Sequence[float]],
) -> list[str]:
    """What is wrong with the world after a command: joints past limits, the TCP under the table, NaN anywhere."""
    problems: list[str] = []
    for j, v in enumerate(np.asarray(q, dtype=float)):
        if not math.isfinite(v):
            problems.append(f"{joint_name(j)} reads {v} (not a number)")
        elif v < lower[j] - LIMIT_TOLERANCE_RAD or v > upper[j] + LIMIT_TOLERANCE_RAD:
            problems.append(
                f"{joint_name(j)} is at {math.degrees(v):.0f}°, past its limits"
                f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°)"
            )
    tcp = np.asarray(tcp_position_m, dtype=float)
    if not np.all(np.isfinite(tcp)):
        problems.append("the TCP position is not a number")
    elif tcp[2] < -TABLE_TOLERANCE_M:
        problems.append(f"the TCP is {-tcp[2] * 100:.1f} cm below the table top")
    for key, position in object_positions.items():
        if not all(math.isfinite(float(v)) for v in position):
            problems.append(f"the {key}'s position is not a number")
    return problems


def check_clause(sdc: SDC, lower: np.ndarray, upper: np.ndarray) -> None:
    """Refuse a clause whose numbers no plan could honour: non-finite, absurd, or a joint that does not exist."""
    if sdc.joint is not None and not 1 <= sdc.joint <= lower.size:
        raise Unreachable(f"there is no joint {sdc.joint}; the arm's joints are 1 to {lower.size}")
    speed = getattr(sdc, "speed", None)
    if speed is not None and not (math.isfinite(speed) and speed > 0):
        raise Unreachable(f"a speed of {speed} is not one the arm can move at; give a positive fraction, e.g. 0.5")
    if sdc.path is None:
        return
    value, unit = sdc.path.value, sdc.path.unit
    if unit == "m":
        check_distance_m(value, f"moving {(sdc.place or '').lower() or 'by'}".strip())
    elif unit == "deg":
        j = (sdc.joint - 1) if sdc.level == "joint" and sdc.joint is not None else None
        limits = (float(lower[j]), float(upper[j])) if j is not None else (None, None)
        what = f"turning joint {sdc.joint} by" if j is not None else "turning the gripper by"
        check_turn_deg(value, what, *limits)
    else:
        raise Unreachable(f"a path in '{unit}' is not one the arm can follow; lengths are in m, turns in degrees")


def check_tcp_heights(heights_m: Sequence[float], start_m: float, what: str) -> None:
    """The TCP along a plan stays above the table top [m] — or, if it starts below, goes no lower."""
    floor = min(0.0, start_m) - TABLE_TOLERANCE_M
    lowest = min(heights_m, default=start_m)
    if not all(math.isfinite(h) for h in heights_m):
        raise Unreachable(f"{what}: the plan puts the hand nowhere (not a number); nothing moved")
    if lowest < floor:
        raise Unreachable(f"{what} would take the hand {-lowest * 100:.1f} cm below the table top; nothing moved")
