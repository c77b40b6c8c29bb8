"""Runs plans in simulation time, one control tick per physics step, stoppable from another thread.

`Executor.run` is synchronous (tests and scripts call it directly; the console calls it on a
worker thread).  `stop()` may be called from any thread: the arm holds its position at the
next tick and the rest of the plan is kept, so `resume()` reaches the same end point.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from nlrp_repl.robot import trajectory as traj
from nlrp_repl.robot.controller import Controller
from nlrp_repl.robot.hand import Hand
from nlrp_repl.robot.plan import Segment
from nlrp_repl.robot.sim import Sim
from nlrp_repl.robot.world import relations

SETTLE_S = 0.25
GRIPPER_MAX_S = 1.2
CARRIED_OFF_M = 0.02
"""A let-go object that has risen this much since, touching the fingers, came away with them [m]."""


@dataclass
class Outcome:
    """How a run ended: "done", "stopped" (with the rest of the plan kept) or "failed" (with why)."""

    status: str
    reason: str | None = None
    ticks: int = 0
    remaining: list[Segment] = field(default_factory=list)
    done: list[str] = field(default_factory=list)
    """What each finished plan changed ("holding Cup", "Cup put into the Box")."""


class Executor:
    """Drives the simulated arm along planned segments; tells the hand what the fingers take and lose."""

    def __init__(self, sim: Sim, controller: Controller, hand: Hand) -> None:
        self.sim, self.controller, self.hand = sim, controller, hand
        self._stop = threading.Event()
        self.target_q = sim.arm_q()
        self.running = threading.Event()
        self.observers: list[Callable[[Sim], None]] = []
        """Called after every control tick (recording a path, progress in the console)."""
        self._let_go: tuple[str, float] | None = None
        """The object let go of in this run and its bottom's height then [m] (until the hand takes another)."""

    def stop(self) -> None:
        """Ask the arm to stop at the next control tick (thread-safe)."""
        self._stop.set()

    def clear_stop(self) -> None:
        """Forget an earlier stop: called when a new command begins (before it is planned)."""
        self._stop.clear()

    def run(self, segments: list[Segment]) -> Outcome:
        """Execute the segments in order; returns at the end, on stop, or on a failed grasp."""
        self.running.set()
        start = self.sim.ticks
        self._let_go = None
        try:
            for index, seg in enumerate(segments):
                if seg.kind == "gripper":
                    stopped = self._gripper(seg)
                else:
                    assert seg.q is not None
                    stopped = self._follow(seg.q)
                if stopped:
                    self._hold_here()
                    return Outcome(
                        "stopped", "stopped by the user", self.sim.ticks - start, [seg, *segments[index + 1 :]]
                    )
                failure = self._effect(seg) or self._still_held(seg) or self._left_where_put(seg)
                if failure:
                    return Outcome("failed", failure, self.sim.ticks - start)
            return Outcome("done", None, self.sim.ticks - start)
        finally:
            self.running.clear()

    def resume(self, remaining: list[Segment]) -> Outcome:
        """Continue a stopped plan: the interrupted segment is replanned from where the arm is now."""
        if not remaining:
            return Outcome("done")
        first, rest = remaining[0], remaining[1:]
        q = self.sim.arm_q()
        if first.kind == "line":
            assert first.goal_position is not None and first.goal_rotation is not None
            line = traj.cartesian_line(self.controller.kin, q, first.goal_position, first.goal_rotation, self.sim.hz)
            first = replace(first, q=line.q)  # all else kept: what it lands, its effect
        elif first.kind == "joints":
            assert first.goal_q is not None
            joints = traj.joint_move(q, first.goal_q, self.controller.kin.velocity_limit, self.sim.hz)
            first = replace(first, q=joints)
        return self.run([first, *rest])

    def _tick(self) -> bool:
        if self._stop.is_set():
            return True
        self.sim.command_arm(self.target_q)
        self.sim.step()
        for observe in self.observers:
            observe(self.sim)
        return False

    def _follow(self, q: np.ndarray) -> bool:
        for row in q:
            self.target_q = row
            if self._tick():
                return True
        return any(self._tick() for _ in range(int(SETTLE_S * self.sim.hz)))

    def _gripper(self, seg: Segment) -> bool:
        self.sim.set_gripper(seg.opening_m, seg.force_n)
        previous = self.sim.gripper_opening_m()
        still = 0
        for i in range(int(GRIPPER_MAX_S * self.sim.hz)):
            if self._tick():
                return True
            opening = self.sim.gripper_opening_m()
            still = still + 1 if abs(opening - previous) < 1e-5 else 0
            previous = opening
            if i > 0.2 * self.sim.hz and still > 20:
                break
        return False

    def _hold_here(self) -> None:
        self.target_q = self.sim.arm_q()
        self.sim.command_arm(self.target_q)

    def _still_held(self, seg: Segment) -> str | None:
        """After a motion while holding: the object must still be between the fingers.

        One that left them while being lowered to where it goes, and rests there, was put there a little
        early (a finger opens on it, or it met what is already in the box): that is no slip.  A real slip
        says where the object ended.
        """
        key = self.hand.holding
        if key is None or seg.kind == "gripper":
            return None
        if any(self.sim.fingers_touching(key)):
            return None
        self.hand.released()
        rests = self._resting_place(key)
        if seg.lands is not None and rests == seg.lands:
            return None
        return f"the {key} slipped out of the hand while {seg.label}; it is now {self._where(key, rests)}"

    def _left_where_put(self, seg: Segment) -> str | None:
        """After a motion: what the fingers let go of must not have come away with them (pinned against a wall)."""
        if self._let_go is None or seg.kind == "gripper" or self.hand.holding is not None:
            return None
        key, bottom_m = self._let_go
        if self.sim.object_state(key).aabb_min[2] < bottom_m + CARRIED_OFF_M or not any(self.sim.fingers_touching(key)):
            return None
        self._let_go = None
        where = self._where(key, self._resting_place(key))
        return f"the {key}, let go of, came away with the fingers while {seg.label}; it is now {where}"

    def _resting_place(self, key: str) -> str | None:
        """What a let-go object is in or on now (its container first), None if neither."""
        containers = {k for k in self.sim.object_keys() if self.controller.kinds.get(k) == "container"}
        rel = relations(self.sim, containers, None)[key]
        return rel["in"] or rel["on"]

    def _where(self, key: str, rests: str | None) -> str:
        """Where a let-go object is, in words: "in the Box", "on the Table", "against the Bottle"."""
        if rests is not None:
            return f"{'in' if self.controller.kinds.get(rests) == 'container' else 'on'} the {rests}"
        names = {body: name for name, body in self.sim.bodies.items()}
        against = sorted(names[b] for b in self.sim.touching(key) if b in names)
        return f"against the {' and the '.join(against)}" if against else "off the table"

    def _effect(self, seg: Segment) -> str | None:
        """Apply a segment's effect on what the hand holds; a reason if the grasp failed."""
        if seg.effect is None:
            return None
        hand, kinds, sim = self.hand, self.controller.kinds, self.sim
        kind, _, key = seg.effect.partition(":")
        if kind == "grasp":
            touching = sim.fingers_touching(key)
            if not all(touching):
                return f"the grasp missed the {key}: {'one finger' if any(touching) else 'no finger'} touches it"
            assert seg.grasp_offset_m is not None, "a grasp's closing says how it holds the object"
            hand.grasped(key, seg.grasp_offset_m)
        elif kind == "lift":
            state = sim.object_state(key)
            if state.aabb_min[2] < 0.03 or not any(sim.fingers_touching(key)):
                hand.released()
                where = self._where(key, self._resting_place(key))
                return f"the {key} slipped out of the hand while lifting; it is now {where}"
        elif kind == "close" and hand.holding is None:
            for other in sim.object_keys():
                if kinds.get(other) == "scene" and all(sim.fingers_touching(other)):
                    tcp_z = sim.tcp_pose()[0][2]
                    hand.grasped(other, float(tcp_z - sim.object_state(other).aabb_min[2]))
                    break
        elif kind == "touch" and not any(sim.fingers_touching(key)):  # a handle the hand pulls: no load it holds
            return f"the hand lost the {key}'s handle while {seg.label}"
        elif kind == "release":
            released = hand.holding
            hand.released()
            for _ in range(int(0.3 * sim.hz)):
                self._tick()
            if released is not None:
                self._let_go = (released, sim.object_state(released).aabb_min[2])
        return None
