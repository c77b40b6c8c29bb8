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
_KNOWN: dict[Path, tuple[tuple[int, int, int], tuple[LearnedWord, ...]]] = {}
"""Each overlay file's words as last read or written in this process, by the file's (inode, mtime, size):
a file that has not changed is not parsed again (every teach reads the freshest words under the lock)."""


class LearnedOverlay:
    """The file of taught words in one lexicon directory (created on first write)."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / FILENAME

    def read(self) -> tuple[LearnedWord, ...]:
        """The taught words on disk; a damaged file raises LexiconError naming the file and line."""
        try:
            stamp = _stamp(self.path)
            known = _KNOWN.get(self.path)
            if known is not None and known[0] == stamp:
                return known[1]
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
        except RecursionError:  # "[[[[..." nested deeper than any overlay is
            raise LexiconError(
                f"{self.path}:1: the learned-words file is damaged (nested too deeply to be an overlay);"
                " starting from the base lexicon — fix or remove the file to keep its words"
            ) from None
        words = _parse(data, self.path)
        _KNOWN[self.path] = (stamp, words)
        return words

    def update(self, change: Callable[[tuple[LearnedWord, ...]], tuple[LearnedWord, ...]]) -> tuple[LearnedWord, ...]:
        """Apply `change` to the freshest words on disk, under the lock, and write the result atomically.

        `change` may raise (an NlrpError) to refuse; then nothing is written.  A directory that
        cannot be written (a file, read-only, a full disk) is a LexiconError naming it; what was
        learned before stays as it was.
        """
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            with self._locked():
                self._remove_stray_temporaries()
                words = change(self.read())
                self._write(words)
                return words
        except OSError as exc:
            reason = exc.strerror or str(exc)
            raise LexiconError(
                f"cannot save taught words in {self.directory}: {reason}; nothing was taught —"
                " give a writable folder with --lexicon-dir or $NLRP_HOME"
            ) from None

    def _remove_stray_temporaries(self) -> None:
        """Temporary files a killed writer left (under the lock, no writer is mid-write)."""
        for stray in self.directory.glob(".learned-*.tmp"):
            with contextlib.suppress(OSError):
                stray.unlink()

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
        # one word per line, readable and diffable; each line encoded once per process
        rows = ",\n".join("    " + w.json_line for w in words)
        body = (
            f'{{\n  "format": {FORMAT},\n  "words": [\n{rows}\n  ]\n}}'
            if words
            else f'{{"format": {FORMAT}, "words": []}}'
        )
        fd, tmp = tempfile.mkstemp(prefix=".learned-", suffix=".tmp", dir=self.directory)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fp:
                fp.write(body + "\n")
                fp.flush()
                os.fsync(fp.fileno())
            os.replace(tmp, self.path)
            _KNOWN[self.path] = (_stamp(self.path), words)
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
    version = data.get("format", FORMAT)
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise LexiconError(f"{path}: 'format' is {version!r}; this nlrp reads format {FORMAT}")
    if version > FORMAT:  # refused, never rewritten: the newer words stay for the newer nlrp
        raise LexiconError(
            f"{path}: written by a newer nlrp (format {version}; this one reads format {FORMAT});"
            " its words are not used and the file is left as it is — teaching is refused until it is upgraded"
        )
    out = []
    fields = ("word", "category", "key", "taught_at", "sentence")
    for i, item in enumerate(data["words"]):
        try:
            values = [item[f] for f in fields]
        except (TypeError, KeyError):
            values = []
        if len(values) != len(fields) or not all(type(v) is str for v in values):
            raise LexiconError(f"{path}: words[{i}] must have the string fields {', '.join(fields)}")
        steps = item.get("steps", [])
        if not isinstance(steps, list) or not all(type(s) is str for s in steps):
            raise LexiconError(f"{path}: words[{i}] 'steps' must be a list of strings (a procedure's commands)")
        word, category, key, taught_at, sentence = values
        out.append(LearnedWord(word, category, key, taught_at, sentence, tuple(steps)))
    return tuple(out)


def _stamp(path: Path) -> tuple[int, int, int]:
    """What tells one version of a file from another: inode (a rename gives a new one), mtime [ns], size."""
    st = os.stat(path)
    return st.st_ino, st.st_mtime_ns, st.st_size
