"""The learned overlay on disk: taught words, written atomically and merged under a lock.

Every change is read-modify-write under an exclusive `flock`, so two consoles teaching at
once never overwrite each other; the new file is written to a temporary file, fsynced and
renamed over the old one (then the directory is fsynced), so a crash at any instant leaves
either the old or the new file, never a torn one.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from nlrp_repl.errors import LexiconError
from nlrp_repl.lexicon.model import LearnedWord

FILENAME = "learned.json"
FORMAT = 1


class LearnedOverlay:
    """The file of taught words in one lexicon directory (created on first write)."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / FILENAME

    def read(self) -> tuple[LearnedWord, ...]:
        """The taught words on disk; a damaged file raises LexiconError naming the file and line."""
        try:
            text = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return ()
        except (OSError, UnicodeDecodeError) as exc:
            raise LexiconError(f"{self.path}: cannot read the learned words: {exc}") from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise LexiconError(
                f"{self.path}:{exc.lineno}: the learned-words file is damaged ({exc.msg});"
                " starting from the base lexicon — fix or remove the file to keep its words"
            ) from None
        return _parse(data, self.path)

    def update(self, change: Callable[[tuple[LearnedWord, ...]], tuple[LearnedWord, ...]]) -> tuple[LearnedWord, ...]:
        """Apply `change` to the freshest words on disk, under the lock, and write the result atomically.

        `change` may raise (an NlrpError) to refuse; then nothing is written.
        """
        self.directory.mkdir(parents=True, exist_ok=True)
        with self._locked():
            words = change(self.read())
            self._write(words)
            return words

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        lock_path = self.directory / (FILENAME + ".lock")
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)

    def _write(self, words: tuple[LearnedWord, ...]) -> None:
        body = json.dumps({"format": FORMAT, "words": [w.to_json() for w in words]}, indent=2, ensure_ascii=False)
        fd, tmp = tempfile.mkstemp(prefix=".learned-", suffix=".tmp", dir=self.directory)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fp:
                fp.write(body + "\n")
                fp.flush()
                os.fsync(fp.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
        dir_fd = os.open(self.directory, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


def _parse(data: object, path: Path) -> tuple[LearnedWord, ...]:
    if not isinstance(data, dict) or not isinstance(data.get("words"), list):
        raise LexiconError(f'{path}: expected {{"format": {FORMAT}, "words": [...]}}')
    out = []
    fields = ("word", "category", "key", "taught_at", "sentence")
    for i, item in enumerate(data["words"]):
        if not isinstance(item, dict) or not all(isinstance(item.get(f), str) for f in fields):
            raise LexiconError(f"{path}: words[{i}] must have the string fields {', '.join(fields)}")
        out.append(LearnedWord(**{f: item[f] for f in fields}))
    return tuple(out)
