"""Questions and small talk: sentences to answer, never to act on.

`question(doc, lexicon)` is pure: a parsed sentence in, a `Question` (what is asked about) or None
(not a question: a command, or a polite request such as "could you grab the cup?") out.
"""

from __future__ import annotations

from typing import Any

from nlrp_repl.domain import Question
from nlrp_repl.lexicon.model import ROBOT_KINDS, Lexicon
from nlrp_repl.nlu.mentions import kind_of, phrase_at, trigger_keys, verb_stems
from nlrp_repl.nlu.tagging import tag
from nlrp_repl.nlu.wordnet import measure

WH_WORDS = {"what", "where", "which", "who", "whom", "whose", "why", "how", "when", "what's", "where's", "whats"}
AUX_OPENERS = {
    "is", "are", "am", "was", "were", "do", "does", "did", "have", "has", "had", "can", "could", "will", "would",
    "shall", "should", "may", "might", "isn't", "aren't", "don't", "doesn't",
}  # fmt: skip
MODALS = {"can", "could", "will", "would"}
CAPABILITY_VERBS = {"reach", "see", "hear", "do", "understand", "speak", "feel", "tell", "sense", "detect"}
"""After "can you ...?" these ask what the robot is able to do; other verbs are polite requests."""
SEE_VERBS = {"see", "notice", "detect", "spot", "observe", "view", "recognise", "recognize"}
HOLD_VERBS = {"hold", "carry", "grasp", "have", "grip", "grab"}
GREETINGS = {
    "hello",
    "hi",
    "hey",
    "greetings",
    "morning",
    "evening",
    "afternoon",
    "bye",
    "goodbye",
    "thanks",
    "thank",
    "cheers",
    "sorry",
    "yes",
    "no",
    "yeah",
    "nope",
    "ok",
    "okay",
    "cool",
    "great",
    "nice",
    "wow",
    "lol",
    "haha",
    "good",
    "awesome",
    "welcome",
}


def _objects(doc: Any, lexicon: Lexicon) -> list[tuple[str, str, int]]:
    """The object nouns of the sentence: (key, words, index of the head token), in order.

    The tagger's objects (a noun the lexicon has no kind for keeps its head noun as key, "Trowel"),
    and a subject it leaves aside, since a question asks about its subject ("is the trowel in the box?").
    """
    mentions = tag(doc, lexicon)
    found = [
        (m.key("objects"), m.text, m.end - 1)
        for m in mentions
        if m.has("objects") and kind_of(lexicon, m.key("objects")) not in ROBOT_KINDS
    ]
    taken = {k for m in mentions for k in range(m.start, m.end)}
    ignored = trigger_keys(lexicon.triggers, "not_objects")
    for tok in doc:
        subject = tok.dep_ in ("nsubj", "nsubjpass") and tok.pos_ in ("NOUN", "PROPN") and tok.is_alpha
        if subject and tok.i not in taken and (tok.lemma_.lower(),) not in ignored:
            found.append((tok.lemma_.lower().capitalize(), tok.text, tok.i))
    return sorted(found, key=lambda f: f[2])


def _relation_between(doc: Any, lexicon: Lexicon, first: int, second: int) -> str | None:
    for length in range(3, 0, -1):
        for k in range(first + 1, second):
            readings = lexicon.index.get(tuple(t.lower_ for t in doc[k : k + length]), ())
            rel = next((key for c, key in readings if c == "relations"), None)
            if rel is not None:
                return rel
    return None


def question(doc: Any, lexicon: Lexicon) -> Question | None:
    """What the sentence asks, if it is a question or small talk rather than a command."""
    words = [t.lower_ for t in doc if not t.is_punct]
    if not words:
        return None
    asked = doc.text.rstrip().endswith("?")
    lead = _lead(words, doc)
    words = words[lead:]
    first = words[0]
    causative = phrase_at(words, 0, trigger_keys(lexicon.triggers, "filler"))
    if causative > 2 and words[causative - 1] in ("robot", "arm", "to", "and") and not asked:
        return None  # "have the robot grasp the red cube ...": what the robot is to do
    lemmas = {t.lemma_.lower() for t in doc}
    thanked = tuple(words[:2]) == ("thanks", "for") or tuple(words[:3]) == ("thank", "you", "for")
    if thanked and not any(t.text in (",", ".", ";", "!") for t in doc[:-1]):
        return Question("chat")  # "thanks for handing me both cups": for what was done
    stops = lexicon.rules.holds_stop(doc.text)  # the day's rules below never swallow a stop
    if _supposed(words, stops) or _reported(doc) or _counterfactual(doc, words) or _quoted_only(doc, lexicon, stops):
        return Question("abilities" if {"can", "could"} & set(words) else "chat")  # "hypothetically, could you ..."
    if (
        _tagged_request(doc, words, lexicon)
        or _then_told(doc, lexicon)
        or (not asked and _told_after_comma(doc, lexicon))
    ):
        return None  # "lower the gripper 2 cm, would you?", "what are you waiting for? pick up the book"
    if _suggested(words, [t.lemma_.lower() for t in doc if not t.is_punct], lexicon):
        return None  # "why don't you close the drawer", "how about you grab the apple": a request
    words = _without_nt(words)
    polite = first in MODALS | {"ca", "wo"} and len(words) > 2 and words[1] == "you"
    if not polite and names_action(first, lexicon) and doc[0].pos_ == "VERB":
        return None  # "grab the bottle?": a command, however it ends
    wh_asked = first in WH_WORDS and first != "when"  # "how much can you lift?"; "when you can, stop" asks nothing
    if not polite and not wh_asked and _request_inside(words, lexicon):
        return None  # "please, when you have a moment, could you stop ...?", "would it be possible to go home?"
    if polite:
        if _generic(doc) or words[2] == "even":
            return Question("abilities")  # "can you hand things to people?", "can you even ...?": what it can do
        if _requested(words):
            return None  # "could you grab the cup?" is a request
    elif first in ("when", "once", "if") and not asked:
        return None  # "when you get a moment, pick up the cup": a command with a condition
    elif not (asked or first in WH_WORDS or (first in AUX_OPENERS and _inverted(doc, lead))):
        fillers = trigger_keys(lexicon.triggers, "filler")
        if all(w in GREETINGS or (w,) in fillers for w in words):
            return Question("chat")
        if first in ("tell", "show") and any(w in WH_WORDS for w in words[1:3]):
            pass  # "tell me what you see": a question in a command's clothes
        else:
            return None
    if first in AUX_OPENERS and not asked and not _inverted(doc, lead) and first not in WH_WORDS:
        return None
    return _topic(doc, lexicon, words, lemmas)


def _topic(doc: Any, lexicon: Lexicon, words: list[str], lemmas: set[str]) -> Question:
    """What a question is about: what is seen, held or reachable, where a thing is, how two things are."""
    first = words[0]
    objects = _objects(doc, lexicon)
    if lemmas & SEE_VERBS or (any(w in ("there", "visible", "table") for w in words) and "what" in words):
        if not objects or (objects and objects[0][0] == "Table") or "what" in words:
            return Question("seen")
        return Question("where", objects[0][0], objects[0][1])
    if (
        "holding" in words
        or "carrying" in words
        or ("hand" in words and "what" in words)
        or (lemmas & HOLD_VERBS and "you" in words)
    ):
        obj = objects[0] if objects else None
        return Question("held", obj[0] if obj else None, obj[1] if obj else None)
    if "reach" in lemmas or "reachable" in words or "able" in words:
        obj = objects[0] if objects else None
        return Question("reach", obj[0] if obj else None, obj[1] if obj else None)
    if "where" in words or "where's" in words:
        obj = objects[0] if objects else None
        return Question("where", obj[0] if obj else None, obj[1] if obj else None)
    if first in AUX_OPENERS and len(objects) >= 2:
        (a, a_text, ai), (b, _, bi) = objects[0], objects[1]
        relation = _relation_between(doc, lexicon, ai, bi)
        if relation is not None:
            return Question("relation", a, a_text, relation, b)
    if ("do" in lemmas and "can" in words and "what" in words) or "help" in words or "commands" in words:
        return Question("abilities")
    if first in AUX_OPENERS and objects and ("there" in words or lemmas & {"exist", "see"}):
        return Question("where", objects[0][0], objects[0][1])
    return Question("chat")


_LEAD_FILLERS = {"so", "okay", "ok", "um", "uh", "well", "and", "hey", "alright", "right", "oh"}
"""Words a spoken question may open with before it asks ("so did you ...", "okay where is ...")."""
SUGGESTIONS = (("why", "do", "n't", "you"), ("why", "dont", "you"), ("why", "not"), ("how", "about"), ("what", "about"))
"""Openings that suggest an action rather than ask ("why not put the fork next to the plate?")."""


def _lead(words: list[str], doc: Any) -> int:
    """How many filler words open a spoken question ("so did you drop the block or not"), else 0."""
    lead = next((k for k, w in enumerate(words) if w not in _LEAD_FILLERS), 0)
    first = next((t for t in doc if not t.is_punct), None)
    named = first is not None and first.pos_ in ("PROPN", "NOUN", "INTJ") and first.lower_ not in _STOPS_AS_NAMES
    if lead == 0 and named and len(words) > 2 and words[1] in AUX_OPENERS and words[2] in _PEOPLE:
        return 1  # "sarah did you move the box", "robot can you see the cup": a name, then the question
    return lead if lead and words[lead] in AUX_OPENERS else 0


_STOPS_AS_NAMES = frozenset({"halt", "whoa", "freeze", "stop", "wait", "pause", "abort", "cancel"})
_PEOPLE = frozenset({"you", "we", "i", "they", "he", "she"})


def _requested(words: list[str]) -> bool:
    """Whether "can you VERB ..." asks for the action, not whether it is able to ("can you see ...")."""
    verb = words[3] if words[2] in ("please", "kindly", "just") and len(words) > 3 else words[2]
    return verb not in CAPABILITY_VERBS and not (verb == "tell" and "me" in words)


def _without_nt(words: list[str]) -> list[str]:
    """The words with "n't" of "can't you ..." left out: a polite request ("can't you just grab it?")."""
    if len(words) > 3 and words[0] in ("ca", "can", "could", "wo", "would") and words[1] == "n't" and words[2] == "you":
        return [words[0], *words[2:]]
    return words


def _suggested(words: list[str], lemmas: list[str], lexicon: Lexicon) -> bool:
    """Whether the sentence suggests an action: "why don't you ...", "how about turning ...", "mind handing ..."."""
    opening = next((o for o in SUGGESTIONS if tuple(words[: len(o)]) == o), ("mind",) if words[0] == "mind" else None)
    if opening is None:
        return False
    after = [k for k in range(len(opening), min(len(words), len(opening) + 3)) if words[k] not in _SOFTENERS]
    return bool(after) and any(
        c == "events" for w in (words[after[0]], lemmas[after[0]]) for c, _ in lexicon.index.get((w,), ())
    )


_SOFTENERS = ("you", "just", "we", "please")


_SUPPOSING = (("hypothetically",), ("theoretically",), ("in", "theory"), ("suppose",), ("supposing",),
              ("imagine",), ("pretend",), ("what", "if"), ("just", "pretend"), ("if", "i", "asked"),
              ("if", "i", "told"), ("if", "i", "say"), ("when", "i", "say"), ("once", "i", "say"),
              ("in", "general"), ("in", "principle"), ("generally",), ("in", "this", "video"), ("in", "the", "video"),
              ("in", "this", "clip"), ("in", "the", "clip"), ("in", "this", "picture"), ("in", "the", "picture"),
              ("in", "this", "demo"))  # fmt: skip
"""Openings of what is only supposed ("pretend you are picking up the bear", "what if you dropped it"), of a
condition on what will be said ("if I say go, ..."), of what is true in general and of what a video shows."""
_IF_WANTED = (("if", "you", "wanted"), ("if", "you", "really", "wanted"), ("if", "you", "had", "to"),
              ("if", "you", "tried"), ("if", "you", "really", "tried"))  # fmt: skip
SAYING = frozenset({"say", "shout", "yell", "scream", "write", "read", "tell", "call", "mean", "whisper"})


def _tagged_request(doc: Any, words: list[str], lexicon: Lexicon) -> bool:
    """Whether a request ends with a tag question: "lower the gripper, would you?" (it opens with the action)."""
    if not _opens_with_action(doc, lexicon):
        return False  # "if I asked you to grab the mug, could you?", "you can reach it, can you?"
    tail = [w for w in words[-3:] if w != "please"]
    comma = any(t.text == "," for t in doc[max(0, len(doc) - 6) :])
    return (
        comma and len(words) > 3 and tail[-2:] in (["would", "you"], ["will", "you"], ["could", "you"], ["can", "you"])
    )


def _then_told(doc: Any, lexicon: Lexicon) -> bool:
    """Whether a question is followed by what to do: "can you see the cup? grab it"."""
    return told_after_asking(doc, lexicon) is not None


def told_after_asking(doc: Any, lexicon: Lexicon) -> int | None:
    """Where what to do begins after a question ("can you see the cup? grab it"), as a token index, else None."""
    fillers = trigger_keys(lexicon.triggers, "filler")
    lowers = [t.lower_ for t in doc]
    for sentence in list(doc.sents)[1:]:
        start = sentence.start + phrase_at(lowers, sentence.start, fillers)  # "... ? I said put the cup ..."
        first = next((t for t in doc[start : sentence.end] if not t.is_punct), None)
        asked_before = any(t.text == "?" for t in doc[: sentence.start])
        if first is not None and asked_before and names_action(first.lower_, lexicon):
            return sentence.start
    return None


def rhetorical_openings(doc: Any, lexicon: Lexicon) -> int:
    """How many characters of wh-questions open a command ("what are you waiting for? pick up the book"), else 0.

    Such a question asks nothing to be done; a request ("can you grab the cup? then ...") is kept.
    """
    start = told_after_asking(doc, lexicon)
    if start is None:
        return 0
    first = next((t.lower_ for t in doc if not t.is_punct), "")
    suggests = any(tuple(t.lower_ for t in doc[: len(o)]) == o for o in SUGGESTIONS)
    return doc[start].idx if first in WH_WORDS and not suggests else 0


def _told_after_comma(doc: Any, lexicon: Lexicon) -> bool:
    """Whether a wh-word opening leads to what to do after a comma: "why are you so slow, just put it in the box".

    Not when the opening asks about saying ("what do you do when I say, grab the cup").
    """
    first = next((t for t in doc if not t.is_punct), None)
    comma = next((t.i for t in doc if t.text == ","), None)
    if first is None or first.lower_ not in WH_WORDS or comma is None:
        return False
    if any(t.lemma_.lower() in SAYING for t in doc[:comma]):
        return False
    after = next((t for t in doc[comma + 1 :] if t.lower_ not in ("just", "now", "please", "so", "then", "ok")), None)
    told = after is not None and not any(ch.dep_ == "nsubj" for ch in after.children)  # an order has no subject
    return told and _action_word(after, lexicon)


def names_action(word: str, lexicon: Lexicon) -> bool:
    """Whether a (lower-case) word is one the lexicon knows as an action."""
    return any(c == "events" for c, _ in lexicon.index.get((word,), ()))


def _names_action_or_gerund(word: str, lexicon: Lexicon) -> bool:
    """Whether a word, or the verb its -ing form is of ("passing", "handing", "placing"), names an action."""
    return any(names_action(w, lexicon) for w in (word, *verb_stems(word)))


def _action_word(tok: Any, lexicon: Lexicon) -> bool:
    """Whether a token is a verb the lexicon knows as an action."""
    return tok.pos_ == "VERB" and names_action(tok.lower_, lexicon)


def _opens_with_action(doc: Any, lexicon: Lexicon) -> bool:
    """Whether the sentence opens with an action word ("lower the gripper ..."), fillers aside."""
    fillers = trigger_keys(lexicon.triggers, "filler")
    lowers = [t.lower_ for t in doc]
    k = 0
    while k < len(doc) and (doc[k].is_punct or (lowers[k],) in fillers or _leading_in(lowers, k, fillers)):
        k += max(1, phrase_at(lowers, k, fillers))  # "be a love and close your hand, would you?"
    return k < len(doc) and names_action(lowers[k], lexicon)


def _leading_in(lowers: list[str], k: int, fillers: frozenset[tuple[str, ...]]) -> bool:
    """Whether a filler phrase at k leads into the verb after it ("be a love and", "might I ask you to").

    Not one that is the sentence's own subject and modal ("you can reach it, can you?" asks).
    """
    length = phrase_at(lowers, k, fillers)
    return length > 1 and lowers[k + length - 1] in ("and", "to")


def _quoted_only(doc: Any, lexicon: Lexicon, stops: bool) -> bool:
    """Whether every action word is inside quotation marks, the sentence about them.

    "the command 'grab the cup' isn't working", "my script sends 'open gripper' twice".
    """
    if stops:
        return False  # 'I said "hold on"!': a stop, quoted or not, stops
    inside, quoted, outside = False, False, False
    for t in doc:
        possessive = (
            t.text in ("'", "’") and t.i > 0 and doc[t.i - 1].lower_.endswith("s") and not doc[t.i - 1].whitespace_
        )
        if t.text in _QUOTES and not possessive:
            inside = not inside  # (not the apostrophe of "the girls' bear")
        elif inside and names_action(t.lower_, lexicon):
            quoted = True
        elif not inside and t.pos_ == "VERB" and names_action(t.lower_, lexicon):
            outside = True
    return quoted and not outside


_QUOTES = frozenset({'"', "'", "“", "”", "‘", "’", "`"})


def _counterfactual(doc: Any, words: list[str]) -> bool:
    """Whether "if" opens what did not happen: "if you dropped the mug it would probably break"."""
    past = any(t.tag_ == "VBD" and t.lower_ != t.lemma_.lower() for t in list(doc)[1:5])
    return words[0] == "if" and past and any(w in ("would", "'d") for w in words)


def _supposed(words: list[str], stops: bool = False) -> bool:
    """Whether the sentence only supposes an action: "hypothetically, ...", "if the cup were empty, ..."."""
    if any(tuple(words[: len(o)]) == o for o in _SUPPOSING) and not (stops and words[0] in ("in", "generally")):
        return True
    if not stops and any(tuple(words[k : k + len(w)]) == w for w in _IF_WANTED for k in range(len(words))):
        return True  # "could you lift a car if you really wanted to?": what it could do
    return words[0] == "if" and "were" in words[:6]  # a counterfactual: "if the cup were empty, you could ..."


def _reported(doc: Any) -> bool:
    """Whether a command is only quoted: "the manual says 'press stop'", "she said 'grab the mug'".

    Said by someone other than the speaker ("I said stop!" is said again).
    """
    if not any(t.is_quote for t in doc):
        return False
    for tok in doc:
        subject = next((ch for ch in tok.children if ch.dep_ == "nsubj"), None)
        said = any(t.is_quote for t in tok.subtree) and tok.dep_ not in ("relcl", "acl")  # not 'the box that says "x"'
        if tok.lemma_.lower() in SAYING and subject is not None and subject.lower_ not in ("i", "we") and said:
            return True
    return False


def _generic(doc: Any) -> bool:
    """Whether what is asked about is a kind of thing in general ("glass objects", "things"), not one thing.

    So is "something" ("can you pick up something as small as a grain of rice?") and a weight ("5 kg").
    """
    for tok in doc:
        if tok.dep_ in ("dobj", "pobj") and tok.lower_ in ("something", "anything", "things", "stuff"):
            return True
        counted = tok.dep_ in ("dobj", "pobj") and any(ch.dep_ == "nummod" for ch in tok.children)
        if counted and measure(tok.lower_):
            return True
        if tok.pos_ == "NOUN" and tok.dep_ in ("dobj", "pobj") and tok.tag_ == "NNS":
            return not any(ch.dep_ in ("det", "poss", "nummod", "predet") for ch in tok.children)
    return False


def _request_inside(words: list[str], lexicon: Lexicon) -> bool:
    """Whether a request is asked politely later in the sentence: "..., could you VERB", "possible to VERB"."""
    fillers = {"please", "kindly", "just", "perhaps", "maybe"}
    for k in range(len(words) - 2):
        after = [w for w in words[k + 2 : k + 5] if w not in fillers]
        asks = (
            (words[k] in MODALS and words[k + 1] == "you")
            or (words[k] == "you" and words[k + 1] in MODALS)
            or (words[k] in ("possible", "trouble", "ok", "okay", "alright", "able") and words[k + 1] in ("to", "for"))
            or (words[k] == "ask" and words[k + 1] in ("you", "for") and k > 0 and words[k - 1] in ("i", "we", "to"))
        )
        if asks and after and after[0] == "you" and len(after) > 1:
            after = after[1:]  # "possible for you to"
        if asks and after and after[0] == "to" and len(after) > 1:
            after = after[1:]
        if asks and after and after[0] == "mind" and len(after) > 1:
            after = after[1:]  # "..., would you mind passing me the mug?"
        if asks and after and after[0] not in CAPABILITY_VERBS and _names_action_or_gerund(after[0], lexicon):
            return True
    return False


def _inverted(doc: Any, lead: int = 0) -> bool:
    """Whether an opening auxiliary (after `lead` filler words) is followed by its subject ("is the cup ...")."""
    toks = [t for t in doc if not t.is_punct][lead:]
    if len(toks) < 2:
        return False
    return toks[1].pos_ in ("PRON", "DET", "NOUN", "PROPN", "ADJ", "NUM") or toks[1].dep_ in ("nsubj", "expl")
