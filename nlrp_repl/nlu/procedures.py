"""Procedures in the language core: reading the steps of "X means A then B", and expanding a call of X.

Teaching: the meaning is split into clauses as any compound is (then, and, before, after ...); each
clause is one step, kept as its words, and must be understood as a command on its own ("it" standing
for the object the procedure will be used on).

Using: a clause whose event is a taught procedure is replaced by its steps, each parsed again with the
clause's object in place of "it"/"them" (so "stash the red cup" puts the red cup in the box), the
clause's manner applied ("wiggle slowly": every step at half speed), repeated as often as the clause
says ("wiggle twice", "three times"), and marked with the procedure it came from (`SDC.origin`).
A step the core cannot understand now (a word forgotten since) makes the whole call not understood.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC
from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon.model import Lexicon, phrase_key
from nlrp_repl.lexicon.procedures import MAX_STEPS, PARAMETERS, cycle, describe
from nlrp_repl.nlu.mentions import Clause, Mention, State
from nlrp_repl.nlu.numbers import parse_number

MAX_REPEATS = 20
MAX_CLAUSES = 200
"""The most clauses one command may expand into (procedures of procedures, repeated, grow fast)."""
_ONCE_MORE = {"twice": 2, "thrice": 3}
_TIMES = ("times", "time")
_COUNTING = frozenset((*_ONCE_MORE, *_TIMES))
_SAMPLE_OBJECT = "Cup"
"""What "it" stands for while a step is checked at teaching time."""
_calling = threading.local()
"""The procedures being expanded on this thread, outermost first (a hand-edited overlay may hold a cycle)."""


def read_steps(lexicon: Lexicon, word: str, meaning: str) -> tuple[str, ...]:
    """The steps of a procedure "`word` means `meaning`"; LexiconError naming the step that is no command."""
    from nlrp_repl.nlu import pipeline
    from nlrp_repl.nlu.clauses import order, split
    from nlrp_repl.nlu.tagging import tag

    doc = pipeline.nlp()(meaning)
    steps: list[str] = []
    for c in order(split(doc, without_repeat_counts(doc, tag(doc, lexicon))), State(), doc):
        text = " ".join(doc[c.start : c.end].text.split()).strip(" ,;.")
        if c.inherit_event is not None and text:  # "move left 5 cm and right 5 cm": the step says its verb
            text = f"{c.inherit_event.text} {text}"
        if text:
            steps.append(text)
    if not steps or len(steps) > MAX_STEPS:
        raise LexiconError(f"a procedure has 1 to {MAX_STEPS} steps; '{meaning}' has {len(steps)}")
    chain = cycle(word, [meaning], {w: lw.steps for w, lw in lexicon.procedures.items()})
    if chain is not None:
        raise LexiconError(
            f"'{word}' cannot be taught: it would use itself ({' → '.join(chain)}); a procedure may only use"
            " words and procedures that do not lead back to it"
        )
    clauses = 0
    for n, step in enumerate(steps, 1):
        result = _parse_step(lexicon, step, _SAMPLE_OBJECT)
        if result.kind != "command" or result.reason:
            why = result.reason or "it is not a command"
            where = f"step {n} ('{step}')" if len(steps) > 1 else f"'{step}'"
            raise LexiconError(
                f"'{word}' cannot be taught as {describe(steps)}: {where} is not a command I can do: {why}"
            )
        clauses += len(result.clauses)
    if clauses > MAX_CLAUSES:
        raise LexiconError(f"'{word}' cannot be taught: {too_long(word)}")
    return tuple(steps)


def _parse_step(lexicon: Lexicon, step: str, previous_object: str | None) -> Any:
    from nlrp_repl.nlu import pipeline
    from nlrp_repl.nlu.extract import extract

    return extract(pipeline.nlp()(step), lexicon, step, previous_object).result


def without_repeat_counts(doc: Any, mentions: list[Mention]) -> list[Mention]:
    """The mentions without the numbers that count repetitions ("three times" is no distance, "one time" no "it")."""
    if not any(t.lower_ in _TIMES for t in doc):
        return mentions  # the usual case: nothing counted
    lowers = [t.lower_ for t in doc]
    counted: set[int] = set()
    for k in range(len(lowers)):
        number = parse_number(lowers, k)
        if number is not None and k + number[1] < len(lowers) and lowers[k + number[1]] in _TIMES:
            counted.update(range(k, k + number[1]))
    return [m for m in mentions if not counted.issuperset(range(m.start, m.end))] if counted else mentions


def repeats(doc: Any, c: Clause, state: State) -> int | None:
    """How often the clause is to be done ("twice": 2, "five times": 5, else 1); None (a problem noted) if absurd."""
    if not any(doc[k].lower_ in _COUNTING for k in range(c.start, c.end)):
        return 1  # the usual case
    lowers = [t.lower_ for t in doc]
    for k in range(c.start, c.end):
        count: float | None = _ONCE_MORE.get(lowers[k])
        words = lowers[k]
        if count is None:
            number = parse_number(lowers, k)
            if number is None or k + number[1] >= c.end or lowers[k + number[1]] not in _TIMES:
                continue
            count, length = number
            words = " ".join(lowers[k : k + length + 1])
        if count != int(count) or not 1 <= count <= MAX_REPEATS:
            state.fail(f"'{words}': a command can be repeated 1 to {MAX_REPEATS} times", ["twice", "three times"])
            return None
        state.note(words, "repeat", f"{int(count)} times: the clause is carried out {int(count)} times in a row")
        return int(count)
    return 1


def expand(sdc: SDC, lexicon: Lexicon, state: State) -> list[SDC] | None:
    """The clause, or the steps of the procedure it calls; None (a problem recorded) if a step fails."""
    entry = lexicon.category("events").get(sdc.event)
    steps = entry.get("steps") if entry is not None else None
    if steps is None:
        return [sdc]
    word = sdc.event
    stack: list[str] = getattr(_calling, "stack", [])
    if word in stack:
        state.fail(f"the procedure '{word}' uses itself ({' → '.join([*stack, word])}); forget it and teach it again")
        return None
    assert entry is not None
    param = entry.get("needs") == ["object"]
    if not param and sdc.object is not None and sdc.object_text is not None:
        state.fail(
            f"'{word}' takes no object: its steps ({describe(steps)}) do not say 'it' — say just '{word}'", [word]
        )
        return None
    state.note(word, "procedure", f"'{word}' is a taught procedure: {describe(steps)}")
    out: list[SDC] = []
    if not stack:
        _calling.budget = MAX_CLAUSES  # shared by every procedure this command calls, however deep
    _calling.stack = [*stack, word]
    try:
        for n, step in enumerate(steps, 1):
            result = _parse_step(lexicon, step, sdc.object)
            if result.kind != "command" or not result.clauses:
                why = result.reason or "it is not a command"
                state.fail(f"step {n} of '{word}' ('{step}') cannot be done: {why}")
                return None
            _calling.budget -= len(result.clauses)
            if _calling.budget < 0:
                state.fail(too_long(word))
                return None
            out.extend(_bound(s, sdc, word) for s in result.clauses)
    finally:
        _calling.stack = stack
    return out


def too_long(what: str) -> str:
    """Why a command that expands into too many clauses is not carried out."""
    return f"'{what}' makes more than {MAX_CLAUSES} clauses (procedures and repetitions multiply); give fewer at a time"


def _bound(step: SDC, call: SDC, word: str) -> SDC:
    """A step's clause with the call's object for "it", the call's manner, and where it came from."""
    out = replace(step, origin=word)
    if call.object is not None:
        if step.object_text is not None and phrase_key(step.object_text) in {(p,) for p in PARAMETERS}:
            out = replace(
                out,
                object=call.object,
                object_text=call.object_text,
                attributes=call.attributes,
                object_known=call.object_known,
            )
        if step.place_text is not None and phrase_key(step.place_text)[-1:] in {(p,) for p in PARAMETERS}:
            out = replace(out, place=call.object, place_known=call.object_known)
    if call.speed is not None:
        out = replace(out, speed=round(call.speed * (step.speed or 1.0), 6))
    return out
