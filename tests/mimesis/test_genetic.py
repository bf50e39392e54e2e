import itertools
import re

import numpy as np
import pytest

from mimesis.genetic import (
    GeneticSettings,
    best_path,
    genetic_search,
    label_log_b,
    memoised_fitness,
    population_log_likelihood,
)
from mimesis.left_to_right import log_likelihood, viterbi


def random_model(n_states, n_symbols, seed, concentration=0.3):
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.3, 0.9, n_states),
            rng.dirichlet(np.full(n_symbols, concentration), n_states))


def paths(n_states, length):
    """Every admissible left-to-right path of ``length`` frames (start 0, end N - 1)."""
    for steps in itertools.product((0, 1), repeat=length - 1):
        states = np.concatenate([[0], np.cumsum(steps)])
        if states[-1] == n_states - 1:
            yield states


def log_joint(a, b, labels, states):
    """log P(O, Q) with the exit, written out term by term."""
    total = np.log(b[states[0], labels[0]])
    for t in range(1, len(labels)):
        total += np.log(a[states[t - 1]] if states[t] == states[t - 1]
                        else 1 - a[states[t - 1]])
        total += np.log(b[states[t], labels[t]])
    return total + np.log(1 - a[-1])


def test_population_forward_equals_the_one_sequence_forward():
    a, b = random_model(5, 7, seed=0)
    population = np.random.default_rng(1).integers(7, size=(9, 12))
    expected = [log_likelihood(label_log_b(b, row), a) for row in population]
    np.testing.assert_allclose(population_log_likelihood(a, b, population), expected, rtol=1e-12)


def test_memoised_fitness_equals_the_whole_batch_bit_for_bit_and_computes_each_row_once(
        monkeypatch):
    import mimesis.genetic as genetic

    a, b = random_model(6, 9, seed=4)
    b[:, 8] = 0.0  # a label of zero probability: rows of -inf are remembered too
    b /= b.sum(axis=1, keepdims=True)
    rng = np.random.default_rng(2)
    pool = rng.integers(9, size=(40, 25))
    evaluated = []
    real = genetic.population_log_likelihood
    monkeypatch.setattr(genetic, "population_log_likelihood",
                        lambda a, b, rows, exit: (evaluated.append(len(rows))
                                                  or real(a, b, rows, exit)))
    fitness = memoised_fitness(a, b)
    seen = set()
    for size in (30, 1, 57, 30):  # batches drawn with repeats from one pool
        population = pool[rng.integers(len(pool), size=size)]
        expected = real(a, b, population)
        got = fitness(population)
        assert np.array_equal(got, expected)  # bit for bit, -inf included
        new = {row.tobytes() for row in population} - seen
        assert evaluated.pop() == len(new) if new else not evaluated
        seen |= new
    assert np.isneginf(fitness(np.full((2, 25), 8))).all()


def test_a_label_of_zero_probability_gives_minus_infinity():
    a, b = random_model(2, 3, seed=0)
    b[:, 2] = 0.0
    b /= b.sum(axis=1, keepdims=True)
    scores = population_log_likelihood(a, b, np.array([[0, 1, 0], [0, 2, 1]]))
    assert np.isfinite(scores[0]) and scores[1] == -np.inf


def test_dynamic_programme_equals_brute_force_on_a_tiny_model():
    a, b = random_model(3, 3, seed=2)
    length = 5
    best = best_path(a, b, length)
    joints = {(labels, tuple(q)): log_joint(a, b, np.array(labels), q)
              for labels in itertools.product(range(3), repeat=length) for q in paths(3, length)}
    assert best.log_joint == pytest.approx(max(joints.values()), abs=1e-12)
    assert joints[(tuple(best.labels), tuple(best.states))] == pytest.approx(best.log_joint)
    forward = max(log_likelihood(label_log_b(b, np.array(o)), a)
                  for o in itertools.product(range(3), repeat=length))
    assert best.log_joint <= best.log_likelihood <= forward + 1e-12
    assert forward <= best.upper_bound + 1e-12


def test_best_path_is_admissible_and_takes_each_nodes_best_label():
    a, b = random_model(6, 10, seed=3)
    best = best_path(a, b, 40)
    assert best.states[0] == 0 and best.states[-1] == 5
    assert set(np.diff(best.states)) <= {0, 1}
    np.testing.assert_array_equal(best.labels, b.argmax(axis=1)[best.states])
    assert best.log_joint == pytest.approx(viterbi(label_log_b(b, best.labels), a)[0])


def test_best_fitness_never_decreases_and_is_the_returned_chromosomes():
    a, b = random_model(8, 30, seed=4)
    result = genetic_search(a, b, 50, GeneticSettings(n_generations=60), random_state=0)
    assert np.all(np.diff(result.history) >= 0)
    assert result.history[-1] > result.history[0]
    assert result.log_likelihood == pytest.approx(log_likelihood(label_log_b(b, result.labels), a))
    assert result.log_likelihood == result.history[-1]


def test_dynamic_programme_bounds_every_ga_result():
    a, b = random_model(10, 40, seed=5)
    best = best_path(a, b, 60)
    for seed in range(4):
        result = genetic_search(a, b, 60, GeneticSettings(n_generations=40), random_state=seed)
        assert viterbi(label_log_b(b, result.labels), a)[0] <= best.log_joint + 1e-9
        assert result.log_likelihood <= best.upper_bound + 1e-9


def test_ga_finds_the_brute_force_optimum_of_a_tiny_model():
    a, b = random_model(2, 3, seed=6)
    length = 5
    optimum = max(log_likelihood(label_log_b(b, np.array(o)), a)
                  for o in itertools.product(range(3), repeat=length))
    result = genetic_search(a, b, length, GeneticSettings(population_size=30), random_state=0)
    assert result.log_likelihood == pytest.approx(optimum)


def test_seeded_search_is_reproducible():
    a, b = random_model(5, 12, seed=7)
    first, second = (genetic_search(a, b, 30, GeneticSettings(n_generations=20), random_state=3)
                     for _ in range(2))
    np.testing.assert_array_equal(first.labels, second.labels)
    np.testing.assert_array_equal(first.history, second.history)


@pytest.mark.parametrize("field, value", [("population_size", 0), ("population_size", 1),
                                          ("n_generations", 0), ("n_generations", True),
                                          ("patience", 0), ("n_elite", 0),
                                          ("tournament_size", 500), ("crossover_rate", 1.5),
                                          ("crossover_rate", "0.5"), ("crossover_rate", np.nan),
                                          ("mutation_rate", 0.0), ("mutation_rate", "x")])
def test_bad_settings_are_named(field, value):
    with pytest.raises(ValueError, match=rf"{field}.*{re.escape(repr(value))}"):
        GeneticSettings(**{field: value})


def test_a_sequence_shorter_than_the_nodes_is_an_error():
    a, b = random_model(6, 5, seed=8)
    with pytest.raises(ValueError, match="6 nodes"):
        genetic_search(a, b, 5)
    with pytest.raises(ValueError, match="6 nodes"):
        best_path(a, b, 3)


def test_a_bad_model_is_named():
    a, b = random_model(3, 4, seed=9)
    with pytest.raises(ValueError, match="row 1"):
        best_path(a, b * np.array([[1.0], [2.0], [1.0]]), 5)
    with pytest.raises(ValueError, match="state 2"):
        best_path(np.array([0.5, 0.5, 1.0]), b, 5)


def test_decoding_gives_the_elements_means():
    from mimesis.discrete import ProtoSymbol
    from mimesis.elements import MotionElements
    from mimesis.genetic import generate_by_ga

    rng = np.random.default_rng(0)
    s = np.linspace(0, 1, 30)[:, None]
    data = {"up": [np.hstack([s, -s]) + rng.normal(0, 0.01, (30, 2)) for _ in range(4)],
            "down": [np.hstack([1 - s, s]) + rng.normal(0, 0.01, (30, 2)) for _ in range(4)]}
    elements = MotionElements(n_states=3, n_mix=2).fit(data)
    proto = ProtoSymbol.fit(elements, data["up"], n_states=3)
    motion, result = generate_by_ga(proto, 30, GeneticSettings(n_generations=20), random_state=0)
    assert motion.shape == (30, 2)
    np.testing.assert_array_equal(motion, elements.means_[result.labels])
    tags = {elements.tags_[k][0] for k in result.labels}
    assert tags == {"up"}  # an 'up' proto symbol generates from the 'up' elements
