"""WAV files as recorders write them: WAVE_FORMAT_EXTENSIBLE, 24-bit, float; bad headers and long files refused."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from nlrp_repl.errors import SpeechError
from nlrp_repl.speech.audio import MAX_COMMAND_S, read_wav

PCM_GUID_TAIL = bytes.fromhex("000000001000800000aa00389b71")


def wav(path: Path, samples: np.ndarray, rate: int, bits: int = 16, code: int = 1, extensible: bool = False) -> Path:
    """Write a WAV file by hand (the stdlib cannot write EXTENSIBLE or float)."""
    channels = samples.shape[1] if samples.ndim == 2 else 1
    if code == 3:
        data = samples.astype("<f4").tobytes()
    elif bits == 24:
        ints = samples.astype(np.int32).reshape(-1)
        data = b"".join(int(v & 0xFFFFFF).to_bytes(3, "little") for v in ints)
    else:
        data = samples.astype({8: np.uint8, 16: "<i2", 32: "<i4"}[bits]).tobytes()
    block = channels * bits // 8
    fmt = struct.pack("<HHIIHH", 0xFFFE if extensible else code, channels, rate, rate * block, block, bits)
    if extensible:
        fmt += struct.pack("<HHI", 22, bits, 0) + struct.pack("<H", code) + PCM_GUID_TAIL
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    path.write_bytes(b"RIFF" + struct.pack("<I", len(body)) + body)
    return path


def tone(seconds: float, rate: int, channels: int = 1, amplitude: float = 8000.0) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    x = amplitude * np.sin(2 * np.pi * 440 * t)
    return np.repeat(x[:, None], channels, axis=1) if channels > 1 else x


def test_an_extensible_16_bit_8_channel_96_khz_file_is_read(tmp_path: Path) -> None:
    path = wav(tmp_path / "sox.wav", tone(0.5, 96_000, channels=8), 96_000, extensible=True)
    audio = read_wav(path)
    assert audio.dtype == np.int16 and abs(len(audio) - 8000) <= 1
    assert 5000 < np.sqrt(np.mean(audio.astype(float) ** 2)) < 6500  # a sine of 8000 has an RMS of 5657


@pytest.mark.parametrize(("bits", "code", "scale"), [(24, 1, 256.0), (32, 3, 1 / 32767), (8, 1, None)])
def test_24_bit_float_and_8_bit_samples_are_read_on_the_16_bit_scale(tmp_path: Path, bits, code, scale) -> None:
    x = tone(0.5, 16_000)
    samples = x / 256 + 128 if scale is None else x * scale
    audio = read_wav(wav(tmp_path / "a.wav", samples, 16_000, bits=bits, code=code))
    assert np.max(np.abs(audio.astype(float) - x)) < 300


@pytest.mark.parametrize(("rate", "needle"), [(0, "a sample rate of 0 Hz"), (10**9, "1000 to 384000 Hz")])
def test_a_sample_rate_of_zero_or_absurd_is_refused(tmp_path: Path, rate: int, needle: str) -> None:
    path = wav(tmp_path / "zero.wav", tone(0.5, 16_000), 16_000)
    raw = bytearray(path.read_bytes())
    raw[24:28] = struct.pack("<I", rate)
    path.write_bytes(bytes(raw))
    with pytest.raises(SpeechError, match=needle):
        read_wav(path)


def test_a_recording_longer_than_a_command_is_refused_from_its_header(tmp_path: Path) -> None:
    path = tmp_path / "hour.wav"
    wav(path, tone(0.2, 16_000), 16_000)
    raw = bytearray(path.read_bytes())
    hour = 3600 * 16_000 * 2
    raw[40:44] = struct.pack("<I", hour)  # the header says an hour; only what the file holds would be read
    with path.open("wb") as fp:
        fp.write(bytes(raw))
        fp.truncate(44 + hour)  # a sparse hour of silence: big on paper, no memory to read the header
    with pytest.raises(SpeechError, match=rf"3600\.0 s long; a spoken command is at most {MAX_COMMAND_S:.0f} s"):
        read_wav(path)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        (b"RIFF\x04\x00\x00\x00WAVE", "no 'fmt ' chunk"),
        (b"not a wav at all", "no RIFF/WAVE header"),
        (b"RIFF\x10\x00\x00\x00WAVEfmt \x02\x00\x00\x00\x01\x00", "too short to say the format"),
    ],
)
def test_bad_headers_are_named(tmp_path: Path, data: bytes, needle: str) -> None:
    path = tmp_path / "bad.wav"
    path.write_bytes(data)
    with pytest.raises(SpeechError, match=needle):
        read_wav(path)
