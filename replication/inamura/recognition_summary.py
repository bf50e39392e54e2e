"""Chapter 9's reading of the leave-one-out folds: each variant's R, and how flat a row is.

``folds`` are :func:`replication.inamura.recognition.leave_one_out`'s (one
:class:`~replication.inamura.recognition.Fold` per held-out repetition); R and the
log-likelihoods are in nats.
"""

from __future__ import annotations

import numpy as np

from replication.inamura.recognition import (
    accuracy,
    held_out_acceptance,
    known_and_unknown_R,
    threshold,
)
from robot.whole_body import UNKNOWN

#: The columns of :func:`variant_row`.
VARIANT_COLUMNS = ("model", "known recognised (%)", "known R: min", "median", "unknown R: max",
                   "unknown taken for", "threshold", "known accepted", "of", "unknown rejected",
                   "of")


def variant_row(name, folds) -> tuple:
    """One row of :data:`VARIANT_COLUMNS`: recognition over the folds, the spread of the known
    and unknown inputs' R, what the unknown input was taken for, and the threshold's counts
    (:func:`~replication.inamura.recognition.threshold`)."""
    known, unknown = known_and_unknown_R(folds)
    r_min = threshold(folds)
    labels = sorted({f.labels[f.inputs.index(UNKNOWN)] for f in folds})
    return (name, 100 * accuracy(folds), known.min(), np.median(known), unknown.max(),
            ", ".join(labels), r_min, int((known >= r_min).sum()), known.size,
            int((unknown < r_min).sum()), unknown.size)


def held_out_text(variants) -> str:
    """Each variant's folds judged by the threshold of the other folds, as one sentence."""
    parts = [f"{name}: {a} of {k} known inputs accepted, {r} of {u} unknown rejected"
             for name, (a, k, r, u) in ((n, held_out_acceptance(f)) for n, f in variants.items())]
    return "Each fold judged by the threshold of the other nine folds: " + "; ".join(parts) + "."


def median_R(folds, inputs) -> np.ndarray:
    """The median over the folds of each input's R, in the order of ``inputs``."""
    return np.array([np.median([f.R[f.inputs.index(b)] for f in folds]) for b in inputs])


def flatness(log_likelihoods) -> float:
    """How flat one input's row of log-likelihoods is: (max - min) / |mean|."""
    row = np.asarray(log_likelihoods)
    return np.ptp(row) / abs(row.mean())


def separation(folds) -> float:
    """The smallest known R over the folds divided by the largest unknown R."""
    known, unknown = known_and_unknown_R(folds)
    return known.min() / unknown.max()


def flatness_text(folds, paper, post_hoc) -> str:
    """Chapter 9's paragraph under the median R: the threshold, the separation of known from
    unknown R (ours, the paper's, the post-hoc codebook's), and the unknown row's flatness."""
    flat = [flatness(f.log_likelihoods[f.inputs.index(UNKNOWN)]) for f in folds]
    unknown = paper.inputs.index(UNKNOWN)
    paper_known = np.delete(paper.R, unknown).min()
    return (
        f"Headline codebook: median R over the ten folds (bars; dashed: the threshold "
        f"{threshold(folds):.0f} nats). The smallest known R is {separation(folds):.2f} times "
        f"the largest unknown R (paper: {paper_known / paper.R[unknown]:.0f} times). The "
        f"unknown row's spread, (max - min) / |mean| of its six log-likelihoods: "
        f"{min(flat):.3f}-{max(flat):.3f} over the folds (paper: "
        f"{flatness(paper.log_likelihoods[unknown]):.3f}). Under the post-hoc codebook the "
        f"smallest known R is {separation(post_hoc):.0f} times the largest unknown R.")
