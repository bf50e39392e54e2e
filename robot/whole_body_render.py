"""Whole-body motions on the performer and on the iCub: key frames and leg curves (Inamura Fig. 5).

Stick figures from Pinocchio forward kinematics (:func:`robot.whole_body.skeleton`):
the performer (:func:`robot.whole_body.load_performer`, the human-sized model)
and the iCub (``iCubGazeboV2_5``) with the 20 joints of
:data:`robot.whole_body.WHOLE_BODY_JOINTS` as its columns, each on its own
floor and at its own scale. Side views, forward to the right.
"""

from __future__ import annotations

from functools import cache

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

from robot import icub
from robot.kinematics import Body
from robot.whole_body import WHOLE_BODY_JOINTS, load_performer, skeleton

#: The leg joints of Fig. 5-7 (hip pitch, knee, ankle pitch), without the side prefix.
LEG_JOINTS = ("hip_pitch", "knee", "ankle_pitch")


@cache
def load_icub_whole_body() -> Body:
    """The iCub with the 20 whole-body joints as a trajectory's columns (the rest at 0)."""
    return Body(pin.Model(icub.load_icub().model), icub.ROOT_HEIGHT,
                joint_names=WHOLE_BODY_JOINTS)


def _draw(ax, body, angles, height, color):
    for a, b in skeleton(body, angles):
        ax.plot(-np.array([a[0], b[0]]), [a[1], b[1]], [a[2], b[2]], color=color, lw=1.5)
    ax.view_init(elev=5, azim=-90)
    half = 0.5 * height
    ax.set(xlim=(-half, half), ylim=(-half, half), zlim=(0.0, height), xticks=[], yticks=[],
           zticks=[])
    ax.set_box_aspect((1, 1, 1))


def key_frames_side_by_side(rows, frames, sample_rate_hz=50.0):
    """Key frames of several motions on their bodies, one row per motion.

    ``rows`` is a list of ``(title, body name, (T, 20) radians)``, the body name
    "performer" or "icub"; ``frames`` the frame indices shown (each motion is
    read at the same relative time, so motions of other lengths line up).
    Returns the matplotlib figure.
    """
    bodies = {"performer": (load_performer(), 1.9, "C0"), "icub": (load_icub_whole_body(), 1.1,
                                                                    "C3")}
    fig, axes = plt.subplots(len(rows), len(frames), figsize=(1.8 * len(frames), 2.2 * len(rows)),
                             subplot_kw={"projection": "3d"}, squeeze=False)
    reference = len(rows[0][2])
    for row, (title, name, motion) in zip(axes, rows, strict=True):
        body, height, color = bodies[name]
        for ax, frame in zip(row, frames, strict=True):
            k = min(int(round(frame * (len(motion) - 1) / (reference - 1))), len(motion) - 1)
            _draw(ax, body, motion[k], height, color)
            ax.set_title(f"{title}\nt = {k / sample_rate_hz:.2f} s", fontsize=7)
    fig.tight_layout()
    return fig


def leg_curves(motions, sample_rate_hz=50.0, sides=("l", "r"), limit_deg=None):
    """Hip pitch, knee and ankle pitch (degrees) of ``motions`` over time, one panel per joint.

    ``motions`` maps a label to a ``(T, 20)`` motion (radians), or to a tuple
    ``(motion, matplotlib style dict)``. ``limit_deg`` draws a knee limit
    (degrees, in the iCub's sign: flexion negative). Returns the figure.
    """
    fig, axes = plt.subplots(len(sides), len(LEG_JOINTS), figsize=(10, 2.6 * len(sides)),
                             sharex=True, squeeze=False)
    for row, side in zip(axes, sides, strict=True):
        for ax, joint in zip(row, LEG_JOINTS, strict=True):
            column = WHOLE_BODY_JOINTS.index(f"{side}_{joint}")
            for label, entry in motions.items():
                motion, style = entry if isinstance(entry, tuple) else (entry, {})
                times = np.arange(len(motion)) / sample_rate_hz
                ax.plot(times, np.rad2deg(motion[:, column]), label=label, **style)
            if joint == "knee" and limit_deg is not None:
                ax.axhline(limit_deg, color="k", ls=":", lw=1, label="knee limit")
            ax.set(title=f"{side}_{joint}", ylabel="deg")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    axes[0, -1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
