"""How the controller sees the table: where an object to grasp is, and where everything is.

Places are planned from what it sees.  The engine gives the controller perception on the cameras
(`eyes.Eyes`); alone, it reads the simulator's own poses.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

from nlrp_repl.domain import Footprint
from nlrp_repl.robot.sim import Sim


class Sight(Protocol):
    """What the controller asks of whatever sees for it."""

    def locate(self, key: str) -> Footprint:
        """Where scene object `key` is, to grasp it; Unreachable when it cannot be told."""
        ...

    def survey(self, place: str | None = None) -> Mapping[str, Footprint]:
        """The objects on the table by scene name (making sure of `place`, if named)."""
        ...


class SimulatorSight:
    """The simulator's own poses: what the controller sees when no perception is given."""

    def __init__(self, sim: Sim) -> None:
        self.sim = sim

    def locate(self, key: str) -> Footprint:
        """The object's footprint in the simulator."""
        return self.sim.footprint(key)

    def survey(self, place: str | None = None) -> dict[str, Footprint]:
        """Every object's footprint in the simulator."""
        return {k: self.sim.footprint(k) for k in self.sim.object_keys()}
