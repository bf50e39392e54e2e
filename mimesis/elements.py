"""Motion elements: the Gaussian components of left-to-right mixture CHMMs (Inamura Sec. 4.1).

Inamura et al. model each state's output density as a mixture of m Gaussians
(Eq. 7) and take every component {mu, Sigma} as a motion element (Eq. 8), so a
continuous HMM trained by Baum-Welch (B_C, Eq. 11) yields the elements; a
motion is then written as the sequence of its most likely elements (Eq. 4).

* :class:`MixtureCHMM`: one left-to-right CHMM with m diagonal Gaussians per
  state, entered in the first state and left from the last (HTK's exit), trained
  by Baum-Welch on the recursions of :mod:`mimesis.left_to_right` (emission
  log-densities from hmmlearn). hmmlearn's
  ``GMMHMM`` has no exit state, so the E-step is not hmmlearn's; SciPy's
  ``kmeans2`` (SciPy) starts the mixtures.
* :class:`MotionElements`: one MixtureCHMM per behaviour; the codebook is all
  their components, tagged ``(behaviour, state, mix)``; or (``shared=True``) one
  MixtureCHMM over the whole database D, Eq. 11 read literally, whose components
  are tagged ``("shared", state, mix)``; :meth:`~MotionElements.quantize`
  is Eq. 4 and :meth:`~MotionElements.decode` maps labels back to element means.
"""

from __future__ import annotations

import numpy as np
from hmmlearn.stats import log_multivariate_normal_density
from scipy.cluster.vq import ClusterError, kmeans2
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted

from .checks import check_positive_integer, check_random_state, check_real
from .hmm import _overflow_error, check_sequences
from .left_to_right import (
    even_segments,
    forward_backward_many,
    initial_self_transition,
    log_likelihood,
)


def diagonal_log_density(X, means, variances):
    """log N(x_t; mu_i, diag(var_i)) for every frame and component: ``(T, M)`` (nats).

    ``X`` is ``(T, D)``, ``means`` and ``variances`` ``(M, D)`` (variances > 0);
    hmmlearn's density.
    """
    return log_multivariate_normal_density(X, means, variances, "diag")


def _logsumexp(x, axis):
    """log sum exp over ``axis`` (kept), finite inputs assumed; faster than scipy's here."""
    top = x.max(axis=axis, keepdims=True)
    return np.log(np.exp(x - top).sum(axis=axis, keepdims=True)) + top


def self_transitions(posteriors):
    """a_ii = expected stays / (stays + leaves), summed over sequences (Baum-Welch M-step)."""
    stay = sum(p.stay for p in posteriors)
    leave = sum(p.leave for p in posteriors)
    return stay / (stay + leave)


def baum_welch(log_emissions, m_step, self_transition, n_iter, tol):
    """EM of a left-to-right model with an exit, for any emission model.

    ``log_emissions()`` returns the list of ``(T_k, N)`` log emissions under the
    current emission parameters; ``m_step(posteriors)`` re-estimates them from
    the :class:`~mimesis.left_to_right.Posteriors` of every sequence. The
    self-transitions are re-estimated here; the start (state 0), the banded
    shape and the exit are structural and never change. Stops when the total
    log-likelihood gains less than ``tol`` nats. Returns ``(self_transition,
    history, converged)``, ``history`` the log-likelihood before each M-step.
    """
    history = []
    for _ in range(n_iter):
        posteriors = forward_backward_many(log_emissions(), self_transition)
        history.append(sum(p.log_likelihood for p in posteriors))
        if len(history) > 1 and history[-1] - history[-2] < tol:
            return self_transition, history, True
        m_step(posteriors)
        self_transition = self_transitions(posteriors)
    return self_transition, history, False


def _check_params(estimator):
    for name in ("n_states", "n_iter"):
        check_positive_integer(name, getattr(estimator, name))
    check_real("tol", estimator.tol, positive=False)


class MixtureCHMM(BaseEstimator):
    """Left-to-right continuous HMM with ``n_mix`` diagonal Gaussians per state (Eq. 7).

    Parameters
    ----------
    n_states : int
        Emitting states N.
    n_mix : int
        Gaussians per state m.
    variance_floor : float
        Lower bound of every variance (squared data units; 1e-4 rad^2 = (0.57 deg)^2),
        applied at the start and after every M-step.
    n_iter, tol : int, float
        At most ``n_iter`` EM iterations; stop when the log-likelihood gains < ``tol`` nats.
    random_state : int, numpy Generator or None
        Seed of the k-means start.

    Attributes
    ----------
    means_, variances_ : ndarray (N, m, D)
    weights_ : ndarray (N, m)
        Mixture coefficients c_ij, rows sum to 1.
    self_transition_ : ndarray (N,)
        a_ii; 1 - a_ii moves to the next state, and from the last state leaves.
    n_iter_, converged_, history_

    Notes
    -----
    Start: every sequence split evenly into N segments; the frames of segment i,
    pooled over sequences, clustered by k-means (k-means++ start, seeded) into m groups whose means,
    variances and shares start state i's mixture; a_ii = 1 - N / mean(T_k), at
    least 0.5. A component that no frame supports keeps its previous mean and
    variance and a weight of 1e-10 of the state's.
    """

    def __init__(self, n_states=8, n_mix=3, variance_floor=1e-4, n_iter=50, tol=1e-2,
                 random_state=0):
        self.n_states = n_states
        self.n_mix = n_mix
        self.variance_floor = variance_floor
        self.n_iter = n_iter
        self.tol = tol
        self.random_state = random_state

    def _initialise(self, sequences):
        n, m = self.n_states, self.n_mix
        pooled = even_segments(sequences, n)
        D = sequences[0].shape[1]
        means, variances, weights = np.empty((n, m, D)), np.empty((n, m, D)), np.empty((n, m))
        rng = check_random_state(self.random_state)
        for i, frames in enumerate(pooled):
            if len(frames) < m:
                raise ValueError(f"state {i} starts with {len(frames)} frames, fewer than the "
                                 f"{m} Gaussians of its mixture")
            with np.errstate(over="ignore"):
                if not np.all(np.isfinite(frames.var(axis=0))):
                    raise _overflow_error(sequences)
            distinct = len(np.unique(frames, axis=0))
            try:
                if distinct < m:
                    raise ClusterError
                _, labels = kmeans2(frames, m, iter=20, minit="++", missing="raise", seed=rng)
            except ClusterError:
                raise ValueError(f"state {i}: k-means left one of the {m} Gaussians without "
                                 f"frames ({len(frames)} frames, {distinct} distinct); use "
                                 "fewer Gaussians or states, or more varied sequences") from None
            for j in range(m):
                mine = frames[labels == j]
                means[i, j] = mine.mean(axis=0)
                variances[i, j] = mine.var(axis=0)
                weights[i, j] = len(mine) / len(frames)
        self.means_, self.weights_ = means, weights
        self.variances_ = np.maximum(variances, self.variance_floor)
        return initial_self_transition(sequences, n)

    def _log_components(self, X, sequences):
        """log c_ij N_ij(x_t): ``(T, N, m)``; ``X`` holds the frames of ``sequences``."""
        n, m, D = self.means_.shape
        dens = diagonal_log_density(X, self.means_.reshape(-1, D), self.variances_.reshape(-1, D))
        if not np.all(np.isfinite(dens)):
            raise _overflow_error(sequences)
        return dens.reshape(len(X), n, m) + np.log(self.weights_)

    def log_emission(self, X):
        """log b_i(x_t) (Eq. 7) of a ``(T, D)`` sequence: ``(T, N)``.

        Raises ``NotFittedError`` before :meth:`fit`.
        """
        check_is_fitted(self, "self_transition_",
                        msg="this MixtureCHMM is not fitted yet: call fit()")
        (X,) = check_sequences([X])
        if X.shape[1] != self.means_.shape[2]:
            raise ValueError(f"sequence has {X.shape[1]} columns, the model "
                             f"{self.means_.shape[2]}")
        return _logsumexp(self._log_components(X, [X]), axis=2)[..., 0]

    def _check_params(self):
        _check_params(self)
        check_positive_integer("n_mix", self.n_mix)
        check_real("variance_floor", self.variance_floor, positive=True)

    def fit(self, sequences):
        """Baum-Welch on a list of ``(T_k, D)`` arrays, each at least N frames."""
        self._check_params()
        sequences = check_sequences(sequences, min_length=self.n_states)
        stay = self._initialise(sequences)
        frames = np.concatenate(sequences)
        splits = np.cumsum([len(s) for s in sequences])[:-1]
        components = []  # log c_ij N_ij(x_t) of every frame, (sum T_k, N, m)

        def log_emissions():
            components[:] = [self._log_components(frames, sequences)]
            return np.split(_logsumexp(components[0], axis=2)[..., 0], splits)

        def m_step(posteriors):
            c = components[0]
            gamma = np.concatenate([p.gamma for p in posteriors])
            r = gamma[:, :, None] * np.exp(c - _logsumexp(c, axis=2))
            occupancy = r.sum(axis=0)
            flat = r.reshape(len(r), -1).T
            first = (flat @ frames).reshape(self.means_.shape)
            second = (flat @ frames**2).reshape(self.means_.shape)
            held = occupancy > 1e-10
            safe = np.where(held, occupancy, 1.0)[..., None]
            means = first / safe
            variances = np.maximum(second / safe - means**2, self.variance_floor)
            self.means_ = np.where(held[..., None], means, self.means_)
            self.variances_ = np.where(held[..., None], variances, self.variances_)
            weights = np.maximum(occupancy, 1e-10 * occupancy.sum(axis=1, keepdims=True))
            self.weights_ = weights / weights.sum(axis=1, keepdims=True)

        stay, self.history_, self.converged_ = baum_welch(log_emissions, m_step, stay,
                                                          self.n_iter, self.tol)
        self.self_transition_ = stay
        self.n_iter_ = len(self.history_)
        return self

    def score(self, sequence):
        """log P(O) (nats) of one ``(T, D)`` sequence, forward with the exit.

        Raises ``NotFittedError`` before :meth:`fit`.
        """
        return log_likelihood(self.log_emission(sequence), self.self_transition_)


class MotionElements(BaseEstimator):
    """The motion elements u_i = {mu_i, Sigma_i} of every behaviour (Eq. 8, 11) and Eq. 4.

    Parameters
    ----------
    n_states, n_mix, variance_floor, n_iter, tol, random_state
        Those of the :class:`MixtureCHMM` trained per behaviour.
    shared : bool
        If True, one :class:`MixtureCHMM` of ``n_states`` states and
        ``n_mix`` x K Gaussians per state (K behaviours: the same number of
        elements M as the per-behaviour codebook) is trained on every sequence of
        every behaviour pooled, so no element belongs to one behaviour (Eq. 11,
        B_C over all of D).

    Attributes
    ----------
    models_ : dict
        Behaviour -> its fitted :class:`MixtureCHMM`; ``{"shared": model}`` when
        ``shared``.
    means_, variances_ : ndarray (M, D)
        The elements, M = behaviours x N x m, in behaviour, state, mix order.
    tags_ : list of tuple
        ``(behaviour, state, mix)`` of each element.
    """

    def __init__(self, n_states=8, n_mix=3, variance_floor=1e-4, random_state=0, *,
                 n_iter=50, tol=1e-2, shared=False):
        self.n_states = n_states
        self.n_mix = n_mix
        self.variance_floor = variance_floor
        self.random_state = random_state
        self.n_iter = n_iter
        self.tol = tol
        self.shared = shared

    def fit(self, sequences_by_behaviour):
        """Train one MixtureCHMM per behaviour: ``{behaviour: [(T_k, D) arrays]}``.

        A bad sequence raises the error of :func:`mimesis.hmm.check_sequences`,
        prefixed with its behaviour.
        """
        if not isinstance(sequences_by_behaviour, dict) or not sequences_by_behaviour:
            raise ValueError("sequences_by_behaviour must be a non-empty dict behaviour -> "
                             f"list of (T, D) arrays, got {type(sequences_by_behaviour).__name__}")
        self._chmm()._check_params()
        checked = {}
        for b, seqs in sequences_by_behaviour.items():
            try:
                checked[b] = check_sequences(seqs, min_length=self.n_states)
            except (TypeError, ValueError) as error:
                raise type(error)(f"behaviour {b!r}: {error}") from None
        dims = {b: s[0].shape[1] for b, s in checked.items()}
        if len(set(dims.values())) != 1:
            raise ValueError(f"behaviours have different numbers of columns: {dims}")
        if self.shared is True:
            pooled = [s for seqs in checked.values() for s in seqs]
            return self._assemble({"shared": self._chmm(self.n_mix * len(checked)).fit(pooled)})
        if self.shared is not False:
            raise ValueError(f"shared must be True or False, got {self.shared!r}")
        return self._assemble({b: self._chmm().fit(seqs) for b, seqs in checked.items()})

    def refit(self, behaviour, sequences):
        """A new MotionElements: ``behaviour``'s CHMM refit on ``sequences`` (list of
        ``(T_k, D)`` arrays), every other behaviour's kept, elements in the same order.

        What the mimesis loop relearns when only the target's data grew (Inamura
        Sec. 4.2): the same as :meth:`fit` on the changed data, without refitting the
        behaviours whose data did not change.
        """
        self._check_fitted()
        if self.shared:
            raise ValueError("a shared codebook has no per-behaviour CHMM to refit: fit() it "
                             "again on the whole database")
        if behaviour not in self.models_:
            raise ValueError(f"behaviour {behaviour!r} is not among the fitted ones "
                             f"{list(self.models_)}")
        D = self.means_.shape[1]
        if not len(sequences) or np.shape(sequences[0])[-1] != D:
            raise ValueError(f"sequences for {behaviour!r} must be a non-empty list of (T, {D}) "
                             "arrays")
        return clone(self)._assemble({**self.models_, behaviour: self._chmm().fit(sequences)})

    def _chmm(self, n_mix=None):
        return MixtureCHMM(self.n_states, self.n_mix if n_mix is None else n_mix,
                           self.variance_floor, self.n_iter, self.tol, self.random_state)

    def _assemble(self, models):
        """Set the fitted attributes from ``{behaviour: fitted MixtureCHMM}``; returns self."""
        self.models_ = models
        D = next(iter(models.values())).means_.shape[-1]
        self.means_ = np.concatenate([m.means_.reshape(-1, D) for m in models.values()])
        self.variances_ = np.concatenate([m.variances_.reshape(-1, D) for m in models.values()])
        self.tags_ = [(b, i, j) for b, m in models.items() for i in range(self.n_states)
                      for j in range(m.n_mix)]
        self._last_quantized = None
        return self

    def _check_fitted(self):
        if not hasattr(self, "means_"):
            from sklearn.exceptions import NotFittedError

            raise NotFittedError("these MotionElements are not fitted yet: call fit()")

    @property
    def n_elements_(self):
        """Number of elements M."""
        self._check_fitted()
        return len(self.means_)

    def quantize(self, sequence):
        """Eq. 4: the most likely element of every frame, ``(T,)`` int in [0, M).

        The argmax of the Gaussian density alone (no mixture weight), n = D dimensions.
        The labels of the last sequence are remembered (compared byte for byte), so
        that scoring one motion under several proto-symbols quantises it once.
        """
        self._check_fitted()
        (sequence,) = check_sequences([sequence])
        if sequence.shape[1] != self.means_.shape[1]:
            raise ValueError(f"sequence has {sequence.shape[1]} columns, the motion elements "
                             f"{self.means_.shape[1]}")
        key = (sequence.shape, sequence.tobytes())
        last = getattr(self, "_last_quantized", None)
        if last is None or last[0] != key:
            labels = np.argmax(diagonal_log_density(sequence, self.means_, self.variances_),
                               axis=1)
            last = self._last_quantized = (key, labels)
        return last[1].copy()

    def decode(self, labels):
        """The element means of a label sequence: ``(T, D)``, for generation."""
        self._check_fitted()
        return self.means_[check_labels(labels, self.n_elements_)]


def check_labels(labels, n_symbols, name="labels"):
    """Return ``labels`` as a 1-D int array, or raise naming a label outside [0, n_symbols)."""
    array = np.asarray(labels)
    if array.ndim != 1 or not len(array):
        raise ValueError(f"{name} must be a non-empty 1-D sequence, got shape {array.shape}")
    if not np.issubdtype(array.dtype, np.integer):
        if not np.issubdtype(array.dtype, np.floating):
            raise ValueError(f"{name} must be integers, got {array.dtype} values such as "
                             f"{array[0]!r}")
        bad = np.flatnonzero(~np.isfinite(array) | (array != np.round(array)))
        if bad.size:
            raise ValueError(f"{name} must be integers, got {array[bad[0]]} at index {bad[0]}")
        array = array.astype(int)
    bad = np.flatnonzero((array < 0) | (array >= n_symbols))
    if bad.size:
        raise ValueError(f"{name}[{bad[0]}] = {array[bad[0]]} is outside the alphabet "
                         f"0..{n_symbols - 1}")
    return array.astype(int)
