"""The experiment glue: seeds, the scene rule, the success set, the statistic, the line, targets."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from mimesis import LeftToRightHMM, generate
from replication.huang import experiment as ex
from replication.huang import robustness as rb
from replication.huang import scenarios as sc
from robot.grasp import failure
from robot.icub import load_icub


def _model(offset):
    """Four states that close the palms: both shoulder rolls fall by 20 degrees."""
    closing = np.deg2rad([0.0, -20.0, 0.0, 0.0] * 2)
    means = np.linspace(0.0, 1.0, 4)[:, None] * closing + offset
    return LeftToRightHMM.from_parameters(means, np.full((4, 8), 1e-4), np.full(4, 0.8))


@pytest.fixture(scope="module")
def models():
    return {"a": _model(np.deg2rad([-40.0, 20.0, 0.0, 40.0] * 2)),
            "b": _model(np.deg2rad([-50.0, 30.0, 5.0, 50.0] * 2))}


@pytest.fixture(scope="module")
def body():
    return load_icub()


@pytest.fixture(scope="module")
def scenes(body):
    return {name: sc.scenario_scene(s, body) for name, s in sc.SCENARIOS.items()}


def test_pure_mixture_is_the_first_model_and_seeded(models, body):
    motion = ex.generate_motion(models, ("a", "b"), (1.0, 0.0), body, seed=3)
    np.testing.assert_array_equal(motion.trajectory, generate(models["a"], sc.N_SAMPLES, 3))
    np.testing.assert_allclose(np.diff(motion.times), 1.0 / ex.SAMPLE_RATE_HZ)
    again = ex.generate_motion(models, ("a", "b"), (1.0, 0.0), body, seed=3)
    np.testing.assert_array_equal(motion.trajectory, again.trajectory)
    assert motion.seed == 3 and motion.violations == ()


def test_seeds_change_the_generated_motion(models, body):
    motions = [ex.generate_motion(models, ("a", "b"), (0.5, 0.5), body, seed=s)
               for s in sc.GENERATION_SEEDS]
    assert len(sc.GENERATION_SEEDS) >= 5
    for i, first in enumerate(motions):
        for second in motions[i + 1:]:
            assert (first.trajectory.shape != second.trajectory.shape
                    or not np.allclose(first.trajectory, second.trajectory))


def test_rounded_coefficients_give_the_same_motion(models, body):
    # 1 - 0.8 is 0.19999999999999996: the map's cell and the training row are one motion.
    one = ex.generate_motion(models, ("a", "b"), (1 - 0.8, 0.8), body, seed=0)
    two = ex.generate_motion(models, ("a", "b"), (0.2, 0.8), body, seed=0)
    np.testing.assert_array_equal(one.trajectory, two.trajectory)


def test_limit_excursions_are_kept_not_clipped(models, body):
    # Extrapolating to 4 a - 3 b puts the first state's shoulder rolls at 4 * 20 - 3 * 30 =
    # -10 deg, below their lower limit of 0.
    with pytest.warns(UserWarning, match="negative"):
        motion = ex.generate_motion(models, ("a", "b"), (4.0, -3.0), body, seed=0)
    assert {"l_shoulder_roll", "r_shoulder_roll"} <= {v.joint for v in motion.violations}
    assert motion.trajectory[:, 1].min() < np.deg2rad(-5.0)


def test_the_scene_does_not_depend_on_the_motion(models, body, scenes):
    one = ex.generate_motion(models, ("a", "b"), (1.0, 0.0), body, seed=0)
    two = ex.generate_motion(models, ("a", "b"), (0.0, 1.0), body, seed=4)
    for scene in scenes.values():
        value = scene.values[len(scene.values) // 2]
        first, second = ex.trial_job(scene, one, value), ex.trial_job(scene, two, value)
        assert first[2] == second[2]  # the same box
        np.testing.assert_array_equal(first[3], second[3])  # at the same place
        assert first[4] == second[4] and first[5] == second[5]  # same stand and physics
        assert not np.array_equal(first[0][:10], second[0][:10])  # only the motion differs


def test_the_scene_rule(scenes):
    size, height = scenes["size"], scenes["height"]
    # One box centre for every width; one distance and one width for every height.
    for value in size.values[[0, -1]]:
        box, centre = size.placement(value)
        assert box.width == pytest.approx(value)
        np.testing.assert_array_equal(centre, size.centre)
    for value in height.values[[0, -1]]:
        box, centre = height.placement(value)
        assert box.width == height.width and centre[2] == pytest.approx(value)
        np.testing.assert_array_equal(centre[:2], height.centre[:2])
    # The stand's top is narrower than every box it carries, in the squeezing direction.
    assert size.stand_top[1] < size.values.min()
    assert height.stand_top[1] < height.width
    # The boxes are the demonstrated ones scaled to the iCub: smaller than the human's.
    scale = sc.body_scale()
    assert 0.4 < scale < 0.7
    assert height.width == pytest.approx(0.20 * scale)  # both height boxes are 20 cm wide
    assert size.depth == pytest.approx((0.15 + 0.20) / 2 * scale)
    assert size.centre[1] == height.centre[1] == 0.0


def _result(success):
    return replace(failure("lifted" if success else "no contact"), success=success)


def test_training_runs_every_seed_in_one_scene_and_takes_the_widest_run(models, body, scenes):
    scenario = sc.Scenario("test", ("a", "b"), "size", (1, 2))
    scene = scenes["size"]
    jobs = []

    def runner(batch, desc=""):  # a synthetic motion: lifts 6.0-8.5 cm and 15.0-22.0 cm
        jobs.extend(batch)
        return [_result(0.06 - 1e-9 <= j[2].width <= 0.085 + 1e-9
                        or 0.15 - 1e-9 <= j[2].width <= 0.22 + 1e-9) for j in batch]

    runs = ex.run_training(scenario, scene, models, body, seeds=(0, 1), runner=runner)
    assert len(runs) == 2 * len(sc.TRAINING_COEFFICIENTS)
    assert [r.motion.seed for r in runs] == [0] * 5 + [1] * 5
    assert not np.array_equal(runs[0].motion.trajectory, runs[5].motion.trajectory)
    for run in runs:
        assert run.runs == ((0.06, 0.085), (0.15, 0.22))
        assert run.effect == pytest.approx(0.185)  # the wider run's centre
        assert run.trials == len(run.results) < run.blind_trials == len(scene.values)
    # Every trial in the scenario's one scene: one box centre, one stand.
    assert {tuple(j[3]) for j in jobs} == {tuple(scene.centre)}
    assert {j[4] for j in jobs} == {scene.stand(scene.centre)}


def test_effect_is_the_centre_of_the_widest_run():
    assert ex.effect_of([], 0.1) is None
    assert ex.effect_of([(0.05, 0.06), (0.10, 0.20)], 0.05) == pytest.approx(0.15)
    # A tie goes to the run nearest the FK estimate.
    assert ex.effect_of([(0.05, 0.07), (0.10, 0.12)], 0.10) == pytest.approx(0.11)
    assert ex.effect_of([(0.05, 0.07), (0.10, 0.12)], 0.05) == pytest.approx(0.06)


@pytest.mark.parametrize(("pattern", "runs"), [
    ("0011100", [(2, 4)]),
    ("0110110", [(1, 2), (4, 5)]),
    ("1000001", [(0, 0), (6, 6)]),
    ("0000000", []),
    ("1111111", [(0, 6)]),
])
def test_success_runs_are_the_maximal_blocks_of_successes(pattern, runs):
    values = np.arange(len(pattern)) * 0.5
    found = ex.success_runs(values, [c == "1" for c in pattern])
    assert found == [(lo * 0.5, hi * 0.5) for lo, hi in runs]


def _run(c2, effect, seed=0):
    return SimpleNamespace(motion=SimpleNamespace(coefficients=np.array([1 - c2, c2]), seed=seed),
                           effect=effect)


def test_effect_line_is_fitted_to_every_seed_and_skips_nothing_lifted():
    runs = [_run(0.0, 0.05, 0), _run(0.0, 0.07, 1), _run(0.5, None, 0), _run(0.5, 0.11, 1),
            _run(1.0, 0.15, 0), _run(1.0, 0.17, 1)]
    effect = ex.fit_effect(runs)
    assert len(effect.loo_predictions_) == 5
    slope, intercept = np.polyfit([0, 0, 0.5, 1, 1], [0.05, 0.07, 0.11, 0.15, 0.17], 1)
    assert effect.coef_ == pytest.approx(slope) and effect.intercept_ == pytest.approx(intercept)
    with pytest.raises(ValueError, match="only 2 of 3 training motions"):
        ex.fit_effect([_run(0.0, 0.05), _run(0.5, None), _run(1.0, 0.1)])


def test_trained_range_is_that_of_the_medians():
    runs = [_run(0.0, 0.05), _run(0.0, 0.07), _run(0.0, 0.30), _run(1.0, 0.15), _run(1.0, None)]
    assert ex.trained_range(runs) == pytest.approx((0.07, 0.15))
    assert ex.effects_by_mixture(runs) == {0.0: [0.05, 0.07, 0.30], 1.0: [0.15]}


def test_paper_targets_keep_their_relative_position():
    targets, paper = ex.mapped_targets(sc.SCENARIOS["size"], (0.05, 0.20))
    np.testing.assert_allclose(paper, [0.27, 0.30, 0.36, 0.40])
    # Table I spans 25-43 cm: 27 cm sits 2/18 of the way up, so at 5 + 15 * 2/18 cm here.
    np.testing.assert_allclose(targets, 0.05 + 0.15 * (paper - 0.25) / 0.18)


def test_variants_change_only_what_they_name(scenes, models, body):
    motion = ex.generate_motion(models, ("a", "b"), (0.5, 0.5), body, seed=0)
    job = ex.trial_job(scenes["size"], motion, 0.1)
    by_name = {v.name: v for v in rb.VARIANTS}
    heavy = rb.variant_job(job, by_name["box mass x2"])
    assert heavy[2].mass == 2 * job[2].mass and heavy[5] == job[5]
    assert heavy[2].friction == job[2].friction and heavy[4] == job[4]
    loose = rb.variant_job(job, by_name["noslip 0"])
    assert loose[5].physics.noslip_iterations == 0 and loose[2] == job[2]
    assert replace(loose[5].physics, noslip_iterations=job[5].physics.noslip_iterations) == (
        job[5].physics)
    servo = rb.variant_job(job, by_name["non-arm joints as servos"])
    assert servo[5].physics.held_joints == "servo"


def test_unknown_scenario_is_named():
    with pytest.raises(ValueError, match="unknown scenario 'width'"):
        sc.get_scenario("width")

