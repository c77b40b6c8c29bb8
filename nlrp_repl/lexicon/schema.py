"""Load and validate the base lexicon files (lexicon/*.toml); every problem is reported with where it is."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from types import MappingProxyType
from typing import Any

from nlrp_repl.domain import LEVELS
from nlrp_repl.errors import LexiconError, listing
from nlrp_repl.lexicon.model import Entry, Triggers

FILES = ("events.toml", "objects.toml", "places.toml", "units.toml", "attributes.toml", "triggers.toml")
QUANTITIES = ("length", "angle")
OBJECT_KINDS = ("scene", "container", "surface", "robot", "joint", "any")
ATTRIBUTE_KINDS = ("colour", "size", "other")
NEEDS = ("object", "place", "direction_or_joint")

# For each category, the fields an entry may have: name -> checker(value) -> error text or None.
_is_str = lambda v: None if isinstance(v, str) else "must be a string"  # noqa: E731


def _words(v: Any) -> str | None:
    if not isinstance(v, list) or not v or not all(isinstance(w, str) and w.strip() for w in v):
        return "must be a non-empty list of words"
    return None


def _level(v: Any) -> str | None:
    return None if v in LEVELS else f"is '{v}'; valid: {', '.join(LEVELS)}"


def _amount(v: Any) -> str | None:
    if not (isinstance(v, dict) and set(v) == {"value", "unit"}):
        return 'must be {value = N, unit = "cm"}'
    if not isinstance(v["value"], int | float) or isinstance(v["value"], bool):
        return f"value '{v['value']}' must be a number"
    return None


def _default_path(v: Any) -> str | None:
    if not isinstance(v, dict) or not v:
        return f"must map {' or '.join(QUANTITIES)} to an amount"
    for q, amount in v.items():
        if q not in QUANTITIES:
            return f"has quantity '{q}'; valid: {', '.join(QUANTITIES)}"
        problem = _amount(amount)
        if problem:
            return f"{q} {problem}"
    return None


def _levels_by_kind(v: Any) -> str | None:
    if not isinstance(v, dict):
        return "must map object kinds to levels"
    for kind, level in v.items():
        if kind not in OBJECT_KINDS:
            return f"has kind '{kind}'; valid: {', '.join(OBJECT_KINDS)}"
        if level not in LEVELS:
            return f"maps {kind} to '{level}'; valid: {', '.join(LEVELS)}"
    return None


def _needs(v: Any) -> str | None:
    if not isinstance(v, list) or any(n not in NEEDS for n in v):
        return f"must be a list of {', '.join(NEEDS)}"
    return None


def _str_map(v: Any) -> str | None:
    if not isinstance(v, dict) or not all(isinstance(x, str) for x in v.values()):
        return "must map words to keys"
    return None


def _axis(v: Any) -> str | None:
    ok = isinstance(v, list) and len(v) == 3 and all(isinstance(x, int | float) for x in v)
    return None if ok else "must be three numbers [x, y, z]"


def _number(v: Any) -> str | None:
    ok = isinstance(v, int | float) and not isinstance(v, bool)
    return None if ok else "must be a number"


def _kind(v: Any) -> str | None:
    return None if v in OBJECT_KINDS else f"is '{v}'; valid: {', '.join(OBJECT_KINDS)}"


def _attribute_kind(v: Any) -> str | None:
    return None if v in ATTRIBUTE_KINDS else f"is '{v}'; valid: {', '.join(ATTRIBUTE_KINDS)}"


def _rgb(v: Any) -> str | None:
    ok = isinstance(v, list) and len(v) == 3 and all(isinstance(x, int | float) and 0 <= x <= 1 for x in v)
    return None if ok else "must be three numbers from 0 to 1 (red, green, blue)"


def _order(v: Any) -> str | None:
    return None if v in ("max", "min") else f"is '{v}'; valid: max, min"


def _quantity(v: Any) -> str | None:
    return None if v in QUANTITIES else f"is '{v}'; valid: {', '.join(QUANTITIES)}"


def _joint(v: Any) -> str | None:
    return None if isinstance(v, int) and 1 <= v <= 7 else "must be a joint number 1-7"


def _region_at(v: Any) -> str | None:
    ok = isinstance(v, list) and len(v) == 2 and all(isinstance(x, int | float) and -1 <= x <= 1 for x in v)
    return None if ok else "must be [x, y], fractions -1..1 of the table's half-extents"


def _bool(v: Any) -> str | None:
    return None if isinstance(v, bool) else "must be true or false"


FIELDS: dict[str, dict[str, Any]] = {
    "events": {
        "words": _words,
        "level": _level,
        "default_path": _default_path,
        "object_levels": _levels_by_kind,
        "default_object": _is_str,
        "needs": _needs,
        "implies": _str_map,
        "bare": _bool,
        "takes_place": _bool,
    },
    "objects": {"words": _words, "kind": _kind, "joint": _joint, "numbered": _bool},
    "directions": {"words": _words, "axis": _axis, "sense": _number},
    "relations": {"words": _words, "source": _bool},
    "regions": {"words": _words, "at": _region_at},
    "units": {"words": _words, "quantity": _quantity, "scale": _number},
    "attributes": {"words": _words, "kind": _attribute_kind, "rgb": _rgb, "order": _order},
}
REQUIRED = {
    "events": ("words", "level"),
    "objects": ("words", "kind"),
    "directions": ("words", "axis"),
    "relations": ("words",),
    "regions": ("words", "at"),
    "units": ("words", "quantity", "scale"),
    "attributes": ("words", "kind"),
}
TRIGGERS = (
    "learn", "split", "reverse", "stop", "filler", "anaphora", "not_objects",
    "slow", "fast", "negation", "all", "shorthand",
)  # fmt: skip
_LINE = re.compile(r"line (\d+)")


def read_toml(path: Path) -> dict[str, Any]:
    """Parse one TOML file; a syntax error becomes a LexiconError naming the file and line."""
    try:
        with path.open("rb") as fp:
            return tomllib.load(fp)
    except FileNotFoundError:
        raise LexiconError(f"lexicon file {path} is missing; the base lexicon needs {', '.join(FILES)}") from None
    except tomllib.TOMLDecodeError as exc:
        line = _LINE.search(str(exc))
        where = f"{path}:{line.group(1)}" if line else str(path)
        raise LexiconError(f"{where}: syntax error in lexicon file: {exc}") from None


def _entries(category: str, table: Any, where: str, problems: list[str]) -> dict[str, Entry]:
    fields = FIELDS[category]
    out: dict[str, Entry] = {}
    if not isinstance(table, dict):
        problems.append(f"{where}: must be a table of {category}")
        return out
    for key, body in table.items():
        at = f"{where}.{key}"
        if not isinstance(body, dict):
            problems.append(f"{at}: must be a table with {', '.join(REQUIRED[category])}")
            continue
        for name in REQUIRED[category]:
            if name not in body:
                problems.append(f"{at}: missing '{name}'")
        for name, value in body.items():
            check = fields.get(name)
            if check is None:
                problems.append(f"{at}.{name}: unknown key; valid: {listing(fields)}")
                continue
            problem = check(value)
            if problem:
                problems.append(f"{at}.{name}: {problem}")
        words = tuple(w.strip() for w in body.get("words", []) if isinstance(w, str))
        attrs = {k: v for k, v in body.items() if k != "words"}
        out[key] = Entry(category, key, words, MappingProxyType(attrs))
    return out


def load_base(directory: Path) -> tuple[dict[str, dict[str, Entry]], Triggers, dict[str, Any]]:
    """Read and validate the base lexicon in `directory`; raises one LexiconError listing every problem."""
    problems: list[str] = []
    events = read_toml(directory / "events.toml")
    objects = read_toml(directory / "objects.toml")
    places = read_toml(directory / "places.toml")
    units = read_toml(directory / "units.toml")
    triggers = read_toml(directory / "triggers.toml")
    attributes = read_toml(directory / "attributes.toml")
    entries = {
        "events": _entries("events", events, f"{directory / 'events.toml'}", problems),
        "objects": _entries("objects", objects, f"{directory / 'objects.toml'}", problems),
        "directions": _entries(
            "directions", places.get("directions", {}), f"{directory / 'places.toml'}:directions", problems
        ),
        "relations": _entries(
            "relations", places.get("relations", {}), f"{directory / 'places.toml'}:relations", problems
        ),
        "regions": _entries("regions", places.get("regions", {}), f"{directory / 'places.toml'}:regions", problems),
        "units": _entries("units", units.get("units", {}), f"{directory / 'units.toml'}:units", problems),
        "attributes": _entries("attributes", attributes, f"{directory / 'attributes.toml'}", problems),
    }
    for name in set(places) - {"directions", "relations", "regions"}:
        problems.append(f"{directory / 'places.toml'}: unknown table '{name}'; valid: directions, relations, regions")
    for name in set(units) - {"units", "vague"}:
        problems.append(f"{directory / 'units.toml'}: unknown table '{name}'; valid: units, vague")
    vague = units.get("vague", {"words": []})
    for q in QUANTITIES:
        if q not in vague or _amount(vague[q]):
            problems.append(f"{directory / 'units.toml'}:vague.{q}: must be {{value = N, unit = ...}}")
    for name in set(triggers) - set(TRIGGERS):
        problems.append(f"{directory / 'triggers.toml'}:{name}: unknown key; valid: {', '.join(TRIGGERS)}")
    trig: dict[str, tuple[str, ...]] = {}
    for name in TRIGGERS:
        value = triggers.get(name)
        if _words(value):
            problems.append(f"{directory / 'triggers.toml'}:{name}: must be a non-empty list of words")
            value = []
        trig[name] = tuple(value or ())
    for key, entry in entries["events"].items():
        default_object = entry.get("default_object")
        if default_object and default_object not in entries["objects"]:
            problems.append(
                f"{directory / 'events.toml'}.{key}.default_object: '{default_object}' is not an object;"
                f" valid: {listing(entries['objects'])}"
            )
        for word, place in (entry.get("implies") or {}).items():
            if place not in entries["directions"]:
                problems.append(
                    f"{directory / 'events.toml'}.{key}.implies.{word}: '{place}' is not a direction;"
                    f" valid: {listing(entries['directions'])}"
                )
    if problems:
        raise LexiconError("the base lexicon has problems:\n  " + "\n  ".join(problems))
    return entries, Triggers(**trig), vague
