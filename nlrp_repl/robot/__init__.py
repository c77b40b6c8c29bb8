"""The robot side: a simulated Panda that carries out SDCs (sim, kinematics, controller, executor, cameras)."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nlrp_repl.domain import SDC
from nlrp_repl.errors import SceneError, Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.robot.cameras import Frame, render, write_png
from nlrp_repl.robot.controller import Controller
from nlrp_repl.robot.executor import Executor, Outcome
from nlrp_repl.robot.hand import Hand, HandState
from nlrp_repl.robot.jitter import jittered
from nlrp_repl.robot.kinematics import PandaKinematics
from nlrp_repl.robot.plan import Plan, Segment
from nlrp_repl.robot.safety import UnsafeTarget, world_problems
from nlrp_repl.robot.sim import Sim
from nlrp_repl.robot.world import world_facts
from nlrp_repl.scene import Scene, load_scene

__all__ = ["Checkpoint", "Outcome", "Plan", "Robot"]


@dataclass
class Checkpoint:
    """A saved world (physics state and what the hand holds), for undo, reset and recover."""

    state_id: int
    hand: HandState
    remaining: list[Segment] = field(default_factory=list)


class Robot:
    """One simulated Panda in one scene, with its controller and executor."""

    def __init__(self, scene: str | Scene, lexicon: Lexicon, jitter: int | None = None) -> None:
        """Build the world of `scene`, perturbed reproducibly from the seed `jitter` if one is given."""
        self.scene = load_scene(scene) if isinstance(scene, str) else scene
        if jitter is not None:
            self.scene = jittered(self.scene, jitter)
        objects = lexicon.category("objects")
        unknown = [o.of for o in self.scene.objects if o.of not in objects]
        if unknown:
            raise SceneError(
                f"scene '{self.scene.name}' has objects the lexicon does not know: {', '.join(unknown)};"
                f" known objects: {listing(objects)}"
            )
        self.sim = Sim(self.scene)
        try:
            self.kin = PandaKinematics(self.sim.urdf_path, self.scene.robot["tcp_link"], self.sim.arm_joint_names)
            self.hand = Hand()
            """What the hand holds: the executor tells it, a checkpoint restores it, everyone else reads it."""
            self.controller = Controller(self.sim, self.kin, lexicon, self.hand)
            self.executor = Executor(self.sim, self.controller, self.hand)
        except BaseException:
            self.sim.close()
            raise
        self.containers = {o.key for o in self.scene.objects if objects[o.of].get("kind") == "container"}
        self.remaining: list[Segment] = []
        """The rest of a stopped plan, for resume."""
        self.error: str | None = None
        self.initial = self.checkpoint()

    @property
    def holding(self) -> str | None:
        """The lexicon key of the object in the hand, if any."""
        return self.hand.holding

    def plan(self, sdc: SDC) -> Plan:
        """A checked plan (Unreachable if refused; nothing moves)."""
        return self.controller.plan(sdc)

    def execute(self, plan: Plan) -> Outcome:
        """Run a plan and its follow-ups (e.g. the place after an implied grab)."""
        outcome = self._run(plan.segments)
        ticks, done = outcome.ticks, [plan.summary] if outcome.status == "done" else []
        followups = list(plan.followups)
        while outcome.status == "done" and followups:
            nxt = followups.pop(0)
            assert isinstance(nxt, SDC)
            try:
                follow = self.controller.plan(nxt, followup=True)
            except Unreachable as exc:  # e.g. the place became unreachable once the object was in hand
                outcome = Outcome("refused", str(exc))
                break
            outcome = self._run(follow.segments)
            ticks += outcome.ticks
            done += [follow.summary] if outcome.status == "done" else []
        outcome.ticks, outcome.done = ticks, done
        self._after(outcome)
        return outcome

    def run_command(self, plan: Plan, recovering: bool = False) -> Outcome:
        """Run a new command's plan: the rest of a stopped one is dropped; a recovery that is done clears the error."""
        self.remaining = []
        outcome = self.execute(plan)
        if recovering and outcome.status == "done":
            self.error = None
        return outcome

    def resume(self) -> Outcome:
        """Continue what was stopped (a done outcome with no ticks if nothing was)."""
        remaining, self.remaining = self.remaining, []
        outcome = self._run(remaining, resume=True)
        self._after(outcome)
        return outcome

    def _run(self, segments: list[Segment], resume: bool = False) -> Outcome:
        """Run (or resume) segments; a target the simulator refuses stops the arm and fails the command."""
        start = self.sim.ticks
        try:
            return self.executor.resume(segments) if resume else self.executor.run(segments)
        except UnsafeTarget as exc:
            self._hold()
            return Outcome("failed", str(exc), self.sim.ticks - start)

    def _hold(self) -> None:
        """Hold the arm where it is (a target the simulator accepts even past a limit: no farther out)."""
        q = self.sim.arm_q()
        self.executor.target_q = q
        with contextlib.suppress(UnsafeTarget):  # not even where it is is a number: the last safe target stands
            self.sim.command_arm(q)

    def check_world(self) -> list[str]:
        """What is unsafe in the world now: joints past limits, the TCP under the table, NaN anywhere."""
        objects = {k: self.sim.object_state(k).position for k in self.sim.object_keys()}
        return world_problems(self.sim.arm_q(), self.sim.lower, self.sim.upper, self.sim.tcp_pose()[0], objects)

    def _after(self, outcome: Outcome) -> None:
        problems = self.check_world()
        if problems:  # after every command: a violation stops the arm and is reported
            self._hold()
            outcome.status, outcome.remaining, outcome.done = "failed", [], []
            outcome.reason = (
                f"the safety check after the command found {'; '.join(problems)}: the arm is stopped (say 'recover')"
            )
        if outcome.status == "stopped":
            self.remaining = outcome.remaining
        elif outcome.status == "failed":
            self.error = outcome.reason

    def stop(self) -> None:
        """Halt within one control tick (thread-safe)."""
        self.executor.stop()

    @property
    def moving(self) -> bool:
        """Whether a plan is being executed now."""
        return self.executor.running.is_set()

    def world(self) -> dict[str, Any]:
        """The world facts (see `nlrp run --json`)."""
        return world_facts(self.sim, self.containers, self.holding)

    def frames(self, names: list[str] | None = None) -> dict[str, Frame]:
        """Render the named cameras (default: every camera of the scene)."""
        cams = self.scene.cameras
        return {name: render(self.sim, cams[name]) for name in (names or list(cams))}

    def snapshot(self, directory: Path, index: int) -> list[Path]:
        """Write one PNG per camera, named so that they sort in command order (0001-hand.png ...)."""
        paths = []
        for name, frame in self.frames().items():
            path = Path(directory) / f"{index:04d}-{name}.png"
            write_png(path, frame.rgb)
            paths.append(path)
        return paths

    def checkpoint(self) -> Checkpoint:
        """Save the world now."""
        return Checkpoint(self.sim.save(), self.hand.state, list(self.remaining))

    def restore(self, cp: Checkpoint) -> None:
        """Put the world back as it was at a checkpoint (the arm held where it is restored)."""
        self.sim.restore(cp.state_id)
        self.hand.restored(cp.hand)
        self.remaining = list(cp.remaining)
        self.error = None
        self.executor.target_q = self.sim.arm_q()
        self.sim.command_arm(self.executor.target_q)
        self.sim.set_gripper(0.0 if cp.hand.holding else self.sim.gripper_opening_m())

    def close(self) -> None:
        """Free the simulator."""
        self.sim.close()
