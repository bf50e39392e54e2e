import numpy as np
import pytest

from mimesis import LeftToRightHMM, select_n_states


def demonstrations(n_demos=6, copies=3):
    """``copies`` noisy versions of each of ``n_demos`` samples of a 4-state model."""
    means = np.array([[0.0, 0.0], [3.0, 1.0], [6.0, -1.0], [9.0, 0.5]])
    truth = LeftToRightHMM.from_parameters(means, np.full((4, 2), 0.05), np.full(4, 0.85))
    rng = np.random.default_rng(0)
    sequences, groups = [], []
    for k, demo in enumerate(truth.sample(n_demos, random_state=1)):
        for _ in range(copies):
            sequences.append(demo + rng.normal(0, 0.05, demo.shape))
            groups.append(k)
    return sequences, groups


def test_scores_have_one_row_per_candidate_and_pick_the_true_state_count():
    sequences, groups = demonstrations()
    result = select_n_states(sequences, groups, candidates=[1, 2, 4], n_folds=3)
    assert result.scores.shape == (3, 3)
    np.testing.assert_allclose(result.mean, result.scores.mean(axis=1))
    np.testing.assert_allclose(result.sem, result.scores.std(axis=1, ddof=1) / np.sqrt(3))
    assert result.best == 4
    assert result.best_one_se <= result.best
    assert np.all(np.diff(result.mean) > 0)


def test_deterministic():
    sequences, groups = demonstrations()
    a = select_n_states(sequences, groups, candidates=[2], n_folds=3)
    b = select_n_states(sequences, groups, candidates=[2], n_folds=3)
    np.testing.assert_array_equal(a.scores, b.scores)


def test_parallel_scores_equal_the_serial_ones():
    sequences, groups = demonstrations()
    serial = select_n_states(sequences, groups, candidates=[1, 2, 4], n_folds=3)
    parallel = select_n_states(sequences, groups, candidates=[1, 2, 4], n_folds=3, n_jobs=2)
    np.testing.assert_array_equal(parallel.scores, serial.scores)
    assert (parallel.best, parallel.best_one_se) == (serial.best, serial.best_one_se)


def test_bad_n_jobs_is_named():
    sequences, groups = demonstrations()
    with pytest.raises(ValueError, match="n_jobs must be a positive integer, got 0"):
        select_n_states(sequences, groups, candidates=[2], n_folds=3, n_jobs=0)


def test_bad_input():
    sequences, groups = demonstrations()
    with pytest.raises(ValueError, match=r"need one group per sequence \(18\)"):
        select_n_states(sequences, groups[:-1], candidates=[2])
    with pytest.raises(ValueError, match="n_folds=7 needs at least as many groups, got 6"):
        select_n_states(sequences, groups, candidates=[2], n_folds=7)
    with pytest.raises(ValueError, match="candidates must be a non-empty list"):
        select_n_states(sequences, groups, candidates=[])
    with pytest.raises(ValueError, match="sequence 0 has .* frames, fewer than the 500 states"):
        select_n_states(sequences, groups, candidates=[2, 500])
