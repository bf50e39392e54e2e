"""robot.support: known answers on synthetic records, and the friction cone on a real lift."""

import numpy as np
import pytest

from robot.grasp import FORCE_PAIRS, Box, Stand, TrialRecord, TrialSettings, run_trial
from robot.icub import load_icub
from robot.scripted import scripted_grasp
from robot.support import GRAVITY, support

COLUMN = {pair[1]: FORCE_PAIRS.index(pair) for pair in FORCE_PAIRS if pair[0] == "box"}


def record(left=3.0, right=3.0, arm=0.0, arm_from=0, stopped=None, n=50, dt=0.04,
           box=None):
    """n samples 40 ms apart; the palms press ``left`` / ``right`` N from sample 10 on, the
    left forearm ``arm`` N from ``arm_from`` on; before sample 10 the palms press 100 N
    (outside any final hold shorter than 1.5 s)."""
    force = np.zeros((n, len(FORCE_PAIRS)))
    force[:, COLUMN["left hand"]], force[:, COLUMN["right hand"]] = 100.0, 100.0
    force[10:, COLUMN["left hand"]], force[10:, COLUMN["right hand"]] = left, right
    force[arm_from:, COLUMN["left arm"]] = arm
    start = np.array([-0.29, 0.0, 0.57])
    return TrialRecord(start=start, box=box or Box(), stand=Stand(), trajectory_end=0.5,
                       planned_end=2.0, stopped=stopped, penetrates=False, violations=(),
                       times=np.arange(n) * dt, box_position=np.tile(start, (n, 1)),
                       box_rotation=np.tile(np.eye(3), (n, 1, 1)), palms=np.zeros((n, 2, 3)),
                       palm_rotation=np.tile(np.eye(3), (n, 2, 1, 1)),
                       force=force)


def test_palm_capacity_is_the_weakest_squeeze_in_the_hold_over_the_weight():
    box = Box(mass=0.2, friction=0.8)
    held = support(record(left=2.0, right=4.0, box=box), min_hold=1.0)
    # the hold is the samples after t = 1.96 - 1.0 s (judge's rule): indices 25..49
    assert held.samples == 25
    assert held.palm_capacity == pytest.approx(0.8 * 6.0 / (0.2 * GRAVITY), rel=1e-12)
    assert held.arm_force == 0.0 and held.arm_contact == 0.0


def test_an_arm_under_the_box_shows_as_force_over_the_weight_and_share_of_samples():
    held = support(record(arm=0.735, arm_from=40), min_hold=1.0)
    assert held.arm_force == pytest.approx(0.735 / (0.15 * GRAVITY), rel=1e-12)
    assert held.arm_contact == pytest.approx(10 / 25)


def test_a_stopped_trial_has_no_hold():
    held = support(record(stopped="box on the floor"), min_hold=1.0)
    assert held.samples == 0 and np.isnan(held.palm_capacity) and np.isnan(held.arm_force)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), True, "1"])
def test_bad_min_hold_is_named(bad):
    with pytest.raises(ValueError, match="min_hold"):
        support(record(), bad)


def test_a_box_lifted_by_the_palms_alone_needs_at_least_its_weight_in_palm_friction():
    """MuJoCo's friction cone bounds each contact's tangential force by mu times its normal
    force: a box held up by the palms alone needs mu (N_left + N_right) >= m g."""
    centre = np.array([-0.28, 0.0, 0.65])
    settings = TrialSettings()
    result = run_trial(*scripted_grasp(load_icub(), 0.16, centre), Box.of_width(0.16), centre,
                       stand=Stand(tuple(centre[:2])), settings=settings)
    assert result.success
    held = support(result.record, settings.min_hold)
    assert held.samples == round(settings.min_hold / (settings.physics.timestep
                                                      * settings.record_every))
    assert held.arm_contact == 0.0
    assert held.palm_capacity >= 1.0


def test_gravity_is_the_scenes_own():
    from robot.grasp import scene_for

    np.testing.assert_array_equal(scene_for().model.opt.gravity, [0.0, 0.0, -GRAVITY])
