"""Issue 15's figures: blocks into bowls, stacks of two and three, the drawer — oracle, then net perception."""

from __future__ import annotations

from benchmarks.robot import worlds


def run() -> list[tuple[str, str]]:
    """Each world's outcomes over 10 jittered seeds, with each backend the segmenter can serve."""
    import json

    from nlrp_repl.perception.segmenters import MODEL

    rows = worlds("oracle")
    classes = json.loads(MODEL.with_suffix(".json").read_text()).get("classes", [])
    if {"Block", "Bowl", "Drawer"} <= set(classes):
        rows += worlds("net")
    else:
        rows.append(("net perception", f"not measured: the shipped segmenter's classes are {', '.join(classes)}"))
    return rows
