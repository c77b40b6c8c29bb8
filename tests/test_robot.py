"""The simulated Panda at all four levels, with measured outcomes, refusals, stop/resume and snapshots."""

from __future__ import annotations

import math
import threading
from pathlib import Path

import numpy as np
import pytest

from nlrp_repl.domain import SDC, Quantity
from nlrp_repl.engine import Session
from nlrp_repl.errors import SceneError
from nlrp_repl.robot import Robot
from nlrp_repl.robot.kinematics import rotation_top_down
from nlrp_repl.robot.plan import Plan, Segment
from nlrp_repl.scene import load_scene

SCENES = Path(__file__).resolve().parent / "scenes"


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Session:
    s = Session(tmp_path_factory.mktemp("lex"))
    s.world()
    yield s
    s.close()


@pytest.fixture
def fresh(session: Session) -> Session:
    session.reset()
    session.antecedent.key = session.antecedent.name = None
    return session


def tcp(session: Session) -> np.ndarray:
    return np.array(session.world()["tcp"]["position"])


def test_pinocchio_fk_matches_pybullet(fresh: Session) -> None:
    robot = fresh.robot
    rng = np.random.default_rng(7)
    state = robot.sim.save()
    errors = []
    for _ in range(50):
        q = rng.uniform(robot.sim.lower, robot.sim.upper)
        robot.sim.reset_arm(q)
        position, rotation = robot.sim.tcp_pose()
        pose = robot.kin.fk(q)
        errors.append(np.abs(pose.translation - position).max())
        assert np.allclose(pose.rotation, rotation, atol=1e-6)
    robot.sim.restore(state)
    assert max(errors) < 1e-4  # 0.1 mm


def test_ik_converges_within_limits_on_top_down_targets(fresh: Session) -> None:
    kin = fresh.robot.kin
    rng = np.random.default_rng(11)
    home = fresh.robot.sim.named_pose("home")
    for _ in range(30):
        target = np.array([rng.uniform(0.3, 0.7), rng.uniform(-0.35, 0.35), rng.uniform(0.05, 0.4)])
        result = kin.ik(target, rotation_top_down(rng.uniform(-1.5, 1.5)), home)
        assert result.converged and result.position_error_m < 1e-3
        assert np.all(result.q >= kin.lower - 1e-9) and np.all(result.q <= kin.upper + 1e-9)


def test_move_forward_30_cm_is_a_straight_line(fresh: Session) -> None:
    start = tcp(fresh)
    path: list[np.ndarray] = []
    observer = lambda sim: path.append(sim.tcp_pose()[0])  # noqa: E731
    fresh.robot.executor.observers.append(observer)
    try:
        reply = fresh.handle("move forward 30 cm")
    finally:
        fresh.robot.executor.observers.remove(observer)
    assert reply.status == "done", reply.reason
    end = tcp(fresh)
    assert end[0] - start[0] == pytest.approx(0.300, abs=0.003)
    assert abs(end[1] - start[1]) < 0.002 and abs(end[2] - start[2]) < 0.002
    off_line = [np.linalg.norm((p - start)[1:]) for p in path]
    assert max(off_line) < 0.002
    assert reply.changes == ("TCP moved 0.300 m forward",)


@pytest.mark.parametrize(
    ("text", "axis", "amount"),
    [
        ("move left 2 inches", 1, 0.0508),
        ("go up a bit", 2, 0.02),
        ("move down 5 cm", 2, -0.05),
        ("move back 4 cm", 0, -0.04),
    ],
)
def test_operational_moves_in_base_frame(fresh: Session, text: str, axis: int, amount: float) -> None:
    start = tcp(fresh)
    assert fresh.handle(text).status == "done"
    delta = tcp(fresh) - start
    assert delta[axis] == pytest.approx(amount, abs=0.003)
    assert np.delete(np.abs(delta), axis).max() < 0.003


def test_move_joint_3_by_15_degrees_moves_only_joint_3(fresh: Session) -> None:
    before = np.array(fresh.world()["joints_deg"])
    reply = fresh.handle("move joint 3 by 15 degrees")
    assert reply.status == "done"
    after = np.array(fresh.world()["joints_deg"])
    delta = after - before
    assert delta[2] == pytest.approx(15.0, abs=0.2)
    assert np.abs(np.delete(delta, 2)).max() < 0.2


def test_rotate_the_wrist_moves_joint_7(fresh: Session) -> None:
    before = np.array(fresh.world()["joints_deg"])
    assert fresh.handle("rotate the wrist by -30 degrees").status == "done"
    delta = np.array(fresh.world()["joints_deg"]) - before
    assert delta[6] == pytest.approx(-30.0, abs=0.2)


def test_rotate_the_gripper_turns_about_the_vertical(fresh: Session) -> None:
    start = fresh.world()["tcp"]
    assert fresh.handle("rotate the gripper 30 degrees").status == "done"
    end = fresh.world()["tcp"]
    turned = math.degrees(end["rpy"][2] - start["rpy"][2])
    assert (turned + 180) % 360 - 180 == pytest.approx(30.0, abs=0.5)
    assert np.allclose(end["position"], start["position"], atol=0.002)


def test_grab_the_teddy_bear_lifts_it(fresh: Session) -> None:
    z0 = fresh.world()["objects"]["TeddyBear"]["position"][2]
    reply = fresh.handle("grab the teddy bear")
    assert reply.status == "done", reply.reason
    world = fresh.world()
    assert world["holding"] == "TeddyBear"
    assert world["objects"]["TeddyBear"]["position"][2] > z0 + 0.1
    assert world["gripper_opening_m"] < 0.08


def test_put_it_in_the_box(fresh: Session) -> None:
    assert fresh.handle("grab the teddy bear").status == "done"
    reply = fresh.handle("put it in the box")
    assert reply.status == "done", reply.reason
    world = fresh.world()
    assert world["holding"] is None and world["objects"]["TeddyBear"]["in"] == "Box"


def test_place_on_another_object(fresh: Session) -> None:
    reply = fresh.handle("put the cup on the book")
    assert reply.status == "done", reply.reason
    assert fresh.world()["objects"]["Cup"]["on"] == "Book"


def test_put_the_cup_in_the_box_when_not_holding_grabs_first(fresh: Session) -> None:
    reply = fresh.handle("put the cup in the box")
    assert reply.status == "done", reply.reason
    assert fresh.world()["objects"]["Cup"]["in"] == "Box"


@pytest.mark.slow
def test_the_study_task_in_one_sentence(fresh: Session) -> None:
    reply = fresh.handle("put the teddy bear in the box then put the water bottle in the box")
    assert reply.status == "done", reply.reason
    objects = fresh.world()["objects"]
    assert objects["TeddyBear"]["in"] == "Box" and objects["Bottle"]["in"] == "Box"


@pytest.mark.parametrize(
    ("setup", "text", "needle"),
    [
        ([], "move forward 2 m", "out of reach"),
        ([], "move down 50 cm", "through the table"),
        ([], "move joint 4 by 200 degrees", "past its limits"),
        ([], "move joint 2 by 70 degrees", "would hit the"),
        ([], "move joint 2 by 25 degrees then move down 30 cm", "through the table"),
        ([], "place on the book", "holds nothing"),
        (["grab the cup"], "grab the bottle", "already holding the Cup"),
        ([], "grab the box", "cannot be picked up"),
        ([], "put the cup in the cup", "itself"),
    ],
)
def test_refusals_leave_the_world_unchanged(fresh: Session, setup: list[str], text: str, needle: str) -> None:
    for s in setup:
        assert fresh.handle(s).status == "done"
    before = fresh.world()
    reply = fresh.handle(text)
    assert reply.status == "refused", reply
    assert needle in (reply.reason or "")
    after = fresh.world()
    assert after == before


def test_unknown_object_in_this_scene_lists_what_is_on_the_table(tmp_path: Path) -> None:
    s = Session(tmp_path, scene=str(SCENES / "bottle_only.toml"))
    try:
        reply = s.handle("grab the cup")
        assert reply.status == "refused"
        assert "there is no cup here" in (reply.reason or "").lower()  # and what is seen instead
    finally:
        s.close()


def test_stop_then_resume_reaches_the_same_end_point(fresh: Session) -> None:
    robot = fresh.robot
    goal_reply = fresh.handle("move left 20 cm")
    goal = tcp(fresh)
    fresh.undo()
    ticks = {"n": 0}

    def stop_midway(sim: object) -> None:
        ticks["n"] += 1
        if ticks["n"] == 150:
            threading.Thread(target=fresh.stop).start()

    robot.executor.observers.append(stop_midway)
    try:
        reply = fresh.handle("move left 20 cm")
    finally:
        robot.executor.observers.remove(stop_midway)
    assert goal_reply.status == "done"
    assert reply.status == "stopped"
    midway = tcp(fresh)
    assert 0.01 < midway[1] - (goal[1] - 0.2) < 0.19
    resumed = fresh.handle("resume")
    assert resumed.status == "done"
    assert np.linalg.norm(tcp(fresh) - goal) < 0.002


def test_stop_is_honoured_within_one_tick(fresh: Session) -> None:
    robot = fresh.robot
    seen: list[int] = []

    def stop_now(sim: object) -> None:
        seen.append(robot.sim.ticks)
        if len(seen) == 10:
            robot.stop()

    robot.executor.observers.append(stop_now)
    try:
        assert fresh.handle("move up 10 cm").status == "stopped"
    finally:
        robot.executor.observers.remove(stop_now)
    assert len(seen) == 10  # no further tick ran after the stop


def test_open_and_close_the_gripper(fresh: Session) -> None:
    assert fresh.handle("close the gripper").status == "done"
    assert fresh.world()["gripper_opening_m"] < 0.005
    assert fresh.handle("open the gripper").status == "done"
    assert fresh.world()["gripper_opening_m"] > 0.075


def test_home_and_recover(fresh: Session) -> None:
    home = fresh.world()["joints_deg"]
    fresh.handle("move joint 1 by 20 degrees")
    assert fresh.handle("go home").status == "done"
    assert np.allclose(fresh.world()["joints_deg"], home, atol=0.3)
    fresh.handle("move down 10 cm")
    assert fresh.handle("recover").status == "done"
    assert np.allclose(fresh.world()["joints_deg"], home, atol=0.3)


def test_a_failed_grasp_is_an_error_until_recover(fresh: Session) -> None:
    robot = fresh.robot
    robot.error = "the grasp missed the Cup"
    reply = fresh.handle("move up 5 cm")
    assert reply.status == "refused" and "recover" in (reply.reason or "")
    assert fresh.handle("recover").status == "done"
    assert robot.error is None
    assert fresh.handle("move up 5 cm").status == "done"


def test_undo_restores_the_world(fresh: Session) -> None:
    before = fresh.world()
    fresh.handle("grab the bottle")
    assert fresh.world()["holding"] == "Bottle"
    assert fresh.undo()
    assert fresh.world() == before


def test_snapshots_are_pngs_that_sort_in_command_order(tmp_path: Path) -> None:
    s = Session(tmp_path / "lex", snapshots=tmp_path / "snaps")
    try:
        s.handle("move up 2 cm")
        s.handle("open the gripper")
        files = sorted(p.name for p in (tmp_path / "snaps").iterdir())
        assert files == [f"{n:04d}-{view}.png" for n in (1, 2) for view in ("bird", "hand", "seen")]
        data = (tmp_path / "snaps" / "0001-bird.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(data[16:20], "big") == 320
        frames = s.robot.frames()
        bird = frames["bird"]
        assert bird.rgb.shape == (240, 320, 3) and bird.depth_m.shape == (240, 320)
        visible = set(np.unique(bird.segmentation))
        assert s.robot.sim.bodies["Bottle"] in visible and s.robot.sim.bodies["Box"] in visible
        table = bird.depth_m[bird.segmentation == s.robot.sim.bodies["Table"]]
        assert np.median(table) == pytest.approx(1.25, abs=0.05)  # the camera is 1.25 m above the table
    finally:
        s.close()


def test_scene_errors_name_file_key_and_choices(tmp_path: Path) -> None:
    text = (SCENES / "bottle_only.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('shape = "cylinder"', 'shape = "blob"\ncolor = [1, 0, 0, 1]'))
    with pytest.raises(SceneError) as err:
        load_scene(bad)
    message = str(err.value)
    lines = text.splitlines()
    shape, colour = lines.index('shape = "cylinder"') + 1, lines.index('shape = "cylinder"') + 2
    assert f"bad.toml:{shape}: objects[0] (Bottle).shape: is 'blob'; valid: box, cylinder, mesh" in message
    assert f"bad.toml:{colour}: objects[0] (Bottle).color: unknown key; valid: colour, fixed," in message
    with pytest.raises(SceneError, match="available: blocks, clutter, heavy, kitchen, tabletop, two_cups"):
        load_scene("attic")
    wide = tmp_path / "wide.toml"
    wide.write_text(text.replace("radius = 0.03", "radius = 0.06"))
    with pytest.raises(SceneError, match=r"wider than the 0\.08 m gripper opening"):
        load_scene(wide)


def test_a_scene_object_the_lexicon_does_not_know_is_refused(tmp_path: Path, base_lexicon) -> None:
    text = (SCENES / "bottle_only.toml").read_text().replace('key = "Bottle"', 'key = "Zorblax"')
    path = tmp_path / "zorblax.toml"
    path.write_text(text)
    with pytest.raises(SceneError, match="objects the lexicon does not know: Zorblax"):
        Robot(str(path), base_lexicon)


def test_sdc_api_direct(fresh: Session) -> None:
    before = tcp(fresh)
    plan = fresh.robot.plan(SDC("Move", "operational", place="Up", path=Quantity(0.05, "m")))
    assert plan.summary == "TCP moved 0.050 m up"
    assert np.allclose(tcp(fresh), before)  # planning moves nothing
    outcome = fresh.robot.execute(plan)
    assert outcome.status == "done" and outcome.done == [plan.summary]
    assert tcp(fresh) - before == pytest.approx([0.0, 0.0, 0.05], abs=0.003)  # what the summary says happened


def test_an_implied_grab_reports_both_changes(fresh: Session) -> None:
    reply = fresh.handle("put the cup in the box")
    assert reply.changes == ("holding Cup; Cup put into the Box",)


def test_a_place_refused_after_its_implied_grab_leaves_the_world_unchanged(fresh: Session, monkeypatch) -> None:
    from nlrp_repl.errors import Unreachable
    from nlrp_repl.robot import placing

    original = placing.release_targets
    calls = {"n": 0}

    def second_call_refuses(ctrl, sdc, held):  # the precheck passes; the full check after the grab does not
        calls["n"] += 1
        if calls["n"] > 1:
            raise Unreachable("the box moved out of reach")
        return original(ctrl, sdc, held)

    monkeypatch.setattr(placing, "release_targets", second_call_refuses)
    before = fresh.world()
    reply = fresh.handle("put the cup in the box")
    assert reply.status == "refused" and reply.reason == "the box moved out of reach; nothing was done"
    assert fresh.world() == before


def test_jitter_perturbs_the_world_within_its_bounds_and_the_same_seed_gives_the_same_world(base_lexicon) -> None:
    from nlrp_repl.robot.jitter import RENDERER_LIGHT

    nominal = load_scene("tabletop")
    worlds = []
    for seed in (7, 7, 8):
        robot = Robot("tabletop", base_lexicon, jitter=seed)
        try:
            assert robot.scene.jitter == seed
            states = {k: robot.sim.object_state(k) for k in robot.sim.object_keys()}
            dynamics = {k: robot.sim.p.getDynamicsInfo(robot.sim.bodies[k], -1)[:2] for k in states}  # mass, friction
            worlds.append((states, dynamics, robot.frames(["bird"])["bird"].rgb))
            for written, moved in zip(nominal.objects, robot.scene.objects, strict=True):
                dx, dy = np.subtract(moved.position_xy, written.position_xy)
                assert 0 < max(abs(dx), abs(dy)) <= 0.005 and 0 < abs(moved.yaw_deg - written.yaw_deg) <= 5
                assert 0 < abs(moved.friction / written.friction - 1) <= 0.2
                assert 0 < abs(moved.mass_kg / written.mass_kg - 1) <= 0.2
                if not written.fixed:  # the simulator built what the scene says
                    mass, friction = dynamics[written.key]
                    assert mass == pytest.approx(moved.mass_kg) and friction == pytest.approx(moved.friction)
            bird, hand = robot.scene.cameras["bird"], robot.scene.cameras["hand"]
            assert bird.eye is not None and nominal.cameras["bird"].eye is not None
            assert 0 < np.abs(np.subtract(bird.eye, nominal.cameras["bird"].eye)).max() <= 0.002
            assert 0 < np.abs(hand.tilt_deg).max() <= 0.5
            assert robot.scene.light_direction is not None
            cos = np.dot(robot.scene.light_direction, RENDERER_LIGHT) / np.linalg.norm(RENDERER_LIGHT) ** 2
            assert 0.9 < cos < 1.0
        finally:
            robot.close()
    (s7, d7, rgb7), (s7b, d7b, rgb7b), (s8, _, rgb8) = worlds
    assert s7 == s7b and d7 == d7b and np.array_equal(rgb7, rgb7b)
    assert s7 != s8 and not np.array_equal(rgb7, rgb8)


def test_without_jitter_the_scene_is_as_written(base_lexicon) -> None:
    robot = Robot("tabletop", base_lexicon)
    try:
        assert robot.scene == load_scene("tabletop") and robot.scene.jitter is None
        cup = robot.sim.object_state("Cup")
        assert (cup.aabb_min[0] + cup.aabb_max[0]) / 2 == pytest.approx(0.62, abs=1e-3)
    finally:
        robot.close()


def test_what_the_hand_holds_is_checked_along_the_path(fresh: Session) -> None:
    assert fresh.handle("grab the bottle").status == "done"
    before = fresh.world()
    # the hand would stop 10 cm above the table, but the bottle below it would go through the table
    reply = fresh.handle("move down 18 cm")
    assert reply.status == "refused"
    assert "would knock the Bottle in the hand against the table" in (reply.reason or "")
    assert fresh.world() == before


@pytest.mark.slow
def test_an_object_lowered_into_a_box_beside_a_tall_one_is_put_there_not_slipped(fresh: Session) -> None:
    # the scissors used to meet the bottle standing in the box, leave the fingers, and be reported slipped; later the
    # hand grazed it, for the square box was taken for a round one and the bottle stood in its middle
    assert fresh.handle("put the bottle in the box").status == "done"
    bottle = fresh.world()["objects"]["Bottle"]["position"]
    touched: list[bool] = []

    def observe(s) -> None:  # type: ignore[no-untyped-def]
        if fresh.robot.holding == "Scissors":
            arm = (*s.finger_links, s.hand_link)
            touched.append(
                s.in_contact(s.bodies["Scissors"], s.bodies["Bottle"])
                or any(s.in_contact(s.robot, s.bodies["Bottle"], link) for link in arm)
            )

    fresh.robot.executor.observers.append(observe)
    try:
        reply = fresh.handle("put the scissors in the box")
    finally:
        fresh.robot.executor.observers.remove(observe)
    assert reply.status == "done", reply.reason
    objects = fresh.world()["objects"]
    assert objects["Scissors"]["in"] == "Box" and objects["Bottle"]["in"] == "Box"
    # the bottle went to a corner, the scissors to the one across: neither they nor the hand touch the bottle
    assert touched and not any(touched), (sum(touched), len(touched))
    assert objects["Bottle"]["position"] == pytest.approx(bottle, abs=0.005)


def test_a_thing_let_go_of_that_comes_away_with_the_fingers_is_a_failure_not_done(fresh: Session) -> None:
    from nlrp_repl.robot import motion

    assert fresh.handle("grab the cup").status == "done"
    robot = fresh.robot
    q, pose = robot.sim.arm_q(), robot.kin.fk(robot.sim.arm_q())
    on_table = pose.translation - [0, 0, robot.sim.object_state("Cup").aabb_min[2] - 0.002]
    down = motion.line(robot.controller, q, on_table, pose.rotation, "lowering", ignore=("Cup",))
    up = motion.line(robot.controller, down.q[-1], pose.translation, pose.rotation, "backing away", ignore=("Cup",))
    let_go = Segment("gripper", "letting go", opening_m=0.08, effect="release")
    closed_on_it = Segment("gripper", "closing", opening_m=0.0)  # as a finger pins it against a wall
    outcome = robot.execute(Plan([down, let_go, closed_on_it, up], "a release that does not let go"))
    assert outcome.status == "failed" and robot.holding is None
    assert "the Cup, let go of, came away with the fingers while backing away" in (outcome.reason or "")


def test_a_box_is_square_and_a_bowl_round_from_above(base_lexicon) -> None:  # type: ignore[no-untyped-def]
    from nlrp_repl.robot.containers import is_round

    shapes = (("tabletop", ["Box"], []), ("kitchen", ["Tray"], ["Plate"]), ("blocks", [], ["PinkBowl", "WhiteBowl"]))
    for scene, square, round_ in shapes:
        robot = Robot(scene, base_lexicon)
        try:
            for key in square:
                assert not is_round(robot.sim.footprint(key)), (scene, key, robot.sim.fill[key])
            for key in round_:
                assert is_round(robot.sim.footprint(key)), (scene, key, robot.sim.fill[key])
        finally:
            robot.close()


def test_a_round_object_is_offered_every_yaw_then_off_its_middle(fresh: Session) -> None:
    from nlrp_repl.robot.grasping import SIDE_SHIFT_M, grasp_poses

    controller = fresh.robot.controller
    poses = grasp_poses(controller, "Cup")
    seen = controller.located["Cup"]
    centred, beside = poses[:6], poses[6:]
    assert len(poses) == 18 and len({round(p.yaw_rad, 3) for p in centred}) == 6
    assert all(np.allclose(p.position[:2], seen.center[:2]) for p in centred)
    for p in beside:  # 1 cm off the middle, along the fingers' width, not across the fingers
        offset = p.position[:2] - seen.center[:2]
        closing = np.array([-math.sin(p.yaw_rad), math.cos(p.yaw_rad)])  # the fingers close along the TCP's y
        assert np.linalg.norm(offset) == pytest.approx(SIDE_SHIFT_M) and abs(offset @ closing) < 1e-6
    reply = fresh.handle("grab the cup")
    assert reply.status == "done" and fresh.world()["holding"] == "Cup"


def test_the_hand_changes_only_through_its_methods_and_a_supposed_load_is_undone() -> None:
    from nlrp_repl.robot.hand import Hand, HandState

    hand = Hand()
    assert hand.holding is None and hand.state == HandState()
    hand.grasped("Cup", 0.05)
    assert (hand.holding, hand.grasp_offset_m) == ("Cup", 0.05)
    saved = hand.state
    with pytest.raises(RuntimeError), hand.supposing("Book", 0.02):  # a planner that refuses mid-way
        assert (hand.holding, hand.grasp_offset_m) == ("Book", 0.02)
        raise RuntimeError
    assert hand.state == saved
    hand.released()
    assert hand.state == HandState()
    hand.restored(saved)
    assert hand.holding == "Cup"
    with pytest.raises(AttributeError):
        hand.holding = "Book"  # type: ignore[misc]  # read-only: one owner


def test_a_grab_holds_the_object_as_its_plan_said_and_undo_gives_the_hand_back(fresh: Session) -> None:
    from nlrp_repl.robot import grasping

    robot = fresh.robot
    plan = robot.plan(SDC("Grab", "task", object="Bottle"))
    offset = grasping.grasp_offset_of(plan)
    assert robot.hand.holding is None  # planning changes nothing
    assert robot.execute(plan).status == "done"
    assert robot.hand.state.holding == "Bottle" and robot.hand.grasp_offset_m == pytest.approx(offset)
    before = robot.checkpoint()
    assert fresh.handle("put it on the table").status == "done" and robot.holding is None
    robot.restore(before)
    assert robot.holding == "Bottle" and robot.hand.grasp_offset_m == pytest.approx(offset)
