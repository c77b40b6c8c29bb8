"""Audio in: WAV files of any common rate and channel count, and one utterance from the microphone.

Everything becomes 16 kHz mono 16-bit PCM, what the recogniser's acoustic model expects.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from nlrp_repl.errors import SpeechError

RATE = 16000
MAX_COMMAND_S = 30.0
"""The longest recording taken as one spoken command [s]."""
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


def read_wav(path: str | Path, max_s: float = MAX_COMMAND_S) -> np.ndarray:
    """A WAV file as 16 kHz mono int16; SpeechError naming the file when it is unreadable, silent or too long.

    PCM of 8, 16, 24 or 32 bits (plain, or WAVE_FORMAT_EXTENSIBLE as sox and many recorders write
    it) and 32-bit float, any rate and channel count.  A recording longer than a command can be
    (`max_s`) is refused from its header, before its samples are read: memory stays bounded.
    """
    path = Path(path)
    try:
        with path.open("rb") as fp:
            fmt, data_bytes = _riff_chunks(fp, path)
            frame_bytes = fmt.channels * fmt.width
            seconds = data_bytes / frame_bytes / fmt.rate
            if seconds > max_s:
                raise SpeechError(
                    f"{path} is {seconds:.1f} s long; a spoken command is at most {max_s:.0f} s — cut it"
                    f" (e.g. 'sox {path.name} short.wav trim 0 {max_s:.0f}')"
                )
            if data_bytes > MAX_BYTES:
                raise SpeechError(
                    f"{path} holds {data_bytes / 1e6:.0f} MB of samples; a spoken command needs far less"
                    f" (at most {MAX_BYTES / 1e6:.0f} MB) — mix it down or cut it"
                )
            raw = fp.read(data_bytes)
    except FileNotFoundError:
        raise SpeechError(f"no audio file {path}") from None
    except OSError as exc:
        raise SpeechError(f"cannot read the audio file {path}: {exc.strerror or exc}") from None
    raw = raw[: len(raw) // frame_bytes * frame_bytes]
    data = _samples(raw, fmt)
    if fmt.channels > 1:
        data = data.reshape(-1, fmt.channels)
    audio = to_16k_mono(data, fmt.rate)
    check_speech(audio, str(path))
    return audio


@dataclass(frozen=True)
class WavFormat:
    """What a WAV file's fmt chunk says: sample encoding ("pcm" or "float"), channels, rate [Hz], bytes per sample."""

    encoding: str
    channels: int
    rate: int
    width: int


_PCM, _FLOAT, _EXTENSIBLE = 1, 3, 0xFFFE
MAX_CHANNELS = 32
MAX_BYTES = 128_000_000
"""The most sample data read from one file (30 s of 8 channels at 96 kHz in 32 bits is 92 MB)."""


def _riff_chunks(fp: BinaryIO, path: Path) -> tuple[WavFormat, int]:
    """Read a RIFF/WAVE header up to the start of the samples: the format, and how many bytes of samples follow."""
    bad = f"{path} is not a readable WAV file"
    head = fp.read(12)
    if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        raise SpeechError(f"{bad} (no RIFF/WAVE header); give a PCM WAV file, any rate")
    fmt: WavFormat | None = None
    while True:
        header = fp.read(8)
        if len(header) < 8:
            raise SpeechError(f"{bad} (no 'data' chunk)" if fmt else f"{bad} (no 'fmt ' chunk)")
        tag, size = header[:4], struct.unpack("<I", header[4:])[0]
        if tag == b"fmt ":
            fmt = _format(fp.read(min(size, 64)), path)
            fp.seek(max(0, size - 64) + (size & 1), 1)
        elif tag == b"data":
            if fmt is None:
                raise SpeechError(f"{bad} ('data' comes before 'fmt ')")
            here = fp.tell()
            end = fp.seek(0, 2)
            fp.seek(here)
            return fmt, min(size, end - here)  # a header that claims more than the file holds: what it holds
        else:
            fp.seek(size + (size & 1), 1)


def _format(body: bytes, path: Path) -> WavFormat:
    if len(body) < 16:
        raise SpeechError(f"{path}: the WAV format chunk is {len(body)} bytes, too short to say the format")
    code, channels, rate, _, _, bits = struct.unpack("<HHIIHH", body[:16])
    if code == _EXTENSIBLE and len(body) >= 26:
        code = struct.unpack("<H", body[24:26])[0]  # the sub-format GUID starts with the plain format code
    if code not in (_PCM, _FLOAT):
        raise SpeechError(f"{path}: WAV format code {code:#x} is not supported; give PCM (or 32-bit float) samples")
    if not 1 <= channels <= MAX_CHANNELS:
        raise SpeechError(f"{path}: {channels} channels; a WAV file has 1 to {MAX_CHANNELS}")
    if not 1000 <= rate <= 384_000:
        raise SpeechError(f"{path}: a sample rate of {rate} Hz is not one a recording has; valid: 1000 to 384000 Hz")
    width = (bits + 7) // 8
    valid = (1, 2, 3, 4) if code == _PCM else (4,)
    if width not in valid:
        kind = "PCM" if code == _PCM else "float"
        raise SpeechError(f"{path}: {bits}-bit {kind} samples are not supported; use 8, 16, 24 or 32-bit PCM")
    return WavFormat("pcm" if code == _PCM else "float", channels, rate, width)


def _samples(raw: bytes, fmt: WavFormat) -> np.ndarray:
    """Samples as float64 on the 16-bit scale."""
    if fmt.encoding == "float":
        data = np.frombuffer(raw, dtype="<f4").astype(np.float64) * 32767
        return np.nan_to_num(data, nan=0.0, posinf=32767, neginf=-32768)
    if fmt.width == 1:
        return (np.frombuffer(raw, dtype=np.uint8).astype(np.float64) - 128) * 256
    if fmt.width == 2:
        return np.frombuffer(raw, dtype="<i2").astype(np.float64)
    if fmt.width == 3:
        b = np.frombuffer(raw, dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        value = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        return np.where(value >= 1 << 23, value - (1 << 24), value).astype(np.float64) / 256
    return np.frombuffer(raw, dtype="<i4").astype(np.float64) / 65536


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
