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

from nlrp_repl.perception.dataset import HAND_SHARE, Randomiser, iou_per_class
from nlrp_repl.perception.locate import heights
from nlrp_repl.perception.net import INPUTS, ONNX_OPSET, WIDTHS, UNet, export_onnx, predict, save, to_input
from nlrp_repl.perception.segmenters import ROBOT_CLASS
from nlrp_repl.scene import load_scene

TRAINING_SCENES = ("tabletop", "two_cups", "clutter")
"""What the shipped checkpoint was trained on (every kind of object, in every colour a scene gives it)."""
BATCH = 16
LEARNING_RATE = 3e-3
CROP = (128, 160)
"""Training sees random crops (rows, columns) of the images, flipped left-right half the time: a
quarter of the pixels per image, so many more steps in the same time (the net is fully convolutional
and runs on whole images)."""


def scene_classes(scenes: Sequence[str]) -> list[str]:
    """One class list for several scenes: background, the robot, then each object kind as it first appears."""
    kinds = dict.fromkeys(o.of for name in scenes for o in load_scene(name).objects)
    return ["background", ROBOT_CLASS, *kinds]


class Rendered(NamedTuple):
    """A rendered data set: images, heights above the table [m, half precision], labels, the class list."""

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
                labels.append(example.labels)
                progress(1)
        finally:
            randomiser.close()
    return Rendered(np.stack(images), np.stack(height), np.stack(labels), classes)


def class_weights(labels: np.ndarray, n_classes: int) -> torch.Tensor:
    """Inverse square-root class frequency as loss weights: small objects count, the background does not drown them.

    (A fourth root, tried together with a full-size refinement layer, never learnt three classes.)
    """
    counts = np.bincount(labels.ravel(), minlength=n_classes).astype(np.float64) + 1.0
    w = (counts / counts.sum()) ** -0.5
    return torch.tensor(w / w.mean(), dtype=torch.float32)


def crops(data: Rendered, idx: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """One random CROP of each image idx, of its heights and of its labels, some flipped left-right."""
    h, w = CROP
    out: tuple[list[np.ndarray], ...] = ([], [], [])
    for i in idx:
        r, c = int(rng.integers(0, data.rgb.shape[1] - h + 1)), int(rng.integers(0, data.rgb.shape[2] - w + 1))
        flip = slice(None, None, -1) if rng.random() < 0.5 else slice(None)
        for part, array in zip(out, (data.rgb, data.height, data.labels), strict=True):
            part.append(array[i, r : r + h, c : c + w][:, flip])
    return tuple(np.stack(part) for part in out)


def train(
    scenes: Sequence[str] = TRAINING_SCENES,
    images: int = 1500,
    epochs: int = 30,
    seed: int = 0,
    out: Path | None = None,
    progress: Any = None,
    validation: int = 100,
) -> dict[str, Any]:
    """Train, save the checkpoint (out, .pt) and the ONNX file and its card beside it (.onnx, .json).

    Returns the card (data, classes, seed, per-class IoU, time).
    """
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    step = progress or (lambda task, n: None)
    data = render_set(scenes, images, seed, lambda n: step("render", n))
    check = render_set(scenes, validation, seed + 1, lambda n: step("render", n))
    classes = data.classes
    model = UNet(len(classes))
    weights = class_weights(data.labels, len(classes))
    loss_fn = nn.CrossEntropyLoss(weight=weights)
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
            step("train", 1)
    model.eval()
    w = weights.tolist()
    predicted = np.stack([predict(model, im, h, w)[0] for im, h in zip(check.rgb, check.height, strict=True)])
    ious = iou_per_class(predicted, check.labels, len(classes))
    card = {
        "classes": classes,
        "widths": list(WIDTHS),
        "inputs": INPUTS,
        "crop": list(CROP),
        "batch": BATCH,
        "scenes": list(scenes),
        "images": images,
        "validation_images": validation,
        "epochs": epochs,
        "seed": seed,
        "iou": {c: round(v, 4) for c, v in zip(classes, ious, strict=True)},
        "class_weights": [round(float(w), 5) for w in weights],
        "train_s": round(time.perf_counter() - t0, 1),
        "date": str(date.today()),
        "data": "320x240 TinyRenderer colour images and heights above the table (from the depth) of "
        f"domain-randomised scenes ({HAND_SHARE:.0%} from the hand camera "
        "near the viewing pose, the rest bird's-eye; positions, yaw, colours, table colour, light, shadows, "
        "distractor shapes, arm pose, camera jitter); labels from the segmentation buffer",
    }
    checkpoint = out or default_checkpoint()
    save(model, card, checkpoint)
    export_onnx(model, card, checkpoint.with_suffix(".onnx"))
    return card


def write_card(card: dict[str, Any], checkpoint: Path | None = None) -> Path:
    """The model card beside the checkpoint (same name, .md): data, classes, seed, metrics, files."""
    path = (checkpoint or default_checkpoint()).with_suffix(".md")
    lines = [
        "# Segmenter card",
        "",
        f"- trained {card['date']} with `nlrp train-segmenter --scenes {' '.join(card['scenes'])} "
        f"--images {card['images']} --epochs {card['epochs']} --seed {card['seed']}` in {card['train_s']:.0f} s",
        f"- model: U-Net on {card['inputs']}, widths {card['widths']}, strided stem (see nlrp_repl/perception/net.py); "
        "trained on "
        f"random {card['crop'][0]}x{card['crop'][1]} crops (left-right flips), batches of {card['batch']}",
        f"- data: {card['data']}",
        f"- classes: {', '.join(card['classes'])} ('_robot' is the arm, never a detection)",
        f"- validation: {card['validation_images']} images of scenes rendered from seed {card['seed'] + 1}",
        f"- class weights of the loss (taken back out at inference): {card.get('class_weights')}",
        f"- files: {path.stem}.onnx (ONNX opset {ONNX_OPSET}, float32, any image size) is what nlrp runs, in "
        f"OpenCV's DNN module, with its card {path.stem}.json; {path.stem}.pt is the torch checkpoint it was "
        "exported from (half precision)",
        *([f"- note: {card['note']}"] if card.get("note") else []),
        "",
        "| class | IoU |",
        "| --- | --- |",
        *(f"| {c} | {v:.3f} |" for c, v in card["iou"].items()),
        "",
    ]
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def default_checkpoint() -> Path:
    """Where the shipped checkpoint lives."""
    from nlrp_repl.perception.segmenters import CHECKPOINT

    return CHECKPOINT
