"""Pass 2, clauses: split and reverse triggers cut the sentence into clauses, in execution order.

A clause without an event inherits the previous one (ellipsis: "up 5 cm and left 3 cm", "the banana on
the plate") or, holding only objects, joins it ("grab the bear and the bottle").
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.nlu.mentions import Clause, Mention, State, kind_of
from nlrp_repl.nlu.tagging import PRESENT_TOO, stated

_NEVER = ("never", "not", "don't", "dont", "n't")


def _is_connector(m: Mention) -> bool:
    return ("trigger", "split") in m.readings or ("trigger", "reverse") in m.readings


def _has_event(ms: Sequence[Mention]) -> bool:
    return any(m.has("events") for m in ms)


def split(doc: Any, mentions: list[Mention], lexicon: Lexicon | None = None) -> list[Clause]:
    """Pass 2: clauses in the order written, each with the connector that introduced it.

    With the lexicon, a sentence that only reports (`_reported`) keeps no more than its first graspable thing.
    """
    reported = _reported(doc, mentions) + _idle(doc, mentions)
    kept = {next((m.start for m in mentions if m.start in part and _antecedent(m, lexicon)), -1) for part in reported}
    mentions = [m for m in mentions if not any(m.start in part for part in reported) or m.start in kept]
    clauses: list[Clause] = []
    start, connector = 0, None
    for r in sorted(reported, key=lambda r: r.start):
        start = max(start, r.stop) if r.start <= start else start  # set-aside sentences open the text: skip them
    current: list[Mention] = []
    leading: Mention | None = None
    for k, m in enumerate(mentions):
        if _is_connector(m) and not m.has("events") and not m.has("relations") and not _in_a_list(doc, mentions, k):
            forbids = any(doc[j].dep_ == "neg" or doc[j].lower_ in _NEVER for j in range(start, m.start))
            if not current and not clauses and not forbids:  # "never, ever grab it" keeps its "never"
                leading = m  # "Before you grab it, ..." / "After that ..."
                start = m.end
                continue
            clauses.append(Clause(start, m.start, current, connector))
            start, current, connector = m.end, [], m
            continue
        current.append(m)
    clauses.append(Clause(start, len(doc), current, connector))
    clauses = [piece for c in clauses for piece in _split_at_second_verb(doc, c)]
    if leading is not None:
        clauses[0].leading = leading
    merged: list[Clause] = []
    for c in clauses:
        _merge(doc, merged, c)
    merged = [
        c
        for k, c in enumerate(merged)
        if _stops(c)  # a stop is never taken back, cancelled or set aside
        or not (
            (k + 1 < len(merged) and (_takes_back(doc, c, merged[k + 1]) or _cancels(doc, merged[k + 1])))
            or (k + 1 < len(merged) and _urges(doc, c) and _has_event(merged[k + 1].mentions))
            or _retracted(doc, c)
            or (k > 0 and _cancels(doc, c) and not _stops(merged[k - 1]))
        )
    ]
    if (
        merged
        and not _has_event(merged[0].mentions)
        and len(merged) > 1
        and _has_event(merged[1].mentions)
        and not _opens_with_verb(doc, merged[0])  # "fly to the kitchen and grab the cup": an action it lacks
        and not bare_put(doc, merged[0])  # "marker -> cup, then home"
        and not _bare_move(doc, merged[0])  # "up 10 cm then open": a move of its own
        and not _way_and_amount(merged[0])  # "to the left move 10 cm, then gripper close": a step, not context
    ):
        first = merged.pop(0)
        merged[0].mentions[:0] = first.mentions
        merged[0].start = first.start
        merged[0].leading = first.leading
    return merged or [Clause(0, len(doc), [])]


def _merge(doc: Any, merged: list[Clause], c: Clause) -> None:
    """Add clause c to the clauses so far: as its own clause, or into the one before when it has no event.

    Without an event it carries the previous event on when it has its own place, direction or amount
    ("put the apple in the bowl and the banana on the plate", "up 5 cm and left 3 cm"); otherwise its
    words join the previous clause ("grab the bear and the bottle"); a piece with no mentions at all
    ("..., slowly") extends it.
    """
    if not c.mentions and merged:
        merged[-1].end = max(merged[-1].end, c.end)  # "..., slowly": how, said after; a trailing "then"
        return
    if not merged or _has_event(c.mentions):
        merged.append(c)
        return
    previous = merged[-1]
    bare_verb = len(previous.mentions) == 1 and previous.mentions[0].has("events")
    comma_only = c.connector is not None and all(doc[k].is_punct for k in range(c.connector.start, c.connector.end))
    way = all(m.has("directions") or m.has("number") or m.has("units") for m in c.mentions)  # "left" read as a verb
    way = way and not (bare_verb and previous.mentions[0].key("events") == "Stop")  # "stop, left 5 cm": two
    if _opens_with_verb(doc, c) and not (bare_verb and comma_only and way):
        merged.append(c)
        return
    if bare_verb and comma_only and any(m.has("objects") or m.has("directions") for m in c.mentions):
        # "push,, the cube 2cm right", "move, left!"
        previous.end = c.end
        previous.mentions.extend(c.mentions)
        return
    own_place = (
        any(m.has("relations") or m.has("regions") for m in c.mentions)
        and any(m.has("objects") or ("trigger", "anaphora") in m.readings for m in c.mentions)
        and any(m.has("relations") or m.has("regions") for m in previous.mentions)
    )  # "put the apple in the bowl and the banana (the other one) on the plate"; not "put the bear and the
    # bottle in the box"
    only_amount = all(m.has("number") or m.has("units") or m.has("vague") for m in c.mentions)
    if only_amount and previous.mentions:
        # "move up a little, perhaps two centimetres": the amount belongs to the clause before
        previous.end = c.end
        previous.mentions.extend(c.mentions)
        return
    another = c.connector is not None and any(m.text.lower() == "one" for m in c.mentions)  # "then the red one"
    if own_place or another or any(m.has("directions") or m.has("number") or m.has("vague") for m in c.mentions):
        c.inherit_event = previous.inherit_event or next((m for m in previous.mentions if m.has("events")), None)
        bare_pair = (
            c.inherit_event is None
            and not _has_event(previous.mentions)
            and (
                (own_place and any(m.has("objects") and not m.unknown for m in previous.mentions))
                or all(any(m.has("directions") for m in x.mentions) for x in (previous, c))
            )
        )  # "up 5 cm and left 3 cm": two moves, each by its direction; "the mug goes on the plate, and then the
        # plate goes on the tray": two puts
        if c.inherit_event is not None or bare_pair:
            merged.append(c)
            return
    previous.end = c.end
    previous.mentions.extend([*([c.connector] if c.connector else []), *c.mentions])


def bare_put(doc: Any, c: Clause) -> bool:
    """Whether a clause with no verb says where to put something: a thing, a relation, a thing.

    "cup -> box", "pen next to notebook" — opening with the thing and no determiner, so that "the cup on
    the book" still answers "which cup?" rather than moving anything.
    """
    shape = [m for m in c.mentions if m.has("objects") or m.has("relations")][:3]
    kinds = ["relations" if m.has("relations") else "objects" for m in shape]
    opening = next((k for k in range(c.start, c.end) if not doc[k].is_punct), c.start)
    return kinds == ["objects", "relations", "objects"] and shape[0].start == opening


def _in_a_list(doc: Any, mentions: list[Mention], k: int) -> bool:
    """Whether connector k joins two describing words of one plural noun: "the red and (the) blue blocks"."""
    before, after = mentions[k - 1 : k], mentions[k + 1 : k + 3]
    describing = [x for x in (*before, *after[:1]) if x.has("attributes") and not x.has("objects")]
    noun = after[1:] and after[1].has("objects") and doc[after[1].end - 1].tag_ in ("NNS", "NNPS")
    return len(describing) == 2 and bool(noun)


def _opens_with_verb(doc: Any, c: Clause) -> bool:
    """Whether the clause's first word is a verb (one the lexicon may not know: its own action, not an ellipsis).

    After "don't (just)" too: "don't just stand there, grab the box" forbids the standing, not the grab.
    """
    words = [doc[k] for k in range(c.start, c.end) if not doc[k].is_punct]
    opening = 0
    while opening < len(words) - 1 and (words[opening].lower_ in ("do", "just") or words[opening].dep_ == "neg"):
        opening += 1
    return bool(words) and words[opening].pos_ == "VERB"


_TAKING_BACK = frozenset({"no", "sorry", "actually", "nope", "scratch"})
"""Words that take back the action said just before: "close the gripper, no, open it"."""


def _takes_back(doc: Any, before: Clause, after: Clause) -> bool:
    """Whether `after` opens by taking `before` back and says another action ("close the gripper no wait open it").

    Only when both have an action word and the one after is not a stop ("no no stop" stops whatever it was).
    """
    events = [m for m in after.mentions if m.has("events")]
    if not events or not _has_event(before.mentions) or events[0].key("events") == "Stop":
        return False
    last = max(m.end for m in before.mentions if not _is_connector(m))
    said = [doc[k].lower_ for k in range(last, events[0].start) if not doc[k].is_punct]
    allowed = _TAKING_BACK | _RETRACTING | _ASIDE | {"instead"}
    opening = said[0] in _TAKING_BACK | {"wait"} if said else False  # not "and then actually put it ...", "and, sorry,"
    return opening and bool(set(said) & _TAKING_BACK) and all(w in allowed for w in said)


_ASIDE = frozenset({"wait", "that", "i", "mean", "then", "and"})
_RETRACTING = frozenset({"don't", "dont", "n't", "not", "never", "cancel", "scratch", "forget", "kidding", "joking"})
"""Words that, after a command, take it back whole: "open the gripper, no, don't", "grab the cup, never mind"."""


def _stops(c: Clause) -> bool:
    """Whether a clause has a stop word ("stop, no, grab the cup" still stops)."""
    return any(_is_stop(m) for m in c.mentions)


def _is_stop(m: Mention) -> bool:
    return m.has("events") and m.key("events") == "Stop"


def _urges(doc: Any, c: Clause) -> bool:
    """Whether a clause only urges the one after it on: "go on, put the book behind the box" (no resume)."""
    said = tuple(doc[k].lower_ for k in range(c.start, c.end) if not doc[k].is_punct)
    return said in (("go", "on"), ("go", "ahead"), ("come", "on"))


def _cancels(doc: Any, c: Clause) -> bool:
    """Whether a clause only cancels the one before it: "close the drawer - actually cancel that, open ...".

    ("cancel" alone, a stop word, still stops.)
    """
    said = {doc[k].lower_ for k in range(c.start, c.end) if not doc[k].is_punct}
    return (
        bool(said & {"cancel", "scratch"})
        and bool(said & {"that", "it"})
        and said <= _TAKING_BACK | _RETRACTING | _ASIDE | {"it"}
    )


def _retracted(doc: Any, c: Clause) -> bool:
    """Whether the words after a clause's last mention only take it back ("..., no, don't", "..., never mind")."""
    named = [m.end for m in c.mentions if not _is_connector(m)]
    if not named or not _has_event(c.mentions):
        return False
    said = [doc[k].lower_ for k in range(max(named), c.end) if not doc[k].is_punct]
    words = _TAKING_BACK | _RETRACTING | {"do", "mind", "it", "wait", "that", "just", "only", "i", "'m"}
    return bool(set(said) & _RETRACTING) and all(w in words for w in said)


def _stop_in(mentions: list[Mention], part: Any) -> bool:
    """Whether a stop word is said in a part of the text ("the cup is falling, stop; ...")."""
    return any(part.start <= m.start < part.end and _is_stop(m) for m in mentions)


def _reported(doc: Any, mentions: list[Mention]) -> list[range]:
    """The token ranges of sentences that tell what someone did, before a sentence of what to do.

    "damn it, you dropped it. pick the cup back up": the first sentence's "it" is no thing to pick up; only the
    first thing it names is kept, for an "it" after it ("the cup fell. grab it").
    """
    out: list[range] = []
    for part in _parts(doc)[:-1]:
        root = next((t for t in part if t.head.i == t.i or not (part.start <= t.head.i < part.end)), None)
        wish = root is not None and (
            root.lemma_ in ("want", "need", "like", "wish", "love", "prefer") or root.lower_ in PRESENT_TOO
        )
        if root is not None and root.pos_ == "VERB" and stated(root) and not wish and not _stop_in(mentions, part):
            out.append(range(part.start, part.end))  # not "I want the gripper closed. Now."
    for tok in doc:
        if _condition(tok):  # "if the apple is on the table, put it in the bowl": not where to put it
            subtree = [t.i for t in tok.subtree]
            out.append(range(min(subtree), max(subtree) + 1))
    return out


def _idle(doc: Any, mentions: list[Mention]) -> list[range]:
    """Sentences before the last that ask nothing of the arm: no action word, no thing, place or way named.

    "Cheer up, buddy! Lift your arm up high.", "Peekaboo! ...", "Abracadabra! ...": play and talk, set aside
    with what they say ("up"), so that the command after them is read alone.
    """
    out = []
    for part in _parts(doc)[:-1]:
        inside = [m for m in mentions if part.start <= m.start < part.end and not _is_connector(m)]
        ended = part[-1].text in ("!", ".")
        asks = [m for m in inside if any(m.has(k) for k in ("events", "objects", "number", "directions", "relations"))]
        particle_or_name = all(
            (m.has("directions") and doc[m.start].dep_ == "prt") or (m.has("objects") and m.unknown) for m in asks
        )  # "cheer up", "buddy": no way to go, no thing to take
        if ended and particle_or_name:
            out.append(range(part.start, part.end))
    return out


_ABLE = frozenset({"reach", "see", "find", "manage", "spot", "lift", "get", "do"})
"""What "if you can ..." asks the robot to be able to do, not to do: "if you can reach the bear, pick it up"."""


def _condition(tok: Any) -> bool:
    """Whether a verb opens a condition on the command it leads into ("if the cup is empty, ...").

    A state ("if the drawer is open", "once the cup is in the box") or an ability ("if you can reach the
    bear"); not a polite request ("if you could put the cup in the box, ...").
    """
    mark = next((ch.lower_ for ch in tok.children if ch.dep_ == "mark"), None)
    if tok.dep_ != "advcl" or mark not in ("if", "once", "when", "whenever", "unless"):
        return False
    if any(ch.dep_ in ("nsubj", "nsubjpass", "expl") for ch in tok.head.children):
        return False  # "it would help me if the bottle were in the box": a wish, not a condition on a command
    subject = next((ch for ch in tok.children if ch.dep_ in ("nsubj", "nsubjpass")), None)
    state = tok.lemma_ in ("be", "have", "seem", "look", "feel") and (mark == "if" or tok.lemma_ == "be")
    able = mark == "if" and tok.lemma_ in _ABLE and any(ch.lower_ in ("can", "could") for ch in tok.children)
    return subject is not None and (state or able)


def _parts(doc: Any) -> list[Any]:
    """The text's sentences, each cut at its semicolons."""
    return [p for s in getattr(doc, "doc", doc).sents for p in _at_semicolons(s)]


def _at_semicolons(sentence: Any) -> list[Any]:
    """A sentence's parts between semicolons ("my grandson said you could; might you put ...")."""
    cuts = [t.i + 1 for t in sentence if t.text == ";"]
    bounds = [sentence.start, *cuts, sentence.end]
    return [sentence.doc[a:b] for a, b in itertools.pairwise(bounds) if b > a]


def _antecedent(m: Mention, lexicon: Lexicon | None) -> bool:
    """Whether a mention in a report may be kept: a thing it names may be "it" after it.

    Its verbs, places and pronouns are no part of what to do.
    """
    thing = m.has("objects") and not m.has("events") and not m.unknown
    return thing and lexicon is not None and kind_of(lexicon, m.key("objects")) in ("scene", "container")


CLAUSE_HEADS = ("ROOT", "conj", "ccomp", "dep", "parataxis")


def _mistagged_verb(doc: Any, tok: Any) -> bool:
    """An action word parsed as describing what follows, though nothing makes it a modifier.

    Tagged as an adjective with its object right after it ("go down 3 cm close it"), or as a verb
    modifying the noun after it with no determiner before it ("opened the drawer put spoon inside";
    "the opened drawer" is a modifier).
    """
    after = doc[tok.i + 1] if tok.i + 1 < len(doc) else None
    if tok.pos_ == "ADJ":
        return after is not None and after.pos_ in ("PRON", "DET")
    before = doc[tok.i - 1] if tok.i > 0 else None
    return (
        tok.pos_ == "VERB"
        and tok.dep_ == "amod"
        and before is not None
        and before.pos_ not in ("DET", "ADJ", "PRON", "NUM")
        and before.dep_ != "poss"
    )


def _bare_move(doc: Any, c: Clause) -> bool:
    """Whether a clause is only a way and an amount ("up 10 cm"; not "not the left one"): a move of its own."""
    amounts = ("directions", "number", "units", "vague")
    only = bool(c.mentions) and all(any(m.has(k) for k in amounts) for m in c.mentions)
    verbless = not any(doc[k].pos_ in ("VERB", "AUX") or doc[k].lower_ in ("the", "not") for k in range(c.start, c.end))
    return only and verbless and any(m.has("directions") for m in c.mentions)


def _way_and_amount(c: Clause) -> bool:
    """Whether a clause says a way and an amount, whatever else it holds: a step of its own, never mere context."""
    return any(m.has("directions") for m in c.mentions) and any(m.has("number") for m in c.mentions)


def _then_after(doc: Any, conn: Mention) -> bool:
    """Whether "after" right before a verb means "then", as many learners write ("pick it up and after go up")."""
    after = doc[conn.end] if conn.end < len(doc) else None
    joined = conn.start > 0 and doc[conn.start - 1].lower_ in ("and", ",", "then")  # not "close it after put the fork"
    return conn.text.lower() == "after" and joined and after is not None and after.tag_ == "VB"


def _telegraphic(doc: Any, c: Clause, m: Mention) -> bool:
    """An action word parsed as a noun, right after a thing or a full stop, before where or what it acts on.

    "pick red block place in blue bowl", "pick bottle. place on tray.": a second step, its object left out.
    So is one parsed as describing a thing said without a determiner ("take red block put in box"; not
    "the block placed in the bowl").
    """
    tok, after = doc[m.start], doc[m.end] if m.end < len(doc) else None
    thing_before = any(x.end == m.start and x.has("objects") for x in c.mentions) or doc[m.start - 1].is_punct
    if tok.pos_ == "VERB" and tok.dep_ == "acl":  # "put" as written, not "placed": "the block placed on the tray"
        base = tok.lower_ == tok.lemma_.lower()
        return base and thing_before and not any(ch.dep_ in ("det", "poss") for ch in tok.head.children)
    return tok.pos_ == "NOUN" and thing_before and after is not None and after.pos_ in ("ADP", "PRON")


def _resulting_state(doc: Any, c: Clause, m: Mention) -> bool:
    """Whether an action word ending the clause, with nothing of its own, is the state the thing is left in.

    "push the drawer shut", "pull it open": one action, not two.
    """
    last = max((k for k in range(c.start, c.end) if not doc[k].is_punct), default=-1)
    own = ("dobj", "prep", "prt", "npadvmod", "advmod")
    return m.end - m.start == 1 and m.start == last and not any(ch.dep_ in own for ch in doc[m.start].children)


def _split_at_second_verb(doc: Any, c: Clause) -> list[Clause]:
    """Split where a second event verb heads its own clause ("grab the bottle put it in the box")."""
    events = [m for m in c.mentions if m.has("events") and not m.has("objects")]
    if len(events) < 2:
        return [c]
    first = c.mentions.index(events[0])
    for m in events[1:]:
        k = c.mentions.index(m)
        tok = doc[m.start]
        between = c.mentions[first + 1 : k]
        if (
            ((tok.pos_ == "VERB" and tok.dep_ in CLAUSE_HEADS) or _mistagged_verb(doc, tok) or _telegraphic(doc, c, m))
            and m.start > 0
            and doc[m.start - 1].lower_ != "to"
            and (any(x.has("objects") or x.has("directions") or x.has("number") for x in between) or tok.is_sent_start)
            and not _resulting_state(doc, c, m)  # ("stop. close the gripper.": a sentence of its own)
        ):
            return [
                Clause(c.start, m.start, c.mentions[:k], c.connector),
                *_split_at_second_verb(doc, Clause(m.start, c.end, c.mentions[k:])),
            ]
    return [c]


def order(clauses: list[Clause], state: State, doc: Any) -> list[Clause]:
    """Execution order: "A after B", "before B, A" and "A, but B first" run B first; the rest as written."""
    out: list[Clause] = []
    for c in clauses:
        conn = c.connector
        last = next((doc[k] for k in range(c.end - 1, c.start - 1, -1) if not doc[k].is_punct), None)
        if out and conn is not None and last is not None and last.lower_ == "first" and last.dep_ == "advmod":
            out.insert(len(out) - 1, c)
            state.note(last.text, "order", f"'{last.text}' at the end runs its clause before the one before it")
        elif conn is not None and ("trigger", "reverse") in conn.readings and out and not _then_after(doc, conn):
            out.insert(len(out) - 1, c)
            state.note(conn.text, "order", f"'{conn.text}' runs the clause after it first")
        else:
            out.append(c)
    lead = clauses[0].leading if clauses else None
    if lead is not None and len(out) > 1 and phrase_key(lead.text) == ("before",):
        out = [*out[1:], out[0]]
        state.note(lead.text, "order", "'before ...' at the start runs the main clause first")
    return out
