"""The console's own `:` commands: recording a transcript, speech in (a file, the microphone), replaying one.

They reach what the engine's registry cannot: the shell's recorder, the terminal (the microphone's level
meter), and transcript replay, which sits above the engine.  The shell registers them on its session's
registry, so `:help` lists them with the rest.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from nlrp_repl import views
from nlrp_repl.commands import CommandResult
from nlrp_repl.replay import replay
from nlrp_repl.transcript import Recorder

if TYPE_CHECKING:
    from nlrp_repl.shell import Shell


def register(shell: Shell) -> None:
    """Add `:record`, `:stop-recording`, `:hear`, `:listen` and `:replay` for this console."""
    session, reg = shell.session, shell.session.registry

    @reg.add("record", ":record FILE", "record this session as a transcript (a test that replays)", 1, 1)
    def _record(args: list[str]) -> CommandResult:
        scene, perception = session.workspace.scene_name, session.workspace.perception_name
        shell.recorder = Recorder(Path(args[0]).expanduser(), scene, perception=perception)
        return CommandResult(lines=(f"recording to {args[0]}",))

    @reg.add("stop-recording", ":stop-recording", "stop recording (the transcript is saved after every command)")
    def _stop(args: list[str]) -> CommandResult:
        if shell.recorder is None:
            return CommandResult(lines=("not recording",))
        path, shell.recorder = shell.recorder.transcript.path, None
        return CommandResult(lines=(f"saved {path}",))

    @reg.add("hear", ":hear FILE.wav", "recognise a recording (any rate, any channels) and handle it as if typed", 1, 1)
    def _hear(args: list[str]) -> CommandResult:
        from nlrp_repl.speech.audio import read_wav

        return CommandResult(data=session.hear(read_wav(Path(args[0]).expanduser())))

    @reg.add("listen", ":listen", "say one command to the microphone (also F2); it ends at a pause")
    def _listen(args: list[str]) -> CommandResult:
        from nlrp_repl.speech.audio import record_utterance

        session.recognizer  # noqa: B018 - built before listening, so the start of speech is not lost
        shell.console.print("listening... (speak; a pause ends it)", style="dim")
        meter = views.LevelMeter(shell.console.file)
        try:
            audio = record_utterance(on_level=meter.show)
        finally:
            meter.done()
        return CommandResult(data=session.hear(audio))

    @reg.add("replay", ":replay FILE", "replay a transcript and report any mismatch", 1, 1)
    def _replay(args: list[str]) -> CommandResult:
        mismatches = replay(Path(args[0]).expanduser())
        if not mismatches:
            return CommandResult(lines=(f"{args[0]}: replays exactly",))
        return CommandResult(lines=tuple(str(m) for m in mismatches))
