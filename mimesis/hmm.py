"""Left-to-right continuous HMM: the proto symbol of the Mimesis Model.

One diagonal Gaussian per state, start fixed in the first state, only self and
next-state transitions (Huang 2013 Sec. II-A) and an exit from the last state
(HTK's semantics, as in the reference code), trained by Baum-Welch on the
recursions of :mod:`mimesis.left_to_right`, with hmmlearn's Gaussian log-densities.
"""

from collections.abc import Iterable

import numpy as np
from hmmlearn.stats import log_multivariate_normal_density
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from .checks import check_positive_integer, check_random_state, check_real, real_array
from .left_to_right import (
    even_segments,
    forward_backward_many,
    initial_self_transition,
    log_likelihood,
    viterbi,
)

MAX_SAMPLED_FRAMES = 5_000_000
"""Most frames :func:`sample_paths` draws at once, counting every sequence padded to the
longest (n_sequences x T_max; 800 MB of float64 outputs at D = 20): a state with a_ii close
to 1 would otherwise ask for an output array of tens of GiB."""


def check_sequences(sequences, min_length=1, names=None):
    """Validate a list of ``(T_k, D)`` arrays and return them as float arrays.

    Raises ``TypeError`` when ``sequences`` is not a list (or other iterable) of
    arrays, and ``ValueError`` naming the sequence (``names[k]``, by default
    "sequence k"; and the frame and column of a non-finite value) when a sequence
    is not numeric, not 2-D with at least one column, has no frames or fewer than
    ``min_length`` (the model's number of states), has a different number of
    columns from the first, or holds NaN / inf.
    """
    if isinstance(sequences, np.ndarray) and sequences.ndim == 2:
        raise ValueError(
            "sequences must be a list of (T_k, D) arrays, got one 2-D array of shape "
            f"{sequences.shape}; wrap a single sequence in a list"
        )
    if isinstance(sequences, dict | str | bytes) or not isinstance(sequences, Iterable):
        raise TypeError("sequences must be a list of (T_k, D) arrays, got "
                        f"{type(sequences).__name__}")
    sequences = list(sequences)
    names = [f"sequence {k}" for k in range(len(sequences))] if names is None else names
    for k, seq in enumerate(sequences):
        try:
            sequences[k] = real_array(seq, names[k])
        except (TypeError, ValueError) as error:
            raise ValueError(f"{names[k]} is not a numeric (T_k, D) array: {error}") from None
    if not sequences:
        raise ValueError("sequences is empty: need at least one (T_k, D) array")
    n_features = None
    for name, seq in zip(names, sequences, strict=True):
        if seq.ndim != 2 or seq.shape[1] == 0:
            raise ValueError(f"{name} must be 2-D (T_k, D) with D >= 1, got shape {seq.shape}")
        if n_features is None:
            n_features = seq.shape[1]
        if seq.shape[1] != n_features:
            raise ValueError(f"{name} has {seq.shape[1]} columns, {names[0]} has {n_features}")
        if seq.shape[0] == 0:
            raise ValueError(f"{name} has no frames")
        if seq.shape[0] < min_length:
            raise ValueError(
                f"{name} has {seq.shape[0]} frames, fewer than the {min_length} "
                "states of the model"
            )
        bad = np.argwhere(~np.isfinite(seq))
        if bad.size:
            t, d = bad[0]
            raise ValueError(f"{name} has a non-finite value {seq[t, d]} at frame {t}, "
                             f"column {d}")
    return sequences


def check_fitted(model):
    """Raise ``NotFittedError`` unless ``model`` is a fitted :class:`LeftToRightHMM`."""
    if not isinstance(model, LeftToRightHMM):
        raise TypeError(f"expected a LeftToRightHMM, got {type(model).__name__}")
    check_is_fitted(model, "means_", msg="this LeftToRightHMM is not fitted yet: call fit() or "
                                         "build it with LeftToRightHMM.from_parameters()")


def check_sampled_frames(n_frames, what, self_transition):
    """Raise ``ValueError`` naming the longest-lived state when a draw of ``n_frames`` frames
    (``what``, e.g. "3 sampled sequences") is more than :data:`MAX_SAMPLED_FRAMES`."""
    if n_frames > MAX_SAMPLED_FRAMES:
        durations = 1.0 / (1.0 - self_transition)
        i = int(np.argmax(durations))
        raise ValueError(
            f"{what} are {n_frames} frames, more than MAX_SAMPLED_FRAMES = "
            f"{MAX_SAMPLED_FRAMES}: state {i} has a_ii = {float(self_transition[i])!r}, an "
            f"expected duration of {durations[i]:.3g} frames"
        )


def _overflow_error(sequences):
    """The error for data whose Gaussian statistics overflow float64, naming the largest value."""
    k = int(np.argmax([np.abs(seq).max() for seq in sequences]))
    t, d = np.unravel_index(np.argmax(np.abs(sequences[k])), sequences[k].shape)
    return ValueError(
        f"sequence {k} holds {sequences[k][t, d]:g} at frame {t}, column {d}: too large for "
        "Gaussian statistics in float64 (its squared distance to a state mean overflows); "
        "rescale the data"
    )


def _log_densities(sequences, means, variances):
    """``(T_k, N)`` diagonal Gaussian log-densities of each sequence's frames in each state."""
    frames = np.concatenate(sequences)
    log_b = log_multivariate_normal_density(frames, means, variances, "diag")
    if not np.all(np.isfinite(log_b)):
        raise _overflow_error(sequences)
    return np.split(log_b, np.cumsum([len(seq) for seq in sequences])[:-1])


def _e_step(sequences, means, variances, self_transition):
    """:class:`~mimesis.left_to_right.Posteriors` of each sequence (Rabiner Eq. 27, 37)."""
    return forward_backward_many(_log_densities(sequences, means, variances), self_transition)


class LeftToRightHMM(BaseEstimator):
    """Left-to-right continuous HMM with one diagonal Gaussian per state and an exit.

    A sequence enters the first state; from state i each next frame is in state i
    with probability a_ii and in state i + 1 with probability 1 - a_ii; from the
    last state, 1 - a_NN is the probability of leaving the model after the
    current frame. Every sequence therefore starts in the first state, visits
    every state and ends in the last one (HTK's model, used by the reference
    C++ code); a sequence shorter than N frames has probability zero.

    Parameters
    ----------
    n_states : int
        Number of emitting states N.
    random_state : int, numpy Generator or None
        Default seed of :meth:`sample` and of :func:`mimesis.generate`. Fitting is
        deterministic and does not use it.
    n_iter : int
        Maximum number of Baum-Welch (EM) iterations.
    tol : float
        EM stops when an iteration gains less than this in training
        log-likelihood (nats).
    variance_floor : float
        Lower bound on every state variance, in the squared units of the data
        (rad^2 for joint angles; the default 1e-4 rad^2 is a standard deviation of
        0.01 rad, 0.57 deg), applied at the start and in every M-step so that no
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
        (Huang Eq. 5); their sum is the expected length of a sequence.
    n_iter_ : int
        EM iterations run (0 for a model built by :meth:`from_parameters`).
    converged_ : bool
        Whether EM met ``tol`` before ``n_iter`` iterations.
    log_likelihoods_ : ndarray (n_iter_ + 1,)
        Total training log-likelihood (nats) of the starting model and after each
        EM iteration; EM never lets it decrease. The last entry is the fitted
        model's.

    Notes
    -----
    Baum-Welch (Rabiner 1989, Eq. 40, and its Gaussian form, Eq. 53-54): the E-step
    is :func:`mimesis.left_to_right.forward_backward_many` on hmmlearn's diagonal
    Gaussian log-densities; the M-step sets each state's mean and variance to the
    posterior-weighted mean and variance of the frames (variances floored) and
    a_ii = stay_i / (stay_i + leave_i), the expected i -> i transitions over all
    expected transitions out of i. Every training sequence leaves each state
    once, the last one through the exit, so 1 - a_NN is learned like the others.

    Training starts from an even split of every sequence into N segments (means
    and variances of the frames in each segment, pooled over sequences; a k-means
    start would scramble the state order), with a_ii = 1 - N / mean(T_k) but at
    least 0.5 (a zero would stay zero in EM).
    """

    def __init__(self, n_states=10, random_state=None, *, n_iter=100, tol=1e-2,
                 variance_floor=1e-4):
        self.n_states = n_states
        self.random_state = random_state
        self.n_iter = n_iter
        self.tol = tol
        self.variance_floor = variance_floor

    def _check_params(self):
        check_positive_integer("n_states", self.n_states)
        check_positive_integer("n_iter", self.n_iter)
        check_real("tol", self.tol, positive=False)
        check_real("variance_floor", self.variance_floor, positive=True)

    def _set_parameters(self, means, variances, self_transition):
        self.means_ = real_array(means, "means")
        self.variances_ = real_array(variances, "variances")
        self.self_transition_ = real_array(self_transition, "self_transition")
        self.durations_ = 1.0 / (1.0 - self.self_transition_)

    def _m_step(self, frames, posteriors):
        """Means, floored variances and a_ii from the posteriors (Rabiner Eq. 40, 53-54)."""
        gamma = np.concatenate([post.gamma for post in posteriors])
        weight = gamma.sum(axis=0)[:, None]  # >= number of sequences: each state is visited
        means = gamma.T @ frames / weight
        with np.errstate(over="ignore"):
            variances = np.einsum("tn,tnd->nd", gamma, (frames[:, None] - means) ** 2) / weight
        stay = np.sum([post.stay for post in posteriors], axis=0)
        leave = np.sum([post.leave for post in posteriors], axis=0)
        return means, np.maximum(variances, self.variance_floor), stay / (stay + leave)

    def fit(self, sequences):
        """Train by Baum-Welch on a list of ``(T_k, D)`` arrays, each ``T_k >= N``."""
        self._check_params()
        sequences = check_sequences(sequences, min_length=self.n_states)
        n = self.n_states
        frames = np.concatenate(sequences)
        pooled = even_segments(sequences, n)
        with np.errstate(over="ignore", invalid="ignore"):
            means = np.array([p.mean(axis=0) for p in pooled])
            variances = np.maximum([p.var(axis=0) for p in pooled], self.variance_floor)
        if not (np.all(np.isfinite(means)) and np.all(np.isfinite(variances))):
            raise _overflow_error(sequences)
        self_transition = initial_self_transition(sequences, n)
        posteriors = _e_step(sequences, means, variances, self_transition)
        history = [sum(post.log_likelihood for post in posteriors)]
        converged = False
        while not converged and len(history) <= self.n_iter:
            means, variances, self_transition = self._m_step(frames, posteriors)
            posteriors = _e_step(sequences, means, variances, self_transition)
            history.append(sum(post.log_likelihood for post in posteriors))
            converged = history[-1] - history[-2] < self.tol
        self._set_parameters(means, variances, self_transition)
        self.log_likelihoods_ = np.array(history)
        self.n_iter_ = len(history) - 1
        self.converged_ = converged
        return self

    @classmethod
    def from_parameters(cls, means, variances, self_transition, **params):
        """Build a model from ``(N, D)`` means and variances and ``(N,)`` a_ii, without training.

        The last state's ``1 - a_NN`` is its exit probability; every a_ii must lie
        in [0, 1). ``params`` go to the constructor.
        """
        means = real_array(means, "means")
        variances = real_array(variances, "variances")
        self_transition = real_array(self_transition, "self_transition")
        if means.ndim != 2 or means.shape[1] == 0:
            raise ValueError(f"means must be (N, D) with D >= 1, got shape {means.shape}")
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
        model._set_parameters(means, variances, self_transition)
        model.n_iter_ = 0
        model.converged_ = True
        return model

    @property
    def n_features_(self):
        """Number of output dimensions D."""
        check_fitted(self)
        return self.means_.shape[1]

    def _check_sequence(self, sequence):
        check_fitted(self)
        (sequence,) = check_sequences([sequence])
        if sequence.shape[1] != self.n_features_:
            raise ValueError(
                f"sequence has {sequence.shape[1]} columns, the model has {self.n_features_}"
            )
        return sequence

    def score(self, sequence):
        """Log-likelihood (nats) of one ``(T, D)`` sequence, every state path summed.

        The paths start in the first state, move to the same or the next state and
        leave the last state after the last frame
        (:func:`mimesis.left_to_right.log_likelihood`): the model :meth:`sample`
        draws from. A sequence of fewer than N frames scores -inf (probability zero).
        """
        sequence = self._check_sequence(sequence)
        (log_b,) = _log_densities([sequence], self.means_, self.variances_)
        return log_likelihood(log_b, self.self_transition_)

    def predict_proba(self, sequence):
        """State posteriors ``(T, N)`` of one ``(T, D)`` sequence of at least N frames.

        Row t is P(q_t = i | O); the first row is state 0 and the last row the
        last state, with probability 1.
        """
        sequence = self._check_sequence(sequence)
        return _e_step([sequence], self.means_, self.variances_, self.self_transition_)[0].gamma

    def decode(self, sequence):
        """The most probable state path of one ``(T, D)`` sequence of at least N frames.

        Returns ``(log_prob, states)`` as hmmlearn's ``decode``: the path's log joint
        probability with the sequence (nats) and its ``(T,)`` states, from 0 to N - 1
        (:func:`mimesis.left_to_right.viterbi`).
        """
        sequence = self._check_sequence(sequence)
        (log_b,) = _log_densities([sequence], self.means_, self.variances_)
        return viterbi(log_b, self.self_transition_)

    def sample(self, n_sequences=1, random_state=None):
        """Draw ``n_sequences`` output sequences, each from the first state until the last is left.

        Returns a list of ``(T_k, D)`` arrays. ``random_state`` defaults to the
        constructor's.
        """
        rng = check_random_state(self.random_state if random_state is None else random_state)
        outputs, lengths = sample_paths(self, n_sequences, rng)
        return [out[:length] for out, length in zip(outputs, lengths, strict=True)]


def sample_states(model, n_sequences, rng):
    """Sample the state paths of a fitted model, vectorised (the first draw of sample_paths).

    Every state i is visited once, for a geometric number of frames with success
    probability 1 - a_ii (at least one frame). Returns ``states`` of shape
    ``(n_sequences, T_max)``, each path's states 0..N-1 padded with N after its end,
    and ``lengths`` of shape ``(n_sequences,)``. Raises ``ValueError`` naming the
    longest-lived state when the padded draw, ``n_sequences * T_max`` frames, is more
    than :data:`MAX_SAMPLED_FRAMES`.
    """
    check_fitted(model)
    check_positive_integer("n_sequences", n_sequences)
    n_states = len(model.self_transition_)
    stay = rng.geometric(1.0 - model.self_transition_, size=(n_sequences, n_states))
    lengths = stay.sum(axis=1)
    t_max = lengths.max()
    check_sampled_frames(n_sequences * t_max, f"{n_sequences} sampled sequences padded to "
                         f"{t_max} frames", model.self_transition_)
    pad = np.column_stack([stay, t_max - lengths])
    states = np.repeat(np.tile(np.r_[np.arange(n_states), n_states], n_sequences),
                       pad.ravel()).reshape(n_sequences, t_max)
    return states, lengths


def sample_outputs(model, states, rng):
    """Outputs ``(n_sequences, T_max, D)`` along ``states`` (as :func:`sample_states` pads
    them): each frame drawn from its state's Gaussian, zero where a path has ended."""
    n_states = len(model.self_transition_)
    valid = states < n_states
    states = np.minimum(states, n_states - 1)
    noise = rng.standard_normal((*states.shape, model.n_features_))
    outputs = model.means_[states] + np.sqrt(model.variances_[states]) * noise
    outputs[~valid] = 0.0
    return outputs


def sample_paths(model, n_sequences, rng):
    """Sample state paths and outputs of a fitted model, vectorised.

    The paths of :func:`sample_states` (which raises for a draw of more than
    :data:`MAX_SAMPLED_FRAMES`), then each frame's output from its state's Gaussian
    (:func:`sample_outputs`). Returns ``outputs`` of shape ``(n_sequences, T_max, D)``
    (zero after each sequence's end) and ``lengths`` of shape ``(n_sequences,)``.
    """
    states, lengths = sample_states(model, n_sequences, rng)
    return sample_outputs(model, states, rng), lengths
