"""The shipped segmenter at run time: its ONNX file and card, run by OpenCV's DNN module (no torch).

The file is exported from the torch checkpoint that training writes (`net.export_onnx`); the card beside it
(same name, .json) holds the class list, the inputs and the loss's class weights, whose prior is taken back
out here as it was in torch.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from nlrp_repl.errors import NlrpError

INPUTS = "rgb+height"
"""What the net takes, as its card says."""
HEIGHT_SCALE_M = 0.1
"""The height channel's unit: 10 cm above the table is 1.0."""
_PROBE = (32, 32)
"""Rows and columns of the blank image each model is tried on when it loads (a multiple of the net's 1/16)."""


def takes_heights(card: dict[str, Any]) -> bool:
    """Whether a net takes heights beside the colours (cards from before say no inputs: RGB)."""
    return card.get("inputs") == INPUTS


def to_input(rgb: np.ndarray, height: np.ndarray | None = None) -> np.ndarray:
    """H×W×3 uint8 (or N×H×W×3), and heights [m] H×W (or N×H×W) if the net takes them → N×C×H×W float32.

    Colours go to [-1, 1]; heights to HEIGHT_SCALE_M units, clipped to [-1, 4].
    """
    x = np.asarray(rgb, dtype=np.float32) / np.float32(127.5) - np.float32(1.0)
    if x.ndim == 3:
        x = x[None]
    if height is not None:
        h = np.clip(np.asarray(height, dtype=np.float32) / np.float32(HEIGHT_SCALE_M), -1.0, 4.0)
        x = np.concatenate([x, h.reshape(x.shape[:3])[..., None]], axis=3)
    return np.ascontiguousarray(x.transpose(0, 3, 1, 2))


def unbiased(scores: np.ndarray, class_weights: list[float] | None) -> np.ndarray:
    """Class scores (C×H×W) with the training prior of the loss's class weights taken back out (see `best_of`)."""
    scores = np.asarray(scores, dtype=np.float32)
    if class_weights is None:
        return scores
    return scores - np.log(np.asarray(class_weights, dtype=np.float32))[:, None, None]


def best_of(scores: np.ndarray, class_weights: list[float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's most probable class and its probability, from class scores (C×H×W).

    A network trained with class weights w overstates each class c by w_c (small objects came out a
    pixel too fat all round); subtracting log w_c from its scores takes that back out.
    """
    scores = unbiased(scores, class_weights)
    labels = scores.argmax(axis=0)
    top = np.take_along_axis(scores, labels[None], axis=0)[0]
    probability = 1.0 / np.exp(scores - top[None]).sum(axis=0)  # the softmax at the best class
    return labels.astype(np.int64), probability.astype(np.float64)


def card_path(model: Path) -> Path:
    """Where a model's card lives: beside it, same name, .json."""
    return model.with_suffix(".json")


def write_card_json(card: dict[str, Any], model: Path) -> Path:
    """The card as JSON beside the model (written to a temporary file, then renamed)."""
    path = card_path(model)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(card, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


class OnnxNet:
    """A segmentation network loaded from its ONNX file and card; one forward pass at a time."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.card = _read_card(path)
        self.classes: list[str] = list(self.card["classes"])
        self.channels = 4 if takes_heights(self.card) else 3
        try:
            self._net = cv2.dnn.readNetFromONNX(str(path))
            probe = self._forward(np.zeros((1, self.channels, *_PROBE), dtype=np.float32))
        except cv2.error as exc:
            why = str(exc).strip().splitlines()[-1] if str(exc).strip() else "OpenCV error"
            raise _not_a_model(path, why) from None
        if probe.shape[1] != len(self.classes):
            raise _not_a_model(path, f"it gives {probe.shape[1]} class scores, its card names {len(self.classes)}")
        self._lock = threading.Lock()  # an OpenCV DNN net is not safe to run from two threads at once

    def _forward(self, x: np.ndarray) -> np.ndarray:
        self._net.setInput(x)
        return np.asarray(self._net.forward())

    def scores(self, rgb: np.ndarray, height: np.ndarray | None = None) -> np.ndarray:
        """Class scores (C×H×W) for one image (H×W×3 uint8) and its heights [m] if the net takes them."""
        if (height is not None) != (self.channels == 4):
            wants = "heights beside the colours" if self.channels == 4 else "colours only"
            raise ValueError(f"{self.path.name} takes {wants}")
        with self._lock:
            return self._forward(to_input(rgb, height))[0]

    def predict(self, rgb: np.ndarray, height: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Labels (H×W class indices) and the probability of each, after the card's prior correction."""
        return best_of(self.scores(rgb, height), self.card.get("class_weights"))


def load(path: Path) -> OnnxNet:
    """The model at path (.onnx, its card beside it); NlrpError with what to do when there is none."""
    if not path.exists():
        raise NlrpError(
            f"no trained segmenter at {path}: train one with 'nlrp train-segmenter', or use '--perception oracle'"
        )
    if path.suffix == ".pt":
        raise NlrpError(
            f"{path} is a torch checkpoint; nlrp runs the ONNX file beside it ({path.with_suffix('.onnx').name}), "
            "which 'nlrp train-segmenter' writes (or 'python -m nlrp_repl.perception.net CHECKPOINT' exports)"
        )
    return OnnxNet(path)


def _read_card(path: Path) -> dict[str, Any]:
    card = card_path(path)
    try:
        data = json.loads(card.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise NlrpError(
            f"{path} has no card beside it ({card.name}, with its classes); "
            "train with 'nlrp train-segmenter', which writes both"
        ) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _not_a_model(path, f"its card {card.name}: {exc}") from None
    classes = data.get("classes") if isinstance(data, dict) else None
    if not (isinstance(classes, list) and classes and all(isinstance(c, str) for c in classes)):
        raise _not_a_model(path, f"its card {card.name} lists no classes")
    weights = data.get("class_weights")
    if weights is not None and not (
        isinstance(weights, list) and len(weights) == len(classes) and all(_positive(w) for w in weights)
    ):
        raise _not_a_model(path, f"its card's class_weights are not {len(classes)} positive numbers")
    return data


def _positive(w: Any) -> bool:
    return isinstance(w, int | float) and not isinstance(w, bool) and bool(np.isfinite(w)) and w > 0


def _not_a_model(path: Path, why: str) -> NlrpError:
    return NlrpError(
        f"{path} is not a segmenter model for this version ({why[:120]}); "
        "train one with 'nlrp train-segmenter', or use '--perception oracle'"
    )
