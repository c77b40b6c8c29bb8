"""The one exception root of nlrp and its children; every message names the bad value and the valid ones."""

from __future__ import annotations

from collections.abc import Iterable


def listing(values: Iterable[str], limit: int = 12) -> str:
    """Format valid choices for a message: 'a, b, c' (the first `limit`, then a count)."""
    items = sorted(set(values), key=str.lower)
    if len(items) <= limit:
        return ", ".join(items)
    return ", ".join(items[:limit]) + f" (and {len(items) - limit} more)"


def with_article(phrase: str) -> str:
    """The phrase after "a" or "an", as it is said: "a blue cup", "an orange block"."""
    return f"an {phrase}" if phrase[:1].lower() in "aeiou" else f"a {phrase}"


class NlrpError(Exception):
    """Anything nlrp refuses or cannot do, said in the user's words."""


class UsageError(NlrpError):
    """A bad command-line or console argument."""


class LexiconError(NlrpError):
    """A lexicon file is malformed, or a teach/forget request is not valid."""


class SceneError(NlrpError):
    """A scene file is malformed or names something that does not exist."""


class Unreachable(NlrpError):
    """A motion the controller refuses before anything moves."""


class SpeechError(NlrpError):
    """Audio that cannot be captured or recognised."""
