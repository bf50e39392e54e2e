"""Left-to-right continuous HMM: the proto symbol of the Mimesis Model.

One diagonal Gaussian per state, start fixed in the first state, only self and
next-state transitions (Huang 2013 Sec. II-A), trained by Baum-Welch through
``hmmlearn.hmm.GaussianHMM``.
"""

import numpy as np
from hmmlearn.hmm import GaussianHMM
from sklearn.exceptions import NotFittedError


class _FlooredGaussianHMM(GaussianHMM):
    """A GaussianHMM whose M-step keeps every variance at least ``min_covar``.

    hmmlearn itself uses ``min_covar`` only in its own initialisation, which is
    switched off here (``init_params=""``), so the floor is applied after each
    M-step instead.
    """

    def _do_mstep(self, stats):
        super()._do_mstep(stats)
        self._covars_ = np.maximum(self._covars_, self.min_covar)


def check_sequences(sequences, min_length=1):
    """Validate a list of ``(T_k, D)`` arrays and return them as float arrays.

    Raises ``ValueError`` naming the sequence index (and the frame and column of a
    non-finite value) when a sequence is not 2-D, is shorter than ``min_length``
    frames, has a different number of columns from the first, or holds NaN / inf.
    """
    if isinstance(sequences, np.ndarray) and sequences.ndim == 2:
        raise ValueError(
            "sequences must be a list of (T_k, D) arrays, got one 2-D array of shape "
            f"{sequences.shape}; wrap a single sequence in a list"
        )
    sequences = [np.asarray(s, dtype=float) for s in sequences]
    if not sequences:
        raise ValueError("sequences is empty: need at least one (T_k, D) array")
    n_features = None
    for k, seq in enumerate(sequences):
        if seq.ndim != 2:
            raise ValueError(f"sequence {k} must be 2-D (T_k, D), got shape {seq.shape}")
        if n_features is None:
            n_features = seq.shape[1]
        if seq.shape[1] != n_features:
            raise ValueError(
                f"sequence {k} has {seq.shape[1]} columns, sequence 0 has {n_features}"
            )
        if seq.shape[0] < min_length:
            raise ValueError(
                f"sequence {k} has {seq.shape[0]} frames, fewer than the {min_length} "
                "states of the model"
            )
        bad = np.argwhere(~np.isfinite(seq))
        if bad.size:
            t, d = bad[0]
            raise ValueError(f"sequence {k} has a non-finite value {seq[t, d]} at frame {t}, "
                             f"column {d}")
    return sequences


def check_fitted(model):
    """Raise ``NotFittedError`` unless ``model`` is a fitted :class:`LeftToRightHMM`."""
    if not isinstance(model, LeftToRightHMM):
        raise TypeError(f"expected a LeftToRightHMM, got {type(model).__name__}")
    if not hasattr(model, "means_"):
        raise NotFittedError(
            "this LeftToRightHMM is not fitted yet: call fit() or build it with "
            "LeftToRightHMM.from_parameters()"
        )


class LeftToRightHMM:
    """Left-to-right continuous HMM with one diagonal Gaussian per state.

    Parameters
    ----------
    n_states : int
        Number of emitting states N.
    random_state : int, numpy Generator or None
        Default seed of :meth:`sample`. Fitting is deterministic and does not use it.
    n_iter : int
        Maximum number of Baum-Welch (EM) iterations.
    tol : float
        EM stops when the training log-likelihood gains less than this (nats).
    variance_floor : float
        Lower bound on every state variance, in the squared units of the data
        (rad^2 for joint angles; the default 1e-4 rad^2 is a standard deviation of
        0.01 rad, 0.57 deg), applied at the start and after every M-step so that no
        state collapses onto a few frames.

    Attributes
    ----------
    means_ : ndarray (N, D)
        State means.
    variances_ : ndarray (N, D)
        Diagonal state variances.
    self_transition_ : ndarray (N,)
        Self-transition probabilities a_ii; the next-state probability is 1 - a_ii,
        and for the last state 1 - a_NN is the probability of leaving the model.
    durations_ : ndarray (N,)
        Expected number of frames spent in each state, s_i = 1 / (1 - a_ii)
        (Huang Eq. 5).
    n_iter_ : int
        EM iterations run (0 for a model built by :meth:`from_parameters`).
    converged_ : bool
        Whether EM met ``tol`` before ``n_iter`` iterations.

    Notes
    -----
    hmmlearn has no exit state (HTK, used by the reference C++ code, has one): its
    last state never ends, so Baum-Welch gives a_NN = 1. After training, the last
    state's duration is instead estimated as the expected number of frames the
    trained model spends in it per training sequence (the sum of its state
    posteriors over all frames divided by the number of sequences, at least 1), and
    a_NN is set to 1 - 1 / s_N. :meth:`score` still uses hmmlearn's forward
    algorithm, in which a sequence may end in any state.

    Training starts from an even split of every sequence into N segments (means
    and variances of the frames in each segment, pooled over sequences; a k-means
    start would scramble the state order), with a_ii = 1 - N / mean(T_k) but at
    least 0.5 (a zero would stay zero in EM). The start probability and the
    banded shape of the transition matrix stay fixed during EM.
    """

    def __init__(self, n_states=10, random_state=None, *, n_iter=100, tol=1e-2,
                 variance_floor=1e-4):
        self.n_states = n_states
        self.n_iter = n_iter
        self.tol = tol
        self.variance_floor = variance_floor
        self.random_state = random_state

    def _check_params(self):
        if not (isinstance(self.n_states, int | np.integer) and self.n_states >= 1):
            raise ValueError(f"n_states must be a positive integer, got {self.n_states!r}")
        if not (isinstance(self.n_iter, int | np.integer) and self.n_iter >= 1):
            raise ValueError(f"n_iter must be a positive integer, got {self.n_iter!r}")
        if not self.variance_floor > 0:
            raise ValueError(f"variance_floor must be > 0, got {self.variance_floor!r}")

    def _build_hmm(self, means, variances, self_transition):
        n = len(means)
        transmat = np.diag(self_transition)
        transmat[np.arange(n - 1), np.arange(1, n)] = 1.0 - self_transition[:-1]
        transmat[-1, -1] = 1.0  # hmmlearn cannot leave the last state
        startprob = np.zeros(n)
        startprob[0] = 1.0
        hmm = _FlooredGaussianHMM(
            n_components=n, covariance_type="diag", min_covar=self.variance_floor,
            covars_prior=0.0, covars_weight=1.0, n_iter=self.n_iter, tol=self.tol,
            params="tmc", init_params="", implementation="log",
        )
        hmm.startprob_ = startprob
        hmm.transmat_ = transmat
        hmm.n_features = means.shape[1]
        hmm.means_ = np.array(means, dtype=float)
        hmm.covars_ = np.array(variances, dtype=float)
        return hmm

    def _set_fitted(self, hmm, self_transition):
        self.hmm_ = hmm
        self.means_ = hmm.means_.copy()
        self.variances_ = hmm.covars_.diagonal(axis1=1, axis2=2).copy()
        self.self_transition_ = np.asarray(self_transition, dtype=float)
        self.durations_ = 1.0 / (1.0 - self.self_transition_)

    def fit(self, sequences):
        """Train by Baum-Welch on a list of ``(T_k, D)`` arrays, each ``T_k >= N``."""
        self._check_params()
        sequences = check_sequences(sequences, min_length=self.n_states)
        n = self.n_states
        segments = [np.array_split(seq, n) for seq in sequences]
        pooled = [np.concatenate([seg[i] for seg in segments]) for i in range(n)]
        means = np.array([p.mean(axis=0) for p in pooled])
        variances = np.maximum([p.var(axis=0) for p in pooled], self.variance_floor)
        mean_length = np.mean([len(seq) for seq in sequences])
        stay = np.full(n, max(1.0 - n / mean_length, 0.5))
        hmm = self._build_hmm(means, variances, stay)
        X = np.concatenate(sequences)
        lengths = [len(seq) for seq in sequences]
        hmm.fit(X, lengths)
        # EM leaves a row at zero when no frame of that state was followed by another one
        transmat = hmm.transmat_.copy()
        transmat[-1, -1] = 1.0
        never_left = np.flatnonzero(transmat.sum(axis=1) == 0)
        if never_left.size:
            raise ValueError(f"state {never_left[0]} was only ever occupied by the last frame of "
                             f"a sequence: sequences of {min(lengths)} frames are too short to "
                             f"estimate {n} states")
        hmm.transmat_ = transmat
        self_transition = transmat.diagonal().copy()
        last_frames = hmm.predict_proba(X, lengths)[:, -1].sum() / len(sequences)
        self_transition[-1] = 1.0 - 1.0 / max(last_frames, 1.0)
        self._set_fitted(hmm, self_transition)
        self.n_iter_ = len(hmm.monitor_.history)
        self.converged_ = bool(hmm.monitor_.converged)
        return self

    @classmethod
    def from_parameters(cls, means, variances, self_transition, **params):
        """Build a model from ``(N, D)`` means and variances and ``(N,)`` a_ii, without training.

        The last state's ``1 - a_NN`` is its exit probability (used by :meth:`sample`);
        every a_ii must lie in [0, 1). ``params`` go to the constructor.
        """
        means = np.asarray(means, dtype=float)
        variances = np.asarray(variances, dtype=float)
        self_transition = np.asarray(self_transition, dtype=float)
        if means.ndim != 2:
            raise ValueError(f"means must be (N, D), got shape {means.shape}")
        if variances.shape != means.shape:
            raise ValueError(
                f"variances must have the means' shape {means.shape}, got {variances.shape}"
            )
        if self_transition.shape != (len(means),):
            raise ValueError(
                f"self_transition must have shape ({len(means)},), got {self_transition.shape}"
            )
        for name, value in [("means", means), ("variances", variances),
                            ("self_transition", self_transition)]:
            if not np.all(np.isfinite(value)):
                raise ValueError(f"{name} holds a non-finite value: {value[~np.isfinite(value)]}")
        bad = np.flatnonzero(~(variances > 0).all(axis=1))
        if bad.size:
            raise ValueError(f"variances of state {bad[0]} must be > 0, got {variances[bad[0]]}")
        bad = np.flatnonzero((self_transition < 0) | (self_transition >= 1))
        if bad.size:
            raise ValueError(
                f"self_transition of state {bad[0]} must lie in [0, 1), got "
                f"{self_transition[bad[0]]}"
            )
        model = cls(n_states=len(means), **params)
        model._check_params()
        model._set_fitted(model._build_hmm(means, variances, self_transition), self_transition)
        model.n_iter_ = 0
        model.converged_ = True
        return model

    @property
    def n_features_(self):
        """Number of output dimensions D."""
        check_fitted(self)
        return self.means_.shape[1]

    def score(self, sequence):
        """Log-likelihood (nats) of one ``(T, D)`` sequence by hmmlearn's forward algorithm."""
        check_fitted(self)
        (sequence,) = check_sequences([sequence])
        if sequence.shape[1] != self.n_features_:
            raise ValueError(
                f"sequence has {sequence.shape[1]} columns, the model has {self.n_features_}"
            )
        return float(self.hmm_.score(sequence))

    def sample(self, n_sequences=1, random_state=None):
        """Draw ``n_sequences`` output sequences, each from the first state until the last is left.

        Returns a list of ``(T_k, D)`` arrays. ``random_state`` defaults to the
        constructor's.
        """
        rng = np.random.default_rng(self.random_state if random_state is None else random_state)
        outputs, lengths = sample_paths(self, n_sequences, rng)
        return [out[:length] for out, length in zip(outputs, lengths, strict=True)]


def sample_paths(model, n_sequences, rng):
    """Sample state paths and outputs of a fitted model, vectorised.

    Every state i is visited once, for a geometric number of frames with success
    probability 1 - a_ii (at least one frame); each frame's output is drawn from
    its state's Gaussian. Returns ``outputs`` of shape ``(n_sequences, T_max, D)``
    (zero after each sequence's end) and ``lengths`` of shape ``(n_sequences,)``.
    """
    check_fitted(model)
    if not (isinstance(n_sequences, int | np.integer) and n_sequences >= 1):
        raise ValueError(f"n_sequences must be a positive integer, got {n_sequences!r}")
    stay = rng.geometric(1.0 - model.self_transition_, size=(n_sequences, model.n_states))
    lengths = stay.sum(axis=1)
    t_max = lengths.max()
    ends = np.cumsum(stay, axis=1)
    frames = np.arange(t_max)
    states = (frames[None, :, None] >= ends[:, None, :]).sum(axis=2)
    valid = states < model.n_states
    states = np.minimum(states, model.n_states - 1)
    noise = rng.standard_normal((n_sequences, t_max, model.n_features_))
    outputs = model.means_[states] + np.sqrt(model.variances_[states]) * noise
    outputs[~valid] = 0.0
    return outputs, lengths
