"""Synthetic human demonstrations of the four bimanual grasps of Huang 2013 (Sec. III).

The paper's Kinect recordings are not public. This module makes recordings with
the same structure and physical story with the human model of
:mod:`robot.human`, and writes them to ``data/demonstrations/``::

    python -m robot.demonstrator            # regenerates the files bit-for-bit

How one demonstration is made:

1. The scene (:data:`SCENES`): a box on a cylindrical stand, the person's chest
   :data:`STAND_DISTANCE` = 0.20 m from the stand's surface (Sec. III-A); the
   person's stance varies by up to +-2 cm per repetition.
2. Via points for the palms: a pre-grasp 5 cm outside each box face (for the
   big box first an "open" point, wide, high and close to the body: "the arms
   first open ... and then close", Sec. III-A), contact with the faces, a
   squeeze :data:`SQUEEZE_DEPTH` into them, a lift, and a hold of at least
   0.5 s. Each via point is solved by inverse kinematics on the human model
   (Pinocchio): the palm position by damped least squares, then the palm normal
   turned as close to +-y as the 4 arm joints allow with the position held
   (SLSQP), all within the joint limits less a :data:`LIMIT_MARGIN`.
3. When the arms alone cannot reach (the 70 cm low box, and the 84 cm stand at
   0.20 m), the person leans the trunk forward (``torso_pitch``) by the
   smallest whole number of degrees that makes every via point reachable. The
   lean is a hidden variable: the 8-joint recording does not carry it, as a
   Kinect arm recording would not; it is written to ``scenes.json``.
4. The lift is 10 cm, or the largest whole number of centimetres the joint
   limits allow (the high box: Sec. III-B says its lift is smaller "because of
   the joint limits").
5. Between via postures the joints follow minimum-jerk profiles (Flash & Hogan
   1985); the first posture is the Psi pose. Segment durations are jittered
   +-10 % and rounded to whole 30 Hz frames, so every key instant is a frame.
6. Kinect-like measurement noise (an assumption, see :func:`kinect_noise`), the
   result clamped to the joint ranges as a skeleton-to-angle converter would.
   That is the raw recording (kept, not training data). It is then low-pass
   filtered at 1, 5 and 10 Hz (:func:`mimesis.filtering.lowpass`); the three
   filtered copies are the training data: 15 sequences per primitive.

The generator checks its own output and raises if an IK residual exceeds
:data:`IK_TOLERANCE`, a palm misses its box face, or any file leaves the joint
limits.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from mimesis.demonstrations import MANIFEST, MANIFEST_COLUMNS, SCENES_FILE
from mimesis.filtering import lowpass
from robot.demonstrations import DATA_DIR, PRIMITIVES, SAMPLE_RATE_HZ
from robot.files import check_out_dir, csv_text, recording_text, write_files
from robot.human import CHEST_FRONT, PSI_POSE, load_human, shoulder_points
from robot.kinematics import ARM_JOINTS, PALM_FRAMES

GENERATOR_VERSION = "1.0.0"
#: The one documented seed; repetition r of primitive p uses
#: ``BASE_SEED + 100 * p + r`` (p, r counted from 0 and 1).
BASE_SEED = 2013
CUTOFFS_HZ = (1.0, 5.0, 10.0)
N_REPETITIONS = 5

#: Decimals of times (s) and angles (rad) in the files.
DECIMALS = 6
#: From the front of the chest to the stand's surface, metres (Sec. III-A).
STAND_DISTANCE = 0.20
#: Radius of the cylindrical stand, metres (not given in the paper: assumed).
STAND_RADIUS = 0.10
#: How far each palm presses into its box face after contact, metres.
SQUEEZE_DEPTH = 0.01
#: The lift aimed at, metres, and the step by which it shrinks when out of reach.
LIFT = 0.10
LIFT_STEP = 0.01
#: The IK keeps this far inside the joint limits, radians, so that noise and
#: filtering stay within them.
LIMIT_MARGIN = np.deg2rad(3.0)
#: Largest accepted palm position error of an IK solution, metres.
IK_TOLERANCE = 1e-4
#: Fixed starting postures (pitch, roll, yaw, elbow; radians) tried when the
#: previous posture does not lead the IK to the target: arm forward and down,
#: arm forward and level.
IK_STARTS = (np.deg2rad([-40.0, 20.0, 0.0, 40.0]), np.deg2rad([-80.0, 20.0, 0.0, 40.0]))
#: Iterations and damping (metres) of the damped-least-squares position IK.
IK_ITERATIONS = 100
IK_DAMPING = 0.02
#: Largest forward trunk lean tried, degrees.
MAX_LEAN_DEG = 45
#: Kinect-like joint noise: white Gaussian (rad) plus a random walk (rad per frame).
WHITE_NOISE = np.deg2rad(2.0)
DRIFT_STEP = np.deg2rad(0.1)


@dataclass(frozen=True)
class Scene:
    """Where the box is. Box sizes are (depth x, length y, height z) in metres; the
    palms squeeze the box along its length (y)."""

    box_size: tuple[float, float, float]
    stand_height: float  #: metres above the floor; the box rests on it
    stand_radius: float = STAND_RADIUS
    distance: float = STAND_DISTANCE  #: chest front to stand surface, metres

    def box_centre(self, shoulder_x: float) -> np.ndarray:
        """Box centre (x, y, z) in the human's floor frame for shoulders at ``shoulder_x``."""
        x = shoulder_x - CHEST_FRONT - self.distance - self.stand_radius
        return np.array([x, 0.0, self.stand_height + self.box_size[2] / 2.0])


#: Sec. III-A (Fig. 5): small box 20 x 15 x 10 cm, big box 40 x 20 x 15 cm on an
#: 84 cm stand. Sec. III-B (Fig. 8) gives only the heights, 70 and 150 cm; we use
#: the small box there (an assumption).
SCENES = {
    "small_box": Scene((0.15, 0.20, 0.10), 0.84),
    "big_box": Scene((0.20, 0.40, 0.15), 0.84),
    "low_box": Scene((0.15, 0.20, 0.10), 0.70),
    "high_box": Scene((0.15, 0.20, 0.10), 1.50),
}

#: Per primitive: (via point, base duration of the segment ending there, s).
#: "pregrasp" is 5 cm outside each face, "open" (big box) 15 cm outside, 10 cm
#: higher and 10 cm nearer the body. The high box starts closer to the hands, so
#: its reach is shorter (Sec. III-B).
PLANS = {
    "small_box": (("pregrasp", 1.6), ("contact", 0.5), ("squeeze", 0.3), ("lift", 1.0),
                  ("end", 0.6)),
    "big_box": (("open", 1.2), ("pregrasp", 0.8), ("contact", 0.5), ("squeeze", 0.3),
                ("lift", 1.0), ("end", 0.6)),
    "low_box": (("pregrasp", 2.0), ("contact", 0.5), ("squeeze", 0.3), ("lift", 1.2),
                ("end", 0.6)),
    "high_box": (("pregrasp", 0.9), ("contact", 0.4), ("squeeze", 0.3), ("lift", 0.5),
                 ("end", 0.6)),
}
#: Palm offsets of the approach via points from the face centre: (x, outward, z), m.
APPROACH = {"pregrasp": (0.0, 0.05, 0.0), "open": (0.10, 0.15, 0.10)}
#: Jitter (uniform half-widths) per repetition.
DURATION_JITTER = 0.10  #: relative
VIA_JITTER = 0.015  #: metres, each coordinate of an approach via point
STANCE_JITTER = 0.02  #: metres, x and y of the box relative to the person


@dataclass
class Demonstration:
    """One clean demonstration: 30 Hz arm angles and what they were made from."""

    primitive: str
    repetition: int
    seed: int
    times: np.ndarray  #: (T,) seconds
    angles: np.ndarray  #: (T, 8) radians, ARM_JOINTS order
    torso_pitch: np.ndarray  #: (T,) radians, the hidden forward lean
    box_centre: np.ndarray  #: (3,) metres, this repetition's box (stance included)
    stance_offset: np.ndarray  #: (2,) metres, x and y shift of the box
    lift: float  #: metres
    lean: float  #: radians, the lean held from the first via point on
    #: Key instants, s: end of the first via segment ("open" or "pregrasp"),
    #: contact, squeeze (= lift start), lift end, end of the hold.
    instants: dict[str, float] = field(default_factory=dict)


def minimum_jerk(s):
    """The minimum-jerk profile 10 s^3 - 15 s^4 + 6 s^5 on ``s`` in [0, 1]."""
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def via_path(knots, frames):
    """Minimum-jerk segments through ``knots`` (K+1, D), ``frames[k]`` frames each.

    Returns ``(1 + sum(frames), D)``: the first knot, then each segment's frames,
    the last of which is the next knot (zero velocity and acceleration there).
    """
    out = [knots[:1]]
    for k, n in enumerate(frames):
        s = minimum_jerk(np.arange(1, n + 1) / n)[:, None]
        out.append(knots[k] + s * (knots[k + 1] - knots[k]))
    return np.vstack(out)


class _ArmIK:
    """Palm inverse kinematics for one arm of a body leaning by ``torso_pitch``."""

    def __init__(self, body, side):
        self.body = body
        self.model, self.data = body.model, body.data
        self.frame = self.model.getFrameId(PALM_FRAMES[side])
        self.columns = slice(4 * side, 4 * side + 4)
        self.normal = np.array([0.0, 1.0 if side == 0 else -1.0, 0.0])
        self.torso = self.model.joints[self.model.getJointId("torso_pitch")].idx_q
        self.v_index = [self.model.joints[self.model.getJointId(n)].idx_v
                        for n in body.joint_names[self.columns]]
        self.bounds = list(zip(body.lower[self.columns] + LIMIT_MARGIN,
                               body.upper[self.columns] - LIMIT_MARGIN, strict=True))

    def _configuration(self, q4, lean, rest):
        """Full configuration: this arm at ``q4``, the other as in ``rest`` (8,), the lean."""
        angles = rest.copy()
        angles[self.columns] = q4
        q = self.body.configuration(angles)
        q[self.torso] = lean
        return q

    def pose(self, q4, lean, rest):
        """Palm position (3,) above the floor and palm normal (3,), world frame."""
        pin.forwardKinematics(self.model, self.data, self._configuration(q4, lean, rest))
        placement = pin.updateFramePlacement(self.model, self.data, self.frame)
        position = placement.translation + np.array([0.0, 0.0, self.body.base_height])
        return position, -placement.rotation[:, 1]

    def _position_and_jacobian(self, q4, lean, rest):
        jac = pin.computeFrameJacobian(self.model, self.data, self._configuration(q4, lean, rest),
                                       self.frame, pin.LOCAL_WORLD_ALIGNED)
        position = pin.updateFramePlacement(self.model, self.data, self.frame).translation
        return position + np.array([0.0, 0.0, self.body.base_height]), jac[:3, self.v_index]

    def reach(self, target, lean, rest, x0):
        """Palm position IK by damped least squares, the joints clipped to their bounds."""
        lo, hi = np.array(self.bounds).T
        q4 = np.clip(x0, lo, hi)
        for _ in range(IK_ITERATIONS):
            position, jac = self._position_and_jacobian(q4, lean, rest)
            error = target - position
            if np.linalg.norm(error) < IK_TOLERANCE / 10.0:
                break
            step = jac.T @ np.linalg.solve(jac @ jac.T + IK_DAMPING**2 * np.eye(3), error)
            q4 = np.clip(q4 + step, lo, hi)
        return q4

    def solve(self, target, lean, start):
        """Arm angles (4,) putting the palm at ``target``, or None if out of reach.

        First the palm position alone (damped least squares from the previous
        posture, then from each of :data:`IK_STARTS`), then, from that solution,
        the palm normal is turned towards the box (SLSQP, position held fixed).
        """
        rest = start.copy()
        lo, hi = np.array(self.bounds).T

        def position_error(q4):
            return self.pose(q4, lean, rest)[0] - target

        def misalignment(q4):
            return float(np.sum((self.pose(q4, lean, rest)[1] - self.normal) ** 2))

        for x0 in (start[self.columns], *IK_STARTS):
            q4 = self.reach(target, lean, rest, x0)
            if np.linalg.norm(position_error(q4)) < IK_TOLERANCE:
                break
        else:
            return None
        polish = minimize(misalignment, q4, method="SLSQP", bounds=self.bounds,
                          constraints={"type": "eq", "fun": position_error},
                          options={"maxiter": 100, "ftol": 1e-10})
        for candidate in (polish.x, q4):
            candidate = np.clip(candidate, lo, hi)
            if np.linalg.norm(position_error(candidate)) < IK_TOLERANCE:
                return candidate
        return None


def _palm_targets(via, centre, box_size, lift, offsets):
    """Left and right palm targets ``(2, 3)`` of a via point, metres."""
    half = box_size[1] / 2.0
    out = np.empty((2, 3))
    for side, sign in enumerate((-1.0, 1.0)):
        if via in APPROACH:
            dx, outward, dz = np.array(APPROACH[via]) + offsets[via][side]
            out[side] = centre + [dx, sign * (half + outward), dz]
        else:
            depth = 0.0 if via == "contact" else SQUEEZE_DEPTH
            up = lift if via in ("lift", "end") else 0.0
            out[side] = centre + [0.0, sign * (half - depth), up]
    return out


def _solve_vias(arms, vias, centre, box_size, lift, offsets, lean):
    """Postures (n_vias, 8) for the via points, or None if one is out of reach."""
    posture = PSI_POSE.copy()
    out = []
    for via in vias:
        targets = _palm_targets(via, centre, box_size, lift, offsets)
        for side, arm in enumerate(arms):
            q4 = arm.solve(targets[side], lean, posture)
            if q4 is None:
                return None
            posture[arm.columns] = q4
        out.append(posture.copy())
    return np.array(out)


def demonstrate(primitive, repetition, body=None):
    """The clean demonstration ``repetition`` (1-based) of ``primitive``, seeded.

    Raises ``ValueError`` naming an unknown primitive or a repetition that is
    not an integer in 1..:data:`N_REPETITIONS` (see :func:`repetition_seed`).
    """
    seed = repetition_seed(primitive, repetition)
    body = load_human() if body is None else body
    rng = np.random.default_rng(seed)
    scene, plan = SCENES[primitive], PLANS[primitive]
    vias = [name for name, _ in plan]

    durations = np.array([d for _, d in plan]) * rng.uniform(
        1 - DURATION_JITTER, 1 + DURATION_JITTER, len(plan))
    frames = np.maximum(np.round(durations * SAMPLE_RATE_HZ).astype(int), 1)
    offsets = {v: rng.uniform(-VIA_JITTER, VIA_JITTER, (2, 3)) for v in APPROACH}
    stance = rng.uniform(-STANCE_JITTER, STANCE_JITTER, 2)

    centre = scene.box_centre(shoulder_points(body)[0, 0])
    centre[:2] += stance
    arms = [_ArmIK(body, 0), _ArmIK(body, 1)]
    grasp = [v for v in vias if v not in ("lift", "end")]
    lean_deg = next((d for d in range(MAX_LEAN_DEG + 1)
                     if _solve_vias(arms, grasp, centre, scene.box_size, 0.0, offsets,
                                    np.deg2rad(d)) is not None), None)
    if lean_deg is None:
        raise RuntimeError(f"{primitive}: the box at {centre} is out of reach even leaning "
                           f"{MAX_LEAN_DEG} deg")
    lean = np.deg2rad(lean_deg)
    for lift in np.arange(LIFT, 0.0, -LIFT_STEP):
        postures = _solve_vias(arms, vias, centre, scene.box_size, lift, offsets, lean)
        if postures is not None:
            break
    else:
        raise RuntimeError(f"{primitive}: the box cannot be lifted at all")

    # The arm angles and the hidden lean (a 9th column) through the knots.
    knots = np.column_stack([np.vstack([PSI_POSE, postures]),
                             np.r_[0.0, np.full(len(postures), lean)]])
    path = via_path(knots, frames)
    angles, torso = path[:, :8], path[:, 8]
    boundaries = np.r_[0, np.cumsum(frames)]
    times = np.arange(len(angles)) / SAMPLE_RATE_HZ
    at = {v: float(boundaries[i + 1] / SAMPLE_RATE_HZ) for i, v in enumerate(vias)}
    instants = {"approach": at[vias[0]], "contact": at["contact"], "squeeze": at["squeeze"],
                "lift_start": at["squeeze"], "lift_end": at["lift"], "end": at["end"]}
    body.enforce_limits(angles, times)
    demo = Demonstration(primitive, repetition, seed, times, angles, torso,
                         centre, stance, round(float(lift), 6), float(lean), instants)
    check_contacts(demo, body)
    return demo


def peak_angles(primitive, joints, body=None):
    """Largest angle (radians) any of ``joints`` reaches in each clean repetition, ``(5,)``."""
    body = load_human() if body is None else body
    columns = [ARM_JOINTS.index(j) for j in joints]
    return np.array([demonstrate(primitive, r, body).angles[:, columns].max()
                     for r in range(1, N_REPETITIONS + 1)])


def check_repetition(repetition, n_repetitions):
    """Raise ``ValueError`` unless ``repetition`` is an int (not a bool) in 1..``n_repetitions``."""
    if (isinstance(repetition, bool) or not isinstance(repetition, int | np.integer)
            or not 1 <= repetition <= n_repetitions):
        raise ValueError(f"repetition must be an integer in 1..{n_repetitions}; got "
                         f"{repetition!r}")


def repetition_seed(primitive, repetition):
    """The seed of one repetition, derived from :data:`BASE_SEED`.

    Raises ``ValueError`` naming a primitive not in :data:`PRIMITIVES` or a
    repetition that is not an integer in 1..:data:`N_REPETITIONS`.
    """
    if not isinstance(primitive, str) or primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {primitive!r}; expected one of {PRIMITIVES}")
    check_repetition(repetition, N_REPETITIONS)
    return BASE_SEED + 100 * PRIMITIVES.index(primitive) + repetition


def frame_of(demo, instant):
    """Index of the frame at key instant ``instant`` (a key of ``demo.instants``)."""
    return int(round(demo.instants[instant] * SAMPLE_RATE_HZ))


def palm_positions(demo, body):
    """Palm positions ``(T, 2, 3)`` of a demonstration, the hidden lean included, metres."""
    torso = body.model.joints[body.model.getJointId("torso_pitch")].idx_q
    out = np.empty((len(demo.times), 2, 3))
    frames = [body.model.getFrameId(f) for f in PALM_FRAMES]
    for t, (angles, lean) in enumerate(zip(demo.angles, demo.torso_pitch, strict=True)):
        q = body.configuration(angles)
        q[torso] = lean
        pin.forwardKinematics(body.model, body.data, q)
        for k, f in enumerate(frames):
            out[t, k] = pin.updateFramePlacement(body.model, body.data, f).translation
    out[..., 2] += body.base_height
    return out


def face_errors(demo, body):
    """Distances (m) of each palm from its box face: ``{instant: (left, right)}``.

    At contact the palms should lie on the faces (0); at the squeeze
    :data:`SQUEEZE_DEPTH` inside; a palm outside the face's rectangle counts its
    distance to the rectangle as well.
    """
    palms = palm_positions(demo, body)
    size = np.array(SCENES[demo.primitive].box_size)
    out = {}
    for instant, depth in (("contact", 0.0), ("squeeze", SQUEEZE_DEPTH)):
        p = palms[frame_of(demo, instant)] - demo.box_centre
        errs = []
        for side, sign in enumerate((-1.0, 1.0)):
            normal_err = sign * p[side, 1] - (size[1] / 2.0 - depth)
            in_plane = np.maximum(np.abs(p[side, [0, 2]]) - size[[0, 2]] / 2.0, 0.0)
            errs.append(float(np.hypot(normal_err, np.linalg.norm(in_plane))))
        out[instant] = tuple(errs)
    return out


def check_contacts(demo, body, tolerance=0.01):
    """Raise if a palm is more than ``tolerance`` (m) off its box face at contact or squeeze."""
    for instant, errs in face_errors(demo, body).items():
        if max(errs) > tolerance:
            raise RuntimeError(
                f"{demo.primitive} repetition {demo.repetition}: at {instant} the palms are "
                f"{errs[0]:.4f} m and {errs[1]:.4f} m off the box faces"
            )


def kinect_noise(shape, rng):
    """Kinect-like joint-angle noise ``shape`` = (T, 8), radians.

    White Gaussian noise of :data:`WHITE_NOISE` (2 deg) standard deviation plus a
    random walk of :data:`DRIFT_STEP` (0.1 deg) per frame, independent per joint,
    the walk starting at 0 (about 1.1 deg after 4 s). The magnitudes are our
    assumption, of the order of the jitter of Kinect v1 skeleton tracking; we
    do not cite a figure for them.
    """
    drift = np.cumsum(rng.normal(0.0, DRIFT_STEP, shape), axis=0)
    drift -= drift[0]
    return rng.normal(0.0, WHITE_NOISE, shape) + drift


def file_limits(body):
    """The body's joint limits (radians) rounded inwards to the files' precision.

    The files keep within them, and ``scenes.json`` records them.
    """
    return (np.ceil(body.lower * 10**DECIMALS) / 10**DECIMALS,
            np.floor(body.upper * 10**DECIMALS) / 10**DECIMALS)


def record(demo, body):
    """The raw recording and its filtered copies: ``{cutoff_hz or None: (T, 8) radians}``.

    The raw recording is the clean motion plus :func:`kinect_noise`, clamped to
    the joint ranges (a skeleton-to-angle converter reports angles within the
    joints' ranges). A 2nd-order Butterworth overshoots a signal held at a
    limit by a fraction of a degree, so the filtered copies are clamped too:
    every file lies within the joint ranges the robot replays.
    """
    rng = np.random.default_rng([demo.seed, 1])
    lo, hi = file_limits(body)
    raw = np.clip(demo.angles + kinect_noise(demo.angles.shape, rng), lo, hi)
    out = {None: raw}
    for cutoff in CUTOFFS_HZ:
        out[cutoff] = np.clip(lowpass(raw, cutoff, SAMPLE_RATE_HZ), lo, hi)
    for cutoff, angles in out.items():
        out[cutoff] = np.round(angles, DECIMALS)
        body.enforce_limits(out[cutoff], demo.times)
    return out


def file_name(primitive, repetition, cutoff_hz):
    """``<primitive>_rep<r>_raw.csv`` or ``<primitive>_rep<r>_lp<cut-off>hz.csv``."""
    tag = "raw" if cutoff_hz is None else f"lp{int(cutoff_hz):02d}hz"
    return f"{primitive}_rep{repetition}_{tag}.csv"


def _scene_entry(primitive, demos):
    scene = SCENES[primitive]
    return {
        "box_size_m": list(scene.box_size),
        "stand_height_m": scene.stand_height,
        "stand_radius_m": scene.stand_radius,
        "distance_m": scene.distance,
        "chest_front_m": CHEST_FRONT,
        "squeeze_depth_m": SQUEEZE_DEPTH,
        "via_points": [v for v, _ in PLANS[primitive]],
        "repetitions": [
            {
                "repetition": d.repetition,
                "seed": d.seed,
                "box_centre_m": [round(float(c), 6) for c in d.box_centre],
                "stance_offset_m": [round(float(c), 6) for c in d.stance_offset],
                "lift_m": d.lift,
                "torso_pitch_rad": round(d.lean, 6),
                "duration_s": round(float(d.times[-1]), 6),
                "instants_s": {k: round(v, 6) for k, v in d.instants.items()},
            }
            for d in demos
        ],
    }


def generate(out_dir=DATA_DIR):
    """Write every recording, ``scenes.json`` and ``manifest.csv`` to ``out_dir``.

    The folder is checked first (:func:`robot.files.check_out_dir`), every
    file is computed, and the set is then written whole or not at all
    (:func:`robot.files.write_files`). Returns the clean demonstrations,
    ``{primitive: [Demonstration, ...]}``.
    """
    out_dir = check_out_dir(out_dir)
    body = load_human()
    manifest = [MANIFEST_COLUMNS]
    scenes = {"generator_version": GENERATOR_VERSION, "base_seed": BASE_SEED,
              "sample_rate_hz": SAMPLE_RATE_HZ, "frame": "human floor frame: x backward, "
              "y right, z up, metres; origin below the root on the floor",
              "joint_limits_rad": {name: [float(a), float(b)]
                                   for name, a, b in zip(ARM_JOINTS, *file_limits(body),
                                                         strict=True)},
              "primitives": {}}
    texts, made = {}, {}
    for primitive in PRIMITIVES:
        demos = made[primitive] = [demonstrate(primitive, r, body)
                                   for r in range(1, N_REPETITIONS + 1)]
        for demo in demos:
            for cutoff, angles in record(demo, body).items():
                name = file_name(primitive, demo.repetition, cutoff)
                texts[name] = recording_text(demo.times, angles, ARM_JOINTS, DECIMALS)
                manifest.append((name, primitive, str(demo.repetition),
                                 "" if cutoff is None else f"{cutoff:g}",
                                 "0" if cutoff is None else "1", str(demo.seed),
                                 GENERATOR_VERSION))
        scenes["primitives"][primitive] = _scene_entry(primitive, demos)
    texts[SCENES_FILE] = json.dumps(scenes, indent=1) + "\n"
    texts[MANIFEST] = csv_text(manifest)
    write_files(out_dir, texts)
    return made


def generator_main(doc, generate, default_out, argv=None):
    """The command line of a dataset generator (``--out DIR``): ``generate(DIR)``, then say so.

    ``doc`` is the generator module's docstring (its first line describes the
    command). A folder that cannot be written (a file, an uncreatable path) is
    a usage error (exit 2) before anything is computed.
    """
    import argparse

    def out_dir(value):
        try:
            return check_out_dir(value)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", type=out_dir, default=str(default_out), help="output directory")
    args = parser.parse_args(argv)
    generate(args.out)
    print(f"wrote {args.out}")


def main(argv=None):
    generator_main(__doc__, generate, DATA_DIR, argv)


if __name__ == "__main__":
    main()
