"""The speed a command states ("slowly", "quickly"): every trajectory of its plan retimed, the same path.

A planned trajectory is one row of joint angles per control tick; a speed of 0.5 stretches it to
twice as many ticks (the same minimum-jerk profile, twice as long), 1.5 squeezes it to two thirds.
The path is the one the controller checked (limits, reach, collisions); only its timing changes, and
never so fast that a joint passes `MAX_VELOCITY_SHARE` of its velocity limit.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nlrp_repl.robot.plan import Plan, Segment

MIN_SPEED = 0.1
"""The slowest pace honoured (a tenth of the normal speed): slower would look like a stopped arm."""
MAX_VELOCITY_SHARE = 0.9
"""A quick motion keeps every joint under this share of its velocity limit."""


def peak_velocity_share(q: np.ndarray, velocity_limit: np.ndarray, hz: int) -> float:
    """The largest joint speed of a trajectory as a share of that joint's velocity limit."""
    if len(q) < 2:
        return 0.0
    return float(np.max(np.abs(np.diff(q, axis=0)) * hz / velocity_limit))


def retimed(q: np.ndarray, speed: float) -> np.ndarray:
    """The same trajectory at `speed` times the pace: resampled by linear interpolation between ticks."""
    n = len(q)
    if n < 2 or speed == 1.0:
        return q
    m = max(2, round((n - 1) / speed) + 1)
    t = np.linspace(0.0, n - 1, m)
    ticks = np.arange(n)
    return np.stack([np.interp(t, ticks, q[:, j]) for j in range(q.shape[1])], axis=1)


def paced(plan: Plan, speed: float | None, velocity_limit: np.ndarray, hz: int) -> Plan:
    """The plan with each motion segment retimed to `speed` (None or 1: as planned).

    A speed above 1 is lowered, segment by segment, to what keeps the joints under their limits.
    """
    if speed is None or speed == 1.0:
        return plan
    speed = max(MIN_SPEED, float(speed))
    segments: list[Segment] = []
    capped = False
    for seg in plan.segments:
        if seg.q is None or len(seg.q) < 2:
            segments.append(seg)
            continue
        pace, share = speed, peak_velocity_share(seg.q, velocity_limit, hz)
        if pace > 1.0 and share > 0:
            pace = min(pace, max(1.0, MAX_VELOCITY_SHARE / share))
        q = retimed(seg.q, pace)
        while pace > 1.0 and peak_velocity_share(q, velocity_limit, hz) > MAX_VELOCITY_SHARE:
            pace = max(1.0, pace * 0.98)  # a whole number of ticks: a little slower than the ratio says
            q = retimed(seg.q, pace)
        capped = capped or pace < speed
        segments.append(replace(seg, q=q))
    if speed < 1.0:
        how = f"slowly, at {speed:g}× speed"
    else:
        how = "quickly, as fast as the joints allow" if capped else f"quickly, at {speed:g}× speed"
    return replace(plan, segments=segments, summary=f"{plan.summary} ({how})")
