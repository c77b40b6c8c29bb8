"""Completion in the console: which words are worth completing (pure), and the prompt-toolkit completer over them.

The completer is rebuilt from a lexicon snapshot, not mutated: after every teach/forget and after a look
(`:objects`) saw other objects (pgcli's completion refresher and `DynamicCompleter`).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from prompt_toolkit.completion import Completer, Completion, DynamicCompleter
from prompt_toolkit.document import Document

from nlrp_repl.lexicon import Lexicon
from nlrp_repl.lexicon.model import ROBOT_KINDS


def completion_words(lexicon: Lexicon, scene_objects: Iterable[str], commands: Iterable[str]) -> list[str]:
    """Every word worth completing: events, objects (lexicon keys), places, attributes, units, `:` commands."""
    words: list[str] = []
    for category in ("events", "directions", "relations", "attributes", "units"):
        words.extend(lexicon.words(category))
    objects = lexicon.category("objects")
    for key in scene_objects:
        if key in objects:
            words.extend(objects[key].words)
    for entry in objects.values():
        if entry.get("kind") in ROBOT_KINDS:
            words.extend(entry.words)
    return list(dict.fromkeys([*commands, *words]))


class LexiconCompleter(Completer):
    """Completes the word being typed from a fixed list (rebuilt, not mutated, after teaching)."""

    def __init__(self, words: list[str]) -> None:
        self.words = words

    def get_completions(self, document: Document, complete_event: Any) -> Iterable[Completion]:
        """Words starting with the one before the cursor (`:` commands at the start of a line)."""
        text = document.text_before_cursor
        if text.lstrip().startswith(":") and " " not in text.strip():
            prefix = text.strip()
            for w in self.words:
                if w.startswith(":") and w.startswith(prefix):
                    yield Completion(w, -len(prefix))
            return
        prefix = document.get_word_before_cursor(WORD=True).lower()
        if not prefix:
            return
        for w in self.words:
            if not w.startswith(":") and w.lower().startswith(prefix) and w.lower() != prefix:
                yield Completion(w, -len(prefix))


class SessionCompletion:
    """The completer of one session's console: the words of its lexicon, the objects it saw, its `:` commands."""

    def __init__(self, session: Any) -> None:
        self.session = session
        self._look: Any = None
        """The look the completer was built from (None: none yet)."""
        self.completer = self._build(session.lexicon)
        session.language.listeners.append(self.rebuild)

    def dynamic(self) -> DynamicCompleter:
        """For the prompt: whichever completer is current."""
        return DynamicCompleter(lambda: self.completer)

    def rebuild(self, lexicon: Lexicon) -> None:
        """Swap in a completer for this lexicon (swap, don't mutate)."""
        self.completer = self._build(lexicon)

    def after_command(self) -> None:
        """After a `:` command: if it looked (`:objects`), complete what it saw."""
        if self.session.workspace.last_look is not self._look:
            self.rebuild(self.session.lexicon)

    def _build(self, lexicon: Lexicon) -> LexiconCompleter:
        """Objects: what perception saw last (after `:objects`), else the scene's kinds, else every kind."""
        workspace = self.session.workspace
        look = workspace.last_look
        if look is not None:
            objects = [d.key for d in look.detections]
        elif workspace.has_world:
            objects = [o.of for o in workspace.robot.scene.objects]
        else:
            objects = list(lexicon.category("objects"))
        self._look = look
        return LexiconCompleter(completion_words(lexicon, objects, self.session.registry.names()))
