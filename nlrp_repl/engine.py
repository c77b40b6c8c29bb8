"""The session: lexicon, parser and (lazily) the robot world of one console or script run.

`Session.handle(text) -> Reply` is the whole API: the REPL, `nlrp run` and transcript replay
all drive it.  It never prints and imports no terminal library.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from nlrp_repl.domain import ParseResult
from nlrp_repl.errors import NlrpError
from nlrp_repl.lexicon import LearnedOverlay, Lexicon, load_lexicon
from nlrp_repl.lexicon.teach import forget, teach
from nlrp_repl.nlu import Parser, Understanding
from nlrp_repl.paths import BASE_LEXICON_DIR, user_dir


@dataclass(frozen=True)
class Reply:
    """What the session made of one input: the parse, the outcome, and what changed.

    status: "done" | "refused" | "stopped" | "failed" | "not_understood" | "taught".
    """

    text: str
    parse: ParseResult
    status: str
    reason: str | None = None
    changes: tuple[str, ...] = ()
    snapshots: tuple[str, ...] = ()
    sim_time_s: float = 0.0
    world: dict[str, Any] | None = field(default=None, compare=False)


class Session:
    """One session's state: the lexicon snapshot and its parser, history, and the world."""

    def __init__(self, lexicon_dir: str | Path | None = None, base_lexicon: Path = BASE_LEXICON_DIR) -> None:
        self.lexicon_dir = user_dir(lexicon_dir)
        self.overlay = LearnedOverlay(self.lexicon_dir)
        self.lexicon, self.warnings = load_lexicon(self.lexicon_dir, base_lexicon)
        self.parser = Parser(self.lexicon)
        self.previous_object: str | None = None
        self.history: list[Reply] = []
        self._lock = threading.Lock()
        self.listeners: list[Any] = []
        """Callables told `(lexicon)` after every teach/forget (completer, speech grammar)."""

    # -- language ---------------------------------------------------------------------

    def understand(self, text: str) -> Reply:
        """Parse `text` and apply it if it teaches or forgets a word; nothing is executed."""
        understanding = self.parser.parse(text, self.previous_object)
        result = understanding.result
        if result.kind == "teach":
            return self._apply_teaching(text, understanding)
        if result.kind == "not_understood":
            return Reply(text, result, "not_understood", result.reason)
        return Reply(text, result, "parsed")

    def _apply_teaching(self, text: str, understanding: Understanding) -> Reply:
        result = understanding.result
        assert result.taught is not None
        try:
            if understanding.forget is not None:
                taught, lexicon = forget(self.overlay, self.lexicon, understanding.forget)
            else:
                assert result.taught.meaning is not None
                taught, lexicon = teach(
                    self.overlay, self.lexicon, result.taught.word, result.taught.meaning, text.strip()
                )
        except NlrpError as exc:
            bad = replace(result, kind="not_understood", taught=None, reason=str(exc))
            return Reply(text, bad, "not_understood", str(exc))
        self._swap_lexicon(lexicon)
        change = taught.note or (
            f"{taught.word} → {taught.meaning}, saved" if taught.meaning else f"forgot '{taught.word}', saved"
        )
        return Reply(text, replace(result, taught=taught), "taught", changes=(change,))

    def _swap_lexicon(self, lexicon: Lexicon) -> None:
        """Swap, don't mutate: a new snapshot and parser, then tell the listeners."""
        self.lexicon = lexicon
        self.parser = Parser(lexicon)
        for listener in self.listeners:
            listener(lexicon)

    def reload_lexicon(self) -> None:
        """Re-read the learned overlay (another console may have taught words)."""
        lexicon, self.warnings = load_lexicon(self.lexicon_dir)
        self._swap_lexicon(lexicon)
