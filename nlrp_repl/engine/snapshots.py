"""Snapshots: one PNG per camera, and what perception sees from the bird's-eye camera, annotated."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


class Snapshots:
    """The snapshots of one session: the folder they go to after each command, the files written, their count."""

    def __init__(self, directory: str | Path | None) -> None:
        self.directory = Path(directory) if directory else None
        """Where snapshots are written after every command (`--snapshots DIR`); None: only on `:snapshot`."""
        self.paths: list[str] = []
        """Every file written so far, in order."""
        self.count = 0
        """Commands carried out and snapshots taken: the number in the next files' names."""

    def after_command(self, robot: Any, look: Callable[[str], Any], chosen: str | None) -> tuple[str, ...]:
        """The files written after a command (none without a folder); `chosen`: the kind to mark as grabbed."""
        self.count += 1
        return self._write(robot, look, self.directory, chosen) if self.directory is not None else ()

    def take(self, robot: Any, look: Callable[[str], Any], directory: Path | None = None) -> list[str]:
        """Write one snapshot per camera now (to `directory`, else the snapshot folder, else ./snapshots)."""
        self.count += 1
        return list(self._write(robot, look, directory or self.directory or Path("snapshots")))

    def _write(
        self, robot: Any, look: Callable[[str], Any], directory: Path, chosen: str | None = None
    ) -> tuple[str, ...]:
        from nlrp_repl.perception.annotate import annotate
        from nlrp_repl.robot.cameras import write_png

        paths = [str(p) for p in robot.snapshot(directory, self.count)]
        seen = look("bird")
        annotated = Path(directory) / f"{self.count:04d}-seen.png"
        write_png(annotated, annotate(seen.frame.rgb, seen.detections, seen.classes, chosen))
        paths.append(str(annotated))
        self.paths.extend(paths)
        return tuple(paths)
