"""Motion elements: the mixture CHMM (Eq. 7-8) and the quantiser (Eq. 4)."""

import itertools

import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import multivariate_normal
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from mimesis.discrete import LeftToRightDHMM
from mimesis.elements import MixtureCHMM, MotionElements, diagonal_log_density


def toy_behaviours(seed=0, n=6, length=30):
    """Two behaviours in 3-D: ramps in opposite directions, noisy."""
    rng = np.random.default_rng(seed)
    ramp = np.linspace(0.0, 1.0, length)[:, None] * np.array([1.0, -0.5, 0.2])
    return {
        "up": [ramp + rng.normal(0, 0.03, ramp.shape) for _ in range(n)],
        "down": [ramp[::-1] * 0.8 + 0.3 + rng.normal(0, 0.03, ramp.shape) for _ in range(n)],
    }


@pytest.fixture(scope="module")
def elements():
    return MotionElements(n_states=4, n_mix=2, random_state=0).fit(toy_behaviours())


def test_refitting_one_behaviour_is_fitting_the_changed_data(elements):
    # The mimesis loop refits only its target: the same as a full fit on the changed data.
    data = toy_behaviours()
    refit = elements.refit("down", data["down"])
    np.testing.assert_array_equal(refit.means_, elements.means_)
    np.testing.assert_array_equal(refit.variances_, elements.variances_)
    assert refit.tags_ == elements.tags_
    changed = elements.refit("down", data["down"][:3])
    full = MotionElements(n_states=4, n_mix=2, random_state=0).fit(
        {"up": data["up"], "down": data["down"][:3]})
    np.testing.assert_array_equal(changed.means_, full.means_)
    np.testing.assert_array_equal(changed.variances_, full.variances_)
    up = [k for k, tag in enumerate(elements.tags_) if tag[0] == "up"]
    np.testing.assert_array_equal(changed.means_[up], elements.means_[up])
    assert not np.array_equal(changed.means_, elements.means_)
    assert changed.models_["up"] is elements.models_["up"]  # not refit
    with pytest.raises(ValueError, match=r"behaviour 'sideways' is not among the fitted ones"):
        elements.refit("sideways", data["up"])
    with pytest.raises(ValueError, match=r"non-empty list of \(T, 3\) arrays"):
        elements.refit("up", [np.zeros((30, 2))])


def test_codebook_is_every_component_tagged(elements):
    assert elements.n_elements_ == 2 * 4 * 2
    assert elements.tags_[0] == ("up", 0, 0) and elements.tags_[-1] == ("down", 3, 1)
    model = elements.models_["down"]
    np.testing.assert_array_equal(elements.means_[8:], model.means_.reshape(-1, 3))
    np.testing.assert_allclose(model.weights_.sum(axis=1), 1.0)
    assert (elements.variances_ >= 1e-4).all()


def test_quantiser_is_the_brute_force_argmax_of_scipy_densities(elements):
    theta = toy_behaviours(seed=5)["up"][0]
    dens = np.array([[multivariate_normal(m, np.diag(v)).logpdf(x)
                      for m, v in zip(elements.means_, elements.variances_, strict=True)]
                     for x in theta])
    np.testing.assert_allclose(diagonal_log_density(theta, elements.means_, elements.variances_),
                               dens, rtol=1e-10)
    np.testing.assert_array_equal(elements.quantize(theta), dens.argmax(axis=1))
    # frames of "up" are mostly labelled with elements of "up"
    tags = [elements.tags_[i][0] for i in elements.quantize(theta)]
    assert tags.count("up") >= 0.8 * len(tags)
    np.testing.assert_array_equal(elements.decode([0, 5]), elements.means_[[0, 5]])


def test_mixture_score_is_the_brute_force_sum_over_paths_with_the_exit():
    seqs = toy_behaviours(length=8)["up"]
    model = MixtureCHMM(n_states=3, n_mix=2, random_state=1).fit(seqs)
    x = seqs[0][:5]
    # b_i(x_t) = sum_j c_ij N(x_t; mu_ij, Sigma_ij), by scipy
    log_b = np.array([[logsumexp([np.log(model.weights_[i, j]) + multivariate_normal(
        model.means_[i, j], np.diag(model.variances_[i, j])).logpdf(o) for j in range(2)])
        for i in range(3)] for o in x])
    a = model.self_transition_
    total = []
    for q in itertools.product(range(3), repeat=len(x)):
        q = np.array(q)
        if q[0] != 0 or q[-1] != 2 or not set(np.diff(q)) <= {0, 1}:
            continue
        stays = np.diff(q) == 0
        total.append(log_b[np.arange(len(x)), q].sum() + np.log(a[q[:-1][stays]]).sum()
                     + np.log(1 - a[q[:-1][~stays]]).sum() + np.log(1 - a[-1]))
    assert model.score(x) == pytest.approx(logsumexp(total), rel=1e-10)


def test_one_em_step_is_the_brute_force_reestimate():
    """Means, variances, weights and a_ii after one M-step, from path enumeration (Eq. 7)."""
    rng = np.random.default_rng(1)
    seqs = [np.cumsum(rng.normal(size=(6, 2)), axis=0) for _ in range(3)]
    start = MixtureCHMM(n_states=2, n_mix=2, random_state=0)
    stay = start._initialise(seqs)
    model = MixtureCHMM(n_states=2, n_mix=2, n_iter=1, random_state=0).fit(seqs)
    occupancy, first, second = np.zeros((2, 2)), np.zeros((2, 2, 2)), np.zeros((2, 2, 2))
    stays, leaves = np.zeros(2), np.zeros(2)
    for x in seqs:
        comp = np.array([[[start.weights_[i, j] * multivariate_normal(
            start.means_[i, j], np.diag(start.variances_[i, j])).pdf(o) for j in range(2)]
            for i in range(2)] for o in x])  # c_ij N_ij(x_t): (T, N, m)
        weighted = []
        for q in itertools.product(range(2), repeat=len(x)):
            q = np.array(q)
            if q[0] != 0 or q[-1] != 1 or not set(np.diff(q)) <= {0, 1}:
                continue
            moves = np.diff(q) == 1
            weighted.append((q, np.prod(comp.sum(axis=2)[np.arange(len(x)), q])
                             * np.prod(np.where(moves, 1 - stay[q[:-1]], stay[q[:-1]]))
                             * (1 - stay[-1])))
        total = sum(w for _, w in weighted)
        for q, w in weighted:
            r = w / total * comp[np.arange(len(x)), q] / comp[np.arange(len(x)), q].sum(
                axis=1, keepdims=True)  # P(path) x P(component | state, frame): (T, m)
            np.add.at(occupancy, q, r)
            np.add.at(first, q, r[:, :, None] * x[:, None])
            np.add.at(second, q, r[:, :, None] * x[:, None] ** 2)
            np.add.at(stays, q[:-1][~(np.diff(q) == 1)], w / total)
            np.add.at(leaves, q[:-1][np.diff(q) == 1], w / total)
        leaves[-1] += 1.0  # the exit
    means = first / occupancy[..., None]
    np.testing.assert_allclose(model.means_, means, rtol=1e-10)
    np.testing.assert_allclose(model.variances_,
                               np.maximum(second / occupancy[..., None] - means**2, 1e-4),
                               rtol=1e-9)
    np.testing.assert_allclose(model.weights_, occupancy / occupancy.sum(axis=1, keepdims=True),
                               rtol=1e-10)
    np.testing.assert_allclose(model.self_transition_, stays / (stays + leaves), rtol=1e-10)


def test_em_never_decreases_the_likelihood():
    model = MixtureCHMM(n_states=4, n_mix=3, random_state=0).fit(toy_behaviours()["down"])
    assert np.all(np.diff(model.history_) > -1e-8)
    assert model.n_iter_ == len(model.history_) >= 2
    assert ((0 <= model.self_transition_) & (model.self_transition_ < 1)).all()


def test_seeded_and_deterministic():
    a = MotionElements(n_states=4, n_mix=2, random_state=3).fit(toy_behaviours())
    b = MotionElements(n_states=4, n_mix=2, random_state=3).fit(toy_behaviours())
    np.testing.assert_array_equal(a.means_, b.means_)


def test_bad_input_is_named(elements):
    with pytest.raises(ValueError, match="sequence has 5 columns, the motion elements 3"):
        elements.quantize(np.zeros((10, 5)))
    with pytest.raises(ValueError, match=r"labels\[1\] = 16 is outside the alphabet 0..15"):
        elements.decode([0, 16])
    with pytest.raises(ValueError, match="non-finite value nan at frame 2"):
        bad = np.zeros((10, 3))
        bad[2, 1] = np.nan
        elements.quantize(bad)
    with pytest.raises(NotFittedError):
        MotionElements().quantize(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="different numbers of columns"):
        MotionElements(n_states=2).fit({"a": [np.zeros((10, 3))], "b": [np.zeros((10, 4))]})
    with pytest.raises(ValueError, match="fewer than the 4 states"):
        MixtureCHMM(n_states=4).fit([np.zeros((3, 2))])
    # a segment of identical frames cannot start three Gaussians: named, not scipy's error
    with pytest.raises(ValueError, match=r"state 0: k-means left one of the 3 Gaussians "
                                         r"without frames \(30 frames, 1 distinct\)"):
        MixtureCHMM(n_states=2, n_mix=3).fit([np.zeros((20, 3))] * 3)


def test_quantize_remembers_only_the_same_bytes(elements):
    theta = toy_behaviours(seed=6)["down"][0]
    first = elements.quantize(theta)
    first[:] = -1  # the caller's copy, not the memo
    again = elements.quantize(theta.copy())
    assert (again >= 0).all()
    shifted = theta.copy()
    shifted[3] += 10.0  # a changed frame is quantised afresh
    expected = diagonal_log_density(shifted, elements.means_, elements.variances_).argmax(axis=1)
    np.testing.assert_array_equal(elements.quantize(shifted), expected)


@pytest.mark.parametrize(("bad", "message"), [
    ([np.zeros((30, 3)), np.full((30, 3), np.nan)],
     "behaviour 'b': sequence 1 has a non-finite value nan at frame 0, column 0"),
    ([np.zeros((3, 3))], "behaviour 'b': sequence 0 has 3 frames, fewer than the 4 states"),
    ([np.zeros(30)], r"behaviour 'b': sequence 0 must be 2-D \(T_k, D\) with D >= 1, got shape "
                     r"\(30,\)"),
    ([3.0], r"behaviour 'b': sequence 0 must be 2-D .* got shape \(\)"),
    ([], "behaviour 'b': sequences is empty"),
])
def test_a_bad_sequence_names_its_behaviour(bad, message):
    with pytest.raises(ValueError, match=message):
        MotionElements(n_states=4, n_mix=2).fit({"a": toy_behaviours()["up"], "b": bad})


@pytest.mark.parametrize("method", ["score", "log_emission"])
def test_an_unfitted_mixture_says_so(method):
    with pytest.raises(NotFittedError, match="this MixtureCHMM is not fitted yet: call fit()"):
        getattr(MixtureCHMM(n_states=3), method)(np.zeros((10, 3)))


CHMM, DHMM = MixtureCHMM(n_states=2, n_mix=1), LeftToRightDHMM(n_states=2, n_symbols=3)


@pytest.mark.parametrize(("model", "name", "value", "message"), [
    (CHMM, "tol", np.nan, "tol must be a finite non-negative number, got nan"),
    (DHMM, "tol", np.nan, "tol must be a finite non-negative number, got nan"),
    (CHMM, "tol", "x", "tol must be a finite non-negative number, got 'x'"),
    (DHMM, "tol", None, "tol must be a finite non-negative number, got None"),
    (CHMM, "variance_floor", "x", "variance_floor must be a finite positive number, got 'x'"),
    (CHMM, "variance_floor", np.inf, "variance_floor must be a finite positive number, got inf"),
    (DHMM, "emission_floor", None, "emission_floor must be a finite positive number, got None"),
    (DHMM, "emission_floor", "x", "emission_floor must be a finite positive number, got 'x'"),
    (DHMM, "emission_floor", 0.5, r"emission_floor must lie in \(0, 1/n_symbols\), got 0.5"),
])
def test_bad_parameters_are_named(model, name, value, message):
    data = [np.arange(12.0).reshape(6, 2)] if model is CHMM else [np.array([0, 1, 2, 1])]
    with pytest.raises(ValueError, match=message):
        clone(model).set_params(**{name: value}).fit(data)


def test_non_integral_labels_are_shown():
    with pytest.raises(ValueError, match="sequence 0 must be integers, got nan at index 1"):
        LeftToRightDHMM(2, 4).fit([np.array([0, np.nan, 1])])
    with pytest.raises(ValueError, match="labels must be integers, got 1.5 at index 2"):
        LeftToRightDHMM.from_parameters([[0.5, 0.5]], [0.5]).score([0.0, 1.0, 1.5])


def test_values_too_large_for_gaussian_statistics_are_named(elements):
    train = toy_behaviours()["up"]
    huge = [seq * 1e200 for seq in train]
    with pytest.raises(ValueError, match=r"sequence \d holds [\d.]+e\+200 at frame \d+, column "
                                         r"\d: too large for Gaussian statistics"):
        MixtureCHMM(n_states=3, n_mix=2).fit(huge)
    with pytest.raises(ValueError, match=r"sequence 0 holds [\d.]+e\+200 at frame \d+"):
        elements.models_["up"].score(huge[0])
