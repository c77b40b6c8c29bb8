"""Task shapes beyond grab and place, in the real simulator: targets, speed, moving an object by an offset,
hand-over, reaching, pushing, table regions — each checked by what the world looks like afterwards."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from nlrp_repl.domain import SDC, ParseResult, Quantity, Reply
from nlrp_repl.engine import Session
from nlrp_repl.errors import Unreachable
from nlrp_repl.lexicon import Lexicon
from nlrp_repl.robot import Outcome, Robot, regions
from nlrp_repl.robot.pacing import peak_velocity_share
from nlrp_repl.scene import load_scene

PLACED_TOLERANCE_M = 0.015
"""How far from the asked-for spot an object put down may end (what a user would accept)."""
PUSHED_TOLERANCE_M = 0.02
"""How far from the asked-for distance a pushed object may end."""


@pytest.fixture(scope="module")
def robot(base_lexicon: Lexicon) -> Iterator[Robot]:
    r = Robot("tabletop", base_lexicon)
    yield r
    r.close()


@pytest.fixture
def world(robot: Robot) -> Robot:
    robot.restore(robot.initial)
    return robot


def run(robot: Robot, sdc: SDC) -> Outcome:
    outcome = robot.execute(robot.plan(sdc))
    assert outcome.status == "done", outcome.reason
    return outcome


def position(robot: Robot, key: str) -> np.ndarray:
    return np.array(robot.world()["objects"][key]["position"])


def tcp(robot: Robot) -> np.ndarray:
    return np.array(robot.world()["tcp"]["position"])


def joints_deg(robot: Robot) -> np.ndarray:
    return np.array(robot.world()["joints_deg"])


def tilt_deg(robot: Robot, key: str) -> float:
    """How far the object leans from standing as it stood in the scene [deg]."""
    orientation = robot.sim.object_state(key).orientation
    rotation = np.array(robot.sim.p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return math.degrees(math.acos(min(1.0, abs(rotation[2, 2]))))


def within_limits(robot: Robot) -> bool:
    q = robot.sim.arm_q()
    return bool(np.all(q >= robot.sim.lower - 1e-3) and np.all(q <= robot.sim.upper + 1e-3))


def refused(robot: Robot, sdc: SDC) -> str:
    """The refusal's reason; the world must be as it was."""
    before = robot.world()
    with pytest.raises(Unreachable) as info:
        robot.plan(sdc)
    after = robot.world()
    assert after["holding"] == before["holding"]
    assert np.allclose(after["joints_deg"], before["joints_deg"], atol=0.05)
    for key, fact in before["objects"].items():
        assert np.allclose(after["objects"][key]["position"], fact["position"], atol=1e-3), key
    return str(info.value)


# -- 1. targets ------------------------------------------------------------------------------


def test_move_joint_3_to_45_degrees_is_a_target(world: Robot) -> None:
    before = joints_deg(world)
    sdc = SDC("Move", "joint", object="Joint3", joint=3, path=Quantity(45, "deg"), absolute=True)
    run(world, sdc)
    after = joints_deg(world)
    assert after[2] == pytest.approx(45.0, abs=0.5)
    assert np.abs(np.delete(after - before, 2)).max() < 0.3
    run(world, sdc)  # again: already there, it stays
    assert joints_deg(world)[2] == pytest.approx(45.0, abs=0.5)


def test_set_the_wrist_to_90_degrees(world: Robot) -> None:
    run(world, SDC("Rotate", "joint", object="Wrist", joint=7, path=Quantity(90, "deg"), absolute=True))
    assert joints_deg(world)[6] == pytest.approx(90.0, abs=0.5)


def test_relative_joint_moves_stay_steps(world: Robot) -> None:
    run(world, SDC("Move", "joint", object="Joint3", joint=3, path=Quantity(45, "deg"), absolute=True))
    run(world, SDC("Move", "joint", object="Joint3", joint=3, path=Quantity(10, "deg")))
    assert joints_deg(world)[2] == pytest.approx(55.0, abs=0.5)


def test_a_joint_target_past_its_limits_is_refused_naming_them(world: Robot) -> None:
    lower, upper = (math.degrees(v[3]) for v in (world.sim.lower, world.sim.upper))
    sdc = SDC("Move", "joint", object="Joint4", joint=4, path=Quantity(upper + 20, "deg"), absolute=True)
    reason = refused(world, sdc)
    assert "joint 4" in reason and f"{lower:.0f}° to {upper:.0f}°" in reason


def test_turn_the_gripper_to_a_heading(world: Robot) -> None:
    for heading in (90.0, -30.0):
        run(world, SDC("Rotate", "operational", object="Gripper", path=Quantity(heading, "deg"), absolute=True))
        yaw = math.degrees(world.world()["tcp"]["rpy"][2])
        assert (yaw - heading + 180) % 360 - 180 == pytest.approx(0.0, abs=1.0)
        assert within_limits(world)


# -- 2. speed --------------------------------------------------------------------------------


def test_speed_scales_the_duration_within_the_velocity_limits(world: Robot) -> None:
    def planned(speed: float | None) -> tuple[int, float]:
        plan = world.plan(SDC("Move", "operational", place="Forward", path=Quantity(0.1, "m"), speed=speed))
        q = plan.segments[0].q
        assert q is not None
        return len(q), peak_velocity_share(q, world.kin.velocity_limit, world.sim.hz)

    normal, share = planned(None)
    slow, slow_share = planned(0.5)
    fast, fast_share = planned(1.5)
    assert slow / normal == pytest.approx(2.0, rel=0.02)
    assert fast / normal == pytest.approx(1 / 1.5, rel=0.02)
    assert slow_share < share < fast_share <= 0.9
    _, frantic = planned(50.0)
    assert frantic <= 0.9  # asked for far too fast: as fast as the joints allow, no faster
    said = world.plan(SDC("Move", "operational", place="Forward", path=Quantity(0.1, "m"), speed=0.5)).summary
    assert said.endswith("(slowly, at 0.5× speed)")
    start = tcp(world)
    ticks = run(world, SDC("Move", "operational", place="Forward", path=Quantity(0.1, "m"), speed=0.5)).ticks
    assert tcp(world)[0] - start[0] == pytest.approx(0.1, abs=0.003)  # the same motion, only slower
    assert ticks >= slow


# -- 3. moving an object by an offset ----------------------------------------------------------


@pytest.mark.parametrize(("key", "place", "sign"), [("Bottle", "Left", 1), ("Cup", "Right", -1)])
def test_move_the_cup_5_cm_to_the_left_moves_the_cup(world: Robot, key: str, place: str, sign: int) -> None:
    start = position(world, key)
    run(world, SDC("Move", "task", object=key, place=place, path=Quantity(0.05, "m")))
    moved = position(world, key) - start
    assert world.holding is None
    assert moved[1] == pytest.approx(sign * 0.05, abs=PLACED_TOLERANCE_M)
    assert abs(moved[0]) < PLACED_TOLERANCE_M
    assert world.world()["objects"][key]["on"] == "Table"
    assert tilt_deg(world, key) < 5
    assert within_limits(world)


def test_move_an_object_without_a_length_goes_the_default_10_cm(world: Robot) -> None:
    start = position(world, "Bottle")
    run(world, SDC("Move", "task", object="Bottle", place="Backward"))
    moved = position(world, "Bottle") - start
    assert moved[0] == pytest.approx(-0.10, abs=PLACED_TOLERANCE_M)
    assert abs(moved[1]) < PLACED_TOLERANCE_M and world.holding is None


@pytest.mark.parametrize(
    ("sdc", "needle"),
    [
        (SDC("Move", "task", object="Cup", place="Left", path=Quantity(0.14, "m")), "Scissors"),
        (SDC("Move", "task", object="Cup", place="Forward", path=Quantity(0.4, "m")), "off the table"),
        (SDC("Move", "task", object="Cup", place="Up", path=Quantity(0.05, "m")), "along the table"),
        (SDC("Move", "task", object="Box", place="Left", path=Quantity(0.05, "m")), "fixed"),
    ],
)
def test_moving_an_object_where_it_cannot_go_is_refused(world: Robot, sdc: SDC, needle: str) -> None:
    assert needle in refused(world, sdc)


# -- 4. hand-over ------------------------------------------------------------------------------


def test_give_me_the_bottle_holds_it_out_until_let_go(world: Robot) -> None:
    outcome = run(world, SDC("Give", "task", object="Bottle"))
    assert outcome.done == ["holding the Bottle out at the hand-over pose"]
    assert world.holding == "Bottle"
    out = world.kin.fk(world.sim.named_pose("handover")).translation
    assert np.linalg.norm(tcp(world) - out) < 0.02
    bottle = position(world, "Bottle")
    assert bottle[2] > 0.25 and tilt_deg(world, "Bottle") < 10  # held up, upright
    assert all(world.sim.fingers_touching("Bottle"))
    run(world, SDC("Open", "action", object="Gripper"))
    assert world.holding is None


def test_a_scene_without_a_hand_over_pose_refuses_give(base_lexicon: Lexicon) -> None:
    scene = load_scene("tabletop")
    poses = {k: v for k, v in scene.poses_deg.items() if k != "handover"}
    bare = Robot(replace(scene, poses_deg=poses), base_lexicon)
    try:
        reason = refused(bare, SDC("Give", "task", object="Bottle"))
    finally:
        bare.close()
    assert "hand-over pose" in reason and "[poses.handover]" in reason


# -- 5. reaching -------------------------------------------------------------------------------


def test_point_at_the_cup_puts_the_hand_above_it_grasping_nothing(world: Robot) -> None:
    cup = position(world, "Cup")
    run(world, SDC("Reach", "task", object="Cup"))
    hand = tcp(world)
    assert np.linalg.norm(hand[:2] - cup[:2]) < 0.01
    assert hand[2] > world.sim.footprint("Cup").top_m + 0.05
    assert world.holding is None
    assert np.allclose(position(world, "Cup"), cup, atol=2e-3)


def test_reaching_what_is_not_there_is_refused(world: Robot) -> None:
    assert "no Banana here" in refused(world, SDC("Reach", "task", object="Banana"))


# -- 6. pushing --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("key", "place", "axis", "amount"),
    [
        ("Bottle", "Left", 1, 0.10),
        ("Cup", "Backward", 0, -0.08),
        ("Book", "Backward", 0, -0.05),
        ("Book", "Right", 1, -0.08),
    ],
)
def test_push_moves_the_object_that_far_that_way_and_it_stays_upright(
    world: Robot, key: str, place: str, axis: int, amount: float
) -> None:
    start = position(world, key)
    run(world, SDC("Push", "task", object=key, place=place, path=Quantity(abs(amount), "m")))
    moved = position(world, key) - start
    assert moved[axis] == pytest.approx(amount, abs=PUSHED_TOLERANCE_M)
    assert abs(np.delete(moved[:2], axis)[0]) < PUSHED_TOLERANCE_M
    assert world.holding is None and world.world()["objects"][key]["on"] == "Table"
    assert tilt_deg(world, key) < 5
    assert within_limits(world)


def test_push_without_a_length_goes_the_default_10_cm(world: Robot) -> None:
    start = position(world, "Bottle")
    run(world, SDC("Push", "task", object="Bottle", place="Left"))
    assert (position(world, "Bottle") - start)[1] == pytest.approx(0.10, abs=PUSHED_TOLERANCE_M)


@pytest.mark.parametrize(
    ("sdc", "needle"),
    [
        (SDC("Push", "task", object="Cup", place="Forward", path=Quantity(0.3, "m")), "off the table"),
        (SDC("Push", "task", object="Bottle", place="Right", path=Quantity(0.3, "m")), "Box is in the way"),
        (SDC("Push", "task", object="Box", place="Left", path=Quantity(0.1, "m")), "fixed"),
        (SDC("Push", "task", object="Cup", place="Up", path=Quantity(0.1, "m")), "along the table"),
        (SDC("Push", "task", object="Cup", place="Box", relation="To"), "which way"),
    ],
)
def test_pushes_that_cannot_be_done_are_refused(world: Robot, sdc: SDC, needle: str) -> None:
    assert needle in refused(world, sdc)


# -- 7. regions --------------------------------------------------------------------------------


def test_the_regions_come_from_the_lexicon_or_a_default_table(world: Robot, base_lexicon: Lexicon) -> None:
    assert set(world.controller.regions) == set(regions.DEFAULT_REGIONS)
    assert regions.words("TableFrontLeft") == "the front left corner of the table"
    assert regions.words("TableCentre") == "the centre of the table"


def test_put_the_cup_in_the_centre_of_the_table(world: Robot) -> None:
    run(world, SDC("Place", "task", object="Cup", place="TableCentre", relation="At"))
    cup = position(world, "Cup")
    centre = np.array(world.scene.table_center_xy)
    assert np.linalg.norm(cup[:2] - centre) < 0.03
    assert world.holding is None and world.world()["objects"]["Cup"]["on"] == "Table"
    assert tilt_deg(world, "Cup") < 5


def test_a_region_spot_is_kept_within_reach_and_clear_of_objects(world: Robot) -> None:
    c = world.controller
    for region in c.regions:
        xy = regions.spot(c, region, 0.035, c.surveyed())
        assert regions.NEAR_M - 1e-6 <= math.hypot(*xy) <= regions.FAR_M + 1e-6, region
        assert not any(f.holds(xy, 0.035) for f in c.surveyed().values()), region
    near = regions.spot(c, "TableBack", 0.035, {})
    assert near[0] > 0  # in front of the base, not behind it


def test_move_the_bottle_to_the_front_left_corner(world: Robot) -> None:
    run(world, SDC("Move", "task", object="Bottle", place="TableFrontLeft", relation="To"))
    bottle = position(world, "Bottle")
    assert bottle[0] > 0.5 and bottle[1] > 0.3  # out front, on the left
    assert world.holding is None and tilt_deg(world, "Bottle") < 5


def test_push_the_book_to_the_left_side_of_the_table(world: Robot) -> None:
    start = position(world, "Book")
    run(world, SDC("Push", "task", object="Book", place="TableLeft", relation="To"))
    book = position(world, "Book")
    assert book[1] - start[1] > 0.2 and abs(book[0] - start[0]) < 0.05
    assert world.holding is None and world.world()["objects"]["Book"]["on"] == "Table"


def test_a_region_needs_an_object_to_put_there(world: Robot) -> None:
    assert "holds nothing" in refused(world, SDC("Place", "task", place="TableCentre", relation="At"))


# -- through the session ---------------------------------------------------------------------------


def test_the_session_carries_out_the_new_shapes(tmp_path_factory: pytest.TempPathFactory) -> None:
    session = Session(tmp_path_factory.mktemp("lex"), perception="oracle")
    try:
        clauses = (
            SDC("Give", "task", object="Bottle", object_text="bottle"),
            SDC("Open", "action", object="Gripper"),
        )
        reply = session.carry_out(
            Reply("give me the bottle", ParseResult("give me the bottle", "command", clauses), "parsed")
        )
        assert reply.status == "done", reply.reason
        assert reply.changes[0] == "holding the Bottle out at the hand-over pose"
        assert reply.world is not None and reply.world["holding"] is None
    finally:
        session.close()


# -- under perturbation ----------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 11])
def test_the_physical_outcomes_hold_under_jitter(base_lexicon: Lexicon, seed: int) -> None:
    """Poses, friction and masses perturbed: the pushed, moved, placed and handed objects still end right."""
    robot = Robot("tabletop", base_lexicon, jitter=seed)
    try:
        start = position(robot, "Bottle")
        run(robot, SDC("Push", "task", object="Bottle", place="Left", path=Quantity(0.08, "m")))
        moved = position(robot, "Bottle") - start
        assert moved[1] == pytest.approx(0.08, abs=PUSHED_TOLERANCE_M) and abs(moved[0]) < PUSHED_TOLERANCE_M
        assert tilt_deg(robot, "Bottle") < 5
        start = position(robot, "Book")
        run(robot, SDC("Move", "task", object="Book", place="Backward", path=Quantity(0.05, "m")))
        moved = position(robot, "Book") - start
        assert moved[0] == pytest.approx(-0.05, abs=PLACED_TOLERANCE_M) and abs(moved[1]) < PLACED_TOLERANCE_M
        run(robot, SDC("Place", "task", object="Cup", place="TableCentre", relation="At"))
        assert np.linalg.norm(position(robot, "Cup")[:2] - np.array(robot.scene.table_center_xy)) < 0.03
        assert robot.world()["objects"]["Cup"]["on"] == "Table" and tilt_deg(robot, "Cup") < 5
        run(robot, SDC("Give", "task", object="Bottle"))
        assert robot.holding == "Bottle" and position(robot, "Bottle")[2] > 0.25
        assert within_limits(robot)
    finally:
        robot.close()


def test_the_back_of_the_table_is_in_front_of_the_base(world: Robot) -> None:
    run(world, SDC("Place", "task", object="Cup", place="TableBack", relation="At"))
    cup = position(world, "Cup")
    assert regions.NEAR_M - 0.02 < cup[0] < world.scene.table_center_xy[0] and abs(cup[1]) < 0.05
    assert world.holding is None and world.world()["objects"]["Cup"]["on"] == "Table"


def test_go_to_the_centre_of_the_table_moves_the_hand_over_it(world: Robot) -> None:
    run(world, SDC("Move", "operational", object="Table", place="TableCentre", relation="At"))
    hand = tcp(world)
    assert np.linalg.norm(hand[:2] - np.array(world.scene.table_center_xy)) < 0.01
    assert hand[2] > 0.1 and world.holding is None


def test_regions_are_read_from_the_lexicon_where_it_has_them() -> None:
    class Entry:
        def __init__(self, at: list[float]) -> None:
            self.at = at

        def get(self, name: str, default: object = None) -> object:
            return self.at if name == "at" else default

    class WithRegions:
        def category(self, name: str) -> dict[str, Entry]:
            if name != "regions":
                raise KeyError(name)
            return {"TableFarEnd": Entry([1.0, 0.0])}

    class WithoutRegions:
        def category(self, name: str) -> dict[str, Entry]:
            raise KeyError(name)

    assert regions.from_lexicon(WithRegions()) == {"TableFarEnd": (1.0, 0.0)}  # type: ignore[arg-type]
    assert regions.from_lexicon(WithoutRegions()) == dict(regions.DEFAULT_REGIONS)  # type: ignore[arg-type]


def test_with_the_hand_full(world: Robot) -> None:
    """Holding the cup: what needs a free hand, or another object, is refused; the cup itself can be moved on."""
    start = position(world, "Cup")
    run(world, SDC("Grab", "task", object="Cup"))
    assert "holding the Cup, not the Bottle" in refused(world, SDC("Give", "task", object="Bottle"))
    assert "hand holds the Cup" in refused(world, SDC("Push", "task", object="Bottle", place="Left"))
    assert "in the hand already" in refused(world, SDC("Reach", "task", object="Cup"))
    assert "holding the Cup" in refused(world, SDC("Move", "task", object="Bottle", place="Left"))
    run(world, SDC("Move", "task", object="Cup", place="Right", path=Quantity(0.05, "m")))
    moved = position(world, "Cup") - start
    assert moved[1] == pytest.approx(-0.05, abs=PLACED_TOLERANCE_M) and abs(moved[0]) < PLACED_TOLERANCE_M
    assert world.holding is None and world.world()["objects"]["Cup"]["on"] == "Table"


def test_giving_what_is_held_out_already_changes_nothing(world: Robot) -> None:
    run(world, SDC("Give", "task", object="Bottle"))
    again = world.plan(SDC("Give", "task", object="Bottle"))
    assert again.segments == [] and again.summary == "already holding the Bottle out at the hand-over pose"


def test_a_push_near_the_base_and_a_tall_thing_pushed_low(world: Robot) -> None:
    """Close to the robot the fingers must lean into the push from a folded arm; the tall cup still slides."""
    world.sim.move_object("Cup", (0.33, 0.0), 0.0)
    world.sim.step(60)
    start = position(world, "Cup")
    run(world, SDC("Push", "task", object="Cup", place="Forward", path=Quantity(0.05, "m")))
    moved = position(world, "Cup") - start
    assert moved[0] == pytest.approx(0.05, abs=PUSHED_TOLERANCE_M) and abs(moved[1]) < PUSHED_TOLERANCE_M
    assert tilt_deg(world, "Cup") < 5 and world.holding is None


def test_reaching_what_is_not_seen_says_so(world: Robot) -> None:
    sight = world.controller.sight
    world.controller.sight = SimpleNamespace(
        locate=sight.locate, survey=lambda place=None: {k: f for k, f in sight.survey(place).items() if k != "Cup"}
    )
    try:
        reason = refused(world, SDC("Reach", "task", object="Cup"))
    finally:
        world.controller.sight = sight
    assert reason.startswith("I cannot see the Cup to reach it; I see: Book")
