"""The offline recogniser: pocketsphinx with the lexicon's grammar first, its full language model as fallback.

One decoder holds two searches: the command grammar (see `grammar`; regenerated the moment a word
is taught or forgotten) and the US English language model shipped in the pocketsphinx wheel.  Every utterance
is decoded with both; the grammar's words are taken unless the acoustic evidence says the
utterance lies outside it, and then the language model's text is returned, marked less certain.
"""

from __future__ import annotations

import itertools
import math
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.speech import grammar
from nlrp_repl.speech.audio import RATE
from nlrp_repl.speech.pronounce import pronounce

GRAMMAR = "nlrp_grammar"
LANGUAGE_WEIGHT = 8.0
"""Trust in the word model over the acoustics (pocketsphinx's default is 6.5).
Of 8, 12 and 20, 8 heard the most benchmark commands right."""
OUT_OF_GRAMMAR_SCORE_PER_FRAME = 40.0
"""A grammar path scoring this much worse per frame than the free language model is taken as wrong."""
N_BEST = 10
"""Alternatives kept from the command grammar's search (the session takes the first it understands)."""
DITHER_RMS = 8.0
"""Noise (16-bit units) added before decoding.  Synthesised or edited audio holds runs of exact zeros
between words; their log energy is minus infinity to the feature extractor, which then labels the
following words silence ("open the gripper" was heard as "open").  A microphone never gives exact
zeros; the noise is 50 dB below speech and seeded, so a file always decodes the same way."""


@dataclass(frozen=True)
class Decoding:
    """One search's result: its text, path score, frames decoded and decoding time."""

    text: str
    score: float
    frames: int
    seconds: float
    alternatives: tuple[str, ...] = ()
    """The next best texts of the search, best first (for the command grammar)."""


@dataclass(frozen=True)
class Heard:
    """What the recogniser heard: the text, which search produced it, and how sure it is (0-1)."""

    text: str
    source: str
    confidence: float
    seconds: float = 0.0
    decode_s: float = 0.0
    alternatives: tuple[str, ...] = ()
    """The command grammar's next best texts, for the language core to choose from."""

    @property
    def certain(self) -> bool:
        """Whether the command grammar heard it (act on it); otherwise show it and ask first."""
        return self.source == "grammar" and bool(self.text)

    def to_json(self) -> dict[str, Any]:
        """The `heard` field of `nlrp parse --json --audio`."""
        return {"text": self.text, "source": self.source, "confidence": round(self.confidence, 3)}


class Recognizer:
    """Speech to text for one lexicon snapshot; `update` swaps in the grammar of a new snapshot."""

    def __init__(self, lexicon: Lexicon, related: Iterable[str] = ()) -> None:
        from pocketsphinx import Decoder

        self.decoder = Decoder(loglevel="FATAL", lw=LANGUAGE_WEIGHT)
        self.lm_search = self.decoder.current_search()
        self.approximate: dict[str, str] = {}
        """Words whose pronunciation came from a fallback, and which one."""
        self.related = list(related)
        self.update(lexicon)

    def update(self, lexicon: Lexicon) -> None:
        """Regenerate the grammar (and pronunciations) from a lexicon snapshot."""
        g = grammar.build(lexicon, self.related)
        for word in sorted(g.words):
            if self.decoder.lookup_word(word) is None:
                phones, how = pronounce(word, self.decoder.lookup_word)
                if phones:
                    self.decoder.add_word(word, phones, False)
                    self.approximate[word] = how
        with tempfile.TemporaryDirectory(prefix="nlrp-lm-") as tmp:
            path = Path(tmp) / "commands.arpa"
            path.write_text(g.arpa, encoding="ascii")
            self.decoder.add_lm_file(GRAMMAR, str(path))
        self.grammar = g

    def speakable(self, word: str) -> tuple[bool, str]:
        """Whether a taught word can be spoken, and how its pronunciation was found."""
        how = self.approximate.get(word.lower())
        words = word.lower().split()
        in_grammar = all(w in self.grammar.words and self.decoder.lookup_word(w) is not None for w in words)
        return in_grammar, how or "dictionary"

    def decode(self, audio: np.ndarray, search: str = GRAMMAR) -> Decoding:
        """One search over one utterance (16 kHz mono int16): GRAMMAR, or `lm_search` (the full language model)."""
        t = time.perf_counter()
        d = self.decoder
        d.activate_search(search)
        d.start_utt()
        d.process_raw(dithered(audio).tobytes(), no_search=False, full_utt=True)
        d.end_utt()
        hyp = d.hyp()
        frames = max(1, d.n_frames())
        if hyp is None:
            return Decoding("", -math.inf, frames, time.perf_counter() - t)
        text = hyp.hypstr.strip()
        others: tuple[str, ...] = ()
        if search == GRAMMAR:
            nbest = (" ".join(h.hypstr.split()) for h in itertools.islice(d.nbest(), N_BEST))
            others = tuple(o for o in dict.fromkeys(nbest) if o and o != text)
        return Decoding(text, float(hyp.best_score), frames, time.perf_counter() - t, others)

    def recognize(self, audio: np.ndarray) -> Heard:
        """The text of one utterance (16 kHz mono int16)."""
        g = self.decode(audio, GRAMMAR)
        lm = self.decode(audio, self.lm_search)
        seconds = audio.size / RATE
        gap = (lm.score - g.score) / g.frames if g.text else math.inf
        if g.text and gap < OUT_OF_GRAMMAR_SCORE_PER_FRAME:
            lm_words = set(lm.text.split())
            words = g.text.split()
            overlap = sum(w in lm_words for w in words) / len(words)
            confidence = max(0.5, min(1.0, 0.6 + 0.4 * overlap))
            return Heard(g.text, "grammar", confidence, seconds, g.seconds + lm.seconds, g.alternatives)
        return Heard(lm.text, "language_model", 0.3 if lm.text else 0.0, seconds, g.seconds + lm.seconds)


def dithered(audio: np.ndarray) -> np.ndarray:
    """The audio with DITHER_RMS of seeded noise added (see DITHER_RMS)."""
    noise = np.random.default_rng(0).normal(0.0, DITHER_RMS, audio.size)
    return np.clip(audio.astype(np.float64) + noise, -32768, 32767).astype(np.int16)
