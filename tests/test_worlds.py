"""More worlds (issue 15): the blocks scene and the kitchen — files, words, bowls, stacks, the drawer."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nlrp_repl.domain import SDC, Footprint
from nlrp_repl.errors import SceneError, Unreachable
from nlrp_repl.lexicon import Lexicon
from nlrp_repl.nlu import Parser
from nlrp_repl.robot import Robot, containers, stacking
from nlrp_repl.scene import load_scene

BLOCKS = ("RedBlock", "GreenBlock", "BlueBlock", "YellowBlock", "OrangeBlock", "PurpleBlock")
BOWLS = ("PinkBowl", "WhiteBowl", "CyanBowl")


def test_the_blocks_scene_has_six_cubes_and_three_bowls_of_the_project_s_own_model() -> None:
    scene = load_scene("blocks")
    assert tuple(o.key for o in scene.objects) == (*BLOCKS, *BOWLS)
    for key in BLOCKS:
        block = scene.object(key)
        assert (block.of, block.shape, block.size) == ("Block", "box", (0.04, 0.04, 0.04))
    for key in BOWLS:
        bowl = scene.object(key)
        assert bowl.of == "Bowl" and bowl.fixed
        assert bowl.urdf is not None and Path(bowl.urdf).is_absolute() and Path(bowl.urdf).is_file()


def test_a_mesh_that_is_neither_beside_the_scene_nor_in_pybullet_data_is_named_with_the_scene_s_models(
    tmp_path: Path,
) -> None:
    text = load_scene("blocks").path.read_text().replace('urdf = "models/bowl.urdf"', 'urdf = "models/bowel.urdf"', 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(SceneError) as err:
        load_scene(bad)
    message = str(err.value)
    assert "objects[6] (PinkBowl).urdf: no file 'models/bowel.urdf' beside the scene" in message
    assert "pybullet_data" in message


def test_the_blocks_stand_apart_on_the_table_nominal_and_jittered(base_lexicon: Lexicon) -> None:
    for jitter in (None, 7):
        robot = Robot("blocks", base_lexicon, jitter)
        try:
            robot.sim.step(120)
            world = robot.world()["objects"]
            for key in (*BLOCKS, *BOWLS):
                assert world[key]["on"] == "Table" and world[key]["in"] is None, (jitter, key, world[key])
                assert world[key]["next_to"] == [], (jitter, key, world[key])
        finally:
            robot.close()


# -- the words: colours of places, towers, "orange" the colour ------------------------------------------


def _clauses(parser: Parser, text: str) -> list[tuple[object, ...]]:
    result = parser.parse(text).result
    assert result.kind == "command", (text, result.kind, result.reason)
    return [(c.event, c.object, c.attributes, c.relation, c.place, c.place_attributes) for c in result.clauses]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("put it in the pink bowl", [("Place", None, (), "In", "Bowl", ("Pink",))]),
        ("stack the blue block on the red block", [("Place", "Block", ("Blue",), "On", "Block", ("Red",))]),
        ("put the green block on top of the blue one", [("Place", "Block", ("Green",), "On", "Block", ("Blue",))]),
        ("put the orange block in the cyan bowl", [("Place", "Block", ("Orange",), "In", "Bowl", ("Cyan",))]),
        ("put the cup in the box", [("Place", "Cup", (), "In", "Box", ())]),
    ],
)
def test_the_words_before_a_place_s_noun_tell_which_one_it_is(parser: Parser, text: str, expected: list) -> None:
    assert _clauses(parser, text) == expected


@pytest.mark.parametrize(
    "text",
    [
        "build a tower of the red, green and blue blocks",
        "stack the red, green and blue blocks",
        "stack the red block, the green block and the blue block",
        "put the red, green and blue blocks on top of each other",
        "make a stack of the red, green and blue blocks",
    ],
)
def test_a_tower_is_one_place_per_block_each_on_the_one_before(parser: Parser, text: str) -> None:
    assert _clauses(parser, text) == [
        ("Place", "Block", ("Green",), "On", "Block", ("Red",)),
        ("Place", "Block", ("Blue",), "On", "Block", ("Green",)),
    ]


def test_a_tower_of_one_or_a_prohibited_one_is_not_carried_out(parser: Parser) -> None:
    one = parser.parse("build a tower of the red block").result
    assert one.kind == "not_understood" and "at least two pieces" in (one.reason or "")
    assert parser.parse("don't stack the red, green and blue blocks").result.kind == "negated"
    assert parser.parse("stack the red block").result.kind == "not_understood"  # where to?


def test_orange_before_a_noun_is_its_colour_and_alone_the_fruit(parser: Parser) -> None:
    assert _clauses(parser, "pick up the orange block") == [("Grab", "Block", ("Orange",), None, None, ())]
    assert _clauses(parser, "pick up the orange") == [("Grab", "Orange", (), None, None, ())]
    assert _clauses(parser, "build a tower of the orange, red and blue blocks")[0][2:] == (
        ("Red",),
        "On",
        "Block",
        ("Orange",),
    )


# -- bowls and stacks, planned --------------------------------------------------------------------------


def _round(center: tuple[float, float], across_m: float) -> Footprint:
    return Footprint(np.array([*center, 0.03]), 0.0, across_m, across_m, 0.0, 0.06)


def test_a_bowl_takes_its_first_thing_in_the_middle_and_the_next_away_from_what_is_in_it() -> None:
    bowl = _round((0.5, -0.3), 0.26)
    first = containers.spots_in_round(bowl, [])
    assert np.allclose(first[0], [0.5, -0.3])
    outer = containers.ring(np.array([0.5, -0.3]), containers.RING_SHARE * 0.13)
    assert len(outer) >= 5  # with the middle, room for the six blocks
    ring = first[1 : 1 + len(outer)]
    assert all(abs(float(np.linalg.norm(p - first[0])) - containers.RING_SHARE * 0.13) < 1e-9 for p in ring)
    gaps = [float(np.linalg.norm(a - b)) for i, a in enumerate(ring) for b in ring[i + 1 :]]
    assert min(gaps) >= containers.SPOT_GAP_M - 1e-9
    second = containers.spots_in_round(bowl, [np.array([0.5, -0.3])])[0]
    assert float(np.linalg.norm(second - np.array([0.5, -0.3]))) > 0.05
    with pytest.raises(Unreachable, match="nowhere sensible"):
        containers.spots_in_round(_round((math.nan, 0.0), 0.2), [])


def test_a_full_bowl_still_offers_spare_spots_after_its_ring() -> None:
    """Five blocks in (the middle and four of the ring's spots, each a few mm off): spots between the ring's and a
    little wider come after every spot of the middle and the two rings, and none lies on a block already in."""
    center = np.array([0.5, -0.3])
    bowl = _round((0.5, -0.3), 0.26)
    main = 1 + len(containers.ring(center, containers.RING_SHARE * 0.13))
    main += len(containers.ring(center, containers.INNER_RING_SHARE * 0.13))
    inside = [p + np.array([0.004, -0.003]) for p in containers.spots_in_round(bowl, [])[:5]]
    spots = containers.spots_in_round(bowl, inside)
    spare = spots[main:]
    assert len(spare) >= 10  # five between the ring's, and a wider ring
    radii = {round(float(np.linalg.norm(p - center)), 3) for p in spare}
    assert radii == {round(containers.RING_SHARE * 0.13, 3), round(containers.WIDER_RING_SHARE * 0.13, 3)}
    rings = {round(float(np.linalg.norm(p - center)), 3) for p in spots[1:main]}
    assert round(containers.WIDER_RING_SHARE * 0.13, 3) not in rings  # the wider ring only after all the others
    assert all(min(float(np.linalg.norm(p - q)) for q in inside) > 0.02 for p in spare[:5])  # between, not on


def test_letting_go_opens_the_fingers_a_little_past_what_they_hold() -> None:
    assert containers.release_opening_m(0.04) == pytest.approx(0.06)
    assert containers.release_opening_m(0.07) == pytest.approx(0.08)  # never past the full opening
    assert containers.release_opening_m(math.nan) == pytest.approx(0.08)
    assert containers.release_opening_m(-1.0) == pytest.approx(0.08)


def test_a_block_seen_on_a_stack_keeps_its_own_height() -> None:
    scene = load_scene("blocks")
    on_two = Footprint(np.array([0.5, 0.0, 0.06]), 0.0, 0.04, 0.04, 0.0, 0.12)  # from above: the table its bottom
    assert stacking.own_extent(scene, "RedBlock", on_two).bottom_m == pytest.approx(0.08)
    alone = Footprint(np.array([0.5, 0.0, 0.02]), 0.0, 0.04, 0.04, 0.0, 0.041)
    assert stacking.own_extent(scene, "RedBlock", alone) == alone
    assert stacking.own_extent(scene, "PinkBowl", on_two) == on_two  # a mesh: no height declared


@pytest.fixture(scope="module")
def blocks(base_lexicon: Lexicon) -> Robot:
    robot = Robot("blocks", base_lexicon)
    yield robot
    robot.close()


def _stack(robot: Robot, keys: tuple[str, ...]) -> None:
    """Put the blocks one on another over the first, at once (through the Sim facade), and let them settle."""
    sim = robot.sim
    base = sim.footprint(keys[0]).center
    for n, key in enumerate(keys[1:], 1):
        here = sim.footprint(key).center
        sim.shift_object(key, np.array([base[0] - here[0], base[1] - here[1], 0.04 * n + 0.001]))
    sim.step(120)


def test_a_stack_that_would_topple_or_a_block_under_another_is_refused_before_anything_moves(blocks: Robot) -> None:
    blocks.restore(blocks.initial)
    _stack(blocks, ("RedBlock", "BlueBlock", "GreenBlock", "YellowBlock"))
    world = blocks.world()["objects"]
    assert [world[k]["on"] for k in ("BlueBlock", "GreenBlock", "YellowBlock")] == [
        "RedBlock",
        "BlueBlock",
        "GreenBlock",
    ]
    before = blocks.sim.arm_q()
    with pytest.raises(Unreachable, match=r"a stack 20 cm high on a 4 cm base would topple"):
        blocks.plan(SDC("Place", "task", object="OrangeBlock", place="YellowBlock", relation="On"))
    with pytest.raises(
        Unreachable, match="the YellowBlock is on the GreenBlock: put the OrangeBlock on the YellowBlock"
    ):
        blocks.plan(SDC("Place", "task", object="OrangeBlock", place="GreenBlock", relation="On"))
    assert np.allclose(blocks.sim.arm_q(), before) and blocks.holding is None
    assert blocks.plan(SDC("Place", "task", object="OrangeBlock", place="PurpleBlock", relation="On")).segments


# -- the kitchen: a cabinet with a drawer -----------------------------------------------------------------

KITCHEN = ("Drawer", "Plate", "Tray", "Mug", "Block", "Bottle", "Book")


def test_the_kitchen_has_a_cabinet_whose_drawer_slides_towards_the_robot(base_lexicon: Lexicon) -> None:
    scene = load_scene("kitchen")
    assert tuple(o.key for o in scene.objects) == KITCHEN
    assert scene.object("Mug").of == "Cup"
    robot = Robot(scene, base_lexicon)
    try:
        sim = robot.sim
        assert sim.object_joints == {"Drawer": {"drawer_slide": 0}}
        assert sim.joint_travel("Drawer", "drawer_slide") == pytest.approx((0.0, 0.0, 0.18))
        assert np.allclose(sim.joint_axis("Drawer", "drawer_slide"), [-1.0, 0.0, 0.0])  # out towards the robot
        world = robot.world()["objects"]
        assert world["Drawer"]["open"] == 0.0 and "open" not in world["Mug"]
        assert all(world[k]["next_to"] == [] for k in KITCHEN)
        sim.set_joint("Drawer", "drawer_slide", 0.09)
        assert robot.world()["objects"]["Drawer"]["open"] == 0.5
        with pytest.raises(SceneError, match=r"goes from 0 to 0\.18, not to 0\.5"):
            sim.set_joint("Drawer", "drawer_slide", 0.5)
        with pytest.raises(SceneError, match="has no joint 'hinge'; its joints: drawer_slide"):
            sim.joint_travel("Drawer", "hinge")
        with pytest.raises(SceneError, match="the Mug has no joint that moves; objects that do: Drawer"):
            sim.joint_travel("Mug", "drawer_slide")
        assert sim.hits_on_links("Drawer", {"handle"}) == []  # the arm at home touches no part of the cabinet
        with pytest.raises(SceneError, match="the Drawer has no link knob; its links: base, drawer, handle"):
            sim.hits_on_links("Drawer", {"knob"})
    finally:
        robot.close()


def test_only_what_the_hand_may_grasp_must_fit_its_opening(tmp_path: Path) -> None:
    text = load_scene("kitchen").path.read_text()
    wide = tmp_path / "wide.toml"
    wide.write_text(text.replace("radius = 0.09\nheight = 0.015\nfixed = true", "radius = 0.09\nheight = 0.015"))
    with pytest.raises(SceneError, match=r"objects\[1\] \(Plate\)\.radius: a 0\.180 m diameter is wider"):
        load_scene(wide)


@pytest.fixture(scope="module")
def kitchen(base_lexicon: Lexicon) -> Robot:
    robot = Robot("kitchen", base_lexicon)
    yield robot
    robot.close()


def test_a_shut_drawer_takes_nothing_and_gives_nothing_back(kitchen: Robot) -> None:
    kitchen.restore(kitchen.initial)
    before = kitchen.sim.arm_q()
    with pytest.raises(Unreachable, match=r"the Drawer is shut: open it first \('open the drawer'\)"):
        kitchen.plan(SDC("Place", "task", object="Block", place="Drawer", relation="In"))
    with pytest.raises(Unreachable, match="the Drawer is shut: open it first"):
        kitchen.plan(SDC("Grab", "task", object="Mug", place="Drawer", relation="From"))
    with pytest.raises(Unreachable, match="say 'open the drawer' or 'close the drawer'"):
        kitchen.plan(SDC("Push", "task", object="Drawer"))  # "push the drawer"
    kitchen.sim.set_joint("Drawer", "drawer_slide", 0.03)  # a crack: too little for the mug
    with pytest.raises(Unreachable, match=r"open 3 cm, with room for 2 cm: too little for the Mug \(it needs 13 cm\)"):
        kitchen.plan(SDC("Place", "task", object="Mug", place="Drawer", relation="In"))
    assert np.allclose(kitchen.sim.arm_q(), before) and kitchen.holding is None


@pytest.mark.slow
def test_the_drawer_opens_and_closes_by_its_handle_and_carries_what_is_in_it(kitchen: Robot) -> None:
    kitchen.restore(kitchen.initial)
    opened = kitchen.execute(kitchen.plan(SDC("Open", "action", object="Drawer")))
    assert opened.status == "done", opened.reason
    assert kitchen.world()["objects"]["Drawer"]["open"] == pytest.approx(1.0, abs=0.05)
    assert kitchen.plan(SDC("Open", "action", object="Drawer")).summary == "the Drawer is already open"
    put = kitchen.execute(kitchen.plan(SDC("Place", "task", object="Block", place="Drawer", relation="In")))
    assert put.status == "done", put.reason
    assert kitchen.world()["objects"]["Block"]["in"] == "Drawer"
    shut = kitchen.execute(kitchen.plan(SDC("Close", "action", object="Drawer")))
    assert shut.status == "done", shut.reason
    world = kitchen.world()
    assert world["objects"]["Drawer"]["open"] == pytest.approx(0.0, abs=0.05)
    assert world["objects"]["Block"]["in"] == "Drawer" and world["holding"] is None
    assert kitchen.execute(kitchen.plan(SDC("Close", "action", object="Gripper"))).status == "done"  # the gripper
    opened_again = kitchen.execute(kitchen.plan(SDC("Open", "action", object="Drawer")))
    assert opened_again.status == "done", opened_again.reason
    kitchen.restore(kitchen.initial)  # undo and reset put the drawer back too
    assert kitchen.world()["objects"]["Drawer"]["open"] == 0.0


def test_the_console_lists_the_scenes_one_a_line(tmp_path: Path) -> None:
    from nlrp_repl.engine import Session

    session = Session(tmp_path, scene="blocks")
    try:
        lines = session.registry.run(":scene").lines
    finally:
        session.close()
    assert lines[0].startswith("scene: blocks; available")
    listed = {line[2:].split()[0]: line for line in lines[1:]}
    assert set(listed) == {"blocks", "clutter", "heavy", "kitchen", "tabletop", "two_cups"}
    assert listed["blocks"].startswith("* ") and "six coloured 4 cm cubes" in listed["blocks"]
    assert "a cabinet with a drawer" in listed["kitchen"]
