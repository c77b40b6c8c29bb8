"""The base lexicon's files (lexicon/*.toml), declared as pydantic models: every problem is reported with where it is.

One model per file (and per kind of entry); unknown keys are refused (`extra="forbid"`) and nothing is
coerced (`strict=True`: "yes" is no boolean, true is no number).  Each problem is one line
"FILE:LINE: KEY.FIELD: what is wrong; what is valid".  What the models cannot say alone — an event's
default object must be a known object, a word it implies a known direction — is checked after them.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Iterable
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any, Literal, get_args, get_origin

from pydantic import BaseModel, ConfigDict, Field, RootModel, ValidationError

from nlrp_repl.domain import Level
from nlrp_repl.errors import LexiconError, listing
from nlrp_repl.lexicon.model import Entry, Triggers

FILES = ("events.toml", "objects.toml", "places.toml", "units.toml", "attributes.toml", "triggers.toml")

Quantity = Literal["length", "angle"]
ObjectKind = Literal["scene", "container", "surface", "robot", "joint", "any"]
Words = Annotated[
    list[Annotated[str, Field(pattern=r"^\s*\S")]], Field(min_length=1, description="a non-empty list of words")
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Amount(_Strict):
    """An amount with its unit: {value = 10, unit = "cm"}."""

    value: float
    unit: str


class EventEntry(_Strict):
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


class ObjectEntry(_Strict):
    """objects.toml: one kind of object, or a part of the robot."""

    words: Words
    kind: ObjectKind
    joint: int | None = Field(None, ge=1, le=7, description="a joint number 1-7")
    numbered: bool | None = None


class DirectionEntry(_Strict):
    """places.toml [directions.*]: a way to move, as an axis of the robot's base frame."""

    words: Words
    axis: list[float] = Field(min_length=3, max_length=3, description="three numbers [x, y, z]")
    sense: float | None = None


class RelationEntry(_Strict):
    """places.toml [relations.*]: how a place relates to an object (In, On, NextTo ...)."""

    words: Words
    source: bool | None = None


Fraction = Annotated[float, Field(ge=-1, le=1)]


class RegionEntry(_Strict):
    """places.toml [regions.*]: a part of the table as a place."""

    words: Words
    at: list[Fraction] = Field(
        min_length=2, max_length=2, description="[x, y], fractions -1..1 of the table's half-extents"
    )


class UnitEntry(_Strict):
    """units.toml [units.*]: a unit and how many SI units (m or deg) one of it is."""

    words: Words
    quantity: Quantity
    scale: float


Share = Annotated[float, Field(ge=0, le=1)]


class AttributeEntry(_Strict):
    """attributes.toml: a word that tells objects of one kind apart (a colour, a size, "other")."""

    words: Words
    kind: Literal["colour", "size", "other"]
    rgb: list[Share] | None = Field(
        None, min_length=3, max_length=3, description="three numbers from 0 to 1 (red, green, blue)"
    )
    order: Literal["max", "min"] | None = None


class PlacesFile(_Strict):
    """places.toml."""

    directions: dict[str, DirectionEntry] = {}
    relations: dict[str, RelationEntry] = {}
    regions: dict[str, RegionEntry] = {}


class Vague(_Strict):
    """units.toml [vague]: the amount meant by "a bit", per quantity."""

    words: list[str] = []
    length: Amount
    angle: Amount


class UnitsFile(_Strict):
    """units.toml."""

    units: dict[str, UnitEntry] = {}
    vague: Vague


class TriggersFile(_Strict):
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
            problems.extend(_located(directory / name, texts[name], _MODELS[name], exc))
    entries = {
        category: _entries(category, files[name] if table is None else files[name].get(table, {}))
        for category, name, table in _SECTIONS
    }
    events = directory / "events.toml"
    problems.extend(_at(events, texts["events.toml"], loc) + what for loc, what in _cross_checks(entries))
    units = {w for e in entries["units"].values() for w in (e.key, *e.words)}
    for q, amount in files["units.toml"].get("vague", {}).items() if not problems else ():
        if q in ("length", "angle") and amount["unit"] not in units:
            why = f"'{amount['unit']}' is not a unit; valid: {listing(entries['units'])}"
            problems.append(_at(directory / "units.toml", texts["units.toml"], ("vague", q)) + why)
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


# -- located messages ---------------------------------------------------------------------------


def _located(path: Path, text: str, model: type[BaseModel], exc: ValidationError) -> list[str]:
    """One line per problem: file and line, the dotted key, what is wrong and what is valid."""
    out = []
    for error in exc.errors(include_url=False):
        loc = tuple(str(part) for part in error["loc"] if part not in ("root", "[key]"))
        where = loc[:-1] if error["type"] == "missing" else loc  # a missing key is missing from its table
        out.append(_at(path, text, where) + _what(error, model, loc))
    return list(dict.fromkeys(out))


def _at(path: Path, text: str, loc: tuple[str, ...]) -> str:
    """Where a problem is: "FILE:LINE: KEY.FIELD: " (the line when it can be told)."""
    line = _line_of(text, loc)
    return f"{path}{f':{line}' if line else ''}: {'.'.join(loc) + ': ' if loc else ''}"


_MUST = {
    "float_type": "a number",
    "int_type": "a whole number",
    "bool_type": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "dict_type": "a table",
    "model_type": "a table",
}


def _what(error: Any, model: type[BaseModel], loc: tuple[str, ...]) -> str:
    """What is wrong at `loc`, in the lexicon's words, with what would be valid."""
    kind, value = error["type"], error.get("input")
    if kind == "missing":
        return f"missing '{loc[-1]}'"
    if kind == "extra_forbidden":
        valid = _fields(_annotation_at(model, loc[:-1]))
        return "unknown key" + (f"; valid: {listing(valid)}" if valid else "")
    if kind == "literal_error":
        expected = str(error.get("ctx", {}).get("expected", "")).replace("'", "").replace(" or ", ", ")
        return f"is '{value}'; valid: {expected}"
    hint = next((h for n in range(len(loc), 0, -1) if (h := _description(model, loc[:n]))), None) or _MUST.get(kind)
    shown = "a table" if isinstance(value, dict) else str(value).lower() if isinstance(value, bool) else repr(value)
    return f"is {shown}; must be {hint}" if hint else f"is {shown}; {error['msg'][0].lower()}{error['msg'][1:]}"


def _annotation_at(model: Any, loc: Iterable[str]) -> Any:
    """The declared type at a path into a model (through nested models, dict values and list items)."""
    current: Any = model
    for part in loc:
        current = _unwrap(current)
        if isinstance(current, type) and issubclass(current, RootModel):
            current = _unwrap(current.model_fields["root"].annotation)
        if isinstance(current, type) and issubclass(current, BaseModel):
            field = current.model_fields.get(part)
            if field is None:
                return None
            current = field.annotation
        elif get_origin(current) is dict:
            current = get_args(current)[1]
        elif get_origin(current) is list:
            current = get_args(current)[0]
        else:
            return None
    return _unwrap(current)


def _unwrap(annotation: Any) -> Any:
    """`X | None` and `Annotated[X, ...]` as X."""
    while True:
        if get_origin(annotation) is Annotated:
            annotation = get_args(annotation)[0]
            continue
        args = [a for a in get_args(annotation) if a is not type(None)]
        if len(args) == 1 and type(None) in get_args(annotation):
            annotation = args[0]
            continue
        return annotation


def _fields(annotation: Any) -> list[str]:
    """The keys a table of this type may have (none for a free-form table)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel) and not issubclass(annotation, RootModel):
        return list(annotation.model_fields)
    return []


def _description(model: type[BaseModel], loc: tuple[str, ...]) -> str | None:
    """What is valid for the field at `loc`, as its `description` says (None: it says nothing)."""
    parent = _annotation_at(model, loc[:-1])
    if isinstance(parent, type) and issubclass(parent, BaseModel) and loc[-1] in parent.model_fields:
        return parent.model_fields[loc[-1]].description
    return None


def _line_of(text: str, loc: tuple[str, ...]) -> int | None:
    """The line of a TOML file where the table or key at `loc` is written (None if it cannot be told)."""
    lines = text.splitlines()
    for split in range(len(loc), 0, -1):  # the longest table header that `loc` starts with, then a key in it
        header = ".".join(loc[:split])
        for n, line in enumerate(lines):
            if line.strip() == f"[{header}]" or (split == len(loc) and line.strip().startswith(f"[{header}.")):
                if split == len(loc):
                    return n + 1
                key = loc[split]
                for m in range(n + 1, len(lines)):
                    stripped = lines[m].strip()
                    if stripped.startswith("["):
                        break
                    if re.match(rf'"?{re.escape(key)}"?\s*=', stripped):
                        return m + 1
                return n + 1
    for n, line in enumerate(lines):  # a key at the top of the file (triggers.toml)
        if loc and re.match(rf"{re.escape(loc[0])}\s*=", line.strip()):
            return n + 1
    return None
