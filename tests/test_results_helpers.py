"""The helpers chapters 6-8 use from replication.results: scans, runs, facts, the paper's line."""

from types import SimpleNamespace

import numpy as np
import pytest

from replication.experiments import SCENARIOS, TRIAL_SETTINGS
from replication.paper import paper_table
from replication.results import paper_effect_summary, scenario_facts, success_runs, width_scan
from robot.estimate import estimate_grasp
from robot.grasp import Box, TrialResult, run_trial
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])


def outcome(success):
    return TrialResult(success, "lifted" if success else "no contact", 0.0, 0.0, 0.0, 0.0, 0.0,
                       0.0)


@pytest.mark.parametrize(("pattern", "runs"), [
    ("0011100", [(2, 4)]),
    ("0110110", [(1, 2), (4, 5)]),
    ("1000001", [(0, 0), (6, 6)]),
    ("0000000", []),
    ("1111111", [(0, 6)]),
])
def test_success_runs_are_the_maximal_blocks_of_successes(pattern, runs):
    values = np.arange(len(pattern)) * 0.5
    found = success_runs(values, [outcome(c == "1") for c in pattern])
    assert found == [(lo * 0.5, hi * 0.5) for lo, hi in runs]


def test_paper_line_is_the_least_squares_line_of_its_training_table():
    for name in SCENARIOS:
        table = paper_table(SCENARIOS[name].tables[0])
        slope, intercept = np.polyfit(table.coefficients[:, 1], table.values_cm, 1)
        line = paper_effect_summary(name)
        assert line["slope_cm"] == pytest.approx(slope, abs=0.005)
        assert line["intercept_cm"] == pytest.approx(intercept, abs=0.005)
        assert 0 < line["r2"] <= 1
    # Table I grows with the big box, Table III falls with the low box.
    assert paper_effect_summary("size")["slope_cm"] > 0 > paper_effect_summary("height")["slope_cm"]


def fake_row(c2, fk, reported, target=None, lifted=None):
    confirmation = SimpleNamespace(reported=reported)
    return SimpleNamespace(
        motion=SimpleNamespace(coefficients=np.array([1 - c2, c2])),
        estimate=SimpleNamespace(box_size=fk, box_height=fk),
        size=confirmation, height=None, target=target,
        trial=None if lifted is None else outcome(lifted),
    )


def test_scenario_facts_count_and_measure_known_rows():
    training = [fake_row(0.0, 0.05, 0.07), fake_row(0.5, 0.08, None), fake_row(1.0, 0.10, 0.13)]
    testing = [fake_row(0.2, 0.06, 0.08, target=0.09, lifted=True),
               fake_row(0.8, 0.09, None, target=0.12, lifted=False)]
    result = SimpleNamespace(scenario=SCENARIOS["size"], training=training, testing=testing)
    facts = scenario_facts(result)
    assert facts["held"] == 2 and facts["n_training"] == 3
    assert facts["monotone"] is True
    assert facts["lifted"] == 1 and facts["n_testing"] == 2
    assert facts["fk_shortfall_cm"] == pytest.approx(2.5)  # mean of 2 and 3 cm
    assert facts["test_error_cm"] == pytest.approx(1.0)  # only the confirmed test row


def test_scenario_facts_see_a_non_monotone_relation():
    training = [fake_row(0.0, 0.05, 0.07), fake_row(0.5, 0.05, 0.06), fake_row(1.0, 0.1, 0.13)]
    result = SimpleNamespace(scenario=SCENARIOS["size"], training=training, testing=[])
    assert scenario_facts(result)["monotone"] is False
    assert scenario_facts(result)["test_error_cm"] is None


@pytest.fixture(scope="module")
def scripted_row():
    body = load_icub()
    trajectory, times = scripted_grasp(body, WIDTH, CENTRE)
    return SimpleNamespace(motion=SimpleNamespace(trajectory=trajectory, times=times),
                           estimate=estimate_grasp(body, trajectory, times))


def test_width_scan_is_one_trial_per_width(scripted_row):
    scan = width_scan(scripted_row, [0.03, WIDTH])
    direct = run_trial(scripted_row.motion.trajectory, scripted_row.motion.times,
                       Box.of_width(WIDTH), scripted_row.estimate.box_centre,
                       settings=TRIAL_SETTINGS)
    assert [r.success for r in scan] == [False, True]
    assert scan[1].lift == direct.lift and scan[1].reason == direct.reason == "lifted"


def test_width_scan_names_a_box_that_cannot_be_placed(scripted_row):
    far = SimpleNamespace(motion=scripted_row.motion,
                          estimate=SimpleNamespace(box_centre=np.array([-0.9, 0.0, 0.65])))
    with pytest.raises(ValueError, match="out of reach"):
        width_scan(far, [WIDTH])
