"""Value objects shared by every layer: quantities, Spatial Description Clauses, parse results."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

if TYPE_CHECKING:
    import numpy as np

Level = Literal["task", "operational", "joint", "action"]
LEVELS: tuple[Level, ...] = ("task", "operational", "joint", "action")
Kind = Literal["command", "teach", "question", "negated", "not_understood"]
"""command: SDCs to carry out; question: to answer, never to act on; negated: "don't ..." — never acted on."""


@dataclass(frozen=True)
class Quantity:
    """An amount normalised to SI: lengths in metres (unit "m"), angles in degrees (unit "deg")."""

    value: float
    unit: str

    def to_json(self) -> dict[str, Any]:
        """The interface form: {"value": 0.3, "unit": "m"}."""
        return {"value": round(self.value, 9), "unit": self.unit}

    def __str__(self) -> str:
        if self.unit == "m":
            return f"{self.value * 100:g} cm" if abs(self.value) < 1 else f"{self.value:g} m"
        return f"{self.value:g}°"


@dataclass(frozen=True)
class SDC:
    """One Spatial Description Clause: event, object, place, path, and the control level.

    Canonical values are lexicon keys (Move, TeddyBear, Forward, Box); the `*_text` fields
    hold the words they came from.  `relation` relates the place to an object (In, On, ...)
    and is None for a bare direction.  `joint` is the 1-based Panda joint for joint-space moves.
    """

    event: str
    level: Level
    object: str | None = None
    object_text: str | None = None
    place: str | None = None
    relation: str | None = None
    place_text: str | None = None
    path: Quantity | None = None
    path_text: str | None = None
    joint: int | None = None
    attributes: tuple[str, ...] = ()
    """What tells the object apart from others of its kind: attribute keys ("Red", "Biggest", "Other"),
    directions ("Left": the one furthest that way) and relations to objects ("NextTo:Box")."""
    defaults: tuple[str, ...] = ()
    """Roles filled by a default rather than by the words (e.g. "path"), for explanations."""
    absolute: bool = False
    """The path is a target ("move joint 3 to 45 degrees", "turn the gripper to 90 degrees"), not a step."""
    speed: float | None = None
    """Speed as a fraction of the normal one when the words state it (slowly 0.5, quickly 1.5), else None."""
    object_known: bool = True
    """Whether the object's noun is a lexicon kind; an unknown one keeps its head noun as key ("Trowel")."""
    place_known: bool = True
    """The same for the place's object ("on the trowel")."""
    origin: str | None = None
    """The taught procedure this clause was expanded from, if any ("wiggle")."""
    place_other: str | None = None
    """The second object of a place between two ("between the plate and the bowl": place Plate, this Bowl)."""
    place_attributes: tuple[str, ...] = ()
    """What tells the place's object apart from others of its kind, as `attributes` does for the object
    ("in the pink bowl": Pink; "on top of the blue one": Blue)."""

    def to_json(self) -> dict[str, Any]:
        """The interface form used by `nlrp parse --json`.

        "absolute": the path is a target (joint 3 *to* 45°), not a step (*by* 45°); "object_known": the
        object's noun is a lexicon kind.  Only when they apply: "attributes", "speed", "place_known" (a
        place related to an object), "from" (the taught procedure a clause comes from).
        """
        out: dict[str, Any] = {
            "event": self.event,
            "level": self.level,
            "object": self.object,
            "object_text": self.object_text,
            "place": self.place,
            "relation": self.relation,
            "place_text": self.place_text,
            "path": self.path.to_json() if self.path else None,
            "path_text": self.path_text,
            "joint": self.joint,
        }
        out["absolute"] = self.absolute
        out["object_known"] = self.object_known
        if self.attributes:
            out["attributes"] = list(self.attributes)
        if self.place_attributes:
            out["place_attributes"] = list(self.place_attributes)
        if self.speed is not None:
            out["speed"] = self.speed
        if self.place is not None and self.relation is not None:
            out["place_known"] = self.place_known
        if self.origin is not None:
            out["from"] = self.origin
        if self.place_other is not None:
            out["place_other"] = self.place_other
        return out


@dataclass(frozen=True)
class Taught:
    """A word taught (or forgotten, when `meaning` is None) by a sentence."""

    word: str
    meaning: str | None
    category: str
    note: str | None = None
    steps: tuple[str, ...] = ()
    """A taught procedure's commands ("move left 5 cm", "move right 5 cm"); empty for a word."""

    def to_json(self) -> dict[str, Any]:
        """The interface form: {"word": "yank", "meaning": "Grab", "category": "events"}.

        A procedure: {"word": "wiggle", "category": "procedures", "steps": ["move left 5 cm", ...]}.
        """
        if self.steps:
            return {"word": self.word, "category": self.category, "steps": list(self.steps)}
        return {"word": self.word, "meaning": self.meaning, "category": self.category}


@dataclass(frozen=True)
class Question:
    """A question to answer from the world, never to act on.

    topic: "seen" (what do you see?), "held" (what are you holding?), "where" (where is X?),
    "relation" (is X in/on Y?), "reach" (can you reach X?), "abilities" (what can you do?),
    "chat" (hello, who are you?).
    """

    topic: str
    object: str | None = None
    object_text: str | None = None
    relation: str | None = None
    place: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The interface form: {"topic": "where", "object": "Cup", ...}."""
        return {
            "topic": self.topic,
            "object": self.object,
            "object_text": self.object_text,
            "relation": self.relation,
            "place": self.place,
        }


@dataclass(frozen=True)
class Inference:
    """A word read as a known one: an unknown verb by WordNet, a typing slip by spelling, a modal as a noun."""

    word: str
    meaning: str
    via: str
    """"wordnet", "spelling" or "noun" ("the red can": the thing, parsed as "tin")."""

    def to_json(self) -> dict[str, Any]:
        """The interface form: {"word": "snatch", "meaning": "Grab", "via": "wordnet"}."""
        return {"word": self.word, "meaning": self.meaning, "via": self.via}


@dataclass(frozen=True)
class Step:
    """One line of an explanation: which words did what, by which rule."""

    words: str
    role: str
    rule: str


@dataclass(frozen=True)
class TreeToken:
    """One token of the dependency parse, as the views show it (no spaCy object leaks out)."""

    i: int
    text: str
    pos: str
    dep: str
    head: int
    category: str | None = None
    """The lexicon category:key the token was recognised as (e.g. "events:Grab"), if any."""


@dataclass(frozen=True)
class ParseResult:
    """What the language core made of one text: a command, a teaching, or a reason it could not."""

    text: str
    kind: Kind
    clauses: tuple[SDC, ...] = ()
    taught: Taught | None = None
    reason: str | None = None
    suggestions: tuple[str, ...] = ()
    explanation: tuple[Step, ...] = field(default=(), compare=False)
    tree: tuple[TreeToken, ...] = field(default=(), compare=False)
    question: Question | None = None
    inferred: tuple[Inference, ...] = ()
    """Words read as something the lexicon knows (WordNet senses, spelling corrections)."""

    def to_json(self) -> dict[str, Any]:
        """The interface form used by `nlrp parse --json` ("question" and "inferred" only when set)."""
        out: dict[str, Any] = {
            "text": self.text,
            "kind": self.kind,
            "clauses": [c.to_json() for c in self.clauses],
            "taught": self.taught.to_json() if self.taught else None,
            "reason": self.reason,
        }
        if self.question is not None:
            out["question"] = self.question.to_json()
        if self.inferred:
            out["inferred"] = [i.to_json() for i in self.inferred]
        return out


@dataclass(frozen=True)
class Footprint:
    """An object's extent as the gripper sees it from above (from the simulator, or from perception).

    center: the middle of its box in the base frame [m]; narrow_yaw_rad: the direction of its
    narrow horizontal side; narrow_m / wide_m: its horizontal extents; bottom_m / top_m: heights; fill: the
    share of that box its outline fills seen from above (about π/4 for a round thing, 1 for a square one).
    """

    center: np.ndarray
    narrow_yaw_rad: float
    narrow_m: float
    wide_m: float
    bottom_m: float
    top_m: float
    fill: float = field(default=1.0, kw_only=True)

    def half_extents(self) -> np.ndarray:
        """Half its extents along the base frame's x and y (of the box upright round it) [m]."""
        import numpy as np

        c, s = abs(math.cos(self.narrow_yaw_rad)), abs(math.sin(self.narrow_yaw_rad))
        return np.array([c * self.narrow_m + s * self.wide_m, s * self.narrow_m + c * self.wide_m]) / 2

    def holds(self, xy: np.ndarray, margin: float = 0.0) -> bool:
        """Whether a point (x, y) lies within that box, widened by a margin [m]."""
        import numpy as np

        return bool(np.all(np.abs(np.asarray(xy)[:2] - self.center[:2]) < self.half_extents() + margin))


Status = Literal[
    "done", "refused", "stopped", "failed", "not_understood", "taught", "forgotten", "parsed", "asked", "answered"
]
"""What became of one input: done; refused (why: `reason`), stopped, failed; not_understood; taught or
forgotten a word; parsed (understood, not yet carried out); asked (which object did you mean? — the next
input may answer); answered (a question: `answer` holds the reply; nothing moved)."""


@dataclass(frozen=True)
class Reply:
    """What the session made of one input: the parse, the outcome (`Status`), and what changed.

    changes: what each clause did; snapshots: the files written after it; sim_time_s: simulated motion
    time [s]; world: the world facts after it (None when nothing was asked of the world); answer: the
    reply to a question.
    """

    text: str
    parse: ParseResult
    status: Status
    reason: str | None = None
    changes: tuple[str, ...] = ()
    snapshots: tuple[str, ...] = ()
    sim_time_s: float = 0.0
    world: dict[str, Any] | None = field(default=None, compare=False)
    answer: str | None = None
