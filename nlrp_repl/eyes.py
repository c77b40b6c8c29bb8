"""The robot's eyes: a perception backend on the robot's cameras.

Looking; finding where an object to grasp is (looking again from the viewing pose when the arm is
in the way); surveying the table for places ("in the box", "next to the book"); and the objects in
view, as grounding candidates.

Which scene body a detection is, is the simulator's bookkeeping (the nearest body of its kind, when
a scene holds several); where it is, and how big, is perception's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np

from nlrp_repl.domain import Footprint
from nlrp_repl.errors import Unreachable, listing
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.perception import Perception, Seen
from nlrp_repl.perception.locate import deproject

HELD_M = 0.18
"""Points this near the fingers, while the hand holds something, are what it holds (a held bottle
hangs up to 14 cm below them)."""
BIRD_OFFSET_M = (0.0017, -0.0033)
"""Where the bird's-eye camera puts an object's centre, off the true one, base frame x and y [m]: measured
over 12 objects (oracle and net masks, nominal and jittered scenes), give or take 1.5 mm.  A 7 cm cup
leaves the fingers 5 mm each side, so a grasp is aimed at the corrected centre."""
FRAGMENT_SHARE = 0.25
"""A detection with less than this share of another's pixels, of the same body, is a fragment of it."""
SAME_OBJECT_M = 0.06
"""A detection this near a body's position is that body (when a scene holds several of a kind)."""


def _better(d: Any, other: Any) -> bool:
    """Of two detections of one body: the whole one, unless it is a fragment of the other.

    A box the arm hides in part leaves a speck of its floor between the fingers that is seen whole;
    the speck is not the box.
    """
    size, other_size = int(d.pixels.sum()), int(other.pixels.sum())
    if min(size, other_size) < FRAGMENT_SHARE * max(size, other_size):
        return size > other_size
    return (d.graspable, size) > (other.graspable, other_size)


TOP_BAND_M = 0.015
"""An object's colour is that of its pixels this near its top: of a stack, the top block's, not the sides'."""


def _top_colour(frame: Any, d: Any) -> np.ndarray:
    """The mean colour (0-255) of a detection's pixels near its top (all of them, if too few are)."""
    rows, cols = np.nonzero(d.pixels)
    top = deproject(frame, rows, cols)[:, 2] > d.top_m - TOP_BAND_M
    chosen = (rows[top], cols[top]) if top.sum() >= 5 else (rows, cols)
    return np.asarray(frame.rgb[chosen].mean(axis=0))


def _apart_m(body: Footprint, d: Any) -> float:
    """How far a detection is from a body: across the table, and between their tops [m].

    Seen from above, a stack of two blocks is one region as high as the upper one: that one it is.
    """
    return float(np.linalg.norm(body.center[:2] - d.center[:2])) + abs(body.top_m - d.top_m)


class Eyes:
    """Perception on one robot's cameras, with one backend ("net" or "oracle")."""

    def __init__(self, robot: Any, backend: str) -> None:
        self.robot = robot
        self._backend = backend
        self._perception: Perception | None = None

    @property
    def backend(self) -> str:
        """The backend's name."""
        return self._backend

    @backend.setter
    def backend(self, name: str) -> None:
        self._backend, self._perception = name, None

    @property
    def perception(self) -> Perception:
        """The backend, built on first use (the net loads its ONNX model into OpenCV)."""
        if self._perception is None:
            sim = self.robot.sim
            bodies = {k: sim.bodies[k] for k in sim.object_keys()}
            of = {o.key: o.of for o in sim.scene.objects}
            self._perception = Perception.create(self._backend, bodies, sim.robot, of)
        return self._perception

    def look(self, camera: str = "bird") -> Seen:
        """What perception sees now from one camera (not what the hand holds: see `_in_hand`)."""
        frame = self.robot.frames([camera])[camera]
        return self.perception.look(frame, self._in_hand(frame))

    def _in_hand(self, frame: Any) -> Any:
        """While the hand holds something, the pixels within HELD_M of the fingers (else None).

        That is its load, no object on the table: taken for one, it would stretch the box it hangs over.
        """
        if self.robot.holding is None:
            return None
        tcp = self.robot.kin.fk(self.robot.sim.arm_q()).translation
        rows, cols = np.indices(frame.depth_m.shape).reshape(2, -1)
        near = np.linalg.norm(deproject(frame, rows, cols) - tcp, axis=1) < HELD_M
        return near.reshape(frame.depth_m.shape)

    def kind_of(self, name: str) -> str:
        """The lexicon key of a scene object ("RedCup" is a "Cup")."""
        return next((o.of for o in self.robot.scene.objects if o.key == name), name)

    def looks(self, what: str, move: bool = True) -> Iterator[tuple[str, Seen]]:
        """Looks, each taken only if the one before was not enough.

        The bird's-eye and hand cameras from where the arm is; then, after moving to the viewing
        pose high over the table, the hand camera and the bird's-eye again.  While the hand holds
        something, the hand camera only last, from the viewing pose: what it holds fills much of its view
        (and is no object on the table).
        move=False: only from where the arm is.
        """
        hand = self.robot.holding is None and "hand" in self.robot.scene.cameras
        yield "bird", self.look("bird")
        if hand:
            yield "hand", self.look("hand")
        if not move or "view" not in self.robot.scene.poses_deg:  # a scene without a viewing pose: no swing
            return
        outcome = self.robot.execute(self.robot.controller.view_plan())
        if outcome.status != "done":
            raise Unreachable(f"could not move to look for {what}: {outcome.reason}")
        if hand:
            yield "hand", self.look("hand")
        yield "bird", self.look("bird")
        if not hand and "hand" in self.robot.scene.cameras:
            # holding something, the arm over the table may hide the place from the bird's-eye camera: as a
            # last look, the hand camera from high up, with what the hand holds masked out (see `_in_hand`)
            yield "hand", self.look("hand")

    def locate(self, key: str) -> Footprint:
        """Where an object to grasp is, from what the cameras see; Unreachable when they cannot tell."""
        problems: list[str] = []
        seen_keys: set[str] = set()
        for camera, seen in self.looks(f"the {key}"):
            seen_keys |= {d.key for d in seen.detections}
            d = self.detection_of(key, seen)
            if d is not None and d.graspable:
                if camera == "bird":  # where it is, not where the bird's-eye camera's pixels put it
                    return dataclasses.replace(d, center=d.center - np.array([*BIRD_OFFSET_M, 0.0]))
                return d  # a Detection is a Footprint
            if d is not None:
                problems.append(f"the {camera} camera sees it, but {d.problem}")
        if problems:
            raise Unreachable(f"the {key} cannot be grasped from what I see: {'; '.join(dict.fromkeys(problems))}")
        raise Unreachable(
            f"I cannot see the {key} from the bird's-eye or the hand camera ({self._backend} perception);"
            f" I see: {listing(sorted(seen_keys)) if seen_keys else 'nothing I know'}"
        )

    def detection_of(self, key: str, seen: Seen) -> Any:
        """The detection of scene object `key` in one look (a graspable one first); None if unseen."""
        kind = self.kind_of(key)
        found = seen.of(kind)
        if not found:
            return None
        if sum(o.of == kind for o in self.robot.scene.objects) == 1:
            return next((d for d in found if d.graspable), found[0])
        body = self.robot.sim.footprint(key)
        d = min(found, key=lambda d: _apart_m(body, d))
        return d if _apart_m(body, d) < SAME_OBJECT_M else None

    def survey(self, place: str | None = None) -> dict[str, Any]:
        """The objects on the table (but the held one) by scene name, as detections; places are planned from it."""
        return {name: d for name, (_, d) in self._survey(place).items()}

    def _survey(self, place: str | None = None) -> dict[str, tuple[Seen, Any]]:
        """Each object's first whole sighting (else its first partial one), with the look it came from.

        As many looks as it takes to see `place` (or, none named, every object) and all else that
        is seen whole.
        """
        objects = [o for o in self.robot.scene.objects if o.key != self.robot.holding]
        best: dict[str, tuple[Seen, Any]] = {}
        # holding something and no place named (putting it down here): no swing over the table to look
        move = place is not None or self.robot.holding is None
        for _, look in self.looks(f"the {place}" if place else "the objects", move):
            for name, d in self._names(look, objects).items():
                if name not in best or (d.graspable and not best[name][1].graspable):
                    best[name] = (look, d)
            enough = place in best if place else len(best) == len(objects)
            if enough and all(d.graspable for _, d in best.values()):
                break  # nothing seen only in part (the arm in the way, or cut off by the image's edge)
        return best

    def _names(self, look: Seen, objects: list[Any]) -> dict[str, Any]:
        """A look's detections by scene name: each to the body of its kind nearest it (of two, the better)."""
        sim = self.robot.sim
        named: dict[str, Any] = {}
        for d in look.detections:
            names = [o.key for o in objects if o.of == d.key]
            if not names:
                continue
            name = min(names, key=lambda n: _apart_m(sim.footprint(n), d))
            if name not in named or _better(d, named[name]):
                named[name] = d
        return named

    def candidates(self, lexicon: Lexicon) -> list[Any]:
        """What the cameras see, from looks the arm hides nothing from, as grounding candidates."""
        from nlrp_repl.grounding import Candidate, colour_name

        return [
            Candidate(name, d.key, d, colour_name(_top_colour(look.frame, d), lexicon))
            for name, (look, d) in self._survey().items()
        ]
