"""The `nlrp` command line: the console (no arguments), parse, run, replay, lexicon ..."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from nlrp_repl import __version__


def _inputs(texts: Sequence[str]) -> list[str]:
    """The TEXT arguments, with '-' meaning one command per line of standard input.

    Lines end at a line feed only (with an optional carriage return before it), not at the other
    characters `str.splitlines` breaks at (vertical tab, form feed, U+2028 ...): one input line is
    one answer, blank ones too.
    """
    out: list[str] = []
    for t in texts:
        if t == "-":
            data = sys.stdin.buffer.read().decode("utf-8", errors="replace")
            lines = data.split("\n")
            if lines and lines[-1] == "":
                lines.pop()  # the newline that ends the last line starts no new one
            out.extend(line.removesuffix("\r") for line in lines)
        else:
            out.append(t)
    return out


def strict_json(obj: Any) -> str:
    """One line of strict JSON: a number that is not finite (NaN, infinity) becomes null, never bare NaN."""
    return json.dumps(_finite(obj), ensure_ascii=False, allow_nan=False)


def _finite(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def _heard(session: Any, files: Sequence[str] | None) -> list[Any]:
    """Each audio file recognised in order (all are read first, so a bad file stops before anything is done)."""
    if not files:
        return []
    from nlrp_repl.speech.audio import read_wav

    utterances = [read_wav(f) for f in files]
    return [session.hear(audio) for audio in utterances]


def _require_input(args: argparse.Namespace) -> None:
    if not args.text and not args.audio:
        from nlrp_repl.errors import UsageError

        raise UsageError(f"nlrp {args.command}: give a TEXT, '-' for standard input, or --audio FILE.wav")


def _console() -> Any:
    from rich.console import Console

    return Console(soft_wrap=False)


def cmd_console(args: argparse.Namespace) -> int:
    """`nlrp` with no command: the teaching console."""
    from nlrp_repl.engine import Session
    from nlrp_repl.shell import Shell, history_file

    _check_outputs(args)
    session = Session(args.lexicon_dir, scene=args.scene, snapshots=args.snapshots, perception=args.perception)
    if args.vi:
        session.settings.editing_mode = "vi"
    session.warm_up()
    shell = Shell(session, console=_console(), history_path=history_file(session.language.lexicon_dir))
    return shell.run()


def cmd_parse(args: argparse.Namespace) -> int:
    """`nlrp parse`: show (or print as JSON) how each text is understood; teaching sentences teach."""
    from nlrp_repl.engine import Session

    _require_input(args)
    session = Session(args.lexicon_dir)
    console = None if args.json else _console()
    for warning in session.language.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    inputs = [(heard.text, heard) for heard in _heard(session, args.audio)] + [(t, None) for t in _inputs(args.text)]
    for text, heard in inputs:
        reply = session.understand(text)
        if args.json:
            obj = reply.parse.to_json()
            if heard is not None:
                obj["heard"] = heard.to_json()
            print(strict_json(obj), flush=True)
        else:
            from nlrp_repl import views

            assert console is not None
            if heard is not None:
                console.print(views.heard(heard))
            console.print(views.parse_result(reply.parse))
            if reply.status in ("taught", "forgotten"):
                console.print(views.status_line(reply.status, reply.reason, reply.changes))
    return 0


def step_json(reply: Any, heard: Any = None) -> dict[str, Any]:
    """One step of `nlrp run --json`."""
    status = reply.status if reply.status != "parsed" else "done"
    step = {
        "text": reply.text,
        "clauses": [c.to_json() for c in reply.parse.clauses],
        "status": status,
        "reason": reply.reason,
        "sim_time_s": reply.sim_time_s,
    }
    if reply.answer is not None:
        step["answer"] = reply.answer
    if reply.parse.inferred:
        step["inferred"] = [i.to_json() for i in reply.parse.inferred]
    if heard is not None:
        step["heard"] = heard.to_json()
    return step


def cmd_run(args: argparse.Namespace) -> int:
    """`nlrp run`: carry out each text in order in one session; report steps, world and snapshots."""
    from nlrp_repl.engine import Session
    from nlrp_repl.errors import NlrpError

    _require_input(args)
    _check_outputs(args)
    session = Session(
        args.lexicon_dir, scene=args.scene, snapshots=args.snapshots, perception=args.perception, jitter=args.jitter
    )
    console = None if args.json else _console()
    steps = []
    status = 0
    try:
        for warning in session.language.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        session.world()  # build the world before the first command, so scene errors come first
        heard_inputs = _heard(session, args.audio)
        inputs = [(h.text, h) for h in heard_inputs] + [(t, None) for t in _inputs(args.text)]
        for text, heard in inputs:
            try:
                reply = session.handle(text) if heard is None or heard.certain else session.unsure(heard)
            except NlrpError as exc:  # e.g. the disk filled up under the snapshots: say so, keep what was done
                steps.append({"text": text, "clauses": [], "status": "failed", "reason": str(exc), "sim_time_s": 0.0})
                print(f"nlrp: {exc}; the inputs after it were not run", file=sys.stderr)
                status = 1
                break
            steps.append(step_json(reply, heard))
            if console is not None:
                from nlrp_repl import views

                if heard is not None:
                    console.print(views.heard(heard))
                console.print(views.parse_result(reply.parse, tree=False))
                console.print(views.status_line(reply.status, reply.reason, reply.changes, reply.answer))
                for path in reply.snapshots:
                    console.print(f"  snapshot: {path}", style="dim")
        world = session.world()
        if args.json:
            print(strict_json({"steps": steps, "world": world, "snapshots": session.snapshots.paths}))
        else:
            assert console is not None
            console.print_json(strict_json(world))
    finally:
        session.close()
    return status


def _check_outputs(args: argparse.Namespace) -> None:
    """Before anything moves: the snapshot folder can be written (a full disk, a file in its place)."""
    from nlrp_repl.paths import writable_dir

    if getattr(args, "snapshots", None):
        writable_dir(args.snapshots, "--snapshots")


def cmd_listen(args: argparse.Namespace) -> int:
    """`nlrp listen [FILE...]`: what each recording says (or one utterance from the microphone)."""
    from nlrp_repl.engine import Session

    session = Session(args.lexicon_dir)
    if args.files:
        heard = _heard(session, args.files)
    else:
        from nlrp_repl.speech.audio import record_utterance

        print("listening... (say a command)", file=sys.stderr)
        heard = [session.hear(record_utterance())]
    for h in heard:
        if args.json:
            print(strict_json(h.to_json()), flush=True)
        else:
            print(f"{h.text or '(nothing)'}\t[{h.source}, confidence {h.confidence:.2f}]")
    return 0


def _count(text: str) -> int:
    """A whole number of at least 1 (images, epochs), or argparse's error naming the bad value."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of at least 1")
    return value


def cmd_train_segmenter(args: argparse.Namespace) -> int:
    """`nlrp train-segmenter`: render randomised scenes, train the U-Net, print per-class IoU, save and export."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
    from rich.table import Table

    from nlrp_repl.perception.train import BATCH, EPOCHS, TRAINING_SCENES, train, write_card

    console = _console()
    epochs = EPOCHS if args.epochs is None else args.epochs
    renders = args.images + args.validation
    steps = epochs * -(-args.images // BATCH)
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"))
    with Progress(*columns, TimeElapsedColumn(), TimeRemainingColumn(), console=console) as progress:
        tasks = {
            "render": progress.add_task("rendering scenes", total=renders),
            "train": progress.add_task(f"training ({epochs} epochs)", total=steps, start=False),
            "regions": progress.add_task("judging regions whole", total=args.images, start=False),
        }

        def advance(task: str, n: int) -> None:
            if not progress.tasks[tasks[task]].started:  # its clock starts once the rendering is done
                progress.start_task(tasks[task])
            progress.advance(tasks[task], n)

        card = train(
            args.scenes or TRAINING_SCENES,
            args.images,
            epochs,
            args.seed,
            Path(args.out) if args.out else None,
            advance,
            args.validation,
        )
    table = Table("class", "IoU (validation scenes)", title=f"per-class IoU, seed {args.seed}")
    for name, iou in card["iou"].items():
        table.add_row(name, f"{iou:.3f}")
    console.print(table)
    card_path = write_card(card, Path(args.out) if args.out else None)
    console.print(
        f"trained in {card['train_s']:.0f} s; the model nlrp runs: {card_path.with_suffix('.onnx')} "
        f"(card {card_path.with_suffix('.json')}, {card_path}); torch checkpoint: {card_path.with_suffix('.pt')}"
    )
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    """`nlrp replay [--update] FILE...`: replay transcripts; non-zero at the first mismatch."""
    from nlrp_repl.paths import writable_dir
    from nlrp_repl.replay import replay

    for path in args.files:
        outputs = writable_dir(args.outputs, "--outputs") if args.outputs else None
        mismatches = replay(Path(path), update=args.update, jitter=args.jitter, outputs=outputs)
        if args.update:
            print(f"updated {path}")
            continue
        if mismatches:
            for m in mismatches:
                print(m)
            return 1
        print(f"ok {path}")
    return 0


def cmd_lexicon(args: argparse.Namespace) -> int:
    """`nlrp lexicon list|suggest|teach|forget` (the pieces of `:lexicon`, `:suggest`, `:teach` they share)."""
    from nlrp_repl.commands import category_entries, suggestion
    from nlrp_repl.engine import Session
    from nlrp_repl.errors import UsageError

    session = Session(args.lexicon_dir)
    lex = session.lexicon
    if args.action == "suggest":
        for word in args.words:
            print(suggestion(word, lex)[0])
        return 0
    if args.action == "list":
        from nlrp_repl.commands import listed_categories

        for cat in args.words or list(listed_categories()):
            try:
                entries = category_entries(lex, cat)
            except UsageError as exc:  # the categories before it are listed already
                print(exc, file=sys.stderr)
                return 2
            for entry, spelled, how in entries:
                print(f"{entry}: {spelled}" + (f"  ({how})" if how else ""))
        return 0
    if args.action in ("teach", "forget"):
        if (args.action == "teach" and len(args.words) < 2) or not args.words:
            print("usage: nlrp lexicon teach WORD MEANING | nlrp lexicon forget WORD", file=sys.stderr)
            return 2
        reply = session.teach(args.words, forgetting=args.action == "forget")  # as :teach and :forget do
        if reply.status == "not_understood":
            print(f"not {'taught' if args.action == 'teach' else 'forgotten'}: {reply.reason}")
            return 1
        print("\n".join(reply.changes))
        return 0
    return 2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser for every subcommand."""
    p = argparse.ArgumentParser(prog="nlrp", description="Natural Language Robot Programming console.")
    p.add_argument("--version", action="version", version=f"nlrp {__version__}")
    p.add_argument("--lexicon-dir", help="where taught words are kept (default $NLRP_HOME or the user data dir)")
    p.add_argument("--scene", default="tabletop", help="the console's scene (default: tabletop)")
    p.add_argument("--snapshots", metavar="DIR", help="the console writes camera snapshots to DIR after each command")
    p.add_argument("--vi", action="store_true", help="vi editing keys in the console (default: emacs)")
    perception = {"choices": ["net", "oracle"], "default": "net", "help": "how objects are found in the camera images"}
    p.add_argument("--perception", **perception)  # type: ignore[arg-type]
    jitter = {
        "type": int,
        "metavar": "SEED",
        "help": "perturb the scene reproducibly from SEED (poses, friction, masses, cameras, light)",
    }
    sub = p.add_subparsers(dest="command")

    def common(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--lexicon-dir", default=argparse.SUPPRESS, help="where taught words are kept")

    sp = sub.add_parser("parse", help="show how each TEXT is understood (dependency tree and SDCs)")
    common(sp)
    sp.add_argument("--json", action="store_true", help="one JSON object per input, one per line")
    _input_arguments(sp)
    sp.set_defaults(func=cmd_parse)

    sp = sub.add_parser("run", help="carry out each TEXT in order in one simulated session")
    common(sp)
    sp.add_argument("--scene", default="tabletop", help="the scene to load (default: tabletop)")
    sp.add_argument("--json", action="store_true", help="print one JSON object at the end: steps, world, snapshots")
    sp.add_argument("--snapshots", metavar="DIR", help="write camera snapshots (PNG) to DIR after each command")
    sp.add_argument("--perception", **perception)  # type: ignore[arg-type]
    sp.add_argument("--jitter", **jitter)  # type: ignore[arg-type]
    _input_arguments(sp)
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("listen", help="print what each recording says (no FILE: one utterance from the microphone)")
    common(sp)
    sp.add_argument("--json", action="store_true", help="one JSON object per recording: text, source, confidence")
    sp.add_argument("files", nargs="*", metavar="FILE.wav")
    sp.set_defaults(func=cmd_listen)
    _tool_parsers(sub, common, jitter)
    return p


def _input_arguments(sp: argparse.ArgumentParser) -> None:
    """What `parse` and `run` read: TEXT arguments (or standard input), recordings first."""
    sp.add_argument("text", nargs="*", metavar="TEXT", help="a command; '-' reads one per line from stdin")
    sp.add_argument("--audio", nargs="+", metavar="FILE.wav", help="recognise these recordings first, in order")


def _tool_parsers(sub: Any, common: Any, jitter: dict[str, Any]) -> None:
    """The subcommands beside the session's: train-segmenter, replay, lexicon."""
    sp = sub.add_parser("train-segmenter", help="render randomised scenes and train the perception network")
    sp.add_argument(
        "--scenes",
        nargs="+",
        metavar="SCENE",
        help="scenes to randomise (default: every shipped scene that looks different from the others)",
    )
    sp.add_argument("--images", type=_count, default=1500, help="training images (default 1500)")
    sp.add_argument("--validation", type=_count, default=100, help="validation images, from other scenes (default 100)")
    sp.add_argument(
        "--epochs", type=_count, default=None, help="passes over the training images (default: the shipped net's)"
    )
    sp.add_argument("--seed", type=int, default=0, help="makes the data and the training reproducible")
    sp.add_argument("--out", metavar="FILE.pt", help="checkpoint to write (default: the shipped one)")
    sp.set_defaults(func=cmd_train_segmenter)

    sp = sub.add_parser("replay", help="replay transcripts as tests (non-zero at the first mismatch)")
    common(sp)
    sp.add_argument("--update", action="store_true", help="rewrite the expectations from what happens now")
    sp.add_argument(
        "--outputs",
        metavar="DIR",
        help="the only folder replayed commands (:svg, :snapshot) may write to (default: a temporary one)",
    )
    sp.add_argument("--jitter", **jitter)
    sp.add_argument("files", nargs="+", metavar="FILE")
    sp.set_defaults(func=cmd_replay)

    sp = sub.add_parser("lexicon", help="list, teach, forget, or ask WordNet to suggest words")
    common(sp)
    sp.add_argument("action", choices=["list", "suggest", "teach", "forget"])
    sp.add_argument("words", nargs="*")
    sp.set_defaults(func=cmd_lexicon)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "lexicon_dir"):
        args.lexicon_dir = None
    from nlrp_repl.errors import NlrpError, UsageError

    if args.command is None:
        args.func = cmd_console
    try:
        return int(args.func(args))
    except UsageError as exc:
        print(f"nlrp: {exc}", file=sys.stderr)
        return 2
    except NlrpError as exc:
        print(f"nlrp: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
