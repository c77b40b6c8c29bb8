"""Training data rendered by the project itself: domain-randomised scenes, labelled by the simulator.

Labels come from pybullet's segmentation buffer, mapped to lexicon object keys.

Randomised per image: where each object stands and its yaw (if asked, some small ones on or in another
object: a block on a block, a mug in the drawer; see RAISED_SHARE), how far each of its joints is moved (a
drawer shut or open), its colour (within its own range), the table's colour, the light (direction, colour,
ambient/diffuse/specular, shadows), distractor shapes (labelled background; half of them in the colour of
one of the scene's objects, so that colour alone never tells an object: a brown box the teddy bear's size
is not the teddy bear, a red ball is not the red block), the arm's pose, and the bird's-eye camera's
position and aim.  A share of the images is taken with the hand camera from near the viewing pose, where
the robot looks from when the bird's-eye view is not enough.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from nlrp_repl.perception.segmenters import OracleSegmenter
from nlrp_repl.robot.cameras import Frame, render
from nlrp_repl.robot.sim import Sim
from nlrp_repl.scene import Scene

COLOUR_JITTER = 0.12
"""How far each colour channel may stray from the object's own colour."""
DISTRACTORS = 5
"""Distractor shapes made per randomiser; each image shows some of them."""
LOOKALIKE_SHARE = 0.5
"""The share of distractors coloured like one of the scene's objects (the rest: any colour)."""
LOOKALIKE_JITTER = 0.15
BLOCK_LIKE_M = (0.028, 0.056)
"""A distractor box with every edge in this range [m] would be a block (a 4 cm cube, `scenes/blocks.toml`)
in all but name: none is made."""
AREA = ((0.22, 0.78), (-0.5, 0.5))
"""Where objects are put (x, y ranges in the base frame [m])."""
RAISED_SHARE = 0.2
"""The share of the small objects put on or into another object (a block on a block, a mug on a plate or in the
drawer), where what people ask for leaves things.  At 0.25 and 30 epochs (2026-12-17) the net saw the mug in the
open drawer and a block on a tower but lost the tabletop's teddy bear; at 0.2 and 50 epochs (shipped,
2026-12-17) it sees both."""
SMALL_M = 0.1
"""An object whose footprint is no wider than this may be put on another [m]."""
HAND_SHARE = 0.25
"""The share of images taken with the hand camera, the arm near its viewing pose."""
VIEW_JITTER_RAD = 0.06


@dataclass(frozen=True)
class Example:
    """One rendered image with its label image (class indices) and the frame it came from."""

    rgb: np.ndarray
    labels: np.ndarray
    frame: Frame


class Randomiser:
    """Renders randomised examples of one scene (reproducible from its seed).

    classes: the class list to label with (default: the scene's own); hand_share: how many of the
    images come from the hand camera; raised_share: how many small objects are put on or in others.
    """

    def __init__(
        self,
        scene: Scene,
        seed: int,
        classes: list[str] | None = None,
        hand_share: float = HAND_SHARE,
        raised_share: float = RAISED_SHARE,
    ) -> None:
        self.scene = scene
        self.rng = np.random.default_rng(seed)
        self.hand_share = hand_share
        self.raised_share = raised_share
        self.sim = Sim(scene)
        self.keys = self.sim.object_keys()
        of = {o.key: o.of for o in scene.objects}
        self.oracle = OracleSegmenter({k: self.sim.bodies[k] for k in self.keys}, self.sim.robot, of, classes)
        self.distractors = [self._distractor() for _ in range(DISTRACTORS)]
        """Each distractor's body and how far its centre stands above its bottom [m]."""

    @property
    def classes(self) -> list[str]:
        """Class names by index (background, the robot, then the scene's objects)."""
        return self.oracle.classes

    def _distractor(self) -> tuple[int, float]:
        if self.rng.random() < 0.5:
            half = self.rng.uniform(0.01, 0.04, 3)
            while all(BLOCK_LIKE_M[0] <= 2 * h <= BLOCK_LIKE_M[1] for h in half):
                half = self.rng.uniform(0.01, 0.04, 3)
            return self.sim.add_marker(half_extents_m=list(half)), float(half[2])
        radius = float(self.rng.uniform(0.01, 0.03))
        return self.sim.add_marker(radius_m=radius), radius

    def _place_all(self) -> None:
        spots: list[tuple[float, float]] = []
        for key in self.keys:
            for _ in range(100):
                xy = (float(self.rng.uniform(*AREA[0])), float(self.rng.uniform(*AREA[1])))
                if all(math.dist(xy, s) > 0.14 for s in spots):
                    break
            spots.append(xy)
            for joint in self.sim.object_joints.get(key, {}):  # a drawer anywhere from shut to open
                _, lower, upper = self.sim.joint_travel(key, joint)
                self.sim.set_joint(key, joint, float(self.rng.uniform(lower, upper)))
            self.sim.move_object(key, xy, float(self.rng.uniform(-180, 180)))
        if self.raised_share > 0:  # at 0, the random draws are the shipped net's
            self._raise_some()
        for body, half_height in self.distractors:
            xy = (float(self.rng.uniform(0.0, 0.9)), float(self.rng.uniform(-0.7, 0.7)))
            if self.rng.random() < 0.3 or any(math.dist(xy, s) < 0.08 for s in spots):
                xy = (5.0, 5.0)  # out of sight this time
            yaw = float(self.rng.uniform(-math.pi, math.pi))
            # on the table: until 2026-12-25 every centre was put 3 cm up, and 2 cm boxes hung at a block's height
            self.sim.put_body(body, [xy[0], xy[1], half_height + 0.0005], yaw)
            self.sim.set_colour(body, [*self._distractor_colour(), 1.0])

    def _raise_some(self) -> None:
        """Put some small objects on or into others (never one that something was just put on)."""
        bearing: set[str] = set()
        for i in self.rng.permutation(len(self.keys)):
            key = self.keys[int(i)]
            if key in bearing or self.sim.footprint(key).wide_m > SMALL_M or self.rng.random() >= self.raised_share:
                continue
            base = self.keys[int(self.rng.integers(len(self.keys)))]
            if base == key:
                continue
            spots = self.sim.surfaces(base)
            x, y = spots[int(self.rng.integers(len(spots)))]
            x, y = x + float(self.rng.uniform(-0.01, 0.01)), y + float(self.rng.uniform(-0.01, 0.01))
            self.sim.drop_onto(key, (x, y), float(self.rng.uniform(-180, 180)))
            bearing.add(base)

    def _distractor_colour(self) -> np.ndarray:
        """Any colour, or (LOOKALIKE_SHARE) one of the scene's objects' colours, a little off."""
        if self.scene.objects and self.rng.random() < LOOKALIKE_SHARE:
            like = self.scene.objects[int(self.rng.integers(len(self.scene.objects)))]
            jitter = self.rng.uniform(-LOOKALIKE_JITTER, LOOKALIKE_JITTER, 3)
            return np.clip(np.array(like.colour[:3]) + jitter, 0, 1)
        return self.rng.uniform(0, 1, 3)

    def _colours(self) -> None:
        for obj in self.scene.objects:
            base = np.array(obj.colour[:3])
            colour = np.clip(base + self.rng.uniform(-COLOUR_JITTER, COLOUR_JITTER, 3), 0, 1)
            self.sim.set_colour(self.sim.bodies[obj.key], [*colour, 1.0])
        table = np.clip(np.array(self.scene.table_colour[:3]) + self.rng.uniform(-0.25, 0.25, 3), 0, 1)
        self.sim.set_colour(self.sim.table, [*table, 1.0])

    def _arm(self, camera: str) -> None:
        if camera == "hand":
            view = self.sim.named_pose("view")
            self._reset_arm(view + self.rng.normal(0, VIEW_JITTER_RAD, view.size))
            return
        home = self.sim.named_pose("home" if self.rng.random() < 0.5 else "view")
        self._reset_arm(home + self.rng.normal(0, 0.25, home.size))

    def _reset_arm(self, q: np.ndarray) -> None:
        """A random pose kept within the joint limits (the simulator refuses any other)."""
        self.sim.reset_arm(np.clip(q, self.sim.lower, self.sim.upper))

    def _light(self) -> dict[str, object]:
        direction = [*self.rng.uniform(-1, 1, 2), float(self.rng.uniform(0.5, 1.5))]
        return {
            "lightDirection": direction,
            "lightColor": list(self.rng.uniform(0.8, 1.0, 3)),
            "lightAmbientCoeff": float(self.rng.uniform(0.3, 0.7)),
            "lightDiffuseCoeff": float(self.rng.uniform(0.3, 0.7)),
            "lightSpecularCoeff": float(self.rng.uniform(0.0, 0.3)),
            "shadow": int(self.rng.random() < 0.5),
        }

    def _camera(self, name: str = "bird") -> object:
        cam = self.scene.cameras[name]
        if cam.eye is None or cam.target is None:
            return cam
        eye = np.array(cam.eye) + self.rng.normal(0, [0.03, 0.03, 0.05])
        target = np.array(cam.target) + self.rng.normal(0, 0.03, 3)
        return dataclasses.replace(cam, eye=tuple(eye), target=tuple(target))

    def example(self) -> Example:
        """One new randomised image and its labels."""
        camera = "hand" if self.hand_share and self.rng.random() < self.hand_share else "bird"
        self._place_all()
        self._colours()
        self._arm(camera)
        frame = render(self.sim, self._camera(camera), self._light())  # type: ignore[arg-type]
        labels, _ = self.oracle.segment(frame)
        return Example(frame.rgb, labels, frame)

    def examples(self, n: int) -> Iterator[Example]:
        """N new randomised images."""
        for _ in range(n):
            yield self.example()

    def close(self) -> None:
        """Free the simulator."""
        self.sim.close()


def iou_per_class(predicted: np.ndarray, truth: np.ndarray, n_classes: int) -> list[float]:
    """Intersection over union of each class over a set of label images (nan where a class never occurs)."""
    out = []
    for c in range(n_classes):
        p, t = predicted == c, truth == c
        union = np.logical_or(p, t).sum()
        out.append(float(np.logical_and(p, t).sum() / union) if union else float("nan"))
    return out
