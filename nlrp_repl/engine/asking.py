"""Questions answered from what the cameras see and the world facts ("what do you see?"); nothing moves."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from nlrp_repl.domain import SDC, Reply
from nlrp_repl.errors import Unreachable
from nlrp_repl.lexicon import Lexicon


def answer_question(reply: Reply, lexicon: Lexicon, robot: Any, eyes: Any) -> Reply:
    """The reply to a parsed question (status "answered"); looking may move the arm, so the world goes back."""
    from nlrp_repl.answers import answer

    question = reply.parse.question
    assert question is not None
    checkpoint = robot.checkpoint()  # first: looking may move the arm, and the world goes back as it was

    def can_reach(name: str) -> str | None:
        try:
            robot.plan(SDC("Grab", "task", object=name))
        except Unreachable as exc:
            return str(exc)
        return None

    scene = robot.scene
    table = {"center": scene.table_center_xy, "half_extents": (scene.table_size[0] / 2, scene.table_size[1] / 2)}
    try:
        seen = eyes.candidates(lexicon) if question.topic not in ("chat", "abilities") else []
        text = answer(question, lexicon, seen, robot.world(), eyes.kind_of, can_reach, table)
    finally:
        robot.restore(checkpoint)
        robot.sim.forget(checkpoint.state_id)
    return replace(reply, status="answered", reason=None, answer=text, world=robot.world())
