"""Collect every transcripts/*.nlrp file as a test item: the suite grows by saving sessions."""

from __future__ import annotations

from pathlib import Path

import pytest


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.suffix == ".nlrp" and file_path.parent.name == "transcripts":
        return TranscriptFile.from_parent(parent, path=file_path)
    return None


class TranscriptFile(pytest.File):
    def collect(self):  # type: ignore[no-untyped-def]
        yield TranscriptItem.from_parent(self, name=self.path.stem)


class TranscriptItem(pytest.Item):
    def runtest(self) -> None:
        from nlrp_repl.transcript import replay

        mismatches = replay(self.path)
        if mismatches:
            raise TranscriptMismatch("\n".join(str(m) for m in mismatches))

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style=None) -> str:  # type: ignore[no-untyped-def]
        if isinstance(excinfo.value, TranscriptMismatch):
            return f"transcript did not replay (update with: nlrp replay --update {self.path}):\n{excinfo.value}"
        return str(super().repr_failure(excinfo))

    def reportinfo(self):  # type: ignore[no-untyped-def]
        return self.path, 0, f"transcript {self.path.name}"


class TranscriptMismatch(Exception):
    pass
