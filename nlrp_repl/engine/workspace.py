"""The robot world of one session: the simulated robot and its eyes, built on first use, and the undo stack."""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from typing import Any

from nlrp_repl.engine.undo import UndoStack
from nlrp_repl.lexicon import Lexicon


class Workspace:
    """The simulated robot of one session (built on first use, so parsing alone stays light), its eyes, its undo."""

    def __init__(self, lexicon: Callable[[], Lexicon], scene: str, perception: str, jitter: int | None) -> None:
        from nlrp_repl.perception.segmenters import check_backend

        self._lexicon = lexicon
        self.scene_name = scene
        self.jitter = jitter
        """The seed every scene of this session is perturbed with (`--jitter SEED`), None for none."""
        self.perception_name = check_backend(perception)
        self._built: Any = None
        """The robot once it is built (None before, and after `close`)."""
        self._eyes: Any = None
        self.last_look: Any = None
        """What the last `look` (`:objects`) saw (a `perception.Seen`): the console completes those objects' names."""
        self.undo = UndoStack()
        self._lock = threading.RLock()

    @property
    def has_world(self) -> bool:
        """Whether the robot world is built (reading `robot` builds it)."""
        return self._built is not None

    @property
    def robot(self) -> Any:
        """The simulated robot, built on first use."""
        with self._lock:
            if self._built is None:
                from nlrp_repl.robot import Robot

                self._built = self._with_eyes(Robot(self.scene_name, self._lexicon(), self.jitter))
            return self._built

    @property
    def eyes(self) -> Any:
        """What the robot sees (perception on its cameras), built with the robot."""
        self.robot  # noqa: B018 - the eyes come with the robot
        return self._eyes

    def _with_eyes(self, robot: Any) -> Any:
        """Grasps and places find their objects through the cameras, not from the simulator's poses."""
        from nlrp_repl.eyes import Eyes

        self._eyes = Eyes(robot, self.perception_name)
        robot.controller.sight = self._eyes
        return robot

    def set_perception(self, name: str) -> None:
        """Switch the backend ("net" or "oracle"); UsageError names the valid ones."""
        from nlrp_repl.perception.segmenters import check_backend

        self.perception_name = check_backend(name)
        if self._built is not None:
            self._eyes.backend = self.perception_name

    def look(self, camera: str = "bird") -> Any:
        """What perception sees now from one camera (a `perception.Seen`; kept as `last_look`)."""
        self.last_look = self.eyes.look(camera)
        return self.last_look

    def load_scene(self, name: str) -> None:
        """Replace the world with a fresh one of scene `name` (SceneError if there is none)."""
        from nlrp_repl.robot import Robot

        robot = self._with_eyes(Robot(name, self._lexicon(), self.jitter))
        self.close()
        self._built, self.scene_name, self.last_look = robot, name, None
        self.undo.drop()

    def reset(self) -> None:
        """Put the world back as it was when the scene was loaded."""
        self.robot.restore(self.robot.initial)
        self.undo.forget_all(self.robot.sim)

    def present(self) -> tuple[str, ...]:
        """The lexicon keys of the objects the scene file puts on the table (what a person is likely to name)."""
        return _scene_kinds(self.scene_name)

    def kind_of(self, name: str) -> str:
        """The lexicon key of a scene object ("RedCup" is a "Cup"); other names are their own."""
        return self._eyes.kind_of(name) if self._built is not None else name

    def stop(self) -> None:
        """Halt the arm within one control tick (safe from any thread)."""
        if self._built is not None:
            self._built.stop()

    def close(self) -> None:
        """Free the simulator."""
        if self._built is not None:
            self._built.close()
            self._built = None


@functools.lru_cache(maxsize=16)
def _scene_kinds(scene_name: str) -> tuple[str, ...]:
    """The lexicon keys of a scene file's objects, read once per scene (asked at every utterance heard)."""
    from nlrp_repl.scene import load_scene

    return tuple(dict.fromkeys(o.of for o in load_scene(scene_name).objects))
