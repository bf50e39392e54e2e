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

from replication.experiments import SCENARIOS, run_scenario, train_models
from replication.learning_figures import keyframe_figure, regression_figure
from replication.results import (
    effect_summary,
    paper_self_check,
    testing_rows,
    training_rows,
    write_csv,
)
from robot.confirmation import trial_pool
from robot.icub import load_icub

RESULTS_DIR = Path(__file__).resolve().parents[1] / "data" / "results"
#: The paper's figure numbers of each scenario: (regression, renders).
FIGURES = {"size": (6, 7), "height": (9, 10)}


def reproduce(out_dir=RESULTS_DIR, renders=True, progress=True) -> list[Path]:
    """Run everything and write it to ``out_dir``; returns the files written."""
    matplotlib.use("Agg")
    out_dir = Path(out_dir)
    models = train_models()
    body = load_icub()
    written = []
    effects = []
    pool = trial_pool()
    try:
        for name, scenario in SCENARIOS.items():
            result = run_scenario(name, models=models, body=body, pool=pool, progress=progress)
            training, testing = scenario.tables
            written.append(write_csv(out_dir / f"table{training}.csv", training_rows(result)))
            written.append(write_csv(out_dir / f"table{testing}.csv", testing_rows(result)))
            written.append(write_csv(out_dir / f"paper_check_table{testing}.csv",
                                     paper_self_check(name)))
            effects.append(effect_summary(result))
            regression, frames = FIGURES[name]
            figures = [(regression, regression_figure)]
            if renders:
                figures.append((frames, keyframe_figure))
            for number, draw in figures:
                path = out_dir / f"fig{number}.png"
                draw(result).savefig(path, dpi=100, metadata={"Software": None})
                written.append(path)
    finally:
        pool.shutdown()
    written.append(write_csv(out_dir / "effect_lines.csv", effects))
    return written
