"""Audio in: WAV files of any common rate and channel count, and one utterance from the microphone.

Everything becomes 16 kHz mono 16-bit PCM, what the recogniser's acoustic model expects.
"""

from __future__ import annotations

import wave
from pathlib import Path
from typing import Any

import numpy as np

from nlrp_repl.errors import SpeechError

RATE = 16000
SILENCE_RMS = 60.0
"""Below this RMS (16-bit units) a recording holds no speech."""


def to_16k_mono(samples: np.ndarray, rate: int) -> np.ndarray:
    """Mix to mono and resample to 16 kHz, as int16.

    Resampling is band-limited (the spectrum cut or zero-padded, as scipy's `resample`): plain
    interpolation folds the 8-11 kHz content of 22 kHz speech onto the band the acoustic model
    hears, and cost a third of the words in tests.
    """
    x = samples.astype(np.float64)
    if x.ndim == 2:
        x = x.mean(axis=1)
    if rate != RATE and len(x) > 1:
        n = round(len(x) * RATE / rate)
        spectrum = np.fft.rfft(x)
        keep = min(len(spectrum), n // 2 + 1)
        x = np.fft.irfft(spectrum[:keep], n) * (n / len(x))
    return np.clip(x, -32768, 32767).astype(np.int16)


def read_wav(path: str | Path) -> np.ndarray:
    """A WAV file as 16 kHz mono int16; SpeechError naming the file when it is unreadable or silent."""
    path = Path(path)
    try:
        with wave.open(str(path), "rb") as w:
            channels, width, rate, frames = w.getnchannels(), w.getsampwidth(), w.getframerate(), w.getnframes()
            raw = w.readframes(frames)
    except FileNotFoundError:
        raise SpeechError(f"no audio file {path}") from None
    except (wave.Error, EOFError, OSError) as exc:
        raise SpeechError(f"{path} is not a readable WAV file ({exc}); give 16-bit PCM WAV, any rate") from None
    if width not in (1, 2, 4):
        raise SpeechError(f"{path}: {8 * width}-bit samples are not supported; use 8, 16 or 32-bit PCM")
    dtype = {1: np.uint8, 2: np.int16, 4: np.int32}[width]
    data = np.frombuffer(raw, dtype=dtype).astype(np.float64)
    if width == 1:
        data = (data - 128) * 256
    elif width == 4:
        data = data / 65536
    if channels > 1:
        data = data[: len(data) // channels * channels].reshape(-1, channels)
    audio = to_16k_mono(data, rate)
    check_speech(audio, str(path))
    return audio


def check_speech(audio: np.ndarray, what: str) -> None:
    """SpeechError when there is nothing to recognise (empty or silent)."""
    if audio.size < RATE // 10:
        raise SpeechError(f"{what} is too short to hold a command ({audio.size / RATE:.2f} s)")
    rms = float(np.sqrt(np.mean(audio.astype(np.float64) ** 2)))
    if rms < SILENCE_RMS:
        raise SpeechError(f"{what} is silent (RMS {rms:.0f}); nothing to recognise")


def record_utterance(max_s: float = 8.0, silence_s: float = 0.8, on_level: Any = None) -> np.ndarray:
    """One utterance from the default microphone: starts at speech, ends after `silence_s` of quiet.

    SpeechError, with what to do, when PortAudio or an input device is missing.
    """
    try:
        import sounddevice as sd
    except OSError as exc:
        raise SpeechError(
            f"no audio input: PortAudio is missing ({exc}); install libportaudio2, or use :hear FILE.wav"
        ) from None
    try:
        device = sd.query_devices(kind="input")
    except Exception as exc:  # sounddevice raises PortAudioError or ValueError
        raise SpeechError(f"no microphone found ({exc}); use ':hear FILE.wav' to speak from a recording") from None
    block = int(RATE * 0.03)
    chunks: list[np.ndarray] = []
    started, quiet = False, 0.0
    threshold = SILENCE_RMS * 5
    with sd.InputStream(samplerate=RATE, channels=1, dtype="int16", device=device.get("index")) as stream:
        elapsed = 0.0
        while elapsed < max_s:
            data, _ = stream.read(block)
            chunk = data[:, 0].copy()
            elapsed += block / RATE
            level = float(np.sqrt(np.mean(chunk.astype(np.float64) ** 2)))
            if on_level is not None:
                on_level(level)
            if level > threshold:
                started, quiet = True, 0.0
            elif started:
                quiet += block / RATE
            if started:
                chunks.append(chunk)
                if quiet >= silence_s:
                    break
    if not chunks:
        raise SpeechError(f"heard nothing in {max_s:.0f} s; speak after the prompt, or use ':hear FILE.wav'")
    return np.concatenate(chunks)
