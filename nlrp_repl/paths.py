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
