"""The base lexicon's files (lexicon/*.toml), declared as pydantic models: every problem is reported with where it is.

One model per file (and per kind of entry), on `tomlfiles.Strict`: unknown keys are refused and nothing is
coerced.  Each problem is one line "FILE:LINE: KEY.FIELD: what is wrong; what is valid" (`tomlfiles.located`).
What the models cannot say alone — an event's default object must be a known object, a word it implies a known
direction — is checked after them.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, RootModel, ValidationError

from nlrp_repl.domain import Level
from nlrp_repl.errors import LexiconError, listing
from nlrp_repl.lexicon.model import Entry, Triggers
from nlrp_repl.tomlfiles import Strict, at, located

FILES = ("events.toml", "objects.toml", "places.toml", "units.toml", "attributes.toml", "triggers.toml")

Quantity = Literal["length", "angle"]
ObjectKind = Literal["scene", "container", "surface", "robot", "joint", "any"]
Words = Annotated[
    list[Annotated[str, Field(pattern=r"^\s*\S")]], Field(min_length=1, description="a non-empty list of words")
]


class Amount(Strict):
    """An amount with its unit: {value = 10, unit = "cm"}."""

    value: float
    unit: str


class EventEntry(Strict):
    """events.toml: one event (Move, Grab ...)."""

    words: Words
    level: Level
    default_path: Annotated[dict[Quantity, Amount], Field(min_length=1)] | None = None
    object_levels: dict[ObjectKind, Level] | None = None
    default_object: str | None = None
    needs: list[Literal["object", "place", "direction_or_joint"]] | None = None
    implies: dict[str, str] | None = None
    bare: bool | None = None
    takes_place: bool | None = None
    acts_on: list[ObjectKind] | None = None
    """The kinds of thing "it" may stand for ("close it": a drawer or the gripper, not the spoon just put in)."""
    not_before: list[str] | None = None
    """Words that, right after the event word, make another verb of it ("turn on": a switch, no rotation)."""


class ObjectEntry(Strict):
    """objects.toml: one kind of object, or a part of the robot."""

    words: Words
    kind: ObjectKind
    joint: int | None = Field(None, ge=1, le=7, description="a joint number 1-7")
    numbered: bool | None = None


class DirectionEntry(Strict):
    """places.toml [directions.*]: a way to move, as an axis of the robot's base frame."""

    words: Words
    axis: list[float] = Field(min_length=3, max_length=3, description="three numbers [x, y, z]")
    sense: float | None = None


class RelationEntry(Strict):
    """places.toml [relations.*]: how a place relates to an object (In, On, NextTo ...)."""

    words: Words
    source: bool | None = None


Fraction = Annotated[float, Field(ge=-1, le=1)]


class RegionEntry(Strict):
    """places.toml [regions.*]: a part of the table as a place."""

    words: Words
    at: list[Fraction] = Field(
        min_length=2, max_length=2, description="[x, y], fractions -1..1 of the table's half-extents"
    )


class UnitEntry(Strict):
    """units.toml [units.*]: a unit and how many SI units (m or deg) one of it is."""

    words: Words
    quantity: Quantity
    scale: float


Share = Annotated[float, Field(ge=0, le=1)]


class AttributeEntry(Strict):
    """attributes.toml: a word that tells objects of one kind apart (a colour, a size, "other")."""

    words: Words
    kind: Literal["colour", "size", "other"]
    rgb: list[Share] | None = Field(
        None, min_length=3, max_length=3, description="three numbers from 0 to 1 (red, green, blue)"
    )
    order: Literal["max", "min"] | None = None


class PlacesFile(Strict):
    """places.toml."""

    directions: dict[str, DirectionEntry] = Field(default_factory=dict)
    relations: dict[str, RelationEntry] = Field(default_factory=dict)
    regions: dict[str, RegionEntry] = Field(default_factory=dict)


class Vague(Strict):
    """units.toml [vague]: the amount meant by "a bit", per quantity."""

    words: list[str] = Field(default_factory=list)
    length: Amount
    angle: Amount


class UnitsFile(Strict):
    """units.toml."""

    units: dict[str, UnitEntry] = Field(default_factory=dict)
    vague: Vague


class TriggersFile(Strict):
    """triggers.toml: the trigger phrases (see `model.Triggers`)."""

    learn: Words
    split: Words
    reverse: Words
    stop: Words
    filler: Words
    anaphora: Words
    not_objects: Words
    slow: Words
    fast: Words
    negation: Words
    all: Words
    shorthand: Words


EventsFile = RootModel[dict[str, EventEntry]]
ObjectsFile = RootModel[dict[str, ObjectEntry]]
AttributesFile = RootModel[dict[str, AttributeEntry]]

_SECTIONS: tuple[tuple[str, str, str | None], ...] = (
    # category, file, the table of that file it is in (None: the whole file)
    ("events", "events.toml", None),
    ("objects", "objects.toml", None),
    ("directions", "places.toml", "directions"),
    ("relations", "places.toml", "relations"),
    ("regions", "places.toml", "regions"),
    ("units", "units.toml", "units"),
    ("attributes", "attributes.toml", None),
)
_MODELS: dict[str, type[BaseModel]] = {
    "events.toml": EventsFile,
    "objects.toml": ObjectsFile,
    "places.toml": PlacesFile,
    "units.toml": UnitsFile,
    "attributes.toml": AttributesFile,
    "triggers.toml": TriggersFile,
}
_LINE = re.compile(r"line (\d+)")


def read_toml(path: Path) -> tuple[dict[str, Any], str]:
    """Parse one TOML file (and keep its text, to say where a problem is); a syntax error names the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
        return tomllib.loads(text), text
    except FileNotFoundError:
        raise LexiconError(f"lexicon file {path} is missing; the base lexicon needs {', '.join(FILES)}") from None
    except tomllib.TOMLDecodeError as exc:
        line = _LINE.search(str(exc))
        where = f"{path}:{line.group(1)}" if line else str(path)
        raise LexiconError(f"{where}: syntax error in lexicon file: {exc}") from None


def load_base(directory: Path) -> tuple[dict[str, dict[str, Entry]], Triggers, dict[str, Any]]:
    """Read and validate the base lexicon in `directory`; raises one LexiconError listing every problem."""
    problems: list[str] = []
    files: dict[str, dict[str, Any]] = {}
    texts: dict[str, str] = {}
    for name in FILES:
        files[name], texts[name] = read_toml(directory / name)
        try:
            _MODELS[name].model_validate(files[name])
        except ValidationError as exc:
            problems.extend(located(directory / name, texts[name], _MODELS[name], exc))
    entries = {
        category: _entries(category, files[name] if table is None else files[name].get(table, {}))
        for category, name, table in _SECTIONS
    }
    events = directory / "events.toml"
    problems.extend(at(events, texts["events.toml"], loc) + what for loc, what in _cross_checks(entries))
    units = {w for e in entries["units"].values() for w in (e.key, *e.words)}
    for q, amount in files["units.toml"].get("vague", {}).items() if not problems else ():
        if q in ("length", "angle") and amount["unit"] not in units:
            why = f"'{amount['unit']}' is not a unit; valid: {listing(entries['units'])}"
            problems.append(at(directory / "units.toml", texts["units.toml"], ("vague", q)) + why)
    if problems:
        raise LexiconError("the base lexicon has problems:\n  " + "\n  ".join(problems))
    triggers = files["triggers.toml"]
    return entries, Triggers(**{k: tuple(v) for k, v in triggers.items()}), files["units.toml"]["vague"]


def _entries(category: str, table: Any) -> dict[str, Entry]:
    """A table's entries, their fields as written (no model's defaults); what is malformed is left out."""
    if not isinstance(table, dict):
        return {}
    return {
        key: Entry(
            category,
            key,
            tuple(w.strip() for w in body.get("words", []) if isinstance(w, str)),
            MappingProxyType({k: v for k, v in body.items() if k != "words"}),
        )
        for key, body in table.items()
        if isinstance(body, dict)
    }


def _cross_checks(entries: dict[str, dict[str, Entry]]) -> list[tuple[tuple[str, ...], str]]:
    """What an event names must exist: its default object, the directions its words imply (where, what is wrong)."""
    problems: list[tuple[tuple[str, ...], str]] = []
    for key, entry in entries["events"].items():
        default_object = entry.get("default_object")
        if isinstance(default_object, str) and default_object not in entries["objects"]:
            why = f"'{default_object}' is not an object; valid: {listing(entries['objects'])}"
            problems.append(((key, "default_object"), why))
        units = {w for e in entries["units"].values() for w in (e.key, *e.words)}
        default_path = entry.get("default_path")
        for q, amount in default_path.items() if isinstance(default_path, dict) else ():
            if isinstance(amount, dict) and isinstance(amount.get("unit"), str) and amount["unit"] not in units:
                why = f"'{amount['unit']}' is not a unit; valid: {listing(entries['units'])}"
                problems.append(((key, "default_path", q, "unit"), why))
        implies = entry.get("implies")
        for word, place in implies.items() if isinstance(implies, dict) else ():
            if place not in entries["directions"]:
                why = f"'{place}' is not a direction; valid: {listing(entries['directions'])}"
                problems.append(((key, "implies", word), why))
    return problems
