"""Pronunciations for words the CMU dictionary lacks: compounds, British spellings, then letter rules.

The letter-to-sound rules are rough (a few dozen graphemes to ARPAbet phones); a word that gets
its pronunciation from them is recognised less reliably, and the recogniser says so.
"""

from __future__ import annotations

import re
from collections.abc import Callable

RULES = [
    ("tch", "CH"),
    ("sch", "S K"),
    ("ch", "CH"),
    ("sh", "SH"),
    ("th", "TH"),
    ("ph", "F"),
    ("ck", "K"),
    ("nk", "NG K"),
    ("ng", "NG"),
    ("qu", "K W"),
    ("wh", "W"),
    ("oo", "UW"),
    ("ee", "IY"),
    ("ea", "IY"),
    ("ai", "EY"),
    ("ay", "EY"),
    ("oa", "OW"),
    ("ou", "AW"),
    ("ow", "OW"),
    ("oi", "OY"),
    ("oy", "OY"),
    ("au", "AO"),
    ("aw", "AO"),
    ("er", "ER"),
    ("ir", "ER"),
    ("ur", "ER"),
    ("ar", "AA R"),
    ("or", "AO R"),
    ("a", "AE"),
    ("e", "EH"),
    ("i", "IH"),
    ("o", "AA"),
    ("u", "AH"),
    ("b", "B"),
    ("c", "K"),
    ("d", "D"),
    ("f", "F"),
    ("g", "G"),
    ("h", "HH"),
    ("j", "JH"),
    ("k", "K"),
    ("l", "L"),
    ("m", "M"),
    ("n", "N"),
    ("p", "P"),
    ("r", "R"),
    ("s", "S"),
    ("t", "T"),
    ("v", "V"),
    ("w", "W"),
    ("x", "K S"),
    ("z", "Z"),
]
BRITISH = [("tre", "ter"), ("tres", "ters"), ("our", "or"), ("ise", "ize"), ("yse", "yze"), ("ogue", "og")]


def letter_rules(word: str) -> str:
    """ARPAbet phones for a word by rough letter-to-sound rules (a silent final e is dropped)."""
    w = re.sub(r"[^a-z]", "", word.lower())
    if len(w) > 2 and w.endswith("e") and not w.endswith("ee"):
        w = w[:-1]
    phones: list[str] = []
    i = 0
    while i < len(w):
        if w[i] == "y":
            phones.append("Y" if i == 0 else "IY")
            i += 1
            continue
        for graph, phone in RULES:
            if w.startswith(graph, i):
                phones.append(phone)
                i += len(graph)
                break
        else:
            i += 1
    return " ".join(phones)


def pronounce(word: str, lookup: Callable[[str], str | None]) -> tuple[str, str]:
    """(phones, how): from the dictionary, a British spelling, two dictionary words, or letter rules."""
    found = lookup(word)
    if found:
        return found, "dictionary"
    for british, american in BRITISH:
        if british in word:
            found = lookup(word.replace(british, american))
            if found:
                return found, "dictionary (American spelling)"
    for cut in range(3, len(word) - 2):
        left, right = lookup(word[:cut]), lookup(word[cut:])
        if left and right:
            return f"{left} {right}", "two dictionary words"
    return letter_rules(word), "letter rules (rough)"
