"""Perception: objects found in camera images, and where each one is.

Segmentation (the trained net, or the simulator's buffer as an oracle), then mask + depth → each
object's place, heading and size in the base frame (OpenCV), which grasps are planned from.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from nlrp_repl.perception.locate import Detection, locate, on_the_table
from nlrp_repl.perception.segmenters import BACKENDS, NetSegmenter, OracleSegmenter, Segmenter, check_backend

__all__ = ["BACKENDS", "Detection", "Perception", "Seen", "check_backend"]


@dataclass(frozen=True)
class Seen:
    """What one look found: the detections, the frame and labels they came from, and how long it took."""

    detections: list[Detection]
    frame: Any
    labels: Any
    classes: list[str]
    seconds: float

    def of(self, key: str) -> list[Detection]:
        """The detections of one class, most confident first."""
        return sorted((d for d in self.detections if d.key == key), key=lambda d: -d.confidence)


class Perception:
    """One segmentation backend and the steps after it."""

    def __init__(self, segmenter: Segmenter) -> None:
        self.segmenter = segmenter

    @property
    def name(self) -> str:
        """The backend's name."""
        return self.segmenter.name

    @classmethod
    def create(cls, name: str, bodies: dict[str, int], robot_body: int, of: dict[str, str]) -> Perception:
        """A backend by name: "net" (the trained checkpoint) or "oracle" (the segmentation buffer).

        The net tells apart only the kinds the scene holds (of: scene object name → lexicon key): the world
        says what exists, the cameras where.
        """
        check_backend(name)
        if name == "net":
            return cls(NetSegmenter(kinds=sorted(set(of.values()))))
        return cls(OracleSegmenter(bodies, robot_body, of))

    def look(self, frame: Any, ignore: Any = None) -> Seen:
        """Segment one frame, correct its labels with the depth, and locate every object in it.

        ignore: pixels (H×W bool) to take for background whatever they show, e.g. what the hand holds.
        """
        t = time.perf_counter()
        labels, probability = self.segmenter.segment(frame)
        labels = on_the_table(frame, labels, self.segmenter.classes)
        if ignore is not None:
            labels = np.where(ignore, 0, labels)
        detections = locate(frame, labels, probability, self.segmenter.classes)
        return Seen(detections, frame, labels, self.segmenter.classes, time.perf_counter() - t)
