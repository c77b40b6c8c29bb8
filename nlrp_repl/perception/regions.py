"""The second look: each region the net labels, judged whole — kept, given another class, or dropped.

The net decides each pixel from a small window of colours and heights: a brown box the teddy bear's size
comes out teddy bear, a blue cup beside the blue bottle bottle, half a bear cup.  A region seen whole says
more: its size and height in metres (from the depth), its outline, its colours, what the net thought of its
pixels, and what lies round it.  A small classifier (two hidden layers, numpy here; trained in
`train_regions` from rendered scenes the net never saw) reads those and gives the region's class, the
background included.  Then each object region takes in the raised pixels round it that the net left as
background (its outline drawn a pixel short; the depth says they are not the table).

The classifier ships beside the net's ONNX file (`segmenter.regions.json`); a net without one runs alone.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from nlrp_repl.errors import NlrpError
from nlrp_repl.perception.locate import ON_TABLE_M, deproject

GROW_STEPS = 2
"""How many pixels an object region may grow into raised pixels the net called background."""
MIN_REGION_PX = 3
"""Regions smaller than this are left as the net labelled them (too few pixels to measure)."""
SHAPE = (
    "log_area",
    "narrow_m",
    "wide_m",
    "top_narrow_m",
    "top_wide_m",
    "top_m",
    "median_m",
    "low_m",
    "spread_m",
    "flat",
    "fill",
    "edge",
    "blob_share",
)
"""The region's own measures (beside the net's class, its mean probabilities, colours and surroundings)."""
FLAT_M = 0.006
"""Pixels within this of a region's high points count as its top (a box's is flat, a bear's or a ball's not)."""
AROUND = ("table", "raised", "object", "robot")
"""What the ring of pixels just outside a region is, as shares: the table top, raised pixels the net called
background, another object's region, the arm."""


def path_beside(model: Path) -> Path:
    """Where a net's region classifier lives: beside its ONNX file."""
    return model.with_suffix(".regions.json")


def softmax(scores: np.ndarray) -> np.ndarray:
    """Class probabilities from class scores (classes along the first axis)."""
    e = np.exp(scores - scores.max(axis=0, keepdims=True))
    return e / e.sum(axis=0, keepdims=True)


@dataclass(frozen=True)
class Region:
    """One connected region of one label: its class, the box round it and its mask within that box.

    The box is a pixel wider than the region on each side (within the image), room for the ring round it.
    """

    c: int
    box: tuple[slice, slice]
    mask: np.ndarray

    def pixels(self) -> tuple[np.ndarray, np.ndarray]:
        """Its pixels' rows and columns in the whole image."""
        rows, cols = np.nonzero(self.mask)
        return rows + self.box[0].start, cols + self.box[1].start


def regions(labels: np.ndarray, first: int = 2) -> Iterator[Region]:
    """Each connected region (8-connected) of one class index >= first, MIN_REGION_PX pixels or more."""
    for c in np.flatnonzero(np.bincount(labels.ravel())):
        if c < first:
            continue
        count, parts, stats, _ = cv2.connectedComponentsWithStats((labels == c).astype(np.uint8), connectivity=8)
        for k in range(1, count):
            x, y, w, h, area = (int(v) for v in stats[k])
            if area >= MIN_REGION_PX:
                box = (slice(max(y - 1, 0), y + h + 1), slice(max(x - 1, 0), x + w + 1))
                yield Region(int(c), box, parts[box] == k)


def width(n_classes: int) -> int:
    """How many numbers describe one region."""
    return 2 * n_classes + len(SHAPE) + 6 + len(AROUND)


def raised_blobs(height: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The connected blobs of raised pixels (what is not the table top) and each blob's size in pixels."""
    _, blobs = cv2.connectedComponents((height >= ON_TABLE_M).astype(np.uint8), connectivity=8)
    return blobs, np.bincount(blobs.ravel())


def features(
    frame: Any,
    height: np.ndarray,
    labels: np.ndarray,
    scores: np.ndarray,
    blobs: tuple[np.ndarray, np.ndarray],
    region: Region,
) -> np.ndarray:
    """What describes one region in a frame: see SHAPE and AROUND.

    scores: the net's class scores (C×H×W, its training prior taken out); blobs: `raised_blobs(height)`.
    """
    n, c = scores.shape[0], region.c
    rows, cols = region.pixels()
    h = height[rows, cols]
    top_m, median_m, low_m, high_m = np.percentile(h, [99, 50, 10, 90])
    points = deproject(frame, rows, cols)
    (_, _), (a, b), _ = cv2.minAreaRect(points[:, :2].astype(np.float32))
    top = h >= high_m - FLAT_M
    (_, _), (ta, tb), _ = cv2.minAreaRect(points[top, :2].astype(np.float32))
    _, (wp, hp), _ = cv2.minAreaRect(np.stack([cols, rows], axis=1).astype(np.float32))
    blob = blobs[0][rows, cols]
    blob_px = float(blobs[1][np.bincount(blob).argmax()]) if blob.any() else float(rows.size)
    edge = float(min(rows.min(), cols.min(), labels.shape[0] - 1 - rows.max(), labels.shape[1] - 1 - cols.max()) < 2)
    ring = (cv2.dilate(region.mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0) & ~region.mask
    around = labels[region.box][ring]
    lifted = height[region.box][ring] >= ON_TABLE_M
    total = max(around.size, 1)
    shape = [
        np.log10(rows.size),
        min(a, b),
        max(a, b),
        min(ta, tb),
        max(ta, tb),
        float(top_m),
        float(median_m),
        float(low_m),
        float(h.std()),
        float(top.mean()),
        rows.size / max((wp + 1) * (hp + 1), 1.0),
        edge,
        rows.size / max(blob_px, 1.0),
    ]
    colours = frame.rgb[rows, cols].astype(np.float64) / 255.0
    ring_shares = [
        ((around == 0) & ~lifted).sum() / total,
        ((around == 0) & lifted).sum() / total,
        ((around >= 2) & (around != c)).sum() / total,
        (around == 1).sum() / total,
    ]
    one_hot = np.zeros(n)
    one_hot[c] = 1.0
    mean_p = softmax(scores[:, rows, cols]).mean(axis=1)
    return np.concatenate([one_hot, mean_p, shape, colours.mean(axis=0), colours.std(axis=0), ring_shares])


def grow(labels: np.ndarray, height: np.ndarray, steps: int = GROW_STEPS) -> np.ndarray:
    """Object regions grown into the raised pixels round them that are labelled background."""
    out = labels.copy()
    raised = height >= ON_TABLE_M
    kernel = np.ones((3, 3), np.uint8)
    for _ in range(steps):
        objects = np.where(out >= 2, out, 0).astype(np.uint8)
        near = cv2.dilate(objects, kernel)
        take = (out == 0) & raised & (near >= 2)
        out[take] = near[take]
    return out


class RegionClassifier:
    """The trained classifier of whole regions (its numbers from a JSON file)."""

    def __init__(self, data: dict[str, Any], classes: list[str]) -> None:
        if data.get("classes") != classes:
            raise ValueError(f"it was trained for the classes {data.get('classes')}, the net has {classes}")
        self.classes = classes
        self.mean = np.asarray(data["mean"], dtype=np.float64)
        self.scale = np.asarray(data["scale"], dtype=np.float64)
        self.layers = [(np.asarray(w, dtype=np.float64), np.asarray(b, dtype=np.float64)) for w, b in data["layers"]]
        if self.mean.size != width(len(classes)) or self.layers[-1][0].shape[1] != len(classes):
            raise ValueError(f"its layers do not fit {width(len(classes))} features and {len(classes)} classes")

    def probabilities(self, x: np.ndarray) -> np.ndarray:
        """Class probabilities (N×C) of regions described by x (N×features)."""
        h = (x - self.mean) / self.scale
        for i, (w, b) in enumerate(self.layers):
            h = h @ w + b
            if i < len(self.layers) - 1:
                h = np.maximum(h, 0.0)
        e = np.exp(h - h.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def relabel(
        self,
        frame: Any,
        height: np.ndarray,
        labels: np.ndarray,
        scores: np.ndarray,
        confidence: np.ndarray,
        allowed: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Each object region given the class the classifier reads from it whole, then grown (see `grow`).

        scores: the net's class scores (C×H×W, its prior taken out); confidence: each pixel's probability
        (H×W), replaced in each region by the classifier's; allowed: the classes the world may show (C bools;
        None: all) — what is left of another class, too small to judge, is background.
        """
        found = list(regions(labels))
        out, sure = labels.copy(), confidence.copy()
        if found:
            blobs = raised_blobs(height)
            x = np.stack([features(frame, height, labels, scores, blobs, region) for region in found])
            p = self.probabilities(x) * (1.0 if allowed is None else allowed)
            for region, row in zip(found, p, strict=True):
                out[region.box][region.mask] = int(row.argmax())
                sure[region.box][region.mask] = float(row.max() / row.sum())
        if allowed is not None:
            out = np.where(allowed[out], out, 0)
        grown = grow(out, height)
        return grown, np.where(grown != out, 0.5, sure)


def load(model: Path, classes: list[str]) -> RegionClassifier | None:
    """The region classifier beside a net's ONNX file, or None when it has none."""
    path = path_beside(model)
    if not path.exists():
        return None
    try:
        return RegionClassifier(json.loads(path.read_text(encoding="utf-8")), classes)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError, IndexError, ValueError) as exc:
        raise NlrpError(
            f"{path} is not a region classifier for {model.name} ({str(exc)[:120]}); "
            "train one with 'nlrp train-segmenter', or delete it to run the net alone"
        ) from None


def save(data: dict[str, Any], model: Path) -> Path:
    """The classifier's numbers as JSON beside the net (written to a temporary file, then renamed)."""
    path = path_beside(model)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path
