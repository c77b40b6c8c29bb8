"""The session: lexicon, parser and (lazily) the robot world of one console or script run.

`Session.handle(text) -> Reply` is the whole API: the REPL, `nlrp run` and transcript replay
all drive it.  It never prints and imports no terminal library.  The session coordinates; the
"which one?" dialogue (`clarify`), carrying a command out (`running`), questions (`asking`), teaching,
hearing, the world (`workspace`), undo and snapshots are rooms of their own.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from nlrp_repl.domain import SDC, ParseResult, Reply
from nlrp_repl.engine.asking import answer_question
from nlrp_repl.engine.clarify import Clarifier, Pending
from nlrp_repl.engine.hearing import Hearing
from nlrp_repl.engine.running import Runner
from nlrp_repl.engine.snapshots import write_snapshots
from nlrp_repl.engine.teaching import apply_teaching
from nlrp_repl.engine.workspace import Workspace
from nlrp_repl.lexicon import LearnedOverlay, Lexicon, load_lexicon
from nlrp_repl.nlu import Parser, Understanding
from nlrp_repl.paths import BASE_LEXICON_DIR, user_dir


@dataclass(frozen=True)
class Understood:
    """One input read by `Session.understand_or_answer`, before anything moves."""

    reply: Reply
    """Status "parsed": to be carried out (`Session.carry_out`); any other status is final."""
    start: int = 0
    """The clause to go on from (an answer to "which one?" goes on where its command stopped)."""
    answered: bool = False
    """The input answered "which one?": the reply's parse is the waiting command's."""


class Session:
    """One session's state: the lexicon snapshot and its parser, history, and the world.

    The robot world is built on first use (or by `world()`), so parsing alone stays light.
    """

    def __init__(
        self,
        lexicon_dir: str | Path | None = None,
        base_lexicon: Path = BASE_LEXICON_DIR,
        scene: str = "tabletop",
        snapshots: str | Path | None = None,
        perception: str = "net",
        jitter: int | None = None,
    ) -> None:
        self.lexicon_dir = user_dir(lexicon_dir)
        self.base_lexicon = base_lexicon
        self.snapshots_dir = Path(snapshots) if snapshots else None
        self.snapshot_paths: list[str] = []
        self._workspace = Workspace(lambda: self.lexicon, scene, perception, jitter)
        self._undo = self._workspace.undo
        self.commands = 0
        self.overlay = LearnedOverlay(self.lexicon_dir)
        self.lexicon, self.warnings = load_lexicon(self.lexicon_dir, base_lexicon)
        self.parser = Parser(self.lexicon)
        self.previous_object: str | None = None
        """The lexicon key "it" refers to (for the parser)."""
        self.previous_instance: str | None = None
        """The scene object "it" refers to (one of several of a kind)."""
        self.clarifier = Clarifier(self)
        self._runner = Runner(self.clarifier, self._undo)
        self.history: list[Reply] = []
        self._lock = threading.Lock()
        self.listeners: list[Callable[[Lexicon], None]] = []
        """Callables told `(lexicon)` after every teach/forget (completer, speech grammar)."""
        self._hearing = Hearing(self)
        self.last_parse: ParseResult | None = None
        self.last_doc: Any = None
        from nlrp_repl.commands import Settings, core_commands

        self.settings = Settings()
        self.registry = core_commands(self, self.settings)

    # -- language ---------------------------------------------------------------------

    def understand(self, text: str) -> Reply:
        """Parse `text` and apply it if it teaches or forgets a word; nothing is executed."""
        understanding = self.parser.parse(text, self.previous_object)
        result = understanding.result
        self.last_parse, self.last_doc = result, understanding.doc
        if result.kind == "teach":
            return self._apply_teaching(text, understanding)
        if result.kind == "not_understood":
            return Reply(text, result, "not_understood", result.reason)
        if result.kind == "negated":
            return Reply(text, result, "refused", result.reason)
        return Reply(text, result, "parsed")  # a command to carry out, or a question to answer

    def _answer(self, reply: Reply) -> Reply:
        """A question answered from what the cameras see and the world facts; nothing moves."""
        return answer_question(reply, self.lexicon, self.robot, self.eyes)

    def _apply_teaching(self, text: str, understanding: Understanding) -> Reply:
        reply, lexicon, speakable = apply_teaching(self.overlay, self.lexicon, text, understanding)
        if lexicon is None:
            return reply
        self._swap_lexicon(lexicon)  # first: the recogniser learns the word before it is asked about it
        return replace(reply, changes=(*reply.changes, *self._hearing.speakable_note(speakable)))

    def _swap_lexicon(self, lexicon: Lexicon) -> None:
        """Swap, don't mutate: a new snapshot and parser, then tell the listeners."""
        self.lexicon = lexicon
        self.parser = Parser(lexicon)
        for listener in self.listeners:
            listener(lexicon)

    def reload_lexicon(self) -> None:
        """Re-read the learned overlay (another console may have taught words)."""
        lexicon, self.warnings = load_lexicon(self.lexicon_dir, self.base_lexicon)
        self._swap_lexicon(lexicon)

    # -- speech -------------------------------------------------------------------------------

    @property
    def recognizer(self) -> Any:
        """The speech recogniser for this lexicon, built on first use and regenerated after every teach/forget."""
        return self._hearing.recognizer

    def hear(self, audio: Any) -> Any:
        """The text of one utterance (16 kHz mono int16): a `speech.Heard`; nothing is understood or done."""
        return self._hearing.hear(audio)

    def unsure(self, heard: Any) -> Reply:
        """An utterance only the general language model heard: shown, not acted on, until someone confirms it."""
        result = self.explain(heard.text)
        reason = (
            f"heard '{heard.text}' only with the general language model (less certain), so nothing was done; "
            "say it again, or type it"
        )
        return self._remember(
            Reply(heard.text, replace(result, kind="not_understood", reason=reason), "not_understood", reason)
        )

    # -- the world (the workspace keeps it) ------------------------------------------------------

    @property
    def scene_name(self) -> str:
        """The scene loaded now."""
        return self._workspace.scene_name

    @property
    def perception_name(self) -> str:
        """How objects are found in the images: "net" or "oracle"."""
        return self._workspace.perception_name

    @property
    def jitter(self) -> int | None:
        """The seed every scene of this session is perturbed with (`--jitter SEED`), None for none."""
        return self._workspace.jitter

    @property
    def last_seen(self) -> Any:
        """What the last `look` (`:objects`) saw: the console completes those objects' names."""
        return self._workspace.last_seen

    @property
    def _robot(self) -> Any:
        return self._workspace.built

    @property
    def has_world(self) -> bool:
        """Whether the robot world is built (reading `robot` builds it)."""
        return self._workspace.built is not None

    @property
    def robot(self) -> Any:
        """The simulated robot, built on first use."""
        return self._workspace.robot

    @property
    def eyes(self) -> Any:
        """What the robot sees (perception on its cameras), built with the robot."""
        return self._workspace.eyes

    def set_perception(self, name: str) -> None:
        """Switch the backend ("net" or "oracle"); UsageError names the valid ones."""
        self._workspace.set_perception(name)

    def look(self, camera: str = "bird") -> Any:
        """What perception sees now from one camera (a `perception.Seen`; kept as `last_seen`)."""
        return self._workspace.look(camera)

    def warm_up(self) -> threading.Thread:
        """Load the spaCy pipeline and build the world on a background thread (fast first prompt)."""

        def work() -> None:
            from nlrp_repl.nlu import pipeline

            pipeline.nlp()
            self.robot  # noqa: B018 - built for its side effect

        thread = threading.Thread(target=work, name="nlrp-warm-up", daemon=True)
        thread.start()
        return thread

    def load_scene(self, name: str) -> None:
        """Replace the world with a fresh one of scene `name` (SceneError if there is none)."""
        self._workspace.load_scene(name)

    def reset(self) -> None:
        """Put the world back as it was when the scene was loaded."""
        self._runner.procedure_rest = []
        self._workspace.reset()

    def undo(self) -> bool:
        """Restore the world before the last command that moved anything; False if there is none."""
        if not self._undo:
            return False
        self._runner.procedure_rest = []  # the stopped procedure is undone, not to be resumed
        self.robot.restore(self._undo.pop())
        return True

    def stop(self) -> None:
        """Halt the arm within one control tick (safe from any thread)."""
        self._workspace.stop()

    def take_snapshots(self, directory: Path | None = None) -> list[str]:
        """Write one snapshot per camera now (to `directory`, else the snapshot folder, else ./snapshots)."""
        self.commands += 1
        return list(self._snapshot(directory or self.snapshots_dir or Path("snapshots")))

    def _snapshot(self, directory: Path, chosen: str | None = None) -> tuple[str, ...]:
        paths = write_snapshots(self.robot, self.look, directory, self.commands, chosen)
        self.snapshot_paths.extend(paths)
        return paths

    def world(self) -> dict[str, Any]:
        """The world facts now."""
        return dict(self.robot.world())

    def close(self) -> None:
        """Free the simulator (the lexicon is already saved: every teach is written at once)."""
        self._workspace.close()

    # -- commands -----------------------------------------------------------------------------

    @property
    def pending(self) -> Pending | None:
        """A command waiting for the answer to "which one?" (the clarifier keeps it)."""
        return self.clarifier.pending

    @pending.setter
    def pending(self, pending: Pending | None) -> None:
        self.clarifier.pending = pending

    def answer(self, text: str) -> tuple[Reply, int] | None:
        """Text read as the answer to "which one?".

        The waiting command to carry on (from the clause it stopped at), or the question asked
        again; None if the text is no answer (a new command drops the question).
        """
        answered = self.clarifier.answer(text)
        if answered is not None and answered[0].status == "asked":
            self._remember(answered[0])
        return answered

    def handle(self, text: str) -> Reply:
        """Understand one input and carry it out; never raises for anything the user typed."""
        understood = self.understand_or_answer(text)
        reply = understood.reply
        return self.carry_out(reply, understood.start) if reply.status == "parsed" else reply

    def understand_or_answer(self, text: str) -> Understood:
        """One input read, before anything moves: the answer to a waiting "which one?", or a new command.

        A reply with status "parsed" is to be carried out (`carry_out`, from `start`): earlier stops are
        forgotten now, so a stop typed from here on — even before a console's worker thread starts the
        motion — halts it (pass `stop_cleared=True`).  Any other reply is final, and remembered; a
        negated command comes with the world facts (nothing moved).
        """
        if self.pending is not None:
            answered = self.answer(text)
            if answered is not None:
                reply, start = answered
                if reply.status == "parsed":
                    self._accept(reply)
                return Understood(reply, start, answered=True)
        reply = self.understand(text)
        if reply.parse.kind == "negated":
            return Understood(self._remember(replace(reply, world=self.world())))  # nothing moved: the world says so
        if reply.status != "parsed":
            return Understood(self._remember(reply))
        self._accept(reply)
        return Understood(reply)

    def _accept(self, reply: Reply) -> None:
        """Forget earlier stops: a stop from now on halts this command (a stop command itself keeps them)."""
        if not any(c.event == "Stop" for c in reply.parse.clauses):
            self.robot.executor.clear_stop()

    def carry_out(self, reply: Reply, start: int = 0, stop_cleared: bool = False) -> Reply:
        """Execute an understood command (from `understand`) in the world, from clause `start`; one at a time.

        A question is answered instead (status "answered"); nothing moves for it.

        `stop_cleared`: the caller forgot earlier stops when it accepted the command (a console that runs
        it on another thread), so a stop typed since then — even before this thread starts — halts it.
        """
        self.pending = None
        with self._lock:
            if reply.parse.kind == "question":
                return self._remember(self._answer(reply))  # answered from what is seen; nothing moves
            return self._remember(self._execute(reply, start, stop_cleared))

    def _remember(self, reply: Reply) -> Reply:
        self.history.append(reply)
        return reply

    def explain(self, text: str) -> ParseResult:
        """How `text` would be understood, without teaching or doing anything."""
        result = self.parser.parse(text, self.previous_object).result
        self.last_parse = result
        return result

    def is_stop(self, text: str) -> bool:
        """Whether the text is just a stop trigger ("stop", "halt!", "freeze now")."""
        from nlrp_repl.lexicon.model import phrase_key

        words = [w for w in phrase_key(text) if w.isalnum()]
        fillers = {phrase_key(f) for f in self.lexicon.triggers.filler}
        words = [w for w in words if (w,) not in fillers]
        return bool(words) and phrase_key(" ".join(words)) in {phrase_key(s) for s in self.lexicon.triggers.stop}

    def _execute(self, reply: Reply, start: int = 0, stop_cleared: bool = False) -> Reply:
        robot = self.robot
        reply = self._runner.run(robot, reply, start, stop_cleared)
        self._remember_object(reply.parse.clauses)
        self.commands += 1
        snapshots: tuple[str, ...] = ()
        if self.snapshots_dir is not None:
            grabbed = [self._kind_of(c.object) for c in reply.parse.clauses if c.event == "Grab" and c.object]
            snapshots = self._snapshot(self.snapshots_dir, grabbed[-1] if grabbed else None)
        return replace(reply, snapshots=snapshots, world=robot.world())

    def _remember_object(self, clauses: tuple[SDC, ...]) -> None:
        held = self._robot.holding if self._robot is not None else None
        scene = {o.key for o in self._robot.scene.objects} if self._robot is not None else set()
        named = [c.object for c in clauses if c.object and c.level == "task" and (c.object in scene or not scene)]
        self.previous_instance = held or (named[-1] if named else self.previous_instance)
        self.previous_object = self._kind_of(self.previous_instance) if self.previous_instance else None

    def _kind_of(self, name: str) -> str:
        """The lexicon key of a scene object ("RedCup" is a "Cup"); other names are their own."""
        return self._workspace.kind_of(name)
