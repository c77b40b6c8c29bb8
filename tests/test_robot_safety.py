"""Defence in depth at the robot's edge: whatever the parser gave, nothing unsafe moves, and the world is checked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nlrp_repl.domain import SDC, Quantity
from nlrp_repl.errors import Unreachable
from nlrp_repl.robot import Robot
from nlrp_repl.robot.safety import UnsafeTarget, check_clause, check_trajectory, world_problems

LOWER = np.radians([-170, -105, -170, -180, -170, -5, -170])
UPPER = np.radians([170, 105, 170, 0, 170, 219, 170])


def move(place: str, metres: float) -> SDC:
    return SDC("Move", "operational", place=place, path=Quantity(metres, "m"))


def joint(n: int, degrees: float) -> SDC:
    return SDC("Move", "joint", joint=n, path=Quantity(degrees, "deg"))


def turn(degrees: float) -> SDC:
    return SDC("Rotate", "operational", object="Gripper", path=Quantity(degrees, "deg"))


@pytest.mark.parametrize("metres", [math.inf, -math.inf, math.nan, 1e300, 1e5, 11.0])
def test_a_cartesian_distance_that_is_not_finite_or_absurd_is_refused_with_the_reach(metres: float) -> None:
    with pytest.raises(Unreachable, match=r"the arm reaches about 0\.8\d m"):
        check_clause(move("Forward", metres), LOWER, UPPER)


@pytest.mark.parametrize("degrees", [math.nan, math.inf, 1e308, 10000.0, -361.0])
def test_a_joint_turn_that_is_not_finite_or_absurd_is_refused_with_the_joints_range(degrees: float) -> None:
    with pytest.raises(Unreachable, match=r"joint 4 by .*turns from -180° to 0°"):
        check_clause(joint(4, degrees), LOWER, UPPER)


def test_a_joint_that_does_not_exist_is_refused() -> None:
    with pytest.raises(Unreachable, match="no joint 9; the arm's joints are 1 to 7"):
        check_clause(joint(9, 10.0), LOWER, UPPER)


def test_a_trajectory_with_nan_or_past_the_limits_is_refused_but_one_moving_back_in_is_not() -> None:
    start = np.zeros(7)
    start[3] = -0.1
    bad = np.tile(start, (5, 1))
    bad[2, 0] = math.nan
    with pytest.raises(Unreachable, match="not numbers"):
        check_trajectory(bad, start, LOWER, UPPER, "test")
    past = np.tile(start, (5, 1))
    past[:, 3] = np.linspace(-0.1, math.radians(-200), 5)
    with pytest.raises(Unreachable, match=r"joint 4 to -200°, past its limits \(-180° to 0°\)"):
        check_trajectory(past, start, LOWER, UPPER, "test")
    outside = start.copy()
    outside[3] = math.radians(-250)
    back_in = np.linspace(outside, start, 5)
    check_trajectory(back_in, outside, LOWER, UPPER, "recover")  # never somewhere worse: allowed


def test_world_problems_name_each_violation() -> None:
    q = np.radians([0, 0, 0, -340, 0, 249, 0])
    problems = world_problems(q, LOWER, UPPER, np.array([0.4, 0.0, -0.43]), {"Cup": (math.nan, 0.0, 0.0)})
    text = "; ".join(problems)
    assert "joint 4 is at -340°, past its limits (-180° to 0°)" in text
    assert "joint 6 is at 249°" in text
    assert "43.0 cm below the table top" in text
    assert "Cup's position is not a number" in text
    assert world_problems(np.radians([0, -30, 0, -140, 0, 110, 45]), LOWER, UPPER, np.array([0.3, 0, 0.4]), {}) == []


@pytest.fixture(scope="module")
def robot(base_lexicon):  # type: ignore[no-untyped-def]
    r = Robot("tabletop", base_lexicon)
    yield r
    r.close()


@pytest.fixture
def fresh(robot: Robot):  # type: ignore[no-untyped-def]
    robot.restore(robot.initial)
    yield robot
    robot.restore(robot.initial)


def _world(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    return robot.sim.arm_q(), robot.sim.tcp_pose()[0]


@pytest.mark.parametrize("sdc", [move("Forward", math.inf), move("Up", math.nan), joint(4, math.nan), turn(math.inf)])
def test_the_controller_refuses_non_finite_clauses_and_nothing_moves(fresh: Robot, sdc: SDC) -> None:
    q, tcp = _world(fresh)
    with pytest.raises(Unreachable, match="not a finite number"):
        fresh.plan(sdc)
    assert np.allclose(fresh.sim.arm_q(), q) and np.allclose(fresh.sim.tcp_pose()[0], tcp)


def test_the_simulator_refuses_nan_and_out_of_limit_targets(fresh: Robot) -> None:
    sim = fresh.sim
    q = sim.arm_q()
    with pytest.raises(UnsafeTarget, match="not a number"):
        sim.command_arm(np.full(7, math.nan))
    far = q.copy()
    far[3] = math.radians(-340)
    with pytest.raises(UnsafeTarget, match=r"-340° for joint 4, past its limits"):
        sim.command_arm(far)
    with pytest.raises(UnsafeTarget):
        sim.reset_arm(far)
    with pytest.raises(UnsafeTarget):
        sim.set_gripper(math.nan)
    assert np.allclose(sim.arm_q(), q)


def test_a_full_turn_of_the_gripper_is_refused_with_the_wrists_range(fresh: Robot) -> None:
    with pytest.raises(Unreachable, match=r"wrist \(joint 7\) turns from -170° to 170° and is at 45°"):
        fresh.plan(turn(360))


def test_a_long_turn_within_the_wrists_range_is_done_as_said(fresh: Robot) -> None:
    start = fresh.sim.tcp_pose()[1]
    plan = fresh.plan(turn(150))  # more than the 90° one line turns: in pieces, winding the wrist
    outcome = fresh.execute(plan)
    assert outcome.status == "done", outcome.reason
    assert plan.summary == "gripper turned +150.0°"
    end = fresh.sim.tcp_pose()[1]
    turned = math.degrees(math.atan2(end[1, 0], end[0, 0]) - math.atan2(start[1, 0], start[0, 0]))
    assert abs(((turned + 180) % 360) - 180 - 150) < 3
    assert fresh.check_world() == []


def test_a_box_cannot_be_put_in_itself(fresh: Robot) -> None:
    with pytest.raises(Unreachable, match="the Box cannot be put into itself"):
        fresh.plan(SDC("Place", "task", object="Box", place="Box", relation="In"))


def test_a_violation_found_after_a_command_stops_the_arm_and_recover_makes_it_no_worse(fresh: Robot) -> None:
    sim = fresh.sim
    q = sim.arm_q()
    q[3] = math.radians(-185)  # past the limit, as a fault might leave it (bypassing every check)
    for j, v in zip(sim.arm, q, strict=True):
        sim.p.resetJointState(sim.robot, j, float(v))
    fresh.executor.target_q = q
    outcome = fresh.execute(fresh.plan(SDC("Open", "action", object="Gripper")))
    assert outcome.status == "failed"
    assert outcome.reason is not None and "joint 4 is at -185°, past its limits" in outcome.reason
    assert fresh.error is not None
    before = sim.arm_q()[3]
    recover = fresh.execute(fresh.plan(SDC("Recover", "action")))
    after = sim.arm_q()
    assert after[3] >= before - 1e-4  # never somewhere worse
    assert np.all(np.isfinite(after))
    # and the reply says what is true: either all is well, or what is still wrong
    if recover.status == "done":
        assert fresh.check_world() == []
    else:
        assert recover.reason is not None and "joint 4 is at" in recover.reason


def test_a_plan_may_not_take_the_hand_below_the_table_nor_lower_than_it_starts() -> None:
    from nlrp_repl.robot.safety import check_tcp_heights

    check_tcp_heights([0.3, 0.1, 0.012], 0.3, "reaching down")
    with pytest.raises(Unreachable, match=r"reaching down would take the hand 4\.0 cm below the table top"):
        check_tcp_heights([0.3, -0.04, 0.1], 0.3, "reaching down")
    check_tcp_heights([-0.1, -0.05, 0.2], -0.1, "recover")  # from under the table, only upwards
    with pytest.raises(Unreachable, match="not a number"):
        check_tcp_heights([0.3, math.nan], 0.3, "x")
