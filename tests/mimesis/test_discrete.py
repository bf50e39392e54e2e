"""Left-to-right discrete HMMs over element labels (Inamura Eq. 1, 10) and generation helpers."""

import itertools

import numpy as np
import pytest

from mimesis import LeftToRightHMM
from mimesis.discrete import (
    LeftToRightDHMM,
    ProtoSymbol,
    fit_proto_symbols,
    generate_by_averaging,
    generation_error,
    mean_motion,
)
from mimesis.elements import MotionElements
from mimesis.genetic import generate_by_ga

EMISSION = np.array([[0.7, 0.2, 0.1], [0.1, 0.3, 0.6]])
STAY = np.array([0.6, 0.3])


def paths(n_frames, n_states):
    """Admissible paths: start in 0, end in N - 1, steps of 0 or 1."""
    for q in itertools.product(range(n_states), repeat=n_frames):
        q = np.array(q)
        if q[0] == 0 and q[-1] == n_states - 1 and set(np.diff(q)) <= {0, 1}:
            yield q


def joint(labels, q, emission, stay):
    """P(O, Q) with the exit from the last state."""
    moves = np.diff(q) == 1
    return (np.prod(emission[q, labels]) * np.prod(np.where(moves, 1 - stay[q[:-1]],
                                                            stay[q[:-1]]))
            * (1 - stay[-1]))


def test_score_equals_brute_force_enumeration_with_the_exit():
    model = LeftToRightDHMM.from_parameters(EMISSION, STAY)
    for labels in ([0, 1, 2], [2, 2, 0, 1], [0, 0, 0, 0, 2]):
        labels = np.array(labels)
        expected = sum(joint(labels, q, EMISSION, STAY) for q in paths(len(labels), 2))
        assert model.score(labels) == pytest.approx(np.log(expected), rel=1e-12)
    assert model.score([1]) == -np.inf  # one frame cannot pass two states


def test_one_em_step_is_the_brute_force_reestimate_and_keeps_zeros_and_start():
    sequences = [np.array([0, 0, 1, 2]), np.array([0, 2, 2]), np.array([1, 0, 2, 2, 2])]
    model = LeftToRightDHMM.from_parameters(EMISSION, STAY, n_iter=1, warm_start=True,
                                            emission_floor=1e-3)
    model.fit(sequences)
    counts, stays, leaves = np.zeros((2, 3)), np.zeros(2), np.zeros(2)
    for labels in sequences:
        weights = [(q, joint(labels, q, EMISSION, STAY)) for q in paths(len(labels), 2)]
        total = sum(w for _, w in weights)
        for q, w in weights:
            np.add.at(counts, (q, labels), w / total)
            np.add.at(stays, q[:-1][np.diff(q) == 0], w / total)
            np.add.at(leaves, q[:-1][np.diff(q) == 1], w / total)
        leaves[-1] += 1.0
    emission = np.maximum(counts / counts.sum(axis=1, keepdims=True), 1e-3)
    np.testing.assert_allclose(model.emission_, emission / emission.sum(axis=1, keepdims=True))
    np.testing.assert_allclose(model.self_transition_, stays / (stays + leaves))
    # After full EM too: start fixed in state 0, nothing but self / next transitions.
    full = LeftToRightDHMM(n_states=3, n_symbols=3).fit(sequences + [np.array([0, 1, 2])])
    np.testing.assert_array_equal(full.startprob_, [1.0, 0.0, 0.0])
    band = np.eye(3, dtype=bool) | np.eye(3, k=1, dtype=bool)
    assert (full.transmat_[~band] == 0).all()
    np.testing.assert_allclose(full.transmat_.sum(axis=1)[:-1], 1.0)
    assert np.all(np.diff(full.history_) > -1e-9)


def test_unseen_label_has_a_finite_score_from_the_floor():
    model = LeftToRightDHMM(n_states=2, n_symbols=4, emission_floor=1e-5).fit(
        [np.array([0, 0, 1, 1])] * 3)
    np.testing.assert_allclose(model.emission_.sum(axis=1), 1.0)
    assert model.emission_.min() >= 1e-5 / (1 + 4e-5)
    score = model.score([0, 3, 1, 1])
    assert np.isfinite(score) and score < np.log(1e-5) + 1


def test_sample_stays_in_the_alphabet_and_visits_every_state():
    model = LeftToRightDHMM.from_parameters(np.array([[1.0, 0, 0], [0, 0, 1.0]]), STAY)
    for labels in model.sample(20, random_state=0):
        assert len(labels) >= 2 and labels[0] == 0 and labels[-1] == 2
        assert set(labels) <= {0, 2} and (np.diff(labels) >= 0).all()


def test_generation_error():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(40, 3))
    assert generation_error(a, a) == 0.0
    assert generation_error(a, a + [3.0, 4.0, 0.0]) == pytest.approx(5.0)
    # time normalisation: a slower copy of a ramp is the same motion
    ramp = np.linspace(0, 1, 50)[:, None] * [1.0, 2.0]
    slow = np.linspace(0, 1, 80)[:, None] * [1.0, 2.0]
    assert generation_error(ramp, slow) == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(mean_motion([ramp, slow], n_frames=50), ramp, atol=1e-12)


def test_bad_input_is_named():
    model = LeftToRightDHMM.from_parameters(EMISSION, STAY)
    with pytest.raises(ValueError, match=r"labels\[1\] = 3 is outside the alphabet 0..2"):
        model.score([0, 3, 1])
    with pytest.raises(ValueError, match=r"sequence 1\[0\] = -1 is outside"):
        LeftToRightDHMM(2, 3).fit([np.array([0, 1, 2]), np.array([-1, 0, 1])])
    with pytest.raises(ValueError, match="sequence 0 has 2 labels, fewer than the 3 states"):
        LeftToRightDHMM(3, 3).fit([np.array([0, 1])])
    with pytest.raises(ValueError, match="must be integers"):
        model.score([0.5, 1.0])
    with pytest.raises(ValueError, match="n_symbols must be a positive integer"):
        LeftToRightDHMM(3).fit([np.array([0, 1, 2])])
    with pytest.raises(ValueError, match="theta_out has 4 columns, theta_in has 3"):
        generation_error(np.zeros((5, 3)), np.zeros((5, 4)))
    with pytest.raises(ValueError, match="theta_in has a non-finite value nan at frame 0"):
        generation_error(np.full((5, 3), np.nan), np.zeros((5, 3)))


def test_the_inamura_models_are_scikit_learn_estimators():
    from sklearn.base import clone

    from mimesis.elements import MixtureCHMM, MotionElements

    for model in (LeftToRightDHMM(n_states=4, n_symbols=7, emission_floor=1e-3),
                  MixtureCHMM(n_states=3, n_mix=2), MotionElements(n_states=5, n_mix=1)):
        copy = clone(model)
        assert copy.get_params() == model.get_params()
        assert copy is not model


@pytest.mark.parametrize(("emission", "stay", "message"), [
    (EMISSION, [0.6, np.nan], r"self_transition of state 1 must lie in \[0, 1\), got nan"),
    ([[1.5, -0.5, 0.0], [0.1, 0.3, 0.6]], STAY, r"emission\[0, 1\] = -0.5 is not a probability"),
    ([[np.nan, 0.5, 0.5], [0.1, 0.3, 0.6]], STAY, r"emission\[0, 0\] = nan is not a probability"),
    ([[0.5, 0.6, 0.0], [0.1, 0.3, 0.6]], STAY, "emission row 0 sums to 1.1, not 1"),
])
def test_from_parameters_names_the_bad_entry(emission, stay, message):
    with pytest.raises(ValueError, match=message):
        LeftToRightDHMM.from_parameters(emission, stay)


def test_a_state_that_is_almost_never_left_is_named_not_allocated():
    model = LeftToRightDHMM.from_parameters([[0.5, 0.5]], [1 - 1e-13])
    with pytest.raises(ValueError, match=r"1 sampled label sequences are \d+ frames, more than "
                                         r"MAX_SAMPLED_FRAMES = 5000000: state 0 has a_ii = "
                                         r"0.9999999999999"):
        model.sample(1, random_state=0)


@pytest.mark.parametrize(("name", "value"), [("n_states", 3), ("n_symbols", 4)])
def test_warm_start_names_the_parameter_that_no_longer_fits(name, value):
    model = LeftToRightDHMM.from_parameters(EMISSION, STAY, warm_start=True)
    model.set_params(**{name: value})
    with pytest.raises(ValueError, match=rf"warm_start: {name} = {value} does not match the "
                                         r"fitted emission_ of shape \(2, 3\)"):
        model.fit([np.array([0, 1, 2, 1])])


@pytest.mark.parametrize("n_frames", [0, -3, 2.5, True])
def test_mean_motion_names_a_bad_length(n_frames):
    with pytest.raises(ValueError, match=f"n_frames must be a positive integer, got {n_frames!r}"):
        mean_motion([np.zeros((5, 2))], n_frames=n_frames)


@pytest.fixture(scope="module")
def proto_symbol():
    ramp = np.linspace(0.0, 1.0, 20)[:, None] * [1.0, -1.0]
    elements = MotionElements(n_states=2, n_mix=1).fit({"up": [ramp], "down": [ramp[::-1]]})
    return ProtoSymbol.fit(elements, [ramp], n_states=2)


def test_a_single_motion_must_be_wrapped_in_a_list(proto_symbol):
    with pytest.raises(ValueError, match=r"got one 2-D array of shape \(20, 2\); wrap a single "
                                         "sequence in a list"):
        ProtoSymbol.fit(proto_symbol.elements, np.zeros((20, 2)), n_states=2)


@pytest.mark.parametrize(("call", "message"), [
    (lambda ps: ProtoSymbol(ps.elements, LeftToRightHMM),
     "dhmm must be a fitted LeftToRightDHMM, got <class 'mimesis.hmm.LeftToRightHMM'>"),
    (lambda ps: generate_by_averaging(LeftToRightHMM(3)),
     r"proto_symbol must be a mimesis.discrete.ProtoSymbol, got LeftToRightHMM\(n_states=3\)"),
    (lambda ps: generate_by_ga(LeftToRightHMM(3), 10),
     r"proto_symbol must be a mimesis.discrete.ProtoSymbol, got LeftToRightHMM\(n_states=3\)"),
    (lambda ps: fit_proto_symbols(ps.elements, [np.zeros((20, 2))]),
     "sequences_by_behaviour must be a dict behaviour -> list of \\(T, D\\) arrays, got list"),
])
def test_the_wrong_kind_of_model_is_named(proto_symbol, call, message):
    with pytest.raises(TypeError, match=message):
        call(proto_symbol)
