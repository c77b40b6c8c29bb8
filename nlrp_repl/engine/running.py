"""Carrying out an understood command: each clause grounded, planned and executed in turn.

A refused later clause undoes the whole command; a stopped procedure keeps its remaining steps for
"resume"; a command that moved something leaves its checkpoint on the undo stack.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC, Reply, Status
from nlrp_repl.engine.clarify import Clarifier, Pending
from nlrp_repl.engine.undo import UndoStack
from nlrp_repl.errors import Unreachable

STATUS_RANK: dict[Status, int] = {
    "done": 0, "taught": 0, "forgotten": 0, "answered": 0,
    "asked": 1, "stopped": 1, "refused": 2, "failed": 3, "not_understood": 4,
}  # fmt: skip
"""Which clause's outcome a whole command reports: the worst."""
ALWAYS_ALLOWED = ("Recover", "Home", "Open", "Stop", "Start")
"""Events the arm still takes in an error state."""


def forget_earlier_stops(robot: Any, reply: Reply) -> None:
    """A command accepted: a stop from now on halts it, not one typed before (a stop command itself keeps them)."""
    if not any(c.event == "Stop" for c in reply.parse.clauses):
        robot.executor.clear_stop()


class Runner:
    """Runs a command's clauses on the robot, one at a time; owns the steps a stopped procedure has left."""

    def __init__(self, clarifier: Clarifier, undo: UndoStack) -> None:
        self.clarifier = clarifier
        self.undo = undo
        self.procedure_rest: list[SDC] = []
        """The steps of a taught procedure after the one that was stopped: "resume" carries them out."""

    def drop_rest(self) -> None:
        """Forget the steps a stopped procedure has left (the world was reset or undone: nothing to resume)."""
        self.procedure_rest = []

    def run(self, robot: Any, reply: Reply, start: int = 0, stop_cleared: bool = False) -> Reply:
        """The command carried out from clause `start`: its grounded clauses, status, reason, changes, motion time.

        `stop_cleared`: the caller already forgot earlier stops (see `Session.carry_out`).
        """
        if not stop_cleared:
            forget_earlier_stops(robot, reply)  # a stop typed from now on, even while planning, halts this command
        checkpoint = robot.checkpoint()
        started = robot.sim.ticks  # motions to look (eyes) count too, not only the clauses' own
        clauses = self.clarifier.every_one(list(reply.parse.clauses), start)
        if start == 0:
            clauses = self._with_rest_of_procedure(clauses)
        statuses, changes, reason, restored = self._clauses(robot, reply, clauses, start, checkpoint, started)
        ticks = 0 if restored else robot.sim.ticks - started
        if ticks > 0:
            self.undo.push(checkpoint, robot.sim)
        else:
            robot.sim.forget(checkpoint.state_id)
        return replace(
            reply,
            parse=replace(reply.parse, clauses=tuple(clauses)),
            status=max(statuses, key=lambda st: STATUS_RANK[st]) if statuses else "done",
            reason=reason,
            changes=tuple(changes),
            sim_time_s=round(ticks / robot.sim.hz, 3),
        )

    def _clauses(
        self, robot: Any, reply: Reply, clauses: list[SDC], start: int, checkpoint: Any, started: int
    ) -> tuple[list[Status], list[str], str | None, bool]:
        """Each clause from `start` grounded (in place) and carried out until one is not done.

        What each did, why the last did not (or the "which one?" question), and whether the world
        was put back as it was (a later clause refused).
        """
        statuses: list[Status] = []
        changes: list[str] = []
        reason: str | None = None
        for n_clause, sdc in enumerate(clauses):
            if n_clause < start:
                continue
            grounded = self.clarifier.ground(sdc)
            if isinstance(grounded, Pending):
                self.clarifier.pending = replace(
                    grounded, reply=replace(reply, parse=replace(reply.parse, clauses=tuple(clauses))), clause=n_clause
                )
                statuses.append("asked")
                return statuses, changes, grounded.question, False
            status: Status
            if isinstance(grounded, str):
                status, detail = "refused", grounded
            else:
                clauses[n_clause] = sdc = grounded
                status, detail = self.carry_out_clause(robot, sdc)
            statuses.append(status)
            if status == "done":
                changes.append(detail)
                continue
            reason = detail
            if status == "stopped" and sdc.origin is not None:  # "resume" goes on with the rest of the procedure
                ahead = clauses[n_clause + 1 :]
                same = next((k for k, c in enumerate(ahead) if c.origin != sdc.origin), len(ahead))
                self.procedure_rest = ahead[:same]
            if status == "refused" and (n_clause > 0 or robot.sim.ticks > started):
                # a later clause is refused (or the arm moved to look first): the whole command is, and
                # the world goes back as it was
                robot.restore(checkpoint)
                where = f"clause {n_clause + 1} of {len(clauses)} ({sdc.event}): " if len(clauses) > 1 else ""
                return statuses, [], f"{where}{detail}; nothing was done", True
            break
        return statuses, changes, reason, False

    def _with_rest_of_procedure(self, clauses: list[SDC]) -> list[SDC]:
        """A "resume" after a procedure was stopped goes on with its remaining steps; any other command drops them."""
        events = [c.event for c in clauses]
        if events == ["Stop"]:
            return clauses  # the arm is already still: the steps still wait for "resume"
        rest, self.procedure_rest = self.procedure_rest, []
        return [*clauses, *rest] if events == ["Start"] else clauses

    @staticmethod
    def carry_out_clause(robot: Any, sdc: SDC) -> tuple[Status, str]:
        """One grounded clause: (status, what changed or why not); the caller reads the motion time off the sim."""
        if sdc.event == "Stop":
            return "done", "the arm holds its position"
        if sdc.event == "Start":
            if not robot.remaining:
                return "done", "nothing to resume"
            outcome = robot.resume()
            return outcome.status, outcome.reason or "resumed and finished"
        if robot.error and sdc.event not in ALWAYS_ALLOWED:
            return "refused", f"the arm is in an error state ({robot.error}); say 'recover' first"
        try:
            plan = robot.plan(sdc)
        except Unreachable as exc:
            return "refused", str(exc)
        outcome = robot.run_command(plan, recovering=sdc.event == "Recover")
        return outcome.status, outcome.reason or "; ".join(outcome.done) or plan.summary
