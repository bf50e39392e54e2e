"""Short H.264 videos (robot.video): encoding round trips, a rendered trial's frames."""

import imageio.v3 as iio
import numpy as np
import pytest

from robot.grasp import Box, TrialSettings
from robot.icub import load_icub
from robot.render import frame_times
from robot.scripted import scripted_grasp
from robot.video import encode_mp4, trial_frames

CENTRE = np.array([-0.28, 0.0, 0.65])


def ramp(n=3, height=60, width=80):
    """``n`` smooth frames, each a brighter grey ramp than the last."""
    x = np.linspace(0, 1, width)[None, :, None]
    return np.stack([np.broadcast_to((40 + 60 * k + 100 * x), (height, width, 3))
                     for k in range(n)]).astype(np.uint8)


def test_three_frames_round_trip_with_their_size_count_and_content(tmp_path):
    frames = ramp()
    data = encode_mp4(frames, fps=5)
    assert data[4:8] == b"ftyp"  # an MP4 container
    path = tmp_path / "three.mp4"
    path.write_bytes(data)
    back = iio.imread(path, plugin="FFMPEG")
    assert back.shape == frames.shape
    assert np.abs(back.astype(int) - frames).mean() < 3  # lossy, but the same pictures
    meta = iio.immeta(path, plugin="FFMPEG")
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 5


def test_the_same_frames_give_the_same_bytes():
    assert encode_mp4(ramp(), 5) == encode_mp4(ramp(), 5)
    assert encode_mp4(ramp(), 5) != encode_mp4(ramp()[::-1], 5)


@pytest.mark.parametrize(("frames", "message"), [
    (np.zeros((3, 61, 80, 3), np.uint8), "even height and width; got 61 x 80"),
    (np.zeros((3, 60, 80), np.uint8), r"\(n >= 1, height, width, 3\) RGB; got \(3, 60, 80\)"),
    (np.zeros((0, 60, 80, 3), np.uint8), "RGB; got"),
    (np.zeros((3, 60, 80, 3)), "uint8; got float64"),
])
def test_bad_frames_are_named(frames, message):
    with pytest.raises(ValueError, match=message):
        encode_mp4(frames, 5)


def test_a_bad_rate_is_named():
    with pytest.raises(ValueError, match="positive number of frames per second; got 0"):
        encode_mp4(ramp(), 0)


def test_frame_times_cover_the_trajectory_and_its_hold():
    settings = TrialSettings()
    at = frame_times(np.array([1.0, 2.0, 3.0]), 4.0, settings)
    assert at[0] == 1.0 and np.allclose(np.diff(at), 0.25)
    assert at[-1] < 3.0 + settings.hold_time <= at[-1] + 0.25


def test_a_trial_renders_one_frame_per_period():
    q, t = scripted_grasp(load_icub(), 0.16, CENTRE)
    frames = trial_frames(q, t, Box.of_width(0.17), CENTRE, fps=1.0, width=80, height=60)
    assert frames.shape == (len(frame_times(t, 1.0)), 60, 80, 3)
    assert np.abs(frames[0].astype(int) - frames[-1]).mean() > 1  # the arms moved


def test_stick_figures_move_side_by_side_one_frame_per_step():
    from robot.video import stick_figure_frames

    still = np.zeros((9, 20))
    bent = np.zeros((5, 20))
    bent[:, 0] = np.linspace(0.0, -1.0, 5)  # the first whole-body joint moves
    frames = stick_figure_frames([("still", "performer", still), ("moving", "icub", bent)],
                                 step=4, panel_px=(100, 120))
    assert frames.shape == (3, 120, 200, 3) and frames.dtype == np.uint8
    left, right = frames[:, :, :100], frames[:, :, 100:]
    assert np.array_equal(left[0], left[-1])  # the still performer does not move
    assert not np.array_equal(right[0], right[-1])  # the iCub does
    with pytest.raises(ValueError, match="bodies of"):
        stick_figure_frames([("x", "robot", still)])
