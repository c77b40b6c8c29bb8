"""The paper's B(S, C): from the robot's state S and one SDC C to a checked plan, at one of four levels.

task (grab / place an object), operational space (straight TCP lines and rotations), joint
space (one joint by an angle), action (open, close, home, recover).  Every plan is checked
before anything moves — joint limits, reachability (IK within 1 mm), the table, collisions
with the objects on the way, what the hand holds — and refused with a reason in the user's
terms otherwise.  The world is left exactly as it was by planning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.robot import (
    articulated,
    carrying,
    containers,
    handover,
    pacing,
    pushing,
    reaching,
    regions,
    stacking,
    targets,
)
from nlrp_repl.robot import trajectory as traj
from nlrp_repl.robot.carrying import fmt_m
from nlrp_repl.robot.kinematics import PandaKinematics, rotation_top_down
from nlrp_repl.robot.plan import Plan, Segment
from nlrp_repl.robot.safety import check_clause, check_tcp_heights, check_trajectory
from nlrp_repl.robot.sight import Sight, SimulatorSight
from nlrp_repl.robot.sim import Sim

REACH_M = 0.855
SHOULDER = np.array([0.0, 0.0, 0.333])
MIN_TCP_Z_M = 0.008
APPROACH_M = 0.12
LIFT_M = 0.15
OPENING_M = 0.08
IK_TOLERANCE_M = 1e-3
SIDE_SHIFT_M = 0.01
"""A round(-ish) object may be taken this far off its middle, beside the fingers, when a neighbour is in the way [m]."""
CHECK_EVERY = 6
RELEASE_GAP_M = 0.012
"""The held object's bottom is this far above where it goes when the fingers open [m]."""
CONTAINER_FLOOR_M = 0.012
"""A container's floor above its bottom [m]."""
PLACE_TURNS_RAD = (0.0, math.pi / 2, -math.pi / 2)
"""Turns of the held object about the vertical tried, in order, when it would not fit where it goes as held."""
HOLDING_SPEED = 0.3
"""The share of the joints' top speeds used to move to look while holding something."""


@dataclass(frozen=True)
class GraspPose:
    """Where and how to grasp: TCP position [m], yaw [rad], the object's width across the fingers [m]."""

    position: np.ndarray
    yaw_rad: float
    width_m: float
    height_above_bottom_m: float


@dataclass(frozen=True)
class Release:
    """Where to let go of the held object: the TCP there [m], how to say it, what the object then rests on."""

    tcp_m: np.ndarray
    words: str
    support: str
    yaw_rad: float | None = None
    """The hand's heading there, if the place needs one (a drawer: across its slide); else turns are tried."""


def _fmt_amount_m(value: float) -> str:
    """An amount as the user gave it: 37.5 cm, not 38 cm."""
    return f"{round(value * 100, 1):g} cm" if abs(value) < 1 else f"{value:.2f} m"


class Controller:
    """Plans and checks motions for one simulated Panda; tracks what the hand holds."""

    def __init__(self, sim: Sim, kin: PandaKinematics, lexicon: Lexicon) -> None:
        self.sim, self.kin = sim, kin
        self.directions = {k: np.array(e.get("axis"), dtype=float) for k, e in lexicon.category("directions").items()}
        self.senses = {k: float(e.get("sense", 0.0)) for k, e in lexicon.category("directions").items()}
        self.kinds = {k: str(e.get("kind")) for k, e in lexicon.category("objects").items()}
        self.kinds.update({o.key: self.kinds[o.of] for o in sim.scene.objects})  # "RedCup" is a Cup
        self.lexicon = lexicon
        self.regions = regions.from_lexicon(lexicon)
        """Parts of the table as places (TableCentre, TableFrontLeft ...): their `at` fractions."""
        self.holding: str | None = None
        self.grasp_offset_m = 0.0
        """For the held object: the TCP's height above the object's bottom [m]."""
        self.pending_grasp_offset = 0.0
        """The grasp offset of the grab being executed (becomes grasp_offset_m when it closes)."""
        self.sight: Sight = SimulatorSight(sim)
        """Where objects are (to grasp; all of them, to plan places): the simulator's own poses, unless the engine
        gives perception on the cameras."""
        self.located: dict[str, Footprint] = {}
        """Each object as it was last located for a grasp (the held one's size comes from here)."""
        self._surveyed: tuple[str | None, Mapping[str, Footprint]] | None = None
        self._located_now: dict[str, Footprint] = {}
        """What this plan has located already (looking again would see the same)."""

    # -- entry point ------------------------------------------------------------------------

    def plan(self, sdc: SDC, followup: bool = False) -> Plan:
        """A checked plan for one SDC, or Unreachable with the reason.

        A follow-up (the place after an implied grab) keeps what the plan before it surveyed: since
        then only the object now in the hand has moved.
        """
        handlers: dict[tuple[str, str], Callable[[SDC], Plan]] = {
            ("joint", "Move"): lambda s: targets.joint_to(self, s) if s.absolute else self._joint(s),
            ("joint", "Rotate"): lambda s: targets.joint_to(self, s) if s.absolute else self._joint(s),
            ("operational", "Move"): lambda s: (
                reaching.reach(self, s) if s.place in self.regions else self._translate(s)
            ),
            ("operational", "Rotate"): lambda s: targets.yaw_to(self, s) if s.absolute else self._rotate(s),
            ("task", "Grab"): lambda s: (
                articulated.grab_from(self, s) if articulated.is_articulated(self, s.place) else self._grab(s)
            ),
            ("task", "Place"): lambda s: regions.place(self, s) if s.place in self.regions else self._place(s),
            ("task", "Move"): lambda s: (
                carrying.move_by(self, s)
                if s.place in self.directions
                else regions.place(self, s)
                if s.place in self.regions
                else self._place(s)
            ),
            ("task", "Give"): lambda s: handover.give(self, s),
            ("task", "Reach"): lambda s: reaching.reach(self, s),
            ("task", "Push"): lambda s: (
                articulated.refuse_push(s) if articulated.is_articulated(self, s.object) else pushing.push(self, s)
            ),
            ("action", "Open"): lambda s: (
                articulated.open_close(self, s, True) if articulated.is_articulated(self, s.object) else self._open(s)
            ),
            ("action", "Close"): lambda s: (
                articulated.open_close(self, s, False) if articulated.is_articulated(self, s.object) else self._close(s)
            ),
            ("action", "Home"): self._home,
            ("action", "Recover"): self._recover,
        }
        handler = handlers.get((sdc.level, sdc.event))
        if handler is None:
            raise Unreachable(f"{sdc.event} at the {sdc.level} level is not something the arm can do")
        check_clause(sdc, self.sim.lower, self.sim.upper)  # whatever the parser gave: finite, physical numbers
        self._located_now = {}
        if not followup:
            self._surveyed = None  # each command looks afresh
        plan = pacing.paced(handler(sdc), sdc.speed, self.kin.velocity_limit, self.sim.hz)
        start = self.sim.arm_q()
        start_z = float(self.kin.fk(start).translation[2])
        for segment in plan.segments:
            if segment.q is not None:
                check_trajectory(segment.q, start, self.sim.lower, self.sim.upper, segment.label)
                rows = [*segment.q[:: max(1, len(segment.q) // 16)], segment.q[-1]]
                check_tcp_heights([float(self.kin.fk(r).translation[2]) for r in rows], start_z, segment.label)
        return plan

    def _seen(self, place: str | None = None) -> dict[str, Footprint]:
        """The objects on the table but the held one, surveyed once per command (making sure of the place)."""
        if self._surveyed is None or (place is not None and self._surveyed[0] != place):
            self._surveyed = (place, self.sight.survey(place))
        return {k: f for k, f in self._surveyed[1].items() if k != self.holding}

    def _seen_place(self, place: str) -> tuple[Footprint, dict[str, Footprint]]:
        """The place's footprint and everything seen beside it; Unreachable when the place is not seen."""
        seen = self._seen(place)
        if place not in seen:
            what = listing(sorted(seen)) or "nothing I know"
            raise Unreachable(f"I cannot see the {place} to put anything there; I see: {what}")
        return seen[place], seen

    # -- checks -----------------------------------------------------------------------------

    def _check(
        self, q: np.ndarray, what: str, ignore: tuple[str, ...] = (), load_ignore: tuple[str, ...] | None = None
    ) -> None:
        """Joint limits and collisions along a sampled trajectory; Unreachable names the first problem.

        What the hand holds is carried along and checked too (unless `ignore` names it: it is let go of
        first), against everything but `load_ignore` (default: `ignore`) and what it touches already.
        """
        lower, upper = self.sim.lower, self.sim.upper
        bad = np.where((q < lower - 1e-6) | (q > upper + 1e-6))
        if bad[0].size:
            j = int(bad[1][0])
            raise Unreachable(
                f"{what} would take joint {j + 1} to {math.degrees(q[bad[0][0], j]):.0f}°, past its limits"
                f" ({math.degrees(lower[j]):.0f}° to {math.degrees(upper[j]):.0f}°)"
            )
        ignore_ids = {self.sim.bodies[k] for k in ignore if k in self.sim.bodies}
        if self.holding:
            ignore_ids.add(self.sim.bodies[self.holding])
        # what already touches the hand (just let go of, or leaning on it) is where the motion starts, not a collision
        ignore_ids |= {
            self.sim.bodies[k]
            for k in self.sim.object_keys()
            if any(
                self.sim.in_contact(self.sim.robot, self.sim.bodies[k], link)
                for link in (*self.sim.finger_links, self.sim.hand_link)
            )
        }
        load = self.holding if self.holding in self.sim.bodies and self.holding not in ignore else None
        load_ignore_ids: set[int] = set()
        if load is not None:
            names = ignore if load_ignore is None else load_ignore
            load_ignore_ids = {self.sim.bodies[k] for k in names if k in self.sim.bodies} | self.sim.touching(load)
            grip = self.sim.grip_of(load)
        state = self.sim.save()
        try:
            samples = [*range(0, len(q), CHECK_EVERY), len(q) - 1]
            for i in samples:
                self.sim.pose_arm(q[i])
                hits = self.sim.robot_hits(ignore_ids)
                if hits:
                    link, body = hits[0]
                    where = "the table" if body == "Table" else f"the {body}"
                    raise Unreachable(f"{what} would hit {where} (with {link}); nothing moved")
                if load is not None:
                    self.sim.carry(load, grip)
                    knocked = self.sim.body_hits(load, load_ignore_ids)
                    if knocked:
                        where = "the table" if knocked[0] == "Table" else f"the {knocked[0]}"
                        raise Unreachable(f"{what} would knock the {load} in the hand against {where}; nothing moved")
        finally:
            self.sim.restore(state)
            self.sim.forget(state)

    def _reachable(self, position: np.ndarray, what: str) -> None:
        distance = float(np.linalg.norm(position - SHOULDER))
        if distance > REACH_M:
            raise Unreachable(
                f"{what} is out of reach: that point is {distance:.2f} m from the shoulder and the arm reaches about"
                f" {REACH_M:.2f} m"
            )
        if position[2] < 0:
            raise Unreachable(
                f"{what} would go through the table: the hand would end {fmt_m(-position[2])} below the table top"
            )
        if position[2] < MIN_TCP_Z_M:
            raise Unreachable(
                f"{what} would take the hand to {_fmt_amount_m(position[2])} above the table top; it keeps at least"
                f" {_fmt_amount_m(MIN_TCP_Z_M)} above it"
            )

    def _line(
        self,
        q0: np.ndarray,
        position: np.ndarray,
        rotation: np.ndarray,
        what: str,
        ignore: tuple[str, ...] = (),
        load_ignore: tuple[str, ...] | None = None,
    ) -> Segment:
        self._reachable(position, what)
        line = traj.cartesian_line(self.kin, q0, position, rotation, self.sim.hz)
        if line.worst_error_m > IK_TOLERANCE_M or line.worst_rotation_rad > 0.02:
            raise Unreachable(
                f"{what} is out of reach along a straight line: the arm's joint limits stop it"
                f" {fmt_m(line.worst_error_m)} short of the path"
            )
        self._check(line.q, what, ignore, load_ignore)
        return Segment("line", what, q=line.q, goal_position=position, goal_rotation=rotation)

    def _joints_to(
        self, q0: np.ndarray, q1: np.ndarray, what: str, ignore: tuple[str, ...] = (), speed: float = 1.0
    ) -> Segment:
        q = traj.joint_move(q0, q1, self.kin.velocity_limit * speed, self.sim.hz)
        self._check(q, what, ignore)
        return Segment("joints", what, q=q, goal_q=q1)

    def _ik(self, position: np.ndarray, rotation: np.ndarray, q0: np.ndarray, what: str) -> np.ndarray:
        self._reachable(position, what)
        for seed, restarts in ((q0, 0), (self.sim.named_pose("home"), 4)):
            result = self.kin.ik(position, rotation, seed, restarts=restarts)
            if result.converged:
                return result.q
        raise Unreachable(f"{what} is out of reach: no arm configuration puts the hand there within the joint limits")

    # -- operational space ------------------------------------------------------------------

    def _translate(self, sdc: SDC) -> Plan:
        if sdc.relation is not None and sdc.place in self.sim.bodies:
            place, _ = self._seen_place(sdc.place)  # first: looking may move the arm
            target = np.array([place.center[0], place.center[1], place.top_m + APPROACH_M])
            what = f"moving {self._rel_words(sdc.relation)} the {sdc.place}"
            if sdc.relation == "NextTo":
                target = self._beside(sdc.place, "NextTo", 0.03) + np.array([0, 0, APPROACH_M])
            q0 = self.sim.arm_q()
            segment = self._line(q0, target, self.kin.fk(q0).rotation, what)
            return Plan([segment], f"TCP moved above the {sdc.place}")
        q0 = self.sim.arm_q()
        start = self.kin.fk(q0)
        if sdc.place not in self.directions:
            raise Unreachable(f"Move needs a direction: {listing(self.directions)}")
        assert sdc.path is not None and sdc.path.unit == "m", "the language core gives every Move a length"
        axis = self.directions[sdc.place]
        goal = start.translation + axis * sdc.path.value
        what = f"{sdc.place.lower()} {_fmt_amount_m(sdc.path.value)}"
        segment = self._line(q0, goal, start.rotation, what)
        return Plan([segment], f"TCP moved {sdc.path.value:.3f} m {sdc.place.lower()}")

    def _rotate(self, sdc: SDC) -> Plan:
        """Turn the gripper about the vertical, in pieces of at most 90° so that a long turn winds the wrist.

        A turn the wrist's range cannot take from where it is is refused with that range.
        """
        assert sdc.path is not None and sdc.path.unit == "deg"
        angle = math.radians(sdc.path.value) * (self.senses.get(sdc.place or "", 0.0) or 1.0)
        q0 = self.sim.arm_q()
        start = self.kin.fk(q0)
        what = f"turning the gripper {math.degrees(angle):+.0f}°"
        if abs(angle) < 1e-9:
            raise Unreachable(f"{what} would not move anything; give a turn, e.g. 'rotate the gripper 30 degrees'")
        # the wrist turns the other way when the hand looks down (the TCP's z axis points down)
        sense = -1.0 if start.rotation[2, 2] < 0 else 1.0
        wrist, lo, hi = q0[6], self.sim.lower[6], self.sim.upper[6]
        turns = sorted(((lo - wrist) * sense, (hi - wrist) * sense))
        range_words = (
            f"the wrist (joint 7) turns from {math.degrees(lo):.0f}° to {math.degrees(hi):.0f}° and is at"
            f" {math.degrees(wrist):.0f}°, so from here the gripper turns between {math.degrees(turns[0]):+.0f}°"
            f" and {math.degrees(turns[1]):+.0f}°"
        )
        if not turns[0] - 0.02 <= angle <= turns[1] + 0.02:
            raise Unreachable(f"{what} is past the wrist's range: {range_words}; nothing moved")
        pieces = max(1, math.ceil(abs(angle) / math.radians(90)))
        segments, q, rotation = [], q0, start.rotation
        for _ in range(pieces):
            c, s = math.cos(angle / pieces), math.sin(angle / pieces)
            rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rotation
            try:
                segment = self._line(q, start.translation, rotation, what)
            except Unreachable as exc:
                raise Unreachable(f"{exc} ({range_words})") from None
            assert segment.q is not None
            segments.append(segment)
            q = segment.q[-1]
        return Plan(segments, f"gripper turned {math.degrees(angle):+.1f}°")

    # -- joint space ------------------------------------------------------------------------

    def _joint(self, sdc: SDC) -> Plan:
        assert sdc.joint is not None and sdc.path is not None
        angle = math.radians(sdc.path.value) * (self.senses.get(sdc.place or "", 0.0) or 1.0)
        q0 = self.sim.arm_q()
        q1 = q0.copy()
        j = sdc.joint - 1
        q1[j] += angle
        if not self.sim.lower[j] <= q1[j] <= self.sim.upper[j]:
            raise Unreachable(
                f"joint {sdc.joint} by {math.degrees(angle):+.0f}° would reach {math.degrees(q1[j]):.0f}°,"
                " past its limits"
                f" ({math.degrees(self.sim.lower[j]):.0f}° to {math.degrees(self.sim.upper[j]):.0f}°;"
                f" it is at {math.degrees(q0[j]):.0f}°)"
            )
        segment = self._joints_to(q0, q1, f"joint {sdc.joint} by {math.degrees(angle):+.0f}°")
        return Plan([segment], f"joint {sdc.joint} moved {math.degrees(angle):+.1f}°")

    # -- task level -------------------------------------------------------------------------

    def _scene_object(self, key: str | None, verb: str) -> str:
        present = self.sim.object_keys()
        if key is None:
            raise Unreachable(f"{verb} what? On the table: {listing(present)}")
        if key not in present:
            raise Unreachable(f"there is no {key} here; on the table: {listing(present)}")
        return key

    def grasp_poses(self, key: str) -> list[GraspPose]:
        """Ways to grasp an object, best first: its middle, across its narrow side, near its top.

        An object that fits the opening whichever way it is taken (round, or round-ish like the teddy
        bear) can be taken at any yaw: every 30° is offered, the one with most room for the fingers
        first, and then each 1 cm off its middle beside the fingers, so that a neighbour in the way of the
        hand does not rule the grasp out.  A long one is also offered a little off its middle along
        its length.
        """
        f = self._located_now.get(key) or self.sight.locate(key)
        f = stacking.own_extent(self.sim.scene, key, f)  # on a stack, its bottom is not the table
        self.located[key] = self._located_now[key] = f
        z = max(f.top_m - 0.03, (f.top_m + f.bottom_m) / 2, f.bottom_m + 0.012)
        round_ = f.wide_m - f.narrow_m < 0.01
        turns = range(6) if round_ or f.wide_m <= OPENING_M - 0.008 else range(1)
        along = np.array([-math.sin(f.narrow_yaw_rad), math.cos(f.narrow_yaw_rad), 0.0])
        reach = max(0.0, f.wide_m / 2 - 0.035)
        # off the middle: a long one along its length; one taken at any yaw beside the fingers (a chord)
        shifts = (
            [0.0, SIDE_SHIFT_M, -SIDE_SHIFT_M] if len(turns) > 1 else [0.0] if reach < 0.01 else [0.0, reach, -reach]
        )
        scored: list[tuple[bool, float, int, GraspPose]] = []
        for shift in shifts:
            for k in turns:
                turn = k * math.pi / 6  # the fingers close across the narrow side turned by this
                width = f.narrow_m if round_ else f.narrow_m * abs(math.cos(turn)) + f.wide_m * abs(math.sin(turn))
                room = (OPENING_M - width) / 2
                yaw = f.narrow_yaw_rad + math.pi / 2 + turn  # the fingers close along the TCP's y axis
                yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2  # the hand is symmetric: keep |yaw| <= 90°
                closing = f.narrow_yaw_rad + turn
                beside = np.array([-math.sin(closing), math.cos(closing), 0.0]) if len(turns) > 1 else along
                center = np.array([f.center[0], f.center[1], z]) + shift * beside
                pose = GraspPose(center, yaw, width, float(z - f.bottom_m))
                scored.append((shift != 0.0, -round(room, 4), len(scored), pose))
        return [pose for *_, pose in sorted(scored, key=lambda t: t[:3])]

    def grasp_pose(self, key: str) -> GraspPose:
        """The preferred grasp of an object."""
        return self.grasp_poses(key)[0]

    def _grab(self, sdc: SDC) -> Plan:
        key = self._scene_object(sdc.object, "Grab")
        if self.holding == key:
            raise Unreachable(f"already holding the {key}")
        if self.holding is not None:
            raise Unreachable(f"already holding the {self.holding}: put it down first (e.g. 'put it in the box')")
        kind = self.kinds.get(key)
        if kind not in ("scene",) or self.sim.scene.object(key).fixed:
            raise Unreachable(f"the {key} cannot be picked up (it is a {kind or 'fixed'} object)")
        poses = self.grasp_poses(key)
        narrowest = min(p.width_m for p in poses)
        if narrowest > OPENING_M - 0.004:
            raise Unreachable(f"the {key} is {narrowest * 100:.1f} cm wide, too wide for the 8 cm opening")
        poses = [p for p in poses if p.width_m <= OPENING_M - 0.004]
        first_problem: Unreachable | None = None
        for g in poses:
            try:
                return self._grab_with(key, g)
            except Unreachable as exc:
                first_problem = first_problem or exc
        assert first_problem is not None
        raise first_problem

    def _grab_with(self, key: str, g: GraspPose) -> Plan:
        """The grasp from an approach above it, the arm's configuration there found from where it is.

        Or else from its home pose: from a far pose, such as the viewing one, the nearest configuration
        may leave too little joint range to reach down and lift.
        """
        q0 = self.sim.arm_q()
        try:
            return self._grab_from(key, g, q0)
        except Unreachable as first:
            home = self.sim.named_pose("home")
            if np.allclose(q0, home, atol=0.05):
                raise
            try:
                return self._grab_from(key, g, home)
            except Unreachable:
                raise first from None

    def _grab_from(self, key: str, g: GraspPose, seed: np.ndarray) -> Plan:
        rotation = rotation_top_down(g.yaw_rad)
        above = g.position + np.array([0.0, 0.0, APPROACH_M])
        q0 = self.sim.arm_q()
        q_above = self._ik(above, rotation, seed, f"the approach above the {key}")
        segments = [self._joints_to(q0, q_above, f"moving above the {key}")]
        segments.append(Segment("gripper", "opening", opening_m=OPENING_M))
        down = self._line(q_above, g.position, rotation, f"reaching down to the {key}", ignore=(key,))
        segments.append(down)
        segments.append(Segment("gripper", "closing", opening_m=0.0, effect=f"grasp:{key}"))
        lift_to = g.position + np.array([0.0, 0.0, LIFT_M])
        assert down.q is not None
        up = self._line(down.q[-1], lift_to, rotation, f"lifting the {key}", ignore=(key,))
        up.effect = f"lift:{key}"
        segments.append(up)
        self.pending_grasp_offset = g.height_above_bottom_m
        return Plan(segments, f"holding {key}")

    def _between(self, sdc: SDC, half_width: float) -> np.ndarray:
        """The middle of the gap between the place and the other object, if the held object fits there."""
        assert sdc.place is not None
        if sdc.place_other is None or sdc.place_other not in self.sim.bodies:
            raise Unreachable(f"between the {sdc.place} and what? Say e.g. 'between the {sdc.place} and the box'")
        a, seen = self._seen_place(sdc.place)
        b, _ = self._seen_place(sdc.place_other)
        line = b.center[:2] - a.center[:2]
        length = float(np.linalg.norm(line))
        direction = line / length if length > 1e-6 else np.array([1.0, 0.0])
        reach = lambda f: float(np.abs(f.half_extents() @ np.abs(direction)))  # noqa: E731 - half its extent along the line
        gap = length - reach(a) - reach(b)
        if gap < 2 * half_width + 0.02:
            raise Unreachable(
                f"there is no room between the {sdc.place} and the {sdc.place_other}: {gap * 100:.0f} cm apart,"
                f" and the object needs {(2 * half_width + 0.02) * 100:.0f} cm"
            )
        middle = a.center[:2] + direction * (reach(a) + gap / 2)
        spot = np.array([middle[0], middle[1], 0.0])
        others = [f for k, f in seen.items() if k not in (sdc.place, sdc.place_other)]
        if any(f.holds(spot, half_width) for f in others):
            raise Unreachable(f"the gap between the {sdc.place} and the {sdc.place_other} is taken")
        return spot

    def _beside(self, key: str, relation: str, half_width: float) -> np.ndarray:
        place, seen = self._seen_place(key)
        center = np.array([place.center[0], place.center[1], 0.0])
        half = place.half_extents()
        gap = 0.03 + half_width
        offsets = {
            "LeftOf": [np.array([0.0, half[1] + gap, 0.0])],
            "RightOf": [np.array([0.0, -(half[1] + gap), 0.0])],
            "InFrontOf": [np.array([-(half[0] + gap), 0.0, 0.0])],
            "Behind": [np.array([half[0] + gap, 0.0, 0.0])],
        }
        candidates = offsets.get(relation) or [
            np.array([0.0, half[1] + gap, 0.0]),
            np.array([0.0, -(half[1] + gap), 0.0]),
            np.array([-(half[0] + gap), 0.0, 0.0]),
            np.array([half[0] + gap, 0.0, 0.0]),
        ]
        others = [f for k, f in seen.items() if k != key]
        for offset in candidates:
            spot = center + offset
            if not any(f.holds(spot, half_width) for f in others):
                return spot
        raise Unreachable(f"there is no free spot {self._rel_words(relation)} the {key}")

    def _spots_inside(self, container: str) -> list[np.ndarray]:
        """Points of the container's floor to let go above, best first.

        As one packs a box: the first thing towards a corner (the one nearest the robot first), so that
        the rest of the floor stays free; later ones as far as can be from what is already in it.  Spots
        at 0.4 and 0.2 of the way to each corner and side, and the middle; those where the hand or
        what it holds would touch the box or its contents are ruled out by the plan's checks.
        """
        box, seen = self._seen_place(container)
        center, half = box.center[:2], box.half_extents()
        contents = [seen[k].center[:2] for k in self._contents(container)]
        if containers.is_round(box):  # a bowl: the middle first, then rings round it
            return containers.spots_in_round(box, contents)
        ways = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))
        candidates = [center + half * share * np.array(d) for share in (0.4, 0.2) for d in ways] + [center]
        if not contents:
            return sorted(
                candidates, key=lambda p: (-round(float(np.linalg.norm(p - center)), 3), float(np.linalg.norm(p)))
            )
        return sorted(candidates, key=lambda p: -min(float(np.linalg.norm(p - c)) for c in contents))

    @staticmethod
    def _rel_words(relation: str) -> str:
        return {
            "In": "into",
            "On": "onto",
            "NextTo": "next to",
            "LeftOf": "left of",
            "RightOf": "right of",
            "InFrontOf": "in front of",
            "Behind": "behind",
            "Above": "above",
            "To": "to",
            "Below": "below",
        }.get(relation, relation.lower())

    def release_target(self, sdc: SDC, held: str) -> Release:
        """Where the TCP must be to let go of the held object for this SDC, and how to say it."""
        return self.release_targets(sdc, held)[0]

    def release_targets(self, sdc: SDC, held: str) -> list[Release]:
        """Where the TCP may be to let go of the held object for this SDC, best first, and how to say it."""
        size = self.located.get(held) or self.sim.footprint(held)  # what the hand took without looking: its shape
        half_width = max(size.narrow_m, size.wide_m) / 2
        tcp = self.kin.fk(self.sim.arm_q()).translation
        relation, place = sdc.relation, sdc.place
        lift = self.grasp_offset_m + RELEASE_GAP_M
        if place in ("Down", "Table") or (relation is None and place is None):
            return [Release(np.array([tcp[0], tcp[1], lift]), "onto the table", "Table")]
        if place in self.directions:
            raise Unreachable(f"put it where? '{place.lower()}' is a direction; say e.g. 'in the box' or 'on the book'")
        assert place is not None
        if place not in self.sim.bodies:
            raise Unreachable(f"there is no {place} here; on the table: {listing(self.sim.object_keys())}")
        if place == held:
            raise Unreachable(f"the {held} cannot be put {self._rel_words(relation or 'On')} itself")
        kind = self.kinds.get(place)
        if relation in ("To", None):
            relation = "In" if kind == "container" else "NextTo"
        if relation in ("Below", "From"):
            raise Unreachable(
                f"cannot put the {held} {self._rel_words(relation)} the {place}; try 'on', 'in' or 'next to'"
            )
        if articulated.is_articulated(self, place) and relation in ("In", "On", "Above"):
            return articulated.releases_into(self, held, place, lift)  # a drawer: shut, or open enough?
        if relation in ("In", "On", "Above"):
            if relation == "In" and kind != "container":
                relation = "On"
            f = stacking.support(self, held, size, place) if kind == "scene" else self._seen_place(place)[0]
            if kind == "container":
                z = f.bottom_m + CONTAINER_FLOOR_M + lift
                return [
                    Release(np.array([p[0], p[1], z]), f"into the {place}", place) for p in self._spots_inside(place)
                ]
            return [Release(np.array([f.center[0], f.center[1], f.top_m + lift]), f"onto the {place}", place)]
        if relation == "Between":
            spot = self._between(sdc, half_width)
            words = f"between the {place} and the {sdc.place_other}"
            return [Release(np.array([spot[0], spot[1], lift]), words, "Table")]
        spot = self._beside(place, relation, half_width)
        return [Release(np.array([spot[0], spot[1], lift]), f"{self._rel_words(relation)} the {place}", "Table")]

    def _place(self, sdc: SDC) -> Plan:
        if sdc.object is not None and sdc.object == sdc.place:
            into = self._rel_words(sdc.relation or "On")
            raise Unreachable(f"the {sdc.object} cannot be put {into} itself; name another place, e.g. 'on the table'")
        if sdc.object is not None and sdc.object != self.holding and self.kinds.get(sdc.object) == "scene":
            if self.holding is not None:
                raise Unreachable(
                    f"holding the {self.holding}, not the {sdc.object}: put the {self.holding} down first"
                )
            self._precheck_place(sdc, sdc.object)  # first: looking may move the arm, the grab starts from there
            grab = self._grab(SDC("Grab", "task", object=sdc.object))
            grab.followups.append(sdc)
            return grab
        if self.holding is None:
            raise Unreachable("the hand holds nothing to put down; grab something first (e.g. 'grab the cup')")
        held = self.holding
        releases = self.release_targets(sdc, held)
        place = sdc.place if sdc.place in self.sim.bodies else None  # not 'Down', 'Table'
        inside = self._contents(place) if place is not None and self.kinds.get(place) == "container" else ()
        # Where the hand touches nothing, if there is such a spot; else (a small box with a tall thing in it)
        # where only the hand brushes what is in the box.  What the hand holds touches nothing either way.
        problem: Unreachable | None = None
        for brushed in ((), inside) if inside else ((),):
            problem = None
            for release in releases:
                for turn in PLACE_TURNS_RAD if release.yaw_rad is None else articulated.turns_to(self, release.yaw_rad):
                    try:
                        return self._place_at(held, place, release, turn, brushed)
                    except Unreachable as exc:
                        problem = problem or exc
        assert problem is not None
        raise problem

    def _place_at(
        self, held: str, place: str | None, release: Release, turn_rad: float, brushed: tuple[str, ...]
    ) -> Plan:
        """Carry the held object above the target, turned about the vertical by `turn_rad`, lower it, let go.

        The hand may brush the `brushed` objects (what is in the box) on the way down and back up; what it
        holds touches nothing on its way.
        """
        target, words = release.tcp_m, release.words
        q0 = self.sim.arm_q()
        current = self.kin.fk(q0)
        tallest = max((f.top_m for f in self._seen(place).values()), default=0.0)
        carry_z = max(current.translation[2], target[2] + APPROACH_M, tallest + 0.1 + self.grasp_offset_m)
        c, s = math.cos(turn_rad), math.sin(turn_rad)
        rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ current.rotation
        lowering = f"lowering the {held} {words}"
        # first, cheaply, whether the hand and what it holds fit there at all (most spots that fail, fail there)
        q_there = self._ik(target, rotation, q0, lowering)
        self._check(q_there[None, :], lowering, ignore=(*articulated.walls(self, place), *brushed), load_ignore=())
        self._sits_flat(held, q_there, lowering)
        segments: list[Segment] = []
        q = q0
        if carry_z > current.translation[2] + 0.01:
            up = current.translation.copy()
            up[2] = carry_z
            seg = self._line(q, up, current.rotation, f"lifting the {held}")
            segments.append(seg)
            assert seg.q is not None
            q = seg.q[-1]
        above = np.array([target[0], target[1], carry_z])
        q_above = self._ik(above, rotation, q, f"carrying the {held} {words}")
        segments.append(self._joints_to(q, q_above, f"carrying the {held} {words}"))
        down = self._line(
            q_above, target, rotation, lowering, ignore=(*articulated.walls(self, place), *brushed), load_ignore=()
        )
        down.lands = release.support
        segments.append(down)
        size = self.located.get(held) or self.sim.footprint(held)
        opening = containers.release_opening_m(max(size.narrow_m, size.wide_m))
        segments.append(Segment("gripper", "letting go", opening_m=opening, effect="release"))
        assert down.q is not None
        retreat = target + np.array([0.0, 0.0, APPROACH_M])
        segments.append(self._line(down.q[-1], retreat, rotation, "backing away", ignore=(held, place or "", *brushed)))
        return Plan(segments, f"{held} put {words}")

    def _sits_flat(self, held: str, q: np.ndarray, what: str) -> None:
        """Whether the held object, let go with the arm at q, would land flat (not on a wall or a neighbour's edge)."""
        grip = self.sim.grip_of(held)
        state = self.sim.save()
        try:
            self.sim.pose_arm(q)
            self.sim.carry(held, grip)
            leans_on = self.sim.landing_hits(held, RELEASE_GAP_M + 0.002, set())
        finally:
            self.sim.restore(state)
            self.sim.forget(state)
        if leans_on:
            raise Unreachable(f"{what}: let go there, the {held} would lean on the {leans_on[0]}; nothing moved")

    def _precheck_place(self, sdc: SDC, key: str) -> None:
        """Check, before grabbing in order to place, that the place exists and is in reach.

        The full check of the place follows the grab, from where the arm then is.
        """
        if sdc.place in self.sim.bodies:
            self._seen(sdc.place)  # first, with the hand still free: looking may move the arm
        saved_holding, saved_offset = self.holding, self.grasp_offset_m
        self.holding, self.grasp_offset_m = key, self.grasp_pose(key).height_above_bottom_m
        try:
            release = self.release_target(sdc, key)
            self._reachable(release.tcp_m + np.array([0.0, 0.0, APPROACH_M]), f"putting the {key} {release.words}")
        finally:
            self.holding, self.grasp_offset_m = saved_holding, saved_offset

    def _contents(self, container: str) -> tuple[str, ...]:
        """What lies in a container now, as seen (the hand may brush it when putting another thing in)."""
        box, seen = self._seen_place(container)
        return tuple(k for k, f in seen.items() if k != container and box.holds(f.center) and f.bottom_m < box.top_m)

    # -- action level -----------------------------------------------------------------------

    def _open(self, sdc: SDC) -> Plan:
        effect = "release" if self.holding else None
        what = f"let go of the {self.holding}" if self.holding else "gripper open"
        return Plan([Segment("gripper", "opening", opening_m=OPENING_M, effect=effect)], what)

    def _close(self, sdc: SDC) -> Plan:
        """Close the fingers; if they close on an object, the hand holds it (as after a grab)."""
        return Plan([Segment("gripper", "closing", opening_m=0.0, effect="close")], "gripper closed")

    def _home(self, sdc: SDC) -> Plan:
        q0 = self.sim.arm_q()
        return Plan([self._joints_to(q0, self.sim.named_pose("home"), "going home")], "arm at home")

    def view_plan(self) -> Plan:
        """To the scene's viewing pose, high over the table with the hand camera looking down (to look first)."""
        q0, q1 = self.sim.arm_q(), self.sim.named_pose("view")
        if self.holding is None:
            return Plan([self._joints_to(q0, q1, "moving to look")], "looked from above")
        # holding something: slowly, or the swing shakes it loose
        return Plan([self._joints_to(q0, q1, "moving to look", (), HOLDING_SPEED)], "looked from above")

    def _recover(self, sdc: SDC) -> Plan:
        segments = []
        if self.holding is None and self.sim.gripper_opening_m() < OPENING_M - 0.005:
            segments.append(Segment("gripper", "opening", opening_m=OPENING_M))
        q0 = self.sim.arm_q()
        start = self.kin.fk(q0)
        q = q0
        up = start.translation + np.array([0.0, 0.0, 0.08])
        try:
            seg = self._line(q0, up, start.rotation, "backing off upwards", ignore=tuple(self.sim.object_keys()))
            segments.append(seg)
            assert seg.q is not None
            q = seg.q[-1]
        except Unreachable:
            pass  # already high or at the edge of reach: go straight to the safe pose
        home = traj.joint_move(q, self.sim.named_pose("home"), self.kin.velocity_limit, self.sim.hz)
        segments.append(Segment("joints", "returning to the safe pose", q=home, goal_q=self.sim.named_pose("home")))
        return Plan(segments, "recovered: arm at the safe pose")
