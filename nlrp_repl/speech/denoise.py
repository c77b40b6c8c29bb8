"""Spectral subtraction before decoding: the steady noise of a room (fans, hum, hiss) taken out of an utterance.

pocketsphinx's acoustic model was trained on clean speech: with noise at 20 dB SNR beside the voice its
silence model no longer fits the pauses, and it hears words in them (flite's slt: 7 % of words wrong
clean, 71 % with that noise).  The noise's spectrum is estimated from the quietest tenth of the
utterance's frames (a recording ends in 0.8 s of quiet, see `audio.record_utterance`), subtracted from
every frame's power spectrum (over-subtracted, to take out its peaks too, down to a floor that keeps
the result from sounding like bubbles), and the audio put together again.  Only where there is noise to
take out: when the quietest frames are more than NOISY_DB below the loudest (a quiet room, or synthetic
speech: 50-120 dB below), the audio is left as it is; subtracting there cost clean voices words (slt 7 % ->
10 % wrong).
"""

from __future__ import annotations

import numpy as np

FRAME, HOP = 512, 128
"""Analysis frames [samples at 16 kHz] (32 ms, a Hann window) and their step (four per frame)."""
QUIETEST = 0.1
"""The share of an utterance's frames, the quietest, taken for noise."""
OVER_SUBTRACT = 4.0
"""How many times the noise's power is subtracted (its estimate is a mean; its frames vary about it)."""
FLOOR = 0.05
"""The least share of a frequency's power that is kept."""
NOISY_DB = -40.0
"""Noise this loud beside the loudest frames, or louder, is subtracted (at 30 dB SNR it is -33 dB, clean -50 dB)."""


def denoised(audio: np.ndarray) -> np.ndarray:
    """16 kHz int16 audio with the steady noise subtracted (as it was when shorter than a frame)."""
    x = audio.astype(np.float64)
    if x.size <= FRAME:
        return audio
    window = np.hanning(FRAME + 1)[:-1]
    padded = np.pad(x, FRAME, mode="reflect")
    frames = np.lib.stride_tricks.sliding_window_view(padded, FRAME)[::HOP] * window
    spectra = np.fft.rfft(frames, axis=1)
    power = np.abs(spectra) ** 2
    energy = power.sum(axis=1)
    order = np.argsort(energy)
    n = max(3, round(QUIETEST * len(order)))
    if energy[order[:n]].mean() < 10 ** (NOISY_DB / 10) * energy[order[-n:]].mean():
        return audio  # a quiet room: nothing to take out
    noise = power[order[:n]].mean(axis=0)
    gain = np.sqrt(np.maximum(1.0 - OVER_SUBTRACT * noise / np.maximum(power, 1e-12), FLOOR))
    pieces = np.fft.irfft(spectra * gain, FRAME, axis=1) * window
    out, weight = np.zeros(padded.size), np.zeros(padded.size)
    for k, piece in enumerate(pieces):
        out[k * HOP : k * HOP + FRAME] += piece
        weight[k * HOP : k * HOP + FRAME] += window**2
    y = out / np.maximum(weight, 1e-9)
    return np.clip(y[FRAME : FRAME + x.size], -32768, 32767).astype(np.int16)
