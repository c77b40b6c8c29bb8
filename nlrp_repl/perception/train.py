"""`nlrp train-segmenter`: render randomised data, train the U-Net, report per-class IoU, save and export it.

The checkpoint (torch) is exported to the ONNX file that nlrp runs.

Reproducible from the seed: the training images come from seed S, the validation images from S + 1
(scenes never seen in training), and torch is seeded with S.  torch and onnx are the optional extra
`train`: without them, importing this module is an NlrpError that says how to install them.
"""

from __future__ import annotations

import importlib.util
import time
from collections.abc import Callable, Sequence
from datetime import date
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from nlrp_repl.errors import NlrpError

try:
    import torch
    from torch import nn

    if importlib.util.find_spec("onnx") is None:  # torch.onnx.export needs it at the end: fail now, not after
        raise ImportError(name="onnx")
except ImportError as exc:
    raise NlrpError(
        f"training the segmenter needs torch and onnx, the optional extra 'train' ({exc.name} is not installed): "
        "in the checkout run './dev test' (or '.venv/bin/pip install -c constraints.txt -e \".[train]\"'); "
        "elsewhere 'pip install \"nlrp_repl[train]\"'. Using nlrp needs neither"
    ) from None

from nlrp_repl.perception.dataset import HAND_SHARE, RAISED_SHARE, Randomiser, iou_per_class
from nlrp_repl.perception.locate import ON_TABLE_M, heights
from nlrp_repl.perception.net import FINE, INPUTS, ONNX_OPSET, WIDTHS, UNet, export_onnx, save, scores, to_input
from nlrp_repl.perception.runtime import best_of
from nlrp_repl.perception.segmenters import ROBOT_CLASS
from nlrp_repl.perception.train_regions import train_regions
from nlrp_repl.scene import Scene, available, load_scene

THREADS = 2
"""torch's threads while training (the machine it is measured on has two cores, shared)."""


def looks(scene: Scene) -> tuple[object, ...]:
    """What a camera sees of a scene file: its table and its objects' kinds, shapes, sizes and colours (not masses)."""
    objects = sorted(
        (o.of, o.shape, o.size, o.radius_m, o.height_m, o.urdf, o.scale, tuple(o.colour)) for o in scene.objects
    )
    return (tuple(scene.table_colour), tuple(objects))


def training_scenes() -> tuple[str, ...]:
    """Every shipped scene that looks different from the ones before it (a new scene file is trained on as it is).

    The study scene comes first (its kinds first in the class list); `heavy` looks like `tabletop` (only a
    mass differs): rendering both would weigh the tabletop double.
    """
    seen: set[tuple[object, ...]] = set()
    out = []
    for name in sorted(available(), key=lambda n: (n != "tabletop", n)):
        look = looks(load_scene(name))
        if look not in seen:
            seen.add(look)
            out.append(name)
    return tuple(out)


TRAINING_SCENES = training_scenes()
"""What the shipped checkpoint was trained on: every kind of object, in every colour a scene gives it."""
BATCH = 16
EPOCHS = 50
"""Passes over the training images by default: 30 did for objects on the table, those on or in others need more."""
LEARNING_RATE = 3e-3
CROP = (96, 128)
"""Training sees random crops (rows, columns) of the images, flipped left-right half the time: a
sixth of the pixels per image, so many more steps in the same time (the net is fully convolutional
and runs on whole images; the objects are 7-60 pixels across)."""
OBJECT_CROPS = 0.6
"""The share of crops centred near a pixel of one class other than the background, the class picked evenly
among those in the image (the rest anywhere): a 4 cm block or the teddy bear, 60-100 pixels of 76 800, is
seen as often as the box."""


def scene_classes(scenes: Sequence[str]) -> list[str]:
    """One class list for several scenes: background, the robot, then each object kind as it first appears."""
    kinds = dict.fromkeys(o.of for name in scenes for o in load_scene(name).objects)
    return ["background", ROBOT_CLASS, *kinds]


class Rendered(NamedTuple):
    """A rendered data set: images, heights above the table [m, half precision], labels (uint8), the class list."""

    rgb: np.ndarray
    height: np.ndarray
    labels: np.ndarray
    classes: list[str]


def render_set(scenes: Sequence[str], n: int, seed: int, progress: Callable[[int], None]) -> Rendered:
    """N images (split evenly over the scenes), their heights and labels, and the class list they share."""
    classes = scene_classes(scenes)
    images, height, labels = [], [], []
    for i, name in enumerate(scenes):
        randomiser = Randomiser(load_scene(name), seed * 1000 + i, classes)
        try:
            for example in randomiser.examples(n // len(scenes) + (i < n % len(scenes))):
                images.append(example.rgb)
                height.append(heights(example.frame).astype(np.float16))
                labels.append(example.labels.astype(np.uint8))
                progress(1)
        finally:
            randomiser.close()
    return Rendered(np.stack(images), np.stack(height), np.stack(labels), classes)


def frequencies(labels: np.ndarray, n_classes: int) -> np.ndarray:
    """Each class's share of the pixels of a set of label images (never quite 0)."""
    counts = np.bincount(labels.ravel(), minlength=n_classes).astype(np.float64) + 1.0
    return counts / counts.sum()


def class_weights(labels: np.ndarray, n_classes: int) -> torch.Tensor:
    """Inverse square-root class frequency as loss weights: small objects count, the background does not drown them.

    labels: what training sees (its crops).  (A fourth root, tried together with a full-size refinement
    layer, never learnt three classes.)
    """
    w = frequencies(labels, n_classes) ** -0.5
    return torch.tensor(w / w.mean(), dtype=torch.float32)


def crops(data: Rendered, idx: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """One random CROP of each image idx, of its heights and of its labels (int64), some flipped left-right.

    OBJECT_CROPS of them are centred, give or take a quarter of the crop, on a pixel of a class the image
    shows other than the background (an object's or the arm's, picked evenly among them).
    """
    h, w = CROP
    rows, cols = data.rgb.shape[1:3]
    out: tuple[list[np.ndarray], ...] = ([], [], [])
    for i in idx:
        r, c = int(rng.integers(0, rows - h + 1)), int(rng.integers(0, cols - w + 1))
        shown = np.unique(data.labels[i])
        shown = shown[shown > 0]
        if shown.size and rng.random() < OBJECT_CROPS:
            where = np.flatnonzero(data.labels[i] == rng.choice(shown))
            y, x = divmod(int(where[rng.integers(where.size)]), cols)
            y += int(rng.integers(-h // 4, h // 4 + 1)) - h // 2
            x += int(rng.integers(-w // 4, w // 4 + 1)) - w // 2
            r, c = min(max(y, 0), rows - h), min(max(x, 0), cols - w)
        flip = slice(None, None, -1) if rng.random() < 0.5 else slice(None)
        for part, array in zip(out, (data.rgb, data.height, data.labels), strict=True):
            part.append(array[i, r : r + h, c : c + w][:, flip])
    rgb, height, labels = (np.stack(part) for part in out)
    return rgb, height, labels.astype(np.int64)


def prior(data: Rendered, weights: torch.Tensor, rng: np.random.Generator, samples: int = 2000) -> list[float]:
    """How much more likely training makes each class than whole images show it.

    The loss's weight times how much more often the crops show it; the runtime divides it back out of the
    scores (`runtime.best_of`).
    """
    n = len(data.classes)
    seen = crops(data, rng.integers(0, len(data.rgb), samples), rng)[2]
    factor = weights.numpy().astype(np.float64) * frequencies(seen, n) / frequencies(data.labels, n)
    return [round(float(f), 5) for f in factor / factor.mean()]


def fit(
    model: UNet, data: Rendered, loss_fn: nn.Module, epochs: int, rng: np.random.Generator, tick: Callable[[], None]
) -> None:
    """AdamW with a one-cycle schedule over random crops of the images, brightness jittered; the model left in eval."""
    optimiser = torch.optim.AdamW(model.parameters(), lr=LEARNING_RATE, weight_decay=1e-4)
    batches = int(np.ceil(len(data.rgb) / BATCH))
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, LEARNING_RATE, total_steps=epochs * batches)
    for _ in range(epochs):
        model.train()
        order = rng.permutation(len(data.rgb))
        for b in range(batches):
            rgb, height, labels = crops(data, order[b * BATCH : (b + 1) * BATCH], rng)
            if rng.random() < 0.5:  # brightness / contrast jitter on top of the rendered lighting
                rgb = np.clip(rgb * rng.uniform(0.8, 1.2) + rng.uniform(-20, 20), 0, 255).astype(np.uint8)
            loss = loss_fn(model(to_input(rgb, height)), torch.from_numpy(labels))
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            tick()
    model.eval()


def train(
    scenes: Sequence[str] = TRAINING_SCENES,
    images: int = 1500,
    epochs: int = EPOCHS,
    seed: int = 0,
    out: Path | None = None,
    progress: Any = None,
    validation: int = 100,
    region_images: int | None = None,
) -> dict[str, Any]:
    """Train, save the checkpoint (out, .pt), the ONNX file and its card (.onnx, .json), and the region classifier.

    The region classifier (`train_regions`) learns from region_images new images (by default as many as the net's).
    Returns the card (data, classes, seed, per-class IoU, time).
    """
    torch.manual_seed(seed)
    torch.set_num_threads(THREADS)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    step = progress or (lambda task, n: None)
    data = render_set(scenes, images, seed, lambda n: step("render", n))
    check = render_set(scenes, validation, seed + 1, lambda n: step("render", n))
    classes = data.classes
    model = UNet(len(classes))
    sample = np.random.default_rng(seed + 2)  # apart from rng, so that the training draws stay as they were
    weights = class_weights(crops(data, sample.integers(0, len(data.rgb), 2000), sample)[2], len(classes))
    prior_factor = prior(data, weights, sample)
    fit(model, data, nn.CrossEntropyLoss(weight=weights), epochs, rng, lambda: step("train", 1))
    # the checkpoint keeps half precision: measure and export those weights, so that ONNX and torch agree
    model.load_state_dict({k: v.half().float() if v.is_floating_point() else v for k, v in model.state_dict().items()})
    strength, ious = prior_strength(model, check, prior_factor)
    prior_factor = [round(f**strength, 5) for f in prior_factor]
    card = {
        "classes": classes,
        "widths": list(WIDTHS),
        "fine": FINE,
        "inputs": INPUTS,
        "crop": list(CROP),
        "batch": BATCH,
        "scenes": list(scenes),
        "images": images,
        "validation_images": validation,
        "epochs": epochs,
        "seed": seed,
        "iou": {c: round(v, 4) for c, v in zip(classes, ious, strict=True)},
        "class_weights": prior_factor,
        "prior_strength": strength,
        "loss_weights": [round(float(w), 5) for w in weights],
        "train_s": round(time.perf_counter() - t0, 1),
        "date": str(date.today()),
        "data": "320x240 TinyRenderer colour images and heights above the table (from the depth) of "
        f"domain-randomised scenes ({HAND_SHARE:.0%} from the hand camera "
        "near the viewing pose, the rest bird's-eye; positions, yaw, colours, table colour, light, shadows, "
        "distractor shapes resting on the table (half of them in the colour of one of the scene's objects), arm pose, "
        "camera jitter; "
        f"{RAISED_SHARE:.0%} of the small objects on or in another); labels from the segmentation buffer",
    }
    checkpoint = out or default_checkpoint()
    export_onnx(model, card, checkpoint.with_suffix(".onnx"))  # the region classifier learns from what it labels
    card["regions"] = _judge_regions(checkpoint.with_suffix(".onnx"), scenes, region_images or images, seed, progress)
    card["train_s"] = round(time.perf_counter() - t0, 1)
    save(model, card, checkpoint)
    export_onnx(model, card, checkpoint.with_suffix(".onnx"))  # again, with the card's final figures
    return card


COLOURS_NOTE = (
    "a class is a kind of object (the scene file's `of`), never a colour: the six blocks are one class, Block, "
    'the three bowls one, Bowl, as the red and the blue cup are both Cup; which one "the red block" is, '
    "grounding reads from the mask's pixels (the lexicon colour nearest their mean). A class per colour would "
    "split the pixels of one kind six ways (each colour class a sixth of the examples, for the same shape), "
    "tie the net to the colours the scenes happen to have (a green bowl or a white block, in another scene, "
    "would be nothing), and under light and colour that stray (orange next to red and yellow) a block could come "
    "out half one class, half another: two detections, or none whole. The shape and the height tell a block; "
    "the colour tells which"
)
"""Why colours are attributes, not classes (the card says it)."""
PRIOR_STRENGTHS = (0.0, 0.25, 0.5, 0.75, 1.0)
"""How much of the training prior may be taken back out of the scores: all of it (1) gives each pixel its most
probable class, a little less draws a small object's outline a pixel wider, which its IoU may prefer."""


def prior_strength(model: UNet, check: Rendered, factor: list[float]) -> tuple[float, list[float]]:
    """How much of the training prior to take out, and the per-class IoU it gives.

    The strength (of PRIOR_STRENGTHS) with the best mean IoU over the object classes on the validation
    images, their labels corrected with the depth as at run time.
    """
    objects = [i for i, c in enumerate(check.classes) if i and not c.startswith("_")]
    raw = [scores(model, im, h) for im, h in zip(check.rgb, check.height, strict=True)]
    best: tuple[float, float, list[float]] | None = None
    for strength in PRIOR_STRENGTHS:
        w = [f**strength for f in factor]
        predicted = []
        for s, h in zip(raw, check.height, strict=True):
            labels = best_of(s, w)[0]
            predicted.append(np.where(np.isin(labels, objects) & (h < ON_TABLE_M), 0, labels))
        ious = iou_per_class(np.stack(predicted), check.labels, len(check.classes))
        mean = float(np.nanmean([ious[i] for i in objects]))
        if best is None or mean > best[1]:
            best = (strength, mean, ious)
    assert best is not None
    return best[0], best[2]


def write_card(card: dict[str, Any], checkpoint: Path | None = None) -> Path:
    """The model card beside the checkpoint (same name, .md): data, classes, seed, metrics, files."""
    path = (checkpoint or default_checkpoint()).with_suffix(".md")
    lines = [
        "# Segmenter card",
        "",
        f"- trained {card['date']} with `nlrp train-segmenter --scenes {' '.join(card['scenes'])} "
        f"--images {card['images']} --epochs {card['epochs']} --seed {card['seed']}` in {card['train_s']:.0f} s",
        f"- model: U-Net on {card['inputs']}, widths {card['widths']}, strided stem, a full-size stage of "
        f"{card.get('fine', 0)} channels (see nlrp_repl/perception/net.py); "
        "trained on "
        f"random {card['crop'][0]}x{card['crop'][1]} crops (left-right flips; {OBJECT_CROPS:.0%} centred near a pixel "
        f"of an object class the image shows, the class picked evenly), batches of {card['batch']}",
        f"- data: {card['data']}",
        f"- classes: {', '.join(card['classes'])} ('_robot' is the arm, never a detection)",
        f"- colours: {COLOURS_NOTE}",
        f"- validation: {card['validation_images']} images of scenes rendered from seed {card['seed'] + 1}",
        f"- class weights of the loss: {card.get('loss_weights', card.get('class_weights'))}; the prior training "
        "gave each class (the loss's weight times how much more often crops show it than whole images do), "
        f"to the power {card.get('prior_strength', 1.0)} (the best on the validation images), is divided back "
        f"out of the scores at inference: {card.get('class_weights')}",
        f"- files: {path.stem}.onnx (ONNX opset {ONNX_OPSET}, float32, any image size) is what nlrp runs, in "
        f"OpenCV's DNN module, with its card {path.stem}.json; {path.stem}.pt is the torch checkpoint it was "
        "exported from (half precision)",
        *_regions_line(card, path),
        *([f"- note: {card['note']}"] if card.get("note") else []),
        "",
        "| class | IoU |",
        "| --- | --- |",
        *(f"| {c} | {v:.3f} |" for c, v in card["iou"].items()),
        "",
    ]
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def _judge_regions(model: Path, scenes: Sequence[str], images: int, seed: int, progress: Any) -> dict[str, Any]:
    """Train the region classifier beside the exported net; what the card says of it."""
    judged = train_regions(model, scenes, images, seed, progress)
    return {k: judged.get(k) for k in ("images", "regions", "held_out_right", "held_out_net_right", "train_s")}


def _regions_line(card: dict[str, Any], path: Path) -> list[str]:
    judged = card.get("regions")
    if not judged or judged["held_out_right"] is None:
        return []
    return [
        f"- regions: each region the net labels is then judged whole by a small classifier ({path.stem}.regions.json, "
        "see nlrp_repl/perception/regions.py), trained on the net's regions in "
        f"{judged['images']} further images ({judged['regions']} regions); on the fifth kept apart it gives the true "
        f"class {judged['held_out_right']:.1%} of the time, the net's own label {judged['held_out_net_right']:.1%}; "
        f"{judged['train_s']:.0f} s of the training time"
    ]


def default_checkpoint() -> Path:
    """Where the shipped checkpoint lives."""
    from nlrp_repl.perception.segmenters import CHECKPOINT

    return CHECKPOINT
