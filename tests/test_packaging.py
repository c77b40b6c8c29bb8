"""`pip install .` works outside the checkout: the lexicon, WordNet and the segmenter ship inside the wheel;
the default install has no torch (it is the `train` extra)."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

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
        "from nlrp_repl.perception.segmenters import NetSegmenter; assert NetSegmenter().classes;"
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


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def default_closure() -> set[str]:
    """Every package the default install (no extras) brings: pyproject's dependencies, and theirs as installed."""
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    todo = [Requirement(r) for r in project["dependencies"]]
    seen: set[str] = set()
    while todo:
        req = todo.pop()
        name = canonical(req.name)
        if name in seen or (req.marker is not None and not req.marker.evaluate({"extra": ""})):
            continue
        seen.add(name)
        try:
            requires = metadata.requires(req.name) or []
        except metadata.PackageNotFoundError:
            continue  # not on this platform; nothing below it is installed either
        for extra in [*sorted(req.extras), ""]:
            todo += [r for r in map(Requirement, requires) if r.marker is None or r.marker.evaluate({"extra": extra})]
    return seen


def test_the_default_install_has_no_torch() -> None:
    closure = default_closure()
    assert {"spacy", "opencv-python-headless", "pybullet", "numpy"} <= closure
    assert not closure & {"torch", "onnx", "triton"} and not any(n.startswith("nvidia-") for n in closure), closure
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    train = [Requirement(r) for r in project["optional-dependencies"]["train"]]
    assert {canonical(r.name) for r in train} == {"torch", "onnx"}
    assert str(next(r for r in train if r.name == "torch").specifier) == "==2.13.0"  # else pip picks a CUDA build
    pins = (REPO / "constraints.txt").read_text(encoding="utf-8").splitlines()
    assert "torch==2.13.0" in pins and any(p.startswith("onnx==") for p in pins)
