"""Collect every transcripts/*.nlrp file as test items: the suite grows by saving sessions.

Each transcript replays twice: on its scene as written (`NAME`) and on the scene perturbed from
seed 7 (`NAME[jitter=7]`, marked slow but kept in the suite), so an outcome that hangs on one
run's floating-point luck fails here rather than on another machine.
"""

from __future__ import annotations

from pathlib import Path

import pytest

JITTER_SEEDS = (7,)


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.suffix == ".nlrp" and file_path.parent.name == "transcripts":
        return TranscriptFile.from_parent(parent, path=file_path)
    return None


class TranscriptFile(pytest.File):
    def collect(self):  # type: ignore[no-untyped-def]
        yield TranscriptItem.from_parent(self, name=self.path.stem)
        for seed in JITTER_SEEDS:
            item = TranscriptItem.from_parent(self, name=f"{self.path.stem}[jitter={seed}]", jitter=seed)
            item.add_marker(pytest.mark.slow)
            yield item


class TranscriptItem(pytest.Item):
    def __init__(self, *, jitter: int | None = None, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(**kwargs)
        self.jitter = jitter

    def runtest(self) -> None:
        from nlrp_repl.replay import replay

        mismatches = replay(self.path, jitter=self.jitter)
        if mismatches:
            raise TranscriptMismatch("\n".join(str(m) for m in mismatches))

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style=None) -> str:  # type: ignore[no-untyped-def]
        if isinstance(excinfo.value, TranscriptMismatch):
            seed = f" on the scene jittered from seed {self.jitter}" if self.jitter is not None else ""
            how = f"nlrp replay --jitter {self.jitter}" if self.jitter is not None else "nlrp replay --update"
            return f"transcript did not replay{seed} (try: {how} {self.path}):\n{excinfo.value}"
        return str(super().repr_failure(excinfo))

    def reportinfo(self):  # type: ignore[no-untyped-def]
        seed = f" jitter={self.jitter}" if self.jitter is not None else ""
        return self.path, 0, f"transcript {self.path.name}{seed}"


class TranscriptMismatch(Exception):
    pass
