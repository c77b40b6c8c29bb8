"""Segmentation backends behind one interface: an image in, a class per pixel (and its probability) out.

`oracle` reads the simulator's segmentation buffer (exact; for tests and comparison), `net` runs the
project's own trained network (its ONNX file, in OpenCV's DNN module: no torch).
Another backend (say, Mask R-CNN weights of your own) needs only a
`segment(frame) -> (labels, probability)` method and a `classes` list, added to `BACKENDS`.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from nlrp_repl.errors import UsageError, listing
from nlrp_repl.paths import DATA_DIR

MODEL = DATA_DIR / "segmenter.onnx"
"""The shipped network that `net` runs (its card beside it: segmenter.json, segmenter.md)."""
CHECKPOINT = DATA_DIR / "segmenter.pt"
"""The torch checkpoint it was exported from (for training and comparison only)."""
ROBOT_CLASS = "_robot"
"""The arm's class: learnt so that it is not taken for an object; never a detection."""


class Segmenter(Protocol):
    """What perception needs from a segmentation backend."""

    name: str
    classes: list[str]
    """Class names by index; 0 is the background, names starting with '_' are not objects."""

    def segment(self, frame: Any) -> tuple[np.ndarray, np.ndarray]:
        """Labels (H×W class indices) and the probability of each pixel's label (H×W)."""
        ...


class OracleSegmenter:
    """The simulator's own segmentation buffer, mapped from body ids to lexicon keys.

    bodies: scene object name → body id; of: scene object name → its lexicon key (default: the name);
    classes: the class list to label with (default: background, the robot, the scene's kinds), e.g. one
    shared by several scenes for training.
    """

    name = "oracle"

    def __init__(
        self,
        bodies: dict[str, int],
        robot_body: int,
        of: dict[str, str] | None = None,
        classes: list[str] | None = None,
    ) -> None:
        of = of or {}
        kinds = list(dict.fromkeys(of.get(name, name) for name in bodies))
        self.classes = list(classes) if classes else ["background", ROBOT_CLASS, *kinds]
        missing = [k for k in kinds if k not in self.classes]
        if missing:
            raise ValueError(f"classes {self.classes} lack the scene's {listing(missing)}")
        self._lut = {robot_body: 1, **{b: self.classes.index(of.get(n, n)) for n, b in bodies.items()}}

    def segment(self, frame: Any) -> tuple[np.ndarray, np.ndarray]:
        """Each body's pixels get its class; probability 1 everywhere."""
        labels = np.zeros(frame.segmentation.shape, dtype=np.int64)
        for body, index in self._lut.items():
            labels[frame.segmentation == body] = index
        return labels, np.ones(labels.shape)


class NetSegmenter:
    """The trained network (see `train`), exported to ONNX: runs on the CPU in OpenCV's DNN module.

    Its region classifier, where one ships beside it (`regions`), then judges each labelled region whole,
    choosing among the kinds the world holds (kinds: lexicon keys; None: any class the net knows; a kind it
    does not know it cannot see);
    whole=False runs the net alone.
    """

    name = "net"

    def __init__(self, model: Path = MODEL, whole: bool = True, kinds: list[str] | None = None) -> None:
        from nlrp_repl.perception import regions
        from nlrp_repl.perception.runtime import load

        self.net = load(model)
        self.card = self.net.card
        self.classes = list(self.net.classes)
        self.regions = regions.load(model, self.classes) if whole else None
        self.allowed = self._allowed(kinds)

    def _allowed(self, kinds: list[str] | None) -> np.ndarray | None:
        return None if kinds is None else np.array([i < 2 or c in kinds for i, c in enumerate(self.classes)])

    def seeing(self, kinds: list[str] | None) -> NetSegmenter:
        """The same net and classifier, telling apart only these kinds (None: all it knows)."""
        other = copy.copy(self)
        other.allowed = self._allowed(kinds)
        return other

    def first_look(self, frame: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The net's own view of a frame, before any region is judged whole.

        Heights [m], labels (the table top as the depth says), each label's probability, and the class scores
        (C×H×W, the training prior taken out).
        """
        from nlrp_repl.perception.locate import heights, on_the_table
        from nlrp_repl.perception.runtime import best_of, takes_heights, unbiased

        h = heights(frame)
        raw = self.net.scores(frame.rgb, h if takes_heights(self.card) else None)
        scores = unbiased(raw, self.card.get("class_weights"))
        labels, confidence = best_of(scores)
        return h, on_the_table(frame, labels, self.classes, h), confidence, scores

    def segment(self, frame: Any) -> tuple[np.ndarray, np.ndarray]:
        """The most probable class per pixel, each region then judged whole by the region classifier if any.

        The net reads the colours, and the heights if it takes them.
        """
        h, labels, confidence, scores = self.first_look(frame)
        if self.regions is None:
            return labels, confidence
        return self.regions.relabel(frame, h, labels, scores, confidence, self.allowed)


BACKENDS = ("net", "oracle")


def check_backend(name: str) -> str:
    """The backend's name, or a UsageError naming the valid ones."""
    if name not in BACKENDS:
        raise UsageError(f"unknown perception backend '{name}'; valid: {listing(BACKENDS)}")
    return name
