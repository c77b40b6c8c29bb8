"""Cameras: the one in the hand and the bird's-eye one; RGB, depth [m] and segmentation, and PNG files."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nlrp_repl.errors import NlrpError
from nlrp_repl.robot.sim import Sim
from nlrp_repl.scene import Camera


@dataclass(frozen=True)
class Frame:
    """One rendered view of a camera.

    RGB (H×W×3 uint8), depth in metres (H×W), segmentation body ids (H×W, -1 for none), the
    intrinsics (fx, fy, cx, cy in pixels) and the camera-to-base transform (4×4; the camera
    looks along its -z, OpenGL style).
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    segmentation: np.ndarray
    intrinsics: tuple[float, float, float, float]
    camera_to_base: np.ndarray


def _view(sim: Sim, cam: Camera) -> tuple[list[float], list[float], list[float]]:
    if cam.link is None:
        assert cam.eye is not None and cam.target is not None
        return list(cam.eye), list(cam.target), list(cam.up)
    pos, rot = sim.link_pose(sim.links[cam.link])
    eye = pos + rot @ np.array(cam.offset)
    if any(cam.tilt_deg):
        rot = rot @ _rotation_xyz(np.radians(cam.tilt_deg))
    forward = rot[:, 2]
    up = rot[:, 0]
    return list(eye), list(eye + forward * 0.1), list(up)


def _rotation_xyz(angles_rad: np.ndarray) -> np.ndarray:
    """The rotation by the angles about x, then y, then z (of the frame turned so far)."""
    out = np.eye(3)
    for axis, angle in enumerate(angles_rad):
        c, s = np.cos(angle), np.sin(angle)
        i, j = (axis + 1) % 3, (axis + 2) % 3
        r = np.eye(3)
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
        out = out @ r
    return out


def render(sim: Sim, cam: Camera, light: dict[str, Any] | None = None) -> Frame:
    """Render one camera with pybullet's TinyRenderer (CPU); `light`: getCameraImage's light arguments.

    Without `light`, the scene's light direction if it has one (a jittered scene does), else the renderer's.
    """
    if light is None and sim.scene.light_direction is not None:
        light = {"lightDirection": list(sim.scene.light_direction)}
    rgba, zbuf, seg_ids, view_m = sim.camera_image(
        (cam.width, cam.height), _view(sim, cam), (cam.fov_deg, cam.near_m, cam.far_m), light
    )
    near, far = cam.near_m, cam.far_m
    depth_m = far * near / (far - (far - near) * zbuf)
    body = np.where(seg_ids >= 0, seg_ids & ((1 << 24) - 1), -1)
    fy = cam.height / (2 * np.tan(np.radians(cam.fov_deg) / 2))
    intrinsics = (fy, fy, cam.width / 2, cam.height / 2)
    return Frame(rgba[:, :, :3].copy(), depth_m, body, intrinsics, np.linalg.inv(view_m))


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write an H×W×3 uint8 RGB image as a PNG (encoded by OpenCV, written atomically)."""
    import cv2

    ok, encoded = cv2.imencode(".png", np.ascontiguousarray(rgb[:, :, ::-1]))  # OpenCV's order is BGR
    if not ok:
        raise NlrpError(f"cannot encode the snapshot {path} as a PNG (an image of shape {rgb.shape})")
    png = encoded.tobytes()
    tmp = path.with_suffix(".tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_bytes(png)
        tmp.replace(path)
    except OSError as exc:  # a full disk, a folder gone read-only: no 0-byte .tmp is left behind
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise NlrpError(f"cannot write the snapshot {path}: {exc.strerror or exc}") from None
