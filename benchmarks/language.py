"""Language core figures: text -> SDC per command beside a bare nlp(text), cold CLI start, WordNet load."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks import devset
from nlrp_repl.lexicon import load_lexicon
from nlrp_repl.nlu import Parser, pipeline

TABLE = Path(__file__).resolve().parent.parent / "tests" / "data" / "commands.txt"


def _commands() -> list[str]:
    out = []
    for raw in TABLE.read_text(encoding="utf-8").splitlines():
        if raw.strip() and not raw.lstrip().startswith("#"):
            out.append(raw.rpartition("->")[0].strip())
    return out


def _pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, round(q * (len(values) - 1)))]


def run() -> list[tuple[str, str]]:
    commands = _commands()
    parser = Parser(load_lexicon(None)[0])
    nlp = pipeline.nlp()
    for text in commands[:20]:  # warm-up
        parser.parse(text)
        nlp(text)
    bare: list[float] = []
    full: list[float] = []
    for _ in range(3):
        for text in commands:
            t = time.perf_counter()
            nlp(pipeline.clean(text))
            bare.append((time.perf_counter() - t) * 1000)
            t = time.perf_counter()
            parser.parse(text)
            full.append((time.perf_counter() - t) * 1000)
    med_b, med_f = statistics.median(bare), statistics.median(full)
    p95_b, p95_f = _pct(bare, 0.95), _pct(full, 0.95)
    with tempfile.TemporaryDirectory() as home:
        cold = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "nlrp_repl", "parse", "--lexicon-dir", home, "grab the bottle"],
                check=True,
                capture_output=True,
            )
            cold.append(time.perf_counter() - t)
    code = (
        "import time; t=time.perf_counter(); from nlrp_repl.nlu.wordnet import wordnet;"
        " wordnet(); print(time.perf_counter()-t)"
    )
    wn = [
        float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout)
        for _ in range(3)
    ]
    lexicon = load_lexicon(None)[0]
    dev: list[tuple[str, str]] = []
    sets = [
        ("dev set", devset.DEVSET),
        ("held-out set", devset.HELDOUT),
        *((f"blind set {p.name[5:].split('-')[0]}", p) for p in devset.BLIND_SETS),
    ]
    for name, path in sets:
        lines = devset.load(path)
        ours = devset.score(lexicon, lambda t: parser.parse(t).result, lines)
        keywords = devset.score(lexicon, lambda t: devset.keyword_matcher(lexicon, t), lines)
        dev += [
            (f"{name} ({len(lines)} lines), {f}", f"{ours.rate(f):.1%} (keyword matcher: {keywords.rate(f):.1%})")
            for f in devset.FIELDS
        ]
        dev += [
            (f"{name}, amounts with units", f"{ours.path_hits}/{ours.paths} = {ours.path_hits / ours.paths:.1%}"),
            (
                f"{name}, non-commands not acted on",
                f"{ours.others_not_acted}/{ours.others} = {ours.others_not_acted / ours.others:.1%}"
                f" (keyword matcher: {keywords.others_not_acted / keywords.others:.1%})",
            ),
            (f"{name}, commands acted on", f"{ours.commands_acted}/{ours.commands}"),
        ]
    return [
        *dev,
        ("commands timed", f"{len(commands)} × 3"),
        (
            "text → SDC, median",
            f"{med_f:.2f} ms  (bare nlp(text): {med_b:.2f} ms, ratio {med_f / med_b:.2f}×; aim ≤ 1.2×)",
        ),
        ("text → SDC, p95", f"{p95_f:.2f} ms  (bare nlp(text): {p95_b:.2f} ms, ratio {p95_f / p95_b:.2f}×)"),
        ('cold `nlrp parse "grab the bottle"`', f"{statistics.median(cold):.2f} s (median of 3)"),
        ("WordNet load (fresh process)", f"{statistics.median(wn):.2f} s (median of 3; aim < 2 s)"),
    ]
