"""A synthetic whole-body performer: the behaviours of Inamura et al. (Sec. 5, Fig. 4).

Inamura et al. recorded a person with a motion-capture system and mapped the
motion onto the 20 joints of the HOAP-1 (4 per arm, 6 per leg). The recordings
are not public. This module makes recordings with the same structure on the
iCub's joints (``iCubGazeboV2_5``: :data:`WHOLE_BODY_JOINTS`; torso, neck and
wrists stay at 0, the HOAP-1 has none) and writes them to ``data/whole_body/``::

    python -m robot.whole_body            # regenerates the files bit-for-bit

How one repetition is made (every choice here is ours; the paper gives none):

1. A behaviour is a list of key poses in joint space (:data:`BEHAVIOURS`: the
   joints a pose moves, in degrees, the rest at :data:`REST`) with the time
   (s) of the segment that ends at each key; about 2 s in all.
2. Per repetition, from ``default_rng(seed)``: the whole motion's duration
   x U(0.85, 1.15) and each segment's x U(0.9, 1.1) (rounded to whole 50 Hz
   frames); each joint's excursion from :data:`REST` x U(0.9, 1.1) (one factor
   per joint for the whole repetition); each joint of each key + U(-3, 3) deg.
   Keys are then clipped to :data:`KEY_MARGIN` inside the joint limits.
3. Between keys every joint follows a minimum-jerk profile
   (:func:`robot.demonstrator.via_path`), so it stays between its key values.
4. Motion-capture noise (an assumption): white Gaussian noise of 1 deg plus a
   random walk of 0.05 deg per frame from 0, per joint, from
   ``default_rng([seed, 1])``; the result clamped to the joint ranges (a
   capture-to-angle converter reports angles within them) and rounded to 6
   decimals.

Signs are the iCub's (checked by forward kinematics of the model): positive
``hip_pitch`` swings the thigh forward, **negative** ``knee`` is flexion (the
knee's range is [-124, 4] deg), positive ``ankle_pitch`` lowers the toes,
positive ``hip_roll`` and ``shoulder_roll`` abduct, positive
``r_shoulder_yaw`` turns the right forearm towards the body (internal
rotation), negative ``shoulder_pitch`` raises the arm forward.

Every file is checked against the joint limits when written and when read
(:func:`read_recording`); a value beyond every limit is reported with the hint
that the file may hold degrees. The recordings are read against the manifest,
as the arm demonstrations are (:func:`load_manifest`: no row twice, none missing,
none foreign, every parse error naming the file), and against the side each
behaviour favours (:func:`check_sides`: left and right columns exchanged under a
correct header are caught).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mimesis.demonstrations import read_rows
from robot.demonstrator import check_repetition, generator_main, via_path
from robot.files import check_angles, check_out_dir, csv_text, recording_text, write_files

GENERATOR_VERSION = "1.0.0"
#: Repetition r (1-based) of behaviour b (index in :data:`ALL_BEHAVIOURS`)
#: uses seed ``BASE_SEED + 100 * b + r``.
BASE_SEED = 2003
SAMPLE_RATE_HZ = 50.0
N_REPETITIONS = 10
DECIMALS = 6

ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow")
LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
#: The 20 recorded joints, in column order: left arm, right arm, left leg, right leg.
WHOLE_BODY_JOINTS = tuple(f"{s}_{j}" for s, part in (("l", ARM), ("r", ARM), ("l", LEG),
                                                       ("r", LEG)) for j in part)

#: The six known behaviours of Table 1, the unknown one, and the stepping of Sec. 5.2.
KNOWN = ("swing", "walk", "dance", "kick", "back", "crawl")
UNKNOWN = "unknown"
STEP = "step"
ALL_BEHAVIOURS = KNOWN + (UNKNOWN, STEP)

#: Relaxed standing pose, degrees (the elbow's lower limit is 15, roll's 0).
REST = {"shoulder_pitch": 0.0, "shoulder_roll": 10.0, "shoulder_yaw": 0.0, "elbow": 20.0,
        "hip_pitch": 3.0, "hip_roll": 0.0, "hip_yaw": 0.0, "knee": -5.0,
        "ankle_pitch": -2.0, "ankle_roll": 0.0}

DURATION_JITTER = 0.15  #: relative, the whole motion
SEGMENT_JITTER = 0.10  #: relative, each segment
AMPLITUDE_JITTER = 0.10  #: relative, each joint's excursion from REST
KEY_JITTER_DEG = 3.0  #: uniform half-width, each joint of each key
KEY_MARGIN_DEG = 2.0  #: keys stay this far inside the joint limits
WHITE_NOISE_DEG = 1.0
DRIFT_STEP_DEG = 0.05


def _pose(**angles):
    """A key pose: ``{joint: degrees}`` for the joints it moves (full iCub names)."""
    return angles


def _mirror(pose):
    """The same pose with left and right exchanged."""
    swap = {"l": "r", "r": "l"}
    return {swap[k[0]] + k[1:]: v for k, v in pose.items()}


def _both(**angles):
    """The same angles on both sides: ``_both(knee=-30)`` sets ``l_knee`` and ``r_knee``."""
    return {f"{s}_{k}": v for k, v in angles.items() for s in "lr"}


# Walking: left leg swinging (knee flexed, thigh forward), then its heel strike.
_WALK_L_SWING = _pose(l_hip_pitch=25, l_knee=-60, l_ankle_pitch=-10, r_hip_pitch=-12,
                      r_knee=-8, r_ankle_pitch=6, r_shoulder_pitch=-25, l_shoulder_pitch=8,
                      r_elbow=35, l_elbow=25)
_WALK_L_STRIKE = _pose(l_hip_pitch=25, l_knee=-6, l_ankle_pitch=-5, r_hip_pitch=-18,
                       r_knee=-20, r_ankle_pitch=12, r_shoulder_pitch=-18, l_shoulder_pitch=6,
                       r_elbow=30, l_elbow=22)
# Backward walking: the free leg lifts, reaches back toes first, takes the weight.
_BACK_L_LIFT = _pose(l_hip_pitch=20, l_knee=-55, l_ankle_pitch=15, r_hip_pitch=10,
                     r_knee=-20, r_ankle_pitch=-8, l_shoulder_pitch=-10, r_shoulder_pitch=-10,
                     l_shoulder_roll=20, r_shoulder_roll=20, l_elbow=40, r_elbow=40)
_BACK_L_REACH = _pose(l_hip_pitch=-22, l_knee=-15, l_ankle_pitch=20, r_hip_pitch=15,
                      r_knee=-25, r_ankle_pitch=-12, l_shoulder_pitch=-12, r_shoulder_pitch=-5,
                      l_shoulder_roll=20, r_shoulder_roll=20, l_elbow=40, r_elbow=40)
# Cossack dance: deep squat, arms folded in front; one leg kicked out straight.
_SQUAT = {**_both(hip_pitch=100, knee=-115, ankle_pitch=-30, hip_roll=15, shoulder_pitch=-80,
                  shoulder_roll=40, shoulder_yaw=30, elbow=100)}
_DANCE_L_OUT = {**_SQUAT, "l_hip_pitch": 75, "l_knee": -8, "l_ankle_pitch": 10,
                "r_hip_pitch": 110, "r_knee": -120}
# Crawling on hands and knees: hips and knees at 90 deg, arms forward of the trunk.
_CRAWL = {**_both(hip_pitch=90, knee=-90, ankle_pitch=25, shoulder_pitch=-80,
                  shoulder_roll=15, elbow=20)}
_CRAWL_A = {**_CRAWL, "r_shoulder_pitch": -94, "l_shoulder_pitch": -65, "l_hip_pitch": 110,
            "r_hip_pitch": 72, "l_knee": -105, "r_knee": -80}
# Stepping in place: knees lifted high, arms swinging a little.
_STEP_L_UP = _pose(l_hip_pitch=80, l_knee=-95, l_ankle_pitch=10, r_knee=-10,
                   r_shoulder_pitch=-25, l_shoulder_pitch=8, r_elbow=45)
_STEP_DOWN = _both(knee=-10, hip_pitch=5)

#: Behaviour -> ((segment duration s, key pose), ...); the motion starts at the first pose.
BEHAVIOURS = {
    # Right forehand: backswing (external rotation, yaw < 0), strike, follow-through
    # across the body (internal rotation, yaw up to 75 deg), back to the ready stance.
    "swing": (
        (0.0, {**_both(knee=-15, hip_pitch=10, ankle_pitch=-5)}),
        (0.55, {**_both(knee=-20, hip_pitch=15, ankle_pitch=-5), "r_shoulder_pitch": -30,
                "r_shoulder_roll": 80, "r_shoulder_yaw": -30, "r_elbow": 40,
                "l_shoulder_pitch": -45, "l_shoulder_roll": 30, "l_elbow": 60,
                "l_hip_yaw": 20, "r_hip_yaw": 20}),
        (0.30, {**_both(knee=-20, hip_pitch=15, ankle_pitch=-5), "r_shoulder_pitch": -70,
                "r_shoulder_roll": 55, "r_shoulder_yaw": 20, "r_elbow": 30,
                "l_shoulder_pitch": -30, "l_shoulder_roll": 20, "l_elbow": 50}),
        (0.35, {**_both(knee=-15, hip_pitch=10, ankle_pitch=-5), "r_shoulder_pitch": -85,
                "r_shoulder_roll": 30, "r_shoulder_yaw": 75, "r_elbow": 75,
                "l_shoulder_pitch": -10, "l_elbow": 40, "l_hip_yaw": -15, "r_hip_yaw": -15}),
        (0.80, {**_both(knee=-15, hip_pitch=10, ankle_pitch=-5)}),
    ),
    "walk": (
        (0.0, {}),
        (0.30, _WALK_L_SWING), (0.20, _WALK_L_STRIKE),
        (0.30, _mirror(_WALK_L_SWING)), (0.20, _mirror(_WALK_L_STRIKE)),
        (0.30, _WALK_L_SWING), (0.20, _WALK_L_STRIKE),
        (0.30, {}),
    ),
    "dance": (
        (0.0, {}),
        (0.45, _SQUAT), (0.30, _DANCE_L_OUT), (0.30, _SQUAT), (0.30, _mirror(_DANCE_L_OUT)),
        (0.30, _SQUAT), (0.35, {}),
    ),
    # Right-leg kick: wind-up (thigh back, knee flexed 90), kick (hip 70, knee 10), recover.
    "kick": (
        (0.0, {}),
        (0.45, {"r_hip_pitch": -20, "r_knee": -90, "r_ankle_pitch": 10, "l_knee": -12,
                "l_hip_pitch": 8, "l_shoulder_pitch": -35, "l_shoulder_roll": 30,
                "r_shoulder_roll": 35, "r_shoulder_pitch": 5}),
        (0.30, {"r_hip_pitch": 70, "r_knee": -10, "r_ankle_pitch": 25, "l_knee": -15,
                "l_hip_pitch": -5, "l_shoulder_pitch": 5, "l_shoulder_roll": 35,
                "r_shoulder_pitch": -40, "r_shoulder_roll": 30}),
        (0.45, {"r_hip_pitch": 30, "r_knee": -70, "r_ankle_pitch": 10, "l_knee": -12,
                "l_shoulder_roll": 25, "r_shoulder_roll": 25}),
        (0.60, {}),
        (0.20, {}),
    ),
    "back": (
        (0.0, {}),
        (0.30, _BACK_L_LIFT), (0.25, _BACK_L_REACH),
        (0.30, _mirror(_BACK_L_LIFT)), (0.25, _mirror(_BACK_L_REACH)),
        (0.30, _BACK_L_LIFT), (0.25, _BACK_L_REACH),
        (0.30, {}),
    ),
    # On hands and knees throughout: opposite arm and knee move forward together.
    "crawl": (
        (0.0, _CRAWL),
        (0.35, _CRAWL_A), (0.35, _mirror(_CRAWL_A)), (0.35, _CRAWL_A),
        (0.35, _mirror(_CRAWL_A)), (0.35, _CRAWL),
    ),
    # Not one of the six: both arms raised and waved overhead over shallow knee bends.
    "unknown": (
        (0.0, {}),
        (0.40, {**_both(shoulder_roll=150, shoulder_pitch=-20, elbow=30, hip_pitch=40,
                        knee=-60, ankle_pitch=-20)}),
        (0.30, {**_both(shoulder_roll=150, shoulder_pitch=-20, elbow=90, hip_pitch=10,
                        knee=-15)}),
        (0.30, {**_both(shoulder_roll=150, shoulder_pitch=-20, elbow=30, hip_pitch=40,
                        knee=-60, ankle_pitch=-20)}),
        (0.30, {**_both(shoulder_roll=150, shoulder_pitch=-20, elbow=90, hip_pitch=10,
                        knee=-15)}),
        (0.50, {}),
    ),
    # Sec. 5.2: stepping in place, knee flexion peaking near 95 deg (far beyond the
    # 40 deg limit of Sec. 5.3).
    "step": (
        (0.0, {}),
        (0.25, _STEP_L_UP), (0.25, _STEP_DOWN), (0.25, _mirror(_STEP_L_UP)), (0.25, _STEP_DOWN),
        (0.25, _STEP_L_UP), (0.25, _STEP_DOWN), (0.25, _mirror(_STEP_L_UP)), (0.25, {}),
    ),
}

#: For the drawings only (not recorded, the HOAP-1 has no trunk joint): the
#: trunk's forward pitch, degrees. The crawler's trunk is horizontal.
TRUNK_PITCH_DEG = {"crawl": 90.0}


class RecordingError(ValueError):
    """A whole-body recording or its manifest is missing or malformed."""


@dataclass(frozen=True)
class Performance:
    """One repetition of one behaviour, before noise."""

    behaviour: str
    repetition: int
    seed: int
    times: np.ndarray  #: (T,) seconds
    angles: np.ndarray  #: (T, 20) radians, WHOLE_BODY_JOINTS order
    key_frames: tuple  #: frame index of every key pose


def joint_limits():
    """Lower and upper limits ``(20,)``, ``(20,)`` of :data:`WHOLE_BODY_JOINTS`, radians.

    Read from the iCub model (``iCubGazeboV2_5``) by :mod:`robot.icub`.
    """
    from robot.icub import load_icub

    body = load_icub()
    model = body.model
    index = [model.joints[model.getJointId(n)].idx_q for n in WHOLE_BODY_JOINTS]
    return model.lowerPositionLimit[index].copy(), model.upperPositionLimit[index].copy()


def rest_pose():
    """:data:`REST` on both sides as a ``(20,)`` array, radians."""
    return np.deg2rad([REST[name[2:]] for name in WHOLE_BODY_JOINTS])


def key_poses(behaviour):
    """The nominal key poses ``(K, 20)`` (radians) and segment durations ``(K,)`` (s)."""
    if behaviour not in BEHAVIOURS:
        raise ValueError(f"unknown behaviour {behaviour!r}; expected one of {ALL_BEHAVIOURS}")
    rest = rest_pose()
    poses, durations = [], []
    for duration, pose in BEHAVIOURS[behaviour]:
        unknown = sorted(set(pose) - set(WHOLE_BODY_JOINTS))
        if unknown:
            raise ValueError(f"{behaviour}: pose names joints {unknown} not in WHOLE_BODY_JOINTS")
        key = rest.copy()
        for name, degrees in pose.items():
            key[WHOLE_BODY_JOINTS.index(name)] = np.deg2rad(degrees)
        poses.append(key)
        durations.append(duration)
    return np.array(poses), np.array(durations)


def repetition_seed(behaviour, repetition):
    """The seed of one repetition, from :data:`BASE_SEED`."""
    return BASE_SEED + 100 * ALL_BEHAVIOURS.index(behaviour) + repetition


def perform(behaviour, repetition, limits=None):
    """The noise-free repetition ``repetition`` (1-based) of ``behaviour``, seeded."""
    check_repetition(repetition, N_REPETITIONS)
    lower, upper = joint_limits() if limits is None else limits
    keys, durations = key_poses(behaviour)
    seed = repetition_seed(behaviour, repetition)
    rng = np.random.default_rng(seed)
    scale = rng.uniform(1 - DURATION_JITTER, 1 + DURATION_JITTER)
    segments = durations[1:] * scale * rng.uniform(1 - SEGMENT_JITTER, 1 + SEGMENT_JITTER,
                                                   len(durations) - 1)
    frames = np.maximum(np.round(segments * SAMPLE_RATE_HZ).astype(int), 1)
    rest = rest_pose()
    amplitude = rng.uniform(1 - AMPLITUDE_JITTER, 1 + AMPLITUDE_JITTER, len(rest))
    jitter = np.deg2rad(rng.uniform(-KEY_JITTER_DEG, KEY_JITTER_DEG, keys.shape))
    margin = np.deg2rad(KEY_MARGIN_DEG)
    keys = np.clip(rest + amplitude * (keys - rest) + jitter, lower + margin, upper - margin)
    angles = via_path(keys, frames)
    times = np.arange(len(angles)) / SAMPLE_RATE_HZ
    return Performance(behaviour, repetition, seed, times, angles,
                       tuple(int(k) for k in np.r_[0, np.cumsum(frames)]))


def capture_noise(shape, rng):
    """Motion-capture noise ``shape`` = (T, 20), radians: white plus a random walk from 0."""
    drift = np.cumsum(rng.normal(0.0, np.deg2rad(DRIFT_STEP_DEG), shape), axis=0)
    drift -= drift[0]
    return rng.normal(0.0, np.deg2rad(WHITE_NOISE_DEG), shape) + drift


def record(performance, limits=None):
    """The recorded ``(T, 20)`` angles: the performance plus noise, clamped and rounded."""
    lower, upper = joint_limits() if limits is None else limits
    rng = np.random.default_rng([performance.seed, 1])
    lo = np.ceil(lower * 10**DECIMALS) / 10**DECIMALS
    hi = np.floor(upper * 10**DECIMALS) / 10**DECIMALS
    noisy = performance.angles + capture_noise(performance.angles.shape, rng)
    return np.round(np.clip(noisy, lo, hi), DECIMALS)


# ---------------------------------------------------------------- files

DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "whole_body"
MANIFEST = "manifest.csv"
MANIFEST_COLUMNS = ("file", "behaviour", "role", "repetition", "frames", "seed",
                    "generator_version")
REGENERATE = "python -m robot.whole_body"
#: Tolerance of the time column against the 50 Hz grid, seconds.
TIME_TOLERANCE = 1e-6


def role(behaviour):
    """``known`` (Table 1's proto-symbols), ``unknown`` or ``generation`` (stepping)."""
    return "known" if behaviour in KNOWN else "unknown" if behaviour == UNKNOWN else "generation"


def file_name(behaviour, repetition):
    """``<behaviour>_rep<NN>.csv``."""
    return f"{behaviour}_rep{repetition:02d}.csv"


def generate(out_dir=DATA_DIR):
    """Write every recording and ``manifest.csv`` to ``out_dir``; return the performances.

    The folder is checked first, and the files are written whole or not at all
    (:mod:`robot.files`).
    """
    out_dir = check_out_dir(out_dir)
    limits = joint_limits()
    manifest = [MANIFEST_COLUMNS]
    texts, made = {}, {}
    for behaviour in ALL_BEHAVIOURS:
        made[behaviour] = []
        for r in range(1, N_REPETITIONS + 1):
            performance = perform(behaviour, r, limits)
            angles = record(performance, limits)
            check_angles(angles, *limits, WHOLE_BODY_JOINTS, f"{behaviour} repetition {r}",
                         RecordingError)
            check_sides(behaviour, angles, f"{behaviour} repetition {r}")
            name = file_name(behaviour, r)
            texts[name] = recording_text(performance.times, angles, WHOLE_BODY_JOINTS, DECIMALS)
            manifest.append((name, behaviour, role(behaviour), str(r), str(len(angles)),
                             str(performance.seed), GENERATOR_VERSION))
            made[behaviour].append(performance)
    texts[MANIFEST] = csv_text(manifest)
    write_files(out_dir, texts)
    return made


def read_recording(path, frames=None, limits=None):
    """Read one recording: ``(times (T,), angles (T, 20))`` in seconds and radians.

    Raises :class:`RecordingError` naming the file and the value for a wrong
    header (another joint count or order), a short line, a value that is not a
    finite number, a time column off the 50 Hz grid, fewer or more frames than
    ``frames`` (the manifest's count: a truncated recording), fewer than 2
    frames, or an angle beyond the iCub's joint limits (a file in degrees:
    :func:`robot.files.check_angles`).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no recording {path}; regenerate it with `{REGENERATE}`")
    rows = read_rows(path, RecordingError)
    expected = ("time",) + WHOLE_BODY_JOINTS
    if not rows or tuple(c.strip() for c in rows[0]) != expected:
        header = rows[0] if rows else []
        raise RecordingError(
            f"{path}: header has {max(len(header) - 1, 0)} joint columns {header[1:]}, "
            f"expected the {len(WHOLE_BODY_JOINTS)} columns time,{','.join(WHOLE_BODY_JOINTS)}")
    body = rows[1:]
    values = np.empty((len(body), len(expected)))
    for i, row in enumerate(body):
        if len(row) != len(expected):
            raise RecordingError(f"{path}: line {i + 2} has {len(row)} fields, expected "
                                 f"{len(expected)} (a truncated recording?)")
        for j, cell in enumerate(row):
            try:
                values[i, j] = float(cell)
            except ValueError:
                raise RecordingError(f"{path}: column {expected[j]!r}, line {i + 2}: {cell!r} "
                                     "is not a number") from None
            if not np.isfinite(values[i, j]):
                raise RecordingError(f"{path}: column {expected[j]!r}, line {i + 2}: {cell!r} "
                                     "is not finite")
    if frames is not None and len(values) != frames:
        raise RecordingError(f"{path}: {len(values)} frames, the manifest lists {frames} "
                             "(a truncated recording)")
    times = values[:, 0]
    grid = np.arange(len(times)) / SAMPLE_RATE_HZ
    off = np.flatnonzero(np.abs(times - grid) > TIME_TOLERANCE)
    if off.size:
        i = off[0]
        raise RecordingError(f"{path}: time {times[i]!r} at line {i + 2} is off the "
                             f"{SAMPLE_RATE_HZ:g} Hz grid (expected {grid[i]:.6f} s)")
    check_angles(values[:, 1:], *(joint_limits() if limits is None else limits),
                 WHOLE_BODY_JOINTS, str(path), RecordingError)
    return times, values[:, 1:]


def _manifest_int(path, line, column, cell, lowest):
    try:
        value = int(cell)
    except ValueError:
        value = None
    if value is None or value < lowest:
        raise RecordingError(f"{path}, line {line}: {column} {cell!r} is not an integer "
                             f">= {lowest}")
    return value


def load_manifest(data_dir=None):
    """The manifest's rows as dicts (``repetition``, ``frames`` and ``seed`` as int), checked.

    Raises :class:`RecordingError` naming the file (and the line) for what does not
    decode as UTF-8 CSV, other columns, a short or long row, a value that is not
    an integer (``frames`` at least 2), an unknown behaviour or a wrong role, a
    ``file`` that is not ``<behaviour>_rep<NN>.csv`` (no path: ``../x`` is refused),
    a file or a repetition listed twice, a behaviour without its repetitions
    1..:data:`N_REPETITIONS`, and a recording in the folder that it does not list.
    """
    data_dir = DATA_DIR if data_dir is None else Path(data_dir)
    path = data_dir / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"no manifest {path}; regenerate it with `{REGENERATE}`")
    lines = read_rows(path, RecordingError)
    if not lines or tuple(lines[0]) != MANIFEST_COLUMNS:
        raise RecordingError(f"{path}: columns {lines[0] if lines else []} do not match "
                             f"{list(MANIFEST_COLUMNS)}")
    rows, seen = [], {}
    for line, cells in enumerate(lines[1:], start=2):
        if len(cells) != len(MANIFEST_COLUMNS):
            raise RecordingError(f"{path}, line {line}: {len(cells)} fields, expected "
                                 f"{len(MANIFEST_COLUMNS)} ({','.join(MANIFEST_COLUMNS)})")
        row = dict(zip(MANIFEST_COLUMNS, cells, strict=True))
        if row["behaviour"] not in ALL_BEHAVIOURS:
            raise RecordingError(f"{path}, line {line}: unknown behaviour {row['behaviour']!r}; "
                                 f"expected one of {ALL_BEHAVIOURS}")
        row["repetition"] = _manifest_int(path, line, "repetition", row["repetition"], 1)
        row["frames"] = _manifest_int(path, line, "frames", row["frames"], 2)
        row["seed"] = _manifest_int(path, line, "seed", row["seed"], 0)
        expected = file_name(row["behaviour"], row["repetition"])
        if row["file"] != expected or row["role"] != role(row["behaviour"]):
            raise RecordingError(f"{path}, line {line}: {row['file']!r} ({row['role']}) is "
                                 f"listed as {row['behaviour']} repetition {row['repetition']}, "
                                 f"whose file is {expected!r} ({role(row['behaviour'])})")
        if row["file"] in seen:
            raise RecordingError(f"{path}, line {line}: {row['file']!r} is listed twice "
                                 f"(first on line {seen[row['file']]})")
        seen[row["file"]] = line
        rows.append(row)
    for behaviour in {r["behaviour"] for r in rows}:
        repetitions = sorted(r["repetition"] for r in rows if r["behaviour"] == behaviour)
        if repetitions != list(range(1, N_REPETITIONS + 1)):
            missing = sorted(set(range(1, N_REPETITIONS + 1)) - set(repetitions))
            raise RecordingError(f"{path}: {behaviour!r} has repetitions {repetitions}, expected "
                                 f"1..{N_REPETITIONS} (missing {missing}); regenerate with "
                                 f"`{REGENERATE}`")
    unlisted = sorted(p.name for p in data_dir.glob("*.csv") if p.name not in {*seen, MANIFEST})
    if unlisted:
        raise RecordingError(f"{data_dir}: recording(s) without a manifest entry: {unlisted}")
    return rows


#: The side each behaviour favours, as its key poses make it (:data:`BEHAVIOURS`), and how
#: that shows in a recording: ``(name, joint, statistic)`` with ``range`` (the right
#: ``joint`` moves over a wider range than the left) or ``lead`` (over the first quarter
#: of the frames the left ``joint`` is lower on average than the right: the left knee
#: flexes first). A recording whose left and right columns are exchanged under a correct
#: header reverses the sign (:func:`check_sides`).
SIDES = {
    "swing": ("a right forehand", "shoulder_yaw", "range"),
    "kick": ("a right-leg kick", "knee", "range"),
    "walk": ("led by the left leg", "knee", "lead"),
    "back": ("led by the left leg", "knee", "lead"),
    "step": ("led by the left leg", "knee", "lead"),
}


def check_sides(behaviour, angles, where):
    """A :class:`RecordingError` naming ``where`` if ``angles`` ``(T, 20)`` of ``behaviour``
    favour the other side than its key poses do (:data:`SIDES`): left and right exchanged."""
    if behaviour not in SIDES:
        return
    story, joint, statistic = SIDES[behaviour]
    left, right = (angles[:, WHOLE_BODY_JOINTS.index(f"{s}_{joint}")] for s in "lr")
    if statistic == "range":
        margin, text = np.ptp(right) - np.ptp(left), "moves over a wider range than"
    else:
        quarter = max(len(angles) // 4, 1)
        margin, text = np.mean(right[:quarter] - left[:quarter]), "flexes before"
    if not margin > 0:
        raise RecordingError(f"{where}: {behaviour} is {story}, but l_{joint} {text} r_{joint} "
                             f"(by {-margin:.3f} rad): are the left and right columns "
                             "exchanged?")


def load_behaviour(behaviour, data_dir=None):
    """The recordings of ``behaviour``, ``[(T_k, 20) radians, ...]`` in repetition order.

    The manifest is checked (:func:`load_manifest`), every recording against its row
    (:func:`read_recording`) and its sides (:func:`check_sides`).
    """
    if behaviour not in ALL_BEHAVIOURS:
        raise ValueError(f"unknown behaviour {behaviour!r}; expected one of {ALL_BEHAVIOURS}")
    data_dir = DATA_DIR if data_dir is None else Path(data_dir)
    limits = joint_limits()
    rows = sorted((r for r in load_manifest(data_dir) if r["behaviour"] == behaviour),
                  key=lambda r: r["repetition"])
    if not rows:
        raise RecordingError(f"{data_dir / MANIFEST}: no recordings of {behaviour!r}")
    recordings = []
    for r in rows:
        angles = read_recording(data_dir / r["file"], r["frames"], limits)[1]
        check_sides(behaviour, angles, data_dir / r["file"])
        recordings.append(angles)
    return recordings


def load_all(behaviours=ALL_BEHAVIOURS, data_dir=None):
    """``{behaviour: [(T_k, 20) arrays]}`` for ``behaviours``."""
    return {b: load_behaviour(b, data_dir) for b in behaviours}


# ---------------------------------------------------------------- drawing


def load_performer():
    """The human performer (:func:`robot.human.load_human`) with the 20 joints as its columns."""
    from robot.human import human_model
    from robot.kinematics import Body

    model, base_height = human_model()
    return Body(model, base_height, joint_names=WHOLE_BODY_JOINTS)


def skeleton(body, angles, trunk_pitch=0.0):
    """Segments ``(n, 2, 3)`` of ``body`` in a 20-joint posture, standing on the floor.

    The whole figure is pitched forward by ``trunk_pitch`` (radians) about the
    root and then lowered or raised so that its lowest point touches the floor.
    """
    from robot.drawing import _skeleton

    segments, _ = _skeleton(body, body.configuration(angles))
    c, s = np.cos(trunk_pitch), np.sin(trunk_pitch)
    # x backward, z up: pitching forward turns +z towards -x.
    rotation = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    root = np.array([0.0, 0.0, body.base_height])
    segments = (segments - root) @ rotation.T + root
    segments[..., 2] -= segments[..., 2].min()
    return segments


def key_frames_figure(behaviours=KNOWN + (UNKNOWN,), repetition=1, n_keys=4, body=None):
    """The performer at ``n_keys`` key poses of each behaviour (Fig. 4 analogue).

    One row per behaviour, side views (forward to the right), the noise-free
    performance of ``repetition``. Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    body = load_performer() if body is None else body
    fig, axes = plt.subplots(len(behaviours), n_keys, figsize=(1.9 * n_keys, 2.1 * len(behaviours)),
                             subplot_kw={"projection": "3d"}, squeeze=False)
    for row, behaviour in zip(axes, behaviours, strict=True):
        performance = perform(behaviour, repetition)
        keys = np.array(performance.key_frames)
        chosen = keys[np.round(np.linspace(1, len(keys) - 2, n_keys)).astype(int)]
        pitch = np.deg2rad(TRUNK_PITCH_DEG.get(behaviour, 0.0))
        for ax, frame in zip(row, chosen, strict=True):
            for a, b in skeleton(body, performance.angles[frame], pitch):
                ax.plot(-np.array([a[0], b[0]]), [a[1], b[1]], [a[2], b[2]], color="C0", lw=1.5)
            ax.view_init(elev=5, azim=-90)
            ax.set(xlim=(-0.9, 0.9), ylim=(-0.9, 0.9), zlim=(0.0, 1.8), xticks=[], yticks=[],
                   zticks=[])
            ax.set_box_aspect((1, 1, 1))
            ax.set_title(f"{behaviour}, t = {performance.times[frame]:.2f} s", fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None):
    generator_main(__doc__, generate, DATA_DIR, argv)


if __name__ == "__main__":
    main()
