import itertools

import numpy as np
import pytest
from scipy.special import logsumexp

from mimesis.left_to_right import forward_backward, forward_backward_many, log_likelihood, viterbi


def admissible_paths(n_frames, n_states):
    """Every path from state 0 to state N - 1 moving to the same or the next state."""
    for moves in itertools.combinations(range(1, n_frames), n_states - 1):
        states = np.zeros(n_frames, dtype=int)
        for t in moves:
            states[t:] += 1
        yield states


def path_log_prob(log_b, a, states):
    """log P(O, Q): emissions, transitions along the path and the exit from the last state."""
    stays = states[1:] == states[:-1]
    return (log_b[np.arange(len(states)), states].sum()
            + np.log(a[states[:-1][stays]]).sum()
            + np.log1p(-a[states[:-1][~stays]]).sum()
            + np.log1p(-a[-1]))


def brute_force(log_b, a):
    paths = list(admissible_paths(*log_b.shape))
    logs = np.array([path_log_prob(log_b, a, q) for q in paths])
    total = logsumexp(logs)
    weights = np.exp(logs - total)
    n_states = log_b.shape[1]
    gamma = np.zeros(log_b.shape)
    stay, leave = np.zeros(n_states), np.zeros(n_states)
    for w, q in zip(weights, paths, strict=True):
        gamma[np.arange(len(q)), q] += w
        np.add.at(stay, q[:-1][q[1:] == q[:-1]], w)
        np.add.at(leave, q[:-1][q[1:] != q[:-1]], w)
    leave[-1] += 1.0  # the exit
    best = int(np.argmax(logs))
    return total, gamma, stay, leave, logs[best], paths[best]


CASES = [(6, 3, 0), (3, 3, 1), (8, 4, 2), (7, 1, 3)]


def random_case(n_frames, n_states, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 3, (n_frames, n_states)), rng.uniform(0.05, 0.95, n_states)


@pytest.mark.parametrize(("n_frames", "n_states", "seed"), CASES)
def test_equals_brute_force_enumeration(n_frames, n_states, seed):
    log_b, a = random_case(n_frames, n_states, seed)
    total, gamma, stay, leave, best_log, best_path = brute_force(log_b, a)
    assert log_likelihood(log_b, a) == pytest.approx(total, abs=1e-9)
    post = forward_backward(log_b, a)
    assert post.log_likelihood == pytest.approx(total, abs=1e-9)
    np.testing.assert_allclose(post.gamma, gamma, atol=1e-9)
    np.testing.assert_allclose(post.stay, stay, atol=1e-9)
    np.testing.assert_allclose(post.leave, leave, atol=1e-9)
    log_prob, states = viterbi(log_b, a)
    assert log_prob == pytest.approx(best_log, abs=1e-9)
    np.testing.assert_array_equal(states, best_path)


def test_posteriors_are_consistent():
    log_b, a = random_case(40, 5, 4)
    post = forward_backward(log_b, a)
    np.testing.assert_allclose(post.gamma.sum(axis=1), 1.0, atol=1e-12)
    assert post.gamma[0, 0] == pytest.approx(1.0, abs=1e-12)
    assert post.gamma[-1, -1] == pytest.approx(1.0, abs=1e-12)
    # every frame but the last leaves its state by staying or moving on; the last one exits
    np.testing.assert_allclose(post.stay + post.leave, post.gamma.sum(axis=0), atol=1e-9)
    np.testing.assert_allclose(post.leave, 1.0, atol=1e-9)  # each state is left exactly once


def test_many_sequences_together_equal_each_alone():
    a = random_case(1, 4, 10)[1]
    log_bs = [random_case(n_frames, 4, 11 + n_frames)[0] for n_frames in (9, 4, 15, 9)]
    for post, log_b in zip(forward_backward_many(log_bs, a), log_bs, strict=True):
        total, gamma, stay, leave, *_ = brute_force(log_b, a)
        assert post.log_likelihood == pytest.approx(total, abs=1e-9)
        np.testing.assert_allclose(post.gamma, gamma, atol=1e-9)
        np.testing.assert_allclose(post.stay, stay, atol=1e-9)
        np.testing.assert_allclose(post.leave, leave, atol=1e-9)
    with pytest.raises(ValueError, match="sequence 1: a sequence of 3 frames has no path"):
        forward_backward_many([log_bs[0], log_bs[0][:3]], a)


def test_sequence_as_long_as_the_model_has_one_path():
    log_b, a = random_case(4, 4, 5)
    post = forward_backward(log_b, a)
    np.testing.assert_allclose(post.gamma, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(post.stay, 0.0, atol=1e-12)
    np.testing.assert_array_equal(viterbi(log_b, a)[1], np.arange(4))


def test_zero_self_transition_forces_one_frame_per_state():
    log_b, a = random_case(6, 3, 6)
    a[1] = 0.0
    total, gamma, *_ = brute_force(log_b, np.where(a == 0, 1e-300, a))
    assert log_likelihood(log_b, a) == pytest.approx(total, abs=1e-9)
    post = forward_backward(log_b, a)
    assert post.stay[1] == 0.0
    np.testing.assert_allclose(post.gamma.sum(axis=0)[1], 1.0, atol=1e-12)


def test_shorter_than_the_model():
    log_b, a = random_case(2, 3, 7)
    assert log_likelihood(log_b, a) == -np.inf
    with pytest.raises(ValueError, match="2 frames has no path through 3 states"):
        forward_backward(log_b, a)
    with pytest.raises(ValueError, match="2 frames has no path through 3 states"):
        viterbi(log_b, a)


def test_long_sequence_stays_finite():
    log_b, a = random_case(5000, 10, 8)
    log_b -= 50.0  # a probability space recursion would underflow to 0 here
    post = forward_backward(log_b, a)
    assert np.isfinite(post.log_likelihood)
    np.testing.assert_allclose(post.gamma.sum(axis=1), 1.0, atol=1e-9)


def test_bad_input_is_named():
    log_b, a = random_case(6, 3, 9)
    with pytest.raises(ValueError, match=r"self_transition of state 2 must lie in \[0, 1\), "
                                         r"got 1.0"):
        log_likelihood(log_b, [0.5, 0.5, 1.0])
    with pytest.raises(ValueError, match=r"self_transition must have shape \(3,\)"):
        log_likelihood(log_b, [0.5, 0.5])
    log_b[4, 1] = np.nan
    with pytest.raises(ValueError, match="holds nan at frame 4, state 1"):
        forward_backward(log_b, a)
    with pytest.raises(ValueError, match="probability zero"):
        forward_backward(np.full((6, 3), -np.inf), a)
    with pytest.raises(ValueError, match="probability zero"):  # not a path that skips state 0
        viterbi(np.full((6, 3), -np.inf), a)
    with pytest.raises(ValueError, match=r"must be \(T, N\) with N >= 1 states"):
        log_likelihood(np.zeros((5, 0)), [])
