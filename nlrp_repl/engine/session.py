"""The session: lexicon, parser and (lazily) the robot world of one console or script run.

`Session.handle(text) -> Reply` is the whole API: the REPL, `nlrp run` and transcript replay
all drive it.  It never prints and imports no terminal library.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from nlrp_repl.domain import SDC, ParseResult, Reply, Status
from nlrp_repl.errors import NlrpError, Unreachable
from nlrp_repl.lexicon import LearnedOverlay, Lexicon, load_lexicon
from nlrp_repl.lexicon.model import phrase_key
from nlrp_repl.lexicon.procedures import describe, teach_procedure
from nlrp_repl.lexicon.teach import forget, teach
from nlrp_repl.nlu import Parser, Understanding
from nlrp_repl.paths import BASE_LEXICON_DIR, user_dir

STATUS_RANK: dict[Status, int] = {
    "done": 0, "taught": 0, "answered": 0, "asked": 1, "stopped": 1, "refused": 2, "failed": 3, "not_understood": 4
}
ALWAYS_ALLOWED = ("Recover", "Home", "Open", "Stop", "Start")
"""Events the arm still takes in an error state."""
UNDO_DEPTH = 20


def _named(sdc: SDC, role: str, name: str) -> SDC:
    """The clause with its object (or place, or the other side of a place between two) named as one scene object."""
    if role == "object":
        return replace(sdc, object=name)
    return replace(sdc, place=name) if role == "place" else replace(sdc, place_other=name)


@dataclass(frozen=True)
class Refusal:
    """Why a description fits no object on the table."""

    reason: str


@dataclass(frozen=True)
class Pending:
    """A command waiting for "which one?": the question, who fits, and where to go on."""

    question: str
    matches: tuple[Any, ...]
    seen: tuple[Any, ...]
    noun: str
    reply: Any = None
    clause: int = 0
    role: str = "object"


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
        self.scene_name = scene
        self.jitter = jitter
        """The seed every scene of this session is perturbed with (`--jitter SEED`), None for none."""
        self.snapshots_dir = Path(snapshots) if snapshots else None
        self.snapshot_paths: list[str] = []
        self._robot: Any = None
        self._recognizer: Any = None
        from nlrp_repl.perception.segmenters import check_backend

        self.perception_name = check_backend(perception)
        self._eyes: Any = None
        self.last_seen: Any = None
        """What the last `look` (`:objects`) saw: the console completes those objects' names."""
        self._undo: list[Any] = []
        self._procedure_rest: list[SDC] = []
        """The steps of a taught procedure after the one that was stopped: "resume" carries them out."""
        self.commands = 0
        self.overlay = LearnedOverlay(self.lexicon_dir)
        self.lexicon, self.warnings = load_lexicon(self.lexicon_dir, base_lexicon)
        self.parser = Parser(self.lexicon)
        self.previous_object: str | None = None
        """The lexicon key "it" refers to (for the parser)."""
        self.previous_instance: str | None = None
        """The scene object "it" refers to (one of several of a kind)."""
        self.pending: Pending | None = None
        """A command waiting for the answer to "which one?"."""
        self.history: list[Reply] = []
        self._lock = threading.Lock()
        self._robot_lock = threading.RLock()
        self._lock_speech = threading.RLock()
        self.listeners: list[Any] = []
        """Callables told `(lexicon)` after every teach/forget (completer, speech grammar)."""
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
        if result.kind == "question":
            return Reply(text, result, "parsed")
        return Reply(text, result, "parsed")

    def _answer(self, reply: Reply) -> Reply:
        """A question answered from what the cameras see and the world facts; nothing moves."""
        from nlrp_repl.answers import answer

        question = reply.parse.question
        assert question is not None
        robot = self.robot
        seen = self.eyes.candidates(self.lexicon) if question.topic not in ("chat", "abilities") else []
        checkpoint = robot.checkpoint()  # looking may move the arm: the world goes back as it was

        def can_reach(name: str) -> str | None:
            try:
                robot.plan(SDC("Grab", "task", object=name))
            except Unreachable as exc:
                return str(exc)
            return None

        scene = robot.scene
        table = {"center": scene.table_center_xy, "half_extents": (scene.table_size[0] / 2, scene.table_size[1] / 2)}
        try:
            text = answer(question, self.lexicon, seen, robot.world(), self._kind_of, can_reach, table)
        finally:
            robot.restore(checkpoint)
        return replace(reply, status="answered", reason=None, answer=text, world=robot.world())

    def _apply_teaching(self, text: str, understanding: Understanding) -> Reply:
        result = understanding.result
        assert result.taught is not None
        try:
            if understanding.forget is not None:
                taught, lexicon = forget(self.overlay, self.lexicon, understanding.forget)
            elif result.taught.steps:
                taught, lexicon = teach_procedure(
                    self.overlay, self.lexicon, result.taught.word, result.taught.steps, text.strip()
                )
            else:
                assert result.taught.meaning is not None
                taught, lexicon = teach(
                    self.overlay, self.lexicon, result.taught.word, result.taught.meaning, text.strip()
                )
        except NlrpError as exc:
            bad = replace(result, kind="not_understood", taught=None, reason=str(exc))
            return Reply(text, bad, "not_understood", str(exc))
        self._swap_lexicon(lexicon)
        meaning = describe(taught.steps) if taught.steps else taught.meaning
        change = taught.note or (f"{taught.word} → {meaning}, saved" if meaning else f"forgot '{taught.word}', saved")
        changes = (change, *self._speakable_note(taught.word if meaning else None))
        return Reply(text, replace(result, taught=taught), "taught", changes=changes)

    def _speakable_note(self, word: str | None) -> tuple[str, ...]:
        """Once speech is in use: whether a taught word can be said, and how its pronunciation was found."""
        if word is None or self._recognizer is None:
            return ()
        in_grammar, how = self._recognizer.speakable(word)
        if not in_grammar:
            return (f"'{word}' can be typed but not spoken (no pronunciation found)",)
        return () if how == "dictionary" else (f"'{word}' can be spoken (pronunciation from {how})",)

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
        with self._lock_speech:
            if self._recognizer is None:
                from nlrp_repl.speech import Recognizer

                self._recognizer = Recognizer(self.lexicon)
                self.listeners.append(self._speech_lexicon_changed)
            return self._recognizer

    def _speech_lexicon_changed(self, lexicon: Lexicon) -> None:
        with self._lock_speech:
            self._recognizer.update(lexicon)

    def hear(self, audio: Any) -> Any:
        """The text of one utterance (16 kHz mono int16): a `speech.Heard`; nothing is understood or done.

        The recogniser proposes, the language core disposes: of the command grammar's best texts, the
        first that the parser understands is taken ("go go" is no command; "go go home" is).
        """
        recognizer = self.recognizer
        with self._lock_speech:
            heard = recognizer.recognize(audio)
        if heard.certain:
            for option in (heard.text, *heard.alternatives):
                if self.parser.parse(option, self.previous_object).result.kind != "not_understood":
                    return replace(heard, text=option)
        return heard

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

    # -- perception ---------------------------------------------------------------------------

    @property
    def eyes(self) -> Any:
        """What the robot sees (perception on its cameras), built with the robot."""
        self.robot  # noqa: B018 - the eyes come with the robot
        return self._eyes

    def _with_eyes(self, robot: Any) -> Any:
        """Grasps and places find their objects through the cameras, not from the simulator's poses."""
        from nlrp_repl.eyes import Eyes

        self._eyes = Eyes(robot, self.perception_name)
        robot.controller.locate = self._eyes.locate
        robot.controller.survey = self._eyes.survey
        return robot

    def set_perception(self, name: str) -> None:
        """Switch the backend ("net" or "oracle"); UsageError names the valid ones."""
        from nlrp_repl.perception.segmenters import check_backend

        self.perception_name = check_backend(name)
        if self._robot is not None:
            self._eyes.backend = self.perception_name

    def look(self, camera: str = "bird") -> Any:
        """What perception sees now from one camera (a `perception.Seen`; kept as `last_seen`)."""
        self.last_seen = self.eyes.look(camera)
        return self.last_seen

    # -- the world --------------------------------------------------------------------------

    @property
    def robot(self) -> Any:
        """The simulated robot, built on first use."""
        with self._robot_lock:
            if self._robot is None:
                from nlrp_repl.robot import Robot

                self._robot = self._with_eyes(Robot(self.scene_name, self.lexicon, self.jitter))
            return self._robot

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
        from nlrp_repl.robot import Robot

        robot = self._with_eyes(Robot(name, self.lexicon, self.jitter))
        self.close()
        self._robot, self.scene_name, self._undo, self.last_seen = robot, name, [], None

    def reset(self) -> None:
        """Put the world back as it was when the scene was loaded."""
        self._procedure_rest = []
        self.robot.restore(self.robot.initial)
        while self._undo:
            self.robot.sim.forget(self._undo.pop().state_id)

    def undo(self) -> bool:
        """Restore the world before the last command that moved anything; False if there is none."""
        if not self._undo:
            return False
        self._procedure_rest = []  # the stopped procedure is undone, not to be resumed
        self.robot.restore(self._undo.pop())
        return True

    def stop(self) -> None:
        """Halt the arm within one control tick (safe from any thread)."""
        if self._robot is not None:
            self._robot.stop()

    def take_snapshots(self, directory: Path | None = None) -> list[str]:
        """Write one snapshot per camera now (to `directory`, else the snapshot folder, else ./snapshots)."""
        self.commands += 1
        return list(self._snapshot(directory or self.snapshots_dir or Path("snapshots")))

    def _snapshot(self, directory: Path, chosen: str | None = None) -> tuple[str, ...]:
        """One PNG per camera, and what perception sees from the bird's-eye camera, annotated."""
        from nlrp_repl.perception.annotate import annotate
        from nlrp_repl.robot.cameras import write_png

        paths = [str(p) for p in self.robot.snapshot(directory, self.commands)]
        seen = self.look("bird")
        annotated = Path(directory) / f"{self.commands:04d}-seen.png"
        write_png(annotated, annotate(seen.frame.rgb, seen.detections, seen.classes, chosen))
        paths.append(str(annotated))
        self.snapshot_paths.extend(paths)
        return tuple(paths)

    def world(self) -> dict[str, Any]:
        """The world facts now."""
        return dict(self.robot.world())

    def close(self) -> None:
        """Free the simulator (the lexicon is already saved: every teach is written at once)."""
        if self._robot is not None:
            self._robot.close()
            self._robot = None

    # -- commands -----------------------------------------------------------------------------

    def handle(self, text: str) -> Reply:
        """Understand one input and carry it out; never raises for anything the user typed."""
        if self.pending is not None:
            answered = self.answer(text)
            if answered is not None:
                reply, start = answered
                return self.carry_out(reply, start) if reply.status == "parsed" else reply
        reply = self.understand(text)
        if reply.parse.kind == "negated":
            return self._remember(replace(reply, world=self.world()))  # nothing moved: the world says so
        return self.carry_out(reply) if reply.status == "parsed" else self._remember(reply)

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
        if not stop_cleared and not any(c.event == "Stop" for c in reply.parse.clauses):
            robot.executor.clear_stop()  # a stop typed from now on, even while planning, halts this command
        checkpoint = robot.checkpoint()
        started = robot.sim.ticks  # motions to look (eyes) count too, not only the clauses' own
        restored = False
        statuses: list[Status] = []
        changes: list[str] = []
        reason: str | None = None
        clauses = self._every_one(list(reply.parse.clauses), start)
        if start == 0:
            clauses = self._with_rest_of_procedure(clauses)
        for n_clause, sdc in enumerate(clauses):
            if n_clause < start:
                continue
            grounded = self._ground(sdc)
            if isinstance(grounded, Pending):
                self.pending = replace(
                    grounded, reply=replace(reply, parse=replace(reply.parse, clauses=tuple(clauses))), clause=n_clause
                )
                statuses.append("asked")
                reason = grounded.question
                break
            status: Status
            if isinstance(grounded, str):
                status, detail = "refused", grounded
            else:
                clauses[n_clause] = sdc = grounded
                status, detail = self._carry_out(robot, sdc)
            statuses.append(status)
            if status == "done":
                changes.append(detail)
                continue
            reason = detail
            if status == "stopped" and sdc.origin is not None:  # "resume" goes on with the rest of the procedure
                ahead = clauses[n_clause + 1 :]
                same = next((k for k, c in enumerate(ahead) if c.origin != sdc.origin), len(ahead))
                self._procedure_rest = ahead[:same]
            if status == "refused" and (n_clause > 0 or robot.sim.ticks > started):
                # a later clause is refused (or the arm moved to look first): the whole command is, and
                # the world goes back as it was
                robot.restore(checkpoint)
                restored, changes = True, []
                where = f"clause {n_clause + 1} of {len(clauses)} ({sdc.event}): " if len(clauses) > 1 else ""
                reason = f"{where}{detail}; nothing was done"
            break
        ticks = 0 if restored else robot.sim.ticks - started
        moved = ticks > 0
        if moved:
            self._undo.append(checkpoint)
            while len(self._undo) > UNDO_DEPTH:
                robot.sim.forget(self._undo.pop(0).state_id)
        else:
            robot.sim.forget(checkpoint.state_id)
        reply = replace(reply, parse=replace(reply.parse, clauses=tuple(clauses)))
        self._remember_object(reply.parse.clauses)
        status = max(statuses, key=lambda st: STATUS_RANK[st]) if statuses else "done"
        self.commands += 1
        snapshots: tuple[str, ...] = ()
        if self.snapshots_dir is not None:
            grabbed = [self._kind_of(c.object) for c in reply.parse.clauses if c.event == "Grab" and c.object]
            snapshots = self._snapshot(self.snapshots_dir, grabbed[-1] if grabbed else None)
        return replace(
            reply,
            status=status,
            reason=reason,
            changes=tuple(changes),
            snapshots=snapshots,
            sim_time_s=round(ticks / robot.sim.hz, 3),
            world=robot.world(),
        )

    def _with_rest_of_procedure(self, clauses: list[SDC]) -> list[SDC]:
        """A "resume" after a procedure was stopped goes on with its remaining steps; any other command drops them."""
        events = [c.event for c in clauses]
        if events == ["Stop"]:
            return clauses  # the arm is already still: the steps still wait for "resume"
        rest, self._procedure_rest = self._procedure_rest, []
        return [*clauses, *rest] if events == ["Start"] else clauses

    def _every_one(self, clauses: list[SDC], start: int) -> list[SDC]:
        """Clauses about "all the blocks" / "both cups", one per such object seen, nearest the hand first."""
        out: list[SDC] = []
        for n, sdc in enumerate(clauses):
            if n < start or "All" not in sdc.attributes or sdc.object is None:
                out.append(sdc)
                continue
            rest = tuple(a for a in sdc.attributes if a != "All")
            kinds = self.robot.controller.kinds
            seen = self.eyes.candidates(self.lexicon)
            place = sdc.place
            fits = [
                c for c in seen
                if (c.key == sdc.object or (sdc.object == "Thing" and kinds.get(c.key) == "scene")) and c.name != place
                and self._kind_of(c.name) != place
            ]
            if not fits:
                out.append(replace(sdc, attributes=rest))  # grounding says there is none
                continue
            tcp = self.robot.world()["tcp"]["position"]
            fits.sort(key=lambda c: float((c.xy[0] - tcp[0]) ** 2 + (c.xy[1] - tcp[1]) ** 2))
            out.extend(replace(sdc, object=c.name, attributes=rest) for c in fits)
        return out

    def _carry_out(self, robot: Any, sdc: SDC) -> tuple[Status, str]:
        """One clause: (status, what changed or why not); motion time is read off the simulator by the caller."""
        if sdc.event == "Stop":
            return "done", "the arm holds its position"
        if sdc.event == "Start":
            if not robot.remaining:
                return "done", "nothing to resume"
            outcome = robot.resume()
            return outcome.status, outcome.reason or "resumed and finished"
        if robot.error and sdc.event not in ALWAYS_ALLOWED:
            return "refused", f"the arm is in an error state ({robot.error}); say 'recover' first"
        try:
            plan = robot.plan(sdc)
        except Unreachable as exc:
            return "refused", str(exc)
        robot.remaining = []
        outcome = robot.execute(plan)
        if outcome.status == "done" and sdc.event == "Recover":
            robot.error = None
        return outcome.status, outcome.reason or "; ".join(outcome.done) or plan.summary

    def _remember_object(self, clauses: tuple[SDC, ...]) -> None:
        held = self._robot.holding if self._robot is not None else None
        scene = {o.key for o in self._robot.scene.objects} if self._robot is not None else set()
        named = [c.object for c in clauses if c.object and c.level == "task" and (c.object in scene or not scene)]
        self.previous_instance = held or (named[-1] if named else self.previous_instance)
        self.previous_object = self._kind_of(self.previous_instance) if self.previous_instance else None

    def _kind_of(self, name: str) -> str:
        """The lexicon key of a scene object ("RedCup" is a "Cup"); other names are their own."""
        return self._eyes.kind_of(name) if self._robot is not None else name

    # -- grounding: which one ------------------------------------------------------------------

    def _ground(self, sdc: SDC) -> SDC | Pending | str:
        """The clause with its object and place named as scene objects; a question, or why not (a refusal)."""
        for role in ("object", "place", "place_other"):
            key = getattr(sdc, role)
            attributes = sdc.attributes if role == "object" else ()
            text = {"object": sdc.object_text, "place": sdc.place_text}.get(role) or (key or "").lower()
            known = sdc.object_known if role == "object" else sdc.place_known if role == "place" else True
            if key and not known:
                return self._absent(text, key).reason
            found = self._which(key, text, attributes) if key else None
            if isinstance(found, Pending):
                return replace(found, role=role)
            if isinstance(found, Refusal):
                return found.reason
            if found is not None:
                sdc = _named(sdc, role, found)
        return sdc

    def _which(self, key: str, text: str, attributes: tuple[str, ...]) -> str | Pending | Refusal | None:
        """The scene object `key` means; None to leave it as it is (a direction, a robot part, a lone object)."""
        from nlrp_repl.grounding import resolve

        scene = self.robot.scene
        kinds = self.robot.controller.kinds
        if key not in self.lexicon.category("objects") or kinds.get(key) not in ("scene", "container", "any"):
            return None
        instances = [o.key for o in scene.objects if o.of == key or (key == "Thing" and kinds.get(o.key) == "scene")]
        anaphora = {phrase_key(a) for a in self.lexicon.triggers.anaphora}
        if phrase_key(text) in anaphora and self.previous_instance in instances and "Other" not in attributes:
            return self.previous_instance
        held = self.robot.holding
        if held in instances and not attributes:
            return held  # "put the cup down": the one in the hand
        if len(instances) == 1 and not attributes:
            return instances[0]
        if not instances and key != "Thing":
            return self._absent(text, key)
        noun = (
            "object"
            if key == "Thing"
            else key.lower()
            if not text or phrase_key(text) in anaphora
            else text.split()[-1]
        )
        seen = self.eyes.candidates(self.lexicon)
        found = resolve(key, noun, attributes, seen, self.lexicon, self.previous_instance, kinds)
        if found.chosen is not None:
            return found.chosen.name
        if found.question is not None:
            return Pending(question=found.question, matches=found.matches, seen=tuple(seen), noun=noun)
        return Refusal(found.reason or f"I cannot tell which {noun}")

    def _absent(self, text: str, key: str) -> Refusal:
        """Why a kind the sentence names cannot be acted on here: none is seen (and what is, and how to teach)."""
        from nlrp_repl.answers import words_of
        from nlrp_repl.errors import listing
        from nlrp_repl.nlu.wordnet import related_category

        anaphora = {phrase_key(a) for a in self.lexicon.triggers.anaphora}
        noun = key.lower() if phrase_key(text) in anaphora else text.split()[-1] if text else key.lower()
        seen = self.eyes.candidates(self.lexicon)
        kinds = sorted({c.key for c in seen})
        there = f"; I see: {listing(words_of(self.lexicon, k) for k in kinds)}" if kinds else "; I see nothing"
        hint = ""
        related = related_category(noun, self.lexicon, "n")
        if related is not None and related[1] in kinds and related[1] != key:
            example = words_of(self.lexicon, related[1])
            hint = f" — if you mean the {example}, teach it: '{noun} means {example}'"
        return Refusal(f"there is no {noun} here{there}{hint}")

    def answer(self, text: str) -> tuple[Reply, int] | None:
        """Text read as the answer to "which one?".

        The waiting command to carry on (from the clause it stopped at), or the question asked
        again; None if the text is no answer (a new command drops the question).
        """
        from nlrp_repl.grounding import answer_attributes, narrow, resolve

        pending = self.pending
        assert pending is not None
        attributes, kind = answer_attributes(text, self.lexicon)
        if not attributes and kind is None:
            return None
        if self.parser.parse(text, self.previous_object).result.kind != "not_understood":
            return None  # a whole new command: the question is dropped
        matches = [c for c in pending.matches if kind in (None, "Thing", c.key)]
        fits = narrow(matches, attributes, self.lexicon, self.previous_instance, pending.seen)
        reply = pending.reply
        if len(fits) != 1:
            again = resolve(pending.matches[0].key, pending.noun, (), fits or list(pending.matches), self.lexicon)
            question = again.question or f"Which {pending.noun}?"
            self.pending = replace(
                pending, matches=tuple(fits) if len(fits) > 1 else pending.matches, question=question
            )
            return self._remember(Reply(text, reply.parse, "asked", question)), pending.clause
        clauses = list(reply.parse.clauses)
        clauses[pending.clause] = _named(clauses[pending.clause], pending.role, fits[0].name)
        return replace(reply, text=text, parse=replace(reply.parse, clauses=tuple(clauses))), pending.clause
