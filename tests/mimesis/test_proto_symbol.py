import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM, ProtoSymbolSpace, interpolate

# One-state models with isotropic variance 1/8: Eq. 3 is then sqrt(BD) = ||mu_p - mu_q||,
# so the HMM distances are exactly the Euclidean distances of the means.
POINTS = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0], [1.0, 1.0, 2.0]])


def point_model(point):
    point = np.asarray(point, dtype=float)
    return LeftToRightHMM.from_parameters(point[None], np.full((1, len(point)), 1 / 8), [0.5])


def pairwise(x):
    return np.linalg.norm(x[:, None] - x[None], axis=-1)


def point_space():
    return ProtoSymbolSpace().fit([point_model(p) for p in POINTS], labels=["a", "b", "c", "d"])


def random_space(n_models=5, n_components=2):
    rng = np.random.default_rng(0)
    models = [LeftToRightHMM.from_parameters(rng.normal(size=(4, 3)), rng.uniform(0.1, 1, (4, 3)),
                                             rng.uniform(0.5, 0.9, 4)) for _ in range(n_models)]
    return ProtoSymbolSpace(n_components=n_components).fit(models, labels=range(n_models))


def test_euclidean_distances_are_recovered():
    space = point_space()
    np.testing.assert_allclose(space.distances_, pairwise(POINTS), rtol=1e-12)
    assert space.coordinates_.shape == (4, 3)
    np.testing.assert_allclose(pairwise(space.coordinates_), pairwise(POINTS), atol=1e-6)
    assert space.stress1_ < 1e-6
    np.testing.assert_array_equal(space.points_["c"], space.coordinates_[2])


def test_stresses_follow_their_definitions():
    space = random_space()
    upper = np.triu_indices(5, k=1)
    fitted = pairwise(space.coordinates_)[upper]
    residual = space.distances_[upper] - fitted
    assert space.raw_stress_ > 0
    assert space.raw_stress_ == pytest.approx((residual**2).sum(), rel=1e-9)
    assert space.stress1_ == pytest.approx(np.sqrt((residual**2).sum() / (fitted**2).sum()))


def test_deterministic_and_free_of_deprecation_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a, b = random_space(), random_space()
    np.testing.assert_array_equal(a.coordinates_, b.coordinates_)


def test_locate_is_the_same_linear_combination_of_the_anchors():
    space = point_space()
    np.testing.assert_array_equal(space.locate([0, 1, 0, 0]), space.coordinates_[1])
    c = np.array([0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(space.locate(c), c @ space.coordinates_)
    with pytest.raises(ValueError, match="sum to 0.9"):
        space.locate([0.1, 0.2, 0.3, 0.3])


def test_embed_places_a_new_model_at_its_distances():
    space = point_space()
    new = np.array([1.0, 2.0, 0.5])
    x = space.embed(point_model(new))
    np.testing.assert_allclose(np.linalg.norm(space.coordinates_ - x, axis=1),
                               np.linalg.norm(POINTS - new, axis=1), atol=1e-6)
    np.testing.assert_array_equal(space.embed(point_model(POINTS[3])), space.coordinates_[3])


def test_embedded_interpolation_of_point_models_lies_at_the_located_point():
    # for one-state isotropic models with a_11 fixed, Eq. 10 mixes the means linearly; with
    # c = (1, 0, 0, 0) Eq. 11 leaves the variance unchanged, so embed and locate must agree
    space = point_space()
    mixed = interpolate(space.models_, [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(space.embed(mixed), space.locate([1.0, 0.0, 0.0, 0.0]), atol=1e-9)


def test_default_dimension_and_bad_input():
    assert random_space(n_models=3, n_components=None).coordinates_.shape == (3, 2)
    model = point_model([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="at least 2 models, got 1"):
        ProtoSymbolSpace().fit([model], ["a"])
    with pytest.raises(ValueError, match="got 1 labels for 2 models"):
        ProtoSymbolSpace().fit([model, model], ["a"])
    with pytest.raises(ValueError, match=r"labels must be distinct, got \['a', 'a'\]"):
        ProtoSymbolSpace().fit([model, model], ["a", "a"])
    with pytest.raises(ValueError, match="n_components must be a positive integer, got 0"):
        ProtoSymbolSpace(n_components=0).fit([model, point_model([1.0, 0.0, 0.0])], ["a", "b"])


def test_identical_models_are_refused_naming_the_pair():
    # Used to give stress nan and thousands of warnings from MDS.
    a, b = point_model([0.0, 0.0, 0.0]), point_model([1.0, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=r"models 'x' and 'z' are at Eq\. 3 distance 0"):
            ProtoSymbolSpace().fit([a, b, a], ["x", "y", "z"])
        with pytest.raises(ValueError, match=r"models 'x' and 'y' are at Eq\. 3 distance 0"):
            ProtoSymbolSpace().fit([a, a], ["x", "y"])


@pytest.mark.parametrize("n_components", [4, 5, 10])
def test_more_dimensions_than_m_minus_1_are_refused(n_components):
    models = [point_model(p) for p in POINTS]
    with pytest.raises(ValueError, match=rf"n_components = {n_components} exceeds M - 1 = 3"):
        ProtoSymbolSpace(n_components=n_components).fit(models, "abcd")
    assert ProtoSymbolSpace(n_components=3).fit(models, "abcd").coordinates_.shape == (4, 3)


def test_the_space_is_a_scikit_learn_estimator():
    space = ProtoSymbolSpace(n_components=2, random_state=3)
    assert clone(space).get_params() == {"n_components": 2, "random_state": 3}
    with pytest.raises(NotFittedError):
        space.locate([0.5, 0.5])
    too_many = ProtoSymbolSpace(n_components=5)  # parameters are checked in fit, not here
    with pytest.raises(ValueError, match="n_components = 5 exceeds M - 1 = 3"):
        too_many.fit([point_model(p) for p in POINTS], "abcd")
