"""FK estimates of the grasped box (robot.estimate)."""

import re

import numpy as np
import pytest

from robot.estimate import SMOOTHING, GraspEstimate, estimate_grasp, grasp_instant
from robot.human import PSI_POSE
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


def test_scripted_motion_lifts_its_scripted_height(body, motion):
    # scripted_grasp lifts the palms 6 cm straight up after the squeeze.
    est = estimate_grasp(body, *motion)
    assert est.lift == pytest.approx(0.06, abs=1e-3)


def known_estimate(heights, grasp_index):
    """A GraspEstimate whose palm midpoint rises through ``heights`` (metres)."""
    midpoint = np.column_stack([np.zeros((len(heights), 2)), heights])
    return GraspEstimate(separation=np.ones(len(heights)), midpoint=midpoint,
                         grasp_index=grasp_index, grasp_time=grasp_index / 30.0, box_size=1.0,
                         box_centre=midpoint[grasp_index], box_height=heights[grasp_index])


def test_lift_is_the_highest_midpoint_after_the_grasp_minus_the_grasp_height():
    heights = [0.50, 0.45, 0.40, 0.42, 0.47, 0.46, 0.30]
    assert known_estimate(heights, 2).lift == pytest.approx(0.07, abs=1e-12)
    # a peak before the grasp instant does not count; sinking only is no lift
    assert known_estimate(heights, 5).lift == 0.0
    assert known_estimate(heights, 6).lift == 0.0


def test_grasp_instant_ignores_an_opening_before_the_closing():
    # Big-box style: open 0.2 -> 0.4 m, close to 0.25 m, stay (grasp), at 30 Hz.
    times = np.arange(90) / 30
    s = np.interp(times, [0, 1, 2, 3], [0.2, 0.4, 0.25, 0.25])
    k = grasp_instant(s, times)
    # The smoothed speed stops within half a smoothing window of the corner.
    assert 2.0 <= times[k] <= 2.0 + SMOOTHING / 2 + 1 / 30
    assert s[k] == pytest.approx(0.25, abs=1e-9)


def test_grasp_instant_survives_noise_and_a_short_hesitation():
    # Close 0.40 -> 0.30 m, hesitate 0.1 s, close on to 0.20 m at 2.2 s, hold; 1 mm noise.
    times = np.arange(120) / 30
    s = np.interp(times, [0, 0.5, 1.2, 1.3, 2.2, 4], [0.4, 0.4, 0.3, 0.3, 0.2, 0.2])
    s = s + np.random.default_rng(0).normal(0, 0.001, len(s))
    k = grasp_instant(s, times)
    assert 2.2 <= times[k] <= 2.2 + SMOOTHING / 2 + 1 / 30
    assert s[k] == pytest.approx(0.2, abs=0.004)


def test_main_closing_is_the_largest_not_the_fastest():
    # A quick 2 cm twitch early, then the slow 15 cm closing onto the box at 3 s.
    times = np.arange(150) / 30
    s = np.interp(times, [0, 0.3, 0.4, 1.0, 3.0, 5.0], [0.40, 0.40, 0.38, 0.38, 0.23, 0.23])
    assert 3.0 <= times[grasp_instant(s, times)] <= 3.0 + SMOOTHING / 2 + 1 / 30


def test_grasp_instant_of_a_motion_that_keeps_closing_is_the_last_frame():
    times = np.linspace(0, 2, 61)
    assert grasp_instant(0.4 - 0.1 * times, times) == 60


def test_palms_that_never_close_are_an_error():
    times = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="never close"):
        grasp_instant(0.1 + times, times)


def test_a_motionless_trajectory_grasps_nothing(body):
    # Rounding noise in the palm separation used to pass for a closing: a 15.5 cm "box".
    times = np.arange(60) / 30
    still = np.tile(PSI_POSE, (60, 1))
    with pytest.raises(ValueError, match=r"close by only .* m .*less than 0\.01 m.*no grasp"):
        estimate_grasp(body, still, times)


def test_a_closing_below_min_closing_is_an_error_above_it_an_estimate():
    times = np.arange(90) / 30
    for closing, ok in ((0.005, False), (0.02, True)):
        s = np.interp(times, [0, 1, 2, 3], [0.3, 0.3, 0.3 - closing, 0.3 - closing])
        if ok:
            assert s[grasp_instant(s, times)] == pytest.approx(0.3 - closing, abs=1e-9)
        else:
            with pytest.raises(ValueError, match=r"close by only 0\.005 m"):
                grasp_instant(s, times)
    with pytest.raises(ValueError, match="close by only"):
        grasp_instant(s, times, min_closing=0.03)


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


@pytest.mark.parametrize(
    "parameter, value, expected",
    [
        ("stop_fraction", np.nan, r"a fraction in \[0, 1\)"),
        ("stop_fraction", 2, r"a fraction in \[0, 1\)"),
        ("stop_fraction", 1.0, r"a fraction in \[0, 1\)"),
        ("stop_fraction", -1, r"a fraction in \[0, 1\)"),
        ("smoothing", np.nan, "a positive finite number of seconds"),
        ("smoothing", 0, "a positive finite number of seconds"),
        ("smoothing", -1, "a positive finite number of seconds"),
        ("smoothing", "0.3", "a positive finite number of seconds"),
        ("min_pause", np.nan, "a finite number of seconds >= 0"),
        ("min_pause", -0.1, "a finite number of seconds >= 0"),
        ("min_closing", np.nan, "a finite number of metres >= 0"),
        ("min_closing", np.inf, "a finite number of metres >= 0"),
        ("min_closing", True, "a finite number of metres >= 0"),
    ],
)
def test_a_tuning_parameter_out_of_range_is_named(body, motion, parameter, value, expected):
    message = rf"{parameter} must be {expected}; got {re.escape(repr(value))}$"
    with pytest.raises(ValueError, match=message):
        estimate_grasp(body, *motion, **{parameter: value})
    with pytest.raises(ValueError, match=message):
        grasp_instant(np.linspace(0.5, 0.1, 30), np.arange(30) / 30, **{parameter: value})


@pytest.mark.parametrize(
    "separation, times, message",
    [
        (np.r_[np.linspace(0.5, 0.1, 20), np.nan], np.arange(21) / 30,
         "separation has nan at frame 20"),
        (np.ones((20, 2)), np.arange(20) / 30, r"separation must be a \(T,\) array; got shape"),
        (np.linspace(0.5, 0.1, 20), np.arange(5) / 30,
         r"times must have shape \(20,\); got \(5,\)"),
    ],
)
def test_grasp_instant_names_a_bad_separation_or_times(separation, times, message):
    with pytest.raises(ValueError, match=message):
        grasp_instant(separation, times)
