"""Training the region classifier (`regions`) of a trained net, on rendered scenes the net never saw.

Each region the net labels in them is described (`regions.features`) and given, as its answer, the class
most of its pixels truly are (the background for a distractor the net took for an object).  A fifth of the
images is kept apart to say how often the classifier is right.  torch is the `train` extra, as for the net.
`python -m nlrp_repl.perception.train_regions [MODEL.onnx] [IMAGES]` trains one for an exported net (default:
the shipped one) and writes it beside it.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from nlrp_repl.perception import regions
from nlrp_repl.perception.dataset import HAND_SHARE, Randomiser
from nlrp_repl.perception.segmenters import MODEL, NetSegmenter
from nlrp_repl.scene import load_scene

IMAGES = 1500
"""Images rendered for the classifier by default (split evenly over the net's scenes)."""
HIDDEN = 128
EPOCHS = 1000
LEARNING_RATE = 3e-3
HELD_OUT = 0.2
"""The share of images whose regions only check the classifier."""
DIGITS = 6
"""Significant digits kept of each number the classifier is made of."""
SEED_OFFSET = 2
"""The images come from seed S + 2 (the net's training used S, its validation S + 1)."""


def collect(
    segmenter: NetSegmenter, scenes: Sequence[str], n: int, seed: int, tick: Callable[[], None]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Features, true classes, pixel counts and image numbers of every region the net labels in n new images."""
    xs: list[np.ndarray] = []
    ys, areas, images = [], [], []
    image = 0
    for i, name in enumerate(scenes):
        randomiser = Randomiser(load_scene(name), (seed + SEED_OFFSET) * 1000 + i, segmenter.classes, HAND_SHARE)
        try:
            for example in randomiser.examples(n // len(scenes) + (i < n % len(scenes))):
                h, labels, _, scores = segmenter.first_look(example.frame)
                blobs = regions.raised_blobs(h)
                for region in regions.regions(labels):
                    xs.append(regions.features(example.frame, h, labels, scores, blobs, region))
                    ys.append(int(np.bincount(example.labels[region.box][region.mask]).argmax()))
                    areas.append(int(region.mask.sum()))
                    images.append(image)
                image += 1
                tick()
        finally:
            randomiser.close()
    x = np.stack(xs) if xs else np.zeros((0, regions.width(len(segmenter.classes))))
    return x, np.array(ys, dtype=np.int64), np.array(areas), np.array(images, dtype=np.int64)


def fit(x: np.ndarray, y: np.ndarray, area: np.ndarray, n_classes: int, seed: int) -> dict[str, Any]:
    """A two-hidden-layer classifier of the regions (each weighted by the square root of its pixels)."""
    torch.manual_seed(seed)
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-6
    model = nn.Sequential(
        nn.Linear(x.shape[1], HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, n_classes)
    )
    inputs = torch.tensor((x - mean) / scale, dtype=torch.float32)
    target = torch.tensor(y)
    weight = torch.tensor(np.sqrt(area) / np.sqrt(area).mean(), dtype=torch.float32)
    optimiser = torch.optim.AdamW(model.parameters(), lr=LEARNING_RATE, weight_decay=1e-3)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, LEARNING_RATE, total_steps=EPOCHS)
    for _ in range(EPOCHS):
        loss = (nn.functional.cross_entropy(model(inputs), target, reduction="none") * weight).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
    linear = [m for m in model if isinstance(m, nn.Linear)]
    return {
        "mean": _rounded(mean),
        "scale": _rounded(scale),
        "layers": [(_rounded(m.weight.detach().numpy().T), _rounded(m.bias.detach().numpy())) for m in linear],
    }


def _rounded(values: np.ndarray) -> Any:
    """Numbers as nested lists, to DIGITS significant digits (the file stays small; the outputs do not change)."""
    return np.vectorize(lambda v: float(f"{v:.{DIGITS}g}"))(np.asarray(values, dtype=np.float64)).tolist()


def train_regions(
    model: Path = MODEL, scenes: Sequence[str] | None = None, images: int = IMAGES, seed: int = 0, progress: Any = None
) -> dict[str, Any]:
    """Train the classifier for the net at model (.onnx), write it beside it, and return it with its figures."""
    t0 = time.perf_counter()
    segmenter = NetSegmenter(model, whole=False)
    scenes = list(scenes or segmenter.card.get("scenes", ["tabletop"]))
    step = progress or (lambda task, n: None)
    x, y, area, image = collect(segmenter, scenes, images, seed, lambda: step("regions", 1))
    about = {"scenes": scenes, "images": images, "seed": seed, "regions": len(y)}
    apart = _held_out(image, images, seed)
    if apart.all() or not apart.any():  # too few regions to learn from and to check (a net barely trained)
        regions.path_beside(model).unlink(missing_ok=True)
        return {**about, "held_out_right": None, "held_out_net_right": None}
    data = {"classes": segmenter.classes, **fit(x[~apart], y[~apart], area[~apart], len(segmenter.classes), seed)}
    said = regions.RegionClassifier(data, segmenter.classes).probabilities(x[apart]).argmax(axis=1)
    net_said = x[apart][:, : len(segmenter.classes)].argmax(axis=1)
    data.update(
        {
            **about,
            "held_out_right": round(float((said == y[apart]).mean()), 4),
            "held_out_net_right": round(float((net_said == y[apart]).mean()), 4),
            "train_s": round(time.perf_counter() - t0, 1),
        }
    )
    regions.save(data, model)
    return data


def _held_out(image: np.ndarray, images: int, seed: int) -> np.ndarray:
    """Which regions belong to the images kept apart (HELD_OUT of the images, at least one, picked by seed)."""
    apart = np.zeros(images, dtype=bool)
    apart[np.random.default_rng(seed).permutation(images)[: max(1, round(HELD_OUT * images))]] = True
    return apart[image]


def main(argv: list[str]) -> int:
    """Train and write the classifier beside a net's ONNX file (default: the shipped one)."""
    model = Path(argv[0]) if argv else MODEL
    images = int(argv[1]) if len(argv) > 1 else IMAGES
    data = train_regions(model, images=images)
    print(
        f"wrote {regions.path_beside(model)}: {data['regions']} regions from {images} images; held out, right "
        f"{data['held_out_right']:.1%} (the net's own class: {data['held_out_net_right']:.1%}); {data['train_s']:.0f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
