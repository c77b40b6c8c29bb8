"""The paper's B(S, C): from the robot's state S and one SDC C to a checked plan, at one of four levels.

task (grab / place an object), operational space (straight TCP lines and rotations), joint
space (one joint by an angle), action (open, close, home, recover).  The controller only dispatches
an SDC to its level's planner and holds what the planners share — the lexicon's directions and kinds,
the hand (read, never changed here), what was seen this command.  The planners are rooms of their own:
`motion` (the checked lines, joint moves and IK every plan is built of), `grasping`, `placing`,
`spaces` (operational and joint space), `actions`, and the task planners (`carrying`, `pushing`,
`reaching`, `regions`, `handover`, `targets`, `articulated`, `stacking`, `containers`).  Every plan is
checked before anything moves and refused with a reason in the user's terms otherwise; the world is
left exactly as it was by planning.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.robot import (
    actions,
    articulated,
    carrying,
    grasping,
    handover,
    pacing,
    placing,
    pushing,
    reaching,
    regions,
    spaces,
    targets,
)
from nlrp_repl.robot.hand import Hand
from nlrp_repl.robot.kinematics import PandaKinematics
from nlrp_repl.robot.plan import Plan
from nlrp_repl.robot.safety import check_clause, check_tcp_heights, check_trajectory
from nlrp_repl.robot.sight import Sight, SimulatorSight
from nlrp_repl.robot.sim import Sim

Planner = Callable[["Controller", SDC], Plan]


def _articulated_or(key: Callable[[SDC], str | None], thing: Planner, other: Planner) -> Planner:
    """`thing` when the SDC's object (or place) `key` is an articulated one (a drawer), else `other`."""
    return lambda ctrl, sdc: (thing if articulated.is_articulated(ctrl, key(sdc)) else other)(ctrl, sdc)


def _task_move(ctrl: Controller, sdc: SDC) -> Plan:
    """Move an object: by a length that way, to a region of the table, or to a place."""
    if sdc.place in ctrl.directions:
        return carrying.move_by(ctrl, sdc)
    return regions.place(ctrl, sdc) if sdc.place in ctrl.regions else placing.place(ctrl, sdc)


PLANNERS: Mapping[tuple[str, str], Planner] = {
    ("joint", "Move"): lambda c, s: targets.joint_to(c, s) if s.absolute else spaces.joint(c, s),
    ("joint", "Rotate"): lambda c, s: targets.joint_to(c, s) if s.absolute else spaces.joint(c, s),
    ("operational", "Move"): lambda c, s: reaching.reach(c, s) if s.place in c.regions else spaces.translate(c, s),
    ("operational", "Rotate"): lambda c, s: targets.yaw_to(c, s) if s.absolute else spaces.rotate(c, s),
    ("task", "Grab"): _articulated_or(lambda s: s.place, articulated.grab_from, grasping.grab),
    ("task", "Place"): lambda c, s: regions.place(c, s) if s.place in c.regions else placing.place(c, s),
    ("task", "Move"): _task_move,
    ("task", "Give"): handover.give,
    ("task", "Reach"): reaching.reach,
    ("task", "Push"): _articulated_or(lambda s: s.object, lambda c, s: articulated.refuse_push(s), pushing.push),
    ("action", "Open"): _articulated_or(
        lambda s: s.object, lambda c, s: articulated.open_close(c, s, True), actions.open_hand
    ),
    ("action", "Close"): _articulated_or(
        lambda s: s.object, lambda c, s: articulated.open_close(c, s, False), actions.close_hand
    ),
    ("action", "Home"): actions.home,
    ("action", "Recover"): actions.recover,
}
"""The planner of each (level, event)."""


class Controller:
    """Plans and checks motions for one simulated Panda: dispatches each SDC to its level's planner."""

    def __init__(self, sim: Sim, kin: PandaKinematics, lexicon: Lexicon, hand: Hand) -> None:
        self.sim, self.kin = sim, kin
        self.hand = hand
        """What the hand holds: the Robot's, changed by the executor; planners read it (or suppose a load)."""
        self.directions = {k: np.array(e.get("axis"), dtype=float) for k, e in lexicon.category("directions").items()}
        self.senses = {k: float(e.get("sense", 0.0)) for k, e in lexicon.category("directions").items()}
        self.kinds = {k: str(e.get("kind")) for k, e in lexicon.category("objects").items()}
        self.kinds.update({o.key: self.kinds[o.of] for o in sim.scene.objects})  # "RedCup" is a Cup
        self.lexicon = lexicon
        self.regions: dict[str, tuple[float, float]] = regions.from_lexicon(lexicon)
        """Parts of the table as places (TableCentre, TableFrontLeft ...): their `at` fractions."""
        self.sight: Sight = SimulatorSight(sim)
        """Where objects are (to grasp; all of them, to plan places): the simulator's own poses, unless the engine
        gives perception on the cameras."""
        self.located: dict[str, Footprint] = {}
        """Each object as it was last located for a grasp (the held one's size comes from here)."""
        self._surveyed: tuple[str | None, Mapping[str, Footprint]] | None = None
        self._located_now: dict[str, Footprint] = {}
        """What this plan has located already (looking again would see the same)."""

    @property
    def holding(self) -> str | None:
        """The lexicon key of the object in the hand, if any (the hand's, read)."""
        return self.hand.holding

    # -- entry point ------------------------------------------------------------------------

    def plan(self, sdc: SDC, followup: bool = False) -> Plan:
        """A checked plan for one SDC, or Unreachable with the reason.

        A follow-up (the place after an implied grab) keeps what the plan before it surveyed: since
        then only the object now in the hand has moved.
        """
        planner = PLANNERS.get((sdc.level, sdc.event))
        if planner is None:
            raise Unreachable(f"{sdc.event} at the {sdc.level} level is not something the arm can do")
        check_clause(sdc, self.sim.lower, self.sim.upper)  # whatever the parser gave: finite, physical numbers
        self._located_now = {}
        if not followup:
            self._surveyed = None  # each command looks afresh
        plan = pacing.paced(planner(self, sdc), sdc.speed, self.kin.velocity_limit, self.sim.hz)
        start = self.sim.arm_q()
        start_z = float(self.kin.fk(start).translation[2])
        for segment in plan.segments:
            if segment.q is not None:
                check_trajectory(segment.q, start, self.sim.lower, self.sim.upper, segment.label)
                rows = [*segment.q[:: max(1, len(segment.q) // 16)], segment.q[-1]]
                check_tcp_heights([float(self.kin.fk(r).translation[2]) for r in rows], start_z, segment.label)
        return plan

    def view_plan(self) -> Plan:
        """To the scene's viewing pose, high over the table with the hand camera looking down (to look first)."""
        return actions.view(self)

    # -- what the planners share ------------------------------------------------------------

    def surveyed(self, place: str | None = None) -> dict[str, Footprint]:
        """The objects on the table but the held one, surveyed once per command (making sure of the place)."""
        if self._surveyed is None or (place is not None and self._surveyed[0] != place):
            self._surveyed = (place, self.sight.survey(place))
        return {k: f for k, f in self._surveyed[1].items() if k != self.hand.holding}

    def surveyed_place(self, place: str) -> tuple[Footprint, dict[str, Footprint]]:
        """The place's footprint and everything seen beside it; Unreachable when the place is not seen."""
        seen = self.surveyed(place)
        if place not in seen:
            what = listing(sorted(seen)) or "nothing I know"
            raise Unreachable(f"I cannot see the {place} to put anything there; I see: {what}")
        return seen[place], seen

    def locate(self, key: str, refine: Callable[[Footprint], Footprint] | None = None) -> Footprint:
        """Where an object is, to take or push it: located once per plan, `refine`d, kept in `located`."""
        f = self._located_now.get(key) or self.sight.locate(key)
        if refine is not None:
            f = refine(f)
        self.located[key] = self._located_now[key] = f
        return f

    def size_of(self, key: str) -> Footprint:
        """An object as last located for a grasp; one the hand took without looking: its shape in the simulator."""
        return self.located.get(key) or self.sim.footprint(key)

    def scene_object(self, key: str | None, verb: str) -> str:
        """The object `key` if it is on the table; Unreachable naming what is there otherwise.

        The table itself is refused: everything stands on it.
        """
        present = self.sim.object_keys()
        if key is None:
            raise Unreachable(f"{verb} what? On the table: {listing(present)}")
        if key == "Table":
            raise Unreachable(f"I cannot {verb.lower()} the table: everything stands on it, the robot too")
        if key not in present:
            raise Unreachable(f"there is no {key} here; on the table: {listing(present)}")
        return key
