"""Typing slips: a word the lexicon does not know, one edit away from one it does, is read as that word.

Only unambiguous corrections are made (every close lexicon word means the same thing), never of a
real English word (WordNet knows it: "cap" stays "cap", not "cup"), and each is reported as an
`Inference` so the reply can say what was read.  Joined phrases ("pickup") are split when the
split is a lexicon phrase.
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Any

from nlrp_repl.domain import Inference
from nlrp_repl.lexicon.model import Lexicon
from nlrp_repl.nlu.mentions import per_index

_WORD = re.compile(r"[A-Za-z]+(?:-[A-Za-z]+)*")
_STRETCHED = re.compile(r"([a-z])\1{2,}")
"""A letter typed three times or more ("pleeease", "stoppp"): stretched for emphasis."""
FUNCTION_WORDS = frozenset(
    {
        "a", "an", "the", "and", "or", "but", "to", "of", "in", "on", "at", "by", "for", "with", "from", "into",
        "onto", "it", "its", "this", "that", "these", "those", "them", "they", "you", "your", "me", "my", "i", "we",
        "us", "our", "he", "she", "his", "her", "is", "are", "am", "be", "was", "were", "do", "does", "did", "have",
        "has", "had", "can", "could", "will", "would", "shall", "should", "may", "might", "must", "not", "no",
        "yes", "please", "then", "now", "so", "if", "as", "up", "down", "off", "out", "over", "under", "than",
        "too", "very", "where", "what", "which", "who", "whom", "whose", "when", "why", "how", "there", "here",
        "dont", "don't", "cant", "can't", "wont", "won't", "isnt", "isn't", "arent", "doesnt", "didnt", "shouldnt",
        "couldnt", "wouldnt", "im", "ive", "youre", "thats", "whats", "wheres", "lets", "okay", "ok", "hey", "hi",
        "hello", "thanks", "thank", "bye", "yeah", "yep", "nope", "some", "any", "all", "both", "each", "every",
        "none", "nothing", "something", "anything", "everything",
    }
)  # fmt: skip
"""Words never corrected: a slip is judged against content words, and these are no slips."""


def _distance(a: str, b: str, limit: int = 2) -> int:
    """Damerau-Levenshtein distance (adjacent transpositions count one); any distance over `limit` is limit + 1."""
    if abs(len(a) - len(b)) > limit:
        return limit + 1
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i] + [0] * len(b)
        for j, cb in enumerate(b, 1):
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        if min(cur) > limit and min(prev) > limit:
            return limit + 1  # no later row can come back under the limit
        prev2, prev = prev, cur
    return min(prev[-1], limit + 1)


@per_index
def _vocabulary(index: Any) -> dict[str, frozenset[str]]:
    """Every word of the lexicon's phrases, with what it means alone (or just itself, inside a phrase)."""
    vocab: dict[str, frozenset[str]] = {}
    for phrase in index:
        for word in phrase:
            if word.isalpha() and len(word) >= 3 and (len(phrase) == 1 or word not in vocab):
                alone = index.get((word,))
                vocab[word] = frozenset(f"{c}:{k}" for c, k in alone) if alone else frozenset({f"word:{word}"})
    return vocab


@per_index
def _by_initial(vocab: dict[str, frozenset[str]]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for w in vocab:
        out.setdefault(w[0], []).append(w)
    return out


@lru_cache(maxsize=8)
def _shorthands(pairs: tuple[str, ...]) -> dict[str, str]:
    return {a.strip().lower(): b.strip() for a, _, b in (p.partition("=") for p in pairs) if a.strip() and b.strip()}


@lru_cache(maxsize=8)
def _filler_words(fillers: tuple[str, ...]) -> frozenset[str]:
    return frozenset(w for f in fillers for w in f.split())


def _is_english(word: str) -> bool:
    from nlrp_repl.nlu.wordnet import wordnet

    return bool(wordnet().synsets(word))


def _closest(word: str, vocab: dict[str, frozenset[str]], verb_first: bool = False) -> str | None:
    """The one lexicon word the slip is for; `verb_first`: it opens the command, so an action word wins ties.

    Slips of the first letter are rare and checking for them costs a pass over the whole vocabulary:
    only words with the same first letter are candidates.
    """
    limit = 1 if len(word) <= 7 else 2
    best: list[tuple[int, str]] = []
    for known in _by_initial(vocab).get(word[0], ()):
        if abs(len(known) - len(word)) > limit:
            continue
        swapped = len(known) == 3 and known[1:] == word[2:0:-1]  # "mgu": the mug (same first letter, as all here)
        if len(word) == 3 and not (len(known) == 4 and known[:2] == word[:2]) and not swapped:
            continue  # a three-letter slip is a letter left out ("giv", "bal") or the last two swapped, else a guess
        d = _distance(word, known, limit)
        if d <= limit:
            best.append((d, known))
    if not best:
        return None
    top = min(d for d, _ in best)
    words = [w for d, w in best if d == top]
    swaps = [w for w in words if len(w) == len(word) and sorted(w) == sorted(word)]
    same_length = [w for w in words if len(w) == len(word)]
    words = swaps or same_length or words  # two letters swapped, then a slip of one key, then one missing
    if verb_first and len({vocab[w] for w in words}) > 1:
        words = [w for w in words if any(m.startswith("events:") for m in vocab[w])] or words
    meanings = {vocab[w] for w in words}
    return words[0] if len(meanings) == 1 else None


def _swapped_function_word(word: str) -> str | None:
    """The function word this is with two neighbouring letters swapped ("teh", "adn", "taht"), if one."""
    for i in range(len(word) - 1):
        swapped = word[:i] + word[i + 1] + word[i] + word[i + 2 :]
        if swapped != word and swapped in FUNCTION_WORDS:
            return swapped
    return None


_AXIS_BEFORE = re.compile(r"(?:plus|minus|positive|negative|along|in|the|[+-])\s*$", re.IGNORECASE)


def _axis(text: str, match: re.Match[str]) -> bool:
    """Whether a single letter x, y or z names an axis here ("along -y", "minus y", "in Y"), not text-speak."""
    return match.group(0).lower() in ("x", "y", "z") and bool(_AXIS_BEFORE.search(text[: match.start()]))


def correct(text: str, lexicon: Lexicon) -> tuple[str, tuple[Inference, ...]]:
    """The text with unambiguous slips corrected, and what was read as what."""
    vocab = _vocabulary(lexicon.index)
    fixes: list[Inference] = []
    short = _shorthands(lexicon.triggers.shorthand)
    fillers = _filler_words(lexicon.triggers.filler)
    first = next((m.start() for m in _WORD.finditer(text) if m.group(0).lower() not in fillers), -1)
    kept = _filler_words((*lexicon.triggers.negation, *lexicon.triggers.filler, *lexicon.triggers.not_objects))

    def fix(match: re.Match[str]) -> str:
        word = match.group(0)
        lower = word.lower()
        if text[match.end() : match.end() + 2] in ("'t", "’t"):
            return word  # "shouldn't", "mustn't": the word before the apostrophe is no slip
        if lower in short and not _axis(text, match):
            fixes.append(Inference(word, short[lower], "spelling"))
            return short[lower]
        if _STRETCHED.search(lower):  # "pleeease", "stoppp": a word we know with one letter of the run, or two
            one, two = _STRETCHED.sub(r"\1", lower), _STRETCHED.sub(r"\1\1", lower)
            starts = {phrase[0] for phrase in lexicon.index}  # "go" of "go home"
            known = [w for w in (one, two) if w in vocab or w in FUNCTION_WORDS or w in short or w in starts]
            squeezed = next(iter(known), None) or next((w for w in (two, one) if _is_english(w)), None)  # "cooool"
            if squeezed is not None:
                fixes.append(Inference(word, short.get(squeezed, squeezed), "spelling"))
                return short.get(squeezed, squeezed)
        if "-" in lower:
            joined = tuple(lower.split("-"))
            return " ".join(joined) if joined in lexicon.index else word  # "pick-up"
        if lower in vocab or lower in FUNCTION_WORDS or len(lower) < 3 or (lower,) in lexicon.index or lower in kept:
            return word  # a trigger word is meant as written: "without" is no "with out", "boop" no "book"
        for cut in range(2, len(lower) - 1):  # "pickup" -> "pick up"; "putthe" -> "put the"
            glued = lower[:cut] in vocab and lower[cut:] in FUNCTION_WORDS and not _is_english(lower)
            if (lower[:cut], lower[cut:]) in lexicon.index or glued:
                fixes.append(Inference(word, f"{lower[:cut]} {lower[cut:]}", "spelling"))
                return f"{lower[:cut]} {lower[cut:]}"
        if _is_english(lower):
            return word  # a word of English is meant as written (a WordNet look-up is cheaper than the search)
        found = _swapped_function_word(lower) or _closest(lower, vocab, verb_first=match.start() == first)
        if found is None or found == lower:
            return word
        fixes.append(Inference(word, found, "spelling"))
        return found

    return _WORD.sub(fix, text), tuple(fixes)
