"""Annotated snapshots, like the paper's figure.

Masks tinted per class with labels, each object's rectangle with its grasp (a bar across the
narrow side, where the fingers close), and the chosen object drawn thick in white.
"""

from __future__ import annotations

import colorsys

import numpy as np

from nlrp_repl.perception.locate import Detection

TINT = 0.45
SCALE = 2
"""Annotated images are drawn at twice the camera's size, so that labels stay readable."""


def class_colour(index: int) -> tuple[int, int, int]:
    """A distinct bright colour per class index (golden-ratio hues)."""
    r, g, b = colorsys.hsv_to_rgb((index * 0.618) % 1.0, 0.85, 1.0)
    return int(r * 255), int(g * 255), int(b * 255)


def annotate(rgb: np.ndarray, detections: list[Detection], classes: list[str], chosen: str | None = None) -> np.ndarray:
    """The image with each detection tinted, outlined by its rectangle and labelled; `chosen` drawn thick in white."""
    import cv2

    out = rgb.astype(np.float64)
    for d in detections:
        tint = np.array(class_colour(classes.index(d.key)), dtype=np.float64)
        out[d.pixels] = (1 - TINT) * out[d.pixels] + TINT * tint
    image = out.clip(0, 255).astype(np.uint8)
    image = np.ascontiguousarray(cv2.resize(image, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST))
    for d in detections:
        colour = class_colour(classes.index(d.key))
        box = (cv2.boxPoints(d.rect_px) * SCALE).astype(np.int32)
        picked = d.key == chosen
        cv2.polylines(image, [box], True, (255, 255, 255) if picked else colour, 2 if picked else 1)
        if d.graspable:
            (cx, cy), (w, h), angle = d.rect_px
            cx, cy = cx * SCALE, cy * SCALE
            across = np.radians(angle if w < h else angle + 90)
            half = (min(w, h) * SCALE / 2 + 8) * np.array([np.cos(across), np.sin(across)])
            ends = np.rint([[cx - half[0], cy - half[1]], [cx + half[0], cy + half[1]]]).astype(int).tolist()
            cv2.line(image, ends[0], ends[1], (255, 255, 255) if picked else (0, 0, 0), 2 if picked else 1)
        x, y = int(box[:, 0].min()), max(8, int(box[:, 1].min()) - 3)
        label = f"{d.key} {d.confidence:.2f}" + ("" if d.graspable else " (no grasp)")
        cv2.putText(image, label, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 2, cv2.LINE_AA)
        cv2.putText(image, label, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
    return image
