"""Rich renderables for what the engine returns: the parse tree, the SDC table, results, explanations."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text
from rich.tree import Tree

from nlrp_repl.domain import SDC, ParseResult, Step, TreeToken
from nlrp_repl.speech.recognizer import Heard

CATEGORY_STYLE = {
    "events": "bold magenta",
    "objects": "bold cyan",
    "directions": "bold green",
    "relations": "green",
    "units": "yellow",
    "number": "yellow",
    "vague": "yellow",
    "trigger": "dim",
}
STATUS_STYLE = {
    "done": "bold green",
    "taught": "bold green",
    "forgotten": "bold green",
    "parsed": "green",
    "refused": "bold red",
    "failed": "bold red",
    "not_understood": "bold yellow",
    "stopped": "bold yellow",
    "asked": "bold cyan",
    "answered": "bold cyan",
    "moving": "cyan",
}


def _label(tok: TreeToken) -> Text:
    text = Text(tok.text, style=CATEGORY_STYLE.get((tok.category or "").split(":")[0], ""))
    text.append(f"  {tok.pos} {tok.dep}", style="dim")
    if tok.category:
        text.append(f"  [{tok.category}]", style=CATEGORY_STYLE.get(tok.category.split(":")[0], ""))
    return text


def parse_tree(tokens: Sequence[TreeToken]) -> RenderableType:
    """The dependency tree, rooted at the main verb; recognised words are coloured by category."""
    if not tokens:
        return Text("(no parse)", style="dim")
    children: dict[int, list[TreeToken]] = {}
    roots = []
    for tok in tokens:
        if tok.head == tok.i:
            roots.append(tok)
        else:
            children.setdefault(tok.head, []).append(tok)

    def grow(node: Tree, tok: TreeToken) -> None:
        for child in children.get(tok.i, []):
            grow(node.add(_label(child)), child)

    if len(roots) == 1:
        tree = Tree(_label(roots[0]), guide_style="dim")
        grow(tree, roots[0])
        return tree
    tree = Tree(Text("(sentences)", style="dim"), guide_style="dim")
    for root in roots:
        grow(tree.add(_label(root)), root)
    return tree


def _cell(value: str | None, text: str | None, default: bool = False) -> Text:
    if value is None:
        return Text("—", style="dim")
    out = Text(value, style="bold")
    if text:
        out.append(f"\n“{text}”", style="dim")
    elif default:
        out.append("\n(default)", style="dim")
    return out


def sdc_table(clauses: Sequence[SDC]) -> Table:
    """The SDCs as a table: E / O / PL / PA with the canonical value, the words, and the level."""
    table = Table(title="Spatial Description Clauses", title_justify="left", expand=False)
    for name in ("#", "level", "E event", "O object", "PL place", "PA path"):
        table.add_column(name, overflow="fold")
    for n, c in enumerate(clauses, 1):
        obj = (
            c.object + (f" (joint {c.joint})" if c.joint and c.object and "Joint" not in c.object else "")
            if c.object
            else None
        )
        if obj and c.attributes:
            obj += f" [{', '.join(a.replace(':', ' ') for a in c.attributes)}]"
        place = f"{c.relation} {c.place}" if c.relation and c.place else c.place
        path = str(c.path) if c.path else None
        event = _cell(c.event, None)
        if c.origin is not None:
            event.append(f"\n(from {c.origin})", style="dim")  # a step of a taught procedure
        table.add_row(
            str(n),
            c.level,
            event,
            _cell(obj, c.object_text),
            _cell(place, c.place_text),
            _cell(path, c.path_text, "path" in c.defaults),
        )
    return table


def explanation(steps: Sequence[Step]) -> Table:
    """The rules that fired, word by word (`:explain`)."""
    table = Table(title="How it was understood", title_justify="left", show_lines=False)
    table.add_column("words", style="bold")
    table.add_column("role")
    table.add_column("rule", overflow="fold")
    for s in steps:
        table.add_row(s.words or "—", s.role, s.rule)
    return table


def parse_result(result: ParseResult, tree: bool = True) -> RenderableType:
    """A ParseResult the way `nlrp parse` and the console show it."""
    parts: list[RenderableType] = [Text(result.text, style="bold")]
    if tree and result.tree:
        parts.append(parse_tree(result.tree))
    for i in result.inferred:
        how = {
            "spelling": "a typing slip",
            "noun": "a thing here, not a verb",
            "ellipsis": "the kind named before",
            "order": "in English word order",
        }.get(i.via, "same sense in WordNet")
        parts.append(Text(f"read '{i.word}' as '{i.meaning}' ({how})", style="dim"))
    if result.kind == "command":
        parts.append(sdc_table(result.clauses))
        if result.reason:
            parts.append(Text(result.reason, style="yellow"))  # a dropped prohibition
    elif result.kind == "teach" and result.taught:
        t = result.taught
        meaning = " then ".join(t.steps) if t.steps else t.meaning or "(forget)"
        parts.append(Text(f"teach: '{t.word}' → {meaning} ({t.category})", style="bold green"))
    elif result.kind == "question" and result.question is not None:
        parts.append(Text(f"question about {result.question.topic}: answered, nothing moves", style="bold cyan"))
    elif result.kind == "negated":
        parts.append(Text(f"not done: {result.reason}", style="bold yellow"))
    else:
        parts.append(Text(f"not understood: {result.reason}", style="bold yellow"))
    return Group(*parts)


def heard(h: Heard) -> Text:
    """What speech recognition heard, and how sure it is."""
    out = Text("heard: ", style="bold")
    out.append(h.text or "(nothing)", style="green" if h.certain else "yellow")
    note = "command grammar" if h.certain else "general language model: less certain"
    out.append(f"   [{note}, confidence {h.confidence:.2f}]", style="dim")
    return out


class LevelMeter:
    """A one-line microphone level bar, redrawn in place while listening."""

    WIDTH = 30
    FULL_RMS = 4000.0

    def __init__(self, file: Any) -> None:
        self.file = file

    def show(self, rms: float) -> None:
        """Redraw the bar for one block's RMS level (16-bit units)."""
        n = min(self.WIDTH, int(self.WIDTH * rms / self.FULL_RMS))
        self.file.write(f"\r  level [{'#' * n}{' ' * (self.WIDTH - n)}]")
        self.file.flush()

    def done(self) -> None:
        """Clear the bar's line."""
        self.file.write("\r" + " " * (self.WIDTH + 12) + "\r")
        self.file.flush()


def toolbar_line(scene: str, world: Mapping[str, Any] | None, motion: str, last: str) -> str:
    """The console's bottom line: scene, what the hand holds, gripper, motion state, last result."""
    holding = (world["holding"] or "nothing") if world else "nothing"
    opening = world["gripper_opening_m"] if world else None
    gripper = "open" if opening is None or opening > 0.07 else "closed" if opening < 0.01 else "part open"
    return f" scene: {scene} │ holding: {holding} │ gripper: {gripper} │ {motion} │ last: {last}"


def status_line(status: str, reason: str | None, changes: Sequence[str], answer: str | None = None) -> Text:
    """One line for a Reply's outcome: done (what changed), refused (why), answered (the answer), taught ..."""
    text = Text(status.replace("_", " "), style=STATUS_STYLE.get(status, "bold"))
    detail = answer or ("; ".join(changes) if changes else (reason or ""))
    if detail:
        text.append(f": {detail}")
    return text


def half_block(rgb: np.ndarray, width: int = 60) -> Text:
    """A small in-terminal picture: each character shows two pixels (upper half block, fg over bg)."""
    h, w, _ = rgb.shape
    cols = max(8, min(width, w))
    rows = max(2, int(h / w * cols / 2) * 2)
    ys = (np.arange(rows) * h / rows).astype(int)
    xs = (np.arange(cols) * w / cols).astype(int)
    small = rgb[ys][:, xs]
    text = Text()
    for r in range(0, rows, 2):
        for c in range(cols):
            top, bottom = small[r, c], small[r + 1, c]
            text.append("▀", style=f"rgb({top[0]},{top[1]},{top[2]}) on rgb({bottom[0]},{bottom[1]},{bottom[2]})")
        text.append("\n")
    return text


def reply_outcome(
    status: str,
    reason: str | None,
    changes: Sequence[str],
    snapshots: Sequence[str],
    sim_time_s: float,
    answer: str | None = None,
) -> RenderableType:
    """The outcome of a command: the status line, and the snapshot files written."""
    parts: list[RenderableType] = [status_line(status, reason, changes, answer)]
    if sim_time_s:
        parts[0].append(f"  ({sim_time_s:.1f} s simulated)", style="dim")  # type: ignore[union-attr]
    for path in snapshots:
        parts.append(Text(f"  snapshot: {path}", style="dim"))
    return Group(*parts)


def command_result(lines: Sequence[str], header: Sequence[str], rows: Sequence[Sequence[str]]) -> RenderableType:
    """What a `:` command printed: lines, then a table if it has one."""
    parts: list[RenderableType] = [Text(line) for line in lines]
    if rows:
        table = Table(*header, show_lines=False)
        for row in rows:
            table.add_row(*row)
        parts.append(table)
    return Group(*parts)
