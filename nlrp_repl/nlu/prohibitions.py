"""Whether a clause is forbidden ("don't grab the cup", "never put it there", "stop grabbing the cup").

Not every "no" or "not" forbids: a correction ("no, grab the cup", "not the mug, pick up the glass"), the
alternative set aside ("rather than the box, put ..."), politeness and pace ("if it isn't too much trouble",
"there's no rush"), a question that suggests ("why don't you ..."), and another thing's state ("it's not
working, stop").
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from nlrp_repl.lexicon.model import Lexicon, Triggers
from nlrp_repl.nlu.corrections import alternative_at
from nlrp_repl.nlu.mentions import Clause, Mention, phrase_at, trigger_keys

_NOT_PROHIBITIONS = {"mind", "forget", "hesitate", "worry", "fail"}
"""Verbs whose negation asks for something rather than forbidding it ("don't forget to close the gripper")."""


@lru_cache(maxsize=8)
def _longest_first(triggers: Triggers) -> tuple[tuple[str, ...], ...]:
    """The negation phrases, longest first (in a fixed order: the set's order varies with the hash seed)."""
    return tuple(sorted(trigger_keys(triggers, "negation"), key=lambda n: (-len(n), n)))


def _correction(doc: Any, k: int, event: int) -> bool:
    """Whether the negation at token k takes back a thing rather than the action: "no, ...", "not the mug, ..."."""
    comma = next((j for j in range(k + 1, event) if doc[j].is_punct), None)
    if comma is None:
        return False
    if doc[k].lower_ in ("no", "nothing"):
        return all(doc[j].lower_ in ("no", "nothing") for j in range(k, comma))  # "no, ...", "no no no, stop"
    thing = [doc[j] for j in range(k + 1, comma)]  # "not the mug": a thing, no verb, before the comma
    return (
        doc[k].lower_ == "not"
        and bool(thing)
        and all(t.pos_ in ("DET", "ADJ", "NOUN", "PROPN", "PRON", "NUM") for t in thing)
    )


@lru_cache(maxsize=8)
def _padding(triggers: Triggers) -> frozenset[tuple[str, ...]]:
    """Fillers and manner phrases that hold a negation word: politeness and pace, not a prohibition.

    "if it's no trouble", "there's no rush", "without hurrying".
    """
    negations = {w for key in trigger_keys(triggers, "negation") for w in key}
    phrases = trigger_keys(triggers, "filler") | trigger_keys(triggers, "slow") | trigger_keys(triggers, "fast")
    return frozenset(key for key in phrases if negations & set(key))


def _padded(lowers: list[str], k: int, triggers: Triggers) -> bool:
    """Whether token k lies in a polite or manner phrase that holds a negation word (see `_padding`)."""
    keys = _padding(triggers)
    return any(j + phrase_at(lowers, j, keys) > k for j in range(max(0, k - 7), k + 1))


def _within(verb: Any, head: Any) -> bool:
    """Whether `verb` is what `head` says, not a clause beside it.

    "it is not ok to grab the knife" (grab within "is"), not "it's not working, stop" (stop beside "working").
    """
    tok = verb
    while tok.i != tok.head.i:
        if tok.dep_ in ("conj", "parataxis"):
            return False
        tok = tok.head
        if tok.i == head.i:
            return True
    return False


def _said_of_another(verb: Any) -> bool:
    """Whether a verb has a subject of its own that is a thing, not the speaker or the one spoken to.

    "my hands aren't what they used to be", "it's not working": a state; "I don't want you to grab it" forbids.
    """
    people = ("you", "i", "we")
    return any(ch.dep_ in ("nsubj", "nsubjpass", "expl") and ch.lower_ not in people for ch in verb.children)


def _rhetorical(doc: Any, k: int) -> bool:
    """Whether the negation at token k asks for the action: after "why", or in "can't you", "won't you"."""
    before = [doc[j].lower_ for j in range(max(0, k - 2), k)]
    after = doc[k + 1].lower_ if k + 1 < len(doc) else ""
    return "why" in before or (after == "you" and before[-1:] in (["ca"], ["can"], ["could"], ["wo"], ["would"]))


def forbidding(doc: Any, lexicon: Lexicon, c: Clause, ev_m: Mention) -> str | None:
    """The word that makes this clause a prohibition ("don't grab", "never put", "stop grabbing"), if any."""
    verb = doc[ev_m.start]
    negation = trigger_keys(lexicon.triggers, "negation")
    longest_first = _longest_first(lexicon.triggers)  # "hold off on" before "hold off", every run
    lowers = [t.lower_ for t in doc]
    heads = {verb.i, verb.head.i} if verb.dep_ in ("xcomp", "conj") else {verb.i}
    for k in range(c.start, c.end):
        tok = doc[k]
        if tok.head.lemma_.lower() in _NOT_PROHIBITIONS and tok.head.i != verb.i:
            continue  # "if you don't mind", "don't forget to ...": politeness and reminders, not "don't"
        if _rhetorical(doc, k):
            continue  # "why don't you close it", "why not put it there", "can't you just grab it"
        beside = tok.head.i != verb.i and not _within(verb, tok.head)
        if tok.dep_ == "neg" and beside and _said_of_another(tok.head):
            continue  # "my hands aren't what they used to be, would you mind ...", "it's not working, stop"
        not_meant = alternative_at(doc, k) is not None  # "pick up the other spoon, not this one"
        if tok.dep_ == "neg" and tok.head.i in heads and not _padded(lowers, k, lexicon.triggers) and not not_meant:
            return tok.text
        said = next((n for n in longest_first if n[0] == tok.lower_ and tuple(lowers[k : k + len(n)]) == n), None)
        longer = said is not None and k == ev_m.start and len(said) > ev_m.end - ev_m.start  # "hold off on ..."
        if (k < ev_m.start or longer) and (said is not None or (tok.lemma_.lower(),) in negation):
            if tok.lower_ == "no" and ev_m.key("events") == "Stop":
                continue  # "no stop it", "no no stop": a stop said urgently is a stop
            if _correction(doc, k, ev_m.start) or alternative_at(doc, k) is not None:
                continue  # "no, grab the cup", "not the mug, pick up the glass", "rather than the box, put ..."
            if _padded(lowers, k, lexicon.triggers):
                continue  # "if it isn't too much trouble, ...", "there's no rush, ...": not a "don't"
            return doc[k : k + len(said or (tok.lower_,))].text
    if verb.lemma_ == "leave" and any(doc[k].lower_ == "alone" for k in range(ev_m.end, c.end)):
        return "leave ... alone"  # "leave the bottle alone"
    stops = trigger_keys(lexicon.triggers, "stop")
    before = doc[ev_m.start - 1] if ev_m.start > c.start else None
    if verb.tag_ == "VBG" and before is not None and (before.lower_,) in stops:
        return before.text  # "quit touching the bowl" (parsed as the subject of "touching")
    if ev_m.key("events") == "Stop":
        gerund = next((t for t in verb.children if t.tag_ == "VBG" and t.dep_ in ("xcomp", "dobj", "ccomp")), None)
        acts = gerund is not None and any(m.has("objects") and m.start > gerund.i for m in c.mentions)
        return verb.text if acts else None  # "stop grabbing the cup" forbids; "stop moving" stops
    head = verb.head
    stopped = (head.lower_,) in stops or (head.lemma_.lower(),) in stops
    if verb.tag_ == "VBG" and head.i < verb.i and stopped:
        has_object = any(m.has("objects") and m.start > verb.i for m in c.mentions)
        return head.text if has_object else None  # "stop grabbing the cup"; "stop moving" stops
    return None
