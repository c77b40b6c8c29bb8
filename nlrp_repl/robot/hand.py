"""What the hand holds, and how: one owner, changed only through its methods.

The Robot owns the one `Hand`; the executor tells it when the fingers take or lose something, the
Robot puts it back with a checkpoint, and a planner may plan as if it held a thing (`supposing`)
for the length of a `with` block.  Everyone else reads it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass


@dataclass(frozen=True)
class HandState:
    """What the hand holds (its lexicon key, None when empty) and how: the TCP's height above its bottom [m]."""

    holding: str | None = None
    grasp_offset_m: float = 0.0


EMPTY = HandState()


class Hand:
    """The gripper's load: what it holds and how it was taken."""

    def __init__(self) -> None:
        self._state = EMPTY

    @property
    def state(self) -> HandState:
        """What the hand holds now and how, as a value (for checkpoints)."""
        return self._state

    @property
    def holding(self) -> str | None:
        """The lexicon key of the object in the hand, if any."""
        return self._state.holding

    @property
    def grasp_offset_m(self) -> float:
        """For the held object: the TCP's height above the object's bottom [m] (0 when empty)."""
        return self._state.grasp_offset_m

    def grasped(self, key: str, grasp_offset_m: float) -> None:
        """The fingers have closed on `key`, the TCP `grasp_offset_m` above its bottom."""
        self._state = HandState(key, grasp_offset_m)

    def released(self) -> None:
        """The hand holds nothing now (let go of, or slipped out)."""
        self._state = EMPTY

    def restored(self, state: HandState) -> None:
        """The hand is back as it was at a checkpoint."""
        self._state = state

    @contextlib.contextmanager
    def supposing(self, key: str, grasp_offset_m: float) -> Iterator[None]:
        """Plan as if the hand held `key` already (it is no obstacle, and no place); as it was afterwards."""
        saved = self._state
        self._state = HandState(key, grasp_offset_m)
        try:
            yield
        finally:
            self._state = saved
