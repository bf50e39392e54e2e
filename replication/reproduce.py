"""Regenerate Tables I-IV and Figures 6, 7, 9, 10 into ``data/results/`` without the book.

``python -m replication reproduce`` trains the four proto symbols on the
demonstrations, runs both scenarios on the iCub (:mod:`replication.experiments`)
and writes the tables as CSV and the figures as PNG, so that results can be
diffed and reused. Every value is computed; the paper's appear only in the
``paper_*`` columns, read from ``data/paper/``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

from replication.experiments import GENERATION_SEEDS
from replication.learning_figures import result_figures
from replication.results import CSV_COLUMNS, result_tables, write_csv

RESULTS_DIR = Path(__file__).resolve().parents[1] / "data" / "results"


def reproduce(out_dir=RESULTS_DIR, renders=True, progress=True, seeds=GENERATION_SEEDS
              ) -> list[Path]:
    """Run everything (or read it from the results cache) and write it to ``out_dir``.

    ``seeds`` are the generation seeds (default the book's five). Returns the files written.
    """
    matplotlib.use("Agg")
    out_dir = Path(out_dir)
    written = [write_csv(out_dir / name, rows, CSV_COLUMNS.get(name))
               for name, rows in result_tables(seeds).items()]
    for name, figure in result_figures(seeds, renders).items():
        path = out_dir / name
        figure.savefig(path, dpi=100, metadata={"Software": None})
        written.append(path)
    return written
