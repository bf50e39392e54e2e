import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import norm
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM, bhattacharyya, distance_matrix, hmm_distance


def random_model(rng, n_states=5, n_features=3):
    return LeftToRightHMM.from_parameters(rng.normal(size=(n_states, n_features)),
                                          rng.uniform(0.1, 2.0, (n_states, n_features)),
                                          rng.uniform(0.5, 0.95, n_states))


def random_spd(rng, dim):
    a = rng.normal(size=(dim, dim))
    return a @ a.T + dim * np.eye(dim)


def test_identical_gaussians_are_at_distance_zero():
    rng = np.random.default_rng(0)
    mean, cov = rng.normal(size=3), random_spd(rng, 3)
    assert bhattacharyya(mean, cov, mean, cov) == pytest.approx(0.0, abs=1e-12)
    assert bhattacharyya(mean, np.diag(cov), mean, np.diag(cov)) == 0.0


def test_symmetric():
    rng = np.random.default_rng(1)
    p, q = (rng.normal(size=4), random_spd(rng, 4)), (rng.normal(size=4), random_spd(rng, 4))
    assert bhattacharyya(*p, *q) == pytest.approx(bhattacharyya(*q, *p), rel=1e-12)


@pytest.mark.parametrize(("mp", "vp", "mq", "vq"), [(0.0, 1.0, 1.0, 1.0), (0.3, 0.5, -1.2, 2.5),
                                                    (2.0, 0.1, 2.0, 4.0)])
def test_one_dimensional_value_is_minus_log_of_the_overlap_integral(mp, vp, mq, vq):
    def integrand(x):
        return np.sqrt(norm.pdf(x, mp, np.sqrt(vp)) * norm.pdf(x, mq, np.sqrt(vq)))

    overlap, _ = quad(integrand, -np.inf, np.inf, epsabs=1e-13, epsrel=1e-12)
    assert bhattacharyya([mp], [vp], [mq], [vq]) == pytest.approx(-np.log(overlap), rel=1e-8)


def test_equal_variances_give_the_mahalanobis_term_only():
    assert bhattacharyya([0.0, 0.0], [2.0, 2.0], [3.0, 4.0], [2.0, 2.0]) == pytest.approx(
        25 / (8 * 2.0))


def test_matrix_and_variance_vector_forms_agree():
    rng = np.random.default_rng(2)
    mp, mq = rng.normal(size=5), rng.normal(size=5)
    vp, vq = rng.uniform(0.1, 3, 5), rng.uniform(0.1, 3, 5)
    assert bhattacharyya(mp, vp, mq, vq) == pytest.approx(
        bhattacharyya(mp, np.diag(vp), mq, np.diag(vq)), rel=1e-12)
    assert bhattacharyya(mp, vp, mq, np.diag(vq)) == pytest.approx(
        bhattacharyya(mp, vp, mq, vq), rel=1e-12)


def test_hmm_distance_sums_square_roots_over_states():
    rng = np.random.default_rng(3)
    a, b = random_model(rng), random_model(rng)
    expected = sum(np.sqrt(bhattacharyya(a.means_[i], a.variances_[i], b.means_[i],
                                         b.variances_[i])) for i in range(5))
    assert hmm_distance(a, b) == pytest.approx(expected, rel=1e-12)
    assert hmm_distance(a, a) == 0.0


def test_distance_matrix_is_symmetric_with_zero_diagonal_and_matches_pairs():
    rng = np.random.default_rng(4)
    models = [random_model(rng) for _ in range(6)]
    matrix = distance_matrix(models)
    assert matrix.shape == (6, 6)
    np.testing.assert_array_equal(matrix, matrix.T)
    np.testing.assert_array_equal(np.diag(matrix), 0.0)
    assert matrix[1, 4] == pytest.approx(hmm_distance(models[1], models[4]), rel=1e-12)
    assert np.all(matrix[~np.eye(6, dtype=bool)] > 0)


def test_models_of_different_shapes_are_refused():
    rng = np.random.default_rng(5)
    with pytest.raises(ValueError, match="model 1 has 4 states x 3 dimensions, model 0 has 5 x 3"):
        hmm_distance(random_model(rng), random_model(rng, n_states=4))
    with pytest.raises(ValueError, match="model 2 has 5 states x 2 dimensions"):
        distance_matrix([random_model(rng), random_model(rng), random_model(rng, n_features=2)])


def test_unfitted_and_empty():
    rng = np.random.default_rng(6)
    with pytest.raises(NotFittedError, match="not fitted"):
        hmm_distance(random_model(rng), LeftToRightHMM(n_states=5))
    with pytest.raises(ValueError, match="models is empty"):
        distance_matrix([])


def test_bad_covariances_are_named():
    with pytest.raises(ValueError, match="cov_q must be symmetric positive definite"):
        bhattacharyya([0, 0], np.eye(2), [0, 0], [[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match=r"cov_p variances must be > 0, got \[ 1. -1.\]"):
        bhattacharyya([0, 0], [1.0, -1.0], [0, 0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"cov_p must be \(2,\) variances or a \(2, 2\) matrix"):
        bhattacharyya([0, 0], np.eye(3), [0, 0], [1.0, 1.0])


@pytest.mark.parametrize("mean", [[np.nan, 0.0], [0.0, np.inf]])
def test_a_mean_that_is_not_finite_is_named_not_a_nan_distance(mean):
    with pytest.raises(ValueError, match=r"mean_q must be finite, got \["):
        bhattacharyya([0.0, 0.0], [1.0, 1.0], mean, [1.0, 1.0])
    with pytest.raises(ValueError, match=r"mean_p must be finite"):
        bhattacharyya(mean, [1.0, 1.0], [0.0, 0.0], [1.0, 1.0])


def test_a_covariance_that_is_not_finite_is_named():
    with pytest.raises(ValueError, match=r"cov_p must be finite"):
        bhattacharyya([0, 0], [np.nan, 1.0], [0, 0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"cov_q must be finite"):
        bhattacharyya([0, 0], np.eye(2), [0, 0], [[1.0, np.inf], [np.inf, 1.0]])


def test_empty_means_are_refused():
    with pytest.raises(ValueError, match=r"D >= 1, got shapes \(0,\) and \(0,\)"):
        bhattacharyya([], [], [], [])
