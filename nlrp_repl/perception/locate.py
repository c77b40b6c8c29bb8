"""From a label image and depth to objects on the table: OpenCV on each mask, deprojection to the base frame.

Each connected region of one class is one object.  Its pixels are deprojected with the camera
intrinsics and pose; a minimum-area rectangle of their base-frame x, y gives the centre, the heading
of the narrow side and both extents; the top is the 99th percentile of their heights (objects rest on
the table, z = 0).  A region too small is dropped; one cut by the image border is marked, so that
it is not grasped from a partial view (the controller refuses objects wider than the opening).

Before that the depth corrects the labels: a pixel the depth puts on the table top is the table,
whatever its label (a network's masks spill a pixel onto the table round each object, which would
make it look wider and pull its centre).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from nlrp_repl.domain import Footprint

MIN_PIXELS = 40
"""Fewer pixels than this is noise, not an object (from the bird's-eye camera a pixel is about 5 mm)."""
TABLE_Z_M = 0.0
EDGE_PX = 3
"""A region this near the image border may go on beyond it (a network's labels fade a pixel or two
before the border)."""
ON_TABLE_M = 0.004
"""A point this close to the table top is the table (the box's floor is 8 mm up, a lying book 3 cm)."""
ABOVE_THE_REST_M = 0.05
"""In a region beside the arm, points this far above its median height are the arm (objects here are
at most 17 cm tall and seen mostly from above: their median is high when they are)."""
HIDDEN_PIXELS = 3
"""More of an object's pixels than this beside the arm's: the arm may hide part of it (its pose would be off)."""


@dataclass(frozen=True)
class Detection(Footprint):
    """One object perception found: where it is and how big (its footprint), its class, whether it can be grasped.

    pixels: its mask (H×W bool) in the image it came from; confidence: the mean class probability
    over the mask (1.0 for the oracle); problem: why it cannot be grasped from this view, or None.
    """

    key: str
    confidence: float
    pixels: np.ndarray
    rect_px: tuple[tuple[float, float], tuple[float, float], float]
    problem: str | None = None

    @property
    def graspable(self) -> bool:
        """Whether nothing rules out a grasp."""
        return self.problem is None


def deproject(frame: Any, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Pixels (row, col) with the frame's depth → points in the base frame (N×3)."""
    fx, fy, cx, cy = frame.intrinsics
    z = frame.depth_m[rows, cols]
    x = (cols + 0.5 - cx) / fx * z
    y = -(rows + 0.5 - cy) / fy * z
    return np.stack([_to_base(frame, i, x, y, z) for i in range(3)], axis=1)


def _to_base(frame: Any, i: int, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Base-frame coordinate i of camera points (x, y, depth z; the OpenGL camera looks along -z, y up).

    Element by element, not a BLAS product: that would leave OpenBLAS's threads spinning beside the
    net's on a small machine (beside torch's, it doubled the net's time per image).
    """
    row = frame.camera_to_base[i]
    return row[0] * x + row[1] * y - row[2] * z + row[3]


def heights(frame: Any) -> np.ndarray:
    """Each pixel's height above the table top [m] (H×W), from the depth."""
    fx, fy, cx, cy = frame.intrinsics
    z = frame.depth_m
    h, w = z.shape
    x = ((np.arange(w) + 0.5 - cx) / fx)[None, :] * z
    y = -((np.arange(h) + 0.5 - cy) / fy)[:, None] * z
    return _to_base(frame, 2, x, y, z) - TABLE_Z_M


def on_the_table(frame: Any, labels: np.ndarray, classes: list[str], height: np.ndarray | None = None) -> np.ndarray:
    """The labels with every object pixel that the depth puts on the table top made background.

    height: the frame's `heights`, where the caller has them already.
    """
    objects = np.isin(labels, [i for i, c in enumerate(classes) if i and not c.startswith("_")])
    return np.where(objects & ((heights(frame) if height is None else height) < ON_TABLE_M), 0, labels)


def locate(frame: Any, labels: np.ndarray, probability: np.ndarray, classes: list[str]) -> list[Detection]:
    """Every object in a label image (class index per pixel; 0 is background) of one camera frame."""
    import cv2

    out: list[Detection] = []
    height, width = labels.shape
    robot = classes.index("_robot") if "_robot" in classes else -1
    near_robot = cv2.dilate((labels == robot).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    for index, key in enumerate(classes):
        if index == 0 or key.startswith("_"):  # background and non-object classes (the robot)
            continue
        mask = (labels == index).astype(np.uint8)
        if not mask.any():
            continue
        count, regions, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        for region in range(1, count):
            if stats[region, cv2.CC_STAT_AREA] < MIN_PIXELS:
                continue
            pixels = regions == region
            rows, cols = np.nonzero(pixels)
            points = deproject(frame, rows, cols)
            x, y, w, h = (int(v) for v in stats[region, :4])
            problem = None
            if min(x, y, width - x - w, height - y - h) < EDGE_PX:
                problem = "it is cut off at the edge of the image"
            elif (near_robot & pixels).sum() > HIDDEN_PIXELS:
                problem = "the arm hides part of it"
                # beside the arm, what stands well above the rest of the region is the arm taken for it
                points = points[points[:, 2] <= np.median(points[:, 2]) + ABOVE_THE_REST_M]
            out.append(_detection(key, points, pixels, float(probability[pixels].mean()), problem, cv2))
    return out


def _detection(
    key: str, points: np.ndarray, pixels: np.ndarray, confidence: float, problem: str | None, cv2: Any
) -> Detection:
    (cx, cy), (a, b), angle = cv2.minAreaRect(points[:, :2].astype(np.float32))
    # the rectangle's first side lies along `angle`; the narrow side's direction is across the other one
    narrow, wide = (a, b) if a < b else (b, a)
    side_angle = math.radians(angle) if a < b else math.radians(angle) + math.pi / 2
    yaw = (side_angle + math.pi / 2) % math.pi - math.pi / 2
    top = float(np.percentile(points[:, 2], 99))
    center = np.array([cx, cy, (top + TABLE_Z_M) / 2])
    ys, xs = np.nonzero(pixels)
    rect_px = cv2.minAreaRect(np.stack([xs, ys], axis=1).astype(np.float32))
    (w_px, h_px) = rect_px[1]  # through the pixels' centres: a square fills a little over 1 of it
    fill = float(xs.size / max(w_px * h_px, 1.0))
    return Detection(
        center, yaw, float(narrow), float(wide), TABLE_Z_M, top, key, confidence, pixels, rect_px, problem, fill=fill
    )
