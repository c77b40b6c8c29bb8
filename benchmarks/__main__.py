"""Print every benchmark figure in one run: `python -m benchmarks [language ...]`."""

from __future__ import annotations

import importlib
import platform
import sys
from datetime import date

SECTIONS = ["language", "lexicon", "robot", "worlds", "console", "speech", "perception"]


def main(argv: list[str]) -> int:
    chosen = argv or SECTIONS
    unknown = [s for s in chosen if s not in SECTIONS]
    if unknown:
        print(f"unknown section(s) {', '.join(unknown)}; valid: {', '.join(SECTIONS)}")
        return 2
    print(
        f"nlrp benchmarks — {date.today()} — {platform.machine()}, {platform.python_version()}, "
        f"{__import__('os').cpu_count()} cores"
    )
    for name in chosen:
        module = importlib.import_module(f"benchmarks.{name}")
        print(f"\n## {name}")
        for label, value in module.run():
            print(f"  {label:42} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
