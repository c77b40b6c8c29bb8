"""From raw text to a ParseResult: clean-up, teaching sentences, the spaCy parse, the grammar, suggestions."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, replace
from typing import Any

from nlrp_repl.domain import Inference, ParseResult, Taught
from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon.model import PROCEDURES, Lexicon, phrase_key
from nlrp_repl.lexicon.teach import SINGULAR, clean_word, resolve_meaning
from nlrp_repl.nlu import pipeline
from nlrp_repl.nlu.extract import extract, tree_tokens
from nlrp_repl.nlu.mentions import trigger_keys
from nlrp_repl.nlu.mood import question, rhetorical_openings
from nlrp_repl.nlu.order import english_order_by_steps
from nlrp_repl.nlu.procedures import read_steps
from nlrp_repl.nlu.spelling import correct
from nlrp_repl.nlu.tagging import stated

NOUN_STAND_IN = "tin"
"""What "can" is parsed as where it names a thing: a word of the same lexicon entry that is never a verb."""
MODIFIERS = ("attributes", "directions")
"""Lexicon categories of words that may stand between a determiner and its noun ("the red ...", "the left ...")."""


def _told_or_forbidden(doc: Any, lexicon: Lexicon, word: str) -> bool:
    """Whether an unknown verb tells what a thing did or opens a prohibition, so no synonym of it is meant.

    "the block fell off the tray" (a thing as its subject), "keep your hands off the bear" (a negation).
    """
    verb = next((t for t in doc if t.lower_ == word), None)
    if verb is None:
        return False
    robot = {
        w for k, e in lexicon.category("objects").items() if e.get("kind") == "robot" for w in (k.lower(), *e.words)
    }
    subjects = [ch for ch in verb.children if ch.dep_ == "nsubj" and ch.pos_ in ("NOUN", "PROPN")]
    if stated(verb) or any(ch.lower_ not in robot for ch in subjects):  # not "robot hoist the cup"
        return True
    lowers = tuple(t.lower_ for t in doc[verb.i :])
    return any(lowers[: len(n)] == n for n in trigger_keys(lexicon.triggers, "negation") if len(n) > 1)


def modal_as_noun(doc: Any, lexicon: Lexicon) -> Any | None:
    """The token "can" that spaCy took for a modal verb where it names a thing, if any.

    That is after a determiner and modifiers ("the red can", "the leftmost can"), not before a verb
    ("the one on the left can move" keeps its modal).
    """
    for tok in doc:
        if tok.lower_ != "can" or tok.pos_ != "AUX" or (tok.i + 1 < len(doc) and doc[tok.i + 1].tag_ == "VB"):
            continue
        j = tok.i - 1
        while j >= 0 and (doc[j].pos_ == "ADJ" or any(c in MODIFIERS for c, _ in lexicon.lookup(doc[j].lower_))):
            j -= 1
        if j < tok.i - 1 and j >= 0 and doc[j].pos_ == "DET":
            return tok
    return None


def bare_colour(doc: Any, lexicon: Lexicon) -> tuple[Any, str] | None:
    """A colour standing for a thing already named, with no noun after it, and that thing's noun, if any.

    "stack the green block on the yellow": the yellow block; "the red block in the pink bowl and the yellow
    in the cyan": the yellow block, the cyan bowl (after a relation word, the place named last).
    """
    attributes = lexicon.category("attributes")
    thing: str | None = None
    place: str | None = None
    for tok in doc:
        found = lexicon.lookup(tok.lower_)
        after_relation = tok.i > 1 and doc[tok.i - 1].pos_ == "DET" and doc[tok.i - 2].pos_ == "ADP"
        colour = any(c == "attributes" and attributes[k].get("kind") == "colour" for c, k in found)
        colour = colour and not any(c == "objects" for c, _ in found)  # "next to the orange": the fruit
        nxt = doc[tok.i + 1] if tok.i + 1 < len(doc) else None
        bare = nxt is None or nxt.is_punct or nxt.pos_ in ("ADP", "CCONJ") or nxt.lower_ in ("then", "and")
        bare = bare and not (tok.head.i > tok.i and tok.head.pos_ in ("NOUN", "PROPN"))  # "the red and blue bowls"
        noun = (place if after_relation else None) or thing
        if colour and bare and noun is not None and doc[tok.i - 1].lower_ == "the":
            return tok, noun
        if tok.pos_ in ("NOUN", "PROPN") and any(c == "objects" for c, _ in found):
            is_place = any(t.pos_ == "ADP" for t in doc[max(0, tok.i - 3) : tok.i])
            place, thing = (tok.text, thing) if is_place else (place, tok.text)
    return None


@dataclass(frozen=True)
class Understanding:
    """A ParseResult with what produced it: the spaCy Doc (None when no parse was needed)."""

    result: ParseResult
    doc: Any = None
    last_object: str | None = None
    forget: str | None = None
    """For "forget WORD": the word to forget (the engine applies it)."""


_CANCEL = re.compile(r"\b(?:never\s*mind|scratch that|forget (?:it|that))\b", re.IGNORECASE)
"""Words that take back everything said before them."""

_KEPT_AWAY = re.compile(r"\bkeep(?:s|ing)?\b.*?\b(?:away|out of|clear of|off|safe from)\b", re.IGNORECASE)
"""A state to be kept over time ("keep the knife away from me", "keep it out of reach"): no one motion does it."""


class Parser:
    """Parses text against one immutable lexicon snapshot; make a new Parser after teaching."""

    def __init__(self, lexicon: Lexicon) -> None:
        self.lexicon = lexicon
        fillers = sorted((re.escape(f) for f in lexicon.triggers.filler), key=len, reverse=True)
        learn = sorted((re.escape(t.strip()) for t in lexicon.triggers.learn), key=len, reverse=True)
        lead = rf"(?:(?:{'|'.join(fillers)})[\s,]+)*"
        self._teach = re.compile(
            rf"^{lead}(?:teach (?:you |the robot )?(?:that )?)?[\"'“]?(?P<word>[^\"'”]+?)[\"'”]?"
            rf"(?<!\bi)\s+(?:{'|'.join(learn)})\s+[\"'“]?(?P<meaning>[^\"'”]+?)[\"'”]?[.!]?$",  # "I mean": no teaching
            re.IGNORECASE,
        )
        self._forget = re.compile(
            rf"^{lead}(?:forget|unlearn|untrain)(?: the word)?\s+[\"'“]?(?P<word>[^\"'”]+?)[\"'”]?[.!]?$", re.IGNORECASE
        )

    def parse(self, text: str, previous_object: str | None = None) -> Understanding:
        """Understand one text; `previous_object` resolves "it" in the first clause."""
        raw = text
        if len(text) > pipeline.MAX_CHARS:
            return Understanding(
                ParseResult(
                    raw[:80] + "…",
                    "not_understood",
                    reason=f"the command is {len(text)} characters long; at most {pipeline.MAX_CHARS} are read —"
                    " give one command (or a few joined by 'then') at a time",
                )
            )
        text = pipeline.clean(text)
        if not text:
            return Understanding(
                ParseResult(
                    raw,
                    "not_understood",
                    reason="nothing to do: the command is empty; try e.g. 'move forward 10 cm'",
                    suggestions=("move forward 10 cm", "grab the teddy bear"),
                )
            )
        teach = self._teach.match(text)
        if teach is not None:
            return Understanding(self._teaching(raw, teach.group("word"), teach.group("meaning")))
        forget = self._forget.match(text)
        if forget is not None:
            word = clean_word(forget.group("word"))
            found = self.lexicon.lookup(word)
            category = found[0][0] if found else "events"
            return Understanding(ParseResult(raw, "teach", taught=Taught(word, None, category)), forget=word)
        text, doc, fixes = self._parsed(text)
        asked = question(doc, self.lexicon)
        if asked is not None:
            result = ParseResult(raw, "question", question=asked, tree=tree_tokens(doc, ()), inferred=fixes)
            return Understanding(result, doc)
        out = extract(doc, self.lexicon, raw, previous_object)
        set_aside = out.unknown_word is not None and any(
            self.lexicon.lookup(t.lemma_) for t in doc if t.lower_ == out.unknown_word
        )  # "you already closed the drawer": the rules set a known action aside; no synonym is meant either
        said_of = _told_or_forbidden(doc, self.lexicon, out.unknown_word) if out.unknown_word else False
        kept = _KEPT_AWAY.search(text) if out.unknown_word else None
        if out.result.kind == "not_understood" and kept is not None:  # not WordNet's keep → hold: it would grab
            reason = (
                f"'{kept.group(0)}' asks for something to stay so over time; I carry out one motion at a time:"
                " say where it should go, e.g. 'put it in the box'"
            )
            return Understanding(replace(out.result, reason=reason, inferred=fixes), doc)
        reordered = self._reordered(doc, raw, previous_object, fixes) if out.result.kind == "not_understood" else None
        if reordered is not None:
            return reordered
        if out.result.kind == "not_understood" and out.unknown_word and not set_aside and not said_of:
            inferred = self._same_sense(text, out.unknown_word, raw, previous_object, fixes)
            if inferred is not None:
                return inferred
        result = replace(out.result, inferred=fixes) if fixes else out.result
        if result.kind == "not_understood" and out.unknown_word:
            result = self._suggest(result, out.unknown_word, set_aside)
        return Understanding(result, doc, out.last_object)

    def _parsed(self, text: str) -> tuple[str, Any, tuple[Inference, ...]]:
        """The text as parsed, its spaCy parse and what was read as what: slips corrected, words taken back."""
        text, fixes = correct(text, self.lexicon)
        cancelled = list(_CANCEL.finditer(text))
        if cancelled:  # "I was going to ask you to open the drawer, but never mind": what came before is taken back
            text = text[cancelled[-1].end() :].strip(" ,.;:!")
        doc = pipeline.nlp()(text)
        opening = rhetorical_openings(doc, self.lexicon)
        if opening:  # "what are you waiting for? pick up the book": the question asks nothing of its own
            text = text[opening:]
            doc = pipeline.nlp()(text)
        for _ in range(4):  # "... then the green on the red": a colour for a thing of the kind named
            found = bare_colour(doc, self.lexicon)
            if found is None:
                break
            colour, noun = found
            end = colour.idx + len(colour.text)
            text = f"{text[:end]} {noun}{text[end:]}"
            fixes = (*fixes, Inference(colour.text, f"{colour.text} {noun}", "ellipsis"))
            doc = pipeline.nlp()(text)
        can = modal_as_noun(doc, self.lexicon)
        if can is not None:  # "slide the red can forward": spaCy reads a modal verb; the parse of a tin is right
            text = text[: can.idx] + NOUN_STAND_IN + text[can.idx + len(can.text) :]
            fixes = (*fixes, Inference(can.text, NOUN_STAND_IN, "noun"))
            doc = pipeline.nlp()(text)
        return text, doc, fixes

    def _reordered(
        self, doc: Any, raw: str, previous_object: str | None, fixes: tuple[Inference, ...]
    ) -> Understanding | None:
        """The command the words make in English order ("the can push forward": push the can forward), if any."""
        text = english_order_by_steps(doc.text, self.lexicon, pipeline.nlp())
        if text is None:
            return None
        said, doc = doc.text, pipeline.nlp()(text)
        out = extract(doc, self.lexicon, raw, previous_object)
        if out.result.kind != "command":
            return None
        inferred = (*fixes, Inference(said, text, "order"))
        return Understanding(replace(out.result, inferred=inferred), doc, out.last_object)

    def _same_sense(
        self, text: str, word: str, raw: str, previous_object: str | None, fixes: tuple[Inference, ...]
    ) -> Understanding | None:
        """An unknown verb read as the known one WordNet gives the same sense ("hoist" is "lift"), if any."""
        from nlrp_repl.nlu.wordnet import same_sense

        if self.lexicon.lookup(word):
            return None  # a known word the rules set aside ("that was close"): no other sense of it is meant
        found = same_sense(word, self.lexicon)
        if found is None:
            return None
        synonym, key = found
        doc = pipeline.nlp()(re.sub(rf"\b{re.escape(word)}\b", synonym, text, count=1, flags=re.IGNORECASE))
        out = extract(doc, self.lexicon, raw, previous_object)
        if out.result.kind != "command":
            return None
        meaning = out.result.clauses[0].event if out.result.clauses else key
        inferred = (*fixes, Inference(word, meaning, "wordnet"))
        return Understanding(replace(out.result, inferred=inferred), doc, out.last_object)

    def _teaching(self, raw: str, word: str, meaning: str) -> ParseResult:
        try:
            category, key = resolve_meaning(self.lexicon, meaning)
        except LexiconError as exc:
            if len(phrase_key(meaning)) < 2:
                return ParseResult(raw, "not_understood", reason=str(exc))
            try:  # a whole command (or several): a procedure
                steps = read_steps(self.lexicon, clean_word(word), meaning)
            except LexiconError as why:
                return ParseResult(raw, "not_understood", reason=str(why))
            return ParseResult(raw, "teach", taught=Taught(clean_word(word), None, PROCEDURES, steps=steps))
        if self.lexicon.entry(category, key).get("steps") is not None:  # "shake means wiggle": a procedure too
            steps = (clean_word(meaning),)
            return ParseResult(raw, "teach", taught=Taught(clean_word(word), None, PROCEDURES, steps=steps))
        return ParseResult(raw, "teach", taught=Taught(clean_word(word), key, category))

    def _suggest(self, result: ParseResult, word: str, set_aside: bool = False) -> ParseResult:
        """Add a WordNet relation and close spellings for an unknown action word."""
        from nlrp_repl.nlu.wordnet import related_category

        if set_aside or self.lexicon.lookup(word):  # "that was close": a known word, not used as an action here
            return replace(result, reason=f"'{word}' is not used as an action here, so there is nothing to do")

        hints: list[str] = []
        reason = result.reason or ""
        related = related_category(word, self.lexicon, "v")  # an action word: only actions can be its meaning
        if related is not None:
            category, key = related
            example = self.lexicon.entry(category, key).words[0]
            reason = f"'{word}' is unknown; WordNet relates it to {key} — teach it with '{word} means {example}'"
            hints.append(f"{word} means {example}")
        close = difflib.get_close_matches(
            word, [w for w in self.lexicon.words("events") if len(phrase_key(w)) == 1], n=3, cutoff=0.75
        )
        if close:
            reason += f"; did you mean {' or '.join(repr(c) for c in close)}?"
            hints.extend(close)
        if related is None and not close:
            reason += f"; teach it with '{word} means <a known {SINGULAR['events']}>'"
        return replace(result, reason=reason, suggestions=(*hints, *result.suggestions))
