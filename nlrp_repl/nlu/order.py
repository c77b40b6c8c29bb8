"""English word order for a command said in another language's order, tried when the sentence as said fails.

Learners put the verb last ("the can push forward 8 cm", "joint 2 turn 15 degrees", "the error reset please")
or a place first ("to the left move 10 cm", "in the box put the ball").  The same words with the action word
first — the thing after it, the fronted place at the end of its step — are tried, each step of the sentence
on its own ("gripper open, then cup grab"), once the sentence as said is not understood; the parser keeps the
new order only if it reads a command there.  Never past a verb of its own ("walk over to the fridge and get me
a beer"), a person ("my daughter set it up like that") or a helper verb after it ("second shift is starting").
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon
from nlrp_repl.nlu.wordnet import person
from nlrp_repl.numberwords import FRACTIONS

_SAID_OF = {"PRON", "AUX", "SCONJ", "PART", "INTJ"}
"""What the words before a late action word must not hold: a subject or a helper verb makes it a statement
("the robot should move", "it is on the table"), a "not" a prohibition, "if"/"when" a condition."""
_NOT_BASE = {"VBD", "VBG", "VBN", "VBZ"}
"""A verb form that reports rather than asks ("the arm keeps dropping the cup")."""
_DETERMINERS = ("the", "a", "an", "this", "that", "these", "those", "my", "your")
_MAX_BEFORE = 8
"""At most this many words may come before the action word."""
_JOINS = re.compile(r"(\s*[,;]\s*(?:and\s+|then\s+|and\s+then\s+)?|\s+(?:and\s+then|then|and)\s+)", re.IGNORECASE)
"""Where one step of a sentence ends and the next begins ("gripper open, then cup grab")."""


def _event_at(doc: Any, lex: Lexicon, k: int) -> int:
    """How many tokens from k make an action word of the lexicon (0: none); the longest phrase of up to 3."""
    for n in (3, 2, 1):
        if k + n <= len(doc) and any(c == "events" for c, _ in lex.lookup(doc[k : k + n].text)):
            return n
    return 0


def _said_of(tok: Any, lex: Lexicon) -> bool:
    """Whether a word before the action word makes the sentence a statement (see `_SAID_OF`)."""
    if tok.lower_ in _DETERMINERS:
        return False  # spaCy may tag a sentence's first "the" a pronoun
    thing = tok.i > 0 and tok.nbor(-1).lower_ in _DETERMINERS  # "the can push forward": a tin
    helper = tok.pos_ in _SAID_OF and tok.lower_ not in ("to", "please") and not thing
    return helper or (tok.tag_ in _NOT_BASE and not _names_thing(tok, lex))


def _another_verb(tok: Any, lex: Lexicon) -> bool:
    """Whether a word before the action word is a verb of its own ("walk"), not a part of the arm ("hand")."""
    return tok.pos_ == "VERB" and not _names_thing(tok, lex)


def _names_thing(tok: Any, lex: Lexicon) -> bool:
    """Whether the lexicon knows a word as a thing ("gripper", which spaCy may tag a past verb)."""
    return any(c == "objects" for c, _ in lex.lookup(tok.text))


def _inside_object(doc: Any, lex: Lexicon, k: int) -> bool:
    """Whether the word at k is inside a thing's name that starts before it ("tool point")."""
    return any(
        any(c == "objects" for c, _ in lex.lookup(doc[i:j].text))
        for i in range(max(k - 2, 0), k)
        for j in range(k + 1, min(i + 3, len(doc)) + 1)
    )


def _fronted_place(doc: Any, lex: Lexicon, k: int) -> bool:
    """Whether the words before k open with a place ("to the left", "in the box") rather than a thing."""
    first = doc[0].lower_
    cats = {c for c, _ in lex.lookup(first)}
    return doc[0].pos_ == "ADP" or (bool(cats & {"relations", "directions"}) and k > 1)


def english_order(doc: Any, lex: Lexicon) -> str | None:
    """The sentence with its late action word first (see the module docstring), or None if it has none."""
    if len(doc) < 2 or (_event_at(doc, lex, 0) and not _robot_part(doc, lex)):
        return None
    for k in range(1, min(len(doc), _MAX_BEFORE + 1)):
        before = doc[:k]
        if any(_said_of(t, lex) or _another_verb(t, lex) or t.pos_ == "CCONJ" or t.is_punct for t in before):
            return None  # "walk over to the fridge and get me a beer": its first action is "walk"
        n = _event_at(doc, lex, k)
        reports = doc[k].tag_ in _NOT_BASE and doc[k].lower_ != doc[k].lemma_.lower()  # "put" may be tagged past
        if not n or reports or _inside_object(doc, lex, k):
            continue
        if not any(t.pos_ in ("NOUN", "PROPN", "NUM") or t.lower_ in FRACTIONS or lex.lookup(t.text) for t in before):
            return None  # "Nice grab!": nothing acted on or gone to comes first
        if any(person(t.lower_) for t in before if t.pos_ in ("NOUN", "PROPN")):
            return None  # "my daughter set it up like that": someone's doing
        if any(t.pos_ == "AUX" for t in doc[k + n :]):
            return None  # "second shift is starting": the sentence has its own verb; "shift" was a noun
        verb, rest = doc[k : k + n].text, doc[k + n :].text
        amount_after = k + n < len(doc) and doc[k + n].like_num
        if any(c == "units" for c, _ in lex.lookup(verb)) and not amount_after:  # "half turn the wrist"
            return " ".join(p for p in (verb, rest, before.text, verb) if p)
        if _fronted_place(doc, lex, k):  # "to the left move 10 cm": move 10 cm to the left
            return " ".join(p for p in (verb, rest, before.text) if p)
        return " ".join(p for p in (verb, before.text, rest) if p)  # "the can push forward": push the can forward
    return None


def _robot_part(doc: Any, lex: Lexicon) -> bool:
    """Whether the first word, an action word too, names a part of the arm ("hand lower 4 cm")."""
    found = lex.lookup(doc[0].text)
    return any(c == "objects" and lex.entry(c, key).get("kind") in ROBOT_KINDS for c, key in found)


def english_order_by_steps(text: str, lex: Lexicon, parse: Callable[[str], Any]) -> str | None:
    """The sentence with each step in English order ("gripper open, then cup grab"), or None if none moved."""
    pieces = _JOINS.split(text)
    steps = [english_order(parse(p), lex) if k % 2 == 0 and p else None for k, p in enumerate(pieces)]
    if not any(steps):
        return None
    return "".join(step or piece for step, piece in zip(steps, pieces, strict=True))
