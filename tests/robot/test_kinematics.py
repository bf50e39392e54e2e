"""The Body shared by the iCub and the human: trajectory checks, FK, joint limits."""

import numpy as np
import pinocchio as pin
import pytest

from robot.icub import PALM_OFFSETS, ROOT_HEIGHT, load_icub
from robot.kinematics import ARM_JOINTS, Body, JointLimitError


@pytest.fixture(scope="module")
def icub():
    return load_icub()


def test_limits_are_the_urdf_ones(icub):
    # Verified-facts table: shoulder pitch -95.5..10, roll 0..160.8, yaw -37..80, elbow 15..106.
    expected = np.deg2rad([[-95.5, 10.0], [0.0, 160.8], [-37.0, 80.0], [15.0, 106.0]] * 2)
    np.testing.assert_allclose(np.c_[icub.lower, icub.upper], expected, atol=1e-4)


def test_equal_angles_give_mirror_palms(icub):
    angles = np.deg2rad([-60.0, 20.0, 10.0, 30.0] * 2)
    left, right = icub.palm_positions(angles)[0]
    np.testing.assert_allclose(left * [1, -1, 1], right, atol=2e-3)
    assert left[1] < 0 < right[1]  # y points to the robot's right


def test_palm_frames_sit_at_their_offsets(icub):
    frames = icub.palm_frames(np.zeros(8))
    data = icub.model.createData()
    pin.framesForwardKinematics(icub.model, data, icub.configuration(np.zeros(8)))
    for frame, hand in zip(frames, PALM_OFFSETS, strict=True):
        hand_placement = data.oMf[icub.model.getFrameId(hand)]
        expected = hand_placement.act(np.array(PALM_OFFSETS[hand])) + [0, 0, ROOT_HEIGHT]
        np.testing.assert_allclose(frame.translation, expected, atol=1e-12)


def test_bad_trajectories_are_named(icub):
    with pytest.raises(ValueError, match=r"\(T, 8\).*shape \(5, 7\)"):
        icub.check_trajectory(np.zeros((5, 7)))
    bad = np.zeros((4, 8))
    bad[2, 3] = np.nan
    with pytest.raises(ValueError, match="nan in column 'l_elbow' at frame 2"):
        icub.palm_positions(bad)


@pytest.mark.parametrize("method", ["configuration", "palm_frames"])
@pytest.mark.parametrize("angles, message", [
    (np.r_[np.zeros(3), np.nan, np.zeros(4)], "trajectory has nan in column 'l_elbow' at frame 0"),
    (np.r_[np.zeros(7), np.inf], "trajectory has inf in column 'r_elbow'"),
    (np.zeros(7), r"a posture must be \(8,\) for joints \('l_shoulder_pitch'.*got shape \(7,\)"),
    (np.zeros((2, 8)), r"a posture must be \(8,\).*got shape \(2, 8\)"),
    (0.0, r"a posture must be \(8,\).*got shape \(\)"),
])
def test_a_bad_posture_is_named(icub, method, angles, message):
    with pytest.raises(ValueError, match=message):
        getattr(icub, method)(angles)


def test_unknown_joint_is_named(icub):
    with pytest.raises(KeyError, match="l_wrist_bend"):
        Body(icub.model, ROOT_HEIGHT, posture={"l_wrist_bend": 0.1})


def test_limit_violations_report_joint_time_and_amount(icub):
    trajectory = np.tile(np.deg2rad([-40.0, 20.0, 0.0, 40.0] * 2), (5, 1))
    trajectory[1:3, 3] = np.deg2rad([100.0, 110.0])  # l_elbow: limit 106 deg, 4 deg over at frame 2
    trajectory[4, 5] = np.deg2rad(-2.0)  # r_shoulder_roll: 2 deg below 0 at frame 4
    times = np.arange(5) / 30.0
    (elbow, roll) = icub.limit_violations(trajectory, times)
    assert (elbow.joint, elbow.n_frames) == ("l_elbow", 1)
    assert elbow.time == pytest.approx(2 / 30.0)
    assert elbow.amount == pytest.approx(np.deg2rad(4.0), abs=1e-4)
    assert roll.joint == "r_shoulder_roll" and roll.amount == pytest.approx(np.deg2rad(2.0))
    with pytest.raises(JointLimitError, match="l_elbow exceeds its limit by 4.00 deg"):
        icub.enforce_limits(trajectory, times)
    clipped = icub.enforce_limits(trajectory, times, clip=True)
    assert icub.limit_violations(clipped, times) == []
    assert clipped[2, 3] == pytest.approx(icub.upper[3])


def test_joint_order_is_the_papers_8_dof():
    assert len(ARM_JOINTS) == 8
    assert [j.split("_", 1)[1] for j in ARM_JOINTS[:4]] == [
        "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow"]


def test_limit_checks_name_bad_times_and_clip(icub):
    trajectory = np.zeros((6, 8))
    with pytest.raises(ValueError, match=r"times must have shape \(6,\); got \(5,\)"):
        icub.limit_violations(trajectory, np.arange(5.0))
    with pytest.raises(TypeError, match="clip must be True or False; got 'yes'"):
        icub.enforce_limits(trajectory, np.arange(6.0), clip="yes")
