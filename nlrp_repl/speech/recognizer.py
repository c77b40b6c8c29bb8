"""The offline recogniser: pocketsphinx with the lexicon's command model first, its full language model as fallback.

Steady background noise is subtracted first (`denoise`).  One decoder holds two searches: the command
model (a closed trigram over lines drawn from sentence skeletons, see `grammar`; regenerated the moment a
word is taught or forgotten) and the US English language model shipped in the pocketsphinx wheel.  An
utterance is decoded once, with the command model; only when its result is doubtful (no path through the
command model, or none of its best texts understood by the language core: see `engine.hearing`) is it
decoded again with the language model, whose text is marked less certain.
"""

from __future__ import annotations

import hashlib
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
from nlrp_repl.speech.denoise import denoised
from nlrp_repl.speech.pronounce import pronounce

GRAMMAR = "nlrp_grammar"
SEARCH: dict[str, Any] = {"lw": 8.0, "wip": 0.05, "fwdflat": False}
"""pocketsphinx's search settings: trust in the word model over the acoustics (its default 6.5), a word
insertion penalty (its default 0.65 let short words creep in: "put that up to the box"; 0.05 cut the
benchmark's word errors by a tenth), and one pass over the lexicon tree (the flat second pass took half
as long again and heard no more).  Halving the frame rate (ds=2) was faster but lost espeak's words."""
N_BEST = 10
"""Alternatives kept from the command model's search (the session takes the first it understands)."""
DITHER_RMS = 8.0
"""Noise (16-bit units) added before decoding.  Synthesised or edited audio holds runs of exact zeros
between words; their log energy is minus infinity to the feature extractor, which then labels the
following words silence ("open the gripper" was heard as "open").  A microphone never gives exact
zeros; the noise is 50 dB below speech and seeded, so a file always decodes the same way."""
PAD_S = 0.1
"""Silence put before and after an utterance [s].  The acoustic model expects a breath of silence before
the first word; espeak-ng starts speaking 13 ms into its files, and its first words were lost ("stop"
heard as "drop it", "grab the cup" as "robot up").  A recording cut close to the voice is no different."""


@dataclass(frozen=True)
class Decoding:
    """One search's result: its text, path score, frames decoded and decoding time."""

    text: str
    score: float
    frames: int
    seconds: float
    alternatives: tuple[str, ...] = ()
    """The next best texts of the search, best first (for the command grammar)."""
    posterior: float = 0.0
    """pocketsphinx's posterior probability of the text (from its word lattice)."""


@dataclass(frozen=True)
class Heard:
    """What the recogniser heard: the text, which search produced it, and how sure it is (0-1).

    The confidence is the posterior of the command model's text, or 0.3 for the full language model's
    (which is never acted on unconfirmed).
    """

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

    def __init__(self, lexicon: Lexicon, related: Iterable[str] = (), present: Iterable[str] = ()) -> None:
        from pocketsphinx import Decoder

        self.decoder = Decoder(loglevel="FATAL", **SEARCH)
        self.lm_search = self.decoder.current_search()
        self.approximate: dict[str, str] = {}
        """Words whose pronunciation came from a fallback, and which one."""
        self.related = list(related)
        self._last_prepared: tuple[bytes, bytes] | None = None
        """The last utterance's key and its prepared audio (see `_prepared`)."""
        self.update(lexicon, tuple(present))

    def update(self, lexicon: Lexicon, present: tuple[str, ...] = ()) -> None:
        """Regenerate the command model (and pronunciations) from a lexicon snapshot and the objects present."""
        t = time.perf_counter()
        g = grammar.build(lexicon, self.related, present)
        self.present = present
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
        self.build_s = time.perf_counter() - t

    def speakable(self, word: str) -> tuple[bool, str]:
        """Whether a taught word can be spoken, and how its pronunciation was found."""
        how = self.approximate.get(word.lower())
        words = word.lower().split()
        in_grammar = all(w in self.grammar.words and self.decoder.lookup_word(w) is not None for w in words)
        return in_grammar, how or "dictionary"

    def _prepared(self, audio: np.ndarray) -> bytes:
        """The utterance denoised and dithered, as the decoder takes it: once, though both searches decode it."""
        key = hashlib.blake2b(audio.tobytes(), digest_size=16).digest()
        if self._last_prepared is None or self._last_prepared[0] != key:
            self._last_prepared = (key, dithered(denoised(audio)).tobytes())
        return self._last_prepared[1]

    def decode(self, audio: np.ndarray, search: str = GRAMMAR) -> Decoding:
        """One search over one utterance (16 kHz mono int16): GRAMMAR, or `lm_search` (the full language model)."""
        t = time.perf_counter()
        d = self.decoder
        d.activate_search(search)
        d.start_utt()
        d.process_raw(self._prepared(audio), no_search=False, full_utt=True)
        d.end_utt()
        hyp = d.hyp()
        frames = max(1, d.n_frames())
        if hyp is None:
            return Decoding("", -math.inf, frames, time.perf_counter() - t)
        text = hyp.hypstr.strip()
        others: tuple[str, ...] = ()
        if search == GRAMMAR:
            nbest = (" ".join(h.hypstr.split()) for h in itertools.islice(d.nbest(), N_BEST) if h is not None)
            others = tuple(o for o in dict.fromkeys(nbest) if o and o != text)
        return Decoding(text, float(hyp.best_score), frames, time.perf_counter() - t, others, float(d.get_prob()))

    def recognize(self, audio: np.ndarray) -> Heard:
        """The command model's text of one utterance (16 kHz mono int16), with its next best texts.

        Empty (and not `certain`) when no path through the command model fits; then `free` is the
        language model's reading.
        """
        g = self.decode(audio, GRAMMAR)
        seconds = audio.size / RATE
        return Heard(g.text, "grammar", g.posterior if g.text else 0.0, seconds, g.seconds, g.alternatives)

    def free(self, audio: np.ndarray, earlier: Heard | None = None) -> Heard:
        """The full language model's text of one utterance, marked less certain (after a doubtful `recognize`)."""
        lm = self.decode(audio, self.lm_search)
        spent = earlier.decode_s if earlier else 0.0
        return Heard(lm.text, "language_model", 0.3 if lm.text else 0.0, audio.size / RATE, spent + lm.seconds)


def dithered(audio: np.ndarray) -> np.ndarray:
    """The audio between PAD_S of silence, with DITHER_RMS of seeded noise added (see both)."""
    pad = np.zeros(round(PAD_S * RATE), dtype=audio.dtype)
    audio = np.concatenate([pad, audio, pad])
    noise = np.random.default_rng(0).normal(0.0, DITHER_RMS, audio.size)
    return np.clip(audio.astype(np.float64) + noise, -32768, 32767).astype(np.int16)
