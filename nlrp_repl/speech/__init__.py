"""Speech: audio in, text out — offline, with a grammar generated from the lexicon."""

from nlrp_repl.speech.recognizer import Heard, Recognizer

__all__ = ["Heard", "Recognizer"]
