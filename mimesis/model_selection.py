"""Choosing the number of HMM states by grouped cross-validation (Huang 2013 Sec. III)."""

from concurrent.futures import ProcessPoolExecutor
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
    candidates = np.asarray(candidates, dtype=int)
    if candidates.ndim != 1 or candidates.size == 0:
        raise ValueError(f"candidates must be a non-empty list of state counts, got {candidates}")
    sequences = check_sequences(sequences, min_length=int(candidates.max()))
    groups = np.asarray(groups)
    if groups.shape != (len(sequences),):
        raise ValueError(f"need one group per sequence ({len(sequences)}), got {groups.shape}")
    if not (isinstance(n_jobs, int | np.integer) and n_jobs >= 1):
        raise ValueError(f"n_jobs must be a positive integer, got {n_jobs!r}")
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
    top = int(np.argmax(mean))
    within = np.flatnonzero(mean >= mean[top] - sem[top])
    return StateSelection(candidates=candidates, scores=scores, mean=mean, sem=sem,
                          best=int(candidates[top]),
                          best_one_se=int(candidates[within].min()))
