"""A scripted bimanual squeeze-and-lift, solved by inverse kinematics on a Body.

Not a motion of the paper: tests, benchmarks and renders need a known-good
grasp that does not depend on the demonstrations or on the Mimesis Model. The
motion starts in the Psi pose, reaches to both sides of the box, closes until
the palms touch the box faces and stops, then squeezes, lifts straight up and
holds.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from robot.checks import check_centre, check_number
from robot.demonstrator import minimum_jerk
from robot.human import PSI_POSE
from robot.kinematics import Body

#: Weight of the palm-orientation residual, metres per unit of normal error.
ORIENTATION_WEIGHT = 0.01


def solve_palms(body: Body, left, right, seed, normals, ups=None, tolerance=1e-3):
    """The 8 arm angles (radians) putting the palms at ``left`` and ``right`` (3,) metres.

    Bounded least squares within the joint limits; a secondary residual keeps
    each palm's inward axis (``normals``: palm-frame unit vectors) along the
    world y axis, and, if given, each palm's ``ups`` axis (palm-frame unit
    vectors) along world z, so a held box turns less with the hands. Raises
    ``ValueError`` naming the target if a palm ends farther than ``tolerance``
    metres from it (out of reach).
    """
    targets = np.array([left, right], dtype=float)
    inward = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])

    def residual(q):
        frames = body.palm_frames(q)
        pos = np.concatenate([f.translation for f in frames]) - targets.ravel()
        axes = [f.rotation @ n - d for f, n, d in zip(frames, normals, inward, strict=True)]
        if ups is not None:
            axes += [f.rotation @ u - [0.0, 0.0, 1.0] for f, u in zip(frames, ups, strict=True)]
        return np.r_[pos, ORIENTATION_WEIGHT * np.concatenate(axes)]

    seed = np.clip(seed, body.lower + 1e-6, body.upper - 1e-6)
    q = least_squares(residual, seed, bounds=(body.lower, body.upper), xtol=1e-12).x
    miss = np.linalg.norm(residual(q)[:6].reshape(2, 3), axis=1)
    if miss.max() > tolerance:
        raise ValueError(
            f"palm targets left={np.round(targets[0], 4).tolist()}, "
            f"right={np.round(targets[1], 4).tolist()} are out of reach "
            f"(missed by {miss.max() * 1000:.1f} mm)"
        )
    return q


def palm_normals(body: Body, angles=PSI_POSE):
    """Palm-frame axes (2, 3) that point from each palm towards the other at ``angles``."""
    frames = body.palm_frames(angles)
    inward = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    return np.array([f.rotation.T @ d for f, d in zip(frames, inward, strict=True)])


def scripted_grasp(
    body: Body, width, centre, *, squeeze=0.01, clearance=0.04, above=0.12, lift=0.06,
    durations=(1.5, 1.0, 1.0, 0.3, 0.5, 1.5, 0.5), rate=30.0,
):
    """A squeeze-and-lift of a box ``width`` metres wide (y) centred at ``centre`` (3,) m.

    Phases (``durations``, seconds): joint-space reach from :data:`PSI_POSE`
    to palms ``clearance`` outside the faces and ``above`` over the centre;
    descend; close to the faces and pause there (the palms stop: the FK grasp
    instant); squeeze ``squeeze`` metres into each face; lift ``lift`` metres
    straight up; hold. Every segment has a minimum-jerk profile.

    Returns
    -------
    trajectory : ndarray (T, 8), radians, ``ARM_JOINTS`` order
    times : ndarray (T,), seconds at ``rate`` Hz
    """
    for name, value in (("width", width), ("rate", rate)):
        check_number(name, value, above=0)
    centre = check_centre(centre)
    normals = palm_normals(body)
    half = width / 2

    def palms(y_half, dz):
        return (centre + [0.0, -y_half, dz], centre + [0.0, y_half, dz])

    waypoints = [
        palms(half + clearance, above),
        palms(half + clearance, 0.0),
        palms(half, 0.0),
        palms(half, 0.0),
        palms(half - squeeze, 0.0),
        palms(half - squeeze, lift),
        palms(half - squeeze, lift),
    ]
    counts = [max(2, round(d * rate) + 1) for d in durations]
    q = solve_palms(body, *waypoints[0], PSI_POSE, normals)
    out = [PSI_POSE + (q - PSI_POSE) * minimum_jerk(np.linspace(0.0, 1.0, counts[0]))[:, None]]
    ups = None
    segments = zip(waypoints[:-1], waypoints[1:], counts[1:], strict=True)
    for k, (start, end, n) in enumerate(segments):
        if k == 2:  # from contact on, the palms keep the orientation they touched with
            ups = np.array([f.rotation.T @ [0.0, 0.0, 1.0] for f in body.palm_frames(q)])
        segment = []
        for s in minimum_jerk(np.linspace(0.0, 1.0, n))[1:]:
            left = start[0] + s * (end[0] - start[0])
            right = start[1] + s * (end[1] - start[1])
            q = solve_palms(body, left, right, q, normals, ups)
            segment.append(q)
        out.append(np.array(segment))
    trajectory = np.concatenate(out)
    return trajectory, np.arange(len(trajectory)) / rate
