"""What the cameras see of the simulator: link frames, TinyRenderer images, and shapes only seen (markers)."""

from __future__ import annotations

from typing import Any

import numpy as np


class Rendering:
    """Sim's part for the cameras."""

    p: Any
    pb: Any
    robot: int

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        """A robot link's frame now: its position [m] and rotation matrix (a camera's mount)."""
        state = self.p.getLinkState(self.robot, link, computeForwardKinematics=True)
        rot = np.array(self.p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]), rot

    def camera_image(
        self,
        size: tuple[int, int],
        view: tuple[list[float], list[float], list[float]],
        lens: tuple[float, float, float],
        light: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A TinyRenderer (CPU) image of `size` (width, height) from `view` (eye, target, up) through `lens`.

        lens: the vertical field of view [deg], near and far [m]; light: getCameraImage's light arguments.
        Returns RGBA (H×W×4 uint8), the depth buffer (H×W, 0-1), each pixel's body id and link index
        packed (H×W int64, -1 for none) and the view matrix (4×4, base frame to camera).
        """
        p = self.p
        width, height = size
        fov_deg, near, far = lens
        view_matrix = p.computeViewMatrix(*view)
        proj = p.computeProjectionMatrixFOV(fov_deg, width / height, near, far)
        _, _, rgba, depth, seg = p.getCameraImage(
            width,
            height,
            view_matrix,
            proj,
            renderer=self.pb.ER_TINY_RENDERER,
            flags=self.pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
            **(light or {}),
        )
        return (
            np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4)),
            np.reshape(np.asarray(depth, dtype=np.float64), (height, width)),
            np.reshape(np.asarray(seg, dtype=np.int64), (height, width)),
            np.array(view_matrix).reshape(4, 4).T,
        )

    def add_marker(self, half_extents_m: list[float] | None = None, radius_m: float | None = None) -> int:
        """A shape that is only seen (a box of half extents, else a ball of radius), out of sight; its body id."""
        p = self.p
        if half_extents_m is not None:
            shape = p.createVisualShape(p.GEOM_BOX, halfExtents=half_extents_m)
        else:
            shape = p.createVisualShape(p.GEOM_SPHERE, radius=radius_m)
        return int(p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape, basePosition=[0, 0, -1]))

    def put_body(self, body: int, position: list[float], yaw_rad: float) -> None:
        """Teleport a body (a marker) to a position [m], turned about the vertical."""
        self.p.resetBasePositionAndOrientation(body, position, self.p.getQuaternionFromEuler([0, 0, yaw_rad]))

    def set_colour(self, body: int, rgba: list[float]) -> None:
        """Colour a body (its base) as seen by the cameras."""
        self.p.changeVisualShape(body, -1, rgbaColor=rgba)
