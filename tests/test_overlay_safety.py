"""The learned overlay survives crashes at any instant and concurrent writers."""

from __future__ import annotations

import json
import random
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nlrp_repl.lexicon import LearnedOverlay
from nlrp_repl.lexicon.model import LearnedWord

WRITER = r"""
import sys
from pathlib import Path
from nlrp_repl.lexicon import LearnedOverlay
from nlrp_repl.lexicon.model import LearnedWord
overlay = LearnedOverlay(Path(sys.argv[1]))
prefix, count = sys.argv[2], int(sys.argv[3])
for i in range(count):
    word = f"{prefix}{i}"
    overlay.update(lambda ws, w=word: (*ws, LearnedWord(w, "events", "Grab", "now", f"{w} means grab")))
    print("ack", word, flush=True)
"""


def _writer(directory: Path, prefix: str, count: int) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", WRITER, str(directory), prefix, str(count)],
        stdout=subprocess.PIPE,
        text=True,
    )


def _acknowledged(out: str) -> set[str]:
    """The words a killed writer acknowledged: complete lines only (the kill may cut the last one short)."""
    complete = out.split("\n")[:-1]  # whatever follows the last newline is a torn line
    return {fields[1] for fields in (line.split() for line in complete) if fields[:1] == ["ack"] and len(fields) == 2}


def _words(directory: Path) -> set[str]:
    return {w.word for w in LearnedOverlay(directory).read()}


@pytest.mark.slow
def test_killing_a_writer_at_any_instant_loses_no_acknowledged_word(tmp_path: Path) -> None:
    rng = random.Random(20261213)
    for attempt in range(25):
        d = tmp_path / f"run{attempt}"
        proc = _writer(d, "w", 10_000)
        time.sleep(rng.uniform(0.15, 0.6))
        proc.kill()
        out, _ = proc.communicate()
        acked = _acknowledged(out)
        if not (d / "learned.json").exists():
            assert not acked
            continue
        on_disk = _words(d)  # parses: never a torn file
        assert acked <= on_disk, f"attempt {attempt}: lost {sorted(acked - on_disk)[:5]}"
        assert len(on_disk) - len(acked) <= 1  # at most the one written but not yet acknowledged
        json.loads((d / "learned.json").read_text())


def test_two_concurrent_writers_keep_each_others_words(tmp_path: Path) -> None:
    a = _writer(tmp_path, "a", 40)
    b = _writer(tmp_path, "b", 40)
    a.communicate(timeout=60)
    b.communicate(timeout=60)
    assert a.returncode == 0 and b.returncode == 0
    words = _words(tmp_path)
    assert words == {f"a{i}" for i in range(40)} | {f"b{i}" for i in range(40)}


def test_a_refused_change_writes_nothing(tmp_path: Path) -> None:
    overlay = LearnedOverlay(tmp_path)
    overlay.update(lambda ws: (*ws, LearnedWord("yank", "events", "Grab", "now", "yank means grab")))
    before = (tmp_path / "learned.json").read_bytes()

    def refuse(ws: tuple[LearnedWord, ...]) -> tuple[LearnedWord, ...]:
        raise ValueError("no")

    with pytest.raises(ValueError):
        overlay.update(refuse)
    assert (tmp_path / "learned.json").read_bytes() == before
    assert not list(tmp_path.glob(".learned-*"))  # no temp file left behind


def test_a_line_torn_by_the_kill_is_no_acknowledgement() -> None:
    # unbuffered, print writes "ack", " ", the word and the newline separately: a kill may fall between them
    assert _acknowledged("ack w0\nack w1\nack") == {"w0", "w1"}
    assert _acknowledged("ack w0\nack w1") == {"w0"}  # "w1" may be the start of "w12"
    assert _acknowledged("") == set()
