"""The `nlrp` command line: the console (no arguments), parse, run, replay, lexicon ..."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from nlrp_repl import __version__


def _inputs(texts: Sequence[str]) -> list[str]:
    """The TEXT arguments, with '-' meaning one command per line of standard input."""
    out: list[str] = []
    for t in texts:
        if t == "-":
            data = sys.stdin.buffer.read().decode("utf-8", errors="replace")
            out.extend(line for line in data.splitlines() if line.strip())
        else:
            out.append(t)
    return out


def _console() -> Any:
    from rich.console import Console

    return Console(soft_wrap=False)


def cmd_parse(args: argparse.Namespace) -> int:
    """`nlrp parse`: show (or print as JSON) how each text is understood; teaching sentences teach."""
    from nlrp_repl.engine import Session

    session = Session(args.lexicon_dir)
    console = None if args.json else _console()
    for warning in session.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    for text in _inputs(args.text):
        reply = session.understand(text)
        if args.json:
            print(json.dumps(reply.parse.to_json(), ensure_ascii=False), flush=True)
        else:
            from nlrp_repl import views

            assert console is not None
            console.print(views.parse_result(reply.parse))
            if reply.status == "taught":
                console.print(views.status_line(reply.status, reply.reason, reply.changes))
    return 0


def cmd_lexicon(args: argparse.Namespace) -> int:
    """`nlrp lexicon list|suggest|teach|forget`."""
    from nlrp_repl.engine import Session
    from nlrp_repl.errors import NlrpError

    session = Session(args.lexicon_dir)
    lex = session.lexicon
    if args.action == "suggest":
        from nlrp_repl.nlu.wordnet import suggest

        for word in args.words:
            key, words = suggest(word, lex)
            what = f" ({key})" if key else ""
            print(f"{word}{what}: {', '.join(words) if words else 'no WordNet synonyms that are not already known'}")
        return 0
    if args.action == "list":
        from nlrp_repl.lexicon import CATEGORIES

        cats = args.words or list(CATEGORIES)
        for cat in cats:
            if cat not in CATEGORIES:
                print(f"unknown category '{cat}'; valid: {', '.join(CATEGORIES)}", file=sys.stderr)
                return 2
            for key, entry in lex.category(cat).items():
                learned = f"  (taught: {', '.join(entry.learned)})" if entry.learned else ""
                print(f"{cat}.{key}: {', '.join(entry.words)}{learned}")
        return 0
    if args.action in ("teach", "forget"):
        if (args.action == "teach" and len(args.words) < 2) or not args.words:
            print("usage: nlrp lexicon teach WORD MEANING | nlrp lexicon forget WORD", file=sys.stderr)
            return 2
        text = (
            f"{' '.join(args.words[:-1])} means {args.words[-1]}"
            if args.action == "teach"
            else f"forget {' '.join(args.words)}"
        )
        try:
            reply = session.understand(text)
        except NlrpError as exc:
            print(exc, file=sys.stderr)
            return 1
        print("; ".join(reply.changes) if reply.status == "taught" else f"not taught: {reply.reason}")
        return 0 if reply.status == "taught" else 1
    return 2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser for every subcommand."""
    p = argparse.ArgumentParser(prog="nlrp", description="Natural Language Robot Programming console.")
    p.add_argument("--version", action="version", version=f"nlrp {__version__}")
    p.add_argument("--lexicon-dir", help="where taught words are kept (default $NLRP_HOME or the user data dir)")
    sub = p.add_subparsers(dest="command")

    def common(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--lexicon-dir", default=argparse.SUPPRESS, help="where taught words are kept")

    sp = sub.add_parser("parse", help="show how each TEXT is understood (dependency tree and SDCs)")
    common(sp)
    sp.add_argument("--json", action="store_true", help="one JSON object per input, one per line")
    sp.add_argument("text", nargs="+", metavar="TEXT", help="a command; '-' reads one per line from stdin")
    sp.set_defaults(func=cmd_parse)

    sp = sub.add_parser("lexicon", help="list, teach, forget, or ask WordNet to suggest words")
    common(sp)
    sp.add_argument("action", choices=["list", "suggest", "teach", "forget"])
    sp.add_argument("words", nargs="*")
    sp.set_defaults(func=cmd_lexicon)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "lexicon_dir"):
        args.lexicon_dir = None
    from nlrp_repl.errors import NlrpError

    if args.command is None:
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except NlrpError as exc:
        print(f"nlrp: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
