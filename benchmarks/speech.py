"""Speech figures, per voice: word error, the share of spoken commands whose SDC equals the typed one's,
the real-time factor of what runs, and the stop words (every spoken stop heard as a stop, no false stop).

The commands are tests/data/speech-commands.txt (118 lines: every event, numbers and units, compounds,
teaching, taught words and procedures, questions, prohibitions, stop words), said in order in one
session per voice (teaching included), and the same lines typed in another.  Voices: espeak-ng (two
accents, three speeds) and flite's four (kal16, slt, rms, awb), and two of them with noise at 20 and
10 dB SNR.  `evaluate` is shared with the tests.  `python -m benchmarks.speech VOICE...` runs some voices.
"""

from __future__ import annotations

import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from nlrp_repl.engine import Session
from nlrp_repl.speech.audio import read_wav
from nlrp_repl.speech.recognizer import Heard
from nlrp_repl.speech.synth import Voice, say, with_noise

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
COMMANDS_FILE = DATA / "speech-commands.txt"
VOICES = [
    ("espeak:en-us:150", None),
    ("espeak:en-us:190", None),
    ("espeak:en-us:120", None),
    ("espeak:en-gb-x-rp:160", None),
    ("flite:kal16", None),
    ("flite:slt", None),
    ("flite:rms", None),
    ("flite:awb", None),
    ("espeak:en-us:150", 20.0),
    ("flite:slt", 20.0),
    ("espeak:en-us:150", 10.0),
    ("flite:slt", 10.0),
]
"""Each voice, and the SNR of the noise added to it [dB] (None: clean)."""


def spoken_commands(path: Path = COMMANDS_FILE) -> list[str]:
    """The benchmark's commands, in order."""
    lines = path.read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


@dataclass(frozen=True)
class Result:
    """One command: what was said, what was heard (and how fast), whether the SDCs agree, and its stops."""

    said: str
    heard: Heard
    same_sdc: bool
    said_stop: bool
    heard_stop: bool


def word_errors(ref: str, hyp: str) -> int:
    """Word-level edit distance (substitutions, insertions, deletions)."""
    r, h = ref.split(), hyp.split()
    row = list(range(len(h) + 1))
    for i, rw in enumerate(r, 1):
        prev, row[0] = row[0], i
        for j, hw in enumerate(h, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (rw != hw))
    return row[len(h)]


SPELLINGS = {"metre": "meter", "metres": "meters", "centre": "center", "colour": "color", "grey": "gray"}
"""British spellings and their American twins: the same spoken word (centimetres = centimeters)."""


def normalised(text: str) -> str:
    """A text as the recogniser writes words: lower case, no punctuation, "don't" kept whole, American spelling."""
    words = "".join(c for c in text.lower() if c.isalnum() or c in " '").split()
    out = []
    for w in words:
        stem = next((b for b in SPELLINGS if w.endswith(b)), None)
        out.append(w[: -len(stem)] + SPELLINGS[stem] if stem else w)
    return " ".join(out)


def meaning(session: Session, text: str) -> dict[str, object]:
    """What the session makes of a text (teaching applied), without the text itself."""
    out = session.understand(text).parse.to_json()
    out.pop("text")
    for clause in out["clauses"]:  # type: ignore[attr-defined]
        for key in [k for k in clause if k.endswith("_text")]:
            clause.pop(key)
    return out


def is_stop(session: Session, text: str) -> bool:
    """Whether a line stops a moving arm: a stop on its own, or a stop word anywhere in it."""
    return session.lexicon.rules.holds_stop(text)


def evaluate(
    commands: list[str], workdir: Path, voice: str = "espeak:en-us:150", snr: float | None = None
) -> list[Result]:
    """Say each command in one voice, recognise it, and compare the meaning with the typed command's (in order)."""
    v = Voice.parse(voice)
    typed, spoken = Session(workdir / "typed"), Session(workdir / "spoken")
    results = []
    for n, said in enumerate(commands):
        audio = read_wav(say(said, workdir / f"{n:03d}.wav", v))
        if snr is not None:
            audio = with_noise(audio, snr, seed=n)
        heard = spoken.hear(audio)
        same = meaning(spoken, heard.text) == meaning(typed, said)
        results.append(Result(said, heard, same, is_stop(typed, said), is_stop(spoken, heard.text)))
    return results


@dataclass(frozen=True)
class Figures:
    """One voice's figures."""

    wer: float
    same: int
    rtf: float
    fallback: int
    stops_heard: int
    stops_said: int
    false_stops: int
    misses: list[str]


def figures(results: list[Result]) -> Figures:
    """WER, SDC-as-typed, RTF (decoding only), fallbacks and stop figures of one voice's results."""
    words = sum(len(normalised(r.said).split()) for r in results)
    errors = sum(word_errors(normalised(r.said), normalised(r.heard.text)) for r in results)
    audio_s = sum(r.heard.seconds for r in results)
    return Figures(
        wer=errors / words,
        same=sum(r.same_sdc for r in results),
        rtf=sum(r.heard.decode_s for r in results) / audio_s,
        fallback=sum(r.heard.source != "grammar" for r in results),
        stops_heard=sum(r.said_stop and r.heard_stop for r in results),
        stops_said=sum(r.said_stop for r in results),
        false_stops=sum(r.heard_stop and not r.said_stop for r in results),
        misses=[f"'{r.said}' -> '{r.heard.text}'" for r in results if not r.same_sdc],
    )


def build_times() -> tuple[float, float]:
    """Seconds to build the command model for the shipped lexicon, and to regenerate it after teaching a word."""
    with tempfile.TemporaryDirectory(prefix="nlrp-speech-") as tmp:
        session = Session(Path(tmp))
        first = session.recognizer.build_s
        session.understand("yank means grab")
        return first, session.recognizer.build_s


def run(voices: list[tuple[str, float | None]] = VOICES) -> list[tuple[str, str]]:
    commands = spoken_commands()
    first, again = build_times()
    rows: list[tuple[str, str]] = [
        ("command model: built / after teaching (aim < 2 s)", f"{first:.2f} s / {again:.2f} s"),
        ("commands", f"{len(commands)} ({COMMANDS_FILE.name}), in {len(voices)} voices"),
    ]
    total: list[Result] = []
    for voice, snr in voices:
        with tempfile.TemporaryDirectory(prefix="nlrp-speech-") as tmp:
            results = evaluate(commands, Path(tmp), voice, snr)
        total.extend(results)
        f = figures(results)
        label = voice + (f" +noise {snr:g} dB" if snr is not None else "")
        rows.append(
            (
                label,
                f"WER {100 * f.wer:.1f} %, SDC {f.same}/{len(results)} = {100 * f.same / len(results):.0f} %, "
                f"RTF {f.rtf:.3f}, full LM used {f.fallback}, stops {f.stops_heard}/{f.stops_said}, "
                f"false stops {f.false_stops}",
            )
        )
        rows.append(("  misses", "; ".join(f.misses) or "none"))
    f = figures(total)
    rows.append(
        (
            "all voices (aims: WER <= 8 %, SDC >= 90 %, RTF <= 0.05, every stop, no false stop)",
            f"WER {100 * f.wer:.1f} %, SDC {f.same}/{len(total)} = {100 * f.same / len(total):.1f} %, RTF {f.rtf:.3f}, "
            f"stops {f.stops_heard}/{f.stops_said}, false stops {f.false_stops}",
        )
    )
    return rows


if __name__ == "__main__":
    chosen = [(a.split("@")[0], float(a.split("@")[1]) if "@" in a else None) for a in sys.argv[1:]]
    for label, value in run(chosen or VOICES):
        print(f"{label:42} {value}")
