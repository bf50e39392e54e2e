"""Held-out evaluation grouped by demonstration (Huang 2013 Sec. III, Inamura Sec. 3.2).

Choosing the number of HMM states by grouped cross-validation (:func:`select_n_states`,
the one-standard-error rule, several primitives' curves added) and recognising a
repetition that no model was trained on (:func:`leave_one_out_recognition`).
"""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from sklearn.model_selection import GroupKFold

from .checks import check_positive_integer, real_array
from .hmm import LeftToRightHMM, check_sequences
from .recognition import recognize


@dataclass(frozen=True)
class StateSelection:
    """Outcome of :func:`select_n_states`.

    Attributes
    ----------
    candidates : ndarray (n_candidates,)
        The numbers of states tried.
    scores : ndarray (n_candidates, n_folds)
        Held-out log-likelihood per frame (nats) of each candidate in each fold.
    mean : ndarray (n_candidates,)
        Mean of ``scores`` over folds.
    sem : ndarray (n_candidates,)
        Standard error of that mean, std (ddof=1) / sqrt(n_folds).
    best : int
        The candidate with the highest mean held-out score.
    best_one_se : int
        The smallest candidate whose mean is within one standard error of the
        best's (the one-standard-error rule: the simplest model that is not
        clearly worse).
    """

    candidates: np.ndarray
    scores: np.ndarray
    mean: np.ndarray
    sem: np.ndarray
    best: int
    best_one_se: int


def _fold_score(sequences, train, test, n_states, hmm_params):
    """Held-out log-likelihood per frame (nats) of an ``n_states`` model trained on ``train``."""
    model = LeftToRightHMM(n_states=n_states, **hmm_params)
    model.fit([sequences[k] for k in train])
    frames = sum(len(sequences[k]) for k in test)
    return sum(model.score(sequences[k]) for k in test) / frames


def select_n_states(sequences, groups, candidates, n_folds=5, random_state=0, n_jobs=1,
                    **hmm_params):
    """Score each candidate number of states by ``n_folds``-fold grouped cross-validation.

    ``sequences`` is a list of ``(T_k, D)`` arrays and ``groups`` one label per
    sequence: sequences of one group (e.g. the filtered copies of one
    demonstration) are never split between training and test folds
    (``GroupKFold``, shuffled with ``random_state``). For each fold a
    :class:`LeftToRightHMM` (``hmm_params`` go to its constructor) is trained and
    scored by the total log-likelihood of the held-out sequences divided by their
    total number of frames. Huang 2013 chose ten states by five-fold
    cross-validation without saying what was scored; this is our reading.

    ``n_jobs`` > 1 trains the candidates x folds models in that many worker
    processes; every fit is deterministic, so the scores equal the serial ones.
    """
    if np.ndim(candidates) != 1 or np.size(candidates) == 0:
        raise ValueError(f"candidates must be a non-empty list of state counts, got {candidates}")
    for n_states in candidates:
        check_positive_integer("every candidate number of states", n_states)
    candidates = np.asarray(candidates, dtype=int)
    sequences = check_sequences(sequences, min_length=int(candidates.max()))
    groups = np.asarray(groups)
    if groups.shape != (len(sequences),):
        raise ValueError(f"need one group per sequence ({len(sequences)}), got {groups.shape}")
    check_positive_integer("n_jobs", n_jobs)
    check_positive_integer("n_folds", n_folds)
    if n_folds < 2:
        raise ValueError(f"n_folds must be at least 2 (a standard error needs two folds), "
                         f"got {n_folds}")
    n_groups = len(np.unique(groups))
    if n_groups < n_folds:
        raise ValueError(f"n_folds={n_folds} needs at least as many groups, got {n_groups}")
    folds = list(GroupKFold(n_splits=n_folds, shuffle=True, random_state=random_state)
                 .split(np.zeros(len(sequences)), groups=groups))
    tasks = [(sequences, train, test, int(n_states), hmm_params)
             for n_states in candidates for train, test in folds]
    if n_jobs == 1:
        flat = [_fold_score(*task) for task in tasks]
    else:
        with ProcessPoolExecutor(max_workers=n_jobs) as pool:
            flat = list(pool.map(_fold_score, *zip(*tasks, strict=True)))
    scores = np.array(flat).reshape(len(candidates), n_folds)
    mean = scores.mean(axis=1)
    sem = scores.std(axis=1, ddof=1) / np.sqrt(n_folds)
    best, best_one_se = one_se_rule(candidates, mean, sem)
    return StateSelection(candidates=candidates, scores=scores, mean=mean, sem=sem,
                          best=best, best_one_se=best_one_se)


def one_se_rule(candidates, mean, sem):
    """``(best, one_se)``: the candidate of highest ``mean``, and the smallest candidate
    whose mean is within one standard error (the best's ``sem``) of it.

    The one-standard-error rule picks the simplest model that is not clearly worse.
    ``candidates``, ``mean`` and ``sem`` are ``(n,)``; ``mean`` and ``sem`` finite.
    """
    candidates = np.asarray(candidates)
    mean, sem = real_array(mean, "mean"), real_array(sem, "sem")
    if not (candidates.ndim == 1 and candidates.size and mean.shape == sem.shape
            == candidates.shape):
        raise ValueError(f"need one mean and one standard error per candidate; got shapes "
                         f"{candidates.shape}, {mean.shape}, {sem.shape}")
    if not (np.isfinite(mean).all() and np.isfinite(sem).all() and (sem >= 0).all()):
        raise ValueError(f"means and standard errors must be finite, errors >= 0; got "
                         f"{mean.tolist()}, {sem.tolist()}")
    top = int(np.argmax(mean))
    within = np.flatnonzero(mean >= mean[top] - sem[top])
    return int(candidates[top]), int(candidates[within].min())


def plateau_start(candidates, mean, sem):
    """The smallest candidate from which every candidate's mean is within one SE of the best.

    Above it the held-out curve is flat to within its standard error (the best's
    ``sem``); ``candidates`` in increasing order, ``mean`` and ``sem`` ``(n,)``.
    """
    one_se_rule(candidates, mean, sem)  # validates
    candidates, mean = np.asarray(candidates), np.asarray(mean, dtype=float)
    if not (np.diff(candidates) > 0).all():
        raise ValueError(f"candidates must increase, got {candidates.tolist()}")
    top = int(np.argmax(mean))
    below = np.flatnonzero(mean < mean[top] - np.asarray(sem, dtype=float)[top])
    return int(candidates[below.max() + 1]) if below.size else int(candidates[0])


def summed_selection(selections):
    """The cross-validation curves of several primitives added: ``(mean, sem)`` per candidate.

    ``selections`` are :class:`~mimesis.StateSelection` over the same candidates;
    the primitives' folds are independent, so their standard errors add in quadrature.
    Raises ``ValueError`` for no selections or selections over different candidates.
    """
    selections = list(selections)
    if not selections:
        raise ValueError("selections is empty: need at least one StateSelection")
    candidates = selections[0].candidates
    for s in selections[1:]:
        if not np.array_equal(s.candidates, candidates):
            raise ValueError(f"candidates differ: {s.candidates.tolist()} and "
                             f"{candidates.tolist()}")
    mean = np.sum([s.mean for s in selections], axis=0)
    sem = np.sqrt(np.sum([s.sem**2 for s in selections], axis=0))
    return mean, sem


def leave_one_out_recognition(demonstrations, repetition, models, n_states, cutoff_hz=5.0):
    """Recognise one repetition of a primitive that none of the proto symbols was trained on.

    The primitive's own model is refitted (``n_states`` states) on its other
    repetitions; ``models`` (label -> fitted HMM) supply the other primitives.
    ``demonstrations`` is a :class:`~mimesis.demonstrations.Demonstrations` (or
    anything with its ``primitive``, ``sequences``, ``groups`` and ``cutoffs_hz``).
    Returns ``(recognition, n_frames)`` for its ``cutoff_hz`` copy.
    """
    groups = np.asarray(demonstrations.groups)
    if repetition not in groups:
        raise ValueError(f"no repetition {repetition} of {demonstrations.primitive!r}; "
                         f"it has {sorted(set(groups.tolist()))}")
    held = [k for k, (g, cut) in enumerate(zip(groups, demonstrations.cutoffs_hz, strict=True))
            if g == repetition and cut == cutoff_hz]
    if not held:
        raise ValueError(f"no {cutoff_hz!r} Hz copy of repetition {repetition} of "
                         f"{demonstrations.primitive!r}")
    train = [s for s, g in zip(demonstrations.sequences, groups, strict=True) if g != repetition]
    candidates = dict(models)
    candidates[demonstrations.primitive] = LeftToRightHMM(n_states).fit(train)
    sequence = demonstrations.sequences[held[0]]
    return recognize(sequence, candidates), len(sequence)
