"""The rows of ``data/results/inamura/``: Table 1 (one fold and every fold) and Fig. 8.

``python -m replication.inamura [--out DIR]`` recomputes and writes them:

* ``table1.csv``: the fold that holds out the last repetition, discrete
  proto-symbols, elements from the six known behaviours (the headline codebook,
  :data:`~replication.inamura.recognition.HEADLINE`): columns ``input``, one
  per proto-symbol (log-likelihood, nats), ``R``, then the recognised ``label``
  and the paper's R (``paper_R``) for comparison;
* ``table1_folds.csv``: every fold of every variant (``model``, ``codebook``,
  ``holdout``), the same columns;
* ``table1_floor.csv``: for every fold of the discrete variants, the share of each
  cell's score paid by the emission floor (``model``, ``codebook``, ``holdout``,
  ``input``, one column per proto-symbol, in [0, 1]);
* ``nodes.csv``: ``generator, data, nodes, seed, e_theta`` (radians) of Sec. 5.4.

``claims.csv`` is written after them by :func:`replication.inamura.claims.write`.
"""

from __future__ import annotations

from replication.inamura.command import RESULTS_DIR
from replication.inamura.nodes import nodes_rows
from replication.inamura.paper import paper_table1
from replication.inamura.recognition import HEADLINE, leave_one_out
from replication.pipeline.output import (
    check_out_dir,
    csv_writer,
    write_results,
)
from robot.whole_body import KNOWN, N_REPETITIONS, UNKNOWN, load_all

#: The variants of Table 1: (model, codebook).
VARIANTS = (("discrete", "known"), ("discrete", "shared"), ("discrete", "observed"),
            ("continuous", "none"))


def fold_rows(fold, paper=None, floor=False, **extra):
    """One dict per input of a :class:`~replication.inamura.recognition.Fold`.

    ``floor``: the floor shares (``fold.floor_shares``) instead of the scores, R and label.
    """
    rows = []
    for k, name in enumerate(fold.inputs):
        row = {**extra, "input": name}
        if floor:
            row.update({m: round(float(v), 4) for m, v in zip(fold.proto_symbols,
                                                               fold.floor_shares[k], strict=True)})
            rows.append(row)
            continue
        row.update({m: round(float(v), 3) for m, v in zip(fold.proto_symbols,
                                                           fold.log_likelihoods[k], strict=True)})
        row.update({"R": round(float(fold.R[k]), 3), "label": fold.labels[k]})
        if paper is not None:
            row["paper_R"] = float(paper.R[paper.inputs.index(name)])
        rows.append(row)
    return rows


def all_folds(data):
    """``{(model, codebook): [Fold]}`` of every variant of :data:`VARIANTS` (cached)."""
    return {v: leave_one_out(data, v[0], v[1] if v[1] != "none" else HEADLINE)
            for v in VARIANTS}


def compute(data=None):
    """``{file name: rows}`` of every result file."""
    data = load_all(KNOWN + (UNKNOWN,)) if data is None else data
    paper = paper_table1()
    folds = all_folds(data)
    last = folds[VARIANTS[0]][-1]
    assert VARIANTS[0] == ("discrete", HEADLINE) and last.holdout == N_REPETITIONS
    every = [row for (model, codebook), fs in folds.items() for f in fs
             for row in fold_rows(f, model=model, codebook=codebook, holdout=f.holdout)]
    floor = [row for (model, codebook), fs in folds.items() if model == "discrete"
             for f in fs
             for row in fold_rows(f, floor=True, model=model, codebook=codebook,
                                  holdout=f.holdout)]
    return {"table1.csv": fold_rows(last, paper), "table1_folds.csv": every,
            "table1_floor.csv": floor, "nodes.csv": nodes_rows(data)}


def write(out_dir=RESULTS_DIR):
    """Compute every result and write it under ``out_dir``; returns the paths.

    The folder is checked before computing, and the files are written as one set
    (:func:`replication.pipeline.output.write_results`): a failure leaves the previous
    files as they were.
    """
    out_dir = check_out_dir(out_dir)
    tables = compute()
    return write_results(out_dir, {name: csv_writer(rows) for name, rows in tables.items()})
