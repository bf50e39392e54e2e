"""Grasp trials in contact simulation (robot.grasp)."""

import numpy as np
import pytest

from robot.estimate import estimate_grasp
from robot.grasp import Box, TrialSettings, run_trial
from robot.icub import load_icub
from robot.kinematics import JointLimitError
from robot.scene import Physics
from robot.scripted import scripted_grasp

CENTRE = np.array([-0.28, 0.0, 0.65])


@pytest.fixture(scope="module")
def body():
    return load_icub()


@pytest.fixture(scope="module")
def motion(body):
    return scripted_grasp(body, 0.16, CENTRE)


@pytest.fixture(scope="module")
def estimate(body, motion):
    return estimate_grasp(body, *motion)


@pytest.fixture(scope="module")
def lifted(motion, estimate):
    return run_trial(*motion, Box.of_width(estimate.box_size), estimate.box_centre)


def test_box_sized_by_the_fk_estimate_is_lifted(lifted):
    s = TrialSettings()
    assert lifted.success and lifted.reason == "lifted"
    assert lifted.lift >= s.min_lift
    assert lifted.slip <= s.max_slip and lifted.tilt <= s.max_tilt
    assert lifted.mean_force > 0 and lifted.max_force >= lifted.mean_force
    # Held, not resting: at the end both arms push and the box is above its start.
    assert (lifted.force[-1] > 0).all()
    assert lifted.box_position[-1, 2] - CENTRE[2] == pytest.approx(lifted.lift)


def test_much_wider_box_is_knocked_off(motion, estimate):
    result = run_trial(*motion, Box.of_width(estimate.box_size + 0.10), estimate.box_centre)
    assert not result.success and result.reason == "knocked off"
    assert result.lift < 0


def test_much_narrower_box_is_never_touched(motion, estimate):
    result = run_trial(*motion, Box.of_width(estimate.box_size - 0.06), estimate.box_centre)
    assert not result.success and result.reason == "no contact"
    assert result.max_force == 0 and abs(result.lift) < 1e-3


def test_same_trial_twice_gives_the_same_result(motion, estimate, lifted):
    again = run_trial(*motion, Box.of_width(estimate.box_size), estimate.box_centre)
    for name in ("success", "reason", "lift", "slip", "tilt", "max_force", "mean_force"):
        assert getattr(again, name) == getattr(lifted, name), name
    np.testing.assert_array_equal(again.box_position, lifted.box_position)
    np.testing.assert_array_equal(again.force, lifted.force)


def test_slippery_or_heavy_box_is_not_lifted(motion, estimate):
    slippery = run_trial(*motion, Box.of_width(estimate.box_size, friction=0.05),
                         estimate.box_centre)
    heavy = run_trial(*motion, Box.of_width(estimate.box_size, mass=5.0), estimate.box_centre)
    assert slippery.reason in ("slipped", "dropped")
    assert heavy.reason in ("slipped", "dropped")


def test_joint_beyond_its_limit_is_reported(body, motion, estimate):
    trajectory, times = motion
    bad = trajectory.copy()
    bad[100, 3] = body.upper[3] + np.deg2rad(5)  # l_elbow at frame 100
    with pytest.raises(JointLimitError) as err:
        run_trial(bad, times, Box.of_width(estimate.box_size), estimate.box_centre)
    (v,) = err.value.violations
    assert v.joint == "l_elbow" and v.time == times[100] and v.n_frames == 1
    assert v.amount == pytest.approx(np.deg2rad(5))
    assert "l_elbow exceeds its limit by 5.00 deg" in str(err.value)
    clipped = run_trial(bad, times, Box.of_width(estimate.box_size), estimate.box_centre,
                        settings=TrialSettings(clip=True))
    assert clipped.violations == (v,)


def test_unstable_simulation_is_a_failure_not_a_crash(motion, estimate, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    wild = TrialSettings(physics=Physics(timestep=0.05, kp=1e6, integrator="euler",
                                         noslip_iterations=0))
    result = run_trial(*motion, Box.of_width(estimate.box_size), estimate.box_centre,
                       settings=wild)
    assert not result.success and result.reason == "unstable"
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()  # MuJoCo's warning went to the trial


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"size": (0.12, 0.0, 0.1)}, "width must be positive metres; got 0.0"),
        ({"size": (0.12, 0.16, -0.1)}, "height must be positive metres; got -0.1"),
        ({"size": (0.12, 0.16)}, "depth, width, height"),
        ({"mass": 0.0}, "mass must be positive kg; got 0.0"),
        ({"friction": -1.0}, "friction must be non-negative; got -1.0"),
    ],
)
def test_bad_box_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Box(**kwargs)


def test_bad_trial_input_is_named(motion):
    trajectory, times = motion
    box = Box.of_width(0.16)
    with pytest.raises(ValueError, match=r"\(T, 8\)"):
        run_trial(trajectory[:, :6], times, box, CENTRE)
    nan = trajectory.copy()
    nan[4, 6] = np.nan
    with pytest.raises(ValueError, match="nan in column 'r_shoulder_yaw' at frame 4"):
        run_trial(nan, times, box, CENTRE)
    with pytest.raises(ValueError, match="out of reach"):
        run_trial(trajectory, times, box, [-1.0, 0.0, 0.65])
    with pytest.raises(ValueError, match="below the floor"):
        run_trial(trajectory, times, box, [-0.28, 0.0, 0.03])
    with pytest.raises(ValueError, match="box centre must be 3 finite"):
        run_trial(trajectory, times, box, [-0.28, np.nan, 0.65])
    with pytest.raises(TypeError, match="robot.grasp.Box"):
        run_trial(trajectory, times, (0.12, 0.16, 0.1), CENTRE)
