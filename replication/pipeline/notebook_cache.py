"""The book's notebook cache emptied when the library, the data or the pins changed.

    python -m replication.pipeline.notebook_cache FOLDER    # as `make book` does
"""

from __future__ import annotations

import hashlib
import shutil
import sys
from pathlib import Path

from replication.pipeline.cache import ROOT, hash_file

#: What every notebook's outputs may depend on besides its own cells: the library, the
#: data and the pinned environment (see :func:`guard_notebook_cache`).
BOOK_SOURCES = ("mimesis", "robot", "replication", "data", "requirements.txt",
                "requirements-book.txt", "pyproject.toml")


def sources_stamp(root=ROOT, sources=BOOK_SOURCES) -> str:
    """A hash of every file under ``sources`` (paths relative to ``root``), by content."""
    root = Path(root)
    digest = hashlib.sha256()
    for entry in sources:
        path = root / entry
        files = sorted(path.rglob("*")) if path.is_dir() else [path]
        for file in files:
            name = file.relative_to(root)
            if file.is_file() and not any(p.startswith(".") or p == "__pycache__"
                                          for p in name.parts):
                digest.update(f"{name.as_posix()}={hash_file(file)}\n".encode())
    return digest.hexdigest()


#: What jupyter-cache keeps in its folder: its database (with SQLite's journal beside it
#: while a write is under way), the database's version and the executed notebooks.
NOTEBOOK_CACHE = ("global.db", "global.db-journal", "__version__.txt", "executed")


def _is_notebook_cache(folder: Path) -> bool:
    """Whether ``folder`` (a directory) is empty or holds a jupyter-cache and nothing else."""
    names = {p.name for p in folder.iterdir()}
    return not names or ("global.db" in names and names <= set(NOTEBOOK_CACHE))


def guard_notebook_cache(folder, root=ROOT) -> bool:
    """Empty the book's notebook cache (jupyter-cache in ``folder``) if the sources changed.

    jupyter-cache keys a notebook by its own cells only; a notebook's outputs
    also depend on the library, the data and the environment. The stamp of
    those (:func:`sources_stamp`) is kept beside the cache; when it differs,
    the cache is removed so that every notebook is executed again (reading
    unchanged heavy results from this module's cache). Returns whether it was
    emptied. A ``ValueError`` if ``folder`` exists and is neither empty nor a
    jupyter-cache folder (nothing is removed then).
    """
    folder = Path(folder)
    if folder.exists() and not (folder.is_dir() and _is_notebook_cache(folder)):
        raise ValueError(f"{folder} is neither empty nor a jupyter-cache folder (global.db, "
                         "__version__.txt, executed/): not removed")
    stamp = folder.with_name(folder.name + ".sources")
    current = sources_stamp(root)
    if stamp.is_file() and stamp.read_text() == current and folder.exists():
        return False
    shutil.rmtree(folder, ignore_errors=True)
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(current)
    return True


def main(argv=None) -> None:
    """``python -m replication.pipeline.notebook_cache FOLDER`` (``make book``)."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        sys.exit("usage: python -m replication.pipeline.notebook_cache FOLDER")
    try:
        emptied = guard_notebook_cache(argv[0])
    except (OSError, ValueError) as error:
        sys.exit(f"replication.pipeline.notebook_cache: {error}")
    if emptied:
        print(f"{argv[0]}: sources changed (or no cache yet): every notebook runs")


if __name__ == "__main__":
    main()
