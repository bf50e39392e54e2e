"""FK estimates of the grasped box (robot.estimate)."""

import numpy as np
import pytest

from robot.estimate import estimate_grasp, grasp_instant
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])


@pytest.fixture(scope="module")
def body():
    return load_icub()


@pytest.fixture(scope="module")
def motion(body):
    return scripted_grasp(body, WIDTH, CENTRE)


def test_scripted_motion_gives_its_box(body, motion):
    # The scripted hands stop closing at the box faces (t = 3.5 s), then squeeze.
    est = estimate_grasp(body, *motion)
    assert est.box_size == pytest.approx(WIDTH, abs=1e-3)
    np.testing.assert_allclose(est.box_centre, CENTRE, atol=1e-3)
    assert est.box_height == est.box_centre[2]
    assert 3.0 < est.grasp_time <= 3.5
    assert est.grasp_time == motion[1][est.grasp_index]


def test_separation_and_midpoint_are_the_palms(body, motion):
    est = estimate_grasp(body, *motion)
    palms = body.palm_positions(motion[0])
    np.testing.assert_allclose(est.separation, np.linalg.norm(palms[:, 0] - palms[:, 1], axis=1))
    np.testing.assert_allclose(est.midpoint, palms.mean(axis=1))
    assert est.separation.shape == (len(motion[0]),) and est.midpoint.shape == (len(motion[0]), 3)


def test_grasp_instant_ignores_an_opening_before_the_closing():
    # Big-box style: open 0.2 -> 0.4 m, close to 0.25 m, stay (grasp), at 30 Hz.
    times = np.arange(90) / 30
    s = np.interp(times, [0, 1, 2, 3], [0.2, 0.4, 0.25, 0.25])
    k = grasp_instant(s, times)
    assert times[k] == pytest.approx(2.0, abs=2 / 30)
    assert s[k] == pytest.approx(0.25, abs=0.01)


def test_grasp_instant_of_a_motion_that_keeps_closing_is_the_last_frame():
    times = np.linspace(0, 2, 61)
    assert grasp_instant(0.4 - 0.1 * times, times) == 60


def test_palms_that_never_close_are_an_error():
    times = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="never close"):
        grasp_instant(0.1 + times, times)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda q, t: (q[:, :7], t), r"\(T, 8\)"),
        (lambda q, t: (np.where(np.arange(q.size).reshape(q.shape) == 17, np.nan, q), t),
         "nan in column 'l_shoulder_roll' at frame 2"),
        (lambda q, t: (q, t[:-1]), "times must have shape"),
        (lambda q, t: (q, np.r_[t[:5], t[3], t[6:]]), r"times must increase; times\[5\]"),
    ],
)
def test_bad_input_is_named(body, motion, change, message):
    with pytest.raises(ValueError, match=message):
        estimate_grasp(body, *change(*motion))
