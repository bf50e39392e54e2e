"""The success-set search (robot.confirmation)."""

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from types import SimpleNamespace

import numpy as np
import pytest

from robot.confirmation import blind_scan, grid, success_set, success_sets
from robot.grasp import Box, Stand, trial
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])
STAND = Stand((-0.28, 0.0))


def synthetic(*runs):
    """A run_many whose jobs are (value,) and whose trials succeed inside ``runs`` (metres)."""
    calls = []

    def run_many(jobs):
        calls.append(len(jobs))
        return [SimpleNamespace(success=any(lo - 1e-9 <= v <= hi + 1e-9 for lo, hi in runs))
                for (v,) in jobs]

    return run_many, calls


def value(v):
    return (v,)


def test_two_runs_are_both_found_at_full_resolution():
    run_many, calls = synthetic((0.10, 0.14), (0.30, 0.345))
    found = success_set(value, (0.05, 0.50), estimate=0.12, run_many=run_many)
    assert found.runs == ((0.10, 0.14), (0.30, 0.345))
    blind = blind_scan(value, (0.05, 0.50), run_many=synthetic((0.10, 0.14), (0.30, 0.345))[0])
    assert blind.runs == found.runs and blind.trials == found.blind_trials == 91
    assert found.trials == sum(calls) == len(found.results) < blind.trials / 2
    np.testing.assert_allclose(found.values, [v for v in grid((0.05, 0.50))
                                              if 0.0999 < v < 0.1401 or 0.2999 < v < 0.3451])
    # The coarse scan is aligned on the grid value nearest the estimate.
    assert found.seed == 0.12 and 0.12 in found.results


def test_a_run_shorter_than_the_coarse_step_between_coarse_points_is_missed():
    # Coarse points every 2 cm from the seed 0.20: 0.21-0.215 lies between 0.20 and 0.22.
    run_many, _ = synthetic((0.10, 0.14), (0.21, 0.215))
    found = success_set(value, (0.05, 0.50), estimate=0.20, run_many=run_many)
    assert found.runs == ((0.10, 0.14),)
    # With a finer coarse scan it is found.
    run_many, _ = synthetic((0.10, 0.14), (0.21, 0.215))
    finer = success_set(value, (0.05, 0.50), estimate=0.20, coarse=1, run_many=run_many)
    assert finer.runs == ((0.10, 0.14), (0.21, 0.215)) and finer.trials == 91


def test_searches_run_together_find_what_each_finds_alone():
    """success_sets: the same trials and sets as one search at a time, in one call per round."""
    cases = [((0.10, 0.14), (0.30, 0.345)), ((0.21, 0.215),), (), ((0.0, 1.0),),
             ((0.05, 0.06), (0.4, 0.5))]
    searches, alone, rounds = [], [], []

    for k, runs in enumerate(cases):
        def job_at(v, k=k):
            return (k, v)

        searches.append((job_at, (0.05, 0.50), 0.12 + 0.03 * k))
        run_many, calls = synthetic(*runs)
        alone.append(success_set(value, (0.05, 0.50), 0.12 + 0.03 * k, run_many=run_many))
        rounds.append(len(calls))

    calls = []

    def run_many(jobs):
        calls.append(len(jobs))
        return [SimpleNamespace(success=any(lo - 1e-9 <= v <= hi + 1e-9 for lo, hi in cases[k]))
                for k, v in jobs]

    together = success_sets(searches, run_many=run_many)
    for mine, single in zip(together, alone, strict=True):
        assert mine.runs == single.runs and mine.trials == single.trials
        assert mine.results.keys() == single.results.keys() and mine.seed == single.seed
    assert len(calls) == max(rounds) < sum(rounds)
    assert sum(calls) == sum(s.trials for s in alone)
    assert success_sets([], run_many=run_many) == []


def test_no_success_and_success_everywhere():
    nothing = success_set(value, (0.05, 0.20), 0.1, run_many=synthetic()[0])
    assert nothing.runs == () and nothing.values.size == 0
    everything = success_set(value, (0.05, 0.20), 0.1, run_many=synthetic((0.0, 1.0))[0])
    assert everything.runs == ((0.05, 0.20),)


def pattern_run_many(pattern, lo=0.05, resolution=0.005):
    """A run_many whose jobs are (value,): success where ``pattern`` (one bool per grid value)."""
    calls = []

    def run_many(jobs):
        calls.append(len(jobs))
        return [SimpleNamespace(success=bool(pattern[round((v - lo) / resolution)]))
                for (v,) in jobs]

    return run_many, calls


@pytest.mark.parametrize("seed", range(40))
def test_equals_a_blind_scan_when_every_run_and_gap_spans_the_coarse_step(seed):
    # Random success sets on the 91 widths of 5-50 cm whose runs and gaps are each at
    # least COARSE grid values long (the search's stated guarantee), any estimate.
    rng = np.random.default_rng(seed)
    values = grid((0.05, 0.50))
    pattern, state = [], bool(rng.integers(2))
    while len(pattern) < len(values):
        pattern += [state] * int(rng.integers(4, 20))
        state = not state
    pattern = pattern[:len(values)]
    if len(values) - (np.flatnonzero(np.diff(pattern))[-1] + 1 if any(np.diff(pattern)) else 0) < 4:
        pattern[-4:] = [pattern[-5]] * 4  # keep the last run or gap COARSE long too
    run_many, calls = pattern_run_many(pattern)
    estimate = float(rng.uniform(0.0, 0.6))  # also outside the range: clipped to its ends
    found = success_set(value, (0.05, 0.50), estimate, run_many=run_many)
    blind = blind_scan(value, (0.05, 0.50), run_many=pattern_run_many(pattern)[0])
    assert found.runs == blind.runs
    np.testing.assert_array_equal(found.values, values[np.array(pattern)])
    assert found.trials == sum(calls) == len(found.results) <= blind.trials == 91
    assert all(r.success == pattern[round((v - 0.05) / 0.005)] for v, r in found.results.items())


def test_single_values_at_the_ends_and_at_the_seed_are_found():
    # Tried by every search: both ends of the range and the grid value nearest the estimate.
    run_many, _ = synthetic((0.05, 0.05), (0.215, 0.215), (0.50, 0.50))
    found = success_set(value, (0.05, 0.50), estimate=0.2149, run_many=run_many)
    assert found.seed == 0.215
    assert found.runs == ((0.05, 0.05), (0.215, 0.215), (0.50, 0.50))
    # A range of 4 grid values (one coarse step) is tried at its ends only: a single
    # success between them is missed, as documented.
    run_many, calls = synthetic((0.06, 0.06))
    short = success_set(value, (0.05, 0.065), estimate=0.05, run_many=run_many)
    assert short.runs == () and short.trials == sum(calls) == 2


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"resolution": 0}, "resolution must be positive metres; got 0"),
        ({"coarse": 0}, "coarse must be an integer >= 1 grid steps; got 0"),
        ({"value_range": (0.3, 0.1)}, r"value_range must be finite \(lo, hi\) with lo < hi"),
        ({"estimate": float("nan")}, "estimate must be finite metres; got nan"),
        ({"estimate": None}, "estimate must be finite metres; got None"),
        ({"resolution": "5 mm"}, "resolution must be positive metres; got '5 mm'"),
        ({"resolution": True}, "resolution must be positive metres; got True"),
        ({"value_range": (0.1,)}, r"value_range must be finite \(lo, hi\) with lo < hi"),
        ({"value_range": "ab"}, r"value_range must be finite \(lo, hi\) with lo < hi"),
        ({"coarse": float("nan")}, "coarse must be an integer >= 1 grid steps; got nan"),
        ({"resolution": 0.007}, r"value_range \(0.05, 0.2\) must be a whole number of steps "
                                r"of resolution 0.007 m, from 1 to 999999; it is 21.4286"),
        ({"resolution": 0.2}, r"\(0.05, 0.2\) must be a whole number of steps of resolution "
                              r"0.2 m, from 1 to 999999; it is 0.75"),
        ({"resolution": 1e-12}, r"resolution 1e-12 m, from 1 to 999999; it is 1.5e\+11"),
    ],
)
def test_bad_search_input_is_named(kwargs, message):
    args = {"value_range": (0.05, 0.2), "estimate": 0.1, **kwargs}
    with pytest.raises(ValueError, match=message):
        success_set(value, args.pop("value_range"), args.pop("estimate"),
                    run_many=synthetic()[0], **args)


@pytest.mark.parametrize("value_range, resolution, n", [
    ((0.05, 0.50), 0.005, 91), ((0.02, 0.50), 0.005, 97), ((0.30, 1.10), 0.005, 161),
    ((0.135, 0.205), 0.005, 15), ((0.05, 0.065), 0.005, 4), ((0.05, 0.10), 0.05, 2),
])
def test_a_grid_runs_from_lo_to_hi_in_steps_of_the_resolution(value_range, resolution, n):
    values = grid(value_range, resolution)
    assert len(values) == n and (values[0], values[-1]) == value_range
    np.testing.assert_allclose(np.diff(values), resolution)


@pytest.fixture(scope="module")
def scripted_row():
    """A blind scan of the scripted grasp's widths: real MuJoCo trials, one per grid value."""
    motion = scripted_grasp(load_icub(), WIDTH, CENTRE)

    def job_at(width):
        return (*motion, Box.of_width(width), CENTRE, STAND)

    return job_at, blind_scan(job_at, (0.135, 0.205))


def test_success_set_equals_a_blind_scan_on_a_real_row(scripted_row):
    job_at, blind = scripted_row
    # Fails at both ends of the range.
    assert blind.runs and blind.runs[0][0] > 0.135 and blind.runs[-1][1] < 0.205
    tried = []

    def recorded(jobs):  # the blind scan's trials, looked up: MuJoCo trials are deterministic
        tried.extend(round(job[2].width, 9) for job in jobs)
        return [blind.results[w] for w in tried[len(tried) - len(jobs):]]

    found = success_set(job_at, (0.135, 0.205), estimate=WIDTH, run_many=recorded)
    assert found.runs == blind.runs
    assert found.trials == len(set(tried)) < blind.trials


def test_trials_in_a_process_pool_give_the_same_results(scripted_row):
    job_at, blind = scripted_row
    widths = [0.14, 0.16]
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        parallel = list(pool.map(trial, *zip(*[job_at(w) for w in widths], strict=True)))
    for w, result in zip(widths, parallel, strict=True):
        expected = blind.results[w]
        assert result.reason == expected.reason
        np.testing.assert_array_equal([result.lift, result.slip, result.tilt, result.max_force],
                                      [expected.lift, expected.slip, expected.tilt,
                                       expected.max_force])


def test_a_run_many_that_loses_results_is_named():
    with pytest.raises(ValueError, match="run_many returned 0 results for 4 jobs"):
        blind_scan(value, (0.05, 0.065), run_many=lambda jobs: [])
    with pytest.raises(ValueError, match="run_many returned 0 results for 2 jobs"):
        success_set(value, (0.05, 0.065), 0.05, run_many=lambda jobs: [])


@pytest.mark.parametrize("masses, frictions, name", [(0.15, [1.0], "masses"),
                                                     ([0.15], [], "frictions")])
def test_sensitivity_names_a_grid_that_is_not_a_list(masses, frictions, name):
    from robot.confirmation import sensitivity
    trajectory, times = np.zeros((2, 8)), np.array([0.0, 1.0])
    with pytest.raises(ValueError, match=f"{name} must be a non-empty 1-D sequence"):
        sensitivity(trajectory, times, 0.16, CENTRE, masses, frictions)


@pytest.mark.parametrize("kwargs, message", [
    ({"width": -0.1}, "width must be a positive finite number; got -0.1"),
    ({"width": float("nan")}, "width must be a positive finite number; got nan"),
    ({"rate": 0}, "rate must be a positive finite number; got 0"),
    ({"centre": [0.0, 0.0]}, "centre must be 3 finite metres"),
])
def test_scripted_grasp_names_bad_input(kwargs, message):
    args = {"width": WIDTH, "centre": CENTRE} | kwargs
    rate = {"rate": args.pop("rate")} if "rate" in args else {}
    with pytest.raises(ValueError, match=message):
        scripted_grasp(load_icub(), args["width"], args["centre"], **rate)
