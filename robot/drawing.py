"""Figures of bodies and demonstrations for the book (matplotlib).

* :func:`draw_body`: a stick figure of a Pinocchio body (joint origins joined
  along the kinematic tree, palms as dots) with the box and its stand.
* :func:`key_frames`: the human at the key instants of one demonstration
  (the analogue of Huang 2013 Figs. 2 and 5).
* :func:`joint_trajectories`: the recorded left-arm angles of every repetition
  (the analogue of Fig. 8).
* :func:`filter_effect`: one noisy recording and its 1, 5 and 10 Hz copies.

Coordinates are the body's floor frame (x backward, y right, z up, metres); the
3-D plots show x negated, so "forward" points to the right of a side view.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

from robot import demonstrator
from robot.demonstrations import load_primitive, load_scenes
from robot.human import load_human
from robot.kinematics import PALM_FRAMES

#: Key instants shown by :func:`key_frames`, in order ("start" is the Psi pose).
KEY_INSTANTS = ("start", "approach", "contact", "lift_end")


def _skeleton(body, q):
    """Segments ``(n, 2, 3)`` of the kinematic tree and palm points ``(2, 3)``, metres."""
    model, data = body.model, body.data
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    lift = np.array([0.0, 0.0, body.base_height])
    origins = np.array([data.oMi[i].translation for i in range(model.njoints)]) + lift
    segments = [(origins[model.parents[i]], origins[i]) for i in range(1, model.njoints)]
    palms = []
    for name in PALM_FRAMES:
        frame = model.frames[model.getFrameId(name)]
        palm = data.oMf[model.getFrameId(name)].translation + lift
        segments.append((origins[frame.parentJoint], palm))
        palms.append(palm)
    return np.array(segments), np.array(palms)


def _box_edges(centre, size):
    """The 12 edges ``(12, 2, 3)`` of an axis-aligned box."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = centre + corners * np.asarray(size) / 2.0
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if np.count_nonzero(corners[a] != corners[b]) == 1]
    return np.array([(corners[a], corners[b]) for a, b in edges])


def _plot_segments(ax, segments, **style):
    for a, b in segments:
        ax.plot(-np.array([a[0], b[0]]), [a[1], b[1]], [a[2], b[2]], **style)


def draw_body(ax, body, angles, torso_pitch=0.0, box=None, stand=None, color="C0"):
    """Draw ``body`` with 8 arm ``angles`` (rad) and a trunk lean on a 3-D axis.

    ``box`` is ``(centre (3,), size (3,))`` in metres; ``stand`` is
    ``(centre_xy (2,), radius, height)``. Returns the palm positions ``(2, 3)``.
    """
    q = body.configuration(angles)
    if torso_pitch:
        q[body.model.joints[body.model.getJointId("torso_pitch")].idx_q] = torso_pitch
    segments, palms = _skeleton(body, q)
    _plot_segments(ax, segments, color=color, lw=2)
    ax.scatter(-palms[:, 0], palms[:, 1], palms[:, 2], color="C3", s=15, depthshade=False)
    if box is not None:
        _plot_segments(ax, _box_edges(*box), color="C1", lw=1)
    if stand is not None:
        (cx, cy), radius, height = stand
        a = np.linspace(0, 2 * np.pi, 41)
        for z in (0.0, height):
            ax.plot(-(cx + radius * np.cos(a)), cy + radius * np.sin(a), np.full_like(a, z),
                    color="0.5", lw=1)
        for k in range(0, 40, 10):
            ax.plot(-(cx + radius * np.cos([a[k]] * 2)), cy + radius * np.sin([a[k]] * 2),
                    [0.0, height], color="0.5", lw=1)
    ax.set(xlabel="forward (m)", ylabel="y, right (m)", zlabel="z (m)")
    ax.set_box_aspect((1, 1, 1.6))
    return palms


def key_frames(primitive, repetition=1, elev=10, azim=-60, body=None):
    """The human at the key instants of one clean demonstration: a figure of 4 panels."""
    body = load_human() if body is None else body
    demo = demonstrator.demonstrate(primitive, repetition, body)
    scene = demonstrator.SCENES[primitive]
    frames = {name: 0 if name == "start" else demonstrator.frame_of(demo, name)
              for name in KEY_INSTANTS}
    squeeze = demonstrator.frame_of(demo, "squeeze")
    palm_height = demonstrator.palm_positions(demo, body)[:, :, 2].mean(axis=1)
    fig = plt.figure(figsize=(12, 4.5))
    for k, name in enumerate(KEY_INSTANTS):
        ax = fig.add_subplot(1, len(KEY_INSTANTS), k + 1, projection="3d")
        t = frames[name]
        centre = demo.box_centre.copy()
        if t > squeeze:  # the box moves with the palms' midpoint once lifted
            centre[2] += palm_height[t] - palm_height[squeeze]
        draw_body(ax, body, demo.angles[t], demo.torso_pitch[t], box=(centre, scene.box_size),
                  stand=(demo.box_centre[:2], scene.stand_radius, scene.stand_height))
        ax.view_init(elev=elev, azim=azim)
        ax.set(xlim=(-0.3, 0.8), ylim=(-0.55, 0.55), zlim=(0.0, 1.9))
        ax.set_title(f"{name.replace('_', ' ')}, t = {demo.times[t]:.2f} s", fontsize=9)
    fig.suptitle(f"{primitive.replace('_', ' ')}, repetition {repetition} "
                 f"(trunk lean {np.rad2deg(demo.lean):.0f} deg, not recorded)")
    return fig


def joint_trajectories(primitives=("low_box", "high_box"), cutoff_hz=5.0, side="l"):
    """One arm's recorded angles (deg) of all 5 repetitions per primitive (cf. Fig. 8)."""
    joints = [f"{side}_shoulder_pitch", f"{side}_shoulder_roll", f"{side}_shoulder_yaw",
              f"{side}_elbow"]
    fig, axes = plt.subplots(1, len(primitives), figsize=(5.5 * len(primitives), 3.8),
                             sharey=True, squeeze=False)
    scenes = load_scenes()["primitives"]
    for ax, primitive in zip(axes[0], primitives, strict=True):
        demos = load_primitive(primitive)
        for seq, t, cut, rep in zip(demos.sequences, demos.times, demos.cutoffs_hz,
                                    demos.groups, strict=True):
            if cut != cutoff_hz:
                continue
            for j, name in enumerate(joints):
                column = demos.joint_names.index(name)
                ax.plot(t, np.rad2deg(seq[:, column]), color=f"C{j}", lw=1,
                        label=name if rep == 1 else None)
            contact = scenes[primitive]["repetitions"][rep - 1]["instants_s"]["contact"]
            ax.axvline(contact, color="0.7", lw=0.8, ls=":")
        ax.set(title=f"{primitive.replace('_', ' ')} ({cutoff_hz:g} Hz copies)",
               xlabel="time (s)")
    axes[0, 0].set_ylabel("joint angle (deg)")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def filter_effect(primitive="small_box", repetition=1, joint="l_elbow"):
    """One joint of a raw recording, its three filtered copies and the clean motion."""
    demos = load_primitive(primitive, include_raw=True)
    clean = demonstrator.demonstrate(primitive, repetition)
    column = demos.joint_names.index(joint)
    fig, ax = plt.subplots(figsize=(8, 3.8))
    ax.plot(clean.times, np.rad2deg(clean.angles[:, column]), color="k", lw=2.5, alpha=0.3,
            label="motion (before noise)")
    for seq, t, cut, rep in zip(demos.sequences, demos.times, demos.cutoffs_hz, demos.groups,
                                strict=True):
        if rep != repetition:
            continue
        label = "raw (noisy)" if cut is None else f"low-pass {cut:g} Hz"
        style = {"color": "0.6", "lw": 0.8} if cut is None else {"lw": 1.3}
        ax.plot(t, np.rad2deg(seq[:, column]), label=label, **style)
    ax.set(xlabel="time (s)", ylabel=f"{joint} (deg)",
           title=f"{primitive.replace('_', ' ')}, repetition {repetition}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
