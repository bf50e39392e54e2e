"""The GA study of chapter 11 summarised: medians over seeds, and the GA against averaging.

The rows are :func:`replication.inamura.generation_study.generation_rows` (methods
``dp``, ``ga``, ``ga_long``, ``averaging``) and, for the ablations,
:func:`~replication.inamura.generation_study.ablation_rows`: one dict per (behaviour,
method, seed) with ``log_likelihood`` and ``fitness`` (nats), ``gap_to_dp`` and
``gap_to_bound`` (nats), ``e_theta`` (rad) and ``generations``.
"""

from __future__ import annotations

import numpy as np

from replication.inamura.generation_study import BEHAVIOURS

#: Chapter 11's table per behaviour: (method, key) of each column after the behaviour.
BEHAVIOUR_COLUMNS = (("ga", "log_likelihood"), ("ga", "gap_to_dp"), ("ga", "gap_to_bound"),
                     ("ga_long", "gap_to_dp"), ("averaging", "log_likelihood"),
                     ("dp", "e_theta"), ("ga", "e_theta"), ("ga_long", "e_theta"),
                     ("averaging", "e_theta"))


def median_of(rows, method, key, behaviours=BEHAVIOURS) -> float:
    """The median of ``key`` over the rows of ``method`` and ``behaviours``; a ``ValueError``
    naming them if there is none."""
    values = [r[key] for r in rows if r["method"] == method and r["behaviour"] in behaviours]
    if not values:
        raise ValueError(f"no row of method {method!r} for behaviours {tuple(behaviours)}")
    return float(np.median(values))


def behaviour_table(rows, behaviours=BEHAVIOURS) -> list[tuple]:
    """One row per behaviour: the medians over seeds of :data:`BEHAVIOUR_COLUMNS`."""
    return [(b, *(median_of(rows, m, k, (b,)) for m, k in BEHAVIOUR_COLUMNS))
            for b in behaviours]


def per_behaviour(runs, methods, key="gap_to_dp", behaviours=BEHAVIOURS) -> list[tuple]:
    """One row per behaviour: the median of ``key`` for each GA of ``methods``."""
    return [(b, *(median_of(runs, m, key, (b,)) for m in methods)) for b in behaviours]


def above_averaging(rows, runs, method) -> float:
    """The share (0-1) of ``method``'s runs in ``runs`` whose log P beats averaging's (in
    ``rows``) for the same behaviour and seed."""
    averaging = {(r["behaviour"], r["seed"]): r["log_likelihood"] for r in rows
                 if r["method"] == "averaging"}
    hits = [r["log_likelihood"] > averaging[(r["behaviour"], r["seed"])]
            for r in runs if r["method"] == method]
    if not hits:
        raise ValueError(f"no run of method {method!r}")
    return float(np.mean(hits))


def study_text(rows) -> str:
    """The sentence under the table per behaviour: the GA's gaps to the DP path, its share
    above averaging, and how long the long GA ran."""
    gaps = [r["gap_to_dp"] for r in rows if r["method"] == "ga"]
    long_runs = [r["generations"] for r in rows if r["method"] == "ga_long"]
    return (f"GA - DP path over every behaviour and seed: {min(gaps):.1f} to {max(gaps):.1f} "
            f"nats; GA above averaging in log P: {above_averaging(rows, rows, 'ga'):.0%} of "
            f"the behaviour-seed pairs; the long GA stopped after {min(long_runs)}-"
            f"{max(long_runs)} generations")


def ablation_table(rows, runs, methods) -> list[tuple]:
    """One row per GA of ``methods`` over ``runs`` (the study's and the ablations' rows):
    median log P, GA - DP, E_theta and generations, and the % above averaging."""
    return [(m, median_of(runs, m, "log_likelihood"), median_of(runs, m, "gap_to_dp"),
             median_of(runs, m, "e_theta"), median_of(runs, m, "generations"),
             100 * above_averaging(rows, runs, m)) for m in methods]


def ablation_texts(runs, methods) -> list[str]:
    """The two sentences under the ablation tables: runs below the DP path, and how far the
    no-exit GA's own fitness lies above the with-exit likelihood."""
    below = [r for r in runs if r["method"] in methods and r["gap_to_dp"] < 0]
    no_exit = [r["fitness"] - r["log_likelihood"] for r in runs if r["method"] == "ga_no_exit"]
    return [f"{len(below)} of {sum(r['method'] in methods for r in runs)} runs of the four GAs "
            "end below the DP path's likelihood.",
            "Without the exit the GA maximises a different objective: its own fitness exceeds "
            f"the with-exit likelihood of the same labels by {min(no_exit):.1f}-"
            f"{max(no_exit):.1f} nats over the {len(no_exit)} runs."]
