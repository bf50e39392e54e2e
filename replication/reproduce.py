"""Regenerate Tables I-IV and Figures 6, 7, 9, 10 into ``data/results/`` without the book.

``python -m replication reproduce`` first runs the positive controls of both
scenarios (:mod:`replication.controls`). If a scenario's controls fail in the
tables' scene, it refuses (:class:`~replication.controls.ControlsFailed`, naming
each failing control, its primitive and its count) and writes nothing: such
tables would measure the instrument, not the method. With ``ungated=True``
(``--ungated``) it goes on, and the set's ``gate.txt`` says that the tables were
computed although the gate failed. Past the gate, it trains the four proto symbols on
the demonstrations, runs both scenarios on the iCub (:mod:`replication.experiments`)
and writes the tables as CSV and the figures as PNG, so that results can be
diffed and reused. A results set is never part gated and part ungated: with one
scenario failing, none of the tables is written. Every value is computed; the
paper's appear only in the ``paper_*`` columns, read from ``data/paper/``. Heavy
work is read from the results cache (:mod:`replication.compute`) when the book or
an earlier run computed it.

Results are written whole or not at all (:func:`write_results`): the output
folder is checked before any computing, every file is written into a
temporary folder beside it, and the set is moved into place only when all of
it is written, so a failed or interrupted run leaves the previous set as it
was.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

from replication.controls import ControlsFailed, controls, gate_failures, gate_report
from replication.experiments import GENERATION_SEEDS, SCENARIOS
from replication.learning_figures import result_figures
from replication.output import Writer, check_out_dir, csv_writer, write_results
from replication.results import CSV_COLUMNS, result_tables

RESULTS_DIR = Path(__file__).resolve().parents[1] / "data" / "results"

def _figure_writer(figure) -> Writer:
    return lambda path: figure.savefig(path, dpi=100, metadata={"Software": None})


def results_set(renders=True, seeds=GENERATION_SEEDS, ungated=False) -> dict[str, Writer]:
    """Compute (or read from the cache) every table and figure; their writers by file name.

    The positive controls come first: :class:`~replication.controls.ControlsFailed` if a
    scenario's fail and not ``ungated``, before any table is computed.
    """
    checked = {name: controls(name) for name in SCENARIOS}
    if gate_failures(checked) and not ungated:
        raise ControlsFailed(gate_failures(checked))
    matplotlib.use("Agg")
    report = gate_report(checked, ungated)
    writers = {"gate.txt": lambda path: path.write_text(report)}
    writers |= {name: csv_writer(rows, CSV_COLUMNS.get(name))
               for name, rows in result_tables(seeds).items()}
    writers.update({name: _figure_writer(figure)
                    for name, figure in result_figures(seeds, renders).items()})
    return writers


def reproduce(out_dir=RESULTS_DIR, renders=True, progress=True, seeds=GENERATION_SEEDS,
              ungated=False) -> list[Path]:
    """Check ``out_dir``, compute everything, write it there whole; returns the files written.

    ``seeds`` are the generation seeds (default the book's five); ``progress`` is kept for
    the callers (the sweeps show a progress bar only on a terminal); ``ungated``: compute
    the tables even if the positive controls fail (see the module's docstring).
    """
    out_dir = check_out_dir(out_dir)
    return write_results(out_dir, results_set(renders=renders, seeds=seeds, ungated=ungated))
