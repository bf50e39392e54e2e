import re
from types import SimpleNamespace

import numpy as np
import pytest

from mimesis import LeftToRightHMM, interpolate
from replication.beyond import four_way, instructions


def _models(seed=0, n_states=4, dims=3):
    rng = np.random.default_rng(seed)
    return [LeftToRightHMM.from_parameters(rng.normal(size=(n_states, dims)),
                                           rng.uniform(0.01, 0.1, size=(n_states, dims)),
                                           rng.uniform(0.5, 0.95, size=n_states))
            for _ in four_way.CORNERS]


def test_four_way_mixture_with_one_coefficient_1_is_that_primitive():
    models = _models()
    for k, corner in enumerate(four_way.FAMILY.vertices):
        c = four_way.FAMILY.coefficients(corner[None])[0]
        np.testing.assert_array_equal(c, np.eye(4)[k])
        mixed = interpolate(models, c)
        np.testing.assert_allclose(mixed.means_, models[k].means_, atol=1e-12)
        np.testing.assert_allclose(mixed.variances_, models[k].variances_, atol=1e-12)
        np.testing.assert_allclose(mixed.self_transition_, models[k].self_transition_,
                                   atol=1e-12)


def test_the_papers_segments_are_edges_of_the_square():
    u = np.linspace(0, 1, 5)
    bottom = four_way.FAMILY.coefficients(np.column_stack([u, np.zeros(5)]))
    top = four_way.FAMILY.coefficients(np.column_stack([u, np.ones(5)]))
    small, big, high, low = (four_way.CORNERS.index(n) for n in
                             ("small_box", "big_box", "high_box", "low_box"))
    np.testing.assert_allclose(bottom[:, big], u)
    np.testing.assert_allclose(bottom[:, small], 1 - u)
    np.testing.assert_allclose(top[:, high], u)
    np.testing.assert_allclose(top[:, low], 1 - u)


def _rows(effect_of):
    rows = []
    for t in four_way.training_parameters():
        c = four_way.FAMILY.coefficients(t[None])[0]
        width, height = effect_of(t)
        rows.append(four_way.GridRow(t, SimpleNamespace(coefficients=c), None, {}, width, {},
                                     height))
    return rows


# The linear and GP fits predict some training effects a little outside the observed
# range, so the inverse says it extrapolates: true, and not what this test is about.
@pytest.mark.filterwarnings("ignore:effect .* outside the trained range:UserWarning")
@pytest.mark.parametrize("regressor", ["linear", "quadratic", "gp"])
def test_two_output_inverse_round_trips_on_its_training_points(regressor):
    rows = _rows(lambda t: (0.07 + 0.13 * t[0] + 0.02 * t[0] * t[1], 0.6 + 0.2 * t[1]))
    effect = four_way.fit(rows, regressor)
    c = np.array([r.motion.coefficients for r in rows])
    back = effect.inverse(effect.predict(c))
    np.testing.assert_allclose(back, c, atol=1e-4)


def test_regressors_without_enough_lifted_mixtures_are_left_out(monkeypatch):
    # Which regressors are fitted, not the fits (each GP fit refits it once per point):
    # fit stands in as (its name, the lifted rows it was given).
    monkeypatch.setattr(four_way, "fit", lambda rows, name: (
        name, sum(r.effect is not None for r in rows)))
    rows = _rows(lambda t: (0.07 + 0.13 * t[0], 0.6 + 0.2 * t[1]))
    n = len(rows)
    assert four_way.learn(rows) == {name: (name, n) for name in ("linear", "quadratic", "gp")}
    for k in (0, 1, 2, 3):
        rows[k] = four_way.GridRow(rows[k].parameters, rows[k].motion, None, {}, None, {}, None)
    assert set(four_way.learn(rows)) == {"linear", "gp"}  # 5 lifted: a quadratic needs 7
    assert four_way.learn(rows[:5]) == {}


def test_rows_that_held_nothing_are_left_out_and_untrained_boxes_sit_inside():
    rows = _rows(lambda t: (0.07 + 0.13 * t[0], 0.6 + 0.2 * t[1]))
    rows[4] = four_way.GridRow(rows[4].parameters, rows[4].motion, None, {}, rows[4].width, {},
                               None)
    effect = four_way.fit(rows)
    assert len(effect.loo_predictions_) == 8
    boxes = four_way.untrained_boxes(rows)
    assert boxes.shape == (9, 2)
    np.testing.assert_allclose(sorted(set(np.round(boxes[:, 0], 6))),
                               [0.07 + 0.13 * f for f in four_way.TEST_FRACTIONS])
    written = four_way.csv_rows(rows, ())
    assert [r["outcome"] for r in written].count("nothing lifted") == 1
    assert {"split", "c_small_box", "c_big_box", "c_high_box", "c_low_box", "width_cm",
            "height_cm", "outcome"} <= set(written[0])


@pytest.mark.parametrize("gap, said", [
    (0.15, "much higher"), (0.05, "not high enough, go higher to grasp"), (0.01, "a bit higher"),
    (-0.03, "a bit lower"), (-0.06, "too high, go lower"), (-0.2, "much lower"),
])
def test_the_scripted_person_names_the_step_nearest_the_gap(gap, said):
    assert instructions.person("height", gap) == said


def test_every_phrase_of_the_person_parses_to_its_direction():
    from mimesis.instruction import STEPS, parse
    for (effect, sign), phrases in instructions.PHRASES.items():
        for degree, text in phrases.items():
            parsed = parse(text)
            assert parsed.moves == {effect: sign} and parsed.step == STEPS[degree]


def test_the_instruct_command_refuses_a_bad_instruction_before_computing(capsys):
    from replication.__main__ import main
    with pytest.raises(SystemExit, match=r"error: 'jump higher': unknown word 'jump'"):
        main(["instruct", "jump higher"])
    with pytest.raises(SystemExit) as stop:  # a usage error
        main(["instruct"])
    assert stop.value.code == 2
    assert "instruct: error: give an instruction in quotes, or --write" in capsys.readouterr().err


def test_the_instruct_command_suggests_the_fk_model_only_when_the_model_is_missing(monkeypatch):
    from replication.__main__ import main

    def missing(*args):
        raise instructions.NoEffectModelError("too few height training mixtures lifted a box")

    def bad_start(*args):
        raise ValueError("coefficient row 0 [0.5, 0.7] sums to 1.2, not 1")

    monkeypatch.setattr(instructions, "instruct_once", missing)
    with pytest.raises(SystemExit, match=r"lifted a box \(try --effect-model fk\)$"):
        main(["instruct", "go higher"])
    monkeypatch.setattr(instructions, "instruct_once", bad_start)
    with pytest.raises(SystemExit, match=r"^error: coefficient row 0 .* not 1$"):
        main(["instruct", "go higher", "--from", "0.5", "0.7"])


def test_the_four_way_scene_tests_widths_at_a_height_and_heights_with_a_width():
    scene = four_way.FourWayScene(depth=0.1, height=0.08, x=-0.3)
    box, centre = scene.width_scene(0.7).placement(0.12)
    assert box.size == (0.1, 0.12, 0.08)
    np.testing.assert_allclose(centre, [-0.3, 0.0, 0.7])
    box, centre = scene.height_scene(0.09).placement(0.85)
    assert box.size == (0.1, 0.09, 0.08)
    np.testing.assert_allclose(centre, [-0.3, 0.0, 0.85])
    assert min(scene.height_scene(0.09).stand_top) < 0.09


def test_the_csv_columns_are_those_the_rows_have():
    from replication.beyond.instructions import COLUMNS
    rows = _rows(lambda t: (0.07 + 0.13 * t[0], 0.6 + 0.2 * t[1]))
    assert tuple(four_way.csv_rows(rows, ())[0]) == COLUMNS["four_way.csv"]
    c = np.array([0.25, 0.75])
    attempt = instructions.Attempt("height", 1, "start", c, 0.7, None, None, 0.1,
                                   SimpleNamespace(reason="slipped", lift=0.0))
    session = instructions.Session("height", "fk", "nominal", None, None, 0.9, (attempt,))
    row, = instructions.csv_rows({("height", "fk", "nominal"): session})
    assert tuple(row) == COLUMNS["instructions.csv"]
    assert (row["effect_model"], row["success_test"], row["c_low_box"]) == ("fk", "nominal", 0.75)
    lifted = SimpleNamespace(success=True)
    failed = SimpleNamespace(success=False)
    row, = instructions.csv_rows({"a": session}, {"a": (("x", lifted), ("y", failed))})
    assert row["variants_lifted"] == "1 of 2"
    idle = instructions.Session("height", "confirmed", "nominal", None, None, None, (),
                                "too few height training mixtures lifted a box")
    row, = instructions.csv_rows({"idle": idle})
    assert tuple(row) == COLUMNS["instructions.csv"]
    assert (row["attempt"], row["outcome"], row["c_low_box"]) == (0, "not started", "")
    assert row["note"] == idle.note


def _training(heights, effects):
    """Stand-in training runs of the height scenario: (c_high, c_low) mixtures, their FK
    grasp heights and confirmed effects (None: lifted nothing)."""
    return [SimpleNamespace(motion=SimpleNamespace(coefficients=np.array([1 - c2, c2])),
                            estimate=SimpleNamespace(box_height=h, box_size=0.1), effect=e)
            for c2, h, e in zip(np.linspace(0, 1, len(heights)), heights, effects, strict=True)]


def test_the_fk_effect_model_is_the_line_through_every_motion_s_estimate():
    scenario = SimpleNamespace(name="height", quantity="height",
                               primitives=("high_box", "low_box"))
    c2 = np.linspace(0, 1, 5)
    training = _training(0.95 - 0.30 * c2, [0.95, None, None, None, None])
    line = instructions.fk_effect(scenario, training)
    np.testing.assert_allclose(line.predict(np.column_stack([1 - c2, c2])), 0.95 - 0.30 * c2)
    models = {n: SimpleNamespace(durations_=np.full(3, 8.0)) for n in scenario.primitives}
    space = instructions.labelled_space(scenario, training, models, effect_model="fk")
    step = space.instruct("a bit lower", np.array([1.0, 0.0]))
    assert step.predicted_after[0] == pytest.approx(0.93)
    with pytest.raises(ValueError, match="too few height training mixtures lifted a box"):
        instructions.labelled_space(scenario, training, models)  # one lift: no confirmed line
    with pytest.raises(ValueError, match="effect_model must be one of .* got 'kinematic'"):
        instructions.labelled_space(scenario, training, models, effect_model="kinematic")


def test_a_session_under_another_success_test_is_judged_by_it(monkeypatch):
    settings = instructions.SUCCESS_TESTS["tilt x1.5"]
    assert settings.max_tilt == pytest.approx(1.5 * instructions.TRIAL_SETTINGS.max_tilt)
    judged = []

    def judge(record, with_settings):
        judged.append((record, with_settings))
        return SimpleNamespace(success=True, reason="lifted", lift=0.04)

    monkeypatch.setattr(instructions, "judge", judge)
    monkeypatch.setattr(instructions, "generate_motion",
                        lambda models, primitives, c, body, seed: SimpleNamespace(
                            coefficients=np.asarray(c), trajectory=None, times=None))
    monkeypatch.setattr(instructions, "estimate_grasp",
                        lambda body, q, t: SimpleNamespace(box_height=0.9, box_size=0.1))
    monkeypatch.setattr(instructions, "trial_job", lambda scene, motion, value: (motion, value))
    monkeypatch.setattr(instructions, "run_many", lambda jobs, desc: [SimpleNamespace(
        success=False, reason="tilted", lift=0.04, record="the record")])
    from mimesis import EffectModel, LabelledSpace

    c2 = np.linspace(0, 1, 5)
    line = EffectModel().fit(np.column_stack([1 - c2, c2]), 0.95 - 0.30 * c2)
    space = LabelledSpace(["high_box", "low_box"], {"high_box": "high", "low_box": "low"},
                          line, ["height"])
    scenario = SimpleNamespace(quantity="height", primitives=("high_box", "low_box"))
    for test, expected in ((settings, [("the record", settings)]),
                           (instructions.TRIAL_SETTINGS, [])):
        judged.clear()
        attempts = instructions.run_session("height", space, scenario, None, None, None, 0.90,
                                            "low_box", max_attempts=1, settings=test)
        assert judged == expected
        assert attempts[0].trial.reason == ("lifted" if expected else "tilted")


def test_the_closed_loop_lifts_a_box_on_a_robot_that_does_what_the_model_predicts(monkeypatch):
    # A stand-in robot: the hands close at the height the learned line predicts (the
    # stand-in motion's "trajectory" is its coefficients), and the box is lifted when they
    # close within 1 cm of its centre.
    from mimesis import EffectModel, LabelledSpace

    c2 = np.linspace(0, 1, 5)
    line = EffectModel().fit(np.column_stack([1 - c2, c2]), 0.95 - 0.30 * c2)
    space = LabelledSpace(["high_box", "low_box"], {"high_box": "high", "low_box": "low"}, line,
                          ["height"])

    def hands(c):
        return float(line.predict(np.asarray(c)[None])[0])

    monkeypatch.setattr(instructions, "generate_motion",
                        lambda models, primitives, c, body, seed: SimpleNamespace(
                            coefficients=np.asarray(c), trajectory=np.asarray(c), times=None))
    monkeypatch.setattr(instructions, "estimate_grasp",
                        lambda body, q, t: SimpleNamespace(box_height=hands(q), box_size=0.1))
    monkeypatch.setattr(instructions, "trial_job", lambda scene, motion, value: (motion, value))

    def run_many(jobs, desc):
        (motion, value), = jobs
        ok = abs(hands(motion.coefficients) - value) < 0.01
        return [SimpleNamespace(success=ok, reason="lifted" if ok else "no contact", lift=0.03)]

    monkeypatch.setattr(instructions, "run_many", run_many)
    scenario = SimpleNamespace(quantity="height", primitives=("high_box", "low_box"))
    attempts = instructions.run_session("height", space, scenario, None, None, None, 0.90,
                                        "low_box")
    # 0.65 m -> 25 cm short: much (10 cm) -> 15 cm: much -> 5 cm: plain (5 cm) -> at the box
    assert [a.instruction for a in attempts] == [
        "start", "much higher", "much higher", "not high enough, go higher to grasp"]
    assert [a.trial.success for a in attempts] == [False, False, False, True]
    np.testing.assert_allclose([a.gap for a in attempts], [0.25, 0.15, 0.05, 0.0], atol=1e-6)
    assert attempts[-1].coefficients[0] == pytest.approx(5 / 6)


def test_the_instruct_command_checks_its_output_folder_before_computing(tmp_path, capsys):
    from replication.__main__ import main
    blocker = tmp_path / "a file"
    blocker.write_text("")
    with pytest.raises(SystemExit) as stop:  # a usage error, as reproduce's --out
        main(["instruct", "--write", "--out", str(blocker)])
    assert stop.value.code == 2
    assert re.search(r"instruct: error: --out: results folder .* is not a folder",
                     capsys.readouterr().err)
