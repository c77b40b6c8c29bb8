"""The undo stack: the world before each of the last commands that moved something."""

from __future__ import annotations

from typing import Any

UNDO_DEPTH = 20
"""How many commands back `:undo` reaches."""


class UndoStack:
    """Simulator checkpoints, newest last; the oldest are forgotten (freed in the simulator) past `depth`."""

    def __init__(self, depth: int = UNDO_DEPTH) -> None:
        self.depth = depth
        self._checkpoints: list[Any] = []

    def __bool__(self) -> bool:
        return bool(self._checkpoints)

    def push(self, checkpoint: Any, sim: Any) -> None:
        """Keep the world before a command that moved something."""
        self._checkpoints.append(checkpoint)
        while len(self._checkpoints) > self.depth:
            sim.forget(self._checkpoints.pop(0).state_id)

    def pop(self) -> Any:
        """The world before the last command that moved something (there must be one)."""
        return self._checkpoints.pop()

    def forget_all(self, sim: Any) -> None:
        """Drop every checkpoint and free it in the simulator."""
        while self._checkpoints:
            sim.forget(self._checkpoints.pop().state_id)

    def drop(self) -> None:
        """Drop every checkpoint without touching the simulator (it is closed or replaced)."""
        self._checkpoints = []
