"""Lexicon speed: the base files validated, and loading and teaching with many taught words (linear, not quadratic)."""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from pathlib import Path

from nlrp_repl.lexicon import LearnedOverlay, load_lexicon
from nlrp_repl.lexicon.schema import load_base
from nlrp_repl.lexicon.store import FILENAME, FORMAT
from nlrp_repl.lexicon.teach import teach
from nlrp_repl.paths import BASE_LEXICON_DIR

LETTERS = "abcdefghijklmnopqrstuvwxyz"


def _word(i: int) -> str:
    """A distinct made-up word of letters for each i ("zqa", "zqb", ...)."""
    out = ""
    while True:
        out = LETTERS[i % 26] + out
        i //= 26
        if i == 0:
            return "zq" + out


def write_overlay(directory: Path, n: int) -> None:
    """An overlay of n taught words, as teaching would leave it."""
    words = [
        {
            "word": _word(i),
            "category": "events",
            "key": "Grab",
            "taught_at": "2026-12-15T00:00:00+00:00",
            "sentence": f"{_word(i)} means grab",
        }
        for i in range(n)
    ]
    (directory / FILENAME).write_text(json.dumps({"format": FORMAT, "words": words}), encoding="utf-8")


def measure(n: int) -> tuple[float, float, float]:
    """Seconds to load a lexicon with n taught words, to teach one more, and the slower of two teachings after."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        write_overlay(d, n)
        start = time.perf_counter()
        lexicon, warnings = load_lexicon(d)
        load_s = time.perf_counter() - start
        assert not warnings and len(lexicon.learned) == n
        overlay = LearnedOverlay(d)
        times = []
        for word in ("yankity", "yankety", "yankoty"):  # as in a session: one teach after another
            start = time.perf_counter()
            _, lexicon = teach(overlay, lexicon, word, "grab", f"{word} means grab")
            times.append(time.perf_counter() - start)
    return load_s, times[0], max(times[1:])


def base_load_ms(repeats: int = 20) -> float:
    """Milliseconds to read and validate the base lexicon's files (the declared models), the median of `repeats`."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        load_base(BASE_LEXICON_DIR)
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1000


def run() -> list[tuple[str, str]]:
    """The figures: the base files validated; load and teach times at 5 k, 20 k and 50 k taught words.

    Aim at 50 k: < 1 s to load, < 0.2 s to teach.
    """
    rows = [("base lexicon files: read and validate", f"{base_load_ms():.1f} ms")]
    for n in (5_000, 20_000, 50_000):
        load_s, first_s, next_s = measure(n)
        rows.append(
            (f"{n // 1000} k taught words: load / teach / again", f"{load_s:.3f} s / {first_s:.3f} s / {next_s:.3f} s")
        )
    return rows
