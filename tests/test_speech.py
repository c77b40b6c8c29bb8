"""Speech foundations: audio in (any WAV, clear errors), pronunciations, and the grammar built from the lexicon.

Recognition itself (pocketsphinx on espeak-ng speech) is in test_speech_recognition.py.
"""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest

from nlrp_repl.errors import SpeechError
from nlrp_repl.lexicon import LearnedOverlay
from nlrp_repl.lexicon.teach import teach
from nlrp_repl.nlu import Parser
from nlrp_repl.speech import audio
from nlrp_repl.speech.denoise import denoised
from nlrp_repl.speech.grammar import build, parse_pattern, sentences, trigram_arpa
from nlrp_repl.speech.pronounce import letter_rules, pronounce
from nlrp_repl.speech.synth import Voice, with_noise


def write_wav(path: Path, samples: np.ndarray, rate: int, width: int = 2) -> None:
    channels = 1 if samples.ndim == 1 else samples.shape[1]
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        if width == 1:
            w.writeframes((samples / 256 + 128).astype(np.uint8).tobytes())
        else:
            w.writeframes(samples.astype(np.int16).tobytes())


def tone(seconds: float, rate: int, amplitude: float = 8000.0) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return amplitude * np.sin(2 * np.pi * 440 * t)


@pytest.mark.parametrize(("rate", "channels", "width"), [(16000, 1, 2), (22050, 1, 2), (44100, 2, 2), (8000, 1, 1)])
def test_any_common_wav_becomes_16k_mono(tmp_path: Path, rate: int, channels: int, width: int) -> None:
    x = tone(1.0, rate)
    if channels == 2:
        x = np.stack([x, x], axis=1)
    path = tmp_path / "a.wav"
    write_wav(path, x, rate, width)
    out = audio.read_wav(path)
    assert out.dtype == np.int16 and out.ndim == 1
    assert abs(out.size - 16000) <= 2
    assert 4000 < np.abs(out).max() < 9000


def test_silent_corrupt_and_missing_files_say_so(tmp_path: Path) -> None:
    silent = tmp_path / "silent.wav"
    write_wav(silent, np.zeros(16000), 16000)
    with pytest.raises(SpeechError, match="silent"):
        audio.read_wav(silent)
    junk = tmp_path / "junk.wav"
    junk.write_bytes(b"RIFF....not a wave at all")
    with pytest.raises(SpeechError, match=r"junk\.wav is not a readable WAV file"):
        audio.read_wav(junk)
    with pytest.raises(SpeechError, match="no audio file"):
        audio.read_wav(tmp_path / "missing.wav")
    short = tmp_path / "short.wav"
    write_wav(short, tone(0.02, 16000), 16000)
    with pytest.raises(SpeechError, match="too short"):
        audio.read_wav(short)


def test_no_microphone_is_a_clear_message() -> None:
    with pytest.raises(SpeechError, match=r"no microphone|PortAudio|heard nothing"):
        audio.record_utterance(max_s=0.2)


def test_pronunciations_fall_back_in_order() -> None:
    cmu = {"meters": "M IY T ER Z", "clock": "K L AA K", "wise": "W AY Z"}.get
    assert pronounce("meters", cmu) == ("M IY T ER Z", "dictionary")
    assert pronounce("metres", cmu) == ("M IY T ER Z", "dictionary (American spelling)")
    assert pronounce("clockwise", cmu) == ("K L AA K W AY Z", "two dictionary words")
    assert pronounce("scooch", cmu) == ("S K UW CH", "letter rules (rough)")
    assert letter_rules("yank") == "Y AE NG K"


def test_grammar_covers_the_lexicon_and_taught_words(tmp_path: Path, base_lexicon) -> None:
    g = build(base_lexicon)
    for word in ("grab", "teddy", "bear", "forward", "centimetres", "degrees", "joint", "then", "means", "thirty"):
        assert word in g.words
    assert "zorblax" not in g.words
    _, taught = teach(LearnedOverlay(tmp_path), base_lexicon, "zorblax", "grab", "zorblax means grab")
    after = build(taught)
    assert "zorblax" in after.words
    assert any(s.startswith("zorblax ") for s in sentences(taught, n=200))


def test_lines_drawn_from_the_skeletons_are_commands_the_parser_understands(base_lexicon) -> None:
    parser = Parser(base_lexicon)
    lines = sentences(base_lexicon, n=300, seed=3)
    kinds = [parser.parse(line, "Cup").result.kind for line in lines]  # "it" is the cup
    understood = sum(k != "not_understood" for k in kinds)
    # the skeletons are the command model: what it expects to hear should be what the language core reads
    # (277 of 300 on 2026-12-17; what it refuses are rare mixes: "point towards between me", "grab there")
    assert understood >= 0.85 * len(lines), [ln for ln, k in zip(lines, kinds, strict=True) if k == "not_understood"]
    assert {"command", "teach", "question", "negated"} <= set(kinds)


def test_speech_patterns_name_what_is_wrong() -> None:
    assert parse_pattern("2* {Grab} [the] (cup | <thing>)") == (
        2.0,
        [("class", "Grab"), ("opt", ["the"]), ("alt", [["cup"], [("rule", "thing")]])],
    )
    with pytest.raises(SpeechError, match=r"'\[' is never closed"):
        parse_pattern("{Grab} [the cup")
    with pytest.raises(SpeechError, match="unexpected '5'"):
        parse_pattern("move 5% up")


def test_voices_and_noise_for_test_speech() -> None:
    assert Voice.parse("espeak:en-us:180") == Voice("espeak", "en-us", 180)
    assert str(Voice.parse("flite:slt")) == "flite:slt"
    for bad, why in [("slt", "engine:name"), ("say:en", "engine:name"), ("espeak:en-us:fast", "words per minute")]:
        with pytest.raises(SpeechError, match=why):
            Voice.parse(bad)
    speech = (8000 * np.sin(np.arange(16000) / 5.0)).astype(np.int16)
    noisy = with_noise(speech, 10.0, seed=1)
    snr = 10 * np.log10(np.mean(speech.astype(float) ** 2) / np.mean((noisy.astype(float) - speech) ** 2))
    assert snr == pytest.approx(10.0, abs=0.5)
    assert np.array_equal(noisy, with_noise(speech, 10.0, seed=1))  # seeded: the same file decodes the same way


def test_the_trigram_model_is_a_valid_backoff_model() -> None:
    arpa, vocab = trigram_arpa(["move forward ten centimetres", "move up ten centimetres", "grab the cup"])
    assert vocab == {"move", "forward", "ten", "centimetres", "up", "grab", "the", "cup"}
    lines = arpa.splitlines()
    assert lines[0] == "\\data\\" and lines[-1] == "\\end\\"
    unigrams = [ln.split("\t") for ln in lines[lines.index("\\1-grams:") + 1 : lines.index("\\2-grams:") - 1]]
    total = sum(10 ** float(parts[0]) for parts in unigrams if parts[1] != "<s>")
    assert total == pytest.approx(1.0, abs=1e-4)  # log probabilities are written to 5 decimals


def test_trigrams_left_out_below_the_cutoff_go_to_the_backoff() -> None:
    corpus = ["move up ten centimetres", "move up ten centimetres", "move forward ten centimetres", "grab the cup"]
    arpa, vocab = trigram_arpa(corpus, cutoff=2)
    grams: dict[tuple[str, ...], tuple[float, float]] = {}
    for line in arpa.splitlines():
        parts = line.split("\t")
        if len(parts) >= 2:
            grams[tuple(parts[1].split())] = (10 ** float(parts[0]), 10 ** float(parts[2]) if len(parts) > 2 else 1.0)

    def p(word: str, *history: str) -> float:  # the ARPA backoff rule
        if (*history, word) in grams:
            return grams[(*history, word)][0]
        weight = grams.get(tuple(history), (0.0, 1.0))[1]
        return weight * p(word, *history[1:])

    assert ("<s>", "move", "up") in grams and ("<s>", "move", "forward") not in grams  # drawn twice / once
    for history in (("<s>", "move"), ("move", "up"), ("the", "cup")):
        assert sum(p(w, *history) for w in [*vocab, "</s>"]) == pytest.approx(1.0, abs=1e-3), history


def test_steady_noise_is_taken_out_and_clean_audio_left_alone() -> None:
    t = np.arange(32000) / 16000
    voiced = (np.sin(2 * np.pi * 3 * t) > 0).astype(float)  # 1/6 s bursts with pauses between, like words
    speech = (6000 * voiced * np.sin(2 * np.pi * 440 * t)).astype(np.int16)
    assert np.array_equal(denoised(speech), speech)  # no noise floor to subtract: as it was
    noisy = with_noise(speech, 15.0, seed=2)
    cleaned = denoised(noisy)

    def snr(x: np.ndarray) -> float:
        return float(10 * np.log10(np.mean(speech.astype(float) ** 2) / np.mean((x.astype(float) - speech) ** 2)))

    assert snr(cleaned) > snr(noisy) + 5  # the noise between the bursts is gone, the bursts kept
    assert cleaned.dtype == np.int16 and cleaned.size == noisy.size
    assert np.array_equal(denoised(noisy[:300]), noisy[:300])  # shorter than a frame: as it was
