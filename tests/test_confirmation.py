"""The confirmation search (robot.confirmation)."""

import numpy as np
import pytest

import robot.confirmation as confirmation
from robot.confirmation import confirm_height, confirm_size, search, trial_pool
from robot.estimate import estimate_grasp
from robot.grasp import TrialResult
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])


@pytest.fixture(scope="module")
def motion():
    return scripted_grasp(load_icub(), WIDTH, CENTRE)


@pytest.fixture(scope="module")
def estimate(motion):
    return estimate_grasp(load_icub(), *motion)


@pytest.fixture(scope="module")
def sizes(motion, estimate):
    return confirm_size(*motion, estimate, n_jobs=1)


def fake(lo, hi):
    """A trial that succeeds exactly for grid values in [lo, hi]."""
    def trial(value):
        ok = lo <= value <= hi
        return TrialResult(ok, "lifted" if ok else "no contact", 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return trial


@pytest.fixture
def fake_trials(monkeypatch):
    monkeypatch.setattr(confirmation, "_trial", lambda trial, value: trial(value))
    return lambda lo, hi: (lambda value: (fake(lo, hi), value))


def test_search_finds_the_interval_from_the_seed(fake_trials):
    grid = np.arange(41)
    results, found = search(fake_trials(10, 14), grid, seed_index=12)
    assert found == (10, 14)
    # Tried: the seed and its neighbours out to both failing edges, nothing else.
    assert sorted(results) == list(range(9, 16))


def test_search_walks_out_to_a_success_away_from_the_seed(fake_trials):
    results, found = search(fake_trials(30, 31), np.arange(41), seed_index=20)
    assert found == (30, 31)
    assert len(results) < 41


def test_search_without_success_tries_everything(fake_trials):
    results, found = search(fake_trials(100, 200), np.arange(41), seed_index=20)
    assert found is None and sorted(results) == list(range(41))


def test_size_interval_holds_the_scripted_box(sizes, estimate):
    lo, hi = sizes.interval
    assert lo <= WIDTH <= hi
    assert sizes.reported == pytest.approx((lo + hi) / 2)
    assert sizes.estimate == estimate.box_size
    values = sorted(sizes.results)
    assert all(sizes.results[v].success for v in values if lo <= v <= hi)
    assert not sizes.results[values[0]].success and not sizes.results[values[-1]].success
    assert sizes.trials == len(sizes.results) < sizes.blind_trials
    assert sizes.blind_trials == round((0.50 - 0.02) / 0.005) + 1


def test_two_processes_give_the_same_search(motion, estimate, sizes):
    with trial_pool(2) as pool:
        parallel = confirm_size(*motion, estimate, pool=pool)
    assert parallel.interval == sizes.interval and parallel.trials == sizes.trials
    for value, result in sizes.results.items():
        assert parallel.results[value].reason == result.reason
        assert parallel.results[value].lift == result.lift


def test_height_interval_holds_the_scripted_height(motion, estimate, sizes):
    heights = confirm_height(*motion, estimate, width=sizes.reported, n_jobs=1,
                             resolution=0.01)
    lo, hi = heights.interval
    assert lo <= CENTRE[2] <= hi
    assert heights.trials < heights.blind_trials


def test_bad_resolution_is_named(motion, estimate):
    with pytest.raises(ValueError, match="resolution must be positive metres; got 0"):
        confirm_size(*motion, estimate, resolution=0, n_jobs=1)
