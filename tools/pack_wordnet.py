"""Pack Debian's wordnet-base (WordNet 3.0) into the zip that ships with nlrp_repl.

Run once, after `apt-get install wordnet-base`:  python tools/pack_wordnet.py
The package lacks `lexnames`, which NLTK's reader needs; it is a fixed list, kept here.
"""

import sys
import zipfile
from pathlib import Path

SOURCE = Path("/usr/share/wordnet")
HERE = Path(__file__).resolve().parent
TARGET = HERE.parent / "nlrp_repl" / "data" / "nltk" / "corpora" / "wordnet.zip"
FILES = [
    "adj.exc",
    "adv.exc",
    "noun.exc",
    "verb.exc",
    "data.adj",
    "data.adv",
    "data.noun",
    "data.verb",
    "index.adj",
    "index.adv",
    "index.noun",
    "index.verb",
]


def main() -> int:
    missing = [name for name in FILES if not (SOURCE / name).is_file()]
    if missing:
        print(f"missing in {SOURCE}: {', '.join(missing)}; install Debian's wordnet-base")
        return 1
    TARGET.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(TARGET, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as zf:
        zf.writestr("wordnet/", "")
        for name in FILES:
            zf.write(SOURCE / name, f"wordnet/{name}")
        zf.write(HERE / "wordnet_lexnames.txt", "wordnet/lexnames")
        zf.write(HERE.parent / "nlrp_repl" / "data" / "nltk" / "WORDNET-LICENSE", "wordnet/LICENSE")
    print(f"wrote {TARGET} ({TARGET.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
