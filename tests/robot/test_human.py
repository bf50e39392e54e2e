"""The human demonstrator: Winter's anthropometry on the iCub's kinematic tree."""

import re

import numpy as np
import pinocchio as pin
import pytest

from robot.human import (
    ANTHROPOMETRY,
    BODY_HEIGHT,
    PSI_POSE,
    human_model,
    load_human,
    segment_lengths,
    shoulder_points,
)
from robot.icub import load_icub
from robot.kinematics import ARM_JOINTS


@pytest.fixture(scope="module")
def human():
    return load_human()


@pytest.mark.parametrize("height", [1.60, BODY_HEIGHT, 1.90])
def test_segment_lengths_are_winters_fractions_of_height(height):
    body = load_human(height)
    got = segment_lengths(body.model, body.base_height)
    for name, fraction in ANTHROPOMETRY.items():
        assert got[name] == pytest.approx(fraction * height, abs=1e-6), name


def test_joint_layout_axes_and_limits_are_the_icubs(human):
    icub = load_icub()
    assert human.joint_names == icub.joint_names == ARM_JOINTS
    np.testing.assert_array_equal(human.lower, icub.lower)
    np.testing.assert_array_equal(human.upper, icub.upper)
    for i in range(1, icub.model.njoints):
        assert human.model.names[i] == icub.model.names[i]
        np.testing.assert_array_equal(human.model.jointPlacements[i].rotation,
                                      icub.model.jointPlacements[i].rotation)
    # Same angles give the same palm orientations: only lengths differ.
    rng = np.random.default_rng(0)
    angles = rng.uniform(icub.lower, icub.upper)
    for h, r in zip(human.palm_frames(angles), icub.palm_frames(angles), strict=True):
        np.testing.assert_allclose(h.rotation, r.rotation, atol=1e-12)


def test_human_is_larger_than_the_icub(human):
    icub = load_icub()
    angles = np.deg2rad([-60, 20, 0, 30] * 2)
    reach = lambda body: np.linalg.norm(  # noqa: E731
        body.palm_positions(angles)[0, 0] - shoulder_points(body)[0])
    assert reach(human) > 1.5 * reach(icub)


def test_psi_pose_raises_both_hands_over_the_head_palms_in(human):
    palms = human.palm_positions(PSI_POSE)[0]
    assert (palms[:, 2] > BODY_HEIGHT).all()
    assert palms[0, 1] < 0 < palms[1, 1]  # left hand on the left (negative y)
    left, right = human.palm_frames(PSI_POSE)
    for frame, inward in ((left, [0, 1, 0]), (right, [0, -1, 0])):
        normal = -frame.rotation[:, 1]
        assert np.rad2deg(np.arccos(normal @ inward)) < 2.0
    assert human.limit_violations(PSI_POSE[None], [0.0]) == []


def test_human_model_is_a_fresh_copy():
    a, base = human_model()
    a.jointPlacements[1].translation *= 2
    b, _ = human_model()
    assert not np.allclose(a.jointPlacements[1].translation, b.jointPlacements[1].translation)
    assert base == pytest.approx(load_human().base_height)
    assert isinstance(b, pin.Model)


@pytest.mark.parametrize("height", [0.5, 3.0, np.nan, -1.0, 0, "1.7", None, True,
                                    np.array([1.7, 1.8])])
@pytest.mark.parametrize("make", [load_human, human_model])
def test_rejects_implausible_heights(make, height):
    with pytest.raises(ValueError, match=r"body height must be a number of metres between 1\.0 "
                                         rf"and 2\.2; got {re.escape(repr(height))}$"):
        make(height)


@pytest.mark.parametrize("posture, message", [
    ({"torso_pitch": np.nan}, "posture angle of 'torso_pitch' must be a finite number of "
                              "radians; got nan"),
    ({"torso_pitch": "0.3"}, "posture angle of 'torso_pitch' must be a finite number"),
    ({"l_elbow": 0.3}, "posture sets 'l_elbow', a joint of the trajectory"),
])
def test_a_bad_posture_is_named(posture, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        load_human(posture=posture)
    with pytest.raises(KeyError, match="unknown joint name 'torso_tilt'"):
        load_human(posture={"torso_tilt": 0.1})


def test_draw_body_puts_the_palms_where_fk_does(human):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from robot.drawing import draw_body

    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    angles = np.deg2rad([-40, 20, 10, 50] * 2)
    palms = draw_body(ax, human, angles, box=(np.array([-0.4, 0, 0.9]), (0.15, 0.2, 0.1)),
                      stand=((-0.4, 0.0), 0.1, 0.84))
    np.testing.assert_allclose(palms, human.palm_positions(angles)[0], atol=1e-12)
    n_segments = human.model.njoints - 1 + 2
    assert len(ax.lines) == n_segments + 12 + 2 + 4  # body, box edges, stand rims and sides
    plt.close(fig)
