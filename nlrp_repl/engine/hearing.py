"""Speech for a session: the recogniser (built on first use, regenerated after every teach/forget) and its texts."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from nlrp_repl.engine.language import Antecedent, Language
from nlrp_repl.lexicon import Lexicon

STOP_WORDS_MAX = 3
"""A heard text this short, or shorter, is taken for a stop when one of the STOP_RIVALS next best is a stop."""
STOP_RIVALS = 3
"""How many of the command model's next best texts a short utterance's stop may be among.

A missed stop costs more than a false one: espeak's "stop" came out "drop it" with "stop it" next, "stop
now" as "tilt the" with "stop the" next.  On the command model's decodings of the benchmark's 1416
utterances (12 voices, 2026-12-17) the best texts held 54 of the 108 stops said, this rule 69, with the
same 2 false stops (a stop inside a long command is still heard only from the best text: there the next
best named "cease" for "scissors")."""


class Hearing:
    """The speech recogniser of one session, and the texts it hears that the parser understands."""

    def __init__(self, language: Language, antecedent: Antecedent, present: Callable[[], tuple[str, ...]]) -> None:
        self.language = language
        self.antecedent = antecedent
        self.present = present
        """The lexicon keys of the scene's objects: the command model expects these more than other objects."""
        self._recognizer: Any = None
        self._lock = threading.RLock()

    @property
    def recognizer(self) -> Any:
        """The speech recogniser for this lexicon, built on first use and regenerated after every teach/forget."""
        with self._lock:
            if self._recognizer is None:
                from nlrp_repl.speech import Recognizer

                self._recognizer = Recognizer(self.language.lexicon, present=self.present())
                self.language.listeners.append(self._lexicon_changed)
            return self._recognizer

    def _lexicon_changed(self, lexicon: Lexicon) -> None:
        with self._lock:
            self._recognizer.update(lexicon, self.present())

    def hear(self, audio: Any) -> Any:
        """The text of one utterance (16 kHz mono int16): a `speech.Heard`; nothing is understood or done.

        The recogniser proposes, the language core disposes: a short utterance is a stop when a stop is
        among its next best texts (STOP_RIVALS); otherwise, of the command model's best texts, the
        first that the parser understands is taken ("go go" is no command; "go go home" is).  When
        none is (or no path fits), the utterance is decoded again with the full language model, and
        that text comes back marked less certain.
        """
        recognizer = self.recognizer
        with self._lock:
            present = self.present()
            if recognizer.present != present:  # another scene: expect its objects
                recognizer.update(self.language.lexicon, present)
            heard = recognizer.recognize(audio)
        stop = self._stop_among(heard)
        if stop is not None:
            return replace(heard, text=stop)
        for option in (heard.text, *heard.alternatives) if heard.certain else ():
            if self.language.understands(option, self.antecedent.key):
                return replace(heard, text=option)
        with self._lock:
            return recognizer.free(audio, heard)

    def _stop_among(self, heard: Any) -> str | None:
        """A short utterance's stop among the command model's next best texts (see STOP_RIVALS), if any."""
        holds_stop = self.language.lexicon.rules.holds_stop
        if not heard.certain or len(heard.text.split()) > STOP_WORDS_MAX or holds_stop(heard.text):
            return None
        rivals = heard.alternatives[:STOP_RIVALS]
        return next((t for t in rivals if len(t.split()) <= STOP_WORDS_MAX and holds_stop(t)), None)

    def speakable_note(self, word: str | None) -> tuple[str, ...]:
        """Once speech is in use: whether a taught word can be said, and how its pronunciation was found."""
        if word is None or self._recognizer is None:
            return ()
        in_grammar, how = self._recognizer.speakable(word)
        if not in_grammar:
            return (f"'{word}' can be typed but not spoken (no pronunciation found)",)
        return () if how == "dictionary" else (f"'{word}' can be spoken (pronunciation from {how})",)
