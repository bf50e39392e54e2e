import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from mimesis import EffectModel
from mimesis.family import BilinearSquare, Segment

C2 = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
PAIRS = np.column_stack([1 - C2, C2])


def test_exact_line_is_recovered_and_inverse_round_trips():
    model = EffectModel().fit(PAIRS, 0.15 + 0.25 * C2)
    assert model.coef_ == pytest.approx(0.25)
    assert model.intercept_ == pytest.approx(0.15)
    assert model.r2_ == pytest.approx(1.0)
    assert model.loo_rmse_ == pytest.approx(0.0, abs=1e-12)
    effects = np.array([0.2, 0.3, 0.35])
    pairs = model.inverse(effects)
    np.testing.assert_allclose(pairs.sum(axis=1), 1.0)
    np.testing.assert_allclose(model.predict(pairs), effects)
    np.testing.assert_allclose(model.predict(pairs[:, 1:]), effects)


def test_pairs_and_second_coefficients_give_the_same_fit():
    rng = np.random.default_rng(0)
    effects = 0.1 + 0.3 * C2 + rng.normal(0, 0.01, len(C2))
    a = EffectModel().fit(C2[:, None], effects)
    b = EffectModel().fit(PAIRS, effects)
    assert (a.coef_, a.intercept_, a.r2_) == (b.coef_, b.intercept_, b.r2_)


def test_leave_one_out_error_matches_refitting_by_hand():
    rng = np.random.default_rng(1)
    effects = 0.1 + 0.3 * C2 + rng.normal(0, 0.02, len(C2))
    model = EffectModel().fit(PAIRS, effects)
    by_hand = []
    for k in range(len(C2)):
        keep = np.arange(len(C2)) != k
        slope, intercept = np.polyfit(C2[keep], effects[keep], 1)
        by_hand.append(intercept + slope * C2[k])
    np.testing.assert_allclose(model.loo_predictions_, by_hand)
    assert model.loo_rmse_ == pytest.approx(np.sqrt(np.mean((np.array(by_hand) - effects) ** 2)))
    assert model.r2_ < 1.0


def test_quadratic_recovers_a_parabola_and_its_loo_matches_polyfit():
    effects = 0.1 + 0.2 * C2 - 0.15 * C2**2
    model = EffectModel("quadratic").fit(PAIRS, effects)
    assert model.loo_rmse_ == pytest.approx(0.0, abs=1e-12)
    line = EffectModel().fit(PAIRS, effects)
    assert line.loo_rmse_ > 0.005
    rng = np.random.default_rng(2)
    noisy = effects + rng.normal(0, 0.01, len(C2))
    by_hand = [np.polyval(np.polyfit(np.delete(C2, k), np.delete(noisy, k), 2), C2[k])
               for k in range(len(C2))]
    np.testing.assert_allclose(EffectModel("quadratic").fit(PAIRS, noisy).loo_predictions_,
                               by_hand, atol=1e-10)
    # the numeric inverse: the parabola is monotone on [0, 1] (slope 0.2 - 0.3 c >= -0.1...)
    target = np.array([0.12, 0.15])
    pairs = model.inverse(target)
    np.testing.assert_allclose(model.predict(pairs), target, atol=1e-9)


def test_gaussian_process_interpolates_and_gives_an_uncertainty():
    effects = 0.1 + 0.2 * np.sin(2 * C2)
    model = EffectModel("gp").fit(PAIRS, effects)
    mean, std = model.predict(PAIRS, return_std=True)
    np.testing.assert_allclose(mean, effects, atol=0.005)
    between = model.predict([[0.5, 0.5]], return_std=True)[1]
    assert np.all(std >= 0) and between[0] > 0
    target = 0.25
    np.testing.assert_allclose(model.predict(model.inverse(target)), target, atol=1e-6)
    with pytest.raises(ValueError, match="return_std needs regressor='gp'"):
        EffectModel().fit(PAIRS, effects).predict(PAIRS, return_std=True)


def test_scikit_learn_conventions():
    model = EffectModel("quadratic", random_state=3)
    assert model.get_params() == {"regressor": "quadratic", "family": None, "random_state": 3}
    assert model.set_params(regressor="gp") is model and model.regressor == "gp"
    assert clone(model).get_params()["regressor"] == "gp"
    EffectModel(regressor="cubic")  # validated in fit, not in the constructor
    with pytest.raises(ValueError, match=r"unknown regressor 'cubic'; choose one of"):
        EffectModel(regressor="cubic").fit(PAIRS, C2)
    with pytest.raises(NotFittedError):
        EffectModel().predict(PAIRS)
    assert EffectModel().fit(PAIRS, 2 * C2).score(PAIRS, 2 * C2) == pytest.approx(1.0)


def test_one_dimensional_coefficients_are_refused_as_ambiguous():
    model = EffectModel().fit(PAIRS, C2)
    with pytest.raises(ValueError, match=r"must be 2-D.*\[0.3, 0.7\].*use \[\[c_1, c_2\]\]"):
        model.predict([0.3, 0.7])
    assert model.predict([[0.3, 0.7]]) == pytest.approx([0.7])
    assert model.predict([[0.3], [0.7]]) == pytest.approx([0.3, 0.7])


def test_two_outputs_on_the_bilinear_family_round_trip():
    family = BilinearSquare()
    u, v = np.meshgrid(np.linspace(0, 1, 4), np.linspace(0, 1, 4))
    t = np.column_stack([u.ravel(), v.ravel()])
    c = family.coefficients(t)
    effects = np.column_stack([0.05 + 0.15 * t[:, 0], 0.6 + 0.2 * t[:, 1] + 0.05 * t[:, 0]])
    for regressor in ("linear", "quadratic", "gp"):
        model = EffectModel(regressor, family=family).fit(c, effects)
        assert model.predict(c).shape == (16, 2)
        with warnings.catch_warnings():  # the GP's predictions overshoot the trained box
            warnings.simplefilter("ignore", UserWarning)
            back = model.inverse(model.predict(c))
        np.testing.assert_allclose(model.predict(back), model.predict(c), atol=2e-4)
        if regressor == "linear":
            np.testing.assert_allclose(back, c, atol=1e-6)
    one = model.inverse([0.1, 0.65])
    assert one.shape == (1, 4) and one.sum() == pytest.approx(1.0)


def test_extrapolation_warns():
    model = EffectModel().fit(PAIRS[1:5], 0.15 + 0.25 * C2[1:5])
    with pytest.warns(UserWarning, match=r"c_2 = \[0.9\] outside the trained range \[0.2, 0.8\]"):
        model.predict([[0.1, 0.9]])
    with pytest.warns(UserWarning, match=r"effect \[0.5\] outside the trained range"):
        model.inverse(0.5)
    gp = EffectModel("gp").fit(PAIRS, 0.1 + 0.1 * C2)
    with pytest.warns(UserWarning, match=r"effect \[0.5\] outside the trained range"), \
            pytest.warns(UserWarning, match=r"effect \[0.5\] is not reached inside the trained "
                                            r"range: the nearest prediction is"):
        gp.inverse(0.5)


def test_bad_input():
    with pytest.raises(ValueError, match=r"coefficient row 1 \[0.5, 0.6\] sums to 1.1, not 1"):
        EffectModel().fit([[1.0, 0.0], [0.5, 0.6], [0.0, 1.0]], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="needs at least 3 points, got 2"):
        EffectModel().fit([[1.0, 0.0], [0.0, 1.0]], [0.1, 0.2])
    with pytest.raises(ValueError, match="quadratic EffectModel over 1 parameter.*at least 4"):
        EffectModel("quadratic").fit(PAIRS[:3], C2[:3])
    with pytest.raises(ValueError, match=r"need one effect per coefficient row \(3\)"):
        EffectModel().fit(PAIRS[:3], [0.1, 0.2])
    with pytest.raises(ValueError, match="the fitted slope is 0"):
        EffectModel().fit(PAIRS, np.full(len(C2), 0.2)).inverse(0.2)
    with pytest.raises(ValueError, match=r"effects must be finite, got \[0.1, nan"):
        EffectModel().fit(PAIRS[:3], [0.1, np.nan, 0.3])
    with pytest.raises(ValueError, match="not on the bilinear family"):
        EffectModel(family=BilinearSquare()).fit(np.full((4, 4), 0.25) + [[0.05, -0.05, 0, 0]],
                                                 np.arange(4.0))


def test_families_invert_exactly_and_have_their_corners():
    family = BilinearSquare()
    np.testing.assert_allclose(family.coefficients(family.vertices), np.eye(4))
    t = np.random.default_rng(0).uniform(-0.2, 1.2, size=(50, 2))
    np.testing.assert_allclose(family.parameters(family.coefficients(t)), t, atol=1e-12)
    np.testing.assert_allclose(family.coefficients(t).sum(axis=1), 1.0)
    inside = t[(t >= 0).all(axis=1) & (t <= 1).all(axis=1)]
    assert (family.coefficients(inside) >= 0).all()
    np.testing.assert_allclose(Segment().coefficients(Segment().vertices), np.eye(2))


@pytest.mark.parametrize("regressor", ["linear", "quadratic", "gp"])
def test_a_column_of_effects_is_one_effect(regressor):
    effects = 0.1 + 0.3 * C2 + 0.05 * C2**2
    flat = EffectModel(regressor).fit(PAIRS, effects)
    column = EffectModel(regressor).fit(PAIRS, effects[:, None])
    assert column.n_outputs_ == 1
    assert isinstance(column.loo_rmse_, float) and column.loo_rmse_ == flat.loo_rmse_
    np.testing.assert_array_equal(column.predict(PAIRS[1:4]), flat.predict(PAIRS[1:4]))
    np.testing.assert_array_equal(column.inverse([0.2, 0.3]), flat.inverse([0.2, 0.3]))
    if regressor == "linear":
        assert (column.coef_, column.intercept_) == (flat.coef_, flat.intercept_)


def test_three_effects_are_three_outputs():
    model = EffectModel().fit(PAIRS, np.column_stack([C2, 1 + C2, 2 - C2]))
    assert model.predict(PAIRS).shape == (6, 3)
    np.testing.assert_allclose(model.inverse([0.4, 1.4, 1.6]), [[0.6, 0.4]])


def test_a_family_class_is_not_a_family():
    with pytest.raises(ValueError, match="family must be a mimesis.family family, got <class "
                                         "'mimesis.family.Segment'>"):
        EffectModel(family=Segment).fit(PAIRS, C2)
