"""Regenerate Tables I-IV and Figures 6, 7, 9, 10 into ``data/results/`` without the book.

``python -m replication reproduce`` trains the four proto symbols on the
demonstrations, runs both scenarios on the iCub (:mod:`replication.experiments`)
and writes the tables as CSV and the figures as PNG, so that results can be
diffed and reused. Every value is computed; the paper's appear only in the
``paper_*`` columns, read from ``data/paper/``. Heavy work is read from the
results cache (:mod:`replication.compute`) when the book or an earlier run
computed it.

Results are written whole or not at all (:func:`write_results`): the output
folder is checked before any computing, every file is written into a
temporary folder beside it, and the set is moved into place only when all of
it is written, so a failed or interrupted run leaves the previous set as it
was.
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
from collections.abc import Callable
from pathlib import Path

import matplotlib

from replication.experiments import GENERATION_SEEDS
from replication.learning_figures import result_figures
from replication.results import CSV_COLUMNS, result_tables, write_csv

RESULTS_DIR = Path(__file__).resolve().parents[1] / "data" / "results"

#: A results writer: writes one file at the path it is given.
Writer = Callable[[Path], object]


def check_out_dir(out_dir) -> Path:
    """``out_dir`` as an absolute path, if results can be written there; a ``ValueError`` if not.

    The folder must be a folder (or not exist yet, under a folder) whose parent
    takes a temporary folder (see :func:`write_results`). Nothing is left behind.
    """
    out_dir = Path(out_dir).expanduser().absolute()
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"results folder {out_dir} exists and is not a folder")
    existing = out_dir.parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"results folder {out_dir} cannot be created: {existing} is not a folder")
    try:
        Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.check-", dir=existing)).rmdir()
        if out_dir.exists():
            tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-check-").close()
    except OSError as error:
        raise ValueError(f"results folder {out_dir} is not writable: {error}") from None
    return out_dir


def write_results(out_dir, writers: dict[str, Writer]) -> list[Path]:
    """Write a set of result files into ``out_dir``, whole or not at all; returns their paths.

    ``writers`` maps each file name to a function writing that file at the
    path it is given. All are written into a temporary folder next to
    ``out_dir`` (same file system); only when every one has succeeded are
    they moved into ``out_dir``, with interrupts held off while they move. If
    any writer fails (disk full, file-size limit, an error, Ctrl-C), the
    temporary folder is removed and ``out_dir`` keeps its previous files byte
    for byte. Files of ``out_dir`` not in the set are left as they are.
    """
    if not writers:
        raise ValueError("no result files to write")
    for name in writers:
        if Path(name).name != name or name.startswith("."):
            raise ValueError(f"result file name {name!r} must be a plain file name")
    out_dir = check_out_dir(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.new-", dir=out_dir.parent))
    try:
        for name, write in writers.items():
            write(staging / name)
            if not (staging / name).is_file():
                raise RuntimeError(f"the writer of {name} wrote no file")
        out_dir.mkdir(exist_ok=True)
        held = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        try:
            for name in writers:
                os.replace(staging / name, out_dir / name)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out_dir / name for name in writers]


def _figure_writer(figure) -> Writer:
    return lambda path: figure.savefig(path, dpi=100, metadata={"Software": None})


def _csv_writer(rows, columns=None) -> Writer:
    return lambda path: write_csv(path, rows, columns)


def results_set(renders=True, seeds=GENERATION_SEEDS) -> dict[str, Writer]:
    """Compute (or read from the cache) every table and figure; their writers by file name."""
    matplotlib.use("Agg")
    writers = {name: _csv_writer(rows, CSV_COLUMNS.get(name))
               for name, rows in result_tables(seeds).items()}
    writers.update({name: _figure_writer(figure)
                    for name, figure in result_figures(seeds, renders).items()})
    return writers


def reproduce(out_dir=RESULTS_DIR, renders=True, progress=True, seeds=GENERATION_SEEDS
              ) -> list[Path]:
    """Check ``out_dir``, compute everything, write it there whole; returns the files written.

    ``seeds`` are the generation seeds (default the book's five); ``progress`` is kept for
    the callers (the sweeps show a progress bar only on a terminal).
    """
    out_dir = check_out_dir(out_dir)
    return write_results(out_dir, results_set(renders=renders, seeds=seeds))
