"""One grasp trial in contact simulation: does a motion hold and lift a box?

Huang 2013 Sec. III-A: "The motion that can hold a box and lift it vertically
without any slipping is considered to be a successful grasp." The paper ran
the iCub in Webots; we run a joint trajectory on the iCub in MuJoCo
(:mod:`robot.scene`) with a free :class:`Box` resting on a :class:`Stand`.

Simulating and judging are separate. :func:`simulate` runs the trial and
returns a :class:`TrialRecord` of samples (box pose, palm positions, contact
forces between the hands, arms, body, box, stand and floor); :func:`judge`
decides the outcome from the record and the thresholds of
:class:`TrialSettings`, so a threshold can be moved and every recorded trial
re-judged without simulating again. :func:`run_trial` does both, and keeps with
its result the record's :class:`TrialFeatures` (:func:`features`): the per-sample
series that the tests, :mod:`robot.palm_arrival` and :mod:`robot.support` read, a
fifth of the record's size (the palm frames, palm points and box frames are
reduced to the slip, turn and tilt they give).

Execution: the arms start at rest in the trajectory's first posture; their
servos follow the trajectory linearly interpolated; after its last frame the
last posture is held for ``hold_time``. A trial stops early only when the box
touches the floor (it fell: no threshold can make that a success, and every
sample until then is kept) or the simulation blows up.

The success test, Huang's sentence made measurable (``judge``), restated from
the paper's words before any table was computed (``TrialSettings.test =
"restated"``, the default):

- *held*: both hand links (not the forearms or upper arms) touch the box in
  every sample from the **grip** to the end. The grip is the start of the final
  uninterrupted two-palm contact; the box still rests on the stand in the sample
  before it at the latest, so the palms took it from the stand (a squeeze that
  lifts the box in the very sample in which both palms first touch counts);
- **lift-off** is the first sample from the grip on with no box-stand contact;
- *without any slipping*, measured from lift-off: neither palm point moves more
  than ``max_slip`` over the box (its position in the box's own frame), and the
  box turns at most ``max_turn`` relative to each palm. The box may turn with
  the hands: the paper's own box "may rotate some angle after lifting"
  (Sec. III), as the wrists give;
- *lift it*: the box is raised at least ``min_lift`` above its start, held in
  both palms and off the stand, and stays so through the final ``min_hold``
  seconds.

The reason of a failure is the first thing that went wrong: a box never raised
``min_lift`` is "not raised" even if it also slipped; of a raised box, the
first of slipping and turning in time.

The test the project used before (``test = "absolute tilt"``) is kept for
comparison: slip measured from the grip (while the box may still sit on the
stand, so a squeeze settling the box counts as slip), the box's absolute tilt
from the world vertical limited to ``max_tilt``, and the grip required to start
while the box rests on the stand. :class:`TrialResult` reports both tests'
measures whichever decides the verdict.

Every outcome is one of :data:`REASONS`.
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass, field
from functools import cache, lru_cache

import mujoco
import numpy as np
import pinocchio as pin

from robot.checks import check_centre, check_number
from robot.icub import MODEL_NAME, load_icub
from robot.kinematics import LimitViolation, check_times
from robot.scene import BOX_DEPTH, BOX_HEIGHT, GraspScene, Physics, check_physics, check_type

#: Every outcome of a trial with its definition, in the order :func:`judge` tests
#: them; only "lifted" is a success.
REASONS = {
    "penetrates at start": "the robot overlaps the box in the first posture (the box does "
                           "not fit)",
    "unstable": "the simulation blew up: a MuJoCo bad-state warning (non-finite or huge "
                "position, velocity or acceleration) or a box faster than max_box_speed",
    "out of reach": "the box cannot be placed where the arms could reach it "
                    "(:func:`trial` only; run_trial raises)",
    "lifted": "the success test of the module docstring holds",
    "hit the stand": "the robot touched the stand while the box still rested on it",
    "no contact": "the robot never touched the box",
    "dropped": "the box was raised min_lift in both palms, then left them",
    "knocked off": "the box left the palms (or was never in both) and fell more than "
                   "knock_distance below its start",
    "not in the palms": "the box is not held by both palms from a grip that took it from "
                        "the stand to the end (e.g. held between the forearms)",
    "not raised": "held, but never raised min_lift above its start in both palms off the "
                  "stand, or not kept there through the final min_hold seconds",
    "slipped": "raised and held, but a palm moved more than max_slip over the box (from "
               "lift-off; from the grip in the absolute-tilt test)",
    "turned in the palms": "raised and held, but the box turned more than max_turn "
                           "relative to a palm from lift-off (restated test only)",
    "tilted": "held without slipping, but the box leaned more than max_tilt from the world "
              "vertical (absolute-tilt test only)",
}

#: The success tests :func:`judge` can apply (``TrialSettings.test``): the one restated
#: from the paper's words (the headline) and the absolute-tilt test used before it.
TESTS = ("restated", "absolute tilt")

#: Columns of :attr:`TrialRecord.force`: (category, category) pairs of :data:`CATEGORIES`.
FORCE_PAIRS = (
    ("box", "left hand"), ("box", "right hand"), ("box", "left arm"), ("box", "right arm"),
    ("box", "body"), ("box", "stand"), ("box", "floor"),
    ("stand", "left hand"), ("stand", "right hand"), ("stand", "left arm"),
    ("stand", "right arm"), ("stand", "body"),
)
_COLUMN = {pair: k for k, pair in enumerate(FORCE_PAIRS)}
_ROBOT = ("left hand", "right hand", "left arm", "right arm", "body")
#: Most simulation steps of one trial: 200 s at the default 2 ms step, about 15 s of CPU
#: here. The project's motions last at most 6.3 s (the scripted grasp; the demonstrations
#: 4.7 s, the motions generated from them their mean length), under 8 s with the 1.5 s
#: hold: 8000 steps at the robustness study's 1 ms, so a 0.1 ms step still fits. A trial
#: far longer was given times in ms, or a hold_time, timestep or record_every that would
#: run for hours or fill the memory.
MAX_STEPS = 100_000


def _floats(value):
    """``value`` flattened to a tuple of floats; () if it is not numbers."""
    try:
        return tuple(float(v) for v in np.ravel(value))
    except (TypeError, ValueError):
        return ()


@dataclass(frozen=True)
class Box:
    """A box: ``size`` (depth x, width y, height z) metres, ``mass`` kg, sliding ``friction``.

    The width along y, the squeeze axis, is what the paper calls the box size.
    """

    size: tuple = (BOX_DEPTH, 0.16, BOX_HEIGHT)
    mass: float = 0.15
    friction: float = 1.0

    def __post_init__(self):
        size = _floats(self.size)
        if len(size) != 3:
            raise ValueError(f"Box.size must be (depth, width, height); got {self.size!r}")
        for axis, s in zip(("depth", "width", "height"), size, strict=True):
            check_number(f"Box {axis}", s, above=0, expected="positive metres")
        check_number("Box.mass", self.mass, above=0, scalar_arrays=True, expected="positive kg")
        check_number("Box.friction", self.friction, at_least=0, scalar_arrays=True,
                     expected="non-negative")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "mass", float(self.mass))
        object.__setattr__(self, "friction", float(self.friction))

    @classmethod
    def of_width(cls, width, **kwargs):
        """A box ``width`` metres wide with the standard depth and height."""
        return cls(size=(BOX_DEPTH, width, BOX_HEIGHT), **kwargs)

    @property
    def width(self):
        return self.size[1]


@dataclass(frozen=True)
class Stand:
    """The stand: a rectangular pillar from the floor up to the box's bottom face.

    ``position`` (x, y) metres is its axis in the floor frame; ``top`` (depth
    x, width y) metres its cross-section. Its height is not a field: it
    follows from the box bottom. The default top is 4 cm wide along the
    squeeze axis, narrower than the narrowest box of
    :data:`robot.confirmation.SIZE_RANGE` (5 cm), so palms that close on a box
    cannot land on the stand; it is 6 cm deep, half the box depth, so the box
    rests on it stably.
    """

    position: tuple = (-0.28, 0.0)
    top: tuple = (0.06, 0.04)

    def __post_init__(self):
        position, top = _floats(self.position), _floats(self.top)
        if len(position) != 2 or not np.isfinite(position).all():
            raise ValueError(
                f"Stand.position must be 2 finite metres (x, y); got {self.position!r}")
        if len(top) != 2 or not (np.isfinite(top).all() and min(top) > 0):
            raise ValueError(
                f"Stand.top must be 2 positive metres (depth, width); got {self.top!r}")
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "top", top)

    @classmethod
    def under(cls, centre, **kwargs):
        """A stand whose axis is under a box ``centre`` (3,) metres."""
        return cls(position=tuple(np.asarray(centre, dtype=float)[:2]), **kwargs)


@dataclass(frozen=True)
class TrialSettings:
    """Every parameter of a trial: the physics, the simulation, and the success thresholds.

    The thresholds were fixed before any table was computed, from the robot's
    size, the demonstrations and the paper's words (not tuned to a result):

    - ``min_lift`` = 3 cm: half the demonstrated 10 cm lift (robot.demonstrator)
      scaled by body height to the iCub (10 cm x 1.04 / 1.75 = 5.9 cm). The
      trajectories are joint angles, so the demonstrated lift shrinks with the
      arms; half of it is a lift clearly made by the motion, not by a squeeze
      pushing the box up a few millimetres.
    - ``max_slip`` = 1 cm: "without any slipping", allowing for what a soft
      contact model does to a firmly held box (millimetres of creep, and of
      give as the squeeze builds up), a third of ``min_lift``: a box that slid
      further has given a large part of its lift back to the palms.
    - ``max_tilt`` = 15 deg (absolute-tilt test only): "lift it vertically". The 4-DOF arms turn the
      hands as they lift, and the paper reports the same ("the box may rotate
      some angle after lifting", Sec. III, Fig. 10); 15 deg tilts the 12 cm
      deep box's ends by +-1.6 cm, so every corner of a box raised ``min_lift``
      is still above where it started. That argument alone would allow up to
      about 27 deg; 15 deg is a round value below it, not derived. It is close
      to what the scripted nominal grasp reaches (14.5 deg in the hold,
      ``tests/robot/test_grasp.py``): a limit 4 % lower fails that grasp, so verdicts
      near the limit are fragile and the +-50 % threshold study matters most here.
    - ``max_turn`` = 15 deg (restated test): the same 15 deg, now of the box relative to
      the palms from lift-off. A box firmly held turns with the hands (the paper's does,
      Sec. III); one that turns between the palms pivots on its contacts, which is slip.
    - ``min_hold`` = 1 s: the demonstrations hold the box at least 0.5 s; the
      robot must hold it twice that, long enough for a box that creeps out to
      show it. The simulation runs ``hold_time`` = 1.5 s past the trajectory,
      so ``min_hold`` up to +50 % can be re-judged from the record.
    - ``knock_distance`` = 2 cm: a box this far below its start has left the
      stand (only names the failure "knocked off").
    """

    physics: Physics = field(default_factory=Physics)
    hold_time: float = 1.5  #: seconds simulated after the trajectory's last frame
    min_lift: float = 0.03  #: metres the box must be above its start during the final hold
    max_slip: float = 0.01  #: metres the palms may move over the box (from lift-off)
    max_turn: float = float(np.deg2rad(15.0))  #: radians the box may turn relative to a palm
    max_tilt: float = float(np.deg2rad(15.0))  #: radians from the world vertical, from the grip
    min_hold: float = 1.0  #: seconds the box must be held raised at the end
    knock_distance: float = 0.02  #: metres below its start that count as fallen off
    max_box_speed: float = 5.0  #: metres per second; faster means the simulation blew up
    record_every: int = 20  #: steps between recorded samples (40 ms), one control block
    clip: bool = False  #: clip joint angles beyond the limits instead of raising
    test: str = "restated"  #: the success test :func:`judge` applies, one of :data:`TESTS`

    def __post_init__(self):
        for name in ("hold_time", "min_lift", "max_slip", "max_turn", "max_tilt", "min_hold",
                     "knock_distance", "max_box_speed"):
            check_number(f"TrialSettings.{name}", getattr(self, name), above=0,
                         scalar_arrays=True)
        for name in ("max_turn", "max_tilt"):
            if getattr(self, name) >= np.pi / 2:
                raise ValueError(f"TrialSettings.{name} is radians, below pi/2 (a box turned "
                                 f"on its side is not held upright); got "
                                 f"{getattr(self, name)!r}: degrees?")
        if self.test not in TESTS:
            raise ValueError(f"TrialSettings.test must be one of {TESTS}; got {self.test!r}")
        if self.min_hold > self.hold_time:
            raise ValueError(f"TrialSettings.min_hold ({self.min_hold} s) cannot exceed the "
                             f"simulated hold_time ({self.hold_time} s)")
        check_type("TrialSettings.physics", self.physics, Physics)
        check_number("TrialSettings.record_every", self.record_every, at_least=1, integer=True,
                     scalar_arrays=True, expected="an integer >= 1")
        if not isinstance(self.clip, bool):
            raise ValueError(f"TrialSettings.clip must be True or False; got {self.clip!r}")


@dataclass(frozen=True)
class TrialRecord:
    """What :func:`simulate` recorded: everything :func:`judge` needs, ``n`` samples.

    Samples are taken every ``record_every`` steps; each holds the state at
    which that step's contacts were computed.
    """

    start: np.ndarray  #: (3,) m, the box centre at rest on the stand
    box: Box
    stand: Stand
    trajectory_end: float  #: s from the first frame: the hold starts here
    planned_end: float  #: s, trajectory_end + hold_time: where the trial ends unless stopped
    stopped: str | None  #: "unstable", "box on the floor", or None (ran to planned_end)
    penetrates: bool  #: the robot overlapped the box in the first posture
    violations: tuple[LimitViolation, ...]  #: joint-limit excursions of the trajectory
    times: np.ndarray = field(repr=False)  #: (n,) s from the first frame
    box_position: np.ndarray = field(repr=False)  #: (n, 3) m
    box_rotation: np.ndarray = field(repr=False)  #: (n, 3, 3), box frame in the floor frame
    palms: np.ndarray = field(repr=False)  #: (n, 2, 3) m, left and right palm points
    palm_rotation: np.ndarray = field(repr=False)  #: (n, 2, 3, 3), palm frames in the floor frame
    force: np.ndarray = field(repr=False)  #: (n, len(FORCE_PAIRS)) N, normal forces

    def pair(self, a, b) -> np.ndarray:
        """The ``(n,)`` normal force (N) between categories ``a`` and ``b``."""
        return self.force[:, _COLUMN[(a, b)] if (a, b) in _COLUMN else _COLUMN[(b, a)]]


@dataclass(frozen=True)
class TrialFeatures:
    """What :func:`judge` reads of a :class:`TrialRecord`, ``n`` samples (:func:`features`).

    Every series is computed sample by sample as :func:`judge` computed it from the
    record, so a test judged on the features gives the record's verdict and measures bit
    for bit. The grip and lift-off depend on contacts only, not on a threshold, so the
    palm travel and the box's turn are kept from those samples on.
    """

    box: Box
    trajectory_end: float  #: s from the first frame: the hold starts here
    planned_end: float  #: s, trajectory_end + hold_time
    stopped: str | None  #: as :attr:`TrialRecord.stopped`
    penetrates: bool  #: the robot overlapped the box in the first posture
    violations: tuple[LimitViolation, ...]  #: joint-limit excursions of the trajectory
    grip: int | None  #: :func:`grip_index`
    liftoff: int | None  #: first sample from the grip on without box-stand contact
    times: np.ndarray = field(repr=False)  #: (n,) s from the first frame
    rise: np.ndarray = field(repr=False)  #: (n,) m, box centre height above its start
    shift: np.ndarray = field(repr=False)  #: (n,) m, box centre's horizontal move from its start
    tilt: np.ndarray = field(repr=False)  #: (n,) rad, the box's axis from the world vertical
    force: np.ndarray = field(repr=False)  #: (n, len(FORCE_PAIRS)) N, normal forces
    grip_travel: np.ndarray = field(repr=False)  #: (n - grip,) m, palm travel from the grip
    travel: np.ndarray = field(repr=False)  #: (n - liftoff,) m, palm travel from lift-off
    turned: np.ndarray = field(repr=False)  #: (n - liftoff,) rad, box turn in the palms

    def pair(self, a, b) -> np.ndarray:
        """The ``(n,)`` normal force (N) between categories ``a`` and ``b``."""
        return self.force[:, _COLUMN[(a, b)] if (a, b) in _COLUMN else _COLUMN[(b, a)]]


@dataclass(frozen=True)
class TrialResult:
    """The outcome of one trial, as :func:`judge` decided it from ``record``.

    Both tests' measures are reported whichever test decided ``success`` and
    ``reason``. The squeeze force is the mean of the two palms' normal forces on
    the box. Values that need a grip (``grip_slip``, ``tilt``) are nan without
    one; those measured from lift-off (``slip``, ``turn``) are nan without a lift-off.
    """

    success: bool
    reason: str  #: one of :data:`REASONS`
    lift: float  #: m, the lowest box height above its start over the final min_hold (nan: none)
    slip: float  #: m, the farthest either palm point moved over the box from lift-off on
    turn: float  #: rad, the largest turn of the box relative to a palm from lift-off on
    tilt: float  #: rad, the largest angle of the box's axis from the vertical from the grip on
    grip_slip: float  #: m, the farthest either palm point moved over the box from the grip on
    max_force: float  #: N, squeeze, over the whole trial
    mean_force: float  #: N, squeeze, over the final min_hold
    hand_stand: bool  #: a hand link touched the stand
    arm_stand: bool  #: a forearm or upper arm touched the stand
    violations: tuple[LimitViolation, ...] = ()  #: joint-limit excursions (when clipped)
    record: TrialFeatures | None = field(default=None, repr=False)  #: what was judged


def _settings(settings) -> TrialSettings:
    """``settings``, or the default :class:`TrialSettings` for None; ``TypeError`` naming
    anything else."""
    return TrialSettings() if settings is None else check_type("settings", settings,
                                                               TrialSettings)


def failure(reason, violations=()) -> TrialResult:
    """A failed result with nothing recorded (e.g. "out of reach")."""
    nan = float("nan")
    return TrialResult(False, reason, nan, nan, nan, nan, nan, 0.0, 0.0, False, False,
                       tuple(violations))


def scene_for(physics: Physics | None = None, model_name: str = MODEL_NAME,
              collisions: str = "filtered") -> GraspScene:
    """The compiled scene for ``physics`` (default :class:`Physics`), configured for it;
    ``collisions`` as :class:`~robot.scene.GraspScene` takes it.

    One scene per process serves every physics with the same
    :meth:`~robot.scene.Physics.structural` part (e.g. all solver variants): each
    compiled model holds the iCub's meshes (about 50 MB) and takes about a second to
    build. A later call for another such physics reconfigures the same scene;
    :func:`simulate` configures the scene it runs on. Raises ``TypeError`` unless
    ``physics`` is a :class:`Physics` or None.
    """
    physics = check_physics(physics)
    scene = _scene(physics.structural(), model_name, collisions)
    scene.configure(physics)
    return scene


#: the default structure, servo-held joints and compliant wrists, filtered and unfiltered
@lru_cache(maxsize=6)
def _scene(structure, model_name, collisions):
    return GraspScene(model_name, structure, collisions=collisions)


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
    """Return ``centre`` as a (3,) array, or raise ``ValueError`` naming it unless it is 3
    finite metres (:func:`robot.checks.check_centre`) where the box can be placed (above the floor,
    within the arms' reach)."""
    centre = check_centre(centre)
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


def check_stand(box: Box, centre, stand: Stand):
    """Raise naming the problem unless the box at ``centre`` rests on ``stand``'s top
    (its centre above the top) and is wider than the top."""
    check_type("stand", stand, Stand)
    offset = np.abs(np.asarray(centre, dtype=float)[:2] - stand.position)
    if (offset > np.asarray(stand.top) / 2).any():
        raise ValueError(
            f"box centre {np.round(centre, 3).tolist()} m is not above the stand's top "
            f"{stand.top} m at {stand.position} m"
        )
    if stand.top[1] >= box.width:
        raise ValueError(
            f"the stand's top ({stand.top[1]:.3f} m wide) is not narrower than the box "
            f"({box.width:.3f} m): the palms could land on it"
        )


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


def simulate(trajectory, times, box: Box, centre, *, stand: Stand | None = None,
             settings: TrialSettings | None = None, scene: GraspScene | None = None,
             observer=None) -> TrialRecord:
    """Execute a ``(T, 8)`` joint trajectory (radians, at ``times`` seconds) on a box.

    ``centre`` (3,) metres is where the box centre starts, in the floor frame,
    on ``stand`` (default: :meth:`Stand.under` the centre). Raises
    ``ValueError`` for a bad trajectory, box or placement, and
    :class:`~robot.kinematics.JointLimitError` for angles beyond the iCub's
    limits unless ``settings.clip``. ``observer(time, scene)``, if given, is
    called at every recorded sample (``time`` in seconds since the
    trajectory's first frame), e.g. to render. A ``scene`` passed in is configured
    for ``settings.physics`` (:meth:`~robot.scene.GraspScene.configure`). Raises
    ``TypeError`` for a ``settings``, ``box``, ``stand`` or ``scene`` of the wrong type,
    and ``ValueError`` for a trial of more than :data:`MAX_STEPS` simulation steps.
    """
    settings = _settings(settings)
    check_type("box", box, Box)
    if observer is not None and not callable(observer):
        raise TypeError(f"observer must be callable(time, scene) or None; got {observer!r}")
    body = _body()
    trajectory = body.check_trajectory(trajectory)
    if len(trajectory) < 2:
        raise ValueError(f"a trajectory needs at least 2 frames; got {len(trajectory)}")
    times = check_times(times, len(trajectory))
    end = float(times[-1] - times[0])
    every = int(settings.record_every)
    dt = float(settings.physics.timestep)  # s; configure sets m.opt.timestep to it below
    n_blocks = np.ceil((end + settings.hold_time) / (dt * every))
    if not n_blocks * every <= MAX_STEPS:
        raise ValueError(
            f"a trial of {end:g} s of trajectory plus hold_time {settings.hold_time:g} s at "
            f"timestep {dt:g} s (record_every {every} steps) takes {n_blocks * every:.3g} "
            f"steps, more than MAX_STEPS = {MAX_STEPS}: are the times in seconds?")
    violations = tuple(body.limit_violations(trajectory, times))
    trajectory = body.enforce_limits(trajectory, times, clip=settings.clip)
    centre = check_placement(box, centre)
    stand = Stand.under(centre) if stand is None else stand
    check_stand(box, centre, stand)
    if scene is None:
        scene = scene_for(settings.physics)
    else:
        check_type("scene", scene, GraspScene).configure(settings.physics)
    m, d = scene.model, scene.data
    knots = np.arange(int(n_blocks) + 1) * dt * every
    setpoints = np.column_stack([np.interp(knots, times - times[0], q) for q in trajectory.T])
    velocities = np.diff(setpoints, axis=0) / (dt * every)  # intvelocity servos integrate these

    samples = []
    stopped = None
    table = scene.pair_table(FORCE_PAIRS)
    floor = _COLUMN["box", "floor"]
    # MuJoCo resets a state that went non-finite and counts it in these warnings.
    bad = [d.warning[w] for w in (mujoco.mjtWarning.mjWARN_BADQPOS,
                                  mujoco.mjtWarning.mjWARN_BADQVEL,
                                  mujoco.mjtWarning.mjWARN_BADQACC)]
    box_speed = d.qvel[scene.box_dof:scene.box_dof + 3]
    limit = settings.max_box_speed ** 2
    ctrl, xpos, xmat = d.ctrl[:len(trajectory.T)], d.xpos, d.xmat
    site_xpos, site_xmat = d.site_xpos, d.site_xmat
    box_body, palm_sites = scene.box_body, scene.palm_sites
    # Every MuJoCo call of the trial (mj_setConst, mj_forward, mj_step) warns into this
    # list, never into MUJOCO_LOG.TXT in the working directory.
    with _mujoco_warnings() as messages:
        scene.place(box.size, box.mass, box.friction, centre, stand.top, stand.position)
        scene.reset(trajectory[0])
        forces = scene.contact_forces(table, len(FORCE_PAIRS))
        penetrates = bool(forces[[_COLUMN["box", c] for c in _ROBOT]].any())
        for velocity in velocities if not penetrates else ():
            ctrl[:] = velocity
            mujoco.mj_step(m, d, every)
            if bad[0].number or bad[1].number or bad[2].number or not (
                    box_speed @ box_speed <= limit):  # False for nan too
                stopped = "unstable"
                break
            force = scene.contact_forces(table, len(FORCE_PAIRS))
            samples.append((d.time - dt, xpos[box_body].copy(), xmat[box_body].copy(),
                            site_xpos[palm_sites], site_xmat[palm_sites], force))
            if observer is not None:
                observer(d.time, scene)
            if force[floor] > 0:
                stopped = "box on the floor"
                break
    if messages and stopped != "unstable":
        warnings.warn(f"MuJoCo warned during a trial: {sorted(set(messages))}",
                      RuntimeWarning, stacklevel=2)
    n = len(samples)
    columns = list(zip(*samples, strict=True)) if n else [()] * 6
    return TrialRecord(
        start=centre, box=box, stand=stand, trajectory_end=end,
        planned_end=float(knots[-1]), stopped=stopped, penetrates=penetrates,
        violations=violations,
        times=np.array(columns[0], dtype=float),
        box_position=np.array(columns[1], dtype=float).reshape(n, 3),
        box_rotation=np.array(columns[2], dtype=float).reshape(n, 3, 3),
        palms=np.array(columns[3], dtype=float).reshape(n, 2, 3),
        palm_rotation=np.array(columns[4], dtype=float).reshape(n, 2, 3, 3),
        force=np.array(columns[5], dtype=float).reshape(n, len(FORCE_PAIRS)),
    )


def grip_index(record: TrialRecord) -> int | None:
    """Index of the first sample of the final uninterrupted two-palm contact, or None.

    None when the palms do not both touch the box in the last sample, or the
    trial stopped early.
    """
    palms = (record.pair("box", "left hand") > 0) & (record.pair("box", "right hand") > 0)
    if record.stopped or not len(palms) or not palms[-1]:
        return None
    apart = np.flatnonzero(~palms)
    return int(apart[-1] + 1) if len(apart) else 0


def final_hold(record: TrialRecord, min_hold: float) -> np.ndarray:
    """``(n,)`` bool: the samples of the record's last ``min_hold`` seconds, on which
    :func:`judge` judges the lift; none if the trial stopped early."""
    t = record.times
    if not len(t) or record.stopped:
        return np.zeros(len(t), dtype=bool)
    check_number("min_hold", min_hold, above=0, scalar_arrays=True)
    return t >= t[-1] - min_hold + 1e-9


def _palm_travel(record: TrialRecord, start: int) -> np.ndarray:
    """``(n - start,)`` m: the farther palm's distance over the box from where it was at
    sample ``start`` (each palm point in the box's own frame)."""
    offset = record.palms[start:] - record.box_position[start:, None]
    local = np.einsum("nji,nkj->nki", record.box_rotation[start:], offset)
    return np.linalg.norm(local - local[0], axis=2).max(axis=1)


def _turn(record: TrialRecord, start: int) -> np.ndarray:
    """``(n - start,)`` rad: the larger turn of the box relative to either palm frame since
    sample ``start`` (the angle of the change of the box's orientation in the palm's frame)."""
    relative = np.einsum("npji,njk->npik", record.palm_rotation[start:],
                         record.box_rotation[start:])
    change = np.einsum("pji,npjk->npik", relative[0], relative)
    cosine = (np.trace(change, axis1=2, axis2=3) - 1) / 2
    return np.arccos(np.clip(cosine, -1, 1)).max(axis=1)


def _first(exceeds: np.ndarray) -> float:
    """Index of the first True of ``exceeds``, or inf if none."""
    hits = np.flatnonzero(exceeds)
    return float(hits[0]) if len(hits) else np.inf


def features(record: TrialRecord) -> TrialFeatures:
    """The :class:`TrialFeatures` of ``record``: what every test reads of it."""
    check_type("record", record, TrialRecord)
    on_stand = record.pair("box", "stand") > 0
    grip = grip_index(record)
    liftoff = None
    empty = np.zeros(0)
    grip_travel = travel = turned = empty
    if grip is not None:
        grip_travel = _palm_travel(record, grip)
        off = np.flatnonzero(~on_stand[grip:])
        if len(off):
            liftoff = grip + int(off[0])
            travel, turned = _palm_travel(record, liftoff), _turn(record, liftoff)
    return TrialFeatures(
        box=record.box, trajectory_end=record.trajectory_end, planned_end=record.planned_end,
        stopped=record.stopped, penetrates=record.penetrates, violations=record.violations,
        grip=grip, liftoff=liftoff, times=record.times,
        rise=record.box_position[:, 2] - record.start[2],
        shift=np.linalg.norm(record.box_position[:, :2] - record.start[:2], axis=1),
        tilt=np.arccos(np.clip(record.box_rotation[:, 2, 2], -1, 1)),
        force=record.force, grip_travel=grip_travel, travel=travel, turned=turned)


def as_features(record) -> TrialFeatures:
    """``record``'s :class:`TrialFeatures` (a :class:`TrialRecord` is reduced by
    :func:`features`); ``TypeError`` naming anything else."""
    if isinstance(record, TrialRecord):
        return features(record)
    if not isinstance(record, TrialFeatures):
        raise TypeError(f"record must be a robot.grasp.TrialRecord or TrialFeatures; got "
                        f"{type(record).__name__} {record!r:.80}")
    return record


def judge(record, settings: TrialSettings | None = None) -> TrialResult:
    """Decide a recorded trial's outcome with ``settings``' test and thresholds (module
    docstring), from a :class:`TrialRecord` or its :class:`TrialFeatures`; the result
    keeps the features.

    ``test``, ``min_lift``, ``max_slip``, ``max_turn``, ``max_tilt``, ``min_hold`` and
    ``knock_distance`` can be re-judged from the same record, for any value, except
    ``min_hold`` beyond the simulated hold (raises: simulate longer). A trial that stopped
    early fails for every value: a box on the floor cannot be raised above its start, and
    an unstable one has no physics to judge. ``physics``, ``hold_time``,
    ``max_box_speed``, ``record_every`` and ``clip`` act in :func:`simulate` and are
    ignored here. Raises ``TypeError`` unless ``record`` is a :class:`TrialRecord` or
    :class:`TrialFeatures` and ``settings`` a :class:`TrialSettings` or None.
    """
    record = as_features(record)
    s = _settings(settings)
    hold_length = record.planned_end - record.trajectory_end
    if s.min_hold > hold_length + 1e-9:
        raise ValueError(f"cannot judge min_hold = {s.min_hold} s on a record with a "
                         f"{hold_length:.3f} s hold: simulate with hold_time >= min_hold")
    nan = float("nan")
    if record.penetrates or record.stopped == "unstable" or not len(record.times):
        reason = "penetrates at start" if record.penetrates else "unstable"
        return TrialResult(False, reason, nan, nan, nan, nan, nan, 0.0, 0.0, False, False,
                           record.violations, record)
    f = record.pair
    rise = record.rise
    in_palms = (f("box", "left hand") > 0) & (f("box", "right hand") > 0)
    touched = sum(f("box", c) for c in _ROBOT) > 0
    on_stand = f("box", "stand") > 0
    hand_stand = f("stand", "left hand") + f("stand", "right hand") > 0
    arm_stand = f("stand", "left arm") + f("stand", "right arm") > 0
    robot_stand = hand_stand | arm_stand | (f("stand", "body") > 0)
    last_rest = np.flatnonzero(on_stand)
    last_rest = int(last_rest[-1]) if len(last_rest) else -1
    squeeze = (f("box", "left hand") + f("box", "right hand")) / 2
    final = final_hold(record, s.min_hold)
    held_raised = in_palms & ~on_stand & (rise >= s.min_lift)
    lift = float(rise[final].min()) if final.any() else nan
    kept = bool(final.any() and held_raised[final].all())

    grip, liftoff = record.grip, record.liftoff
    travel, turned = record.travel, record.turned
    grip_slip = tilt = slip = turn = nan
    if grip is not None:
        grip_slip = float(record.grip_travel.max())
        tilt = float(record.tilt[grip:].max())
        if liftoff is not None:
            slip, turn = float(travel.max()), float(turned.max())

    if s.test == "restated":
        took = grip is not None and bool(on_stand[max(grip - 1, 0):grip + 1].any())
        raised = liftoff is not None and bool(held_raised[liftoff:].any())
        success = bool(took and raised and slip <= s.max_slip and turn <= s.max_turn
                       and kept)
    else:
        took = grip is not None and last_rest >= grip
        raised = True  # not part of this test's order of reasons
        success = bool(took and grip_slip <= s.max_slip and tilt <= s.max_tilt and kept)

    if success:
        reason = "lifted"
    elif robot_stand[:last_rest + 1].any():
        reason = "hit the stand"
    elif not touched.any():
        reason = "no contact"
    elif grip is None:
        if (in_palms & (rise >= s.min_lift)).any():
            reason = "dropped"
        elif record.stopped or rise[-1] < -s.knock_distance:
            reason = "knocked off"
        else:
            reason = "not in the palms"
    elif not took:
        reason = "not in the palms"
    elif s.test == "restated":
        first_slip = _first(travel > s.max_slip) if raised else np.inf
        first_turn = _first(turned > s.max_turn) if raised else np.inf
        if first_slip == first_turn == np.inf:
            reason = "not raised"
        else:
            reason = "slipped" if first_slip <= first_turn else "turned in the palms"
    elif grip_slip > s.max_slip:
        reason = "slipped"
    elif tilt > s.max_tilt:
        reason = "tilted"
    else:
        reason = "not raised"
    return TrialResult(
        success=success, reason=reason, lift=lift, slip=slip, turn=turn, tilt=tilt,
        grip_slip=grip_slip, max_force=float(squeeze.max()),
        mean_force=float(squeeze[final].mean()) if final.any() else 0.0,
        hand_stand=bool(hand_stand.any()), arm_stand=bool(arm_stand.any()),
        violations=record.violations, record=record,
    )


def run_trial(trajectory, times, box: Box, centre, *, stand: Stand | None = None,
              settings: TrialSettings | None = None, scene: GraspScene | None = None,
              observer=None) -> TrialResult:
    """:func:`simulate` then :func:`judge` with the same ``settings``.

    A simulation that blows up is a failure with reason "unstable", not an
    exception; bad input raises as in :func:`simulate`.
    """
    settings = _settings(settings)
    record = simulate(trajectory, times, box, centre, stand=stand, settings=settings,
                      scene=scene, observer=observer)
    return judge(record, settings)


def trial(trajectory, times, box: Box, centre, stand: Stand | None = None,
          settings: TrialSettings | None = None) -> TrialResult:
    """One trial for a map over jobs (picklable, top level): :func:`run_trial`'s arguments
    positionally. A box below the floor or beyond the arms' reach is a failure "out of
    reach", not an exception; malformed input (a ``box`` that is not a :class:`Box`, a
    ``centre`` that is not 3 finite metres) and a box not on its stand raise as in
    :func:`run_trial`."""
    check_type("box", box, Box)
    check_centre(centre)
    try:
        check_placement(box, centre)
    except ValueError:
        return failure("out of reach")
    return run_trial(trajectory, times, box, centre, stand=stand, settings=settings)
