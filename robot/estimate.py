"""First estimates of a grasp's box by forward kinematics (Huang 2013 Sec. III-A).

"The sizes of the boxes are initially estimated by forward kinematics, and
then verified by robot executing the motion": here the estimate is the
distance between the palm frames where the hands stop closing, and the box
centre is the palms' midpoint there. :mod:`robot.confirmation` verifies it in
contact simulation.

Where the hands stop closing: the closing speed -ds/dt of the palm
separation s is taken from a Savitzky-Golay fit over ``SMOOTHING`` seconds
(robust to the noise of raw and filtered demonstrations). The hands are
closing while that speed exceeds ``STOP_FRACTION`` of its peak; closing runs
separated by a pause shorter than ``MIN_PAUSE`` are one movement. The main
closing movement is the one that closes the palms the most (an arm opening
or a small adjustment before it, as in the paper's big-box motion, does not
count), and the grasp instant is the first frame after it. A motion still
closing at its end has its grasp instant at the last frame. A motion whose
main closing movement brings the palms less than ``MIN_CLOSING`` closer
(a motionless trajectory, say) grasps nothing: an error, not an estimate. The relative
threshold makes the rule independent of the motion's speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from robot.checks import check_number
from robot.kinematics import Body, check_times

#: Fraction of the peak closing speed below which the hands have stopped closing.
STOP_FRACTION = 0.1
#: Window of the Savitzky-Golay derivative of the palm separation, seconds.
SMOOTHING = 0.3
#: Shortest stop that ends a closing movement, seconds.
MIN_PAUSE = 0.2
#: Least closing of the palms, metres, for a motion to count as a grasp: far
#: above rounding noise (a motionless trajectory "closes" by about 1e-17 m)
#: and far below any approach to a box (the demonstrations start their last
#: approach 5 cm outside each face, 10 cm apart).
MIN_CLOSING = 0.01


@dataclass(frozen=True)
class GraspEstimate:
    """Palm separation and midpoint over a trajectory and the box they imply.

    Attributes
    ----------
    separation : ndarray (T,)
        Distance between the palm frames, metres.
    midpoint : ndarray (T, 3)
        Midpoint of the palm frames, metres, floor frame.
    grasp_index : int
        Frame where the hands stop closing.
    grasp_time : float
        Its time, seconds.
    box_size : float
        Palm separation at the grasp instant, metres.
    box_centre : ndarray (3,)
        Palm midpoint at the grasp instant, metres.
    box_height : float
        ``box_centre[2]``: the box centre's height above the floor, metres.
    """

    separation: np.ndarray
    midpoint: np.ndarray
    grasp_index: int
    grasp_time: float
    box_size: float
    box_centre: np.ndarray
    box_height: float

    @property
    def lift(self) -> float:
        """How far the palms rise after they stop closing, metres: the highest palm midpoint
        from the grasp instant on, minus its height at the grasp instant (``box_height``);
        zero for palms that only sink or stop there."""
        return float(self.midpoint[self.grasp_index:, 2].max() - self.midpoint[self.grasp_index, 2])


#: The range of each tuning parameter: (bounds of :func:`check_number`, what it must be).
_RANGES = {
    "stop_fraction": ({"at_least": 0, "below": 1}, "a fraction in [0, 1)"),
    "smoothing": ({"above": 0}, "a positive finite number of seconds"),
    "min_pause": ({"at_least": 0}, "a finite number of seconds >= 0"),
    "min_closing": ({"at_least": 0}, "a finite number of metres >= 0"),
}


def check_parameter(name, value):
    """Raise ``ValueError`` naming ``name`` and ``value`` unless the tuning parameter is
    a real number in its range: ``stop_fraction`` in [0, 1), ``smoothing`` > 0 s,
    ``min_pause`` >= 0 s, ``min_closing`` >= 0 m, all finite."""
    bounds, expected = _RANGES[name]
    check_number(name, value, **bounds, expected=expected)


def closing_speed(separation, times, smoothing=SMOOTHING):
    """Closing speed -ds/dt (m/s) of a ``(T,)`` separation, smoothed over ``smoothing`` s."""
    check_parameter("smoothing", smoothing)
    n = len(separation)
    step = float(np.median(np.diff(times)))
    window = min(max(5, int(round(smoothing / step)) | 1), n if n % 2 else n - 1)
    return -savgol_filter(separation, window, min(2, window - 1), deriv=1, delta=step,
                          mode="interp")


def grasp_instant(separation, times, stop_fraction=STOP_FRACTION, smoothing=SMOOTHING,
                  min_pause=MIN_PAUSE, min_closing=MIN_CLOSING):
    """Index of the frame where the hands stop closing (see the module docstring).

    ``separation`` (T,) metres at ``times`` (T,) seconds. Raises ``ValueError``
    naming a separation that is not a finite ``(T,)`` array of 3 or more
    frames, bad times (:func:`check_times`), a tuning parameter out of its
    range (:func:`check_parameter`), palms that never close, or close by less
    than ``min_closing`` metres in their main closing movement.
    """
    separation = np.asarray(separation, dtype=float)
    if separation.ndim != 1:
        raise ValueError(f"separation must be a (T,) array; got shape {separation.shape}")
    if len(separation) < 3:
        raise ValueError(f"need at least 3 frames to find the grasp instant; got {len(separation)}")
    if not np.isfinite(separation).all():
        k = int(np.flatnonzero(~np.isfinite(separation))[0])
        raise ValueError(f"separation has {separation[k]} at frame {k}")
    times = check_times(times, len(separation))
    for name, value in (("stop_fraction", stop_fraction), ("min_pause", min_pause),
                        ("min_closing", min_closing)):
        check_parameter(name, value)
    closing = closing_speed(separation, times, smoothing)
    if closing.max() <= 0:
        raise ValueError("the palms never close in this trajectory")
    on = np.r_[False, closing > stop_fraction * closing.max(), False].astype(int)
    starts, ends = np.flatnonzero(np.diff(on) == 1), np.flatnonzero(np.diff(on) == -1)
    runs = [[starts[0], ends[0]]]
    for start, end in zip(starts[1:], ends[1:], strict=True):
        if times[start] - times[runs[-1][1] - 1] < min_pause:
            runs[-1][1] = end
        else:
            runs.append([start, end])
    last = len(separation) - 1
    start, end = max(runs, key=lambda r: separation[r[0]] - separation[min(r[1], last)])
    closed = separation[start] - separation[min(end, last)]
    if closed < min_closing:
        raise ValueError(
            f"the palms close by only {closed:.3g} m in their main closing movement (less "
            f"than {min_closing} m): no grasp in this trajectory"
        )
    return int(min(end, last))


def estimate_grasp(body: Body, trajectory, times, stop_fraction=STOP_FRACTION,
                   smoothing=SMOOTHING, min_pause=MIN_PAUSE,
                   min_closing=MIN_CLOSING) -> GraspEstimate:
    """The FK estimate of the box a ``(T, 8)`` trajectory (radians) grasps.

    ``times`` (T,) in seconds. Raises ``ValueError`` naming a bad trajectory,
    times, a tuning parameter out of its range (:func:`check_parameter`), or a
    motion whose palms never close or close by less than ``min_closing`` metres
    (a motionless trajectory).
    """
    trajectory = body.check_trajectory(trajectory)
    times = check_times(times, len(trajectory))
    palms = body.palm_positions(trajectory)
    separation = np.linalg.norm(palms[:, 1] - palms[:, 0], axis=1)
    midpoint = palms.mean(axis=1)
    k = grasp_instant(separation, times, stop_fraction, smoothing, min_pause, min_closing)
    return GraspEstimate(
        separation=separation, midpoint=midpoint, grasp_index=k, grasp_time=float(times[k]),
        box_size=float(separation[k]), box_centre=midpoint[k].copy(),
        box_height=float(midpoint[k, 2]),
    )
