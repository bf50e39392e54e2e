"""Choosing the number of HMM states by grouped cross-validation (Huang 2013 Sec. III)."""

from dataclasses import dataclass

import numpy as np
from sklearn.model_selection import GroupKFold

from .hmm import LeftToRightHMM, check_sequences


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


def select_n_states(sequences, groups, candidates, n_folds=5, random_state=0, **hmm_params):
    """Score each candidate number of states by ``n_folds``-fold grouped cross-validation.

    ``sequences`` is a list of ``(T_k, D)`` arrays and ``groups`` one label per
    sequence: sequences of one group (e.g. the filtered copies of one
    demonstration) are never split between training and test folds
    (``GroupKFold``, shuffled with ``random_state``). For each fold a
    :class:`LeftToRightHMM` (``hmm_params`` go to its constructor) is trained and
    scored by the total log-likelihood of the held-out sequences divided by their
    total number of frames. Huang 2013 chose ten states by five-fold
    cross-validation without saying what was scored; this is our reading.
    """
    candidates = np.asarray(candidates, dtype=int)
    if candidates.ndim != 1 or candidates.size == 0:
        raise ValueError(f"candidates must be a non-empty list of state counts, got {candidates}")
    sequences = check_sequences(sequences, min_length=int(candidates.max()))
    groups = np.asarray(groups)
    if groups.shape != (len(sequences),):
        raise ValueError(f"need one group per sequence ({len(sequences)}), got {groups.shape}")
    n_groups = len(np.unique(groups))
    if n_groups < n_folds:
        raise ValueError(f"n_folds={n_folds} needs at least as many groups, got {n_groups}")
    folds = list(GroupKFold(n_splits=n_folds, shuffle=True, random_state=random_state)
                 .split(np.zeros(len(sequences)), groups=groups))
    scores = np.empty((len(candidates), n_folds))
    for i, n_states in enumerate(candidates):
        for f, (train, test) in enumerate(folds):
            model = LeftToRightHMM(n_states=int(n_states), **hmm_params)
            model.fit([sequences[k] for k in train])
            frames = sum(len(sequences[k]) for k in test)
            scores[i, f] = sum(model.score(sequences[k]) for k in test) / frames
    mean = scores.mean(axis=1)
    sem = scores.std(axis=1, ddof=1) / np.sqrt(n_folds)
    top = int(np.argmax(mean))
    within = np.flatnonzero(mean >= mean[top] - sem[top])
    return StateSelection(candidates=candidates, scores=scores, mean=mean, sem=sem,
                          best=int(candidates[top]),
                          best_one_se=int(candidates[within].min()))
