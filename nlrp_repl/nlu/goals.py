"""A put, or a state, said as the outcome wanted rather than as an action.

"the cup should end up in the box", "the block needs to be in the centre of the table", "make sure the
scissors end up in the box", "make it so the drawer is shut", "I'd like the bear to wind up inside the box":
the thing is to be put there, or the drawer shut.  Only where the sentence wants it (a modal, "make sure",
"I'd like"): "the cup is in the box" tells how things are, and "the cup should have ended up in the box"
what did not happen.
"""

from __future__ import annotations

from typing import Any

from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon
from nlrp_repl.nlu.mentions import Clause, Mention, kind_of

_OUTCOMES = frozenset({"be", "end", "wind", "sit", "stand", "rest", "lie", "go", "belong", "finish"})
"""Verbs that say where a thing is (to be): "be in", "end up in", "sit on"."""
_ENDING = frozenset({"end", "wind", "finish"})
"""Of them, those that say it only with "up": "end up in the box" (not "end the program")."""
_MODALS = frozenset({"should", "must", "shall", "ought"})
_NEEDING = frozenset({"need", "have", "ought", "want", "like"})
"""Heads whose "to ..." says what is wanted: "needs to be", "has to end up", "I'd like the bear to wind up"."""
_PLEASED = frozenset({"help", "love", "like", "appreciate", "prefer"})
"""Heads of "... if the cup were in the box" that want it: "it would help", "I'd love it"."""
_MAKING = frozenset({"make", "ensure", "see"})
"""Heads of a wanted outcome: "make sure ...", "make it so ...", "ensure ...", "see to it that ..."."""


def goal(doc: Any, lexicon: Lexicon, c: Clause) -> Mention | None:
    """The event of a clause that says the outcome wanted (a Place, an Open or a Close), else None."""
    for k in range(c.start, c.end):
        tok = doc[k]
        lemma = tok.lemma_.lower()
        state = _state(doc, lexicon, tok.i, c)  # "closed", "shut", "open" from here on
        wished = tok.dep_ in ("ccomp", "oprd", "xcomp") and tok.head.lemma_ in ("want", "need", "like")
        passive = any(ch.dep_ == "auxpass" for ch in tok.children) or (wished and state is not None)
        # ("the drawer should be closed", "I want the gripper closed")
        if passive and state is None:
            continue
        if not passive and (
            lemma not in _OUTCOMES or (lemma in _ENDING and not any(ch.lower_ == "up" for ch in tok.children))
        ):
            continue
        if not _wanted(tok) or _not_wanted(tok, doc, c):
            continue  # "the cup should not be in the drawer", "I don't want the gripper closed", "by now"
        subject = next((ch for ch in tok.children if ch.dep_ in ("nsubj", "nsubjpass")), None)
        if subject is None and tok.dep_ == "conj":
            subject = next((ch for ch in tok.head.children if ch.dep_ in ("nsubj", "nsubjpass")), None)
        if subject is None and tok.dep_ == "xcomp":
            subject = next(  # "the bottle needs to be ...", "I'd like the bear to wind up ..." (the bear)
                (ch for ch in tok.head.children if ch.dep_ in ("nsubj", "dobj", "ccomp") and ch.pos_ != "PRON"), None
            )
        thing = next((m for m in c.mentions if subject is not None and m.start <= subject.i < m.end), None)
        if thing is None or not thing.has("objects"):
            continue
        after = [m for m in c.mentions if m.start > tok.i]
        if any(m.has("relations") or m.has("regions") for m in after):
            event: str | None = "Place" if kind_of(lexicon, thing.key("objects")) not in ROBOT_KINDS else None
        else:
            event = state if passive else _state(doc, lexicon, tok.i + 1, c)  # "... the drawer is shut"
        if event is not None:
            return Mention(tok.i, tok.i + 1, (("events", event),), tok.text, role="event:bare")
    return None


def _state(doc: Any, lexicon: Lexicon, start: int, c: Clause) -> str | None:
    """Open or Close, when the clause's words from `start` on say that state ("is shut", "should be open")."""
    for k in range(start, c.end):
        words = ((doc[k].lower_,), (doc[k].lemma_.lower(),))
        events = {key for w in words for cat, key in lexicon.index.get(w, ()) if cat == "events"}
        found = events & {"Open", "Close"}
        if len(found) == 1:
            return found.pop()
    return None


def _not_wanted(tok: Any, doc: Any, c: Clause) -> bool:
    """Whether the outcome is not wanted after all, or only expected or past.

    A negation on it or on what wants it ("I don't want the gripper closed", "the drawer doesn't need to be
    closed"), "nowhere near", a perfect ("should have ended up"), the past ("had to be", "needed to be"),
    an expectation ("must be in the box by now", "already"), someone else's word ("my boss says ...").
    """
    heads = [tok, tok.head, tok.head.head]
    if any(ch.dep_ == "neg" or ch.lower_ in ("have", "never") for h in heads for ch in h.children):
        return True
    if any(h.tag_ in ("VBD", "VBN") and h.lemma_ in ("have", "need") for h in heads):
        return True
    words = {doc[k].lower_ for k in range(c.start, c.end)}
    expected = bool(words & {"nowhere", "already", "yet"}) or {"by", "now"} <= words
    said = [h for h in heads[1:] if h.lemma_ in ("say", "tell", "think", "reckon")]
    return expected or any(ch.dep_ == "nsubj" and ch.lower_ != "i" for h in said for ch in h.children)


def hint(doc: Any, lexicon: Lexicon, c: Clause) -> Mention | None:
    """A hand-over asked for by saying what the speaker cannot do, else None.

    "I can't reach the scissors", "the water bottle, dear: it's just out of my reach".
    """
    if any(doc[k].pos_ == "VERB" and doc[k].lemma_ not in ("reach", "get", "be") for k in range(c.start, c.end)):
        return None  # "keep the knife out of my reach", "don't give me the scissors even if I can't reach them"
    for tok in doc[c.start : c.end]:
        mine = any(ch.dep_ == "nsubj" and ch.lower_ == "i" for ch in tok.children)
        can = any(ch.lower_ in ("ca", "can") for ch in tok.children)  # not "I couldn't reach it yesterday"
        cannot = (
            mine and can and tok.lemma_.lower() in ("reach", "get") and any(ch.dep_ == "neg" for ch in tok.children)
        )
        out_of_reach = tok.lower_ == "reach" and tok.i >= 2 and doc[tok.i - 1].lower_ in ("my", "her", "his")
        out_of_reach = out_of_reach and doc[tok.i - 2].lower_ == "of" and "good" not in {t.lower_ for t in doc}
        if not (cannot or out_of_reach):
            continue
        thing = next((m for m in c.mentions if m.has("objects") and not m.unknown), None)
        if thing is not None and kind_of(lexicon, thing.key("objects")) == "scene":
            return Mention(tok.i, tok.i + 1, (("events", "Give"),), tok.text, role="event:bare")
    return None


def _wanted(tok: Any) -> bool:
    """Whether the outcome verb `tok` is wanted: under a modal, "needs to", "make sure", "I'd like ... to"."""
    if tok.head.lemma_ in ("want", "need", "like") and any(ch.lower_ in ("i", "we") for ch in tok.head.children):
        return True  # "I want the gripper closed", "we need the drawer open"
    if any(ch.dep_ == "mark" and ch.lower_ == "if" for ch in tok.children) and tok.head.lemma_.lower() in _PLEASED:
        return True  # "it would help me ever so much if the bottle were in the box"
    if tok.dep_ == "conj" and tok.head.i != tok.i and _wanted(tok.head):
        return True  # "make it so the mug is in the drawer and the drawer is shut"
    if any(ch.dep_ == "aux" and ch.lower_ in _MODALS for ch in tok.children):
        return True
    head = tok.head
    if tok.dep_ == "xcomp" and head.lemma_.lower() in _NEEDING:
        return True
    for above in (head, head.head):  # "make sure the cup is ...": sure's clause; "make it so the cup is ..."
        if above.i != tok.i and above.lemma_.lower() in _MAKING and tok.dep_ in ("ccomp", "advcl", "xcomp", "dep"):
            return True
        if above.lemma_.lower() in _MAKING and head.lower_ in ("sure", "so", "certain"):
            return True
    return False
