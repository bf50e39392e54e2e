"""First estimates of a grasp's box by forward kinematics (Huang 2013 Sec. III-A).

"The sizes of the boxes are initially estimated by forward kinematics, and
then verified by robot executing the motion": here the estimate is the
distance between the palm frames where the hands stop closing, and the box
centre is the palms' midpoint there. :mod:`robot.confirmation` verifies it in
contact simulation.

The grasp instant is the first frame after the peak closing speed of the
palms at which the closing speed has fallen below ``stop_fraction`` of that
peak. The peak picks the main closing phase (an arm opening before it, as in
the paper's big-box motion, does not count), and the relative threshold makes
the rule independent of the motion's speed and of the sampling rate. A motion
that keeps closing to its end has its grasp instant at the last frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.kinematics import Body

#: Fraction of the peak closing speed below which the hands have stopped closing.
STOP_FRACTION = 0.1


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


def check_times(times, n_frames):
    """Return ``times`` as a strictly increasing finite ``(T,)`` array, or raise naming it."""
    times = np.asarray(times, dtype=float)
    if times.shape != (n_frames,):
        raise ValueError(f"times must have shape ({n_frames},); got {times.shape}")
    if not np.isfinite(times).all():
        k = int(np.flatnonzero(~np.isfinite(times))[0])
        raise ValueError(f"times has {times[k]} at frame {k}")
    steps = np.diff(times)
    if (steps <= 0).any():
        k = int(np.flatnonzero(steps <= 0)[0])
        raise ValueError(f"times must increase; times[{k + 1}] = {times[k + 1]} <= {times[k]}")
    return times


def grasp_instant(separation, times, stop_fraction=STOP_FRACTION):
    """Index of the frame where the hands stop closing (see the module docstring)."""
    if len(separation) < 3:
        raise ValueError(f"need at least 3 frames to find the grasp instant; got {len(separation)}")
    closing = -np.gradient(separation, times)
    peak = int(np.argmax(closing))
    if closing[peak] <= 0:
        raise ValueError("the palms never close in this trajectory")
    stopped = np.flatnonzero(closing[peak:] < stop_fraction * closing[peak])
    return peak + int(stopped[0]) if len(stopped) else len(separation) - 1


def estimate_grasp(body: Body, trajectory, times, stop_fraction=STOP_FRACTION) -> GraspEstimate:
    """The FK estimate of the box a ``(T, 8)`` trajectory (radians) grasps.

    ``times`` (T,) in seconds. Raises ``ValueError`` naming a bad trajectory,
    times, or a motion whose palms never close.
    """
    trajectory = body.check_trajectory(trajectory)
    times = check_times(times, len(trajectory))
    palms = body.palm_positions(trajectory)
    separation = np.linalg.norm(palms[:, 1] - palms[:, 0], axis=1)
    midpoint = palms.mean(axis=1)
    k = grasp_instant(separation, times, stop_fraction)
    return GraspEstimate(
        separation=separation, midpoint=midpoint, grasp_index=k, grasp_time=float(times[k]),
        box_size=float(separation[k]), box_centre=midpoint[k].copy(),
        box_height=float(midpoint[k, 2]),
    )
