"""Replaying transcripts: each input through a real Session, its facts compared with what the file expects."""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from nlrp_repl.domain import Reply
from nlrp_repl.engine import Session
from nlrp_repl.errors import NlrpError
from nlrp_repl.facts import facts, matches, recorded
from nlrp_repl.scene import load_scene
from nlrp_repl.transcript import Mismatch, Turn, parse, write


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
                    if not matches(key, expected, got):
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
