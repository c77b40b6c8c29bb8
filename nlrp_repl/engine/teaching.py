"""Teaching sentences applied: "yank means grab", a procedure "tidy means A then B", "forget yank"."""

from __future__ import annotations

from dataclasses import replace

from nlrp_repl.domain import Reply, Status, Taught
from nlrp_repl.errors import NlrpError
from nlrp_repl.lexicon import LearnedOverlay, Lexicon
from nlrp_repl.lexicon.procedures import describe, teach_procedure
from nlrp_repl.lexicon.teach import forget, teach
from nlrp_repl.nlu import Understanding


def apply_teaching(
    overlay: LearnedOverlay, lexicon: Lexicon, text: str, understanding: Understanding
) -> tuple[Reply, Lexicon | None, str | None]:
    """The reply to a teaching sentence, saved in the overlay at once.

    Also the new lexicon (None when nothing was learned: the reply says why, as "not_understood")
    and the word that may now be spoken (None after forgetting).
    """
    result = understanding.result
    assert result.taught is not None
    try:
        if understanding.forget is not None:
            taught, learned = forget(overlay, lexicon, understanding.forget)
        elif result.taught.steps:
            taught, learned = teach_procedure(overlay, lexicon, result.taught.word, result.taught.steps, text.strip())
        else:
            assert result.taught.meaning is not None
            taught, learned = teach(overlay, lexicon, result.taught.word, result.taught.meaning, text.strip())
    except NlrpError as exc:
        bad = replace(result, kind="not_understood", taught=None, reason=str(exc))
        return Reply(text, bad, "not_understood", str(exc)), None, None
    status: Status = "forgotten" if understanding.forget is not None else "taught"
    reply = Reply(text, replace(result, taught=taught), status, changes=(saved_note(taught),))
    return reply, learned, taught.word if _meaning(taught) else None


def saved_note(taught: Taught) -> str:
    """What a teaching saved, in one line ("yank → Grab, saved", "forgot 'yank', saved")."""
    meaning = _meaning(taught)
    return taught.note or (f"{taught.word} → {meaning}, saved" if meaning else f"forgot '{taught.word}', saved")


def _meaning(taught: Taught) -> str | None:
    return describe(taught.steps) if taught.steps else taught.meaning
