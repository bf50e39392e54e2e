"""Positive controls (replication.huang.controls): the gate's rule, a scene broken on purpose."""

from dataclasses import replace

import numpy as np
import pytest

import replication.huang.controls as ctl
from replication.huang.scenarios import SCENARIOS, TRIAL_SETTINGS
from robot.grasp import TESTS, failure, trial

TEST = TRIAL_SETTINGS.test


def trials(lifted, n, control="recording", primitive="small_box", scene="tables"):
    ok = replace(failure("lifted"), success=True)
    return [ctl.ControlTrial("size", scene, "nominal", control, primitive, 0.1,
                             dict.fromkeys(TESTS, ok if k < lifted else failure("slipped")))
            for k in range(n)]


def test_the_gate_needs_ninety_percent_of_each_control():
    assert ctl.gate(trials(9, 10)) == []
    assert ctl.gate(trials(8, 10)) == ["the recordings of small_box: 8 of 10 lifted (needs 90%)"]
    # Each control and primitive on its own: a perfect scripted grasp does not carry them.
    mixed = trials(10, 10, "scripted", "scripted") + trials(4, 5)
    assert ctl.gate(mixed) == ["the recordings of small_box: 4 of 5 lifted (needs 90%)"]
    assert "is not calibrated" in ctl.gate_text(mixed)
    assert "pass in the tables' scene" in ctl.gate_text(trials(5, 5))


def test_a_scene_without_control_trials_is_an_error_not_a_pass():
    with pytest.raises(ValueError, match="no control trials in scene 'replay'"):
        ctl.gate(trials(5, 5), "replay")


def test_the_first_passing_rule_follows_the_stated_order():
    both = trials(3, 5) + trials(5, 5, scene="replay + squeeze") + trials(5, 5, scene="replay")
    assert ctl.first_passing(both, TEST) == "replay"
    assert ctl.first_passing(trials(3, 5), TEST) is None


def test_the_scene_rules_are_stated_in_order_with_the_tables_first():
    assert [r.name for r in ctl.SCENE_RULES][0] == "tables"
    assert len({r.name for r in ctl.SCENE_RULES}) == len(ctl.SCENE_RULES)
    with pytest.raises(ValueError, match="unknown scene rule 'best'"):
        ctl.get_rule("best")
    with pytest.raises(ValueError, match=r"dims must be one of \('demonstrated', 'scaled'\); "
                                         r"got 'human'"):
        ctl.SceneRule("x", dims="human")
    with pytest.raises(ValueError, match="squeeze must be True or False; got 'yes'"):
        ctl.SceneRule("x", squeeze="yes")


def test_the_replay_scene_follows_its_rule():
    scenario = SCENARIOS["height"]
    literal, squeezed = (ctl.replay_scene(scenario, ctl.get_rule(name))
                         for name in ("replay", "replay + squeeze"))
    # Demonstrated boxes (15 x 20 x 10 cm for both primitives), not scaled.
    assert (literal.depth, literal.height) == pytest.approx((0.15, 0.10))
    assert squeezed.width == pytest.approx(literal.width + ctl.squeeze_allowance(scenario))
    assert ctl.squeeze_allowance(scenario) == pytest.approx(0.02)
    assert literal.centre[1] == 0.0 and literal.stand_top[1] < literal.width


def broken_scene_trials(monkeypatch, rule_name="replay + squeeze, scaled box"):
    """The size scenario's big_box recordings and 2 scripted grasps, simulated with the box
    8 cm above where the replayed palms meet (the scene broken on purpose)."""
    scenario = SCENARIOS["size"]
    rule = ctl.get_rule(rule_name)
    honest = ctl.scene_of

    def lowered(scenario, rule):
        scene = honest(scenario, rule)
        return replace(scene, centre=scene.centre + np.array([0.0, 0.0, 0.08]))

    with monkeypatch.context() as patch:
        patch.setattr(ctl, "scene_of", lowered)
        patch.setattr(ctl, "N_SCRIPTED", 2)
        jobs = [j for j in ctl.control_jobs(scenario, rule, TRIAL_SETTINGS.physics)
                if j[1] in ("big_box", "scripted")]
    results = [trial(*job) for *_, job in jobs]
    return [ctl.ControlTrial("size", rule.name, "nominal", control, primitive, value,
                             {TEST: result})
            for (control, primitive, value, _), result in zip(jobs, results, strict=True)]


def test_a_scene_broken_on_purpose_fails_its_controls(monkeypatch):
    # The box 8 cm above where the replayed palms meet: the recordings close below it and
    # the gate names them; the scripted grasp, which goes to wherever the box is, lifts.
    broken = broken_scene_trials(monkeypatch)
    failed = ctl.gate(broken, broken[0].scene, "nominal", TEST)
    assert failed == ["the recordings of big_box: 0 of 5 lifted (needs 90%)"]


def test_reproduce_refuses_the_tables_of_a_broken_scene_and_writes_nothing(monkeypatch,
                                                                          tmp_path):
    # The broken scene made the tables' scene: reproduce names the failing control before
    # any table is computed (result_tables would fail the test if it were called).
    from replication.__main__ import main
    from replication.huang import reproduce as rp

    broken = [replace(t, scene="tables") for t in broken_scene_trials(monkeypatch)]
    monkeypatch.setattr(rp, "controls", lambda name: broken if name == "size" else trials(5, 5))
    monkeypatch.setattr(rp, "result_tables", lambda *a, **k: pytest.fail("tables computed"))
    with pytest.raises(ctl.ControlsFailed, match=r"size scenario: the recordings of big_box: "
                                                 r"0 of 5 lifted \(needs 90%\)") as refused:
        rp.reproduce(tmp_path / "out", renders=False)
    assert list(refused.value.failures) == ["size"]
    with pytest.raises(SystemExit, match="error: the positive controls fail"):
        main(["reproduce", "--out", str(tmp_path / "out"), "--no-renders"])
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_past_the_gate_reproduce_writes_the_tables_and_says_how(monkeypatch, tmp_path):
    from replication.huang import reproduce as rp

    monkeypatch.setattr(rp, "result_tables", lambda seeds: {"table1.csv": [{"a": 1}]})
    monkeypatch.setattr(rp, "result_figures", lambda seeds, renders: {})
    monkeypatch.setattr(rp, "controls", lambda name: trials(5, 5))
    written = rp.reproduce(tmp_path, renders=False)
    assert sorted(p.name for p in written) == ["gate.txt", "table1.csv"]
    assert "- size: passes" in (tmp_path / "gate.txt").read_text()
    assert "computed anyway" not in (tmp_path / "gate.txt").read_text()
    monkeypatch.setattr(rp, "controls", lambda name: trials(2, 5))
    rp.reproduce(tmp_path, renders=False, ungated=True)
    report = (tmp_path / "gate.txt").read_text()
    assert "- size: fails: the recordings of small_box: 2 of 5 lifted" in report
    assert "computed anyway (--ungated)" in report


def test_a_failing_gate_folds_a_table_away_and_names_the_controls():
    table = "| a |\n|---|\n| 1 |"
    assert ctl.gated(trials(5, 5), "Table I", table) == table
    folded = ctl.gated(trials(3, 5), "Table I", table)
    assert folded.startswith("The positive controls fail in this scene (the recordings of "
                             "small_box: 3 of 5 lifted (needs 90%))")
    assert "```{dropdown} Table I, computed anyway" in folded and table in folded


def test_a_scripted_control_out_of_reach_names_itself(monkeypatch):
    honest = ctl.scene_of
    monkeypatch.setattr(ctl, "scene_of", lambda scenario, rule: replace(
        honest(scenario, rule), centre=honest(scenario, rule).centre + [-0.5, 0.0, 0.0]))
    with pytest.raises(ValueError, match=r"size scenario, scene 'tables': the scripted control "
                                         r"at 0\.\d+ m cannot be built: palm targets"):
        ctl.control_jobs(SCENARIOS["size"], ctl.get_rule("tables"), TRIAL_SETTINGS.physics)


def test_the_texts_say_what_passes_and_where():
    size = trials(5, 5) + trials(2, 5, scene="replay")
    text = ctl.controls_text({"size": size})
    assert text.startswith("Size scenario: in the tables' scene the controls pass under")
    assert ("2 of 4 combinations of scene, physics and test pass every control: tables / "
            "nominal / restated, tables / nominal / absolute tilt") in text


def test_the_factors_paragraph_names_the_passing_scene_only_when_one_passes():
    from replication.huang.prose import factors_text

    lift = [{"source": "paper", "lift_ratio": 0.3}, {"source": "paper", "lift_ratio": 0.5},
            {"source": "recordings"}]

    def both_tests(lifted, n, scene):
        rows = trials(lifted, n, scene=scene)
        return rows + [replace(t, physics="compliant wrists") for t in rows]

    failing = both_tests(3, 5, "tables")
    assert "No candidate scene passes every control" in factors_text({"size": failing}, lift)
    passing = failing + both_tests(5, 5, "replay")
    text = factors_text({"size": passing}, lift)
    assert "Every control passes in size: replay" in text
    assert "30% to 50% of their recordings' median" in text
