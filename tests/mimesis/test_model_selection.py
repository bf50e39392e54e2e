import numpy as np
import pytest
from toy_models import A, B, toy

from mimesis import LeftToRightHMM, StateSelection, select_n_states
from mimesis.demonstrations import Demonstrations
from mimesis.model_selection import (
    leave_one_out_recognition,
    one_se_rule,
    plateau_start,
    summed_selection,
)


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
    with pytest.raises(ValueError, match="every candidate number of states must be a positive "
                                         "integer, got 2.5"):
        select_n_states(sequences, groups, candidates=[2, 2.5])
    with pytest.raises(ValueError, match="n_folds must be at least 2 .*, got 1"):
        select_n_states(sequences, groups, candidates=[2], n_folds=1)
    with pytest.raises(ValueError, match="n_folds must be a positive integer, got True"):
        select_n_states(sequences, groups, candidates=[2], n_folds=True)


def selection(mean, sem, candidates=(2, 4)):
    mean = np.asarray(mean, dtype=float)
    return StateSelection(np.asarray(candidates), np.zeros((len(mean), 5)), mean,
                          np.asarray(sem, dtype=float), candidates[0], candidates[0])


def test_summed_selection_adds_means_and_standard_errors_in_quadrature():
    mean, sem = summed_selection([selection([1, 2], [0.3, 0.0]),
                                          selection([3, 5], [0.4, 1.0])])
    np.testing.assert_allclose(mean, [4, 7])
    np.testing.assert_allclose(sem, [0.5, 1.0])


def test_summed_selection_refuses_different_candidates():
    with pytest.raises(ValueError, match=r"candidates differ: \[2, 6\]"):
        summed_selection([selection([1, 2], [0, 0]),
                                  selection([1, 2], [0, 0], candidates=(2, 6))])
    with pytest.raises(ValueError, match="selections is empty"):
        summed_selection([])


def held_out_demonstrations(truth, name, n_reps=3):
    sequences = truth.sample(n_reps * 2, random_state=1)
    return Demonstrations(primitive=name, sequences=sequences,
                          groups=np.repeat(np.arange(1, n_reps + 1), 2),
                          times=[np.arange(len(s)) / 30 for s in sequences],
                          joint_names=("x", "y"), files=(),
                          cutoffs_hz=(1.0, 5.0) * n_reps)


def test_leave_one_out_recognition_recognises_the_held_out_repetition():
    far = toy([[5, -5], [6, -5], [7, -5]])
    demos = held_out_demonstrations(A, "a")
    models = {"a": A, "b": far}
    result, frames = leave_one_out_recognition(demos, 2, models, n_states=3)
    assert result.label == "a" and result.margin > 0
    assert frames == len(demos.sequences[3])  # repetition 2's 5 Hz copy
    assert models["a"] is A  # the caller's models are not replaced


def test_leave_one_out_recognition_names_a_missing_repetition_or_copy():
    demos = held_out_demonstrations(A, "a")
    with pytest.raises(ValueError, match="no repetition 9 of 'a'; it has \\[1, 2, 3\\]"):
        leave_one_out_recognition(demos, 9, {"a": A, "b": B}, n_states=3)
    with pytest.raises(ValueError, match="no 10.0 Hz copy of repetition 1"):
        leave_one_out_recognition(demos, 1, {"a": A, "b": B}, 3, cutoff_hz=10.0)


def test_one_se_rule_known_answers():
    # Best at 8 (mean 3.0, SE 0.5): 6 is within 2.5, 4 is not.
    assert one_se_rule([2, 4, 6, 8, 10], [0.0, 2.4, 2.6, 3.0, 2.9], [0.1] * 3 + [0.5, 0.1]) \
        == (8, 6)
    assert one_se_rule([2, 4], [1.0, 0.0], [0.0, 0.0]) == (2, 2)
    # Exactly one SE below the best still counts.
    assert one_se_rule([1, 2], [1.0, 1.5], [0.0, 0.5]) == (2, 1)


def test_one_se_rule_is_what_select_n_states_reports():
    sequences, groups = demonstrations()
    s = select_n_states(sequences, groups, [2, 4, 6], n_folds=3)
    assert one_se_rule(s.candidates, s.mean, s.sem) == (s.best, s.best_one_se)


def test_one_se_rule_names_bad_input():
    with pytest.raises(ValueError, match="one mean and one standard error per candidate"):
        one_se_rule([2, 4], [1.0], [0.1])
    with pytest.raises(ValueError, match="must be finite"):
        one_se_rule([2, 4], [1.0, np.nan], [0.1, 0.1])


def test_plateau_start_is_where_the_curve_stays_within_one_se():
    # Best 3.0 +- 0.5 at 8: 4 is out (2.4), 6 in, 10 in, 12 out (2.4) -> nothing flat until 14.
    candidates = [2, 4, 6, 8, 10, 12, 14]
    mean = [0.0, 2.4, 2.6, 3.0, 2.9, 2.4, 2.8]
    sem = [0.1, 0.1, 0.1, 0.5, 0.1, 0.1, 0.1]
    assert plateau_start(candidates, mean, sem) == 14
    assert plateau_start(candidates[:5], mean[:5], sem[:5]) == 6
    assert plateau_start([2, 4], [1.0, 1.0], [0.0, 0.0]) == 2
    with pytest.raises(ValueError, match="candidates must increase"):
        plateau_start([4, 2], [1.0, 1.0], [0.1, 0.1])
