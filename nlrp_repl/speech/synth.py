"""Test speech: commands said by espeak-ng (Debian `espeak-ng`) into WAV files.

Used by the tests and the speech benchmark, and handy for trying `:hear` without a microphone.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from nlrp_repl.errors import SpeechError

VOICE = "en-us"
WORDS_PER_MINUTE = 150


def espeak_available() -> bool:
    """Whether espeak-ng is on the PATH."""
    return shutil.which("espeak-ng") is not None


def say(text: str, path: str | Path, voice: str = VOICE, wpm: int = WORDS_PER_MINUTE) -> Path:
    """Write `text` spoken by espeak-ng to the WAV file `path` (22.05 kHz mono)."""
    if not espeak_available():
        raise SpeechError("espeak-ng is not installed (Debian: apt-get install espeak-ng); it makes test speech")
    path = Path(path)
    done = subprocess.run(
        ["espeak-ng", "-v", voice, "-s", str(wpm), "-w", str(path), text], capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise SpeechError(f"espeak-ng could not say {text!r}: {done.stderr.strip() or done.returncode}")
    return path
