"""Pass 1, tagging: every lexicon phrase, number, trigger and object noun of a sentence, left to right.

The longest lexicon phrase at each token wins (surface words first, lemmas when those fail); a noun
heading its noun phrase that the lexicon does not know is still an object (`Mention.unknown`).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon, Triggers, phrase_key
from nlrp_repl.nlu.mentions import Mention, Reading, numbered, per_index, phrase_at, trigger_keys, verb_stems
from nlrp_repl.nlu.numbers import parse_number
from nlrp_repl.nlu.wordnet import person, unit_of_measure


@per_index
def _lengths(index: Any) -> dict[str, tuple[int, ...]]:
    """For each first word of a lexicon phrase, the lengths of the phrases it starts, longest first."""
    found: dict[str, set[int]] = {}
    for phrase in index:
        found.setdefault(phrase[0], set()).add(len(phrase))
    return {w: tuple(sorted(ls, reverse=True)) for w, ls in found.items()}


def _lookup(lexicon: Lexicon, lowers: Sequence[str], lemmas: Sequence[str], i: int) -> tuple[int, tuple[Reading, ...]]:
    """The longest lexicon phrase starting at token i: (length, readings), or (0, ())."""
    n = len(lowers)
    if i >= n:
        return 0, ()
    starts = _lengths(lexicon.index)
    for length in starts.get(lowers[i], ()):
        if length <= n - i:
            hit = lexicon.index.get(tuple(lowers[i : i + length]))
            if hit:
                return length, hit
    candidates = sorted({*starts.get(lowers[i], ()), *starts.get(lemmas[i], ())}, reverse=True)
    for length in (c for c in candidates if c <= n - i):
        for key in (
            (*lowers[i : i + length - 1], lemmas[i + length - 1]),
            tuple(lemmas[i : i + length]),
        ):
            hit = lexicon.index.get(key)
            if hit:
                return length, hit
    return 0, ()


def _unit_at(lexicon: Lexicon, doc: Any, lowers: Sequence[str], lemmas: Sequence[str], i: int) -> int:
    length, readings = _lookup(lexicon, lowers, lemmas, i)
    if length == 1 and doc[i].pos_ == "ADP" and any(t.dep_ == "pobj" for t in doc[i].children):
        return 0  # "the other one in the bowl": a preposition with its object, no inch
    return length if any(c == "units" for c, _ in readings) else 0


_SOUNDS_LIKE = {"to": 2.0, "too": 2.0, "for": 4.0, "ate": 8.0, "won": 1.0}
"""Words a recogniser writes for a number it heard, read as that number only right before a unit or after "joint"."""


def _number_at(
    lexicon: Lexicon, doc: Any, lowers: Sequence[str], lemmas: Sequence[str], i: int, mentions: list[Mention]
) -> Mention | None:
    """The number starting at token i, if one is meant ("a" and "one" only before a unit or after a joint)."""
    number = parse_number(lowers, i)
    after_joint = bool(mentions) and mentions[-1].end == i and numbered(lexicon, mentions[-1])
    joint_heard = after_joint and lowers[i] in ("too", "won", "ate") and parse_number(lowers, i + 1) is None
    heard = joint_heard or _unit_at(lexicon, doc, lowers, lemmas, i + 1)
    if number is None and lowers[i] in _SOUNDS_LIKE and heard:
        number = (_SOUNDS_LIKE[lowers[i]], 1)  # what speech wrote for a number: "left too centimetres", "joint won"
    if number is None:
        return None
    value, length = number
    hyphen = i + length < len(lowers) and lowers[i + length] == "-"
    if hyphen and not _unit_at(lexicon, doc, lowers, lemmas, i + length + 1):
        return None  # "the half-full bottle": how full ("5-cm" keeps its unit)
    if i + length < len(lowers) and lowers[i + length] in ("speed", "power"):
        return None  # "at half speed": how fast, not an amount
    unit_len = _unit_at(lexicon, doc, lowers, lemmas, i + length)
    bare_article = length == 1 and lowers[i] in ("a", "an", "one")
    if unit_len or after_joint or not bare_article:
        return Mention(i, i + length, (("number", "number"),), doc[i : i + length].text, value)
    return None


def _pronoun(doc: Any, lowers: Sequence[str], i: int) -> bool:
    """Whether "it", "that", "one" ... at token i stands for a thing (not "that cup", "this is odd", "one of the")."""
    one_of = lowers[i] == "one" and i + 1 < len(lowers) and lowers[i + 1] == "of"  # "one of the pens": a pen
    determiner = doc[i].dep_ == "det" and doc[i].head.i > i
    return not (determiner or doc[i].dep_ in ("nsubj", "nsubjpass", "expl") or one_of)


def tag(doc: Any, lexicon: Lexicon) -> list[Mention]:
    """Pass 1: every lexicon phrase, number and trigger in the sentence, left to right."""
    lowers = [t.lower_ for t in doc]
    lemmas = [_gerund_stem(lexicon, t) or t.lemma_.lower() for t in doc]
    mentions: list[Mention] = []
    i, n = 0, len(lowers)
    while i < n:
        number = _number_at(lexicon, doc, lowers, lemmas, i, mentions)
        if number is not None:
            mentions.append(number)
            i = number.end
            continue
        length, readings = _lookup(lexicon, lowers, lemmas, i)
        if readings == (("trigger", "anaphora"),) and length == 1 and not _pronoun(doc, lowers, i):
            i += 1  # "that cup": a determiner of the noun after it; "this is odd": a subject, not an object
            continue
        readings = _describing(lexicon, doc[i], readings) if length == 1 else readings
        length = length if readings else 0
        filler = _filler_at(lexicon, lowers, i)
        if filler > max(length, 1):
            i += filler  # "stop right now": padding, however its words read alone
            continue
        after_det = i > 0 and (doc[i - 1].pos_ in ("DET", "ADJ", "NUM") or doc[i - 1].dep_ == "amod")
        thing_to = bool(mentions) and mentions[-1].end == i and mentions[-1].has("relations") and len(mentions) > 1
        if thing_to and mentions[-2].has("objects") and any(c == "objects" for c, _ in readings):
            readings = tuple(r for r in readings if r[0] != "events")  # "cup -> box": the box is a thing
            after_det = True
        if (
            length == 1
            and doc[i].pos_ in ("AUX", "VERB", "ADP")
            and len(readings) > 0
            and not after_det
            and not _robot_part(lexicon, doc[i], readings)
        ):
            readings = tuple(r for r in readings if r[0] != "objects")  # "can you", "hand it over"
            if not readings:
                i += 1
                continue
        if length and any(c == "events" for c, _ in readings):
            readings = _as_action(lexicon, doc, i, length, readings)
            length = length if readings else 0
        if length:
            after_number = bool(mentions) and mentions[-1].has("number") and mentions[-1].end == i
            if any(c == "units" for c, _ in readings):
                readings = tuple(r for r in readings if (r[0] == "units") == after_number) or readings
            mentions.append(Mention(i, i + length, readings, doc[i : i + length].text))
            i += length
            continue
        if _unknown_object_noun(doc[i], lexicon):
            key = doc[i].lemma_.lower().capitalize()
            mentions.append(Mention(i, i + 1, (("objects", key),), doc[i].text, unknown=True))
        i += 1
    for m, nxt in itertools.pairwise(mentions):
        if m.has("attributes") and m.has("objects") and nxt.start == m.end and nxt.has("objects"):
            m.readings = tuple(r for r in m.readings if r[0] != "objects")  # "the orange block": a colour, no fruit
    return mentions


def _gerund_stem(lexicon: Lexicon, tok: Any) -> str | None:
    """The action word a gerund tagged as a noun is of ("would you mind ever so much pausing": pause), if any.

    Only as what a verb takes or as a clause's head, without a determiner or possessive before it ("the
    turning", "the loading dock" name things).
    """
    word = tok.lower_
    if tok.pos_ != "NOUN" or not word.endswith("ing") or len(word) < 6 or tok.lemma_.lower() != word:
        return None
    if tok.dep_ not in ("dobj", "ROOT", "xcomp", "ccomp", "conj"):
        return None  # "the loading dock": a describing word
    if any(ch.dep_ in ("det", "poss") for ch in tok.children):
        return None
    return next((s for s in verb_stems(word) if any(c == "events" for c, _ in lexicon.index.get((s,), ()))), None)


def _as_action(lexicon: Lexicon, doc: Any, i: int, length: int, readings: tuple[Reading, ...]) -> tuple[Reading, ...]:
    """An action word's readings, without the action where it names none here.

    A noun ("the slide"), a state ("the error is gone"), a report ("you already closed it"), a describing
    word ("the opened drawer"), or another verb's particle (`_not_another_verb`).
    """
    urgent_stop = ("events", "Stop") in readings and any(ch.lower_ == "no" for ch in doc[i].children)  # "no stop"
    last = doc[i + length - 1]
    events = lexicon.category("events")
    action_only = all(events[k].get("level") == "action" for c, k in readings if c == "events")
    things = [ch for ch in last.children if ch.dep_ == "pobj" and (ch.lower_,) in lexicon.index]
    if length > 1 and action_only and last.lower_ in ("on", "in", "into", "onto") and things:
        return tuple(r for r in readings if r[0] != "events")  # "the cup goes on the plate": no "go on"
    state = doc[i].dep_ == "acomp" and not any(ch.dep_ == "dobj" for ch in doc[i].children)  # not "close it"
    state = state or (doc[i].pos_ == "ADJ" and i + 1 < len(doc) and doc[i + 1].lower_ == "of")  # "clear of the arm"
    future = length == 1 and doc[i].lemma_ == "go" and i + 2 < len(doc) and doc[i + 1].lower_ == "to"
    future = future and doc[i + 2].tag_ == "VB"  # "you're going to hit the mug": no going anywhere
    no_action = length == 1 and ((_noun_use(doc[i]) and not urgent_stop) or state or _modifier(doc, i) or future)
    stop = ("events", "Stop") in readings and not _past(doc[i])  # "the drawer stayed closed" tells; "stop" stops
    if no_action or (stated(doc[i]) and not urgent_stop and not stop):
        return tuple(r for r in readings if r[0] != "events")
    return _not_another_verb(lexicon, doc, i + length, readings)


def _robot_part(lexicon: Lexicon, tok: Any, readings: tuple[Reading, ...]) -> bool:
    """Whether a word spaCy took for a verb is only a part of the robot to the lexicon ("gripper up 5 cm")."""
    objects = lexicon.category("objects")
    return tok.pos_ == "VERB" and all(c == "objects" and objects[k].get("kind") in ROBOT_KINDS for c, k in readings)


def _not_another_verb(lexicon: Lexicon, doc: Any, after: int, readings: tuple[Reading, ...]) -> tuple[Reading, ...]:
    """The readings without the events that the particle after the event word makes another verb of.

    "turn on the lights", "turn the radio off": the particle right after the word, or one of its own.
    """
    verb = doc[after - 1]
    particles = {ch.lower_ for ch in verb.children if ch.dep_ == "prt"}
    if after < len(doc) and doc[after].head.i == verb.i and doc[after].dep_ in ("prt", "prep"):
        particles.add(doc[after].lower_)
    events = lexicon.category("events")
    return tuple((c, k) for c, k in readings if c != "events" or not particles & set(events[k].get("not_before") or ()))


def _filler_at(lexicon: Lexicon, lowers: Sequence[str], i: int) -> int:
    """The length of the longest filler phrase of two words or more at token i, else 0."""
    fillers = _fillers(lexicon.triggers)
    first = phrase_key(lowers[i])[:1]
    if not first or first[0] not in _filler_starts(lexicon.triggers):
        return 0
    length = phrase_at(lowers, i, fillers)  # "i 'd" as the lexicon's "i'd"
    return length if length > 1 else 0


@lru_cache(maxsize=8)
def _filler_starts(triggers: Triggers) -> frozenset[str]:
    return frozenset(key[0] for key in _fillers(triggers) if key)


def _fillers(triggers: Triggers) -> frozenset[tuple[str, ...]]:
    return trigger_keys(triggers, "filler")


def _noun_use(tok: Any) -> bool:
    """Whether a word the lexicon knows as an action stands as a noun here: a determiner or possessive before it.

    (A predicate adjective is no action either: "that was close".)
    """
    return tok.pos_ == "NOUN" and any(
        ch.dep_ in ("det", "poss") and ch.lower_ not in ("all", "both") for ch in tok.children
    )


def _describing(lexicon: Lexicon, tok: Any, readings: tuple[Reading, ...]) -> tuple[Reading, ...]:
    """The readings of a known thing's word without the thing when it only describes the noun after it.

    "the cup holder", "the bottle cap": the holder and the cap are what is meant (English puts the head
    last), whether or not the lexicon knows the head; a colour stays a colour ("the orange block").
    """
    head = tok.head
    if tok.dep_ != "compound" or head.i <= tok.i or not any(c == "objects" for c, _ in readings):
        return readings
    known = [c for k in ((head.lower_,), (head.lemma_.lower(),)) for c, _ in lexicon.index.get(k, ())]
    if ("objects" not in known) if known else not _unknown_object_noun(head, lexicon):
        return readings
    return tuple(r for r in readings if r[0] != "objects")


def _modifier(doc: Any, i: int) -> bool:
    """Whether an action word describes the noun after it: "the opened drawer", "your closed hand"."""
    tok = doc[i]
    return (
        tok.dep_ == "amod"
        and tok.head.i > i
        and i > 0
        and (doc[i - 1].pos_ in ("DET", "ADJ", "NUM") or doc[i - 1].dep_ == "poss")
    )


_ASPECT = frozenset({"keep", "continue", "start", "begin", "try", "fail", "manage", "seem", "tend", "refuse"})
"""Verbs that tell how another goes on ("keeps dropping", "tried to grab"): said of a subject, a report."""


def stated(tok: Any) -> bool:
    """Whether a verb tells how something is rather than what to do: "the error is gone", "the cup has fallen".

    A past participle after "is" or "has" whose subject is a thing, not the one spoken to; or any verb
    whose subject is someone else ("I knocked it over", "they put it there").
    """
    subject = next((ch for ch in tok.children if ch.dep_ in ("nsubj", "nsubjpass")), None)
    if subject is not None and subject.lower_ in ("i", "we", "he", "she", "they"):
        return True  # "oops, I just knocked my cup over": what someone did, not what to do
    if subject is not None and _someone(subject):
        return True  # "my kid put the teddy bear in the box yesterday": what someone named did
    head_subject = next((ch for ch in tok.head.children if ch.dep_ == "nsubj"), None) if tok.dep_ == "xcomp" else None
    if head_subject is not None and (_someone(head_subject) or head_subject.lower_ in ("he", "she", "they")):
        return True  # "the kids keep grabbing the scissors"
    if head_subject is not None and tok.head.tag_ in ("VBZ", "VBD") and tok.head.lemma_.lower() in _ASPECT:
        return True  # "the robot arm keeps dropping the cup": what it does, not what to do
    told = subject is not None and (subject.pos_ in ("NOUN", "PROPN") or subject.lower_ in ("it", "he", "she", "they"))
    if subject is not None and subject.lower_ in SPOKEN_TO:
        told = any(ch.dep_ in ("det", "poss") for ch in subject.children)  # "the robot moved", not "robot, move"
    past = _past(tok)  # "moved", "fell"; not "put", tagged VBD or not
    if past and told and not any(ch.dep_ == "mark" for ch in tok.children):
        return True  # "the cup fell over", "in the previous step, the arm moved up 10 cm": what happened
    doing = any(ch.dep_ in ("csubj", "nsubj") and ch.tag_ == "VBG" for ch in tok.children)  # "opening it takes ..."
    it_does = (doing or (subject is not None and subject.lower_ == "it")) and tok.lemma_ not in ("go", "belong")
    if tok.tag_ == "VBZ" and it_does and not any(ch.dep_ == "mark" for ch in tok.children):
        return True  # "open the drawer carefully, it sticks": how a thing is, said in the present
    logged = tok.dep_ == "ROOT" or (tok.dep_ in ("conj", "dep") and _past(tok.head))
    logged = logged and tok.lower_ not in PRESENT_TOO  # "left 5cm" is a way, not a log
    if past and subject is None and logged and not any(ch.dep_ in ("aux", "mark") for ch in tok.children):
        return True  # "Episode 12: grasped the bottle, then dropped it": a log of what was done
    if any(ch.lower_ in _PAST_TIME for ch in tok.children):
        return True  # "you put the cup on the plate earlier", "Sarah handed me the book a minute ago"
    if _not_now(tok, subject, head_subject):
        return True  # said, planned, compared or warned of: "I'll ask it to ...", "you're going to hit the mug"
    unmarked = not any(ch.dep_ == "mark" for ch in tok.children)  # not "after you ..."
    main = tok.dep_ in ("ROOT", "conj") and unmarked
    done = (main and tok.tag_ == "VBD") or (_perfect(tok) and unmarked)  # "I wish you had grabbed the cup"
    if done and subject is not None and subject.lower_ == "you":
        return True  # "you already closed the drawer", "could you have pushed it further?": what was done
    after_thing = tok.dep_ in ("acl", "advcl", "xcomp") and tok.head.pos_ in ("NOUN", "PROPN", "ADJ", "ADV")
    if tok.tag_ == "VBG" and after_thing and tok.head.lemma_.lower() not in ("mind", "try", "keep", "start"):
        return True  # "good job picking up the mug", "brb getting coffee"; not "mind handing me the tape?"
    return (
        tok.tag_ in ("VBN", "VBG")
        and any(ch.dep_ in ("aux", "auxpass") and ch.lemma_ in ("be", "have") for ch in tok.children)
        and subject is not None
        and (subject.pos_ in ("NOUN", "PROPN") or subject.lower_ in ("it", "this", "that"))
    )  # "the cup has fallen", "second shift is starting", "it's gone wrong again"


def _not_now(tok: Any, subject: Any, head_subject: Any) -> bool:
    """Whether a verb is not what to do now.

    Later, compared, told someone before, planned, said by someone else, how things look, a mishap warned of.
    """
    if _later(tok):
        return True  # "will you grab the cup later?", "next week we're going to have it put dishes away"
    compared = tok.dep_ == "pcomp" and tok.head.lower_ in ("at", "than")
    if tok.tag_ == "VBG" and (tok.dep_ in ("csubj", "nsubj") or compared):
        return True  # "placing the mug is easier than getting it into the drawer", "good at picking things up"
    told_whom = next((ch for ch in tok.head.children if ch.dep_ == "dobj"), None) if tok.dep_ == "xcomp" else None
    told = told_whom is not None and tok.head.lemma_ in ("tell", "ask") and tok.head.tag_ == "VBD"
    if told and getattr(told_whom, "lower_", "") not in ("you", "me"):
        return True  # "I told my robot to take a break": what someone was told (not "tell the robot to ...")
    will = head_subject is not None and head_subject.lower_ in ("i", "we")
    if will and any(ch.lower_ in ("will", "'ll", "shall") for ch in tok.head.children):
        return True  # "during the demo I'll ask it to hand the bottle to a volunteer": what someone will do
    if head_subject is not None and head_subject.lower_ in ("i", "we") and tok.head.lemma_ == "go":
        return True  # "I'm going to grab a coffee": what someone will do
    said_by = next((ch for ch in tok.head.children if ch.dep_ == "nsubj"), None) if tok.dep_ == "ccomp" else None
    if said_by is not None and tok.head.lemma_ in _SAYING and (_someone(said_by) or said_by.lower_ in ("he", "she")):
        return True  # "my grandson said you could put things away": what someone else said
    if tok.head.lemma_ in ("seem", "appear") and tok.dep_ == "xcomp":
        return True  # "it seems to have stopped": how things look
    going = tok.dep_ == "xcomp" and tok.head.lemma_ in ("go", "about")  # "you're going to hit the mug"
    ahead = going or any(ch.lower_ in ("will", "'ll", "wo") for ch in tok.children)
    warned = ahead and "you" in (getattr(subject, "lower_", ""), getattr(head_subject, "lower_", ""))
    return tok.lemma_ in _MISHAPS and warned  # "careful, you're going to hit the mug": a warning, not what to do


def _later(tok: Any) -> bool:
    """Whether the verb, or one it depends on, is put later than now ("later", "tomorrow", "next week").

    Not "later" between two clauses ("put the cup on the plate, later the plate on the tray": then).
    """
    verb = tok
    while True:
        for t in verb.children:
            if t.lower_ in _LATER and not (t.lower_ == "later" and t.i > 0 and verb.doc[t.i - 1].is_punct):
                return True
            if t.lower_ in _PERIODS and any(ch.lower_ in ("next", "this", "tomorrow") for ch in t.children):
                return True
        if verb.head.i == verb.i:
            return False
        verb = verb.head


_LATER = frozenset({"later", "tomorrow", "tmrw", "tmr", "tonight", "someday", "eventually", "afterwards"})
_PERIODS = frozenset({"week", "month", "year", "time", "afternoon", "evening", "morning", "weekend", "session"})


def _past(tok: Any) -> bool:
    """Whether a verb is in the past tense by its form ("moved", "fell"; not "put", whatever its tag).

    spaCy tags a sentence's first verb so as a participle ("grasped the bottle"): one without an auxiliary
    is taken as past too.
    """
    bare_participle = (
        tok.tag_ == "VBN"
        and tok.lower_ not in PRESENT_TOO  # "20 mm left": a way
        and not any(ch.dep_ in ("aux", "auxpass") for ch in tok.children)
    )
    changed = tok.lower_ != tok.lemma_.lower()
    return (tok.tag_ == "VBD" or bare_participle) and changed


_SAYING = frozenset({"say", "tell", "mention", "claim", "think", "reckon"})
_MISHAPS = frozenset({"hit", "knock", "drop", "break", "crash", "bump", "spill", "smash", "tip", "topple"})
"""What one warns the robot it is about to do ("you'll knock the cup over", "you're going to hit the mug")."""
PRESENT_TOO = frozenset({"left", "lay", "wound"})
"""Past forms that are other words too: "left 5 cm" (a way), "lay it down" (to lay), "the wound"."""
SPOKEN_TO = frozenset({"robot", "panda", "arm", "bot"})
"""The robot as the subject of a command typed without a comma ("robot put the cup in the box")."""
_PAST_TIME = frozenset({"earlier", "yesterday", "ago", "previously"})
"""Words that put what a verb tells in the past ("you put it there earlier")."""


def _someone(subject: Any) -> bool:
    """Whether a subject names a person, someone other than the one spoken to: "my daughter", "the kids".

    Not a thing ("the banana give me", "the yellow block stack it on the green one": what to act on).
    """
    determined = any(ch.dep_ in ("det", "poss") and ch.lower_ not in ("your", "this") for ch in subject.children)
    return subject.pos_ == "NOUN" and determined and person(subject.lower_)


def _perfect(tok: Any) -> bool:
    """Whether a verb is a past participle after "have" ("you have put", "could have pushed", "you'd opened")."""
    return tok.tag_ == "VBN" and any(
        ch.dep_ == "aux" and (ch.lemma_ == "have" or ch.lower_ == "'d") for ch in tok.children
    )


def _unknown_object_noun(tok: Any, lexicon: Lexicon) -> bool:
    """Whether a token the lexicon does not know names a thing: a noun heading its noun phrase.

    The sentence first, the world second: whether such a thing is on the table is grounding's question.
    A noun that only modifies the next one ("the cabinet drawer", "the soup ladle") is not one.
    """
    if tok.pos_ not in ("NOUN", "PROPN") or not tok.is_alpha or len(tok.text) < 2:
        return False
    if tok.dep_ in ("compound", "amod") and tok.head.i > tok.i and tok.head.pos_ in ("NOUN", "PROPN"):
        return False  # "the living room": a noun describing the next one
    if tok.dep_ in ("nsubj", "nsubjpass", "npadvmod", "poss", "vocative"):
        return False  # "robot, grab the cup": who is spoken to, not what is acted on
    if any(ch.dep_ == "nummod" for ch in tok.children) and unit_of_measure(tok.lower_):
        return False  # "with 1000 newtons": an amount, not a thing
    ignore = _ignored_nouns(lexicon.triggers)
    return (tok.lower_,) not in ignore and (tok.lemma_.lower(),) not in ignore


@lru_cache(maxsize=8)
def _ignored_nouns(triggers: Triggers) -> frozenset[tuple[str, ...]]:
    """Nouns never taken for an object: the lexicon's not-objects, fillers, manner and negation words."""
    words = (*triggers.not_objects, *triggers.filler, *triggers.slow, *triggers.fast, *triggers.negation)
    return frozenset(phrase_key(w) for w in words)
