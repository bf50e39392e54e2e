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
from robot import whole_body as wb
from robot.whole_body import KNOWN, UNKNOWN

#: The columns of :func:`data_rows`.
DATA_COLUMNS = ("behaviour", "role", "repetitions", "shortest (s)", "longest (s)",
                "deepest knee flexion (deg)", "values clamped at a joint limit (%)")
#: The columns of :func:`proto_symbol_rows`.
PROTO_SYMBOL_COLUMNS = ("proto-symbol", "nodes", "EM iterations", "converged",
                        "emission cells above 10 x floor", "expected duration (s)")
#: The columns of :func:`variant_row`.
VARIANT_COLUMNS = ("model", "known recognised (%)", "known R: min", "known R: median",
                   "unknown R: max", "unknown taken for", "threshold", "known accepted",
                   "known inputs", "unknown rejected", "unknown inputs")


def data_rows(data) -> list[tuple]:
    """One row of :data:`DATA_COLUMNS` per behaviour of ``data`` ({behaviour: [(T, 20) rad]})."""
    lower, upper = wb.joint_limits()
    knees = [wb.WHOLE_BODY_JOINTS.index("l_knee"), wb.WHOLE_BODY_JOINTS.index("r_knee")]
    rows = []
    for behaviour, sequences in data.items():
        lengths = np.array([len(s) for s in sequences])
        stacked = np.concatenate(sequences)
        knee = np.rad2deg(stacked[:, knees].min())
        at_limit = np.mean((stacked <= lower + 1e-6) | (stacked >= upper - 1e-6))
        rows.append((behaviour, wb.role(behaviour), len(sequences),
                     lengths.min() / wb.SAMPLE_RATE_HZ, lengths.max() / wb.SAMPLE_RATE_HZ,
                     -knee, 100 * at_limit))
    return rows


def own_label_shares(elements, test, inputs) -> dict:
    """Per input, the share (0-1) of its held-out motion's frames labelled with an element
    of its own behaviour."""
    return {b: np.mean([elements.tags_[k][0] == b for k in elements.quantize(test[b])])
            for b in inputs}


def elements_text(elements, test, inputs, element_params) -> str:
    """The codebook's size, each behaviour's EM iterations, and :func:`own_label_shares`."""
    own = own_label_shares(elements, test, inputs)
    return (f"{elements.n_elements_} elements ({len(elements.models_)} behaviours x "
            f"{element_params['n_states']} states x {element_params['n_mix']} Gaussians); "
            "EM iterations per behaviour: "
            + ", ".join(f"{b} {m.n_iter_}" for b, m in elements.models_.items())
            + ". Share of each held-out motion's frames labelled with its own behaviour's "
            "elements: " + ", ".join(f"{b} {100 * v:.0f} %" for b, v in own.items())
            + " (the unknown behaviour has no elements of its own in this codebook).")


def proto_symbol_rows(symbols) -> list[tuple]:
    """One row of :data:`PROTO_SYMBOL_COLUMNS` per proto-symbol: its DHMM's nodes, EM
    iterations and convergence, emission cells above 10 x the floor, and the expected
    duration (s, the sum over nodes of 1 / (1 - a_ii) frames)."""
    return [(b, p.dhmm.n_states, p.dhmm.n_iter_, "yes" if p.dhmm.converged_ else "no",
             int((p.dhmm.emission_ > 10 * p.dhmm.emission_floor).sum()),
             float((1 / (1 - p.dhmm.self_transition_)).sum()) / wb.SAMPLE_RATE_HZ)
            for b, p in symbols.items()]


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


def broadest_text(elements, motion, n_broadest=15) -> str:
    """Which elements the unknown ``motion`` ``(T, 20)`` takes in a codebook of the known six:
    the dance's share, the single broadest element's, and their log-volumes (sum of log
    variances)."""
    labels = elements.quantize(motion)
    spread = np.log(elements.variances_).sum(axis=1)
    picked = spread[labels]
    owners = [elements.tags_[k][0] for k in labels]
    broadest = np.argsort(spread)[::-1][:n_broadest]
    widest = elements.tags_[broadest[0]]
    return (
        f"Fold 10, elements from the known six: {100 * owners.count('dance') / len(owners):.0f} "
        "% of the unknown motion's frames take a dance element, "
        f"{100 * np.mean(labels == broadest[0]):.0f} % the single broadest element (the "
        f"{widest[0]}'s state {widest[1]}, Gaussian {widest[2]}); "
        f"{sum(elements.tags_[k][0] == 'dance' for k in broadest)} of the {n_broadest} "
        "broadest elements are the dance's. The elements it picks have a "
        f"mean log-volume (sum of log variances) of {picked.mean():.1f}, against "
        f"{np.median(spread):.1f} for the median element and {spread.max():.1f} for the "
        "broadest.")


def overlap_text(folds, continuous) -> str:
    """Whether a threshold on R can separate the unknown input from the known ones over the
    folds, and the continuous HMMs' unknown R against their median known R."""
    known_R, unknown_R = known_and_unknown_R(folds)
    cont_known, cont_unknown = known_and_unknown_R(continuous)
    return (
        "Over the ten folds, with elements from the known six, the unknown input's R runs from "
        f"{unknown_R.min():.0f} to {unknown_R.max():.0f} nats and the known inputs' from "
        f"{known_R.min():.0f} to {known_R.max():.0f}: "
        + ("no threshold on R accepts every known input and rejects the unknown one. "
           if unknown_R.max() >= known_R.min() else "a threshold on R could still separate "
           "them. ")
        + f"With the continuous HMMs the unknown input's smallest R, {cont_unknown.min():.0f}, "
        f"is {cont_unknown.min() / np.median(cont_known):.1f} times the median known R "
        f"({np.median(cont_known):.0f}).")


def single_use_share(elements, test, behaviours=KNOWN) -> float:
    """The share (0-1) of the elements the held-out motions of ``behaviours`` use that one
    behaviour alone uses."""
    users = {}
    for b in behaviours:
        for k in set(elements.quantize(test[b]).tolist()):
            users.setdefault(k, set()).add(b)
    return np.mean([len(v) == 1 for v in users.values()])


def floor_text(head, share, single, shared_folds) -> str:
    """The floor's share of a known input's score under the others' proto-symbols, headline
    (``head``) and shared (``share``) codebooks (:func:`~replication.inamura.claims.
    floor_summary`), with the shared codebook's single-use elements and its R ranges."""
    shared_known, shared_unknown = known_and_unknown_R(shared_folds)
    return (
        "Under the headline codebook the floor pays "
        f"{100 * min(v[1] for b, v in head.items() if b in KNOWN):.0f}-"
        f"{100 * max(v[1] for b, v in head.items() if b in KNOWN):.0f} % of a known input's "
        "score under another behaviour's proto-symbol: the off-diagonal cells count foreign "
        "labels. With the shared codebook the share is "
        f"{100 * min(v[1] for b, v in share.items() if b in KNOWN):.0f}-"
        f"{100 * max(v[1] for b, v in share.items() if b in KNOWN):.0f} %: in fold 10, "
        f"{100 * single:.0f} % of the shared elements that the known held-out motions use are "
        "used by one behaviour only (the behaviours' postures differ), so the label set still "
        "decides before the DHMMs' order does. Shared codebook over the ten "
        f"folds: {100 * accuracy(shared_folds):.0f} % of the known inputs recognised, "
        f"known R {shared_known.min():.0f}-{shared_known.max():.0f}, unknown R "
        f"{shared_unknown.min():.0f}-{shared_unknown.max():.0f}.")
