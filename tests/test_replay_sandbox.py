"""Replay is read-only by default: a transcript's commands write only into a temporary or given folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from nlrp_repl.commands import Settings
from nlrp_repl.errors import UsageError
from nlrp_repl.replay import replay


def test_outside_the_write_root_nothing_may_be_named(tmp_path: Path) -> None:
    settings = Settings(write_root=tmp_path / "out")
    (tmp_path / "out").mkdir()
    assert settings.output_path("tree.svg", "x.svg") == (tmp_path / "out" / "tree.svg").resolve()
    assert settings.output_path(None, "nlrp-tree.svg").name == "nlrp-tree.svg"
    for bad in (str(tmp_path / "victim.txt"), "../victim.txt", "sub/../../victim.txt", "~/victim.txt"):
        with pytest.raises(UsageError, match="replay writes nowhere else"):
            settings.output_path(bad, "x.svg")
    assert Settings().output_path(str(tmp_path / "anywhere.svg"), "x.svg") == tmp_path / "anywhere.svg"


def test_a_transcript_cannot_overwrite_a_file_outside_its_folder(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    outputs = tmp_path / "outputs"
    outputs.mkdir()
    transcript = tmp_path / "evil.nlrp"
    transcript.write_text(
        "scene: tabletop\n\n"
        "> move up 1 cm\n  status: done\n\n"
        f":svg {victim}\n\n"
        ":svg ../victim.txt\n\n"
        ":svg tree.svg\n  output: ~wrote\n"
    )
    assert replay(transcript, outputs=outputs) == []
    assert victim.read_text() == "precious"
    assert (outputs / "tree.svg").read_text().startswith("<svg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evil.nlrp", "outputs", "victim.txt"]
