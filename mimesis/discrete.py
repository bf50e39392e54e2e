"""Proto-symbols as left-to-right discrete HMMs over motion-element labels (Inamura Eq. 1, 10).

* :class:`LeftToRightDHMM`: {A, B} of Eq. 1, trained by Baum-Welch (B_D, Eq. 10)
  on label sequences, with the start fixed in the first state, only self and
  next-state transitions, and an exit from the last state (the recursions of
  :mod:`mimesis.left_to_right`; hmmlearn's ``CategoricalHMM`` has no exit), and
  an emission floor so that a label never seen in training keeps a finite score.
* :class:`ProtoSymbol`: a DHMM with the :class:`~mimesis.elements.MotionElements`
  it is written in; ``score(theta)`` quantises a ``(T, D)`` motion (Eq. 4) and
  returns log P(O | proto-symbol) (Sec. 3.2), so :func:`mimesis.recognize` takes it.
* :func:`generate_by_averaging`: a motion from a proto-symbol by sampling label
  sequences, decoding them to element means, time-normalising and averaging (the
  averaging of Huang 2013 Sec. II-D applied to the DHMM; Inamura's GA is elsewhere).
* :func:`generation_error`: E_theta of Eq. 12.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError

from .checks import check_positive_integer, check_random_state, check_real, real_array
from .elements import _check_params, baum_welch, check_labels
from .generation import time_normalise
from .hmm import check_sampled_frames, check_sequences
from .left_to_right import even_segments, initial_self_transition, log_likelihood, viterbi


def check_proto_symbol(self_transition, emission):
    """Validate a left-to-right DHMM given as arrays; return them as float arrays.

    ``self_transition`` is ``(N,)`` a_ii in [0, 1); ``emission`` ``(N, M)``, rows
    non-negative and summing to 1. Raises ``ValueError`` naming the bad value.
    """
    a = real_array(self_transition, "self_transition")
    b = real_array(emission, "emission")
    if a.ndim != 1 or b.ndim != 2 or b.shape[0] != a.shape[0]:
        raise ValueError(f"self_transition must be (N,) and emission (N, M); got shapes "
                         f"{a.shape} and {b.shape}")
    bad = np.flatnonzero(~((a >= 0) & (a < 1)))
    if bad.size:
        raise ValueError(f"self_transition of state {bad[0]} must lie in [0, 1), got {a[bad[0]]}")
    if not np.isfinite(b).all() or (b < 0).any():
        i, m = np.argwhere(~np.isfinite(b) | (b < 0))[0]
        raise ValueError(f"emission[{i}, {m}] = {b[i, m]} is not a probability")
    sums = b.sum(axis=1)
    bad = np.flatnonzero(np.abs(sums - 1) > 1e-6)
    if bad.size:
        raise ValueError(f"emission row {bad[0]} sums to {sums[bad[0]]}, not 1")
    return a, b


class LeftToRightDHMM(BaseEstimator):
    """Left-to-right discrete HMM with an exit: the proto-symbol {A, B} (Eq. 1).

    Parameters
    ----------
    n_states : int
        States N (Inamura's "nodes", Sec. 5.4).
    n_symbols : int
        Alphabet size M: labels are ints in [0, M).
    emission_floor : float
        After every M-step each emission probability is raised to at least this
        and the row renormalised (so an unseen label scores about log(floor)).
    n_iter, tol : int, float
        At most ``n_iter`` EM iterations; stop when the log-likelihood gains < ``tol``.
    warm_start : bool
        If True and the model is fitted (or built by :meth:`from_parameters`),
        :meth:`fit` starts EM from the current parameters.
    random_state : int, numpy Generator or None
        Default seed of :meth:`sample`; fitting is deterministic.

    Attributes
    ----------
    emission_ : ndarray (N, M)
        b_i(k); rows sum to 1.
    self_transition_ : ndarray (N,)
        a_ii; a_i,i+1 = 1 - a_ii, and 1 - a_NN is the exit.
    startprob_ : ndarray (N,)
        (1, 0, ..., 0), fixed (Inamura Sec. 2).
    transmat_ : ndarray (N, N)
        A: a_ii on the diagonal, 1 - a_ii above it, zero elsewhere (the last row
        sums to a_NN: the rest is the exit).
    n_iter_, converged_, history_

    Notes
    -----
    Start: every sequence split evenly into N segments, b_i the label frequencies
    of segment i pooled over sequences (floored), a_ii = 1 - N / mean(T_k), at
    least 0.5.
    """

    def __init__(self, n_states=10, n_symbols=None, emission_floor=1e-5, n_iter=100, tol=1e-2,
                 warm_start=False, random_state=None):
        self.n_states = n_states
        self.n_symbols = n_symbols
        self.emission_floor = emission_floor
        self.n_iter = n_iter
        self.tol = tol
        self.warm_start = warm_start
        self.random_state = random_state

    def _validate(self):
        _check_params(self)
        check_positive_integer("n_symbols", self.n_symbols)
        check_real("emission_floor", self.emission_floor, positive=True)
        if not self.emission_floor < 1.0 / self.n_symbols:
            raise ValueError(f"emission_floor must lie in (0, 1/n_symbols), got "
                             f"{self.emission_floor!r}")

    def _floor(self, emission):
        emission = np.maximum(emission, self.emission_floor)
        return emission / emission.sum(axis=1, keepdims=True)

    @classmethod
    def from_parameters(cls, emission, self_transition, **params):
        """A model with ``(N, M)`` emission rows and ``(N,)`` a_ii in [0, 1), untrained.

        Raises ``ValueError`` naming a bad entry (:func:`check_proto_symbol`).
        """
        self_transition, emission = check_proto_symbol(self_transition, emission)
        model = cls(n_states=len(emission), n_symbols=emission.shape[1], **params)
        model._validate()
        model.emission_, model.self_transition_ = emission, self_transition
        model.n_iter_, model.converged_, model.history_ = 0, True, []
        return model

    def _check_fitted(self):
        if not hasattr(self, "emission_"):
            raise NotFittedError("this LeftToRightDHMM is not fitted yet: call fit() or build "
                                 "it with LeftToRightDHMM.from_parameters()")

    def _check_sequences(self, sequences):
        if isinstance(sequences, np.ndarray) and sequences.ndim == 1:
            raise ValueError("sequences must be a list of label arrays, got one 1-D array; "
                             "wrap a single sequence in a list")
        out = [check_labels(s, self.n_symbols, f"sequence {k}") for k, s in enumerate(sequences)]
        if not out:
            raise ValueError("sequences is empty: need at least one label sequence")
        short = [k for k, s in enumerate(out) if len(s) < self.n_states]
        if short:
            raise ValueError(f"sequence {short[0]} has {len(out[short[0]])} labels, fewer than "
                             f"the {self.n_states} states")
        return out

    def fit(self, sequences):
        """Baum-Welch (B_D, Eq. 10) on a list of ``(T_k,)`` int label arrays, each T_k >= N."""
        self._validate()
        warm = self.warm_start and hasattr(self, "emission_")
        if warm:
            for name, fitted in zip(("n_states", "n_symbols"), self.emission_.shape, strict=True):
                if getattr(self, name) != fitted:
                    raise ValueError(f"warm_start: {name} = {getattr(self, name)} does not match "
                                     f"the fitted emission_ of shape {self.emission_.shape}; set "
                                     f"{name}={fitted} or warm_start=False")
        sequences = self._check_sequences(sequences)
        n, m = self.n_states, self.n_symbols
        if warm:
            stay = self.self_transition_
        else:
            counts = np.array([np.bincount(part, minlength=m)
                               for part in even_segments(sequences, n)], dtype=float)
            self.emission_ = self._floor(counts / counts.sum(axis=1, keepdims=True))
            stay = initial_self_transition(sequences, n)

        def log_emissions():
            log_e = np.log(self.emission_)
            return [log_e[:, s].T for s in sequences]

        def m_step(posteriors):
            counts = np.zeros((m, n))
            for s, p in zip(sequences, posteriors, strict=True):
                np.add.at(counts, s, p.gamma)
            self.emission_ = self._floor(counts.T / counts.sum(axis=0)[:, None])

        self.self_transition_, self.history_, self.converged_ = baum_welch(
            log_emissions, m_step, stay, self.n_iter, self.tol)
        self.n_iter_ = len(self.history_)
        return self

    @property
    def startprob_(self):
        self._check_fitted()
        start = np.zeros(self.n_states)
        start[0] = 1.0
        return start

    @property
    def transmat_(self):
        self._check_fitted()
        a = self.self_transition_
        return np.diag(a) + np.diag(1.0 - a[:-1], k=1)

    def _log_b(self, labels):
        self._check_fitted()
        labels = check_labels(labels, self.n_symbols)
        return np.log(self.emission_)[:, labels].T

    def score(self, labels):
        """log P(O | A, B) (nats) of one label sequence: forward with the exit (Sec. 3.2).

        -inf when the sequence is shorter than N (no path through every state).
        """
        return log_likelihood(self._log_b(labels), self.self_transition_)

    def viterbi(self, labels):
        """``(log_prob, states)`` of the best admissible state path (exit included)."""
        return viterbi(self._log_b(labels), self.self_transition_)

    def floor_share(self, labels):
        """The share of the Viterbi path's log-probability that the emission floor pays.

        The best admissible path's log P(O, Q) (exit included) is a sum of
        transition and emission terms; this is the sum of the emission terms of the
        frames whose label the path's state emits at the floor (b <= floor: a label
        that state never emitted in training), over the whole, in [0, 1].
        """
        log_b = self._log_b(labels)
        log_prob, states = viterbi(log_b, self.self_transition_)
        emitted = log_b[np.arange(len(states)), states]
        floored = np.exp(emitted) <= self.emission_floor * (1 + 1e-9)
        return abs(float(emitted[floored].sum() / log_prob)) if log_prob < 0 else 0.0

    def sample(self, n_sequences=1, random_state=None):
        """Label sequences ``[(T_k,) int]``: each state a geometric number of frames, then exit.

        Raises ``ValueError`` when they would be more than
        :data:`mimesis.hmm.MAX_SAMPLED_FRAMES` frames in all.
        """
        self._check_fitted()
        check_positive_integer("n_sequences", n_sequences)
        rng = check_random_state(self.random_state if random_state is None else random_state)
        stays = rng.geometric(1.0 - self.self_transition_, size=(n_sequences, self.n_states))
        check_sampled_frames(stays.sum(), f"{n_sequences} sampled label sequences",
                             self.self_transition_)
        cumulative = np.cumsum(self.emission_, axis=1)
        out = []
        for stay in stays:
            states = np.repeat(np.arange(self.n_states), stay)
            u = rng.random(len(states))
            labels = (u[:, None] > cumulative[states]).sum(axis=1)
            out.append(np.minimum(labels, self.n_symbols - 1))
        return out


class ProtoSymbol:
    """A proto-symbol over its motion elements: scores and generates ``(T, D)`` motions.

    ``elements`` is a fitted :class:`~mimesis.elements.MotionElements`, ``dhmm`` a
    fitted :class:`LeftToRightDHMM` over its labels.
    """

    def __init__(self, elements, dhmm):
        if not isinstance(dhmm, LeftToRightDHMM):
            raise TypeError(f"dhmm must be a fitted LeftToRightDHMM, got {dhmm!r:.80}")
        dhmm._check_fitted()
        if dhmm.n_symbols != elements.n_elements_:
            raise ValueError(f"the DHMM has {dhmm.n_symbols} symbols, the motion elements "
                             f"{elements.n_elements_}")
        self.elements = elements
        self.dhmm = dhmm

    def __sklearn_is_fitted__(self):
        return True  # built from fitted parts only

    def score(self, theta):
        """log P(O | proto-symbol) of a ``(T, D)`` motion, O its Eq. 4 labels."""
        return self.dhmm.score(self.elements.quantize(theta))

    def floor_share(self, theta):
        """:meth:`LeftToRightDHMM.floor_share` of a ``(T, D)`` motion's Eq. 4 labels."""
        return self.dhmm.floor_share(self.elements.quantize(theta))

    @classmethod
    def fit(cls, elements, sequences, n_states=10, **params):
        """Quantise ``(T_k, D)`` motions and train a DHMM of ``n_states`` on their labels."""
        labels = [elements.quantize(s) for s in check_sequences(sequences)]
        dhmm = LeftToRightDHMM(n_states, elements.n_elements_, **params).fit(labels)
        return cls(elements, dhmm)


def fit_proto_symbols(elements, sequences_by_behaviour, n_states=10, **params):
    """``{behaviour: ProtoSymbol}``, one DHMM per behaviour over the shared elements."""
    if not isinstance(sequences_by_behaviour, dict):
        raise TypeError("sequences_by_behaviour must be a dict behaviour -> list of (T, D) "
                        f"arrays, got {type(sequences_by_behaviour).__name__}")
    return {b: ProtoSymbol.fit(elements, seqs, n_states, **params)
            for b, seqs in sequences_by_behaviour.items()}


def check_is_proto_symbol(proto_symbol):
    """Raise ``TypeError`` unless ``proto_symbol`` is a :class:`ProtoSymbol`."""
    if not isinstance(proto_symbol, ProtoSymbol):
        raise TypeError(f"proto_symbol must be a mimesis.discrete.ProtoSymbol, got "
                        f"{proto_symbol!r:.80}")


def generate_by_averaging(proto_symbol, n_samples=30, random_state=None):
    """A ``(T_u, D)`` motion: the average of ``n_samples`` sampled, decoded, time-normalised ones.

    Each sample is a label sequence drawn from the DHMM (first state to exit),
    decoded to the element means; all are resampled to T_u, the rounded mean
    sampled length (:func:`mimesis.generation.time_normalise`), and averaged.
    """
    check_is_proto_symbol(proto_symbol)
    check_positive_integer("n_samples", n_samples)
    labels = proto_symbol.dhmm.sample(n_samples, random_state)
    lengths = np.array([len(s) for s in labels])
    D = proto_symbol.elements.means_.shape[1]
    padded = np.zeros((n_samples, lengths.max(), D))
    for k, s in enumerate(labels):
        padded[k, :len(s)] = proto_symbol.elements.decode(s)
    return time_normalise(padded, lengths, int(round(lengths.mean()))).mean(axis=0)


def mean_motion(sequences, n_frames=None):
    """The time-normalised mean of ``(T_k, D)`` motions (theta_in of Eq. 12): ``(n_frames, D)``.

    ``n_frames`` (a positive integer) defaults to the rounded mean length.
    """
    sequences = check_sequences(sequences)
    lengths = np.array([len(s) for s in sequences])
    padded = np.zeros((len(sequences), lengths.max(), sequences[0].shape[1]))
    for k, s in enumerate(sequences):
        padded[k, :len(s)] = s
    n_frames = int(round(lengths.mean())) if n_frames is None else n_frames
    return time_normalise(padded, lengths, n_frames).mean(axis=0)


def generation_error(theta_in, theta_out):
    """E_theta (Eq. 12): the time average of |theta_in(t) - theta_out(t)| (Euclidean, data units).

    ``theta_out`` is first time-normalised to the length of ``theta_in``
    (both ``(T, D)``, same D), so the integral is over the same 0..T.
    """
    theta_in, theta_out = check_sequences([theta_in, theta_out], names=("theta_in", "theta_out"))
    resampled = (theta_out if len(theta_out) == len(theta_in) else
                 time_normalise(theta_out[None], [len(theta_out)], len(theta_in))[0])
    return float(np.mean(np.linalg.norm(theta_in - resampled, axis=1)))
