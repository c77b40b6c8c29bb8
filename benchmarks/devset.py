"""Score the language core on the development set of real-style commands (tests/data/real-commands.jsonl).

Labels are words ("block", "next to", "front left corner"); they are turned into lexicon keys the way
the lexicon reads them, so a label says what a person meant, not how this parser spells it.
Fields are scored per clause, aligned by position; a missing or extra clause counts as wrong.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nlrp_repl.domain import ParseResult
from nlrp_repl.lexicon.model import Lexicon, phrase_key

DEVSET = Path(__file__).resolve().parent.parent / "tests" / "data" / "real-commands.jsonl"
HELDOUT = DEVSET.with_name("heldout-commands.jsonl")
BLIND_SETS = sorted(DEVSET.parent.glob("blind*-commands.jsonl"), key=lambda p: int(p.name[5:].split("-")[0]))
"""Written blind (by someone who had not read the parser or the lexicon), then used for development too."""
FIELDS = ("event", "object", "place", "relation", "path")
SI = {
    "cm": ("m", 0.01),
    "mm": ("m", 0.001),
    "m": ("m", 1.0),
    "inch": ("m", 0.0254),
    "deg": ("deg", 1.0),
    "rad": ("deg", 57.29577951308232),
    "turn": ("deg", 360.0),
}


def load(path: Path = DEVSET) -> list[dict[str, Any]]:
    """The labelled lines."""
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _key(lexicon: Lexicon, words: str | None, categories: Iterable[str]) -> str | None:
    if words is None:
        return None
    wanted = tuple(categories)
    for key in (phrase_key(words), phrase_key(words.rstrip("s"))):
        hit = next((k for c, k in lexicon.index.get(key, ()) if c in wanted), None)
        if hit is not None:
            return hit
    return words.split()[-1].capitalize()


REGION_LABELS = {
    "centre": "TableCentre", "center": "TableCentre", "middle": "TableCentre", "left side": "TableLeft",
    "right side": "TableRight", "front": "TableFront", "back": "TableBack",
    "front left corner": "TableFrontLeft", "front right corner": "TableFrontRight",
    "back left corner": "TableBackLeft", "back right corner": "TableBackRight",
}  # fmt: skip
"""The labels' names of the parts of the table (with relation "at")."""


def expected(lexicon: Lexicon, clause: dict[str, Any]) -> dict[str, Any]:
    """A labelled clause in lexicon keys."""
    path = clause["path"]
    if path is not None:
        unit, scale = SI[path["unit"]]
        path = (round(path["value"] * scale, 6), unit)
    return {
        "event": clause["event"],
        "object": _key(lexicon, clause["object"], ("objects",)),
        "place": REGION_LABELS.get(clause["place"] or "")
        if clause["relation"] == "at"
        else _key(lexicon, _first_of_pair(clause), ("regions", "directions", "objects")),
        "relation": _key(lexicon, clause["relation"], ("relations",)),
        "path": path,
    }


def _first_of_pair(clause: dict[str, Any]) -> str | None:
    """The place label, or for "between" ("bowl and plate") its first object, which the SDC's place names."""
    place = clause["place"]
    return place.split(" and ")[0] if clause["relation"] == "between" and place else place


def got(result: ParseResult, lexicon: Lexicon) -> list[dict[str, Any]]:
    """What the parser made of a line, in the same form: defaults and vague amounts are not stated ones."""
    out = []
    for c in result.clauses:
        vague = c.path_text is not None and ("vague", "vague") in lexicon.index.get(phrase_key(c.path_text), ())
        out.append(
            {
                "event": c.event,
                "object": c.object if c.object_text is not None else None,
                "place": c.place,
                "relation": c.relation,
                "path": (round(c.path.value, 6), c.path.unit)
                if c.path and "path" not in c.defaults and not vague
                else None,
                "level": c.level,
            }
        )
    return out


def keyword_matcher(lexicon: Lexicon, text: str) -> ParseResult:
    """The baseline: the first word that names an event, and nothing else (what five minutes of code gets)."""
    from nlrp_repl.domain import SDC

    for word in phrase_key(text):
        event = next((k for c, k in lexicon.index.get((word,), ()) if c == "events"), None)
        if event is not None:
            level = lexicon.entry("events", event).get("level")
            return ParseResult(text, "command", (SDC(event, level),))
    return ParseResult(text, "not_understood")


def _same(name: str, want: dict[str, Any], have: dict[str, Any]) -> bool:
    """Whether a field is right; where the labels cannot say what the SDC says, what they can say is compared.

    A label's "joint" is any joint ("the elbow" named as joint 4); its "gripper" turned is the wrist turned
    (joint 7 turns the hand); a turn's sense ("clockwise", stored as the place Right) has no label.
    """
    w, h = want[name], have[name]
    if name == "object" and isinstance(w, str) and isinstance(h, str):
        turned = w == "Gripper" and h == "Wrist" and have["event"] in ("Rotate", "Move")
        return w == h or turned or (w == "Joint" and (h.startswith("Joint") or have["level"] == "joint"))
    if name == "place" and w is None and have["event"] == "Rotate" and h in ("Left", "Right"):
        return True
    return bool(w == h)


@dataclass
class Score:
    """Per-field hits over clauses, and whether lines were acted on as they should be."""

    hits: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FIELDS, 0))
    clauses: int = 0
    path_hits: int = 0
    paths: int = 0
    commands_acted: int = 0
    commands: int = 0
    others_not_acted: int = 0
    others: int = 0
    misses: list[str] = field(default_factory=list)

    def rate(self, name: str) -> float:
        """The share of clauses whose field was right."""
        return self.hits[name] / self.clauses if self.clauses else 0.0


def score(lexicon: Lexicon, parse: Any, lines: list[dict[str, Any]]) -> Score:
    """Parse every line with `parse(text) -> ParseResult` and score it against its labels."""
    out = Score()
    for line in lines:
        result = parse(line["text"])
        acted = result.kind == "command" and bool(result.clauses)
        if not line["act"]:
            out.others += 1
            out.others_not_acted += not acted
            if acted:
                out.misses.append(f"acted on   {line['text']!r}: {[c['event'] for c in got(result, lexicon)]}")
            continue
        out.commands += 1
        out.commands_acted += acted
        want = [expected(lexicon, c) for c in line["clauses"]]
        have = got(result, lexicon) if acted else []
        for k, w in enumerate(want):
            h = have[k] if k < len(have) else None
            out.clauses += 1
            wrong = []
            for name in FIELDS:
                right = h is not None and (
                    _same(name, w, h)
                    or (name == "event" and h["level"] == "joint" and {w[name], h[name]} <= {"Move", "Rotate"})
                )
                out.hits[name] += right
                if not right:
                    wrong.append(f"{name} {w[name]} ≠ {h[name] if h else None}")
            if w["path"] is not None:
                out.paths += 1
                out.path_hits += h is not None and w["path"] == h["path"]
            if wrong:
                why = result.reason if not acted else "; ".join(wrong)
                out.misses.append(f"clause {k + 1}  {line['text']!r}: {why}")
    return out
