"""The teaching console: a prompt-toolkit loop that reads, dispatches to the engine, and renders with rich.

Motion runs on a worker thread while the prompt stays live: a stop word (or Ctrl-C) halts the
arm within one control tick.  The loop's error policy: EOF exits; Ctrl-C clears the line or stops
motion; an NlrpError prints as a message; anything else prints a short traceback; the loop goes on.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from prompt_toolkit import PromptSession
from prompt_toolkit.auto_suggest import AutoSuggestFromHistory
from prompt_toolkit.enums import EditingMode
from prompt_toolkit.history import FileHistory, InMemoryHistory
from prompt_toolkit.key_binding import KeyBindings
from prompt_toolkit.patch_stdout import StdoutProxy
from rich.console import Console

from nlrp_repl import shell_commands, views
from nlrp_repl.completion import LexiconCompleter, SessionCompletion
from nlrp_repl.domain import Reply
from nlrp_repl.engine import Session
from nlrp_repl.errors import NlrpError
from nlrp_repl.speech.recognizer import Heard
from nlrp_repl.transcript import Recorder

WORLD_COMMANDS = {"scene", "objects", "reset", "undo", "snapshot", "replay"}
"""Commands that touch the simulator, refused while the worker thread is moving the arm."""


class Shell:
    """One console on one Session; input and output injectable for tests."""

    def __init__(
        self,
        session: Session,
        console: Console | None = None,
        input: Any = None,
        output: Any = None,
        history_path: Path | None = None,
        background: bool = True,
    ) -> None:
        self.session = session
        self.console = console or Console()
        self.bg_console = self.console
        """Where the worker thread prints: above the prompt while it is live."""
        self.background = background
        self.injected = input is not None or output is not None
        self.worker: threading.Thread | None = None
        self.recorder: Recorder | None = None
        self.motion = "idle"
        self.last = "—"
        self.world: dict[str, Any] | None = None
        self.suggested = ""
        """Text put on the next prompt for the user to confirm (speech that was not certain)."""
        shell_commands.register(self)
        self.completion = SessionCompletion(session)
        history = FileHistory(str(history_path)) if history_path else InMemoryHistory()
        self.prompt: PromptSession[str] = PromptSession(
            history=history,
            auto_suggest=AutoSuggestFromHistory(),
            completer=self.completion.dynamic(),
            complete_while_typing=False,
            bottom_toolbar=self.toolbar,
            input=input,
            output=output,
            editing_mode=self._mode(),
            key_bindings=self._keys(),
        )

    @property
    def completer(self) -> LexiconCompleter:
        """The completer now (rebuilt after teaching and after a look)."""
        return self.completion.completer

    # -- toolbar ------------------------------------------------------------------------------

    def toolbar(self) -> str:
        """The bottom line: scene, what the hand holds, gripper, motion state, last result."""
        return views.toolbar_line(self.session.workspace.scene_name, self.world, self.motion, self.last)

    @staticmethod
    def _keys() -> KeyBindings:
        keys = KeyBindings()

        @keys.add("f2")
        def _listen(event: Any) -> None:
            """F2: listen for one spoken command."""
            event.app.exit(result=":listen")

        return keys

    # -- the loop -----------------------------------------------------------------------------

    @property
    def moving(self) -> bool:
        """Whether a command is being carried out on the worker thread."""
        return self.worker is not None and self.worker.is_alive()

    def run(self) -> int:
        """Read and dispatch until EOF or :quit; returns the exit status."""
        self.console.print(
            "[bold]nlrp[/] — Natural Language Robot Programming. Type a command in English, "
            "[bold]:help[/] for the console's commands, Ctrl-D to leave."
        )
        for warning in self.session.language.warnings:
            self.console.print(f"[yellow]warning:[/] {warning}")
        try:
            with self._background_output() if self._real_terminal() else contextlib.nullcontext():
                while True:
                    try:
                        default, self.suggested = self.suggested, ""
                        text = self.prompt.prompt("nlrp> ", editing_mode=self._mode(), default=default)
                    except KeyboardInterrupt:
                        if self.moving:
                            self.session.stop()
                            self.console.print("[yellow]stopping[/]")
                        continue
                    except EOFError:
                        break
                    if not self.dispatch(text):
                        break
        finally:
            self.close()
        return 0

    @contextlib.contextmanager
    def _background_output(self) -> Iterator[None]:
        """Give the worker thread a console that prints above the live prompt.

        The main thread prints straight to the terminal (the prompt is not drawn then), so the
        SDC appears at once; only output from the background goes through prompt-toolkit's proxy.
        """
        with StdoutProxy(raw=True) as proxy:
            main = self.console
            self.bg_console = Console(
                file=proxy,  # type: ignore[arg-type]
                force_terminal=main.is_terminal,
                color_system=main.color_system,  # type: ignore[arg-type]
                width=main.width,
                no_color=main.no_color,
            )
            try:
                yield
            finally:
                self.bg_console = main

    def _mode(self) -> EditingMode:
        return EditingMode.VI if self.session.settings.editing_mode == "vi" else EditingMode.EMACS

    def _real_terminal(self) -> bool:
        """Whether the prompt draws on this process's terminal (not an injected test input/output)."""
        return not self.injected and sys.stdout.isatty()

    def dispatch(self, text: str, spoken: bool = False) -> bool:
        """Handle one line (`spoken`: it came from speech); False to leave.  Never raises for what the user typed."""
        text = text.strip()
        if not text:
            return True
        try:
            if self.moving and not text.startswith(":") and self.session.lexicon.rules.holds_stop(text):
                # any line with a stop word stops the arm first ("stop moving", "please halt", "freeze!"); a `:`
                # command is none (':stop-recording')
                self.session.stop()
                self.console.print("[yellow]stopping[/]")
                return True
            if text.startswith(":"):
                name = text[1:].split(maxsplit=1)[0].lower() if text[1:].strip() else ""
                if self.moving and name in WORLD_COMMANDS:
                    self.console.print(
                        f"[yellow]the arm is moving:[/] ':{name}' waits until it is done (or say 'stop')"
                    )
                    return True
                return self._command(text)
            if text.endswith("?") and len(text) > 1:
                result = self.session.explain(text.rstrip("?"))
                if result.kind != "question":  # "grab the bottle?": how it would be understood
                    self.console.print(views.parse_result(result, tree=self.session.settings.tree))
                    self.console.print(views.explanation(result.explanation))
                    return True
            if self.moving:
                self.console.print("[yellow]the arm is moving:[/] say 'stop' first, or wait until it is done")
                return True
            self._english(text, spoken)  # a question ("what do you see?") is answered, never acted on
        except NlrpError as exc:
            self.console.print(f"[bold red]error:[/] {exc}")
        except Exception as exc:  # the loop goes on; nothing learned or done is lost
            self.console.print(f"[bold red]internal error:[/] {exc!r}")
            self.console.print("".join(traceback.format_exception(exc, limit=-3)), style="dim", markup=False)
        return True

    def _english(self, text: str, spoken: bool = False) -> None:
        understood = self.session.understand_or_answer(text)  # earlier stops are forgotten for a command to run
        reply = understood.reply
        if not understood.answered:
            self.console.print(views.parse_result(reply.parse, tree=self.session.settings.tree))
        if reply.status != "parsed":
            self._finished(text, reply, shown=True, spoken=spoken)
            return
        self.motion = "moving"
        if self.background:
            args = (text, reply, spoken, understood.start)
            self.worker = threading.Thread(target=self._move, args=args, daemon=True)
            self.worker.start()
        else:
            self._move(text, reply, spoken, understood.start)

    def _move(self, text: str, reply: Reply, spoken: bool, start: int = 0) -> None:
        """The worker's part: the session carries the command out; its outcome is shown above the prompt."""
        out = self.bg_console if self.background else self.console
        try:
            done = self.session.carry_out(reply, start, stop_cleared=True)
        except NlrpError as exc:  # e.g. the snapshot after it could not be written: a message, not a traceback
            self.motion = "idle"
            out.print(f"[bold red]error:[/] {exc}")
            return
        except Exception as exc:
            self.motion = "error"
            out.print(f"[bold red]internal error while moving:[/] {exc!r}")
            return
        self._finished(text, done, out=out, spoken=spoken)

    def _heard(self, heard: Heard) -> bool:
        """Speech in: certain text is handled as if typed; uncertain text waits on the prompt for a yes."""
        self.console.print(views.heard(heard))
        if heard.certain:
            return self.dispatch(heard.text, spoken=True)
        if heard.text:
            self.suggested = heard.text
            self.console.print("  not sure: press Enter to run it, edit it first, or Ctrl-U to drop it", style="dim")
        else:
            self.console.print("  nothing recognised: say it again (F2 or :listen), or type it", style="dim")
        return True

    def _finished(
        self, text: str, reply: Reply, shown: bool = False, out: Console | None = None, spoken: bool = False
    ) -> None:
        """Show the outcome (`shown`: the parse view already said why it was not understood)."""
        console = out or self.console
        if reply.world is not None:
            self.world = reply.world
        self.motion = {"stopped": "stopped", "failed": "error"}.get(reply.status, "idle")
        self.last = reply.status.replace("_", " ")
        if not (shown and reply.status == "not_understood"):
            console.print(
                views.reply_outcome(
                    reply.status, reply.reason, reply.changes, reply.snapshots, reply.sim_time_s, reply.answer
                )
            )
        if reply.parse.suggestions and reply.status == "not_understood":
            console.print(f"  try: {' | '.join(reply.parse.suggestions[:3])}", style="dim")
        if self.session.settings.preview and reply.world is not None:
            console.print(views.half_block(self.session.robot.frames()["bird"].rgb, 56))
        if self.recorder is not None:
            self.recorder.add(text, reply, None, reply.world, spoken=spoken)

    def _command(self, text: str) -> bool:
        result = self.session.registry.run(text)
        self.completion.after_command()
        if isinstance(result.data, Heard):
            return self._heard(result.data)
        if isinstance(result.data, Reply):
            self.console.print(views.parse_result(result.data.parse, tree=False))
            self._finished(text, result.data)
            return True
        if result.data is not None and hasattr(result.data, "explanation"):
            self.console.print(views.explanation(result.data.explanation))
        self.console.print(views.command_result(result.lines, result.header, result.table))
        if self.recorder is not None and not text.startswith((":record", ":stop-recording")):
            self.recorder.add(text, None, result, None)
        return not result.quit

    def close(self) -> None:
        """Wait for (or stop) the motion, then close the simulator."""
        if self.moving:
            self.session.stop()
            assert self.worker is not None
            self.worker.join(timeout=5)
        self.session.close()


def history_file(lexicon_dir: Path) -> Path | None:
    """Where the prompt history is kept (beside the learned words); None when that folder cannot be written."""
    try:
        lexicon_dir.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None  # the history is kept in memory; teaching says why it cannot save
    path = lexicon_dir / "history"
    return path if os.access(lexicon_dir, os.W_OK) and (not path.exists() or os.access(path, os.W_OK)) else None
