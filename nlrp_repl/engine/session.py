"""The session: one console or script run, coordinating the rooms that hold its state.

`Session.handle(text) -> Reply` is the whole API: the REPL, `nlrp run` and transcript replay
all drive it.  It never prints and imports no terminal library.  The session coordinates; each piece
of state has one owner: the words and the last parse (`language.Language`), what "it" is
(`language.Antecedent`), the world and its undo stack (`workspace.Workspace`), the "which one?" dialogue
(`clarify.Clarifier`), carrying a command out and the rest of a stopped procedure (`running.Runner`),
speech (`hearing.Hearing`), snapshots (`snapshots.Snapshots`); the session keeps the history.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from nlrp_repl.domain import ParseResult, Reply
from nlrp_repl.engine.asking import answer_question
from nlrp_repl.engine.clarify import Clarifier
from nlrp_repl.engine.hearing import Hearing
from nlrp_repl.engine.language import Antecedent, Language
from nlrp_repl.engine.running import Runner, forget_earlier_stops
from nlrp_repl.engine.snapshots import Snapshots
from nlrp_repl.engine.workspace import Workspace
from nlrp_repl.lexicon import Lexicon
from nlrp_repl.paths import BASE_LEXICON_DIR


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
    """One session: its rooms (language, antecedent, workspace, clarifier, runner, hearing, snapshots), its history.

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
        self.language = Language(lexicon_dir, base_lexicon)
        self.antecedent = Antecedent()
        self.workspace = Workspace(lambda: self.language.lexicon, scene, perception, jitter)
        self.snapshots = Snapshots(snapshots)
        self.clarifier = Clarifier(self.language, self.antecedent, self.workspace)
        self._runner = Runner(self.clarifier, self.workspace.undo)
        self._hearing = Hearing(self.language, self.antecedent, self.workspace.present)
        self.history: list[Reply] = []
        self._lock = threading.Lock()
        from nlrp_repl.commands import Settings, core_commands

        self.settings = Settings()
        self.registry = core_commands(self, self.settings)

    @property
    def lexicon(self) -> Lexicon:
        """The lexicon snapshot now (swapped, not mutated, after every teach/forget)."""
        return self.language.lexicon

    # -- reading ------------------------------------------------------------------------------

    def understand(self, text: str) -> Reply:
        """Parse `text` and apply it if it teaches or forgets a word; nothing is executed."""
        understanding = self.language.parse(text, self.antecedent.key)
        result = understanding.result
        if result.kind == "teach":
            return self._with_speech_note(*self.language.teach_sentence(text, understanding))
        if result.kind == "not_understood":
            return Reply(text, result, "not_understood", result.reason)
        if result.kind == "negated":
            return Reply(text, result, "refused", result.reason)
        return Reply(text, result, "parsed")  # a command to carry out, or a question to answer

    def teach(self, words: Sequence[str], forgetting: bool = False) -> Reply:
        """`:teach WORD... MEANING` / `:forget WORD...` (and `nlrp lexicon teach|forget`), saved at once.

        The words as given, not read as a sentence (see `teaching.apply_words`).
        """
        return self._remember(self._with_speech_note(*self.language.teach_words(words, forgetting)))

    def _with_speech_note(self, reply: Reply, speakable: str | None) -> Reply:
        """Once speech is in use: the reply to a teaching says whether the word can be said."""
        return replace(reply, changes=(*reply.changes, *self._hearing.speakable_note(speakable)))

    def explain(self, text: str) -> ParseResult:
        """How `text` would be understood, without teaching or doing anything."""
        return self.language.explain(text, self.antecedent.key)

    def understand_or_answer(self, text: str) -> Understood:
        """One input read, before anything moves: the answer to a waiting "which one?", or a new command.

        A reply with status "parsed" is to be carried out (`carry_out`, from `start`): earlier stops are
        forgotten now, so a stop typed from here on — even before a console's worker thread starts the
        motion — halts it (pass `stop_cleared=True`).  Any other reply is final, and remembered; a
        negated command comes with the world facts (nothing moved).
        """
        if self.clarifier.pending is not None:
            answered = self.clarifier.answer(text)
            if answered is not None:
                reply, start = answered
                if reply.status == "parsed":
                    forget_earlier_stops(self.robot, reply)
                else:  # the question asked again
                    self._remember(reply)
                return Understood(reply, start, answered=True)
        reply = self.understand(text)
        if reply.parse.kind == "negated":
            return Understood(self._remember(replace(reply, world=self.world())))  # nothing moved: the world says so
        if reply.status != "parsed":
            return Understood(self._remember(reply))
        forget_earlier_stops(self.robot, reply)
        return Understood(reply)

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

    # -- doing --------------------------------------------------------------------------------

    def handle(self, text: str) -> Reply:
        """Understand one input and carry it out; never raises for anything the user typed."""
        understood = self.understand_or_answer(text)
        reply = understood.reply
        return self.carry_out(reply, understood.start) if reply.status == "parsed" else reply

    def carry_out(self, reply: Reply, start: int = 0, stop_cleared: bool = False) -> Reply:
        """Execute an understood command (from `understand`) in the world, from clause `start`; one at a time.

        A question is answered instead (status "answered"); nothing moves for it.

        `stop_cleared`: the caller forgot earlier stops when it accepted the command (a console that runs
        it on another thread), so a stop typed since then — even before this thread starts — halts it.
        """
        self.clarifier.pending = None
        with self._lock:
            if reply.parse.kind == "question":  # answered from what is seen; nothing moves
                return self._remember(answer_question(reply, self.lexicon, self.robot, self.workspace.eyes))
            return self._remember(self._execute(reply, start, stop_cleared))

    def _execute(self, reply: Reply, start: int = 0, stop_cleared: bool = False) -> Reply:
        robot = self.robot
        reply = self._runner.run(robot, reply, start, stop_cleared)
        self.antecedent.after(reply.parse.clauses, robot, self.workspace.kind_of)
        grabbed = [self.workspace.kind_of(c.object) for c in reply.parse.clauses if c.event == "Grab" and c.object]
        snapshots = self.snapshots.after_command(robot, self.workspace.look, grabbed[-1] if grabbed else None)
        return replace(reply, snapshots=snapshots, world=robot.world())

    def _remember(self, reply: Reply) -> Reply:
        self.history.append(reply)
        return reply

    # -- the world (the workspace keeps it) ------------------------------------------------------

    @property
    def robot(self) -> Any:
        """The simulated robot, built on first use."""
        return self.workspace.robot

    def world(self) -> dict[str, Any]:
        """The world facts now."""
        return dict(self.robot.world())

    def warm_up(self) -> threading.Thread:
        """Load the spaCy pipeline and build the world on a background thread (fast first prompt)."""

        def work() -> None:
            from nlrp_repl.nlu import pipeline

            pipeline.nlp()
            self.robot  # noqa: B018 - built for its side effect

        thread = threading.Thread(target=work, name="nlrp-warm-up", daemon=True)
        thread.start()
        return thread

    def reset(self) -> None:
        """Put the world back as it was when the scene was loaded."""
        self._runner.drop_rest()
        self.workspace.reset()

    def undo(self) -> bool:
        """Restore the world before the last command that moved anything; False if there is none."""
        if not self.workspace.undo:
            return False
        self._runner.drop_rest()  # the stopped procedure is undone, not to be resumed
        self.robot.restore(self.workspace.undo.pop())
        return True

    def take_snapshots(self, directory: Path | None = None) -> list[str]:
        """Write one snapshot per camera now (to `directory`, else the snapshot folder, else ./snapshots)."""
        return self.snapshots.take(self.robot, self.workspace.look, directory)

    def stop(self) -> None:
        """Halt the arm within one control tick (safe from any thread)."""
        self.workspace.stop()

    def close(self) -> None:
        """Free the simulator (the lexicon is already saved: every teach is written at once)."""
        self.workspace.close()
