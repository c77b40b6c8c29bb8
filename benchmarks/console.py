"""Console figures: start to the first prompt, and Enter to the SDC on screen, in a real pseudo-terminal."""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time

import pexpect

COMMANDS = [
    "move forward 10 cm?",
    "grab the teddy bear?",
    "put the cup in the box?",
    "move joint 3 by 15 degrees?",
    "rotate the wrist by -90 degrees?",
    "pick up the cup and put it on the book?",
    "go up a bit?",
    "move left 2 inches then open the gripper?",
    "put the bottle next to the box?",
    "stop?",
]


def _spawn(home: str) -> pexpect.spawn:
    # pexpect is no real terminal: it never answers cursor-position requests, which prompt-toolkit
    # would wait 1 s for after each line; real terminals (xterm, tmux ...) answer at once.
    env = dict(os.environ, NLRP_HOME=home, TERM="xterm", NO_COLOR="1", PROMPT_TOOLKIT_NO_CPR="1")
    child = pexpect.spawn(
        sys.executable, ["-m", "nlrp_repl"], env=env, encoding="utf-8", timeout=60, dimensions=(50, 140)
    )
    child.delaybeforesend = None  # pexpect waits 50 ms before each send by default: not the console's time
    return child


def run() -> list[tuple[str, str]]:
    starts = []
    responses = []
    with tempfile.TemporaryDirectory() as home:
        for _ in range(5):
            t = time.perf_counter()
            child = _spawn(home)
            child.expect("nlrp>")
            starts.append(time.perf_counter() - t)
            child.sendline(":quit")
            child.expect(pexpect.EOF)
        child = _spawn(home)
        child.expect("nlrp>")
        child.sendline("grab the bottle?")  # warm-up: the model loads (in the background since start)
        child.expect("Spatial Description Clauses")
        child.expect("nlrp>")
        for _ in range(3):
            for text in COMMANDS:
                t = time.perf_counter()
                child.sendline(text)  # a trailing '?' shows the SDC without moving the arm
                child.expect("Spatial Description Clauses")
                responses.append((time.perf_counter() - t) * 1000)
                child.expect("nlrp>")
        child.sendline(":quit")
        child.expect(pexpect.EOF)
    responses.sort()
    return [
        ("start to first prompt", f"median {statistics.median(starts):.2f} s, max {max(starts):.2f} s (aim ≤ 2.5 s)"),
        (
            "Enter to SDC on screen (after warm-up)",
            f"median {statistics.median(responses):.0f} ms, p95 {responses[int(0.95 * (len(responses) - 1))]:.0f} ms"
            f" over {len(responses)} commands (aim ≤ 50 ms)",
        ),
    ]
