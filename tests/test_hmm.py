import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import norm
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM

MEANS = np.array([[0.0, 0.0], [2.0, 1.0], [4.0, -1.0], [6.0, 0.5]])
VARIANCES = np.full((4, 2), 0.04)
STAY = np.array([0.9, 0.8, 0.95, 0.9])


def known_model():
    return LeftToRightHMM.from_parameters(MEANS, VARIANCES, STAY)


def forward_log_likelihood(model, seq):
    """Log-likelihood by a plain forward recursion, allowing the sequence to end anywhere."""
    log_b = norm.logpdf(seq[:, None, :], model.means_, np.sqrt(model.variances_)).sum(axis=2)
    n = model.n_states
    trans = np.diag(model.self_transition_) + np.diag(1 - model.self_transition_[:-1], 1)
    trans[-1, -1] = 1.0
    with np.errstate(divide="ignore"):
        log_a = np.log(trans)
    alpha = np.full(n, -np.inf)
    alpha[0] = log_b[0, 0]
    for t in range(1, len(seq)):
        alpha = logsumexp(alpha[:, None] + log_a, axis=0) + log_b[t]
    return logsumexp(alpha)


def test_from_parameters_durations_follow_eq5():
    model = known_model()
    np.testing.assert_allclose(model.durations_, 1 / (1 - STAY))
    assert model.n_features_ == 2


def test_fit_recovers_means_variances_and_durations():
    train = known_model().sample(200, random_state=1)
    model = LeftToRightHMM(n_states=4).fit(train)
    np.testing.assert_allclose(model.means_, MEANS, atol=0.05)
    np.testing.assert_allclose(model.variances_, VARIANCES, rtol=0.2)
    np.testing.assert_allclose(model.durations_, 1 / (1 - STAY), rtol=0.2)
    assert model.converged_


def test_last_state_duration_is_the_frames_spent_there():
    train = known_model().sample(60, random_state=2)
    model = LeftToRightHMM(n_states=4).fit(train)
    assert model.self_transition_[-1] == pytest.approx(1 - 1 / model.durations_[-1])
    # the last state is well separated, so its posterior frames are the frames near its mean
    frames_near_last = np.mean([np.sum(np.abs(s[:, 0] - 6.0) < 1.0) for s in train])
    assert model.durations_[-1] == pytest.approx(frames_near_last, rel=0.05)


def test_fit_is_deterministic():
    train = known_model().sample(20, random_state=3)
    a = LeftToRightHMM(n_states=4).fit(train)
    b = LeftToRightHMM(n_states=4).fit(train)
    np.testing.assert_array_equal(a.means_, b.means_)
    np.testing.assert_array_equal(a.self_transition_, b.self_transition_)


def test_variance_floor_holds_for_a_constant_column():
    train = [np.column_stack([s[:, 0], np.ones(len(s))]) for s in known_model().sample(20, 4)]
    model = LeftToRightHMM(n_states=4, variance_floor=1e-3).fit(train)
    np.testing.assert_allclose(model.variances_[:, 1], 1e-3)
    assert np.all(model.variances_ >= 1e-3)


def test_score_matches_a_plain_forward_recursion():
    model = known_model()
    seq = model.sample(1, random_state=5)[0]
    assert model.score(seq) == pytest.approx(forward_log_likelihood(model, seq), rel=1e-9)


def test_sample_lengths_average_the_total_duration():
    model = known_model()
    lengths = [len(s) for s in model.sample(4000, random_state=6)]
    assert np.mean(lengths) == pytest.approx(model.durations_.sum(), rel=0.03)
    assert min(lengths) >= model.n_states


def test_sample_is_seeded():
    a = known_model().sample(3, random_state=7)
    b = known_model().sample(3, random_state=7)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_short_sequence_is_named():
    train = known_model().sample(3, random_state=8) + [np.zeros((3, 2))]
    with pytest.raises(ValueError, match="sequence 3 has 3 frames"):
        LeftToRightHMM(n_states=4).fit(train)


def test_nan_is_named_with_frame_and_column():
    train = known_model().sample(3, random_state=9)
    train[1][5, 1] = np.nan
    with pytest.raises(ValueError, match="sequence 1 has a non-finite value nan at frame 5, "
                                         "column 1"):
        LeftToRightHMM(n_states=4).fit(train)


def test_inf_in_scored_sequence_is_named():
    seq = np.zeros((10, 2))
    seq[2, 0] = np.inf
    with pytest.raises(ValueError, match="inf at frame 2, column 0"):
        known_model().score(seq)


def test_mismatched_columns_are_named():
    with pytest.raises(ValueError, match="sequence 1 has 3 columns, sequence 0 has 2"):
        LeftToRightHMM(n_states=2).fit([np.zeros((5, 2)), np.zeros((5, 3))])
    with pytest.raises(ValueError, match="sequence has 3 columns, the model has 2"):
        known_model().score(np.zeros((10, 3)))


def test_empty_sequence_list():
    with pytest.raises(ValueError, match="sequences is empty"):
        LeftToRightHMM().fit([])


def test_unfitted_model_cannot_score_or_sample():
    with pytest.raises(NotFittedError, match="not fitted"):
        LeftToRightHMM().score(np.zeros((10, 2)))
    with pytest.raises(NotFittedError, match="not fitted"):
        LeftToRightHMM().sample(1)


def test_from_parameters_rejects_bad_values():
    with pytest.raises(ValueError, match=r"self_transition of state 3 must lie in \[0, 1\), "
                                         r"got 1.0"):
        LeftToRightHMM.from_parameters(MEANS, VARIANCES, [0.9, 0.9, 0.9, 1.0])
    with pytest.raises(ValueError, match="variances of state 1 must be > 0"):
        bad = VARIANCES.copy()
        bad[1, 0] = 0.0
        LeftToRightHMM.from_parameters(MEANS, bad, STAY)
    with pytest.raises(ValueError, match=r"self_transition must have shape \(4,\)"):
        LeftToRightHMM.from_parameters(MEANS, VARIANCES, STAY[:3])


def test_sequences_as_long_as_the_model_give_one_frame_states():
    train = [np.arange(3.0)[:, None], np.arange(3.0)[:, None] + 0.01]
    model = LeftToRightHMM(n_states=3).fit(train)
    np.testing.assert_allclose(model.durations_, 1.0)
    np.testing.assert_allclose(model.means_[:, 0], [0.005, 1.005, 2.005])


def test_constructor_seed_is_the_default_of_sample():
    seeded = LeftToRightHMM.from_parameters(MEANS, VARIANCES, STAY, random_state=11)
    np.testing.assert_array_equal(seeded.sample(1)[0], known_model().sample(1, 11)[0])
