"""The scene sensitivity's pure parts (no MuJoCo): stand tops set, skipped cells, rows,
counts and which cells the stand decides; the palm-arrival summary of a primary run."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from replication.huang import prose as pr
from replication.huang import scene_sensitivity as ss
from replication.huang import tables as tb
from replication.huang.scenarios import SCENARIOS, STAND_FRACTION, WIDTH_RANGE, ScenarioScene
from robot.grasp import failure
from tests.robot.test_palm_arrival import record


def outcome(reason):
    return replace(failure(reason), success=reason == "lifted")


@pytest.fixture
def scene():
    return ScenarioScene("size", 0.10, 0.07, None, np.array([-0.29, 0.0, 0.57]),
                         (0.075, STAND_FRACTION * WIDTH_RANGE[0]), WIDTH_RANGE)


def test_with_stand_top_changes_only_the_squeezing_width(scene):
    wide = ss.with_stand_top(scene, 0.10)
    assert wide.stand_top == (0.075, 0.10)
    assert wide.centre is scene.centre and wide.depth == scene.depth
    with pytest.raises(ValueError, match="positive width"):
        ss.with_stand_top(scene, 0.0)


def test_boxes_not_wider_than_the_top_are_not_tried(scene):
    wide = ss.with_stand_top(scene, 0.10)
    assert not ss.fits(wide, 0.10) and ss.fits(wide, 0.105)
    assert ss.fits(scene, WIDTH_RANGE[0])  # the rule's top is narrower than every box


def test_sensitivity_values_subsample_the_fine_grid(scene):
    values = ss.sensitivity_values(scene, 0.04)
    assert values[0] == pytest.approx(0.02) and values[1] == pytest.approx(0.06)
    assert values[-1] == pytest.approx(0.50)
    with pytest.raises(ValueError, match="multiple"):
        ss.sensitivity_values(scene, 0.012)


@pytest.fixture
def cells():
    """Rule top 1.5 cm and 10 cm, one coefficient, three widths."""
    rule = [(0.015, 0.5, 0.08, outcome("knocked off")), (0.015, 0.5, 0.16, outcome("slipped")),
            (0.015, 0.5, 0.20, outcome("lifted"))]
    wide = [(0.10, 0.5, 0.08, failure(ss.NOT_WIDER)), (0.10, 0.5, 0.16, outcome("lifted")),
            (0.10, 0.5, 0.20, outcome("hit the stand"))]
    return rule + wide


def test_sensitivity_rows_and_counts(cells):
    rows = tb.sensitivity_rows(cells, "size")
    assert list(rows[0]) == ["scenario", "stand_top_cm", "coefficient", "value_cm", "outcome",
                             "reason"]
    assert [r["outcome"] for r in rows] == ["not lifted", "not lifted", "lifted", "not tried",
                                            "lifted", "not lifted"]
    counts = tb.sensitivity_counts(cells, "size")
    assert [(c["stand_top_cm"], c["lifted"], c["tried"], c["not_tried"], c["hit_the_stand"])
            for c in counts] == [(1.5, 1, 3, 0, 0), (10.0, 1, 2, 1, 1)]


def test_scene_attribution_counts_what_the_stand_decides(cells):
    share = tb.scene_attribution(cells)
    # 8 cm is not tried with the 10 cm top; 16 cm lifts with 10 cm only, 20 cm with 1.5 only
    assert share == {"cells": 2, "every_top": 0, "some_tops": 2, "no_top": 0, "rescued": 1}
    text = pr.sensitivity_text(cells, "size")
    assert "1.5 cm stand top: 1 of 3 cells" in text and "with a 10.0 cm top: 1 of 2" in text
    assert "of the cells that fail with the rule's top, 1 lift with another" in text


def test_arrival_rows_summarise_the_failed_trials():
    def judged(reason, rec):
        return replace(outcome(reason), record=rec)

    results = {0.10: judged("knocked off", record(right_from=10, drift=0.003)),
               0.12: judged("knocked off", record(left_from=30, right_from=10, drift=0.002)),
               0.14: judged("slipped", record(left_from=12, right_from=14)),
               0.16: outcome("lifted")}
    result = SimpleNamespace(scenario=SCENARIOS["size"],
                             training=[SimpleNamespace(results=results)])
    rows = {r["reason"]: r for r in tb.arrival_rows(result)}
    assert rows["knocked off"]["failures"] == 2
    assert rows["knocked off"]["one_palm_only"] == 1 and rows["knocked off"]["both_palms"] == 1
    assert rows["knocked off"]["gap_over_0.5_s"] == 1  # 20 samples of 40 ms
    assert rows["knocked off"]["pushed_before_second_palm"] == 2
    assert rows["slipped"]["gap_under_0.1_s"] == 1 and rows["slipped"]["gap_median_s"] == 0.08
    assert "Of 3 failed training trials" in pr.arrival_text(list(rows.values()))


def test_scene_verdict_text_names_the_scene_s_failures(cells):
    arrivals = [{"reason": "slipped", "failures": 4, "both_palms": 4, "gap_under_0.1_s": 3,
                 "pushed_before_second_palm": 0},
                {"reason": "knocked off", "failures": 2, "both_palms": 1, "gap_under_0.1_s": 0,
                 "pushed_before_second_palm": 2}]
    text = pr.scene_verdict_text("size", cells, arrivals)
    assert "rule's 1.5 cm top: 1; with the best other top (10.0 cm): 1" in text
    assert "Of the rule's failed cells, 1 lift with another top" in text
    assert "0 of the 2 cells tried with every top fail" in text
    assert "Of the primary run's 6 failed training trials, 2 had the box pushed" in text
    assert "slipped (4), had both palms on the box in 4, within 0.1 s of each other in 3" in text


def test_the_sensitivity_figure_has_one_map_per_stand_top(cells):
    import matplotlib

    matplotlib.use("Agg")
    from replication.huang.learning_figures import scene_sensitivity_figure

    result = SimpleNamespace(scenario=SCENARIOS["size"], effect=None, seeds=(0,))
    fig = scene_sensitivity_figure(cells, result, {0.5: 0.15})
    axes = fig.axes
    assert [ax.get_title() for ax in axes] == ["stand top 1.5 cm (rule): 1 lifted",
                                               "stand top 10.0 cm: 1 lifted"]
    assert [len(ax.patches) for ax in axes] == [3, 2]  # the untried cell is left blank
    assert "lifted" in [t.get_text() for t in axes[-1].get_legend().get_texts()]
