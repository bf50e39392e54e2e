"""One grasp trial in contact simulation: does a motion hold and lift a box?

Huang 2013 Sec. III-A: "The motion that can hold a box and lift it vertically
without any slipping is considered to be a successful grasp." The paper ran
the iCub in Webots; we run a joint trajectory on the iCub in MuJoCo
(:mod:`robot.scene`) with a free box on a cylindrical stand and judge the
outcome with the thresholds of :class:`TrialSettings`.

Execution: the arms start at rest in the trajectory's first posture; the
position actuators follow the trajectory linearly interpolated to the
simulation step; after its last frame the last posture is held for
``hold_time``. The box is judged over that hold, in this order:

- "no contact": no arm ever touched the box;
- "lifted" (success): at the end both arms push on the box, it is off the
  stand and at least ``min_lift`` above its start; over the hold it moved at
  most ``max_slip`` relative to the palm midpoint, and since the final
  two-handed grip began it turned at most ``max_tilt`` relative to the palms;
  otherwise, held and raised, "slipped";
- "dropped": it was raised ``min_lift`` in both hands, then left them;
- "slipped": both arms still push on it but it was not raised;
- "knocked off": it travelled ``knock_distance`` sideways, fell, or tipped;
- "slipped" for any remaining touch that did not lift it;
- "unstable": non-finite state, a MuJoCo bad-acceleration warning, or a box
  faster than ``max_box_speed``; "penetrates at start": the arms overlap the
  box in the first posture (the box does not fit).

The tilt is measured against the palms, not the vertical: the 4-DOF arms
cannot keep the hands' orientation while lifting, so a firmly held box turns
with them (about 14 degrees in the scripted lift; the paper notes the same
rotation, Sec. III and Fig. 10). ``upright_tilt`` reports the absolute angle.
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass, field
from functools import cache, lru_cache

import mujoco
import numpy as np
import pinocchio as pin

from robot.estimate import check_times
from robot.icub import MODEL_NAME, load_icub
from robot.kinematics import LimitViolation
from robot.scene import BOX_DEPTH, BOX_HEIGHT, GraspScene, Physics

#: Outcomes of a trial; only "lifted" is a success. :func:`run_trial` raises for a box
#: out of reach; a search (:mod:`robot.confirmation`) records it as "out of reach".
REASONS = ("lifted", "no contact", "knocked off", "slipped", "dropped", "unstable",
           "penetrates at start", "out of reach")


@dataclass(frozen=True)
class Box:
    """A box: ``size`` (depth x, width y, height z) metres, ``mass`` kg, sliding ``friction``.

    The width along y, the squeeze axis, is what the paper calls the box size.
    """

    size: tuple = (BOX_DEPTH, 0.16, BOX_HEIGHT)
    mass: float = 0.15
    friction: float = 1.0

    def __post_init__(self):
        size = tuple(float(s) for s in np.ravel(self.size))
        if len(size) != 3:
            raise ValueError(f"Box.size must be (depth, width, height); got {self.size!r}")
        for axis, s in zip(("depth", "width", "height"), size, strict=True):
            if not (np.isfinite(s) and s > 0):
                raise ValueError(f"Box {axis} must be positive metres; got {s!r}")
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"Box.mass must be positive kg; got {self.mass!r}")
        if not (np.isfinite(self.friction) and self.friction >= 0):
            raise ValueError(f"Box.friction must be non-negative; got {self.friction!r}")
        object.__setattr__(self, "size", size)

    @classmethod
    def of_width(cls, width, **kwargs):
        """A box ``width`` metres wide with the standard depth and height."""
        return cls(size=(BOX_DEPTH, width, BOX_HEIGHT), **kwargs)

    @property
    def width(self):
        return self.size[1]


@dataclass(frozen=True)
class TrialSettings:
    """Every parameter of a trial: the physics and the success criteria."""

    physics: Physics = field(default_factory=Physics)
    hold_time: float = 1.0  #: seconds the last posture is held before judging
    min_lift: float = 0.02  #: metres the box must rise above its start
    max_slip: float = 0.005  #: metres of box motion relative to the palms in the hold
    max_tilt: float = np.deg2rad(10.0)  #: radians the box may turn in the hands
    knock_distance: float = 0.02  #: metres of horizontal box travel that count as knocked off
    max_box_speed: float = 5.0  #: metres per second; faster means the simulation blew up
    record_every: int = 10  #: simulation steps between recorded samples (judging uses them)
    clip: bool = False  #: clip joint angles beyond the limits instead of raising

    def __post_init__(self):
        for name in ("hold_time", "min_lift", "max_slip", "max_tilt", "knock_distance",
                     "max_box_speed"):
            if not getattr(self, name) > 0:
                value = getattr(self, name)
                raise ValueError(f"TrialSettings.{name} must be positive; got {value!r}")
        if int(self.record_every) < 1:
            raise ValueError(f"TrialSettings.record_every must be >= 1; got {self.record_every!r}")


@dataclass(frozen=True)
class TrialResult:
    """The outcome of one trial. Forces are the squeeze: the mean of the two arms'
    total normal force on the box, newtons."""

    success: bool
    reason: str  #: one of :data:`REASONS`
    lift: float  #: metres the box rose, at the end
    slip: float  #: metres of box motion relative to the palm midpoint over the hold
    tilt: float  #: radians the box turned relative to the left palm in the final two-handed hold
    upright_tilt: float  #: radians between the box's z axis and the vertical, at the end
    max_force: float  #: N, over the whole trial
    mean_force: float  #: N, over the hold
    violations: tuple[LimitViolation, ...] = ()  #: joint-limit excursions (when clipped)
    times: np.ndarray = field(default=None, repr=False)  #: (n,) s, recorded samples
    box_position: np.ndarray = field(default=None, repr=False)  #: (n, 3) m
    box_tilt: np.ndarray = field(default=None, repr=False)  #: (n,) rad from upright
    force: np.ndarray = field(default=None, repr=False)  #: (n, 2) N, left and right arm


def scene_for(physics: Physics | None = None, model_name: str = MODEL_NAME) -> GraspScene:
    """The compiled scene for ``physics`` (default :class:`Physics`), built once per process."""
    return _scene(physics or Physics(), model_name)


@lru_cache(maxsize=4)
def _scene(physics, model_name):
    return GraspScene(model_name, physics)


@cache
def _body():
    return load_icub()


@cache
def arm_reach():
    """Shoulder positions (2, 3) and the largest shoulder-to-palm distance, metres."""
    body = _body()
    rng = np.random.default_rng(0)
    angles = rng.uniform(body.lower, body.upper, size=(4000, 8))
    palms = body.palm_positions(angles)
    zero = body.configuration(np.zeros(8))
    pin.forwardKinematics(body.model, body.data, zero)
    shoulders = np.array([body.data.oMi[body.model.getJointId(n)].translation
                          for n in ("l_shoulder_pitch", "r_shoulder_pitch")])
    shoulders[:, 2] += body.base_height
    reach = np.linalg.norm(palms - shoulders, axis=2).max()
    return shoulders, float(reach)


def check_placement(box: Box, centre):
    """Return ``centre`` as a (3,) array, or raise naming it if the box cannot be placed there."""
    centre = np.asarray(centre, dtype=float)
    if centre.shape != (3,) or not np.isfinite(centre).all():
        raise ValueError(f"box centre must be 3 finite metres; got {centre!r}")
    if centre[2] - box.size[2] / 2 <= 0:
        raise ValueError(
            f"box centre height {centre[2]:.3f} m puts the box bottom below the floor "
            f"(box height {box.size[2]:.3f} m)"
        )
    shoulders, reach = arm_reach()
    faces = centre + np.array([[0, -box.width / 2, 0], [0, box.width / 2, 0]])
    distance = np.linalg.norm(faces - shoulders, axis=1)
    if distance.max() > reach:
        raise ValueError(
            f"box at centre {np.round(centre, 3).tolist()} m, width {box.width:.3f} m is out of "
            f"reach: a face is {distance.max():.3f} m from its shoulder, the arm reaches "
            f"{reach:.3f} m"
        )
    return centre


def _angle(rotation):
    """Rotation angle (radians) of a 3x3 rotation matrix."""
    return float(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1.0, 1.0)))


@contextlib.contextmanager
def _mujoco_warnings():
    """Collect MuJoCo's warnings in a list instead of its log file in the working directory."""
    previous = mujoco.get_mju_user_warning()
    messages = []
    mujoco.set_mju_user_warning(messages.append)
    try:
        yield messages
    finally:
        mujoco.set_mju_user_warning(previous)


def _box_contacts(scene: GraspScene, force_buffer):
    """Normal forces (left arm, right arm) on the box and whether it touches the stand."""
    m, d = scene.model, scene.data
    left = right = 0.0
    on_stand = False
    for i in range(d.ncon):
        g1, g2 = d.contact.geom[i]
        if scene.box_geom not in (g1, g2):
            continue
        other = g2 if g1 == scene.box_geom else g1
        if other == scene.stand_geom:
            on_stand = True
            continue
        mujoco.mj_contactForce(m, d, i, force_buffer)
        if other in scene.left_geoms:
            left += force_buffer[0]
        elif other in scene.right_geoms:
            right += force_buffer[0]
    return left, right, on_stand


def run_trial(trajectory, times, box: Box, centre, *, settings: TrialSettings | None = None,
              scene: GraspScene | None = None, observer=None) -> TrialResult:
    """Execute a ``(T, 8)`` joint trajectory (radians, at ``times`` seconds) on a box.

    ``centre`` (3,) metres is where the box centre starts, in the floor frame;
    the stand fills the space below it. Raises ``ValueError`` for a bad
    trajectory, box or placement, and :class:`~robot.kinematics.JointLimitError`
    for angles beyond the iCub's limits unless ``settings.clip``. A simulation
    that blows up is a failure with reason "unstable", not an exception.
    ``observer(time, scene)``, if given, is called at every recorded sample
    (``time`` in seconds since the trajectory's first frame), e.g. to render.
    """
    settings = settings or TrialSettings()
    if not isinstance(box, Box):
        raise TypeError(f"box must be a robot.grasp.Box; got {type(box).__name__}")
    body = _body()
    trajectory = body.check_trajectory(trajectory)
    times = check_times(times, len(trajectory))
    violations = tuple(body.limit_violations(trajectory, times))
    trajectory = body.enforce_limits(trajectory, times, clip=settings.clip)
    centre = check_placement(box, centre)
    scene = scene or scene_for(settings.physics)
    m, d = scene.model, scene.data
    scene.place_box(box.size, box.mass, box.friction, centre)
    scene.reset(trajectory[0])

    dt = m.opt.timestep
    end = times[-1] - times[0]
    n_steps = int(np.ceil((end + settings.hold_time) / dt))
    step_times = np.arange(1, n_steps + 1) * dt
    ctrl = np.column_stack([np.interp(step_times, times - times[0], q) for q in trajectory.T])

    buffer = np.zeros(6)
    left, right, _ = _box_contacts(scene, buffer)
    if left or right:
        return _result("penetrates at start", violations, [], settings, end)
    box_qpos = slice(scene.box_qpos, scene.box_qpos + 7)
    box_qvel = slice(m.jnt_dofadr[m.body_jntadr[scene.box_body]],
                     m.jnt_dofadr[m.body_jntadr[scene.box_body]] + 3)
    samples = []
    reason = None
    with _mujoco_warnings() as messages:
        for k in range(n_steps):
            d.ctrl[:] = ctrl[k]
            mujoco.mj_step(m, d)
            if (k + 1) % settings.record_every and k + 1 != n_steps:
                continue
            qbox = d.qpos[box_qpos]
            if (not np.isfinite(d.qpos).all() or d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
                    or np.linalg.norm(d.qvel[box_qvel]) > settings.max_box_speed):
                reason = "unstable"
                break
            left, right, on_stand = _box_contacts(scene, buffer)
            palm_mid = d.site_xpos[scene.palm_sites].mean(axis=0)
            box_in_palm = d.site_xmat[scene.palm_sites[0]].reshape(3, 3).T @ d.xmat[
                scene.box_body].reshape(3, 3)
            samples.append((d.time, *qbox[:3], np.arccos(np.clip(d.xmat[scene.box_body][8], -1, 1)),
                            left, right, on_stand, *palm_mid, *box_in_palm.ravel()))
            if observer is not None:
                observer(d.time, scene)
    if messages and reason != "unstable":
        warnings.warn(f"MuJoCo warned during a trial: {sorted(set(messages))}", RuntimeWarning,
                      stacklevel=2)
    return _result(reason, violations, samples, settings, end, start=centre)


def _result(reason, violations, samples, settings, end, start=None):
    nan = float("nan")
    if not samples:
        return TrialResult(False, reason, nan, nan, nan, nan, 0.0, 0.0, violations)
    s = np.array(samples, dtype=float)
    t, pos, tilt, force, on_stand = s[:, 0], s[:, 1:4], s[:, 4], s[:, 5:7], s[:, 7]
    palm_mid, box_in_palm = s[:, 8:11], s[:, 11:20].reshape(-1, 3, 3)
    hold = t >= end - 1e-9
    if not hold.any():
        hold[-1] = True
    lift = float(pos[-1, 2] - start[2])
    rel = pos[hold] - palm_mid[hold]
    slip = float(np.linalg.norm(rel[-1] - rel[0]))
    apart = np.flatnonzero(~(force > 0).all(axis=1))
    grip = apart[-1] + 1 if len(apart) else 0  # start of the final two-handed hold
    turned = _angle(box_in_palm[grip].T @ box_in_palm[-1]) if grip < len(t) else 0.0
    squeeze = force.mean(axis=1)
    touched = (force > 0).any()
    held = bool(force[-1, 0] > 0 and force[-1, 1] > 0 and not on_stand[-1])
    if reason is None:
        lifted_while_held = ((pos[:, 2] - start[2] >= settings.min_lift)
                             & (force > 0).all(axis=1)).any()
        travelled = np.linalg.norm(pos[-1, :2] - start[:2])
        if not touched:
            reason = "no contact"
        elif held and lift >= settings.min_lift:
            ok = slip <= settings.max_slip and turned <= settings.max_tilt
            reason = "lifted" if ok else "slipped"
        elif lifted_while_held and not held:
            reason = "dropped"
        elif (force[-1] > 0).all():  # in both hands, but not raised: they slid along it
            reason = "slipped"
        elif (travelled > settings.knock_distance or lift < -settings.knock_distance
              or tilt[-1] > settings.max_tilt):
            reason = "knocked off"
        else:
            reason = "slipped"
    return TrialResult(
        success=reason == "lifted", reason=reason, lift=lift, slip=slip, tilt=turned,
        upright_tilt=float(tilt[-1]),
        max_force=float(squeeze.max()), mean_force=float(squeeze[hold].mean()),
        violations=violations, times=t, box_position=pos, box_tilt=tilt, force=force,
    )
