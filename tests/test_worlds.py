"""More worlds (issue 15): the blocks scene — its files, what the lexicon and the eyes make of it."""

from __future__ import annotations

from pathlib import Path

import pytest

from nlrp_repl.errors import SceneError
from nlrp_repl.lexicon import Lexicon
from nlrp_repl.robot import Robot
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
