"""Perception with the real parts: pybullet renders, the trained network segments (its ONNX export, in
OpenCV's DNN module), OpenCV locates, the controller grasps from what was seen.  Training (torch) is the
`train` extra: its tests skip without it; nothing else here needs torch."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from nlrp_repl.commands import CommandResult
from nlrp_repl.engine import Session
from nlrp_repl.errors import NlrpError, UsageError
from nlrp_repl.perception import Perception
from nlrp_repl.perception.dataset import Randomiser
from nlrp_repl.perception.locate import heights
from nlrp_repl.perception.runtime import best_of
from nlrp_repl.perception.segmenters import CHECKPOINT, MODEL, NetSegmenter, OracleSegmenter
from nlrp_repl.robot import placing
from nlrp_repl.robot.cameras import render
from nlrp_repl.robot.sim import Sim
from nlrp_repl.scene import available, load_scene

SCENE_OBJECTS = ("TeddyBear", "Bottle", "Cup", "Book", "Scissors", "Box")


@pytest.fixture(scope="module")
def randomiser() -> Randomiser:
    r = Randomiser(load_scene("tabletop"), seed=424242, hand_share=0.0)  # a seed training never used; bird view
    yield r
    r.close()


def visible(example, randomiser: Randomiser) -> list[str]:
    """The objects in full view: the oracle finds them whole (not cut off, not partly behind the arm)."""
    seen = Perception(randomiser.oracle).look(example.frame)
    return [k for k in randomiser.keys if any(d.graspable for d in seen.of(k))]


@pytest.mark.parametrize("backend", ["oracle", "net"])
def test_a_rendered_scene_gives_the_objects_at_their_places(randomiser: Randomiser, backend: str) -> None:
    perception = Perception(NetSegmenter() if backend == "net" else randomiser.oracle)
    tolerance, median = (0.01, 0.005) if backend == "oracle" else (0.04, 0.01)
    errors = []
    for example in randomiser.examples(4):
        seen = perception.look(example.frame)
        for key in visible(example, randomiser):
            mine = seen.of(key)
            assert mine, f"{backend} did not find the {key}; found {[d.key for d in seen.detections]}"
            true = randomiser.sim.footprint(key).center[:2]
            mine.sort(key=lambda d: float(np.linalg.norm(d.center[:2] - true)))  # a stray speck is no object
            errors.append(float(np.linalg.norm(mine[0].center[:2] - true)))
            assert errors[-1] < tolerance, (key, mine[0].center, true)
    assert len(errors) >= 12 and float(np.median(errors)) < median, errors


def test_the_shipped_model_is_small_and_has_its_card() -> None:
    from nlrp_repl.perception.regions import path_beside

    assert MODEL.stat().st_size <= 2 * 1024 * 1024 and CHECKPOINT.stat().st_size <= 1024 * 1024
    assert path_beside(MODEL).stat().st_size <= 512 * 1024
    card = NetSegmenter().card
    assert set(SCENE_OBJECTS) <= set(card["classes"]) and card["seed"] == 0 and card["inputs"] == "rgb+height"
    assert all(0.0 <= v <= 1.0 for v in card["iou"].values()) and len(card["class_weights"]) == len(card["classes"])
    text = MODEL.with_suffix(".md").read_text(encoding="utf-8")
    assert text.startswith("# Segmenter card") and "segmenter.onnx" in text


@pytest.mark.parametrize("scene", available())
def test_the_net_knows_every_kind_of_every_scene_and_finds_them_as_laid_out(scene: str, base_lexicon) -> None:
    """One class list across all scenes (a scene whose kinds the net lacks needs it trained again); each object
    the bird's-eye camera sees whole is found where it is, and one named for its colour ("RedBlock") is seen
    in that colour, as grounding reads it from the mask's pixels ("the red block")."""
    from nlrp_repl.grounding import colour_name
    from nlrp_repl.robot.containers import is_round

    spec = load_scene(scene)
    kinds = {k: e.get("kind") for k, e in base_lexicon.category("objects").items()}
    net = NetSegmenter()
    kind = {o.key: o.of for o in spec.objects}
    assert set(kind.values()) <= set(net.classes), f"the net lacks kinds of scene {scene}: nlrp train-segmenter"
    colours = base_lexicon.category("attributes")
    sim = Sim(spec)
    try:
        frame = render(sim, spec.cameras["bird"])
        oracle = OracleSegmenter({k: sim.bodies[k] for k in sim.object_keys()}, sim.robot, kind)
        whole = Perception(oracle).look(frame).detections
        seen = Perception(net).look(frame)
        checked = []
        for key in sim.object_keys():
            true = sim.footprint(key).center[:2]
            if not any(
                d.graspable and d.key == kind[key] and np.linalg.norm(d.center[:2] - true) < 0.01 for d in whole
            ):
                continue  # the arm hides it, or it is cut off
            mine = min(seen.of(kind[key]), key=lambda d: float(np.linalg.norm(d.center[:2] - true)), default=None)
            assert mine is not None and np.linalg.norm(mine.center[:2] - true) < 0.02, (key, mine, true)
            said = key.removesuffix(kind[key])
            if key != kind[key] and said in colours:
                assert colour_name(frame.rgb[mine.pixels].mean(axis=0), base_lexicon) == said, key
            if kinds.get(kind[key]) == "container":  # packed from a corner (a box) or round its middle (a bowl)
                assert is_round(mine) == is_round(sim.footprint(key)), (key, mine.fill, sim.fill[key])
            checked.append(key)
        assert len(checked) >= 3, checked
    finally:
        sim.close()


def test_the_prior_correction_takes_the_class_weights_back_out() -> None:
    scores = np.zeros((3, 1, 2), dtype=np.float32)
    scores[1, 0, 0] = scores[2, 0, 0] = 1.0  # a tie between classes 1 and 2 at the first pixel
    labels, probability = best_of(scores)
    assert labels.tolist() == [[1, 0]] and np.allclose(probability, [[np.e / (1 + 2 * np.e), 1 / 3]])
    labels, _ = best_of(scores, [1.0, 1.0, 2.0])  # class 2 was weighted up in training: the tie goes to 1
    assert labels.tolist() == [[1, 0]]
    labels, _ = best_of(scores, [1.0, 2.0, 1.0])
    assert labels.tolist() == [[2, 0]]


def test_the_onnx_model_gives_what_the_torch_checkpoint_gives(randomiser: Randomiser) -> None:
    pytest.importorskip("torch", reason="the train extra (torch) is not installed")
    from nlrp_repl.perception import net as torch_net

    model, card = torch_net.load(CHECKPOINT)
    onnx = NetSegmenter(whole=False)  # the net alone (the region classifier runs after it, in numpy)
    assert onnx.card["classes"] == card["classes"] and onnx.card["class_weights"] == card["class_weights"]
    for example in randomiser.examples(2):
        h = heights(example.frame)
        difference = onnx.net.scores(example.frame.rgb, h) - torch_net.scores(model, example.frame.rgb, h)
        assert np.abs(difference).max() < 1e-3
        labels, probability = onnx.net.predict(example.frame.rgb, h)
        torch_labels, torch_probability = torch_net.predict(model, example.frame.rgb, h, card["class_weights"])
        assert (labels != torch_labels).sum() <= 10 and np.abs(probability - torch_probability).max() < 1e-3
    odd = np.zeros((97, 131, 3), dtype=np.uint8)  # any image size, as in torch
    assert onnx.net.scores(odd, np.zeros((97, 131))).shape == (len(card["classes"]), 97, 131)


def test_a_missing_or_foreign_model_is_a_clear_message(tmp_path: Path) -> None:
    with pytest.raises(NlrpError, match=r"no trained segmenter at .*nope\.onnx: train one with 'nlrp train-segmenter'"):
        NetSegmenter(tmp_path / "nope.onnx")
    junk = tmp_path / "junk.onnx"
    junk.write_bytes(b"not a model")
    with pytest.raises(NlrpError, match=r"junk\.onnx has no card beside it \(junk\.json, with its classes\)"):
        NetSegmenter(junk)
    card = json.loads(MODEL.with_suffix(".json").read_text(encoding="utf-8"))
    (tmp_path / "junk.json").write_text(json.dumps(card), encoding="utf-8")
    with pytest.raises(NlrpError, match=r"junk\.onnx is not a segmenter model for this version \("):
        NetSegmenter(junk)
    model = tmp_path / "model.onnx"
    model.write_bytes(MODEL.read_bytes())
    n = len(card["classes"])
    fewer = {**card, "classes": card["classes"][:-1], "class_weights": None}
    cases = [
        (fewer, f"gives {n} class scores, its card names {n - 1}"),
        ({**card, "class_weights": [1.0, 0.0]}, f"class_weights are not {n} positive numbers"),
        ([1, 2], "lists no classes"),
    ]
    for bad, why in cases:
        (tmp_path / "model.json").write_text(json.dumps(bad), encoding="utf-8")
        with pytest.raises(NlrpError, match=rf"model\.onnx is not a segmenter model for this version \(.*{why}"):
            NetSegmenter(model)
    with pytest.raises(NlrpError, match=r"segmenter\.pt is a torch checkpoint; nlrp runs the ONNX file beside it"):
        NetSegmenter(CHECKPOINT)


def test_judging_regions_whole_sees_the_objects_better_than_the_net_alone() -> None:
    """Over fresh scenes of three looks (distractors of the objects' colours among them), the region classifier
    beside the shipped net raises the mean IoU of the object classes, and lowers none of them by much."""
    from nlrp_repl.perception.dataset import iou_per_class
    from nlrp_repl.perception.locate import on_the_table

    alone, whole = NetSegmenter(whole=False), NetSegmenter()
    assert whole.regions is not None, "the shipped net has its region classifier beside it"
    figures = {}
    for i, scene in enumerate(("tabletop", "blocks", "two_cups")):
        spec = load_scene(scene)
        judged = whole.seeing(sorted({o.of for o in spec.objects}))
        r = Randomiser(spec, seed=777 + i, classes=whole.classes, hand_share=0.0)
        try:
            truth, a, b = [], [], []
            for example in r.examples(8):
                truth.append(example.labels)
                a.append(on_the_table(example.frame, alone.segment(example.frame)[0], whole.classes))
                b.append(judged.segment(example.frame)[0])
        finally:
            r.close()
        n = len(whole.classes)
        before, after = (iou_per_class(np.stack(x), np.stack(truth), n) for x in (a, b))
        figures |= {
            f"{scene} {whole.classes[c]}": (before[c], after[c]) for c in range(2, n) if (np.stack(truth) == c).any()
        }
    gains = [after - before for before, after in figures.values()]
    assert float(np.mean(gains)) > 0.05 and min(gains) > -0.06, {
        k: (round(a, 3), round(b, 3)) for k, (a, b) in figures.items()
    }


def test_the_world_says_what_exists_a_kind_not_in_the_scene_is_never_seen(randomiser: Randomiser) -> None:
    net = NetSegmenter().seeing(["Cup", "Bottle"])
    for example in randomiser.examples(2):
        labels, probability = net.segment(example.frame)
        assert set(np.unique(labels)) <= {0, 1, net.classes.index("Cup"), net.classes.index("Bottle")}
        assert labels.shape == probability.shape and probability.min() >= 0.0 and probability.max() <= 1.0


def test_regions_grow_only_into_raised_pixels_the_net_called_background() -> None:
    from nlrp_repl.perception.regions import grow, regions

    labels = np.zeros((6, 8), dtype=np.int64)
    labels[2:4, 2:4] = 3
    labels[0, 7] = 5  # a speck: too small to judge
    height = np.zeros((6, 8))
    height[1:5, 1:6] = 0.03  # the object is a pixel wider all round, and one more to the right
    grown = grow(labels, height, steps=2)
    assert (grown[1:5, 1:6] == 3).all() and (grown[height == 0] == labels[height == 0]).all()
    assert [(r.c, int(r.mask.sum()), r.box) for r in regions(labels)] == [(3, 4, (slice(1, 5), slice(1, 5)))]


def test_a_region_classifier_for_other_classes_is_a_clear_message(tmp_path: Path) -> None:
    from nlrp_repl.perception import regions

    model = tmp_path / "model.onnx"
    model.write_bytes(MODEL.read_bytes())
    (tmp_path / "model.json").write_text(MODEL.with_suffix(".json").read_text(encoding="utf-8"), encoding="utf-8")
    shipped = json.loads(regions.path_beside(MODEL).read_text(encoding="utf-8"))
    for bad, why in [
        ({**shipped, "classes": ["background", "_robot", "Cup"]}, "it was trained for the classes"),
        ({**shipped, "mean": [0.0]}, "its layers do not fit"),
        ({"classes": shipped["classes"]}, "mean"),
    ]:
        regions.path_beside(model).write_text(json.dumps(bad), encoding="utf-8")
        with pytest.raises(
            NlrpError, match=rf"model\.regions\.json is not a region classifier for model\.onnx \(.*{why}"
        ):
            NetSegmenter(model)
    assert NetSegmenter(model, whole=False).regions is None  # the net alone never reads it


def test_a_grasp_from_the_nets_mask_lifts_the_object(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="net")
    try:
        before = session.world()["objects"]["Bottle"]["position"][2]
        reply = session.handle("pick up the bottle")
        assert reply.status == "done", reply.reason
        world = session.world()
        assert world["holding"] == "Bottle" and world["objects"]["Bottle"]["position"][2] > before + 0.05
    finally:
        session.close()


def test_an_object_out_of_sight_gets_a_clear_answer(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="oracle")
    try:
        session.robot.sim.move_object("Cup", (1.6, 0.0), 0.0)  # beyond the table, out of both cameras' view
        q0 = session.robot.sim.arm_q()
        reply = session.handle("pick up the cup")
        assert reply.status == "refused"
        assert "cannot see the Cup" in (reply.reason or "") and "Bottle" in (reply.reason or "")
        assert session.world()["holding"] is None
        # it moved to look from the viewing pose; refused, the world went back as it was
        assert np.allclose(session.robot.sim.arm_q(), q0, atol=1e-6) and not session.undo()
    finally:
        session.close()


def test_places_come_from_what_the_cameras_see(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="net")
    try:
        controller = session.robot.controller
        eyes = session.workspace.eyes
        assert controller.sight is eyes  # plugged in: no place is read from the simulator
        seen = eyes.survey("Box")
        truth = session.robot.sim.footprint("Box")
        assert np.linalg.norm(seen["Box"].center[:2] - truth.center[:2]) < 0.01
        assert abs(seen["Box"].wide_m - truth.wide_m) < 0.02
        # what the plan does follows what is seen: a box seen 4 cm further left is put into 4 cm further left
        # (at one of the spots the controller offers in the box as seen, none of those in the box as it is)
        shifted = dataclasses.replace(seen["Box"], center=seen["Box"].center + np.array([0.0, 0.04, 0.0]))
        spots_as_is = placing.spots_inside(controller, "Box")
        controller.sight = SimpleNamespace(locate=eyes.locate, survey=lambda place=None: {**seen, "Box": shifted})
        reply = session.handle("put the cup in the box")
        assert reply.status == "done", reply.reason
        cup = session.robot.sim.footprint("Cup").center[:2]
        spots_as_seen = placing.spots_inside(controller, "Box")
        off_seen = min(float(np.linalg.norm(cup - p)) for p in spots_as_seen)
        off_as_is = min(float(np.linalg.norm(cup - p)) for p in spots_as_is)
        assert off_seen < 0.01 and off_as_is > off_seen + 0.003, (off_seen, off_as_is)
    finally:
        session.close()


def test_a_place_is_put_where_the_net_sees_it(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="net")
    try:
        reply = session.handle("put the teddy bear in the box then put the scissors next to the book")
        assert reply.status == "done", reply.reason
        sim = session.robot.sim
        box, teddy = sim.footprint("Box"), sim.footprint("TeddyBear")
        assert box.holds(teddy.center) and teddy.bottom_m < box.top_m
        book, scissors = sim.footprint("Book"), sim.footprint("Scissors")
        assert not book.holds(scissors.center, 0.01)  # beside it, not on it,
        assert np.linalg.norm(scissors.center[:2] - book.center[:2]) < 0.2  # and near (half of each + 3 cm)
    finally:
        session.close()


def test_a_place_after_a_grab_of_its_own_is_looked_for_with_the_object_in_hand(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="net")
    try:
        assert session.handle("grab the scissors").status == "done"
        reply = session.handle("put them next to the book")  # the arm over the scissors hides the book
        assert reply.status == "done", reply.reason
        book, scissors = (session.robot.sim.footprint(k) for k in ("Book", "Scissors"))
        assert not book.holds(scissors.center, 0.01) and np.linalg.norm(scissors.center[:2] - book.center[:2]) < 0.2
    finally:
        session.close()


def test_a_place_out_of_sight_gets_a_clear_answer(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="oracle")
    try:
        session.robot.sim.move_object("Book", (1.6, 0.3), 0.0)  # beyond the table, out of both cameras' view
        reply = session.handle("put the cup on the book")
        assert reply.status == "refused"
        assert "cannot see the Book" in (reply.reason or "") and "Bottle" in (reply.reason or "")
        assert session.world()["holding"] is None and not session.undo()
    finally:
        session.close()


def test_objects_and_perception_commands(tmp_path: Path) -> None:
    session = Session(tmp_path, perception="oracle")
    try:
        result: CommandResult = session.registry.run(":objects")
        assert {row[0] for row in result.table} == set(SCENE_OBJECTS)
        assert "oracle perception, bird camera" in result.lines[0]
        assert "net" in session.registry.run(":perception net").lines[0]
        assert session.workspace.eyes.perception.name == "net"
        with pytest.raises(UsageError, match=r"unknown perception backend 'maskrcnn'; valid: net, oracle"):
            session.registry.run(":perception maskrcnn")
        with pytest.raises(UsageError, match=r"no camera 'side'; cameras: hand, bird"):
            session.registry.run(":objects side")
    finally:
        session.close()


def test_snapshots_include_the_annotated_view(tmp_path: Path) -> None:
    session = Session(tmp_path / "lex", snapshots=tmp_path / "shots", perception="oracle")
    try:
        reply = session.handle("pick up the cup")
        assert reply.status == "done"
        names = sorted(Path(p).name for p in reply.snapshots)
        assert names == ["0001-bird.png", "0001-hand.png", "0001-seen.png"]
        assert (tmp_path / "shots" / "0001-seen.png").read_bytes().startswith(b"\x89PNG")
    finally:
        session.close()


def test_training_data_shares_one_class_list_across_scenes_and_views() -> None:
    pytest.importorskip("torch", reason="the train extra (torch) is not installed")
    from nlrp_repl.perception.train import render_set

    images, height, labels, classes = render_set(["tabletop", "two_cups"], 4, seed=77, progress=lambda n: None)
    assert classes == ["background", "_robot", *SCENE_OBJECTS]  # two_cups adds no kind of its own
    assert images.shape == (4, 240, 320, 3) and labels.shape == height.shape == (4, 240, 320)
    bottle = labels == classes.index("Bottle")
    assert 0.1 < float(np.median(height[bottle])) < 0.17 and abs(float(np.median(height[labels == 0]))) < 0.003
    cup = classes.index("Cup")
    assert all((lab == cup).sum() > 40 for lab in labels)  # the red cup, and in two_cups both cups, are "Cup"
    hand = Randomiser(load_scene("two_cups"), seed=5, classes=classes, hand_share=1.0)
    try:
        example = hand.example()
        assert example.frame.camera_to_base[2, 3] > 0.3  # the hand camera, high over the table
        assert (example.labels == cup).sum() > 100 and (example.labels == classes.index("_robot")).any()
    finally:
        hand.close()


def test_training_sees_every_scene_that_looks_different_and_small_objects_as_often_as_big_ones() -> None:
    pytest.importorskip("torch", reason="the train extra (torch) is not installed")
    from nlrp_repl.perception.train import OBJECT_CROPS, TRAINING_SCENES, Rendered, crops, looks

    assert TRAINING_SCENES[0] == "tabletop" and "heavy" not in TRAINING_SCENES  # it looks like the tabletop
    assert all(any(looks(load_scene(s)) == looks(load_scene(t)) for t in TRAINING_SCENES) for s in available())
    labels = np.zeros((4, 240, 320), dtype=np.uint8)
    labels[:, 230:238, 310:318] = 2  # a 4 cm block from the bird's-eye camera, in a corner: 64 pixels of 76 800
    labels[:, :, :40] = 1  # and some of the arm
    data = Rendered(np.zeros((4, 240, 320, 3), np.uint8), np.zeros((4, 240, 320), np.float16), labels, ["a", "b", "c"])
    rng = np.random.default_rng(0)
    _, _, seen = crops(data, rng.integers(0, 4, 400), rng)
    with_block = float(np.mean([(crop == 2).any() for crop in seen]))
    # a crop anywhere holds some of it 0.4 % of the time; a crop centred on an object class, on the block half the time
    assert seen.dtype == np.int64 and seen.shape == (400, 96, 128) and with_block > OBJECT_CROPS / 3, with_block


@pytest.mark.slow
def test_training_is_reproducible_from_its_seed(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch", reason="the train extra (torch) is not installed")
    from nlrp_repl.perception.train import train

    cards = [train(images=8, epochs=1, seed=3, out=tmp_path / f"{n}.pt", validation=2) for n in (1, 2)]
    assert json.dumps(cards[0]["iou"]) == json.dumps(cards[1]["iou"])  # NaN where 2 images lack a class
    a, b = (torch.load(tmp_path / f"{n}.pt", weights_only=True)["state"] for n in (1, 2))
    assert all(torch.equal(a[k], b[k]) for k in a)


@pytest.mark.slow
def test_train_segmenter_command_prints_the_iou_table(tmp_path: Path) -> None:
    out = tmp_path / "seg.pt"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "nlrp_repl",
            "train-segmenter",
            "--images",
            "4",
            "--validation",
            "2",
            "--epochs",
            "1",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert "per-class IoU" in done.stdout and "TeddyBear" in done.stdout
    assert out.exists() and out.with_suffix(".md").exists()
    trained = NetSegmenter(out.with_suffix(".onnx"))  # the ONNX file and its card, written at the end
    kinds = {o.of for scene in available() for o in load_scene(scene).objects}  # by default, every scene's
    assert trained.classes[:8] == ["background", "_robot", *SCENE_OBJECTS] and kinds <= set(trained.classes)
    assert trained.card["epochs"] == 1
    assert (trained.regions is None) == (trained.card["regions"]["held_out_right"] is None)  # none from too few
    scene = Randomiser(load_scene("tabletop"), seed=9)
    try:
        assert trained.segment(scene.example().frame)[0].shape == (240, 320)
    finally:
        scene.close()


def nlrp_without(tmp_path: Path, module: str, *args: str) -> subprocess.CompletedProcess[str]:
    """nlrp ARGS in a process where `import MODULE` fails, as where only the default set is installed."""
    env = {**os.environ, "NLRP_HOME": str(tmp_path / "home")}
    code = f"import sys; sys.modules[{module!r}] = None; from nlrp_repl.cli import main; sys.exit(main({list(args)!r}))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)


def test_nlrp_run_with_net_perception_works_where_torch_cannot_be_imported(tmp_path: Path) -> None:
    done = nlrp_without(tmp_path, "torch", "run", "--json", "--perception", "net", "pick up the cup")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["steps"][0]["status"] == "done" and result["world"]["holding"] == "Cup"


@pytest.mark.parametrize("missing", ["torch", "onnx"])
def test_train_segmenter_without_the_extra_says_how_to_get_it(tmp_path: Path, missing: str) -> None:
    done = nlrp_without(tmp_path, missing, "train-segmenter", "--images", "4", "--out", str(tmp_path / "x.pt"))
    assert done.returncode == 1 and not (tmp_path / "x.pt").exists()
    assert f"training the segmenter needs torch and onnx, the optional extra 'train' ({missing} is not installed)" in (
        done.stderr
    )
    assert "./dev test" in done.stderr and 'pip install "nlrp_repl[train]"' in done.stderr


@pytest.mark.parametrize("option", ["--epochs", "--images", "--validation"])
def test_train_segmenter_refuses_a_count_below_one(tmp_path: Path, option: str) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "nlrp_repl", "train-segmenter", option, "0", "--out", str(tmp_path / "x.pt")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and not (tmp_path / "x.pt").exists()
    assert f"argument {option}: '0' is not a whole number of at least 1" in done.stderr


@pytest.mark.slow
def test_run_parse_replay_and_the_console_never_import_torch(tmp_path: Path) -> None:
    transcript = tmp_path / "t.nlrp"
    transcript.write_text("scene: tabletop\n\n> pick up the cup\n  status: done\n  holding: Cup\n", encoding="utf-8")
    code = (
        "import sys; from nlrp_repl.cli import main; import nlrp_repl.shell;"
        f"codes = [main(['run', '--perception', 'net', 'what do you see?', 'grab the bottle']),"
        f" main(['parse', 'grab the cup']), main(['replay', {str(transcript)!r}])];"
        "print(codes, sorted(m for m in sys.modules if m.split('.')[0] in ('torch', 'onnx')))"
    )
    env = {**os.environ, "NLRP_HOME": str(tmp_path / "home")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[0, 0, 0] []", done.stdout[-2000:]


def test_training_data_puts_small_things_on_and_in_others() -> None:
    """A block dropped onto a block stands on it, into a bowl on its floor, onto bare table on the table; the
    randomiser leaves some small objects raised so (the net learns them at every height)."""
    sim = Sim(load_scene("blocks"))
    try:
        red, bowl = sim.footprint("RedBlock"), sim.footprint("WhiteBowl")
        sim.drop_onto("BlueBlock", (float(red.center[0]), float(red.center[1])), 10.0)
        assert sim.footprint("BlueBlock").bottom_m == pytest.approx(red.top_m, abs=0.002)
        sim.drop_onto("GreenBlock", (float(bowl.center[0]), float(bowl.center[1])), 0.0)
        inside = sim.footprint("GreenBlock").bottom_m
        assert bowl.bottom_m < inside < bowl.bottom_m + 0.02 < bowl.top_m
        centres = [sim.footprint(k).center[:2] for k in sim.object_keys() if k != "GreenBlock"]
        bare = next(
            (x, y)
            for x in (0.3, 0.5, 0.7)
            for y in (-0.4, 0.0, 0.4)
            if min(np.hypot(*(c - (x, y))) for c in centres) > 0.15
        )
        sim.drop_onto("GreenBlock", bare, 0.0)
        assert sim.footprint("GreenBlock").bottom_m == pytest.approx(0.0, abs=0.002)
    finally:
        sim.close()
    randomiser = Randomiser(load_scene("blocks"), seed=11, hand_share=0.0, raised_share=0.25)
    try:
        raised = 0
        for _ in range(4):
            randomiser.example()
            raised += sum(randomiser.sim.footprint(k).bottom_m > 0.01 for k in randomiser.keys)
        assert raised >= 2
    finally:
        randomiser.close()
