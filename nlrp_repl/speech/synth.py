"""Test speech: commands said by espeak-ng or flite (Debian `espeak-ng`, `flite`) into WAV files, with noise.

Used by the tests and the speech benchmark, and handy for trying `:hear` without a microphone.  A voice is
written `engine:name[:words-per-minute]`: "espeak:en-us:150", "espeak:en-gb-x-rp:180", "flite:slt".
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nlrp_repl.errors import SpeechError

VOICE = "en-us"
WORDS_PER_MINUTE = 150
ENGINES = {"espeak": "espeak-ng", "flite": "flite"}
"""Each synthesiser and its program."""


@dataclass(frozen=True)
class Voice:
    """One synthetic speaker: the synthesiser, its voice and (espeak only) the speed in words per minute."""

    engine: str
    name: str
    wpm: int = WORDS_PER_MINUTE

    @classmethod
    def parse(cls, spec: str) -> Voice:
        """A voice from `engine:name[:wpm]`; SpeechError naming the spec and what would be valid."""
        parts = spec.split(":")
        if len(parts) not in (2, 3) or parts[0] not in ENGINES or not parts[1]:
            raise SpeechError(f"voice {spec!r} is not engine:name[:wpm] with engine one of {', '.join(ENGINES)}")
        if len(parts) == 3 and not (parts[2].isdigit() and 80 <= int(parts[2]) <= 400):
            raise SpeechError(f"voice {spec!r}: the speed {parts[2]!r} is not words per minute from 80 to 400")
        return cls(parts[0], parts[1], int(parts[2]) if len(parts) == 3 else WORDS_PER_MINUTE)

    def __str__(self) -> str:
        return f"{self.engine}:{self.name}" + (f":{self.wpm}" if self.engine == "espeak" else "")

    def available(self) -> bool:
        """Whether this voice's synthesiser is on the PATH."""
        return shutil.which(ENGINES[self.engine]) is not None


def espeak_available() -> bool:
    """Whether espeak-ng is on the PATH."""
    return shutil.which("espeak-ng") is not None


def say(text: str, path: str | Path, voice: str | Voice = VOICE, wpm: int = WORDS_PER_MINUTE) -> Path:
    """Write `text` spoken to the WAV file `path`: an espeak-ng voice name (with `wpm`) or a `Voice`."""
    v = voice if isinstance(voice, Voice) else Voice("espeak", voice, wpm)
    if not v.available():
        program = ENGINES[v.engine]
        raise SpeechError(f"{program} is not installed (Debian: apt-get install {program}); it makes test speech")
    path = Path(path)
    if v.engine == "espeak":
        args = ["espeak-ng", "-v", v.name, "-s", str(v.wpm), "-w", str(path), text]
    else:
        args = ["flite", "-voice", v.name, "-t", text, "-o", str(path)]
    done = subprocess.run(args, capture_output=True, text=True, check=False)
    if done.returncode != 0 or not path.exists():
        raise SpeechError(f"{v} could not say {text!r}: {done.stderr.strip() or done.returncode}")
    return path


def with_noise(audio: np.ndarray, snr_db: float, seed: int = 0) -> np.ndarray:
    """16 kHz int16 speech with seeded pink-ish noise added at `snr_db` (signal power over noise power, in dB)."""
    x = audio.astype(np.float64)
    rng = np.random.default_rng(seed)
    white = rng.normal(0.0, 1.0, x.size + 1)
    noise = white[1:] + 0.9 * white[:-1]  # more low than high frequencies, like a room's hum and fans
    voiced = x[np.abs(x) > 0.05 * np.abs(x).max()] if x.any() else x
    signal_power = float(np.mean(voiced**2)) if voiced.size else 0.0
    noise *= np.sqrt(signal_power / 10 ** (snr_db / 10) / float(np.mean(noise**2)))
    return np.clip(x + noise, -32768, 32767).astype(np.int16)
