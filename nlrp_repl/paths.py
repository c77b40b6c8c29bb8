"""Where nlrp's files live: the shipped data, and the user's learned lexicon and history."""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
DATA_DIR = PACKAGE_DIR / "data"
BASE_LEXICON_DIR = DATA_DIR / "lexicon"
SCENES_DIR = DATA_DIR / "scenes"
NLTK_DATA_DIR = DATA_DIR / "nltk"


def user_dir(explicit: str | os.PathLike[str] | None = None) -> Path:
    """The directory for learned words and history: `explicit`, else $NLRP_HOME, else the user data dir."""
    if explicit:
        return Path(explicit).expanduser()
    env = os.environ.get("NLRP_HOME")
    if env:
        return Path(env).expanduser()
    import platformdirs

    return Path(platformdirs.user_data_dir("nlrp", appauthor=False))


def writable_dir(directory: str | os.PathLike[str], what: str) -> Path:
    """The folder, created if need be, once a file has really been written there (and removed).

    UsageError naming the folder and why when it cannot be written — a file in its place, a
    read-only folder, a full disk — so that a command fails before anything moves, not after.
    """
    import tempfile

    from nlrp_repl.errors import UsageError

    path = Path(directory).expanduser()
    if path.exists() and not path.is_dir():
        raise UsageError(f"{what} {path} is not a folder; give a writable folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".nlrp-probe-", suffix=".tmp") as probe:
            probe.write(b"\0" * 4096)
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as exc:
        raise UsageError(f"{what} {path} cannot be written: {exc.strerror or exc}; give a writable folder") from None
    return path
