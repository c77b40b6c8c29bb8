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
"""

from __future__ import annotations

import math
import re
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nlrp_repl.commands import CommandResult
from nlrp_repl.domain import SDC, Reply
from nlrp_repl.engine import Session
from nlrp_repl.errors import NlrpError
from nlrp_repl.scene import load_scene

_STOP = re.compile(r"\s*\[stop after (\d+(?:\.\d+)?) s\]\s*$")
_STOP_MARK = "[stop after"
FACT_KEYS = (
    "status", "clause", "taught", "reason", "answer", "holding", "in", "on", "next_to",
    "tcp", "moved", "joint", "yaw", "gripper", "open", "output", "error",
)  # fmt: skip
"""The facts a transcript may expect (what `facts` produces)."""
_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_TOLERANCE = rf"(?:\s*±\s*{_NUMBER})?"
_NUMERIC_FACTS = {
    "tcp": (
        re.compile(rf"{_NUMBER}\s+{_NUMBER}\s+{_NUMBER}{_TOLERANCE}"),
        "x y z ±tolerance [m], e.g. 0.3 0 0.4 ±0.01",
    ),
    "moved": (re.compile(rf"{_NUMBER}\s+{_NUMBER}\s+{_NUMBER}{_TOLERANCE}"), "dx dy dz ±tolerance [m]"),
    "joint": (re.compile(rf"\d+\s+{_NUMBER}{_TOLERANCE}"), "JOINT angle ±tolerance [deg], e.g. 4 -125 ±1"),
    "yaw": (re.compile(rf"{_NUMBER}{_TOLERANCE}"), "angle ±tolerance [deg], e.g. 90 ±1"),
    "open": (
        re.compile(rf"\w+\s+{_NUMBER}{_TOLERANCE}"),
        "OBJECT share ±tolerance (0 shut, 1 open), e.g. Drawer 1 ±0.05",
    ),
}
_SPOKEN = "(spoken) "
TCP_TOLERANCE_M = 0.01
OPEN_TOLERANCE = 0.05
"""How near a drawer's expected opening (a share of its travel) the replay must come."""
ANGLE_TOLERANCE_DEG = 1.0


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
        if line.startswith("scene:") and not t.turns:
            t.scene = line.split(":", 1)[1].strip()
            has_scene = True
            continue
        if line.startswith("perception:") and not t.turns:
            t.perception = line.split(":", 1)[1].strip()
            if t.perception not in ("net", "oracle"):
                raise NlrpError(f"{path}:{n}: perception is 'net' or 'oracle'; got {t.perception!r}")
            continue
        if line.startswith("jitter:") and not t.turns:
            seed = line.split(":", 1)[1].strip()
            if not seed.isdigit():
                raise NlrpError(f"{path}:{n}: jitter is a seed, a whole number; got {seed!r}")
            t.jitter = int(seed)
            continue
        if not line.startswith((" ", "\t")):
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
                t.turns.append(Turn(n, body[2:].strip(), spoken, stop_after))
            elif body.startswith(":"):
                t.turns.append(Turn(n, body.strip(), spoken, stop_after))
            else:
                raise NlrpError(f"{path}:{n}: an input starts with '> ' or ':', a fact is indented; got {line!r}")
            continue
        if not t.turns or ":" not in stripped:
            raise NlrpError(f"{path}:{n}: a fact is 'key: value' under an input; got {stripped!r}")
        key, value = (s.strip() for s in stripped.split(":", 1))
        problem = _fact_problem(key, value)
        if problem:
            raise NlrpError(f"{path}:{n}: {problem}")
        t.turns[-1].expects.append((n, key, value))
    if not has_scene:
        raise NlrpError(f"{path}: no 'scene:' line; a transcript starts with one, e.g. 'scene: tabletop'")
    if not t.turns:
        raise NlrpError(f"{path}: no inputs to replay (an input line starts with '> ' or ':')")
    return t


def _fact_problem(key: str, value: str) -> str | None:
    """Why an expected fact cannot be checked (an unknown key, a number that is not one), or None."""
    if key not in FACT_KEYS:
        return f"'{key}' is not a fact a transcript checks; valid: {', '.join(FACT_KEYS)}"
    if key in _NUMERIC_FACTS:
        pattern, form = _NUMERIC_FACTS[key]
        if not pattern.fullmatch(value):
            return f"'{key}: {value}' is not {form}"
    return None


def clause_fact(c: SDC) -> str:
    """A clause as one fact line: the event and the fields that are set."""
    parts = [c.event]
    for name in ("object", "place", "relation", "joint"):
        value = getattr(c, name)
        if value is not None:
            parts.append(f"{name}={value}")
    if c.attributes:
        parts.append(f"attributes={','.join(c.attributes)}")
    if c.place_attributes:
        parts.append(f"place_attributes={','.join(c.place_attributes)}")
    if c.path is not None and "path" not in c.defaults:
        parts.append(f"path={c.path.value:.4g}{c.path.unit}")
    if c.absolute:
        parts.append("absolute")  # a target ("to 20 degrees"), not a step
    if not c.object_known:
        parts.append("object_known=false")
    if c.origin is not None:
        parts.append(f"from={c.origin}")  # a step of a taught procedure
    return " ".join(parts)


def facts(
    reply: Reply | None,
    result: CommandResult | None,
    world: dict[str, Any] | None,
    tcp_before: list[float] | None = None,
) -> list[tuple[str, str]]:
    """The facts compared for one turn (`moved` only when the TCP before the turn is given)."""
    out: list[tuple[str, str]] = []
    if result is not None and reply is None and result.lines:
        out.append(("output", result.lines[0]))
    if reply is not None:
        out.append(("status", reply.status))
        out.extend(("clause", clause_fact(c)) for c in reply.parse.clauses)
        taught = reply.parse.taught
        if reply.status in ("taught", "forgotten") and taught is not None:
            meaning = " then ".join(taught.steps) if taught.steps else taught.meaning
            value = f"{taught.word} = {meaning} ({taught.category})" if meaning else f"forgot {taught.word}"
            out.append(("taught", value))
        if reply.reason:
            out.append(("reason", "~" + reply.reason[:60]))
        if reply.answer:
            out.append(("answer", "~" + reply.answer[:60]))
    if world is not None:
        named = {c.object for c in reply.parse.clauses if c.object} if reply is not None else set()
        out.append(("holding", world["holding"] or "none"))
        for key, o in world["objects"].items():
            if o["in"]:
                out.append(("in", f"{key} {o['in']}"))
            elif o["on"] and (o["on"] != "Table" or key in named):
                out.append(("on", f"{key} {o['on']}"))
        for key in sorted(named & set(world["objects"])):
            out.extend(("next_to", f"{key} {other}") for other in world["objects"][key].get("next_to", []))
        for key, o in world["objects"].items():
            if "open" in o:  # an articulated thing: how far it is open
                out.append(("open", f"{key} {o['open']:.2f} ±{OPEN_TOLERANCE:g}"))
        out.extend(_commanded(reply.parse.clauses if reply is not None else [], world))
        x, y, z = world["tcp"]["position"]
        out.append(("tcp", f"{x:.3f} {y:.3f} {z:.3f} ±{TCP_TOLERANCE_M}"))
        if tcp_before is not None:
            dx, dy, dz = (a - b for a, b in zip(world["tcp"]["position"], tcp_before, strict=True))
            out.append(("moved", f"{dx:.3f} {dy:.3f} {dz:.3f} ±{TCP_TOLERANCE_M}"))
    return out


def _commanded(clauses: Sequence[SDC], world: dict[str, Any]) -> list[tuple[str, str]]:
    """What the clauses command, where it is not a position: a joint's angle, the hand's yaw, the gripper."""
    out: list[tuple[str, str]] = []
    for c in clauses:
        if c.joint is not None and 1 <= c.joint <= len(world["joints_deg"]):
            out.append(("joint", f"{c.joint} {world['joints_deg'][c.joint - 1]:.1f} ±{ANGLE_TOLERANCE_DEG:g}"))
        elif c.event == "Rotate":
            out.append(("yaw", f"{math.degrees(world['tcp']['rpy'][2]):.1f} ±{ANGLE_TOLERANCE_DEG:g}"))
        elif c.event in ("Open", "Close") and not _about_a_thing(c):
            opening = world["gripper_opening_m"]
            out.append(("gripper", "closed" if opening < 0.002 else "open" if opening > 0.075 else "partly open"))
    return out


def _about_a_thing(c: SDC) -> bool:
    """Whether an Open or Close is of a thing on the table ("open the drawer"), not of the gripper."""
    return c.object is not None and c.object not in ("Gripper", "Fingers")


def recorded(reply: Reply | None, turn_facts: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The facts worth writing down: no hand position after a task-level input (grab, put), nor a distance.

    Opening or closing a drawer is about the drawer too: what counts is how far it is open.
    """
    task = reply is not None and bool(reply.parse.clauses)
    task = task and all(c.level == "task" or _about_a_thing(c) for c in reply.parse.clauses)  # type: ignore[union-attr]
    return [(k, v) for k, v in turn_facts if k != "moved" and not (task and k == "tcp")]


def _matches(key: str, expected: str, actual: list[str]) -> bool:
    if key in ("reason", "answer") and expected.startswith("~"):
        return any(expected[1:].strip() in a.lstrip("~") for a in actual)
    if key == "output" and expected.startswith("~"):
        return any(expected[1:].strip() in a for a in actual)
    if key == "next_to":
        return expected in actual or " ".join(reversed(expected.split())) in actual
    if key in ("joint", "yaw"):
        return any(_angle_matches(expected, a, joint=key == "joint") for a in actual)
    if key == "open":
        return any(_open_matches(expected, a) for a in actual)
    if key in ("tcp", "moved"):
        want = [float(v) for v in expected.replace("±", " ").split()]
        tol = want[3] if len(want) > 3 else TCP_TOLERANCE_M
        for a in actual:
            got = [float(v) for v in a.replace("±", " ").split()[:3]]
            if all(abs(g - w) <= tol for g, w in zip(got, want[:3], strict=True)):
                return True
        return False
    return expected in actual


def _open_matches(expected: str, actual: str) -> bool:
    """`OBJECT share ±tol` against `OBJECT share`: the same object, the share within the tolerance."""
    want, got = expected.replace("±", " ").split(), actual.replace("±", " ").split()
    tolerance = float(want[2]) if len(want) > 2 else OPEN_TOLERANCE
    return want[0] == got[0] and abs(float(got[1]) - float(want[1])) <= tolerance


def _angle_matches(expected: str, actual: str, joint: bool) -> bool:
    """`[N] angle ±tol` against `[N] angle` [deg]: the same joint (if `joint`), the angle within the tolerance."""
    want, got = expected.replace("±", " ").split(), actual.replace("±", " ").split()
    if joint and want[:1] != got[:1]:
        return False
    i = 1 if joint else 0
    tol = float(want[i + 1]) if len(want) > i + 1 else ANGLE_TOLERANCE_DEG
    diff = (float(got[i]) - float(want[i]) + 180.0) % 360.0 - 180.0  # a heading is the same a turn later
    return abs(diff) <= tol


class Player:
    """Runs a transcript's turns through a real Session (in a temporary lexicon dir).

    Read-only by default: what its commands write (`:svg`, `:snapshot`) goes into `outputs` only
    (a folder inside the lexicon dir unless one is given), and a path outside it is refused.
    """

    def __init__(
        self,
        scene: str,
        lexicon_dir: Path,
        perception: str = "net",
        jitter: int | None = None,
        outputs: Path | None = None,
    ) -> None:
        self.scene, self.lexicon_dir, self.perception, self.jitter = scene, lexicon_dir, perception, jitter
        self.outputs = Path(outputs) if outputs is not None else Path(lexicon_dir) / "outputs"
        self.outputs.mkdir(parents=True, exist_ok=True)
        self.session = self._session()
        self.last_reply: Reply | None = None
        """The reply to the last turn played (None for a console command without one)."""

    def restart(self) -> None:
        """A new session on the same learned words (as if the console were started again)."""
        self.session.close()
        self.session = self._session()

    def _session(self) -> Session:
        session = Session(self.lexicon_dir, scene=self.scene, perception=self.perception, jitter=self.jitter)
        session.settings.write_root = self.outputs
        return session

    def play(self, turn: Turn) -> list[tuple[str, str]]:
        """Run one turn; the facts it produced."""
        s = self.session
        self.last_reply = None
        if turn.text == ":restart":
            self.restart()
            return [("output", "restarted")]
        if turn.text.startswith(":"):
            try:
                result = s.registry.run(turn.text)
            except NlrpError as exc:
                return [("error", str(exc))]
            reply = self.last_reply = result.data if isinstance(result.data, Reply) else None
            world = s.world() if reply is not None and reply.world is not None else None
            return facts(reply, result, world)
        tcp_before = s.world()["tcp"]["position"]
        stopper = _stop_after(s, turn.stop_after_s) if turn.stop_after_s is not None else None
        try:
            reply = self.last_reply = s.handle(turn.text)
        finally:
            if stopper is not None:
                s.robot.executor.observers.remove(stopper)
        return facts(reply, None, reply.world, tcp_before if reply.world is not None else None)

    def close(self) -> None:
        """Free the simulator."""
        self.session.close()


def _stop_after(session: Session, seconds: float) -> Callable[[Any], None]:
    robot = session.robot
    start = robot.sim.ticks

    def observer(sim: Any) -> None:
        if (sim.ticks - start) * sim.dt >= seconds:
            robot.stop()

    robot.executor.observers.append(observer)
    return observer


def replay(path: Path, update: bool = False, jitter: int | None = None, outputs: Path | None = None) -> list[Mismatch]:
    """Replay a transcript; every expected fact not reproduced (or, with `update`, rewrite the file).

    `jitter`: replay on the scene perturbed from this seed (default: the file's `jitter:` line, if any).
    `outputs`: the only folder its commands may write files into (default: a temporary one, removed after).
    """
    t = parse(path)
    mismatches: list[Mismatch] = []
    with tempfile.TemporaryDirectory(prefix="nlrp-replay-") as home:
        try:
            load_scene(t.scene)  # read before anything runs
            player = Player(t.scene, Path(home), t.perception, t.jitter if jitter is None else jitter, outputs)
        except NlrpError as exc:  # e.g. a scene that does not exist: say which transcript asked for it
            raise NlrpError(f"{t.path}: {exc}") from None
        try:
            for turn in t.turns:
                actual = player.play(turn)
                if update:
                    turn.expects = [(0, k, v) for k, v in recorded(player.last_reply, actual)]
                    continue
                by_key: dict[str, list[str]] = {}
                for k, v in actual:
                    by_key.setdefault(k, []).append(v)
                for line, key, expected in turn.expects:
                    got = by_key.get(key, [])
                    if not _matches(key, expected, got):
                        mismatches.append(
                            Mismatch(
                                t.path, line, f"{key}: {expected}", "; ".join(f"{key}: {g}" for g in got) or f"no {key}"
                            )
                        )
        finally:
            player.close()
    if update:
        write(t)
    return mismatches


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
