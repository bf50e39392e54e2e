"""The mimesis loop (Inamura Sec. 4.2, 5.3) over several seeds and thresholds.

:mod:`replication.inamura.development_study` runs the loop once, seed
:data:`~replication.inamura.development_study.SEED` and V_th
:data:`~replication.inamura.development_study.V_THRESHOLD`. This module runs it for
every ``(seed, V_th)`` of :data:`RUNS` (each run cached; the headline is the first)
and summarises each run start against end (:func:`run_summary`), with the part of
R that comes from self-training counted: the R of the loop's motions under the
proto-symbols of D^0, learnt from observed motions only (:func:`observed_R`).

``python -m replication.inamura.loop_sweep [--out DIR]`` writes
``development_sweep.csv`` (one row per loop of every run: the columns of
``development.csv`` with ``seed``, ``v_threshold`` and ``R_observed``) and
``development_runs.csv`` (one row per run).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from mimesis import recognize
from replication.inamura import development_study as study
from replication.inamura.command import parse_out
from replication.pipeline.output import csv_writer, write_results
from replication.pipeline.parallel import parallel_map
from robot.whole_body import STEP

#: The runs, ``(seed, V_th)``: five loop seeds at V_th, and the headline seed at V_th
#: -25 %, -10 %, +10 % and +25 % (fixed before any of them ran).
RUNS = (tuple((study.SEED + k, study.V_THRESHOLD) for k in range(5))
        + tuple((study.SEED, round(study.V_THRESHOLD * f, 3)) for f in (0.75, 0.9, 1.1, 1.25)))
#: Loops per block when a run's start is compared with its end.
BLOCK = 10


def observed_R(development, proto_symbols):
    """``(n_loops,)`` R of each loop's executed motion under ``proto_symbols`` (those of D^0,
    learnt from observed motions only): R without the self-training."""
    return np.array([recognize(r.executed, proto_symbols).margin for r in development.records])


def run_summary(development, setup, seed, v_threshold, target=STEP):
    """One row of ``development_runs.csv``: what a run of the loop did, start against end.

    Columns: ``seed``, ``v_threshold``, ``accepted`` (loops), ``self``/``observed``
    (the target's motions in the final database by source), ``within_first`` and
    ``within_last`` (mean within-limit fraction of the first and last :data:`BLOCK`
    loops), ``R_first``/``R_last`` (mean R of the executed motions under the models of
    the loop), ``R_observed_last`` (the last block's under D^0's proto-symbols),
    ``e_theta_first``/``e_theta_last``, ``held_out_recognised`` of ``held_out``
    (human recordings of every behaviour recognised as themselves after the loop),
    ``area_{a,b}_{start,end}_{l,r}`` (stepping elements in areas A and B per leg, at
    t = 0 and after).
    """
    records = development.records
    first, last = records[:BLOCK], records[-BLOCK:]
    after = study.recognition_rows(development.models.proto_symbols, setup["held_out"])
    row = {"seed": seed, "v_threshold": v_threshold,
           "accepted": sum(r.accepted for r in records),
           "self": development.sources[target].count("self"),
           "observed": development.sources[target].count("observed"),
           "within_first": round(float(np.mean([r.within_limit_fraction for r in first])), 4),
           "within_last": round(float(np.mean([r.within_limit_fraction for r in last])), 4),
           "R_first": round(float(np.mean([r.judgement.margin for r in first])), 2),
           "R_last": round(float(np.mean([r.judgement.margin for r in last])), 2),
           "R_observed_last": round(float(np.mean(observed_R(
               SimpleNamespace(records=last), setup["start"].proto_symbols))), 2),
           "e_theta_first": round(float(np.mean([r.judgement.e_theta for r in first])), 4),
           "e_theta_last": round(float(np.mean([r.judgement.e_theta for r in last])), 4),
           "held_out_recognised": sum(r["label"] == r["input"] for r in after),
           "held_out": len(after)}
    for stage, elements in (("start", setup["start"].elements),
                            ("end", development.models.elements)):
        for side in "lr":
            in_a, in_b = study.areas(elements, setup["reference"], side, target=target)
            row[f"area_a_{stage}_{side}"] = len(in_a)
            row[f"area_b_{stage}_{side}"] = len(in_b)
    return row


def _sweep_run(seed, v_threshold):
    """``(loop rows, summary row)`` of one run of :data:`RUNS`."""
    development, setup = study.run(seed=seed, v_threshold=v_threshold)
    rows = study.loop_rows(development, seed=seed, v_threshold=v_threshold)
    for row, r in zip(rows, observed_R(development, setup["start"].proto_symbols), strict=True):
        row["R_observed"] = round(float(r), 2)
    return rows, run_summary(development, setup, seed, v_threshold)


def sweep(runs=RUNS):
    """``(loop rows, summary rows)`` of every run, over both cores (each run cached)."""
    from replication.inamura import loop_sweep  # by name, also when run as __main__: the
    done = parallel_map(loop_sweep._sweep_run, list(runs),  # workers import it, sources kept
                        desc="mimesis loop sweep")
    return [row for rows, _ in done for row in rows], [summary for _, summary in done]


def main(argv=None):
    out = parse_out(argv, "python -m replication.inamura.loop_sweep",
                    "Inamura Sec. 5.3 over seeds and thresholds: write development_sweep.csv "
                    "and development_runs.csv")
    loops, summaries = sweep()
    for path in write_results(out, {"development_sweep.csv": csv_writer(loops),
                                    "development_runs.csv": csv_writer(summaries)}):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
