"""Writing results: whole sets of files, or nothing (issue 11), and CSV tables.

Every results writer of the project (``python -m replication reproduce``, the
Inamura studies, the instruction sessions) goes through :func:`write_results`:
the output folder is checked before any computing (:func:`check_out_dir`),
every file is written into a temporary folder beside it, and the set is moved
into place only when all of it is written, all of it or none (a target that
cannot be replaced, an immutable file say, puts back what had moved), so a
failed or interrupted run leaves the previous set as it was.
"""

from __future__ import annotations

import csv
import glob
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from robot.files import remove_litter, replace_all

#: Where the commands write their results by default: the committed set (data/README.md).
RESULTS_DIR = Path(__file__).resolve().parents[2] / "data" / "results"
#: A results writer: writes one file at the path it is given.
Writer = Callable[[Path], object]


def check_out_dir(out_dir) -> Path:
    """``out_dir`` as an absolute path, if results can be written there; a ``ValueError`` if not.

    The folder must be named (an empty name is refused: it would mean the current
    folder), be a folder (or not exist yet, under a folder) whose parent takes a
    temporary folder (see :func:`write_results`); ``~`` is expanded. Nothing is left
    behind; staging folders that interrupted earlier writes left beside it (of processes
    that are gone) are removed.
    """
    if not str(out_dir).strip():
        raise ValueError(f"results folder {str(out_dir)!r} is empty; name a folder "
                         "(e.g. data/results)")
    out_dir = Path(out_dir).expanduser().absolute()
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"results folder {out_dir} exists and is not a folder")
    existing = out_dir.parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"results folder {out_dir} cannot be created: {existing} is not a folder")
    if out_dir.parent.is_dir():
        prefix = f".{out_dir.name}.new-"
        remove_litter(out_dir.parent, f"{glob.escape(prefix)}*", lambda name: _staging_pid(
            name[len(prefix):]))
    try:
        Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.check-", dir=existing)).rmdir()
        if out_dir.exists():
            tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-check-").close()
    except OSError as error:
        raise ValueError(f"results folder {out_dir} is not writable: {error}") from None
    return out_dir


def _staging_pid(tail: str):
    """The process id in the tail ``PID-XXXXXXXX`` of a staging folder's name."""
    pid = tail.split("-", 1)[0]
    return int(pid) if pid.isdigit() and "-" in tail else None


def check_out_option(parser, out_dir) -> Path:
    """:func:`check_out_dir` of a command line's ``--out``: a folder results cannot be written
    to is a usage error of the ``argparse`` ``parser`` (exit 2) naming it."""
    try:
        return check_out_dir(out_dir)
    except ValueError as error:
        parser.error(f"--out: {error}")


def check_data_option(parser, load_manifest) -> None:
    """The data a command line reads, checked before any computing: ``load_manifest()``
    (a dataset's manifest reader, e.g. :func:`robot.demonstrations.load_manifest`) must
    succeed; if the data are missing or malformed, the ``argparse`` ``parser`` exits 1
    with the reader's message (which names the file and the command regenerating it)."""
    try:
        load_manifest()
    except (OSError, ValueError) as error:
        parser.exit(1, f"{parser.prog}: error: {error}\n")


def write_results(out_dir, writers: dict[str, Writer]) -> list[Path]:
    """Write a set of result files into ``out_dir``, whole or not at all; returns their paths.

    ``writers`` maps each file name to a function writing that file at the
    path it is given. All are written into a temporary folder next to
    ``out_dir`` (same file system); only when every one has succeeded are
    they moved into ``out_dir``, all of them or none
    (:func:`robot.files.replace_all`, interrupts held off). If any writer fails
    (disk full, file-size limit, an error, Ctrl-C) or any target cannot be
    replaced (an immutable file), the temporary folder is removed and ``out_dir``
    keeps its previous files byte for byte. Files of ``out_dir`` not in the set
    are left as they are.
    """
    if not writers:
        raise ValueError("no result files to write")
    for name in writers:
        if Path(name).name != name or name.startswith("."):
            raise ValueError(f"result file name {name!r} must be a plain file name")
    out_dir = check_out_dir(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.new-{os.getpid()}-",
                                    dir=out_dir.parent))
    try:
        for name, write in writers.items():
            write(staging / name)
            if not (staging / name).is_file():
                raise RuntimeError(f"the writer of {name} wrote no file")
        out_dir.mkdir(exist_ok=True)
        (staging / ".aside").mkdir()
        replace_all([(staging / name, out_dir / name) for name in writers], staging / ".aside")
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out_dir / name for name in writers]


def write_csv(path, rows: list[dict], columns=None) -> Path:
    """Write ``rows`` (dicts with the same keys) to ``path`` as CSV, whole or not at all;
    returns the path.

    ``columns`` names the header when there may be no rows (a header-only file).
    """
    if not rows and columns is None:
        raise ValueError(f"no rows to write to {path}")
    keys = list(rows[0]) if rows else list(columns)
    if columns is not None and list(columns) != keys:
        raise ValueError(f"{path}: columns {list(columns)} are not the rows' {keys}")
    for number, row in enumerate(rows):
        if list(row) != keys:
            raise ValueError(f"{path}: row {number} has columns {list(row)}, not {keys}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # written beside the target and moved over it: a failure never leaves half a file
    with tempfile.NamedTemporaryFile("w", newline="", dir=path.parent, delete=False,
                                     prefix=f".{path.name}.", suffix=".tmp") as stream:
        try:
            writer = csv.DictWriter(stream, fieldnames=keys, lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows)
        except BaseException:
            stream.close()
            os.unlink(stream.name)
            raise
    os.replace(stream.name, path)
    return path


def csv_writer(rows, columns=None) -> Writer:
    """A :data:`Writer` of ``rows`` as CSV (see :func:`write_csv`)."""
    return lambda path: write_csv(path, rows, columns)
