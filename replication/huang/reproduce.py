"""Regenerate Tables I-IV and Figures 6, 7, 9, 10 into ``data/results/`` without the book.

``python -m replication reproduce`` first runs the positive controls of both
scenarios (:mod:`replication.huang.controls`). If a scenario's controls fail in the
tables' scene, it refuses (:class:`~replication.huang.controls.ControlsFailed`, naming
each failing control, its primitive and its count) and writes nothing: such
tables would measure the instrument, not the method. With ``ungated=True``
(``--ungated``) it goes on, and the set's ``gate.txt`` says that the tables were
computed although the gate failed. Past the gate, it trains the four proto symbols on
the demonstrations, runs both scenarios on the iCub (:mod:`replication.huang.experiment`)
and writes the tables as CSV and the figures as PNG, so that results can be
diffed and reused. A results set is never part gated and part ungated: with one
scenario failing, none of the tables is written. Every value is computed; the
paper's appear only in the ``paper_*`` columns, read from ``data/paper/``. Heavy
work is read from the results cache (:mod:`replication.pipeline.cache`) when the book or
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

from replication.huang.claims import paper_claims
from replication.huang.controls import (
    ControlsFailed,
    control_rows,
    controls,
    gate_failures,
    gate_report,
    gate_rows,
)
from replication.huang.effect_lines import effect_summary
from replication.huang.experiment import (
    run_scenario,
    success_map,
)
from replication.huang.learning_figures import result_figures
from replication.huang.robustness import robustness
from replication.huang.scenarios import GENERATION_SEEDS, SCENARIOS
from replication.huang.scene_sensitivity import scene_sensitivity
from replication.huang.tables import (
    CSV_COLUMNS,
    arrival_rows,
    map_rows,
    paper_self_check,
    robustness_counts,
    robustness_rows,
    seeds_rows,
    sensitivity_counts,
    sensitivity_rows,
    support_rows,
    testing_rows,
    threshold_summary,
    training_rows,
)
from replication.pipeline.output import (
    RESULTS_DIR,
    Writer,
    check_out_dir,
    csv_writer,
    write_results,
)


def result_tables(seeds=GENERATION_SEEDS) -> dict[str, list[dict]]:
    """Every CSV of ``data/results/`` by file name, from the cached experiments."""
    tables: dict[str, list[dict]] = {"seeds.csv": [], "robustness.csv": [],
                                     "robustness_counts.csv": [], "thresholds.csv": [],
                                     "claims.csv": [], "scene_sensitivity.csv": [],
                                     "scene_sensitivity_counts.csv": [], "palm_arrival.csv": [],
                                     "support.csv": [], "controls.csv": [],
                                     "controls_gate.csv": []}
    lines = []
    for name, scenario in SCENARIOS.items():
        checked = controls(name)  # first: the gate decides what the claims can say
        result = run_scenario(name, seeds)
        training, testing = scenario.tables
        tables[f"table{training}.csv"] = training_rows(result)
        tables[f"table{testing}.csv"] = testing_rows(result)
        tables[f"paper_check_table{testing}.csv"] = paper_self_check(name)
        tables[f"success_map_{name}.csv"] = map_rows(success_map(name), scenario.quantity)
        tables["seeds.csv"] += seeds_rows(result)
        tables["robustness.csv"] += robustness_rows(robustness(name, seeds))
        tables["robustness_counts.csv"] += robustness_counts(robustness(name, seeds))
        tables["claims.csv"] += paper_claims(result, robustness(name, seeds), checked)
        tables["controls.csv"] += control_rows(checked)
        tables["controls_gate.csv"] += gate_rows(checked)
        tables["thresholds.csv"] += threshold_summary(result)
        cells = scene_sensitivity(name)
        tables["scene_sensitivity.csv"] += sensitivity_rows(cells, name)
        tables["scene_sensitivity_counts.csv"] += sensitivity_counts(cells, name)
        tables["palm_arrival.csv"] += arrival_rows(result)
        tables["support.csv"] += support_rows(result, robustness(name, seeds))
        lines.append(effect_summary(result))
    tables["effect_lines.csv"] = lines
    return tables


def _figure_writer(figure) -> Writer:
    return lambda path: figure.savefig(path, dpi=100, metadata={"Software": None})


def results_set(renders=True, seeds=GENERATION_SEEDS, ungated=False) -> dict[str, Writer]:
    """Compute (or read from the cache) every table and figure; their writers by file name.

    The positive controls come first: :class:`~replication.huang.controls.ControlsFailed` if
    a scenario's fail and not ``ungated``, before any table is computed.
    """
    checked = {name: controls(name) for name in SCENARIOS}
    failures = gate_failures(checked)
    if failures and not ungated:
        raise ControlsFailed(failures)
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
