"""A kinematic body with the paper's 8 arm degrees of freedom, on Pinocchio.

Both bodies in this project, the iCub and the human demonstrator, are a
Pinocchio model with a palm frame on each hand, standing on the floor. The
Mimesis Model only ever sees the 8 arm angles; everything that turns them into
palm positions lives here.

Coordinates are the iCub's root frame moved onto the floor: x points backward,
y to the robot's right (the left hand has negative y), z up, metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robot.checks import check_number

#: The paper's 8 DOF (Huang 2013 Sec. III): both shoulders (3 each) and elbows,
#: under the iCub's joint names. Wrists are omitted as in the paper.
ARM_JOINTS = (
    "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
    "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
)

#: Names of the palm frames every body carries.
PALM_FRAMES = ("l_palm", "r_palm")


class JointLimitError(ValueError):
    """A trajectory leaves a joint's range; ``violations`` lists where."""

    def __init__(self, violations: list[LimitViolation]):
        self.violations = violations
        super().__init__(
            "joint angles beyond the limits: "
            + "; ".join(str(v) for v in violations)
        )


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


@dataclass(frozen=True)
class LimitViolation:
    """The worst excursion of one joint beyond its range in a trajectory."""

    joint: str
    time: float  #: seconds, at the worst frame
    amount: float  #: radians beyond the limit (positive)
    n_frames: int  #: frames beyond the limit

    def __str__(self) -> str:
        return (
            f"{self.joint} exceeds its limit by {np.rad2deg(self.amount):.2f} deg "
            f"at t = {self.time:.3f} s ({self.n_frames} frames)"
        )


class Body:
    """A fixed-base Pinocchio model whose 8 arm joints follow a trajectory.

    Parameters
    ----------
    model : pinocchio.Model
        Must contain the joints in ``joint_names`` and the frames in
        :data:`PALM_FRAMES`.
    base_height : float
        Height of the model's root above the floor, metres.
    posture : dict, optional
        Angles (radians, finite) of joints other than the ``joint_names``;
        unnamed joints stay at 0. An unknown joint is a ``KeyError``, a
        trajectory joint or an angle that is not a finite number a
        ``ValueError``.
    joint_names : tuple of str
        The trajectory's columns, in order.
    """

    def __init__(self, model, base_height, posture=None, joint_names=ARM_JOINTS):
        self.model = model
        self.data = model.createData()
        self.base_height = float(base_height)
        self.joint_names = tuple(joint_names)
        self._q_index = np.array([self._joint_q_index(n) for n in self.joint_names])
        self.lower = model.lowerPositionLimit[self._q_index].copy()
        self.upper = model.upperPositionLimit[self._q_index].copy()
        self.neutral = pin.neutral(model)
        for name, angle in (posture or {}).items():
            index = self._joint_q_index(name)
            if name in self.joint_names:
                raise ValueError(f"posture sets {name!r}, a joint of the trajectory "
                                 f"{self.joint_names}")
            self.neutral[index] = check_number(f"posture angle of {name!r}", angle,
                                               expected="a finite number of radians")
        self._palm_ids = [model.getFrameId(f) for f in PALM_FRAMES]
        missing = [f for f, i in zip(PALM_FRAMES, self._palm_ids, strict=True)
                   if i >= model.nframes]
        if missing:
            raise ValueError(f"the model has no palm frame {missing}")

    def _joint_q_index(self, name):
        if not self.model.existJointName(name):
            raise KeyError(f"unknown joint name {name!r}")
        return self.model.joints[self.model.getJointId(name)].idx_q

    def configuration(self, angles):
        """The full configuration ``(nq,)`` for one posture, ``(8,)`` arm angles (radians).

        Raises ``ValueError`` naming another shape or a value that is not finite.
        """
        angles = np.asarray(angles, dtype=float)
        if angles.shape != (len(self.joint_names),):
            raise ValueError(f"a posture must be ({len(self.joint_names)},) for joints "
                             f"{self.joint_names}; got shape {angles.shape}")
        return self._configuration(self.check_trajectory(angles)[0])

    def _configuration(self, angles):
        q = self.neutral.copy()
        q[self._q_index] = angles
        return q

    def check_trajectory(self, trajectory):
        """Return ``trajectory`` as a float ``(T, 8)`` array, or raise naming the problem."""
        trajectory = np.asarray(trajectory, dtype=float)
        if trajectory.ndim == 1:
            trajectory = trajectory[None, :]
        if trajectory.ndim != 2 or trajectory.shape[1] != len(self.joint_names):
            raise ValueError(
                f"a trajectory must be (T, {len(self.joint_names)}) for joints "
                f"{self.joint_names}; got shape {trajectory.shape}"
            )
        bad = ~np.isfinite(trajectory)
        if bad.any():
            t, j = np.argwhere(bad)[0]
            raise ValueError(
                f"trajectory has {trajectory[t, j]} in column {self.joint_names[j]!r} "
                f"at frame {t}"
            )
        return trajectory

    def palm_positions(self, trajectory):
        """Palm positions ``(T, 2, 3)`` in metres (left, right) for a ``(T, 8)`` trajectory."""
        trajectory = self.check_trajectory(trajectory)
        out = np.empty((len(trajectory), 2, 3))
        for t, angles in enumerate(trajectory):
            pin.forwardKinematics(self.model, self.data, self._configuration(angles))
            for k, fid in enumerate(self._palm_ids):
                out[t, k] = pin.updateFramePlacement(self.model, self.data, fid).translation
        out[..., 2] += self.base_height
        return out

    def palm_frames(self, angles):
        """World placements (``pin.SE3``) of the two palm frames for one ``(8,)`` posture.

        Raises ``ValueError`` as :meth:`configuration` does.
        """
        pin.forwardKinematics(self.model, self.data, self.configuration(angles))
        frames = [pin.updateFramePlacement(self.model, self.data, f).copy() for f in self._palm_ids]
        for f in frames:
            f.translation = f.translation + np.array([0.0, 0.0, self.base_height])
        return frames

    def limit_violations(self, trajectory, times):
        """The joints a ``(T, 8)`` trajectory drives beyond their limits, worst frame each."""
        trajectory = self.check_trajectory(trajectory)
        times = check_times(times, len(trajectory))
        excess = np.maximum(trajectory - self.upper, self.lower - trajectory)
        found = []
        for j, name in enumerate(self.joint_names):
            over = excess[:, j] > 0
            if over.any():
                worst = int(np.argmax(excess[:, j]))
                found.append(LimitViolation(name, float(times[worst]), float(excess[worst, j]),
                                            int(over.sum())))
        return found

    def enforce_limits(self, trajectory, times, clip=False):
        """Raise :class:`JointLimitError` on any excursion, or clip it when ``clip=True``."""
        if not isinstance(clip, bool):
            raise TypeError(f"clip must be True or False; got {clip!r}")
        trajectory = self.check_trajectory(trajectory)
        violations = self.limit_violations(trajectory, times)
        if violations and not clip:
            raise JointLimitError(violations)
        return np.clip(trajectory, self.lower, self.upper)
