"""What the results cache (:mod:`replication.pipeline.cache`) makes in its folder: its tag, and
``make clean``, which removes those files and nothing else.

A cache folder is tagged ``CACHEDIR.TAG`` (the Cache Directory Tagging Specification's
signature, so that backup tools skip it) with an id line of its own (:func:`cache_tag`).
:func:`clean_cache` removes a folder only if it holds such a tag, and in it only the
files the cache writes: the tag, joblib's ``.gitignore``, the locks, each function's
``func_code.py`` and each result's folder. Any other file is kept and named. Standard
library only: ``make clean`` runs without the project's environment
(``python -m replication.pipeline.cache_files FOLDER``).
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import uuid
from pathlib import Path

#: The head of the tag the results cache writes into a folder it creates: the Cache
#: Directory Tagging Specification's signature (backup tools skip the folder), and
#: ``make clean``'s proof that the folder is a results cache, with the id line
#: (:func:`cache_tag`) below it.
CACHE_TAG_HEAD = ("Signature: 8a477f597d28d172789f06886806bc55\n"
                  "# A results cache of replication.compute: `make clean` removes what it holds.\n"
                  "# For information about cache directory tags, see https://bford.info/cachedir/\n")
#: The tag the cache wrote before it had an id line: replaced by one with an id. The tags name
#: the cache's first module, ``replication.compute``: kept, so existing caches stay recognised.
OLD_CACHE_TAG = ("Signature: 8a477f597d28d172789f06886806bc55\n"
                 "# A results cache of replication.compute: `make clean` removes this folder.\n"
                 "# For information about cache directory tags, see https://bford.info/cachedir/\n")
_TAG_ID = re.compile(r"# id: replication\.compute [0-9a-f]{32}\n")


def cache_tag() -> str:
    """A new cache's ``CACHEDIR.TAG``: :data:`CACHE_TAG_HEAD` and a random id line."""
    return f"{CACHE_TAG_HEAD}# id: replication.compute {uuid.uuid4().hex}\n"


def is_cache_tag(text: str) -> bool:
    """Whether ``text`` is a tag replication.pipeline.cache wrote (:func:`cache_tag`)."""
    return (text.startswith(CACHE_TAG_HEAD)
            and _TAG_ID.fullmatch(text[len(CACHE_TAG_HEAD):]) is not None)


#: What joblib writes for a cached function (``func_code.py``) and for each of its
#: results (a folder named by a 32-digit hash holding these): what ``make clean`` removes.
_ENTRY_FILES = ("output.pkl", "metadata.json")


def _made_by_cache(relative: Path) -> bool:
    """Whether the file at ``relative`` (to the cache folder) is one that
    replication.pipeline.cache or joblib writes there: the tag, joblib's ``.gitignore``, a
    lock, a function's code, a result."""
    parts = relative.parts
    if len(parts) == 1:
        return parts[0] in ("CACHEDIR.TAG", ".gitignore")
    if parts[0] == "locks":
        return len(parts) == 2 and parts[1].endswith(".lock")
    name = re.sub(r"\.thread-.*", "", parts[-1])  # joblib's file while it is being written
    if name == "func_code.py":
        return True
    return (name in _ENTRY_FILES and len(parts) >= 3
            and re.fullmatch(r"[0-9a-f]{32}", parts[-2]) is not None)


def clean_cache(folder) -> tuple[list[Path], list[Path]]:
    """Remove the results cache ``folder`` (``make clean``): only what it made, listed.

    ``folder`` must hold a tag this module wrote (:func:`is_cache_tag`: the signature,
    and an id line); anything else is a ``ValueError`` and nothing is removed. Then
    every file of the cache (the tag, joblib's files, locks, results) is removed, and
    the folders that become empty; any other file (a user's, say) is kept with the
    folders above it. Returns (removed files, kept files). A missing folder: nothing.
    """
    folder = Path(folder)
    if not folder.exists():
        return [], []
    tag = folder / "CACHEDIR.TAG"
    if not (folder.is_dir() and not folder.is_symlink() and tag.is_file()
            and is_cache_tag(tag.read_text(errors="replace"))):
        raise ValueError(f"{folder} (MIMESIS_CACHE, or .cache when unset) is not a results "
                         "cache (no CACHEDIR.TAG with the results cache's id): nothing removed")
    removed, kept = [], []
    for path in sorted(folder.rglob("*")):
        if path.is_symlink() or not path.is_dir():
            (removed if not path.is_symlink() and _made_by_cache(path.relative_to(folder))
             else kept).append(path)
    for path in removed:
        if path != tag:
            path.unlink()
    tag.unlink()  # last: an interrupted clean leaves a cache it can clean again
    for path in sorted((p for p in folder.rglob("*") if p.is_dir() and not p.is_symlink()),
                       key=lambda p: len(p.parts), reverse=True):
        with contextlib.suppress(OSError):
            path.rmdir()
    with contextlib.suppress(OSError):
        folder.rmdir()
    return removed, kept


def main(argv=None) -> None:
    """``python -m replication.pipeline.cache_files FOLDER`` (``make clean``): :func:`clean_cache`,
    listing what it removes and what it keeps; a folder that is not a tagged cache exits 1."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        sys.exit("usage: python -m replication.pipeline.cache_files FOLDER")
    folder = Path(os.path.expanduser(argv[0]))
    try:
        removed, kept = clean_cache(folder)
    except (OSError, ValueError) as error:
        sys.exit(f"make clean: {error}")
    if removed:
        tops = sorted({p.relative_to(folder).parts[0] for p in removed})
        print(f"make clean: removed {len(removed)} files of the results cache {folder}: "
              + ", ".join(tops))
    for path in kept:
        print(f"make clean: kept {path}: not made by the results cache")


if __name__ == "__main__":
    main()
