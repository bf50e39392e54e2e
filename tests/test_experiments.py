"""The experiment glue: mixtures, targets, the learned line, the paper's self-check, CSV."""

import csv
from types import SimpleNamespace

import numpy as np
import pytest

from mimesis import EffectModel, LeftToRightHMM, generate
from replication import experiments as ex
from replication.results import paper_self_check, write_csv
from robot.icub import load_icub


def _model(offset):
    means = np.linspace(0.0, 1.0, 4)[:, None] * np.ones(8) * 0.3 + offset
    return LeftToRightHMM.from_parameters(means, np.full((4, 8), 1e-4), np.full(4, 0.8))


@pytest.fixture(scope="module")
def models():
    return {"a": _model(np.deg2rad([-40.0, 20.0, 0.0, 40.0] * 2)),
            "b": _model(np.deg2rad([-50.0, 30.0, 5.0, 50.0] * 2))}


def test_pure_mixture_is_the_first_model_and_seeded(models):
    body = load_icub()
    motion = ex.generate_motion(models, ("a", "b"), (1.0, 0.0), body)
    np.testing.assert_array_equal(motion.trajectory,
                                  generate(models["a"], ex.N_SAMPLES, ex.GENERATION_SEED))
    np.testing.assert_allclose(np.diff(motion.times), 1.0 / ex.SAMPLE_RATE_HZ)
    again = ex.generate_motion(models, ("a", "b"), (1.0, 0.0), body)
    np.testing.assert_array_equal(motion.trajectory, again.trajectory)
    assert motion.violations == ()


def test_limit_excursions_are_kept_not_clipped(models):
    body = load_icub()
    # Extrapolating to 4 a - 3 b puts the first state's shoulder rolls at 4 * 20 - 3 * 30 =
    # -10 deg, below their lower limit of 0.
    with pytest.warns(UserWarning, match="negative"):
        motion = ex.generate_motion(models, ("a", "b"), (4.0, -3.0), body)
    assert {"l_shoulder_roll", "r_shoulder_roll"} <= {v.joint for v in motion.violations}
    assert motion.trajectory[:, 1].min() < np.deg2rad(-5.0)


def _row(c2, reported, quantity="size"):
    search = SimpleNamespace(reported=reported)
    return SimpleNamespace(motion=SimpleNamespace(coefficients=np.array([1 - c2, c2])),
                           size=search, height=search if quantity == "height" else None)


def test_effect_line_skips_rows_that_held_nothing():
    rows = [_row(0.0, 0.05), _row(0.2, None), _row(0.5, 0.10), _row(1.0, 0.15)]
    effect = ex.fit_effect(rows)
    assert effect.coef_ == pytest.approx(0.1)
    assert effect.intercept_ == pytest.approx(0.05)
    with pytest.raises(ValueError, match="only 2 of 4 training motions"):
        ex.fit_effect(rows[:3] + [_row(1.0, None)])


def test_measured_takes_the_height_search_for_heights():
    row = SimpleNamespace(size=SimpleNamespace(reported=0.08),
                          height=SimpleNamespace(reported=0.7))
    assert ex.measured(row) == 0.7
    assert ex.measured(SimpleNamespace(size=SimpleNamespace(reported=0.08), height=None)) == 0.08


def test_paper_targets_keep_their_relative_position():
    effect = EffectModel().fit([[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]], [0.05, 0.10, 0.20])
    targets, paper = ex.mapped_targets(ex.SCENARIOS["size"], effect)
    np.testing.assert_allclose(paper, [0.27, 0.30, 0.36, 0.40])
    # Table I spans 25-43 cm: 27 cm sits 2/18 of the way up, so at 5 + 15 * 2/18 cm here.
    np.testing.assert_allclose(targets, 0.05 + 0.15 * (paper - 0.25) / 0.18)


def test_paper_self_check_is_the_same_line_as_polyfit():
    slope, intercept = np.polyfit([1.0, 0.8, 0.5, 0.2, 0.0], [43, 39, 35, 28, 25], 1)
    for row in paper_self_check("size"):
        assert row["refit_c_big"] == pytest.approx((row["target_cm"] - intercept) / slope,
                                                   abs=5e-4)
        assert row["refit_c_small"] + row["refit_c_big"] == pytest.approx(1.0, abs=1e-3)
    rows = paper_self_check("size")
    assert [r["paper_sum"] for r in rows] == [1.0, 0.99, 1.0, 0.9]


def test_unknown_scenario_is_named():
    with pytest.raises(ValueError, match="unknown scenario 'width'"):
        ex.run_scenario("width")


def test_csv_round_trip(tmp_path):
    rows = [{"a": 1.5, "b": "x"}, {"a": 2.0, "b": "none"}]
    path = write_csv(tmp_path / "sub" / "t.csv", rows)
    with path.open() as stream:
        assert list(csv.DictReader(stream)) == [{"a": "1.5", "b": "x"}, {"a": "2.0", "b": "none"}]
    with pytest.raises(ValueError, match="no rows"):
        write_csv(tmp_path / "empty.csv", [])
