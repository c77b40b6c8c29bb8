"""TOML data files declared as pydantic models: each problem said with its file, line, key and what is valid.

The lexicon's files (`lexicon/schema.py`) and the scenes (`scene.py`) declare their models on `Strict`: unknown keys
are refused and nothing is coerced ("yes" is no boolean, true is no number).  `located` turns a ValidationError
into lines "FILE:LINE: KEY.FIELD: what is wrong; what is valid"; a field's `description` says what is valid.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Annotated, Any, get_args, get_origin

from pydantic import BaseModel, ConfigDict, RootModel, ValidationError

Loc = tuple[str, ...]
Shown = Callable[[Loc], str]
"""How a file names the place of a problem ("objects[0] (Bottle).shape"); `dotted` by default."""


class Strict(BaseModel):
    """A table of a data file: unknown keys refused, nothing coerced, immutable once read."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def dotted(loc: Loc) -> str:
    """A key's place as written in TOML: "Move.default_path.length"."""
    return ".".join(loc)


def located(path: Path, text: str, model: type[BaseModel], exc: ValidationError, shown: Shown = dotted) -> list[str]:
    """One line per problem: file and line, the key, what is wrong and what is valid."""
    out = []
    for error in exc.errors(include_url=False):
        loc = tuple(str(part) for part in error["loc"] if part not in ("root", "[key]"))
        where = loc[:-1] if error["type"] == "missing" else loc  # a missing key is missing from its table
        out.append(at(path, text, where, shown) + _what(error, model, loc))
    return list(dict.fromkeys(out))


def at(path: Path, text: str, loc: Loc, shown: Shown = dotted) -> str:
    """Where a problem is: "FILE:LINE: KEY.FIELD: " (the line when it can be told)."""
    line = line_of(text, loc)
    return f"{path}{f':{line}' if line else ''}: {shown(loc) + ': ' if loc else ''}"


_MUST = {
    "float_type": "a number",
    "finite_number": "a finite number",
    "int_type": "a whole number",
    "bool_type": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "dict_type": "a table",
    "model_type": "a table",
}


def _what(error: Any, model: type[BaseModel], loc: Loc) -> str:
    """What is wrong at `loc`, with what would be valid."""
    kind, value = error["type"], error.get("input")
    if kind == "missing":
        return f"missing '{loc[-1]}'"
    if kind == "extra_forbidden":
        valid = _fields(_annotation_at(model, loc[:-1]))
        return "unknown key" + (f"; valid: {', '.join(sorted(valid))}" if valid else "")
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


def _description(model: type[BaseModel], loc: Loc) -> str | None:
    """What is valid for the field at `loc`, as its `description` says (None: it says nothing)."""
    parent = _annotation_at(model, loc[:-1])
    if isinstance(parent, type) and issubclass(parent, BaseModel) and loc[-1] in parent.model_fields:
        return parent.model_fields[loc[-1]].description
    return None


_HEADER = re.compile(r"\[(\[?)\s*([\w\-\"' .]+?)\s*\]\]?")


def _headers(lines: list[str]) -> list[tuple[int, Loc]]:
    """Each table header's line index and key path; the n-th `[[objects]]` is ("objects", "n")."""
    out: list[tuple[int, Loc]] = []
    counts: dict[Loc, int] = {}
    for n, line in enumerate(lines):
        m = _HEADER.fullmatch(line.split("#", 1)[0].strip())
        if m is None:
            continue
        name = tuple(part.strip().strip("\"'") for part in m.group(2).split("."))
        if m.group(1):  # an array of tables
            counts[name] = counts.get(name, 0) + 1
            name = (*name, str(counts[name] - 1))
        out.append((n, name))
    return out


def line_of(text: str, loc: Loc) -> int | None:
    """The line of a TOML file where the table or key at `loc` is written (None if it cannot be told)."""
    lines = text.splitlines()
    headers = _headers(lines)
    inside = [(n, name) for n, name in headers if loc[: len(name)] == name]
    start, name = max(inside, key=lambda h: len(h[1])) if inside else (-1, ())
    rest = loc[len(name) :]
    if not rest:
        return start + 1
    end = next((n for n, _ in headers if n > start), len(lines))
    for m in range(start + 1, end):  # a key of that table
        if re.match(rf"\"?{re.escape(rest[0])}\"?\s*=", lines[m].strip()):
            return m + 1
    below = next((n for n, h in headers if h[: len(loc)] == loc), None)  # a table under it: [directions.Up]
    if below is not None:
        return below + 1
    return start + 1 if inside else None
