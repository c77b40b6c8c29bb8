"""Speech figures: word error and real-time factor with the command grammar beside the full language model
on the same espeak-ng audio, and the share of spoken commands whose SDC equals the typed one's.

The commands are tests/data/spoken.txt, said in order in one session (teaching included), and the
same lines typed in another; `evaluate` is shared with the tests.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from nlrp_repl.engine import Session
from nlrp_repl.speech.audio import read_wav
from nlrp_repl.speech.recognizer import GRAMMAR, Heard
from nlrp_repl.speech.synth import say

COMMANDS_FILE = Path(__file__).resolve().parent.parent / "tests" / "data" / "spoken.txt"


def spoken_commands() -> list[str]:
    """The benchmark's commands, in order."""
    lines = COMMANDS_FILE.read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


@dataclass(frozen=True)
class Result:
    """One command: what was said, what each search heard (and how fast), and whether the SDCs agree."""

    said: str
    heard: Heard
    lm_text: str
    grammar_s: float
    lm_s: float
    same_sdc: bool


def word_errors(ref: str, hyp: str) -> int:
    """Word-level edit distance (substitutions, insertions, deletions)."""
    r, h = ref.split(), hyp.split()
    row = list(range(len(h) + 1))
    for i, rw in enumerate(r, 1):
        prev, row[0] = row[0], i
        for j, hw in enumerate(h, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (rw != hw))
    return row[len(h)]


def meaning(session: Session, text: str) -> dict[str, object]:
    """What the session makes of a text (teaching applied), without the text itself."""
    out = session.understand(text).parse.to_json()
    out.pop("text")
    for clause in out["clauses"]:  # type: ignore[attr-defined]
        for key in [k for k in clause if k.endswith("_text")]:
            clause.pop(key)
    return out


def evaluate(commands: list[str], workdir: Path) -> list[Result]:
    """Say each command, recognise it, and compare the meaning with the typed command's (in order)."""
    typed, spoken = Session(workdir / "typed"), Session(workdir / "spoken")
    recognizer = spoken.recognizer
    results = []
    for n, said in enumerate(commands):
        audio = read_wav(say(said, workdir / f"{n:02d}.wav"))
        heard = spoken.hear(audio)
        grammar = recognizer.decode(audio, GRAMMAR)
        lm = recognizer.decode(audio, recognizer.lm_search)
        same = meaning(spoken, heard.text) == meaning(typed, said)
        results.append(Result(said, heard, lm.text, grammar.seconds, lm.seconds, same))
    return results


def run() -> list[tuple[str, str]]:
    commands = spoken_commands()
    with tempfile.TemporaryDirectory(prefix="nlrp-speech-") as tmp:
        results = evaluate(commands, Path(tmp))
    words = sum(len(r.said.split()) for r in results)
    audio_s = sum(r.heard.seconds for r in results)
    wer_grammar = sum(word_errors(r.said, r.heard.text) for r in results) / words
    wer_lm = sum(word_errors(r.said, r.lm_text) for r in results) / words
    rtf_grammar = sum(r.grammar_s for r in results) / audio_s
    rtf_lm = sum(r.lm_s for r in results) / audio_s
    rtf_both = sum(r.heard.decode_s for r in results) / audio_s
    same = sum(r.same_sdc for r in results)
    misses = [f"'{r.said}' -> '{r.heard.text}'" for r in results if not r.same_sdc]
    return [
        ("spoken commands (espeak-ng en-us, 150 wpm)", f"{len(results)}, {words} words, {audio_s:.1f} s of audio"),
        ("WER, command grammar (aim <= 8 %)", f"{100 * wer_grammar:.1f} %"),
        ("WER, full language model alone", f"{100 * wer_lm:.1f} %  ({wer_lm / max(wer_grammar, 1e-9):.1f}x)"),
        ("RTF, command grammar search (aim <= 0.05)", f"{rtf_grammar:.3f}"),
        ("RTF, language model search", f"{rtf_lm:.3f}"),
        ("RTF, both (what the console runs)", f"{rtf_both:.3f}"),
        (
            "heard by the grammar / by the LM",
            f"{sum(r.heard.certain for r in results)} / {sum(not r.heard.certain for r in results)}",
        ),
        ("SDC from speech = SDC typed (aim >= 90 %)", f"{same}/{len(results)} = {100 * same / len(results):.0f} %"),
        ("  misses", "; ".join(misses) or "none"),
    ]
