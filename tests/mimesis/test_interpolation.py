import warnings

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError
from toy_models import A, B

from mimesis import LeftToRightHMM, interpolate
from mimesis.interpolation import (
    eq8_interval,
    linear_variance_mixture,
    mixed_stay_times,
    variance_ratio,
)


def pair():
    rng = np.random.default_rng(0)
    return [LeftToRightHMM.from_parameters(rng.normal(size=(6, 3)), rng.uniform(0.1, 1, (6, 3)),
                                           rng.uniform(0.5, 0.95, 6)) for _ in range(2)]


def test_coefficients_one_and_zero_return_the_first_model():
    a, b = pair()
    mixed = interpolate([a, b], [1.0, 0.0])
    np.testing.assert_array_equal(mixed.means_, a.means_)
    np.testing.assert_array_equal(mixed.variances_, a.variances_)
    np.testing.assert_allclose(mixed.self_transition_, a.self_transition_, rtol=1e-13)
    np.testing.assert_allclose(mixed.durations_, a.durations_, rtol=1e-12)


@pytest.mark.parametrize("c", [0.0, 0.25, 0.5, 0.9])
def test_stay_times_and_means_are_linear_in_the_coefficients(c):
    a, b = pair()
    mixed = interpolate([a, b], [1 - c, c])
    np.testing.assert_allclose(mixed.durations_, (1 - c) * a.durations_ + c * b.durations_,
                               rtol=1e-12)
    np.testing.assert_allclose(mixed.means_, (1 - c) * a.means_ + c * b.means_, rtol=1e-12)
    # Eq. 7 inverts Eq. 5
    np.testing.assert_allclose(mixed.self_transition_, 1 - 1 / mixed.durations_, rtol=1e-12)


def test_variances_mix_with_squared_coefficients():
    a, b = pair()
    mixed = interpolate([a, b], [0.5, 0.5])
    np.testing.assert_allclose(mixed.variances_, 0.25 * (a.variances_ + b.variances_),
                               rtol=1e-12)


def test_three_models():
    a, b = pair()
    c = np.array([0.2, 0.3, 0.5])
    mixed = interpolate([a, b, a], c)
    np.testing.assert_allclose(mixed.durations_, 0.7 * a.durations_ + 0.3 * b.durations_)


def test_extrapolation_warns():
    a, b = pair()
    with pytest.warns(UserWarning, match=r"negative mixing coefficients \[-0.1, 1.1\]"):
        interpolate([a, b], [-0.1, 1.1])


def test_eq8_violation_names_the_state():
    long_ = LeftToRightHMM.from_parameters(np.zeros((3, 1)), np.ones((3, 1)), [0.5, 0.9, 0.5])
    short = LeftToRightHMM.from_parameters(np.zeros((3, 1)), np.ones((3, 1)), [0.5, 0.0, 0.5])
    # state 1: -2 * 10 + 3 * 1 = -17 frames; states 0 and 2: -2 * 2 + 3 * 2 = 2 frames
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with pytest.raises(ValueError, match="Eq. 8 violated in state 1: the mixed stay time is "
                                             "-17 frames"):
            interpolate([long_, short], [-2.0, 3.0])


def test_coefficients_must_sum_to_one_and_match_the_models():
    a, b = pair()
    with pytest.raises(ValueError, match=r"\[0.5, 0.6\] sum to 1.1, not 1"):
        interpolate([a, b], [0.5, 0.6])
    with pytest.raises(ValueError, match=r"need 2 mixing coefficients, one per model, got "
                                         r"\[0.2, 0.3, 0.5\]"):
        interpolate([a, b], [0.2, 0.3, 0.5])


def test_models_must_match_and_exist():
    a, _ = pair()
    other = LeftToRightHMM.from_parameters(np.zeros((4, 3)), np.ones((4, 3)), np.full(4, 0.5))
    with pytest.raises(ValueError, match="model 1 has 4 states x 3 dimensions"):
        interpolate([a, other], [0.5, 0.5])
    with pytest.raises(ValueError, match="models is empty"):
        interpolate([], [])


def test_eq8_interval_known_answer_and_its_edges():
    # s^(1) = (2, 5, 4), s^(2) = (3, 1.5, 4): state 1 bounds c above at 2, state 2 below
    # at (1 - 1.5) / 3.5; state 3 sets no bound.
    lo, hi = eq8_interval([A, B])
    assert lo == pytest.approx(-0.5 / 3.5) and hi == pytest.approx(2.0)
    with pytest.warns(UserWarning, match="negative"):
        interpolate([A, B], [hi - 1e-6, 1 - hi + 1e-6])
        with pytest.raises(ValueError, match="Eq. 8 violated in state 0"):
            interpolate([A, B], [hi + 1e-3, 1 - hi - 1e-3])
        with pytest.raises(ValueError, match="Eq. 8 violated in state 1"):
            interpolate([A, B], [lo - 1e-3, 1 - lo + 1e-3])


def test_eq8_interval_is_unbounded_for_equal_stay_times():
    assert eq8_interval([A, A]) == (-np.inf, np.inf)


def test_mixed_stay_times_are_linear_in_c_with_the_anchors_at_the_ends():
    stays = mixed_stay_times([A, B], [0.0, 0.25, 1.0])
    np.testing.assert_allclose(stays[0], B.durations_)
    np.testing.assert_allclose(stays[2], A.durations_)
    np.testing.assert_allclose(stays[1], 0.25 * A.durations_ + 0.75 * B.durations_)


def test_variance_ratio_follows_the_c_squared_rule():
    for c in (0.0, 0.2, 0.5, 1.0):
        expected = 1 - 2 * c * (1 - c)
        assert variance_ratio([A, A], (c, 1 - c)) == pytest.approx(expected)
    assert variance_ratio([A, B], (0.5, 0.5)) == pytest.approx(0.5)


def test_linear_variance_mixture_differs_from_interpolate_only_in_variances():
    mixed = interpolate([A, B], [0.3, 0.7])
    control = linear_variance_mixture([A, B], [0.3, 0.7])
    np.testing.assert_allclose(control.means_, mixed.means_)
    np.testing.assert_allclose(control.self_transition_, mixed.self_transition_)
    np.testing.assert_allclose(control.variances_, 0.3 * 0.05 + 0.7 * 0.2)


@pytest.mark.parametrize("two_model_function", [
    eq8_interval, lambda models: mixed_stay_times(models, [0.5])])
@pytest.mark.parametrize("models, error, message", [
    ([A, B, A], ValueError, "need exactly two models, got 3"),
    ([A, LeftToRightHMM(3)], NotFittedError, "not fitted"),
    ([A, LeftToRightHMM.from_parameters(np.zeros((4, 2)), np.ones((4, 2)), np.full(4, 0.5))],
     ValueError, "model 1 has 4 states x 2 dimensions, model 0 has 3 x 2"),
])
def test_the_two_model_helpers_name_bad_models(two_model_function, models, error, message):
    with pytest.raises(error, match=message):
        two_model_function(models)


def test_coefficients_that_are_not_numbers_are_named():
    with pytest.raises(ValueError, match=r"one number per model, got \{'a': 0.5, 'b': 0.5\}"):
        interpolate([A, B], {"a": 0.5, "b": 0.5})
