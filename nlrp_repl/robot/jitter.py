"""`--jitter SEED`: a scene a little different from the one written, the same for the same seed.

Each object moves up to 5 mm along x and y and turns up to 5° about the vertical, its friction and
mass change by up to 20 %; each camera moves up to 2 mm and turns up to 0.5° about each of its axes
(the images change; the pose they are deprojected with is the moved one, as after a calibration);
the light comes from up to 15° elsewhere.  Only the Scene changes: the simulator builds whatever
scene it is given, so it stays the one module that touches pybullet.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from nlrp_repl.scene import Camera, Scene, SceneObject

POSITION_M = 0.005
YAW_DEG = 5.0
FRICTION_SHARE = 0.2
MASS_SHARE = 0.2
CAMERA_M = 0.002
CAMERA_DEG = 0.5
LIGHT_DEG = 15.0
RENDERER_LIGHT = (-50.0, 30.0, 100.0)
"""TinyRenderer's light direction when none is given (z up): what a scene without one is lit from."""


def jittered(scene: Scene, seed: int) -> Scene:
    """The scene perturbed reproducibly from `seed` (an explicit generator: nothing global is seeded)."""
    rng = np.random.default_rng(seed)
    objects = tuple(_object(o, rng) for o in scene.objects)
    cameras = {name: _camera(cam, rng) for name, cam in scene.cameras.items()}
    light = _turn(rng, LIGHT_DEG) @ np.array(scene.light_direction or RENDERER_LIGHT, dtype=float)
    return dataclasses.replace(
        scene,
        objects=objects,
        cameras=cameras,
        light_direction=_triple(light),
        jitter=seed,
    )


def _share(rng: np.random.Generator, share: float) -> float:
    return float(1.0 + rng.uniform(-share, share))


def _object(o: SceneObject, rng: np.random.Generator) -> SceneObject:
    dx, dy = rng.uniform(-POSITION_M, POSITION_M, 2)
    return dataclasses.replace(
        o,
        position_xy=(o.position_xy[0] + float(dx), o.position_xy[1] + float(dy)),
        yaw_deg=o.yaw_deg + float(rng.uniform(-YAW_DEG, YAW_DEG)),
        friction=o.friction * _share(rng, FRICTION_SHARE),
        mass_kg=o.mass_kg * _share(rng, MASS_SHARE),
    )


def _turn(rng: np.random.Generator, limit_deg: float) -> np.ndarray:
    """A rotation matrix of up to `limit_deg` about each of x, y and z."""
    rx, ry, rz = (math.radians(a) for a in rng.uniform(-limit_deg, limit_deg, 3))
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return z @ y @ x


def _triple(v: np.ndarray) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _camera(cam: Camera, rng: np.random.Generator) -> Camera:
    shift = rng.uniform(-CAMERA_M, CAMERA_M, 3)
    if cam.link is not None:  # on the hand: moved and turned in its mount
        tilt = rng.uniform(-CAMERA_DEG, CAMERA_DEG, 3)
        return dataclasses.replace(
            cam,
            offset=_triple(np.array(cam.offset) + shift),
            tilt_deg=_triple(np.array(cam.tilt_deg) + tilt),
        )
    assert cam.eye is not None and cam.target is not None
    turn = _turn(rng, CAMERA_DEG)
    eye = np.array(cam.eye) + shift
    target = eye + turn @ (np.array(cam.target) - np.array(cam.eye))
    return dataclasses.replace(cam, eye=_triple(eye), target=_triple(target), up=_triple(turn @ np.array(cam.up)))
