"""The words of one session: the lexicon snapshot and its parser (swapped after every teach/forget), the last parse.

Also what "it" refers to (`Antecedent`): the parser reads its lexicon key, grounding its scene object.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nlrp_repl.domain import SDC, ParseResult, Reply
from nlrp_repl.engine.teaching import Applied, apply_teaching, apply_words
from nlrp_repl.lexicon import LearnedOverlay, Lexicon, load_lexicon
from nlrp_repl.nlu import Parser, Understanding
from nlrp_repl.paths import BASE_LEXICON_DIR, user_dir


@dataclass
class Antecedent:
    """What "it" refers to: the last object named or held."""

    key: str | None = None
    """Its lexicon key (for the parser: "it" is a Cup)."""
    name: str | None = None
    """Its scene object (for grounding: one of several of a kind, "RedCup")."""

    def after(self, clauses: tuple[SDC, ...], robot: Any, kind_of: Callable[[str], str]) -> None:
        """After a command: what the hand holds, else the last scene object a task clause named, else as it was."""
        scene = {o.key for o in robot.scene.objects}
        named = [c.object for c in clauses if c.object and c.level == "task" and (c.object in scene or not scene)]
        self.name = robot.holding or (named[-1] if named else self.name)
        self.key = kind_of(self.name) if self.name else None


class Language:
    """The lexicon of one session and its parser; teaching swaps in a new snapshot (swap, don't mutate)."""

    def __init__(self, lexicon_dir: str | Path | None, base_lexicon: Path = BASE_LEXICON_DIR) -> None:
        self.lexicon_dir = user_dir(lexicon_dir)
        self.overlay = LearnedOverlay(self.lexicon_dir)
        self.lexicon, self.warnings = load_lexicon(self.lexicon_dir, base_lexicon)
        self.parser = Parser(self.lexicon)
        self.listeners: list[Callable[[Lexicon], None]] = []
        """Callables told `(lexicon)` after every teach/forget (completer, speech grammar)."""
        self.last_parse: ParseResult | None = None
        """The last sentence read (for `:explain`)."""
        self.last_doc: Any = None
        """The spaCy doc of the last sentence understood (for `:svg`)."""

    def parse(self, text: str, it: str | None) -> Understanding:
        """How `text` is understood (`it`: the lexicon key "it" refers to); kept as the last parse."""
        understanding = self.parser.parse(text, it)
        self.last_parse, self.last_doc = understanding.result, understanding.doc
        return understanding

    def explain(self, text: str, it: str | None) -> ParseResult:
        """How `text` would be understood, without teaching or doing anything (kept for `:explain`)."""
        self.last_parse = self.parser.parse(text, it).result
        return self.last_parse

    def understands(self, text: str, it: str | None) -> bool:
        """Whether `text` reads as something (a command, a question, a teaching), without keeping it."""
        return self.parser.parse(text, it).result.kind != "not_understood"

    def teach_sentence(self, text: str, understanding: Understanding) -> tuple[Reply, str | None]:
        """A teaching sentence applied and saved: the reply, and the word that may now be spoken (None: none)."""
        return self._learned(apply_teaching(self.overlay, self.lexicon, text, understanding))

    def teach_words(self, words: Sequence[str], forgetting: bool = False) -> tuple[Reply, str | None]:
        """`:teach WORD... MEANING` / `:forget WORD...`, straight to the teaching rules (see `teaching.apply_words`)."""
        return self._learned(apply_words(self.overlay, self.lexicon, words, forgetting))

    def _learned(self, applied: Applied) -> tuple[Reply, str | None]:
        reply, lexicon, speakable = applied
        if lexicon is not None:
            self._swap(lexicon)  # first: the recogniser learns the word before it is asked about it
        return reply, speakable

    def _swap(self, lexicon: Lexicon) -> None:
        """A new snapshot and parser, then the listeners are told."""
        self.lexicon = lexicon
        self.parser = Parser(lexicon)
        for listener in self.listeners:
            listener(lexicon)
