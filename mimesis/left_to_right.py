"""Forward-backward and Viterbi for a left-to-right model with an exit, in log space.

The model: N emitting states entered in the first one; from state i the next frame
is in state i with probability a_ii and in state i + 1 with probability 1 - a_ii;
from the last state, 1 - a_NN is the probability of leaving the model (HTK's exit
state). A sequence of T frames is admissible only along state paths that start in
state 0, move to the same or the next state at each frame and leave the last
state after frame T: so every sequence ends in the last state, and T >= N.

The recursions are Rabiner's (1989: Eq. 19-21 forward, 23-24 backward, 27 and 37
for the state posteriors and expected transition counts, 32-35 Viterbi) restricted
to the two predecessors of each state and closed by the exit; log P(O) is the
likelihood P(O | proto symbol) that Inamura computes "by forward algorithm"
(Inamura Sec. 3.2, the quantity compared by Eq. 5-6). Everything is in log space
and vectorised over states, so it works for any emission model given as the
``(T, N)`` log emission densities (or probabilities) of each frame in each state.
"""

from dataclasses import dataclass

import numpy as np

from .checks import real_array


@dataclass(frozen=True)
class Posteriors:
    """What :func:`forward_backward` returns for one sequence.

    Attributes
    ----------
    log_likelihood : float
        log P(O) (nats).
    gamma : ndarray (T, N)
        State posteriors P(q_t = i | O); each row sums to 1, ``gamma[0, 0]`` and
        ``gamma[-1, -1]`` are 1.
    stay : ndarray (N,)
        Expected number of i -> i transitions.
    leave : ndarray (N,)
        Expected number of transitions out of i: to i + 1, or for the last state
        to the exit, which every sequence takes once (``leave[-1] == 1``).
    """

    log_likelihood: float
    gamma: np.ndarray
    stay: np.ndarray
    leave: np.ndarray


def even_segments(sequences, n_states):
    """The start of Baum-Welch: every sequence split evenly into ``n_states`` segments, the
    frames of segment i pooled over sequences. Returns a list of N arrays (frames in
    sequence order); a k-means start would scramble the left-to-right order of the states."""
    return [np.concatenate(part) for part in
            zip(*(np.array_split(s, n_states) for s in sequences), strict=True)]


def initial_self_transition(sequences, n_states):
    """The starting a_ii, ``(N,)``: 1 - N / mean(T_k), the even split's stay, but at least 0.5
    (a zero would stay zero in EM)."""
    return np.full(n_states, max(1.0 - n_states / np.mean([len(s) for s in sequences]), 0.5))


def _log_transitions(self_transition, n_states):
    """log a_ii and log(1 - a_ii) of ``(N,)`` a_ii in [0, 1)."""
    a = real_array(self_transition, "self_transition")
    if a.shape != (n_states,):
        raise ValueError(f"self_transition must have shape ({n_states},), got {a.shape}")
    bad = np.flatnonzero(~((a >= 0) & (a < 1)))
    if bad.size:
        raise ValueError(f"self_transition of state {bad[0]} must lie in [0, 1), got {a[bad[0]]}")
    with np.errstate(divide="ignore"):
        return np.log(a), np.log1p(-a)


def _as_log_b(log_b, name="log_b"):
    log_b = real_array(log_b, name)
    if log_b.ndim != 2 or log_b.shape[1] == 0:
        raise ValueError(f"{name} must be (T, N) with N >= 1 states, got shape {log_b.shape}")
    return log_b


def _check_values(log_b, name):
    """Reject NaN and +inf in ``(T, K, N)`` log_b (-inf, a zero probability, is allowed)."""
    bad = ~(log_b < np.inf)
    if bad.any():
        t, k, i = np.argwhere(bad)[0]
        raise ValueError(f"{name.format(k=k)} holds {log_b[t, k, i]} at frame {t}, state {i}")


def _prepare(log_b, self_transition):
    """Checked ``(T, 1, N)`` log_b and the log transitions of one sequence."""
    log_b = _as_log_b(log_b)[:, None]
    _check_values(log_b, "log_b")
    return log_b, *_log_transitions(self_transition, log_b.shape[2])


def _forward(log_b, log_stay, log_move):
    """Log forward variables of K sequences, ``(T, K, N)`` like log_b (Rabiner Eq. 19-20).

    alpha_t(i) = log P(o_1..o_t, q_t = i); only states i and i - 1 precede state i.
    """
    alpha = np.full(log_b.shape, -np.inf)
    alpha[0, :, 0] = log_b[0, :, 0]
    moved = np.full(log_b.shape[1:], -np.inf)
    for t in range(1, len(log_b)):
        np.add(alpha[t - 1, :, :-1], log_move[:-1], out=moved[:, 1:])
        np.logaddexp(alpha[t - 1] + log_stay, moved, out=alpha[t])
        alpha[t] += log_b[t]
    return alpha


def log_likelihood(log_b, self_transition):
    """log P(O) (nats) of one sequence: every admissible path, leaving the last state at the end.

    ``log_b`` is ``(T, N)``, the log emission density of frame t in state i;
    ``self_transition`` the ``(N,)`` a_ii in [0, 1). The forward recursion (Rabiner
    Eq. 19-21; Inamura Sec. 3.2) closed by the exit: log P(O) = alpha_T(N) + log(1 - a_NN).
    Returns -inf when T < N (no admissible path).
    """
    log_b, log_stay, log_move = _prepare(log_b, self_transition)
    if len(log_b) < log_b.shape[2]:
        return -np.inf
    return float(_forward(log_b, log_stay, log_move)[-1, 0, -1] + log_move[-1])


def forward_backward(log_b, self_transition):
    """State posteriors and expected transition counts of one sequence, as :class:`Posteriors`.

    Forward as in :func:`log_likelihood`; backward (Rabiner Eq. 23-24) from
    beta_T(N) = log(1 - a_NN) (the exit) and beta_T(i) = -inf for i < N;
    gamma_t(i) = alpha_t(i) beta_t(i) / P(O) (Eq. 27), and the expected
    transition counts sum xi_t(i, j) (Eq. 37) over t for j = i and j = i + 1.
    Raises ``ValueError`` when the sequence has no admissible path (T < N, or
    every path has zero probability).
    """
    return forward_backward_many([log_b], self_transition)[0]


def forward_backward_many(log_bs, self_transition):
    """:func:`forward_backward` of each ``(T_k, N)`` array of ``log_bs``, computed together.

    The recursions run once over the longest sequence for all K sequences at once
    (padded), which is what makes multi-sequence EM fast. Returns a list of
    :class:`Posteriors`; errors name the sequence index.
    """
    log_bs = [_as_log_b(log_b, f"log_b of sequence {k}") for k, log_b in enumerate(log_bs)]
    if not log_bs:
        raise ValueError("log_bs is empty: need at least one (T, N) array")
    n_states = log_bs[0].shape[1]
    log_stay, log_move = _log_transitions(self_transition, n_states)
    for k, log_b in enumerate(log_bs):
        if log_b.shape[1] != n_states:
            raise ValueError(f"log_b of sequence {k} has {log_b.shape[1]} states, "
                             f"sequence 0 has {n_states}")
        if len(log_b) < n_states:
            raise ValueError(f"sequence {k}: a sequence of {len(log_b)} frames has no path "
                             f"through {n_states} states (each state emits at least one frame)")
    lengths = np.array([len(log_b) for log_b in log_bs])
    n_frames = lengths.max()
    padded = np.zeros((n_frames, len(log_bs), n_states))  # zero past each sequence's end
    for k, log_b in enumerate(log_bs):
        padded[:len(log_b), k] = log_b
    log_b = padded
    _check_values(log_b, "log_b of sequence {k}")
    alpha = _forward(log_b, log_stay, log_move)
    columns = np.arange(len(log_bs))
    total = alpha[lengths - 1, columns, -1] + log_move[-1]
    if not np.all(np.isfinite(total)):
        raise ValueError(f"sequence {np.flatnonzero(~np.isfinite(total))[0]} has probability "
                         "zero under this model: every admissible path passes a frame of zero "
                         "emission probability")
    # backward; beta is -inf after each sequence's end, and the exit at its last frame
    beta = np.full(log_b.shape, -np.inf)
    ending = {t: np.flatnonzero(lengths == t + 1) for t in np.unique(lengths - 1)}
    beta[n_frames - 1, ending[n_frames - 1], -1] = log_move[-1]
    # emitted[t] = log b_i(o_{t+1}) + beta_{t+1}(i), the part shared by the two successors
    emitted = np.empty((n_frames - 1, *log_b.shape[1:]))
    for t in range(n_frames - 2, -1, -1):
        np.add(log_b[t + 1], beta[t + 1], out=emitted[t])
        np.add(emitted[t], log_stay, out=beta[t])
        np.logaddexp(beta[t, :, :-1], emitted[t, :, 1:] + log_move[:-1], out=beta[t, :, :-1])
        if t in ending:
            beta[t, ending[t], -1] = log_move[-1]
    gamma = np.exp(alpha + beta - total[:, None])
    stay = np.exp(alpha[:-1] + log_stay + emitted - total[:, None]).sum(axis=0)
    leave = np.exp(alpha[:-1, :, :-1] + log_move[:-1] + emitted[:, :, 1:]
                   - total[:, None]).sum(axis=0)
    return [Posteriors(log_likelihood=float(total[k]), gamma=gamma[:lengths[k], k],
                       stay=stay[k], leave=np.append(leave[k], 1.0))
            for k in range(len(log_bs))]


def viterbi(log_b, self_transition):
    """The most probable admissible state path of one sequence (Rabiner Eq. 32-35, with the exit).

    Returns ``(log_prob, states)``: the path's log joint probability with the
    sequence (nats, exit included) and its ``(T,)`` int states, starting at 0 and
    ending at N - 1. Raises ``ValueError`` when the sequence has no admissible path
    (T < N, or every path has zero probability), as :func:`forward_backward` does.
    """
    log_b, log_stay, log_move = _prepare(log_b, self_transition)
    log_b = log_b[:, 0]
    n_frames, n_states = log_b.shape
    if n_frames < n_states:
        raise ValueError(f"a sequence of {n_frames} frames has no path through {n_states} "
                         "states (each state emits at least one frame)")
    delta = np.full(n_states, -np.inf)
    delta[0] = log_b[0, 0]
    moved_in = np.zeros((n_frames, n_states), dtype=bool)
    moved = np.full(n_states, -np.inf)
    for t in range(1, n_frames):
        stayed = delta + log_stay
        moved[1:] = delta[:-1] + log_move[:-1]
        moved_in[t] = moved > stayed
        delta = np.maximum(stayed, moved) + log_b[t]
    if delta[-1] == -np.inf:
        raise ValueError("the sequence has probability zero under this model: every "
                         "admissible path passes a frame of zero emission probability")
    states = np.empty(n_frames, dtype=int)
    states[-1] = n_states - 1
    for t in range(n_frames - 1, 0, -1):
        states[t - 1] = states[t] - moved_in[t, states[t]]
    return float(delta[-1] + log_move[-1]), states
