"""`nlrp parse` and `nlrp lexicon` as a user runs them: real processes, real output."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

CLAUSE_KEYS = [
    "event",
    "level",
    "object",
    "object_text",
    "place",
    "relation",
    "place_text",
    "path",
    "path_text",
    "joint",
    "absolute",
    "object_known",
]


def nlrp(*args: str, stdin: str | None = None, home: Path | None = None) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "nlrp_repl", *args]
    return subprocess.run(cmd, input=stdin, capture_output=True, text=True, timeout=120)


def test_attributes_appear_in_the_json_only_when_there_are_some(tmp_path: Path) -> None:
    out = nlrp("parse", "--json", "--lexicon-dir", str(tmp_path), "pick up the red cup on the left", "grab the cup")
    red, plain = (json.loads(line)["clauses"][0] for line in out.stdout.splitlines())
    assert red["attributes"] == ["Red", "Left"] and list(red)[:-1] == CLAUSE_KEYS
    assert list(plain) == CLAUSE_KEYS


def test_parse_json_interface(tmp_path: Path) -> None:
    out = nlrp(
        "parse", "--json", "--lexicon-dir", str(tmp_path), "move forward by 30 centimetres then open the gripper"
    )
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert list(obj) == ["text", "kind", "clauses", "taught", "reason"]
    assert obj["kind"] == "command" and obj["taught"] is None and obj["reason"] is None
    first, second = obj["clauses"]
    assert list(first) == CLAUSE_KEYS
    assert first == {
        "event": "Move",
        "level": "operational",
        "object": None,
        "object_text": None,
        "place": "Forward",
        "relation": None,
        "place_text": "forward",
        "path": {"value": 0.3, "unit": "m"},
        "path_text": "30 centimetres",
        "joint": None,
        "absolute": False,
        "object_known": True,
    }
    assert (second["event"], second["level"], second["object"]) == ("Open", "action", "Gripper")


def test_parse_reads_stdin_one_command_per_line_and_teaches(tmp_path: Path) -> None:
    lines = "yank means grab\nyank the teddy bear\n\nmove joint 3 by 15 degrees\nflurble\n"
    out = nlrp("parse", "--json", "--lexicon-dir", str(tmp_path), "-", stdin=lines)
    assert out.returncode == 0, out.stderr
    objs = [json.loads(line) for line in out.stdout.splitlines()]
    # one answer per input line, the blank one too
    assert [o["kind"] for o in objs] == ["teach", "command", "not_understood", "command", "not_understood"]
    assert objs[0]["taught"] == {"word": "yank", "meaning": "Grab", "category": "events"}
    assert objs[1]["clauses"][0]["object"] == "TeddyBear"
    assert objs[2]["text"] == "" and objs[2]["reason"]
    assert objs[3]["clauses"][0]["joint"] == 3 and objs[3]["clauses"][0]["level"] == "joint"
    assert objs[3]["clauses"][0]["path"] == {"value": 15.0, "unit": "deg"}
    assert "flurble" in objs[4]["reason"]
    again = nlrp("parse", "--json", "--lexicon-dir", str(tmp_path), "yank the cup")  # a new process
    assert json.loads(again.stdout)["clauses"][0]["event"] == "Grab"


def test_parse_human_output_shows_tree_and_sdc(tmp_path: Path) -> None:
    out = nlrp("parse", "--lexicon-dir", str(tmp_path), "grab the bottle then put it in the box")
    assert out.returncode == 0
    assert "ROOT" in out.stdout and "[events:Grab]" in out.stdout
    assert "Spatial Description Clauses" in out.stdout and "In Box" in out.stdout


def test_bad_usage_exits_2() -> None:
    assert nlrp("parse").returncode == 2
    assert nlrp("frobnicate").returncode == 2


def test_binary_stdin_is_handled(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "nlrp_repl", "parse", "--json", "--lexicon-dir", str(tmp_path), "-"]
    out = subprocess.run(cmd, input=b"\xff\xfe\x00grab\x00\n\x80\x81\n", capture_output=True, timeout=60)
    assert out.returncode == 0
    lines = out.stdout.decode().splitlines()
    assert len(lines) == 2  # one JSON object per input line, whatever bytes it held
    assert all(json.loads(line)["kind"] in ("command", "not_understood", "question") for line in lines)


def test_lexicon_suggest_and_teach(tmp_path: Path) -> None:
    out = nlrp("lexicon", "suggest", "Move", "--lexicon-dir", str(tmp_path))
    assert out.returncode == 0 and out.stdout.startswith("Move (Move):")
    out = nlrp("lexicon", "teach", "scooch", "move", "--lexicon-dir", str(tmp_path))
    assert out.returncode == 0 and "scooch → Move" in out.stdout
    out = nlrp("lexicon", "list", "events", "--lexicon-dir", str(tmp_path))
    assert "(taught: scooch)" in out.stdout
    out = nlrp("lexicon", "forget", "grab", "--lexicon-dir", str(tmp_path))
    assert out.returncode == 1 and "base lexicon" in out.stdout
