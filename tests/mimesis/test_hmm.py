import itertools
import re
import warnings

import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import norm
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM
from mimesis.left_to_right import log_likelihood
from robot.demonstrations import PRIMITIVES, load_primitive

MEANS = np.array([[0.0, 0.0], [2.0, 1.0], [4.0, -1.0], [6.0, 0.5]])
VARIANCES = np.full((4, 2), 0.04)
STAY = np.array([0.9, 0.8, 0.95, 0.9])


def known_model():
    return LeftToRightHMM.from_parameters(MEANS, VARIANCES, STAY)


def brute_force_score(model, seq):
    """log P(O) summed over every split of the T frames into N consecutive runs of >= 1 frame.

    A run of d frames in state i has probability a_ii^(d - 1) (1 - a_ii): it stays
    d - 1 times and leaves once (the last state through the exit).
    """
    log_b = norm.logpdf(seq[:, None, :], model.means_, np.sqrt(model.variances_)).sum(axis=2)
    a = model.self_transition_
    n_frames, n_states = len(seq), model.n_states
    terms = []
    for cuts in itertools.combinations(range(1, n_frames), n_states - 1):
        runs = np.diff([0, *cuts, n_frames])
        states = np.repeat(np.arange(n_states), runs)
        terms.append(log_b[np.arange(n_frames), states].sum()
                     + np.sum((runs - 1) * np.log(a) + np.log1p(-a)))
    return logsumexp(terms) if terms else -np.inf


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


@pytest.mark.parametrize("n_frames", [3, 6])
def test_score_is_the_sum_over_every_admissible_path(n_frames):
    model = LeftToRightHMM.from_parameters(MEANS[:3], VARIANCES[:3] * 10, STAY[:3])
    seq = np.random.default_rng(n_frames).normal(2.0, 2.0, (n_frames, 2))
    assert model.score(seq) == pytest.approx(brute_force_score(model, seq), abs=1e-9)


def test_score_of_a_sequence_shorter_than_the_model_is_minus_infinity():
    assert known_model().score(np.zeros((3, 2))) == -np.inf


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


def test_empty_sequences_and_columns_are_named():
    with pytest.raises(ValueError, match="sequence 0 has no frames"):
        known_model().score(np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"sequence 1 must be 2-D \(T_k, D\) with D >= 1"):
        LeftToRightHMM(n_states=2).fit([np.zeros((5, 1)), np.zeros((5, 0))])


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


# a known 5-state model whose states are 20 standard deviations apart, so that the state of
# every sampled frame is its nearest mean and the realised durations can be counted
MEANS_5 = np.column_stack([np.arange(5.0), 0.5 * (np.arange(5) % 2)])
STAY_5 = np.array([0.9, 0.8, 0.92, 0.85, 0.9])


def five_state_training_set():
    truth = LeftToRightHMM.from_parameters(MEANS_5, np.full((5, 2), 0.0025), STAY_5)
    train = truth.sample(15, random_state=21)
    states = [np.argmin(np.linalg.norm(s[:, None] - MEANS_5, axis=2), axis=1) for s in train]
    assert all(np.all(np.diff(q) >= 0) and q[0] == 0 and q[-1] == 4 for q in states)
    realised = np.mean([np.bincount(q, minlength=5) for q in states], axis=0)
    return train, realised


def test_fit_matches_realised_durations_and_means_of_a_known_model():
    train, realised = five_state_training_set()
    model = LeftToRightHMM(n_states=5).fit(train)
    np.testing.assert_allclose(model.durations_, realised, rtol=0.05)
    np.testing.assert_allclose(model.means_, MEANS_5, atol=0.05)


def test_every_training_sequence_ends_in_the_last_state():
    train, _ = five_state_training_set()
    model = LeftToRightHMM(n_states=5).fit(train)
    for seq in train:
        gamma = model.predict_proba(seq)
        assert gamma[0, 0] == pytest.approx(1.0, abs=1e-12)
        assert gamma[-1, -1] == pytest.approx(1.0, abs=1e-12)


def test_decode_finds_the_sampled_states():
    train, _ = five_state_training_set()
    model = LeftToRightHMM.from_parameters(MEANS_5, np.full((5, 2), 0.0025), STAY_5)
    for seq in train[:3]:
        log_prob, states = model.decode(seq)
        nearest = np.argmin(np.linalg.norm(seq[:, None] - MEANS_5, axis=2), axis=1)
        np.testing.assert_array_equal(states, nearest)
        assert log_prob <= model.score(seq)


def test_durations_sum_to_the_mean_training_length():
    # each sequence leaves every state once, so s_i = (frames expected in i) / K
    train = known_model().sample(15, random_state=22)
    model = LeftToRightHMM(n_states=4).fit(train)
    assert model.durations_.sum() == pytest.approx(np.mean([len(s) for s in train]), rel=1e-9)


def test_log_likelihood_never_decreases_over_em():
    overlapping = LeftToRightHMM.from_parameters(MEANS, np.full((4, 2), 1.0), STAY)
    model = LeftToRightHMM(n_states=4, tol=1e-6).fit(overlapping.sample(15, random_state=23))
    history = model.log_likelihoods_
    assert model.n_iter_ >= 10 and len(history) == model.n_iter_ + 1
    assert np.all(np.diff(history) >= -1e-9 * np.abs(history[1:]))
    assert history[-1] > history[0]


def test_fitted_model_samples_the_lengths_it_was_trained_on():
    train = known_model().sample(15, random_state=24)
    model = LeftToRightHMM(n_states=4).fit(train)
    lengths = [len(s) for s in model.sample(4000, random_state=25)]
    assert np.mean(lengths) == pytest.approx(model.durations_.sum(), rel=0.03)


@pytest.mark.parametrize("primitive", PRIMITIVES)
def test_durations_match_the_demonstrations_lengths(primitive):
    sequences = load_primitive(primitive).sequences
    model = LeftToRightHMM(n_states=10).fit(sequences)
    assert model.durations_.sum() == pytest.approx(np.mean([len(s) for s in sequences]),
                                                   rel=0.02)
    assert all(model.predict_proba(s)[-1, -1] == pytest.approx(1.0) for s in sequences)


def test_is_a_scikit_learn_estimator():
    model = LeftToRightHMM(n_states=4, variance_floor=1e-3)
    assert model.get_params() == {"n_states": 4, "random_state": None, "n_iter": 100,
                                  "tol": 1e-2, "variance_floor": 1e-3}
    fitted = clone(model).set_params(n_states=3).fit(known_model().sample(5, random_state=26))
    assert fitted.means_.shape == (3, 2)
    assert not hasattr(model, "means_")


@pytest.mark.parametrize(("name", "value", "message"), [
    ("n_states", True, "n_states must be a positive integer, got True"),
    ("n_states", 2.0, "n_states must be a positive integer, got 2.0"),
    ("n_iter", 0, "n_iter must be a positive integer, got 0"),
    ("variance_floor", np.inf, "variance_floor must be a finite positive number, got inf"),
    ("variance_floor", 0.0, "variance_floor must be a finite positive number, got 0.0"),
    ("tol", np.nan, "tol must be a finite non-negative number, got nan"),
])
def test_bad_parameters_are_named_in_fit(name, value, message):
    model = LeftToRightHMM(n_states=4).set_params(**{name: value})  # accepted until fit
    with pytest.raises(ValueError, match=message):
        model.fit(known_model().sample(3, random_state=27))


def test_values_too_large_for_gaussian_statistics_are_named():
    train = known_model().sample(3, random_state=28)
    train[1][3, 1] = 1e154
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="sequence 1 holds 1e\\+154 at frame 3, column 1: "
                                             "too large for Gaussian statistics"):
            LeftToRightHMM(n_states=4).fit(train)
        with pytest.raises(ValueError, match="sequence 0 holds 1e\\+154 at frame 2"):
            known_model().score(np.vstack([np.zeros((2, 2)), [[1e154, 0.0]], np.zeros((5, 2))]))


def test_sample_and_score_describe_the_same_lengths():
    # with emissions ignored (log b = 0) the forward recursion gives P(T = t), the length
    # distribution that sample() draws from; with the exit it sums to 1 over t
    model = known_model()
    t_range = np.arange(1, 300)
    p_length = np.exp([log_likelihood(np.zeros((t, 4)), model.self_transition_)
                       for t in t_range])
    assert 1 - 1e-5 < p_length.sum() <= 1 + 1e-12  # the rest is the tail beyond 299 frames
    lengths = np.array([len(s) for s in model.sample(5000, random_state=29)])
    empirical = np.bincount(lengths, minlength=t_range[-1] + 1)[t_range] / len(lengths)
    assert np.abs(empirical - p_length).max() < 0.01  # about 4 binomial SD
    assert np.abs(np.cumsum(empirical) - np.cumsum(p_length)).max() < 0.03  # KS, 0.1 %


@pytest.mark.parametrize("value", ["x", -1, 2.5, True])
@pytest.mark.parametrize("call", ["sample", "constructor", "generate", "dhmm", "chmm", "ga"])
def test_a_bad_random_state_is_named_at_every_call_site(call, value):
    from mimesis import LeftToRightDHMM, MixtureCHMM, generate
    from mimesis.genetic import genetic_search

    run = {
        "sample": lambda: known_model().sample(1, random_state=value),
        "constructor": lambda: LeftToRightHMM.from_parameters(MEANS, VARIANCES, STAY,
                                                              random_state=value).sample(1),
        "generate": lambda: generate(known_model(), 3, random_state=value),
        "dhmm": lambda: LeftToRightDHMM.from_parameters([[0.5, 0.5]], [0.5]).sample(1, value),
        "chmm": lambda: MixtureCHMM(2, 1, random_state=value).fit([np.arange(12.0).reshape(6, 2)]),
        "ga": lambda: genetic_search([0.5], [[0.5, 0.5]], 3, random_state=value),
    }[call]
    with pytest.raises(ValueError, match=rf"random_state must be None, a non-negative integer or "
                                         rf"a numpy Generator, got {re.escape(repr(value))}"):
        run()


def test_numpy_seeds_still_seed_as_before():
    model = known_model()
    first = model.sample(2, random_state=5)
    for seed in (np.int64(5), np.random.default_rng(5), np.random.SeedSequence(5)):
        np.testing.assert_array_equal(np.concatenate(model.sample(2, random_state=seed)),
                                      np.concatenate(first))


@pytest.mark.parametrize(("sequences", "error", "message"), [
    (None, TypeError, "sequences must be a list of (T_k, D) arrays, got NoneType"),
    ({"a": np.zeros((5, 2))}, TypeError, "sequences must be a list of (T_k, D) arrays, got dict"),
    ("abc", TypeError, "sequences must be a list of (T_k, D) arrays, got str"),
    ([np.zeros((5, 2)), [[1.0, 2.0], [3.0]]], ValueError,
     "sequence 1 is not a numeric (T_k, D) array: setting an array element"),
])
def test_what_is_not_a_list_of_arrays_is_named(sequences, error, message):
    with pytest.raises(error, match=re.escape(message)):
        LeftToRightHMM(n_states=2).fit(sequences)


def test_from_parameters_needs_a_column():
    with pytest.raises(ValueError, match=r"means must be \(N, D\) with D >= 1, got shape \(2, 0\)"):
        LeftToRightHMM.from_parameters(np.zeros((2, 0)), np.zeros((2, 0)), [0.5, 0.5])
