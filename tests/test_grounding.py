"""Grounding "the red cup on the left": attributes in the SDC (real spaCy parse), and which seen object a
description means (the rules, on hand-made detections; the console's dialogue is in transcripts 14, 15)."""

from __future__ import annotations

import numpy as np
import pytest

from nlrp_repl.grounding import Candidate, answer_attributes, colour_name, resolve
from nlrp_repl.perception.locate import Detection


@pytest.mark.parametrize(
    ("text", "event", "obj", "place", "attributes"),
    [
        ("pick up the red cup", "Grab", "Cup", None, ("Red",)),
        ("grab the cup on the left", "Grab", "Cup", None, ("Left",)),
        ("grab the left cup", "Grab", "Cup", None, ("Left",)),
        ("pick up the bottle next to the box", "Grab", "Bottle", None, ("NextTo:Box",)),
        ("pick up the biggest object", "Grab", "Thing", None, ("Biggest",)),
        ("pick up the small red cup", "Grab", "Cup", None, ("Smallest", "Red")),
        ("put the blue bottle in the box", "Place", "Bottle", "Box", ("Blue",)),
        ("put the cup on the left in the box", "Place", "Cup", "Box", ("Left",)),
        ("pick up the bottle from the table", "Grab", "Bottle", "Table", ()),
        ("move left 5 cm", "Move", None, "Left", ()),
        ("pick up that cup", "Grab", "Cup", None, ()),
    ],
)
def test_attributes_ride_in_the_sdc(parser, text: str, event: str, obj, place, attributes) -> None:
    result = parser.parse(text).result
    assert result.kind == "command", result.reason
    c = result.clauses[0]
    assert (c.event, c.object, c.place, c.attributes) == (event, obj, place, attributes)


def cand(name: str, key: str, xy: tuple[float, float], colour: str | None, size: float = 0.07) -> Candidate:
    d = Detection(
        np.array([*xy, 0.05]), 0.0, size, size, 0.0, 0.1, key, 1.0, np.zeros((2, 2), bool), ((0, 0), (1, 1), 0)
    )
    return Candidate(name, key, d, colour)


SEEN = [
    cand("RedCup", "Cup", (0.55, 0.15), "Red"),
    cand("BlueCup", "Cup", (0.60, -0.10), "Blue"),
    cand("Bottle", "Bottle", (0.42, 0.05), "Green", 0.06),
    cand("Box", "Box", (0.45, -0.32), "Brown", 0.26),
]
KINDS = {"Cup": "scene", "Bottle": "scene", "Box": "container"}


@pytest.mark.parametrize(
    ("kind", "attributes", "previous", "chosen"),
    [
        ("Cup", ("Red",), None, "RedCup"),
        ("Cup", ("Left",), None, "RedCup"),
        ("Cup", ("Right",), None, "BlueCup"),
        ("Cup", ("Other",), "RedCup", "BlueCup"),
        ("Cup", ("NextTo:Bottle",), None, "RedCup"),
        ("Cup", ("NextTo:Box",), None, "BlueCup"),
        ("Thing", ("Smallest",), None, "Bottle"),
        ("Thing", ("Biggest",), None, "Book"),
    ],
)
def test_a_description_picks_one_object(base_lexicon, kind, attributes, previous, chosen) -> None:
    seen = [*SEEN, cand("Book", "Book", (0.35, 0.22), "Green", 0.09)]
    found = resolve(kind, kind.lower(), attributes, seen, base_lexicon, previous, {**KINDS, "Book": "scene"})
    assert found.chosen is not None and found.chosen.name == chosen, found


def test_several_fits_ask_and_none_says_what_there_is(base_lexicon) -> None:
    asked = resolve("Cup", "cup", (), SEEN, base_lexicon, kinds=KINDS)
    assert asked.question == "Which cup: the red one on the left or the blue one on the right?"
    none = resolve("Cup", "cup", ("Green",), SEEN, base_lexicon, kinds=KINDS)
    assert none.reason == "I see no green cup; there is a red cup, a blue cup"
    missing = resolve("Scissors", "scissors", (), SEEN, base_lexicon, kinds=KINDS)
    assert missing.reason == "I see no scissors here; I see Bottle, Box, Cup"
    orange = [cand("OrangeCup", "Cup", (0.4, 0.1), "Orange")]
    assert resolve("Cup", "cup", ("Green",), orange, base_lexicon, kinds=KINDS).reason == (
        "I see no green cup; there is an orange cup"  # "an" before a vowel
    )


def test_answers_and_colours(base_lexicon) -> None:
    assert answer_attributes("the blue one", base_lexicon) == (["Blue"], None)
    assert answer_attributes("the one on the left", base_lexicon) == (["Left"], None)
    assert answer_attributes("the red cup", base_lexicon) == (["Red"], "Cup")
    assert colour_name(np.array([200, 40, 40]), base_lexicon) == "Red"
    assert colour_name(np.array([50, 90, 210]), base_lexicon) == "Blue"
    assert colour_name(np.array([60, 170, 80]), base_lexicon) == "Green"
