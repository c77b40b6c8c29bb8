"""Shared fixtures: the real spaCy pipeline and lexicon, loaded once; temp lexicon dirs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from nlrp_repl.lexicon import Lexicon, load_lexicon
from nlrp_repl.nlu import Parser

REPO = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(autouse=True)
def _isolated_home(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """No test writes outside a temp dir: $NLRP_HOME points at a fresh one."""
    monkeypatch.setenv("NLRP_HOME", str(tmp_path_factory.mktemp("nlrp_home")))


@pytest.fixture(scope="session")
def base_lexicon() -> Lexicon:
    lexicon, warnings = load_lexicon(None)
    assert warnings == []
    return lexicon


@pytest.fixture(scope="session")
def parser(base_lexicon: Lexicon) -> Parser:
    return Parser(base_lexicon)


@pytest.fixture
def lexicon_dir(tmp_path: Path) -> Path:
    d = tmp_path / "lexicon"
    d.mkdir()
    return d


def env_with_home(home: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["NLRP_HOME"] = str(home)
    return env
