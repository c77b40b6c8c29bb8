"""Snapshot writing: one PNG per camera, and what perception sees from the bird's-eye camera, annotated."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


def write_snapshots(
    robot: Any, look: Callable[[str], Any], directory: Path, number: int, chosen: str | None = None
) -> tuple[str, ...]:
    """The files written for command `number` (`chosen`: the kind of object to mark as grabbed)."""
    from nlrp_repl.perception.annotate import annotate
    from nlrp_repl.robot.cameras import write_png

    paths = [str(p) for p in robot.snapshot(directory, number)]
    seen = look("bird")
    annotated = Path(directory) / f"{number:04d}-seen.png"
    write_png(annotated, annotate(seen.frame.rgb, seen.detections, seen.classes, chosen))
    paths.append(str(annotated))
    return tuple(paths)
