"""Offscreen renders of a trial (robot.render)."""

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image, ImageSequence

from robot.estimate import estimate_grasp
from robot.grasp import Box, TrialSettings
from robot.icub import load_icub
from robot.render import key_times, render_keyframes, write_animation
from robot.scripted import scripted_grasp

CENTRE = np.array([-0.28, 0.0, 0.65])


@pytest.fixture(scope="module")
def motion():
    return scripted_grasp(load_icub(), 0.16, CENTRE)


def test_keyframes_are_deterministic_rgb_pictures_of_the_lift(motion):
    box = Box.of_width(0.17)
    frames = render_keyframes(*motion, box, CENTRE, [0.5, 6.5], width=160, height=120)
    again = render_keyframes(*motion, box, CENTRE, [0.5, 6.5], width=160, height=120)
    assert len(frames) == 2
    for f, g in zip(frames, again, strict=True):
        assert f.shape == (120, 160, 3) and f.dtype == np.uint8
        np.testing.assert_array_equal(f, g)
    # Arms up at 0.5 s, box lifted at 6.5 s: the pictures differ.
    assert np.abs(frames[0].astype(int) - frames[1]).mean() > 1
    # Not blank: the robot and box add colour to the grey floor.
    assert frames[0].std() > 10


def test_unknown_camera_is_named(motion):
    with pytest.raises(ValueError, match="unknown camera 'top'"):
        render_keyframes(*motion, Box.of_width(0.17), CENTRE, [1.0], camera="top")


def test_animation_has_one_frame_per_period(motion, tmp_path):
    path = tmp_path / "grasp.gif"
    result = write_animation(path, *motion, Box.of_width(0.17), CENTRE, fps=2, width=80,
                             height=60)
    assert result.success
    frames = iio.imread(path)
    assert frames.shape[1:] == (60, 80, 3)
    # The GIF writer merges repeated frames (the still hold) and adds up their durations.
    with Image.open(path) as gif:
        total = 0
        for frame in ImageSequence.Iterator(gif):
            total += frame.info["duration"]
    duration = motion[1][-1] + TrialSettings().hold_time
    assert total == int(np.ceil(duration * 2)) * 500


def test_key_times_give_four_panels_ending_after_the_hold(motion):
    estimate = estimate_grasp(load_icub(), *motion)
    at = key_times(estimate, motion[1])
    assert at[0] == 0 < at[1] < at[2] == estimate.grasp_time < at[3]
    frames = render_keyframes(*motion, Box.of_width(0.17), CENTRE, at, width=64, height=48,
                              camera="side")
    assert len(frames) == 4


def test_the_books_keyframes_come_from_the_results_cache(motion, tmp_path, monkeypatch):
    """replication.huang.learning_figures.keyframes renders once; later calls read the pictures."""
    import robot.render
    from replication.huang.learning_figures import keyframes
    from replication.pipeline import cache

    monkeypatch.setattr(cache, "CACHE_DIR", tmp_path)
    args = (*motion, Box.of_width(0.17), CENTRE, [0.5, 6.5])
    first = keyframes(*args, width=64, height=48)
    fresh = render_keyframes(*args, width=64, height=48)

    def no_render(*args, **kwargs):
        raise AssertionError("rendered again")

    monkeypatch.setattr(robot.render, "_record", no_render)
    again = keyframes(*args, width=64, height=48)
    for a, b, c in zip(first, fresh, again, strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
    with pytest.raises(AssertionError, match="rendered again"):  # another picture is drawn
        keyframes(*args, width=32, height=24)
