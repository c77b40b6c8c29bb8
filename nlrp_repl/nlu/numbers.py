"""Numbers as people type and say them: "30", "-90", "1.5", "thirty", "a quarter", "half a", "one point five"."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from nlrp_repl.numberwords import FRACTIONS, ORDINALS, SCALES, TENS, UNITS

NEGATIVE = {"minus", "negative", "-", "−", "–"}
POSITIVE = {"plus", "positive", "+"}
_DIGITS = re.compile(r"^([+\-−]?)(\d+(?:,\d{3})*(?:\.\d+)?|\d*\.\d+|\d+,\d+)(e[+\-]?\d+)?$")
_NUMBERISH = re.compile(r"^[+\-−]?(?:\d|\.\d)|^(?:nan|inf|infinity|infinite|∞)$|^(?:pi|π)/")
LARGEST = 1e6
"""No amount a person gives the arm is this large in any unit; larger ones are refused, not read."""
_FRACTION = re.compile(r"^(\d+)/(\d+)$")
_PI_FRACTION = re.compile(r"^(?:pi|π)/(\d+(?:\.\d+)?)$")
_ORDINAL = re.compile(r"^(\d+)(?:st|nd|rd|th)$")
_UNICODE_FRACTIONS = {"½": 0.5, "¼": 0.25, "¾": 0.75, "⅓": 1 / 3}


def _digits(token: str) -> float | None:
    m = _DIGITS.match(token)
    if m:
        body = m.group(2)
        if re.fullmatch(r"\d+,\d{1,2}", body):  # European decimal comma: "1,5"
            body = body.replace(",", ".")
        value = float(body.replace(",", "") + (m.group(3) or ""))
        return -value if m.group(1) in ("-", "−") else value
    m = _FRACTION.match(token)
    if m and int(m.group(2)):
        return int(m.group(1)) / int(m.group(2))
    m = _PI_FRACTION.match(token)
    if m and float(m.group(1)):
        return math.pi / float(m.group(1))
    return _UNICODE_FRACTIONS.get(token)


def _cardinal(tokens: Sequence[str], i: int) -> tuple[float, int] | None:
    """Spelled-out whole numbers: "thirty", "twenty-five", "one hundred and twenty"."""
    total, current, j, last = 0, 0, i, ""
    while j < len(tokens):
        t = tokens[j]
        following = tokens[j + 1] if j + 1 < len(tokens) else ""
        if t in UNITS and (last in ("", "scale") or (last == "ten" and 0 < UNITS[t] < 10)):
            current, last = current + UNITS[t], "unit"
        elif t in TENS and last in ("", "scale"):
            current, last = current + TENS[t], "ten"
        elif t in SCALES and last in ("unit", "ten"):
            if t == "hundred":
                current *= 100
            else:
                total, current = total + current * 1000, 0
            last = "scale"
        elif (t == "-" and last == "ten" and following in UNITS) or (
            t == "and" and last == "scale" and (following in UNITS or following in TENS)
        ):
            j += 1
            continue
        else:
            break
        j += 1
    if not last:
        return None
    return float(total + current), j - i


def parse_number(tokens: Sequence[str], i: int) -> tuple[float, int] | None:
    """The number starting at tokens[i] (lower-case token texts) and how many tokens it spans, or None."""
    n = len(tokens)
    if i >= n:
        return None
    j, sign = i, 1.0
    if tokens[j] in NEGATIVE or tokens[j] in POSITIVE:
        if j + 1 >= n:
            return None
        sign = -1.0 if tokens[j] in NEGATIVE else 1.0
        j += 1
    value: float | None = None
    t = tokens[j]
    digits = _digits(t)
    if digits is not None:
        value, j = digits, j + 1
    elif t in ("a", "an") and j + 1 < n and tokens[j + 1] in FRACTIONS and _a_fraction(tokens, j + 1):
        value, j = FRACTIONS[tokens[j + 1]], j + 2  # "a quarter", "a half", "an eighth of a turn"
    elif t in ("a", "an") and j + 1 < n and tokens[j + 1] in SCALES:  # "a hundred and twenty"
        card = _cardinal(["one", *tokens[j + 1 :]], 0)
        assert card is not None
        value, j = card[0], j + card[1]
    elif (t in ("a", "an", "one") and j + 1 < n and tokens[j + 1] == "and") or t in ("a", "an"):
        value, j = 1.0, j + 1
    elif t in ("pi", "π"):  # "pi over 2 radians", "pi/4"
        value, j = math.pi, j + 1
        if j + 1 < n and tokens[j] in ("over", "/") and _digits(tokens[j + 1]):
            value, j = value / (_digits(tokens[j + 1]) or 1.0), j + 2
    elif t == "point" and j + 1 < n and _decimals(tokens, j + 1)[0]:  # "point five metres": 0.5
        decimals, j = _decimals(tokens, j + 1)
        value = float(f"0.{decimals}")
    elif t in ("quarter", "third") and j + 1 < n and tokens[j + 1] in ("turn", "turns"):
        value, j = FRACTIONS[t], j + 1  # "turn the hand quarter turn": the article dropped
    elif t == "half":
        value, j = 0.5, j + 1
        if j < n and tokens[j] in ("a", "an", "of"):  # "half a metre"
            j += 1
            if j < n and tokens[j] in ("a", "an"):  # "half of a turn"
                j += 1
    else:
        card = _cardinal(tokens, j)
        if card is None:
            return None
        value, j = card[0], j + card[1]
        if j < n and tokens[j] in FRACTIONS and tokens[j] not in ("half", "quarter", "third"):
            value, j = value * FRACTIONS[tokens[j]], j + 1  # "three quarters"
        elif j + 1 < n and tokens[j] == "point":  # "one point five"
            decimals, k = _decimals(tokens, j + 1)
            if decimals:
                value, j = float(f"{int(value)}.{decimals}"), k
    # "and a half", "and a quarter"
    if j + 2 < n and tokens[j] == "and" and tokens[j + 1] in ("a", "an") and tokens[j + 2] in FRACTIONS:
        value += FRACTIONS[tokens[j + 2]]
        j += 3
    # "a quarter of a turn"
    if j + 1 < n and tokens[j] == "of" and tokens[j + 1] in ("a", "an") and value < 1:
        j += 2
    return sign * value, j - i


def _decimals(tokens: Sequence[str], k: int) -> tuple[str, int]:
    """The digits said after "point" from token k ("five", "two five", "25"), and where they end."""
    decimals = ""
    while k < len(tokens) and ((tokens[k] in UNITS and UNITS[tokens[k]] < 10) or tokens[k].isdigit()):
        decimals += str(UNITS[tokens[k]]) if tokens[k] in UNITS else tokens[k]
        k += 1
    return decimals, k


def _a_fraction(tokens: Sequence[str], j: int) -> bool:
    """Whether a fraction word that is also an ordinal is a fraction here: "a fifth of a turn", not "a fifth block"."""
    return tokens[j] not in ORDINALS or (j + 1 < len(tokens) and tokens[j + 1] == "of")


def unreadable(token: str) -> str | None:
    """Why a token that looks like a number cannot be taken as one ("0x10", "1/0", "nan", 400 digits), else None."""
    if not _NUMBERISH.match(token) or _ORDINAL.match(token):
        return None
    value = _digits(token)
    if value is None:
        return f"'{token}' is not a number I can read: give digits (30, 2.5, 1e-2) or words (thirty)"
    if not math.isfinite(value) or abs(value) > LARGEST:
        return f"'{token[:20]}{'…' if len(token) > 20 else ''}' is too large to be an amount for the arm"
    return None


def parse_ordinal(token: str) -> int | None:
    """1 for "first" or "1st", ... (None if the token is no ordinal)."""
    if token in ORDINALS:
        return ORDINALS[token]
    m = _ORDINAL.match(token)
    return int(m.group(1)) if m else None
