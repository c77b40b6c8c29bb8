"""Transcripts: recorded sessions that replay as tests.

A transcript is plain text, readable and diffable: the scene, then each input (after `> `, or a
`:` command) with its expected outcome indented under it — structured facts, not terminal text:

    # Teach a word, use it at once.
    scene: tabletop

    > yank means grab
      status: taught
      taught: yank = Grab (events)

    > yank the bottle then put it in the box
      status: done
      clause: Grab object=Bottle
      clause: Place object=Bottle place=Box relation=In
      in: Bottle Box
      holding: none

A `perception: oracle` line after the scene replays with the oracle backend (default: net); a
`jitter: SEED` line replays on the scene perturbed from SEED (`nlrp replay --jitter SEED` overrides it).
Facts: `status`, `clause` (event and its fields; path as 0.3m / 15deg), `taught`, `reason` (`~text` means
"contains"), `answer` (to a question; `~text` too), `holding`, `in: OBJECT CONTAINER`, `on: OBJECT SUPPORT`
(`on: X Table` for the objects the input names), `next_to: A B` (either order: side by side, at most 6 cm
apart, for the objects the input names), `tcp: x y z ±tol` [m], `moved: dx dy dz ±tol` [m] (how far the TCP
went during this input), `joint: N angle ±tol` [deg] (a joint the input names), `yaw: angle ±tol` [deg] (the
hand's heading, after a turn of the gripper), `gripper: open|closed|partly open` (after opening or closing
it), `open: OBJECT share ±tol` (how far a drawer is open: 0 shut, 1 all the way). What a user cares about
after a task-level input is what is held and what is in or on what, so recording leaves out `tcp` there; the
position is the point of an operational or joint one. An input may end with `[stop after 0.5 s]` (stop the
motion after that much simulated time, as a user typing `stop` would), or start with `(spoken)` (the text came
from speech: replay needs no audio). `:restart` starts a new session on the same learned words.

This module reads and writes the files; `facts` says what a turn produced, `replay` plays them back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nlrp_repl.commands import CommandResult
from nlrp_repl.domain import Reply
from nlrp_repl.errors import NlrpError
from nlrp_repl.facts import fact_problem, facts, recorded

_STOP = re.compile(r"\s*\[stop after (\d+(?:\.\d+)?) s\]\s*$")


_STOP_MARK = "[stop after"


_SPOKEN = "(spoken) "


@dataclass
class Turn:
    """One input line and the facts expected after it (each with its line number)."""

    line: int
    text: str
    spoken: bool = False
    stop_after_s: float | None = None
    expects: list[tuple[int, str, str]] = field(default_factory=list)

    def header(self) -> str:
        """The input line as written in the file."""
        prefix = _SPOKEN if self.spoken else ""
        marker = "" if self.text.startswith(":") else "> "
        suffix = f"  [stop after {self.stop_after_s:g} s]" if self.stop_after_s is not None else ""
        return f"{prefix}{marker}{self.text}{suffix}"


@dataclass
class Transcript:
    """A parsed transcript file: leading comments, the scene, the turns."""

    path: Path
    scene: str = "tabletop"
    perception: str = "net"
    comments: list[str] = field(default_factory=list)
    turns: list[Turn] = field(default_factory=list)
    jitter: int | None = None
    """Replay on the scene perturbed from this seed (a `jitter:` line), None for the scene as written."""


@dataclass(frozen=True)
class Mismatch:
    """A fact that replay did not reproduce: where it is, what was expected, what happened."""

    path: Path
    line: int
    expected: str
    actual: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: expected {self.expected!r}, got {self.actual!r}"


def parse(path: Path) -> Transcript:
    """Read a transcript file (NlrpError naming file:line for a line it cannot read)."""
    t = Transcript(Path(path))
    has_scene = False
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise NlrpError(f"cannot read transcript {path}: {exc.strerror if isinstance(exc, OSError) else exc}") from None
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.rstrip()
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if not t.turns:
                t.comments.append(stripped)
            continue
        if not t.turns and _setting(t, line, n):
            has_scene = has_scene or line.startswith("scene:")
            continue
        if not line.startswith((" ", "\t")):
            t.turns.append(_turn(path, line, n))
            continue
        if not t.turns or ":" not in stripped:
            raise NlrpError(f"{path}:{n}: a fact is 'key: value' under an input; got {stripped!r}")
        key, value = (s.strip() for s in stripped.split(":", 1))
        problem = fact_problem(key, value)
        if problem:
            raise NlrpError(f"{path}:{n}: {problem}")
        t.turns[-1].expects.append((n, key, value))
    if not has_scene:
        raise NlrpError(f"{path}: no 'scene:' line; a transcript starts with one, e.g. 'scene: tabletop'")
    if not t.turns:
        raise NlrpError(f"{path}: no inputs to replay (an input line starts with '> ' or ':')")
    return t


def _setting(t: Transcript, line: str, n: int) -> bool:
    """Read a `scene:`, `perception:` or `jitter:` line before the first input; False for any other line."""
    name, _, value = line.partition(":")
    value = value.strip()
    if name == "scene":
        t.scene = value
    elif name == "perception":
        if value not in ("net", "oracle"):
            raise NlrpError(f"{t.path}:{n}: perception is 'net' or 'oracle'; got {value!r}")
        t.perception = value
    elif name == "jitter":
        if not value.isdigit():
            raise NlrpError(f"{t.path}:{n}: jitter is a seed, a whole number; got {value!r}")
        t.jitter = int(value)
    else:
        return False
    return True


def _turn(path: Path, line: str, n: int) -> Turn:
    """An input line: `> text` or `:command`, perhaps `(spoken)` before it and `[stop after S s]` after it."""
    spoken = line.startswith(_SPOKEN)
    body = line[len(_SPOKEN) :] if spoken else line
    stop = _STOP.search(body)
    if stop is None and _STOP_MARK in body:
        raise NlrpError(
            f"{path}:{n}: a stop marker is '[stop after SECONDS s]' at the end of the input, SECONDS a"
            f" number such as 0.5; got {body[body.index(_STOP_MARK) :]!r}"
        )
    stop_after = float(stop.group(1)) if stop else None
    body = body[: stop.start()] if stop else body
    if body.startswith("> "):
        return Turn(n, body[2:].strip(), spoken, stop_after)
    if body.startswith(":"):
        return Turn(n, body.strip(), spoken, stop_after)
    raise NlrpError(f"{path}:{n}: an input starts with '> ' or ':', a fact is indented; got {line!r}")


def format_transcript(t: Transcript) -> str:
    """The text of a transcript file."""
    lines = [
        *t.comments,
        f"scene: {t.scene}",
        *([f"perception: {t.perception}"] if t.perception != "net" else []),
        *([f"jitter: {t.jitter}"] if t.jitter is not None else []),
        "",
    ]
    for turn in t.turns:
        lines.append(turn.header())
        lines.extend(f"  {k}: {v}" for _, k, v in turn.expects)
        lines.append("")
    return "\n".join(lines)


def write(t: Transcript) -> None:
    """Write a transcript atomically (a crash never leaves half a file)."""
    tmp = t.path.with_suffix(t.path.suffix + ".tmp")
    try:
        tmp.write_text(format_transcript(t), encoding="utf-8")
        tmp.replace(t.path)
    except OSError as exc:
        raise NlrpError(f"cannot write transcript {t.path}: {exc.strerror}") from None


class Recorder:
    """Records a live session turn by turn (`:record FILE`); the file is rewritten after every turn."""

    def __init__(
        self, path: Path, scene: str, comment: str = "# Recorded in the nlrp console.", perception: str = "net"
    ) -> None:
        self.transcript = Transcript(Path(path), scene, perception, [comment])
        write(self.transcript)

    def add(
        self,
        text: str,
        reply: Reply | None,
        result: CommandResult | None,
        world: dict[str, Any] | None,
        spoken: bool = False,
        stop_after_s: float | None = None,
    ) -> None:
        """Append one turn with the facts it produced, and save."""
        turn = Turn(0, text, spoken, stop_after_s, [(0, k, v) for k, v in recorded(reply, facts(reply, result, world))])
        self.transcript.turns.append(turn)
        write(self.transcript)
