"""Sec. 5.1 and Table 1: recognition of whole-body behaviours by likelihood, leave-one-out.

Fold r holds out repetition r of every behaviour. The six proto-symbols (DHMMs)
are learned from the other repetitions of the six known behaviours, over motion
elements learned (:data:`CODEBOOKS`) from

* ``"known"`` (the headline, the paper as described): the other repetitions of the
  six known behaviours, one mixture CHMM each; the unknown behaviour is only
  observed, never learned;
* ``"shared"``: the same recordings, but one mixture CHMM over all of them (Eq. 11,
  B_C of the whole database D), so that no element belongs to one behaviour and
  the DHMMs' temporal structure has to tell the behaviours apart;
* ``"observed"`` (a variant chosen after seeing the ``"known"`` results, under
  which the unknown one is not rejected): the six known behaviours and the other
  repetitions of the unknown one, so that the unknown behaviour has elements of
  its own.

The held-out repetitions, the unknown one included, are then scored under every
proto-symbol; with each score, the share of it that the DHMM's emission floor pays
(:meth:`mimesis.discrete.ProtoSymbol.floor_share`). For comparison the same
folds are scored with the continuous :class:`~mimesis.LeftToRightHMM` of the
Huang chapters on the joint angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mimesis import LeftToRightHMM, recognize
from mimesis.discrete import fit_proto_symbols
from mimesis.elements import MotionElements
from replication.pipeline.cache import cached
from replication.pipeline.parallel import parallel_map
from robot.whole_body import KNOWN, UNKNOWN

#: Our choices (the paper gives none): elements from 8-state, 3-mixture CHMMs (the
#: reference code's defaults: 10 HTK states, 2 of them non-emitting), 10-node DHMMs
#: and 10-state continuous HMMs (the Huang chapters' cross-validated choice).
ELEMENT_PARAMS = {"n_states": 8, "n_mix": 3, "variance_floor": 1e-4, "random_state": 0}
N_NODES = 10
N_CONTINUOUS_STATES = 10
INPUTS = KNOWN + (UNKNOWN,)
#: Codebook -> the behaviours whose recordings its elements are learned from.
CODEBOOKS = {"known": KNOWN, "shared": KNOWN, "observed": KNOWN + (UNKNOWN,)}
#: The codebook of the headline Table 1 (the paper's description).
HEADLINE = "known"
#: The models a fold is scored with.
MODELS = ("discrete", "continuous")
#: The paper's text (Sec. 5.1) treats (a)-(e) as known and crawling as unknown.
TEXT_KNOWN = KNOWN[:5]


@dataclass(frozen=True)
class Fold:
    """The scores of one leave-one-out fold."""

    holdout: int  #: the held-out repetition (1-based)
    inputs: tuple
    proto_symbols: tuple
    log_likelihoods: np.ndarray  #: (n_inputs, n_proto_symbols), nats
    labels: tuple  #: recognised proto-symbol per input (Eq. 6)
    R: np.ndarray  #: (n_inputs,), Eq. 5, nats
    #: (n_inputs, n_proto_symbols): share of each score paid by the emission floor, or
    #: None for models without one (the continuous HMMs)
    floor_shares: np.ndarray | None = None


def split(data, holdout):
    """``(train, test)``: every repetition but ``holdout`` (1-based), and that one."""
    n = min(len(v) for v in data.values())
    if not 1 <= holdout <= n:
        raise ValueError(f"holdout must be a repetition in 1..{n}, got {holdout!r}")
    train = {b: [s for k, s in enumerate(seqs, 1) if k != holdout] for b, seqs in data.items()}
    return train, {b: seqs[holdout - 1] for b, seqs in data.items()}


def _check(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")


@cached(depends=("replication.inamura.recognition",))
def motion_elements(train, codebook=HEADLINE, element_params=None) -> MotionElements:
    """The motion elements learnt from ``train``'s ``codebook`` behaviours (:data:`CODEBOOKS`).

    Cached: the chapter's looks at one fold read the elements :func:`leave_one_out`
    learnt for it.
    """
    _check("codebook", codebook, CODEBOOKS)
    return MotionElements(**(element_params or ELEMENT_PARAMS), shared=codebook == "shared").fit(
        {b: train[b] for b in CODEBOOKS[codebook]})


def proto_symbols(train, codebook=HEADLINE, n_nodes=N_NODES, element_params=None,
                  known=KNOWN):
    """The motion elements and the proto-symbols of ``known`` (default the six) of a training set.

    ``known=TEXT_KNOWN`` gives the reading of the paper's text: five proto-symbols,
    crawling unknown.
    """
    elements = motion_elements(train, codebook, element_params)
    return elements, fit_proto_symbols(elements, {b: train[b] for b in known}, n_nodes)


def continuous_models(train, n_states=N_CONTINUOUS_STATES):
    """One continuous left-to-right HMM per known behaviour (the Huang chapters' model)."""
    return {b: LeftToRightHMM(n_states=n_states).fit(train[b]) for b in KNOWN}


def score_fold(models, test, holdout, inputs=INPUTS):
    """Recognise each held-out input among ``models``: a :class:`Fold`.

    ``floor_shares`` is set when every model has a ``floor_share`` (proto-symbols).
    """
    results = [recognize(test[b], models) for b in inputs]
    shares = None
    if all(hasattr(m, "floor_share") for m in models.values()):
        shares = np.array([[m.floor_share(test[b]) for m in models.values()] for b in inputs])
    return Fold(holdout, tuple(inputs), tuple(models),
                np.array([[r.log_likelihoods[m] for m in models] for r in results]),
                tuple(r.label for r in results), np.array([r.margin for r in results]), shares)


def fold(data, holdout, model="discrete", codebook=HEADLINE, elements=None):
    """Train without repetition ``holdout`` and score it: a :class:`Fold`.

    ``model`` is ``"discrete"`` (proto-symbols over motion elements; ``elements``
    the fold's :func:`motion_elements` when already learnt) or ``"continuous"``
    (LeftToRightHMM on the joint angles; ``codebook`` and ``elements`` unused).
    """
    _check("model", model, MODELS)
    train, test = split(data, holdout)
    if model == "continuous":
        models = continuous_models(train)
    else:
        if elements is None:
            elements = motion_elements.uncached(train, codebook)
        models = fit_proto_symbols(elements, {b: train[b] for b in KNOWN}, N_NODES)
    return score_fold(models, test, holdout)


@cached(depends=("replication.inamura.recognition",))
def leave_one_out(data, model="discrete", codebook=HEADLINE, holdouts=None):
    """:func:`fold` for every repetition (or ``holdouts``), over both cores or a Dask cluster.

    The discrete folds' motion elements are learnt first, each kept in the results
    cache (:func:`motion_elements`); every fold is deterministic, so the result does
    not depend on the backend.
    """
    holdouts = list(range(1, min(len(v) for v in data.values()) + 1) if holdouts is None
                    else holdouts)
    _check("model", model, MODELS)
    _check("codebook", codebook, CODEBOOKS)
    if model == "discrete":
        elements = parallel_map(motion_elements, [(split(data, h)[0], codebook) for h in holdouts],
                                desc=f"motion elements ({codebook})")
    else:
        elements = [None] * len(holdouts)
    return parallel_map(fold, [(data, h, model, codebook, e) for h, e in zip(holdouts, elements,
                                                                             strict=True)],
                        desc=f"leave-one-out ({model})")


def accuracy(folds):
    """Fraction of known inputs recognised as themselves, over all folds."""
    hits = [label == b for f in folds for b, label in zip(f.inputs, f.labels, strict=True)
            if b in KNOWN]
    return float(np.mean(hits))


def known_and_unknown_R(folds):
    """``(known, unknown)``: arrays of R over all folds for known inputs and the unknown one."""
    known = np.array([r for f in folds for b, r in zip(f.inputs, f.R, strict=True) if b in KNOWN])
    unknown = np.array([r for f in folds for b, r in zip(f.inputs, f.R, strict=True)
                        if b == UNKNOWN])
    return known, unknown


def threshold(folds):
    """The acceptance threshold on R: half the smallest R of a correctly recognised known input.

    The rule (the design aid's, written before any result; the paper only says
    "about -1000") uses the known inputs alone: an input is
    accepted when R >= the threshold, so every known input of these folds is
    accepted with a factor-2 margin; whether the unknown one is rejected is then
    a result, not a fit.
    """
    known = np.array([r for f in folds for b, label, r in zip(f.inputs, f.labels, f.R,
                                                                 strict=True)
                      if b in KNOWN and label == b])
    if not known.size:
        raise ValueError("no known input was recognised: no threshold can be set")
    return float(known.min() / 2.0)


def held_out_acceptance(folds):
    """The threshold rule without its own fold: each fold judged by :func:`threshold` of the others.

    :func:`threshold` on all folds accepts every correctly recognised known input
    by construction. Here fold f's inputs are accepted when R >= the threshold
    set from every fold but f. Returns ``(known accepted, known, unknown rejected,
    unknown)`` counts over all folds; a known input counts as accepted only if it
    is also recognised as itself.
    """
    if len(folds) < 2:
        raise ValueError(f"held_out_acceptance needs at least 2 folds, got {len(folds)}")
    accepted = known = rejected = unknown = 0
    for k, f in enumerate(folds):
        r_min = threshold(folds[:k] + folds[k + 1:])
        for b, label, r in zip(f.inputs, f.labels, f.R, strict=True):
            if b in KNOWN:
                known += 1
                accepted += int(label == b and r >= r_min)
            elif b == UNKNOWN:
                unknown += 1
                rejected += int(r < r_min)
    return accepted, known, rejected, unknown
