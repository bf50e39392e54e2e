import numpy as np
import pytest

from mimesis import EffectModel

C2 = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])


def test_exact_line_is_recovered_and_inverse_round_trips():
    model = EffectModel().fit(C2, 0.15 + 0.25 * C2)
    assert model.coef_ == pytest.approx(0.25)
    assert model.intercept_ == pytest.approx(0.15)
    assert model.r2_ == pytest.approx(1.0)
    assert model.loo_rmse_ == pytest.approx(0.0, abs=1e-12)
    effects = np.array([0.2, 0.3, 0.35])
    pairs = model.inverse(effects)
    np.testing.assert_allclose(pairs.sum(axis=1), 1.0)
    np.testing.assert_allclose(model.predict(pairs), effects)
    np.testing.assert_allclose(model.predict(pairs[:, 1]), effects)


def test_pairs_and_second_coefficients_give_the_same_fit():
    rng = np.random.default_rng(0)
    effects = 0.1 + 0.3 * C2 + rng.normal(0, 0.01, len(C2))
    a = EffectModel().fit(C2, effects)
    b = EffectModel().fit(np.column_stack([1 - C2, C2]), effects)
    assert (a.coef_, a.intercept_, a.r2_) == (b.coef_, b.intercept_, b.r2_)


def test_leave_one_out_error_matches_refitting_by_hand():
    rng = np.random.default_rng(1)
    effects = 0.1 + 0.3 * C2 + rng.normal(0, 0.02, len(C2))
    model = EffectModel().fit(C2, effects)
    by_hand = []
    for k in range(len(C2)):
        keep = np.arange(len(C2)) != k
        slope, intercept = np.polyfit(C2[keep], effects[keep], 1)
        by_hand.append(intercept + slope * C2[k])
    np.testing.assert_allclose(model.loo_predictions_, by_hand)
    assert model.loo_rmse_ == pytest.approx(np.sqrt(np.mean((np.array(by_hand) - effects) ** 2)))
    assert model.r2_ < 1.0


def test_extrapolation_warns():
    model = EffectModel().fit(C2[1:5], 0.15 + 0.25 * C2[1:5])
    with pytest.warns(UserWarning, match=r"c_2 = \[0.9\] outside the trained range \[0.2, 0.8\]"):
        model.predict([0.9])
    with pytest.warns(UserWarning, match=r"effect \[0.5\] outside the trained range"):
        model.inverse(0.5)


def test_bad_input():
    with pytest.raises(ValueError, match=r"coefficient pair 1 \[0.5, 0.6\] sums to 1.1, not 1"):
        EffectModel().fit([[1.0, 0.0], [0.5, 0.6], [0.0, 1.0]], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="at least 3 points, got 2"):
        EffectModel().fit([0.0, 1.0], [0.1, 0.2])
    with pytest.raises(ValueError, match=r"need one effect per coefficient \(3\)"):
        EffectModel().fit([0.0, 0.5, 1.0], [0.1, 0.2])
    with pytest.raises(ValueError, match="not fitted"):
        EffectModel().predict([0.5])
    with pytest.raises(ValueError, match="the fitted slope is 0"):
        EffectModel().fit(C2, np.full(len(C2), 0.2)).inverse(0.2)
