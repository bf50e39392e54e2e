"""The table builders of replication.huang.tables on synthetic results (no MuJoCo): seeds
aggregated, counts, the CSV columns, the paper's line and self-check."""

import csv
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from replication.huang import claims as cl
from replication.huang import effect_lines as el
from replication.huang import prose as pr
from replication.huang import tables as tb
from replication.huang.controls import ControlTrial
from replication.huang.paper import paper_table
from replication.huang.robustness import RobustnessTrial
from replication.huang.scenarios import SCENARIOS, TRIAL_SETTINGS
from replication.pipeline.output import write_csv
from robot.grasp import failure


def outcome(reason, lift=0.03):
    return replace(failure(reason), success=reason == "lifted", lift=lift)


def motion(c2, seed, violations=()):
    return SimpleNamespace(coefficients=np.array([1 - c2, c2]), seed=seed, violations=violations)


def make_training_run(c2, seed, effect, fk):
    runs = () if effect is None else ((effect - 0.01, effect + 0.01),)
    return SimpleNamespace(motion=motion(c2, seed), estimate=SimpleNamespace(box_size=fk),
                           runs=runs, effect=effect, trials=10, blind_trials=77)


def make_testing_run(target, seed, reason, c2=0.3):
    return SimpleNamespace(target=target, paper_target=0.27, motion=motion(c2, seed),
                           estimate=SimpleNamespace(box_size=target - 0.02),
                           trial=outcome(reason))


@pytest.fixture
def result():
    """Five mixtures x three seeds; c_2 = 0.5 lifts in one seed only."""
    effects = {1.0: (0.20, 0.22, 0.21), 0.8: (0.17, 0.18, 0.16), 0.5: (None, 0.12, None),
               0.2: (0.08, 0.09, 0.10), 0.0: (0.05, 0.06, 0.04)}
    training = tuple(make_training_run(c2, seed, e[seed], 0.8 * (e[seed] or 0.1))
                     for seed in range(3) for c2, e in effects.items())
    targets = (0.07, 0.09, 0.13, 0.16)
    testing = tuple(make_testing_run(t, seed, "lifted" if (k + seed) % 3 else "slipped")
                    for k, t in enumerate(targets) for seed in range(3))
    return SimpleNamespace(scenario=SCENARIOS["size"], seeds=(0, 1, 2), training=training,
                           testing=testing)


def test_training_rows_give_median_and_range_over_seeds(result):
    rows = tb.training_rows(result)
    assert [r["c_big_box"] for r in rows] == [1.0, 0.8, 0.5, 0.2, 0.0]  # the paper's order
    first = rows[0]
    assert (first["effect_median_cm"], first["effect_min_cm"], first["effect_max_cm"]) == (
        21.0, 20.0, 22.0)
    assert first["seeds_lifted"] == 3 and first["n_seeds"] == 3
    assert first["paper_cm"] == paper_table(1).values_cm[0]
    assert first["trials"] == 30 and first["blind_trials"] == 231
    middle = rows[2]
    assert middle["seeds_lifted"] == 1 and middle["effect_median_cm"] == 12.0


def test_testing_rows_count_the_seeds_that_lifted(result):
    rows = tb.testing_rows(result)
    assert [r["target_cm"] for r in rows] == [7.0, 9.0, 13.0, 16.0]
    # Target k, seed s lifts unless (k + s) is a multiple of 3: 2 of 3 seeds every time.
    assert [r["seeds_lifted"] for r in rows] == [2, 2, 2, 2]
    assert rows[0]["outcomes"] == "lifted 2; slipped 1"
    assert rows[0]["paper_c_small_box"] == paper_table(2).coefficients[0, 0]


def test_seeds_rows_have_one_row_per_table_row_and_seed(result, tmp_path):
    rows = tb.seeds_rows(result)
    assert len(rows) == 15 + 12
    assert {"scenario", "table", "row", "seed", "effect_cm", "outcome"} <= set(rows[0])
    training = [r for r in rows if r["table"] == 1]
    assert {(r["row"], r["seed"]) for r in training} == {(k, s) for k in range(1, 6)
                                                         for s in range(3)}
    assert all(r["outcome"] is None for r in training)
    assert [r["effect_cm"] for r in training if r["row"] == 3] == [None, 12.0, None]
    testing = [r for r in rows if r["table"] == 2]
    assert all(r["effect_cm"] is None and r["outcome"] for r in testing)
    path = write_csv(tmp_path / "seeds.csv", rows)
    with path.open() as stream:
        assert len(list(csv.DictReader(stream))) == 27


def test_scenario_facts_count_runs_mixtures_and_targets(result):
    facts = cl.scenario_facts(result)
    assert (facts["held"], facts["n_training"]) == (13, 15)
    assert (facts["mixtures_held"], facts["n_mixtures"]) == (4, 5)
    assert facts["monotone"] is True
    assert (facts["lifted"], facts["n_testing"]) == (8, 12)
    assert (facts["targets_all_seeds"], facts["n_targets"]) == (0, 4)
    assert facts["fk_gap_cm"] > 0  # the FK estimates of the fixture are 80 % of the effect


def test_robustness_and_map_rows_have_the_issue_columns(tmp_path):
    trial = replace(outcome("slipped"), arm_stand=True)
    rows = tb.robustness_rows([RobustnessTrial("noslip 0", 2, 1, 0, 0.07, trial)])
    assert rows == [{"variant": "noslip 0", "table": 2, "row": 1, "seed": 0, "target_cm": 7.0,
                     "outcome": "slipped", "hand_stand_contact": False,
                     "arm_stand_contact": True}]
    counts = tb.robustness_counts([RobustnessTrial("noslip 0", 2, 1, 0, 0.07, trial),
                                   RobustnessTrial("noslip 0", 2, 2, 0, 0.09, outcome("lifted"))])
    assert counts == [{"variant": "noslip 0", "table": 2, "lifted": 1, "trials": 2,
                       "failures": "slipped 1"}]
    size = tb.map_rows([(0.5, 0.1, outcome("lifted")), (0.5, 0.12, outcome("no contact"))],
                       "size")
    assert list(size[0]) == ["coefficient", "width_cm", "outcome", "reason"]
    assert [r["outcome"] for r in size] == ["lifted", "not lifted"]
    assert list(tb.map_rows([(0.5, 0.7, outcome("lifted"))], "height")[0])[1] == "height_cm"


def test_write_csv_refuses_rows_of_other_columns(tmp_path):
    with pytest.raises(ValueError, match="no rows"):
        write_csv(tmp_path / "empty.csv", [])
    with pytest.raises(ValueError, match="row 1 has columns"):
        write_csv(tmp_path / "bad.csv", [{"a": 1}, {"b": 2}])
    path = write_csv(tmp_path / "sub" / "t.csv", [{"a": 1.5, "b": "x"}])
    assert path.read_text() == "a,b\n1.5,x\n"


def test_paper_line_is_the_least_squares_line_of_its_training_table():
    for name in SCENARIOS:
        table = paper_table(SCENARIOS[name].tables[0])
        slope, intercept = np.polyfit(table.coefficients[:, 1], table.values_cm, 1)
        line = el.paper_effect_summary(name)
        assert line["slope_cm"] == pytest.approx(slope, abs=0.005)
        assert line["intercept_cm"] == pytest.approx(intercept, abs=0.005)
        assert line["points"] == 5 and 0 < line["r2"] <= 1
    # Table I grows with the big box, Table III falls with the low box.
    assert el.paper_effect_summary("size")["slope_cm"] > 0 > el.paper_effect_summary(
        "height")["slope_cm"]


def test_paper_self_check_is_the_same_line_as_polyfit():
    slope, intercept = np.polyfit([1.0, 0.8, 0.5, 0.2, 0.0], [43, 39, 35, 28, 25], 1)
    rows = tb.paper_self_check("size")
    for row in rows:
        assert row["refit_c_big"] == pytest.approx((row["target_cm"] - intercept) / slope,
                                                   abs=5e-4)
        assert row["refit_c_small"] + row["refit_c_big"] == pytest.approx(1.0, abs=1e-3)
    assert [r["paper_sum"] for r in rows] == [1.0, 0.99, 1.0, 0.9]


def test_runs_text_lists_every_run():
    assert tb.runs_text([(0.06, 0.085), (0.15, 0.22)]) == "6.0-8.5; 15.0-22.0"
    assert tb.runs_text([]) == "none"


def test_every_outcome_has_its_colour_in_the_success_maps():
    from replication.huang.learning_figures import REASON_COLOURS
    from robot.grasp import REASONS

    assert set(REASON_COLOURS) == set(REASONS)
    assert len(set(REASON_COLOURS.values())) == len(REASON_COLOURS)


def test_threshold_summary_rejudges_recorded_trials(monkeypatch):
    """A fake judge: lifted when the recorded lift reaches min_lift. Moving the threshold
    changes the success sets, the effects, the line and the test counts, with no simulation."""
    from replication.huang import experiment as ex
    from replication.huang import scenarios as sc
    from replication.huang import thresholds as th

    monkeypatch.setattr(th, "judge", lambda record, settings: replace(
        failure("not raised"), success=record.lift >= settings.min_lift,
        reason="lifted" if record.lift >= settings.min_lift else "not raised"))

    def recorded(lift):
        return replace(failure("?"), record=SimpleNamespace(lift=lift))

    nominal = sc.TRIAL_SETTINGS.min_lift
    training = []
    for c2, top in ((0.0, 0.06), (0.5, 0.10), (1.0, 0.14)):
        # lifts 1.2 x min_lift at the run's two ends' inner values, 2 x in its middle
        results = {top - 0.01: recorded(0), top: recorded(1.2 * nominal),
                   top + 0.01: recorded(2 * nominal), top + 0.02: recorded(1.2 * nominal),
                   top + 0.03: recorded(0)}
        training.append(ex.TrainingRun(motion(c2, 0), SimpleNamespace(box_size=top), results,
                                       (), None, 5, 9))
    testing = (ex.TestingRun(0.1, 0.27, motion(0.5, 0), None, recorded(1.2 * nominal)),)
    result = ex.ScenarioResult(SCENARIOS["size"], None, (0,), tuple(training), None, testing)
    rows = {(r["threshold"], r["factor"]): r for r in tb.threshold_summary(result)}
    assert rows["nominal", 1.0]["training_lifted"] == 3
    assert rows["nominal", 1.0]["median_effects_cm"] == "7.0; 11.0; 15.0"
    assert rows["nominal", 1.0]["slope_cm"] == pytest.approx(8.0)
    assert rows["nominal", 1.0]["testing_lifted"] == 1
    # min_lift x 1.5: only the 2 x min_lift middle value of each run lifts.
    strict = rows["min_lift", 1.5]
    assert strict["value"] == pytest.approx(1.5 * nominal)
    assert strict["median_effects_cm"] == "7.0; 11.0; 15.0" and strict["testing_lifted"] == 0
    # min_lift x 0.5: the failures at zero lift still fail; the same sets.
    assert rows["min_lift", 0.5]["training_lifted"] == 3
    # max_slip is not what the fake judge reads: the same as nominal.
    assert rows["max_slip", 0.5]["training_lifted"] == 3


def test_verdict_rule():
    assert cl.verdict(5, 5) == "holds"
    assert cl.verdict(3, 6) == "partly (3 of 6)"
    assert cl.verdict(2, 6) == "does not hold (2 of 6)"
    with pytest.raises(ValueError, match="at least one case"):
        cl.verdict(0, 0)


def test_a_scenario_without_a_line_is_reported_not_crashed():
    training = tuple(make_training_run(c2, 0, None, 0.1) for c2 in (1.0, 0.8, 0.5, 0.2, 0.0))
    for run in training:
        run.results = {0.1: outcome("knocked off")}
    result = SimpleNamespace(scenario=SCENARIOS["size"], seeds=(0,), training=training,
                             testing=(), effect=None)
    rows = tb.testing_rows(result)
    assert [r["paper_target_cm"] for r in rows] == list(paper_table(2).values_cm)
    assert {r["outcomes"] for r in rows} == {"not tested: no line learned"}
    assert el.effect_summary(result)["slope_cm"] is None
    assert "no line can be fitted" in pr.training_text(result)
    assert "knocked off 5" in pr.training_text(result)
    claims = cl.paper_claims(result, [], tests=(TRIAL_SETTINGS.test,))
    assert [c["test"] for c in claims] == ["none (kinematics)"] + [TRIAL_SETTINGS.test] * 3
    assert [c["verdict"] for c in claims[1:]] == ["does not hold (0 of 5)",
                                                  "does not hold (0 of 1)",
                                                  "does not hold (0 of 1)"]
    assert "no line learned" in claims[2]["ours"]
    # The same result when its positive controls fail: every MuJoCo claim is not testable,
    # naming the failed control; the kinematic claim is judged as before.
    controls = [ControlTrial("size", "tables", "nominal", "recording", "small_box", 0.1,
                             {TRIAL_SETTINGS.test: outcome("slipped")})] * 5
    gated = cl.paper_claims(result, [], controls, tests=(TRIAL_SETTINGS.test,))
    assert gated[0] == claims[0]
    assert {c["verdict"] for c in gated[1:]} == {
        "not testable: positive controls failed (the recordings of small_box: 0 of 5 lifted "
        "(needs 90%))"}
    assert [c["ours"] for c in gated] == [c["ours"] for c in claims]
    assert pr.robustness_text([]).startswith("No final row")
    assert tb.markdown_rows([], empty="nothing") == "nothing"


def test_reproduce_refuses_zero_seeds(capsys):
    from replication.__main__ import main

    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--seeds", "0"])
    assert stop.value.code == 2
    assert "--seeds must be at least 1; got 0" in capsys.readouterr().err


def test_threshold_text_names_the_change_that_lifts_most():
    def row(scenario, threshold, factor, lifted, slope=None, tested=0):
        return {"scenario": scenario, "threshold": threshold, "factor": factor,
                "value": None if threshold == "nominal" else 0.1 * factor,
                "training_lifted": lifted, "n_training": 25, "median_effects_cm": "1.0; -",
                "slope_cm": slope, "r2": None if slope is None else 0.5,
                "testing_lifted": tested, "n_testing": 20}

    rows = [row("size", "nominal", 1.0, 6), row("size", "max_tilt", 1.5, 24, 13.9, 6),
            row("size", "max_slip", 0.5, 5), row("height", "nominal", 1.0, 4),
            row("height", "min_lift", 0.5, 4)]
    text = pr.threshold_text(rows)
    assert text.startswith("Box size: 6 of 25 training runs lift with the nominal thresholds; "
                           "the most with max_tilt x 1.5 (8.6 deg): 24 of 25")
    assert "slope is +13.9 cm with R^2 0.50, and 6 of 20 test runs lift." in text
    assert text.endswith("Box height: 4 of 25 training runs lift with the nominal thresholds, "
                         "and no threshold moved by x0.5 or x1.5 lifts more.")


def test_support_rows_summarise_the_lifted_trials_and_skip_the_others():
    from robot.support import GRAVITY, support
    from tests.robot.test_support import record

    def lifted(**kwargs):
        return replace(failure("lifted"), success=True, reason="lifted", record=record(**kwargs))

    weight = 0.15 * GRAVITY
    training = (SimpleNamespace(results={0.1: lifted(left=2.0, right=2.0),
                                         0.2: lifted(left=5.0, right=5.0, arm=0.3, arm_from=40),
                                         0.3: replace(failure("slipped"), record=record())}),
                SimpleNamespace(results={0.1: outcome("no contact")}))
    testing = (SimpleNamespace(trial=lifted(left=1.0, right=1.0)),)
    result = SimpleNamespace(scenario=SCENARIOS["size"], training=training, testing=testing)
    variant = replace(failure("lifted"), success=True, reason="lifted")
    robust = [RobustnessTrial("nominal", 2, 1, 0, 0.07, variant, support(record(), 1.0)),
              RobustnessTrial("mass x 2", 2, 1, 0, 0.07, variant,
                              support(record(left=0.5, right=0.5, arm=1.0), 1.0)),
              RobustnessTrial("friction x 0.5", 2, 1, 0, 0.07, outcome("slipped"))]
    rows = {r["trials"]: r for r in tb.support_rows(result, robust)}
    assert rows["training"]["lifted"] == 2
    assert rows["training"]["palm_capacity_min"] == round(4.0 / weight, 2)
    assert rows["training"]["palm_capacity_median"] == round(7.0 / weight, 2)
    assert rows["training"]["arm_or_body_contact"] == 1
    assert rows["training"]["arm_or_body_force_max"] == round(0.3 / weight, 3)
    assert rows["testing"]["lifted"] == 1 and rows["testing"]["arm_or_body_contact"] == 0
    # the nominal physics' trials are training and testing trials already: not counted twice
    assert rows["physics variants"]["lifted"] == 1
    assert rows["physics variants"]["palm_capacity_min"] == round(1.0 / weight, 2)
    assert rows["physics variants"]["arm_or_body_force_max"] == round(1.0 / weight, 3)
    text = pr.support_text(list(rows.values()))
    assert "all 4 lifted trials (2 training, 1 testing, 1 physics variants)" in text
    assert f"{1.0 / weight:.1f} times" in text
    assert "in 2 of them" in text and f"{1.0 / weight:.2f} times its weight" in text
    none = tb.support_rows(SimpleNamespace(scenario=SCENARIOS["size"], training=(),
                                           testing=()))
    assert pr.support_text(none) == "No trial lifted a box."


def test_one_lifting_mixture_is_said_as_one_value_not_as_a_range():
    training = tuple(make_training_run(c2, 0, 0.15 if c2 == 1.0 else None, 0.1)
                     for c2 in (1.0, 0.8, 0.5, 0.2, 0.0))
    for run in training:
        run.results = {0.1: outcome("lifted" if run.effect else "knocked off")}
    result = SimpleNamespace(scenario=SCENARIOS["size"], seeds=(0,), training=training,
                             testing=(), effect=None)
    text = pr.training_text(result)
    assert "Only one mixture lifted a box; its median size is 15.0 cm (the paper's sizes " \
           "run from 25.0 to 43.0 cm)." in text
    assert " to 15.0" not in text and "only (" not in text
