"""The console's `:` commands: a registry that writes its own help, owned by a session's console state.

Handlers return data (`CommandResult`), never print: the shell renders it.
"""

from __future__ import annotations

import shlex
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nlrp_repl.errors import UsageError, listing


@dataclass(frozen=True)
class CommandResult:
    """What a `:` command produced: lines of text, an optional table, and whether to quit."""

    lines: tuple[str, ...] = ()
    table: tuple[tuple[str, ...], ...] = ()
    header: tuple[str, ...] = ()
    quit: bool = False
    data: Any = None
    """Anything the shell may render specially (an explanation, a replay report ...)."""


@dataclass(frozen=True)
class Command:
    """One registered `:` command."""

    name: str
    usage: str
    help: str
    handler: Callable[[list[str]], CommandResult]
    min_args: int = 0
    max_args: int | None = 0


@dataclass
class Settings:
    """Console switches that commands change and the shell reads."""

    tree: bool = True
    preview: bool = False
    editing_mode: str = "emacs"
    write_root: Path | None = None
    """Where commands may write files (replay: a temporary or given folder); None: wherever the user says."""

    def output_path(self, arg: str | None, default: str) -> Path:
        """The file a command writes: as given, or — with a `write_root` — only inside that folder.

        UsageError when a path names a place outside it (absolute, `~`, or `..` out of it): a
        transcript someone sent cannot make replay write anywhere else.
        """
        if self.write_root is None:
            return parse_path(arg) if arg else Path(default)
        name = arg or default
        root = self.write_root.resolve()
        path = (root / name).resolve()
        if Path(name).is_absolute() or name.startswith("~") or not path.is_relative_to(root):
            raise UsageError(
                f"'{name}' is outside {root}, where files are written now (replay writes nowhere else);"
                " give a plain file name such as 'tree.svg'"
            )
        path.parent.mkdir(parents=True, exist_ok=True)
        return path


@dataclass
class Registry:
    """The `:` commands of one console; `:help` is generated from it."""

    commands: dict[str, Command] = field(default_factory=dict)

    def add(
        self, name: str, usage: str, help: str, min_args: int = 0, max_args: int | None = 0
    ) -> Callable[[Callable[[list[str]], CommandResult]], Callable[[list[str]], CommandResult]]:
        """Register a handler (used as a decorator)."""

        def register(handler: Callable[[list[str]], CommandResult]) -> Callable[[list[str]], CommandResult]:
            self.commands[name] = Command(name, usage, help, handler, min_args, max_args)
            return handler

        return register

    def names(self) -> list[str]:
        """Every command as typed, with its colon."""
        return [f":{n}" for n in self.commands]

    def run(self, line: str) -> CommandResult:
        """Run one `:` line; UsageError names the bad command or arguments and the valid ones."""
        try:
            words = shlex.split(line.strip()[1:])
        except ValueError as exc:
            raise UsageError(f"cannot read {line.strip()!r}: {exc}") from None
        if not words:
            raise UsageError(f"a command name must follow ':'; commands: {listing(self.names(), 40)}")
        name, args = words[0].lower(), words[1:]
        command = self.commands.get(name)
        if command is None:
            raise UsageError(f"unknown command ':{name}'; commands: {listing(self.names(), 40)}")
        if len(args) < command.min_args or (command.max_args is not None and len(args) > command.max_args):
            raise UsageError(f"usage: {command.usage}")
        return command.handler(args)

    def help(self) -> CommandResult:
        """The help table, from the registry itself."""
        rows = tuple((c.usage, c.help) for c in self.commands.values())
        return CommandResult(
            lines=("Type a command in English (e.g. 'pick up the teddy bear'), or one of these:",),
            header=("command", "what it does"),
            table=rows,
        )


def on_off(args: list[str], what: str) -> bool:
    """Read 'on' or 'off' (UsageError otherwise)."""
    value = args[0].lower()
    if value not in ("on", "off"):
        raise UsageError(f"{what} takes 'on' or 'off', not '{args[0]}'")
    return value == "on"


def parse_path(arg: str) -> Path:
    """A user-given path, with ~ expanded."""
    return Path(arg).expanduser()


def listed_categories() -> tuple[str, ...]:
    """What `:lexicon` and `nlrp lexicon list` list: the lexicon's categories and the taught procedures."""
    from nlrp_repl.lexicon import CATEGORIES
    from nlrp_repl.lexicon.model import PROCEDURES

    return (*CATEGORIES, PROCEDURES)


def category_entries(lexicon: Any, category: str) -> list[tuple[str, str, str]]:
    """One category's entries as (category.KEY, its words, how it was taught); UsageError names the valid ones."""
    from nlrp_repl.lexicon.procedures import category_rows

    listed = listed_categories()
    if category not in listed:
        raise UsageError(f"unknown category '{category}'; valid: {', '.join(listed)}")
    return [(f"{category}.{key}", words, taught) for key, words, taught in category_rows(lexicon, category)]


def suggestion(word: str, lexicon: Any) -> tuple[str, list[str]]:
    """WordNet's synonyms of a word not yet known, as one line ("yank: yankee, northerner"), and the words."""
    from nlrp_repl.nlu.wordnet import suggest

    key, words = suggest(word, lexicon)
    what = f" ({key})" if key else ""
    found = ", ".join(words) if words else "no WordNet synonyms that are not already known"
    return f"{word}{what}: {found}", list(words)


def core_commands(session: Any, settings: Settings) -> Registry:
    """The registry of a session's console, with every command that needs only the engine."""
    reg = Registry()
    _word_commands(reg, session)
    _world_commands(reg, session, settings)
    _view_commands(reg, session, settings)
    return reg


def _word_commands(reg: Registry, session: Any) -> None:
    """:help, and the words: :lexicon, :teach, :forget, :suggest."""

    @reg.add("help", ":help", "this list")
    def _help(args: list[str]) -> CommandResult:
        return reg.help()

    listed = listed_categories()

    @reg.add("lexicon", ":lexicon [CATEGORY]", f"the words the console knows ({', '.join(listed)})", 0, 1)
    def _lexicon(args: list[str]) -> CommandResult:
        rows = []
        for c in args or list(listed):
            for entry, words, taught in category_entries(session.lexicon, c):
                rows.append((entry, words + (f" ({taught})" if taught else "")))
        return CommandResult(header=("entry", "words"), table=tuple(rows))

    @reg.add(
        "teach", ":teach WORD MEANING", "teach a word the meaning of a known one (like 'yank means grab')", 2, None
    )
    def _teach(args: list[str]) -> CommandResult:
        return CommandResult(data=session.teach(args))

    @reg.add("forget", ":forget WORD", "forget a taught word", 1, None)
    def _forget(args: list[str]) -> CommandResult:
        return CommandResult(data=session.teach(args, forgetting=True))

    @reg.add("suggest", ":suggest WORD", "WordNet synonyms of a word or category not yet known", 1, 1)
    def _suggest(args: list[str]) -> CommandResult:
        line, words = suggestion(args[0], session.lexicon)
        hint = f"; teach one with ':teach {words[0]} {args[0]}'" if words else ""
        return CommandResult(lines=(f"{line}{hint}",))


def _world_commands(reg: Registry, session: Any, settings: Settings) -> None:
    """The world: :scene, :objects, :perception, :reset, :undo, :snapshot."""

    @reg.add("scene", ":scene [NAME]", "list the scenes, or load one", 0, 1)
    def _scene(args: list[str]) -> CommandResult:
        from nlrp_repl.scene import descriptions

        if not args:
            current = session.workspace.scene_name
            listed = tuple(
                f"{'*' if name == current else ' '} {name:10} {text}" for name, text in descriptions().items()
            )
            return CommandResult(lines=(f"scene: {current}; available (load one with :scene NAME):", *listed))
        session.workspace.load_scene(args[0])
        return CommandResult(lines=(f"loaded scene '{args[0]}'",))

    @reg.add("objects", ":objects [bird|hand]", "what perception sees (class, position, size, confidence)", 0, 1)
    def _objects(args: list[str]) -> CommandResult:
        camera = args[0] if args else "bird"
        cameras = list(session.robot.scene.cameras)
        if camera not in cameras:
            raise UsageError(f"no camera '{camera}'; cameras: {', '.join(cameras)}")
        seen = session.workspace.look(camera)
        rows = tuple(
            (
                d.key,
                " ".join(f"{v:+.3f}" for v in d.center),
                f"{d.narrow_m * 100:.1f} × {d.wide_m * 100:.1f} × {d.top_m * 100:.1f}",
                f"{d.confidence:.2f}",
                d.problem or "yes",
            )
            for d in sorted(seen.detections, key=lambda d: d.key)
        )
        note = f"{session.workspace.perception_name} perception, {camera} camera, {seen.seconds * 1000:.0f} ms"
        header = ("object", "centre x y z [m]", "size [cm]", "confidence", "graspable")
        return CommandResult(lines=(note,) if rows else (note, "nothing I know is in view"), header=header, table=rows)

    @reg.add("perception", ":perception [net|oracle]", "show or choose how objects are found in the images", 0, 1)
    def _perception(args: list[str]) -> CommandResult:
        if args:
            session.workspace.set_perception(args[0].lower())
        name = session.workspace.perception_name
        return CommandResult(
            lines=(f"perception: {name} (net = the trained network, oracle = the simulator's segmentation)",)
        )

    @reg.add("reset", ":reset", "put the world back as the scene started")
    def _reset(args: list[str]) -> CommandResult:
        session.reset()
        return CommandResult(lines=("the world is as the scene started",))

    @reg.add("undo", ":undo", "restore the world before the last command that moved something")
    def _undo(args: list[str]) -> CommandResult:
        return CommandResult(lines=("undone",) if session.undo() else ("nothing to undo",))

    @reg.add("snapshot", ":snapshot", "write camera snapshots now")
    def _snapshot(args: list[str]) -> CommandResult:
        directory = settings.output_path("snapshots", "snapshots") if settings.write_root is not None else None
        return CommandResult(lines=tuple(f"snapshot: {p}" for p in session.take_snapshots(directory)))


def _view_commands(reg: Registry, session: Any, settings: Settings) -> None:
    """What the console shows: :preview, :tree, :set, :svg, :explain; and :quit."""

    @reg.add("preview", ":preview on|off", "show a small picture of the bird's-eye view after each command", 1, 1)
    def _preview(args: list[str]) -> CommandResult:
        settings.preview = on_off(args, ":preview")
        return CommandResult(lines=(f"preview {'on' if settings.preview else 'off'}",))

    @reg.add("tree", ":tree on|off", "show or hide the dependency tree", 1, 1)
    def _tree(args: list[str]) -> CommandResult:
        settings.tree = on_off(args, ":tree")
        return CommandResult(lines=(f"tree {'on' if settings.tree else 'off'}",))

    @reg.add("set", ":set emacs|vi", "the line-editing mode", 1, 1)
    def _set(args: list[str]) -> CommandResult:
        mode = args[0].lower()
        if mode not in ("emacs", "vi"):
            raise UsageError(f"editing mode '{args[0]}' is not known; valid: emacs, vi")
        settings.editing_mode = mode
        return CommandResult(lines=(f"editing mode: {mode}",))

    @reg.add("svg", ":svg [FILE]", "write the last dependency tree as a displaCy SVG", 0, 1)
    def _svg(args: list[str]) -> CommandResult:
        doc = session.language.last_doc
        if doc is None:
            raise UsageError("no sentence parsed yet: type a command first")
        from spacy import displacy

        path = settings.output_path(args[0] if args else None, "nlrp-tree.svg")
        try:
            path.write_text(displacy.render(doc, style="dep", jupyter=False), encoding="utf-8")
        except OSError as exc:
            raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None
        return CommandResult(lines=(f"wrote {path}",))

    @reg.add("explain", ":explain", "walk through the rules for the last command (or end a command with '?')")
    def _explain(args: list[str]) -> CommandResult:
        last = session.language.last_parse
        if last is None:
            raise UsageError("nothing to explain yet: type a command first")
        return CommandResult(data=last)

    @reg.add("quit", ":quit", "leave the console (taught words are already saved)")
    def _quit(args: list[str]) -> CommandResult:
        return CommandResult(lines=("bye",), quit=True)
