"""The table of commands in tests/data/commands.txt: each line -> the expected SDCs."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from nlrp_repl.domain import SDC
from nlrp_repl.lexicon import Lexicon, load_lexicon
from nlrp_repl.nlu import Parser

TABLE = Path(__file__).resolve().parent / "data" / "commands.txt"
_PATH = re.compile(r"^(-?[\d.]+)(m|deg)$")


@dataclass(frozen=True)
class Case:
    line: int
    text: str
    expect: str


def _cases() -> list[Case]:
    out = []
    for n, raw in enumerate(TABLE.read_text(encoding="utf-8").splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        text, _, expect = raw.rpartition("->")
        out.append(Case(n, text.strip(), expect.strip()))
    return out


def _expected_clause(spec: str, lex: Lexicon) -> dict[str, object]:
    words = spec.split()
    want: dict[str, object] = {"event": words[0], "object": None, "place": None, "relation": None, "joint": None}
    for w in words[1:]:
        if ":" in w:
            want["relation"], want["place"] = w.split(":")
        elif w in lex.category("directions"):
            want["place"] = w
        elif re.fullmatch(r"j\d", w):
            want["joint"] = int(w[1:])
        elif (m := _PATH.match(w)) is not None:
            want["path"] = (float(m.group(1)), m.group(2))
        elif w == "abs":
            want["absolute"] = True
        elif w.startswith("speed"):
            want["speed"] = float(w[5:])
        elif w == "unknown":
            want["object_known"] = False
        elif w.startswith("+"):
            want["attributes"] = tuple(w[1:].split(","))
        else:
            want["object"] = w
    return want


def _actual(c: SDC, want: dict[str, object]) -> dict[str, object]:
    got: dict[str, object] = {k: getattr(c, k) for k in ("event", "object", "place", "relation", "joint")}
    if "path" in want:
        got["path"] = (round(c.path.value, 4), c.path.unit) if c.path else None
    for name in ("absolute", "speed", "object_known", "attributes"):
        if name in want:
            got[name] = getattr(c, name)
    return got


CASES = _cases()


def test_table_is_large_enough() -> None:
    assert len(CASES) >= 150


@pytest.fixture(scope="module")
def lex() -> Lexicon:
    return load_lexicon(None)[0]


@pytest.mark.parametrize("case", CASES, ids=[f"{TABLE.name}:{c.line}" for c in CASES])
def test_command(case: Case, parser: Parser, lex: Lexicon) -> None:
    result = parser.parse(case.text).result
    where = f"{TABLE}:{case.line}: {case.text!r}"
    if case.expect.startswith("!"):
        word = case.expect[1:].strip()
        assert result.kind == "not_understood", f"{where}: expected not_understood, got {result.to_json()}"
        assert result.reason and word.lower() in result.reason.lower(), (
            f"{where}: reason {result.reason!r} lacks {word!r}"
        )
        return
    if case.expect.startswith("?"):
        topic = case.expect[1:].strip()
        assert result.kind == "question" and result.question is not None, f"{where}: got {result.to_json()}"
        assert result.question.topic == topic and not result.clauses, f"{where}: got {result.to_json()}"
        return
    if case.expect.startswith("~"):
        assert result.kind == "negated" and not result.clauses, f"{where}: never acted on, got {result.to_json()}"
        return
    assert result.kind == "command", f"{where}: {result.reason}"
    specs = [s.strip() for s in case.expect.split(";")]
    wants = [_expected_clause(s, lex) for s in specs]
    for w in wants:
        if "path" in w and w["path"] is not None:
            v, u = w["path"]  # type: ignore[misc]
            w["path"] = (round(v, 4), u)
    got = [_actual(c, w) for c, w in zip(result.clauses, wants, strict=False)]
    assert len(result.clauses) == len(wants) and got == wants, f"{where}\n  expected {wants}\n  got      {got}"
