"""`pip install .` works outside the checkout: the lexicon and WordNet ship inside the wheel."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_wheel_ships_lexicon_and_wordnet(tmp_path: Path) -> None:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path),
            str(REPO),
        ],
        check=True,
        capture_output=True,
        cwd=tmp_path,
    )
    wheel = next(tmp_path.glob("nlrp_repl-*.whl"))
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
        check=True,
        capture_output=True,
    )
    code = (
        "import nlrp_repl, json; from nlrp_repl.engine import Session; s = Session();"
        "r = s.understand('grab the teddy bear'); print(nlrp_repl.__file__);"
        "from nlrp_repl.nlu.wordnet import wordnet; print(bool(wordnet().synsets('grab')));"
        "print(json.dumps(r.parse.to_json()))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={"PYTHONPATH": str(target), "NLRP_HOME": str(tmp_path / "home"), "PATH": "/usr/bin:/bin"},
    )
    assert out.returncode == 0, out.stderr
    path, wordnet_ok, result = out.stdout.splitlines()
    assert path.startswith(str(target)) and wordnet_ok == "True" and '"TeddyBear"' in result
