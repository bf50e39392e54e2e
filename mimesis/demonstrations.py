"""Load a folder of demonstrations as training sequences, checking every file.

Huang 2013 (Sec. III) records each primitive five times and low-pass filters
every recording at 1, 5 and 10 Hz; all filtered copies are training data, so a
primitive has 15 sequences in 5 groups (the repetition each was filtered from,
which cross-validation must keep together). This module knows the folder's
format, not the body that was recorded: the joint names and the folder are
arguments (the project's own set is bound in :mod:`robot.demonstrations`).

The format (``data/README.md``):

* one CSV file per recording with the header ``time,<joint names>``: time in
  seconds from 0 at the sample rate, joint angles in radians;
* ``manifest.csv`` lists every file (a plain name in the folder, beginning with
  its primitive's name) with its primitive, repetition, filter cut-off (empty
  for the raw, unfiltered recording), ``training`` (``1`` or ``0``), its seed and
  the generator version;
* ``scenes.json`` gives the sample rate, the recorded body's joint limits
  (``joint_limits_rad``: joint name -> [lower, upper]) and, per primitive and
  repetition, its seed and duration.

Each recording is checked against both: its primitive and repetition exist in
``scenes.json`` with the manifest's seed, it has the repetition's duration and
frame count at the sample rate (a file cut at a line end is caught), and every
angle lies within the body's limits (a file in degrees, or two columns swapped
under a correct header, is caught). Every failure raises
:class:`DemonstrationError` naming the file and the cause.
"""

from __future__ import annotations

import contextlib
import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MANIFEST = "manifest.csv"
MANIFEST_COLUMNS = ("file", "primitive", "repetition", "cutoff_hz", "training", "seed",
                    "generator_version")
SCENES_FILE = "scenes.json"
#: Tolerance on times and durations, seconds: the files round times to 6 decimals.
TIME_TOLERANCE = 1.5e-6


class DemonstrationError(ValueError):
    """A demonstration file, the manifest or the scene file is malformed or inconsistent."""


@dataclass(frozen=True)
class Demonstrations:
    """The training sequences of one primitive, ready for ``LeftToRightHMM.fit``."""

    primitive: str
    sequences: list  #: of (T_k, D) float arrays, radians
    groups: np.ndarray  #: (n,) int, the repetition each sequence was filtered from
    times: list  #: of (T_k,) float arrays, seconds
    joint_names: tuple
    files: tuple  #: of Path, one per sequence
    cutoffs_hz: tuple  #: of float, one per sequence


@dataclass(frozen=True)
class ManifestEntry:
    """One row of ``manifest.csv``."""

    file: str
    primitive: str
    repetition: int
    cutoff_hz: float | None  #: None for the raw, unfiltered recording
    training: bool
    seed: int
    generator_version: str


def _hint(regenerate):
    return f"; regenerate it with `{regenerate}`" if regenerate else ""


def _data_dir(data_dir, regenerate=None):
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(f"no demonstrations directory {data_dir}{_hint(regenerate)}")
    return data_dir


def read_rows(path, error=DemonstrationError):
    """The CSV rows of ``path``; decoding and CSV errors raise ``error`` naming the file."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.reader(f))
    except UnicodeDecodeError as err:
        raise error(f"{path}: not UTF-8 text ({err})") from None
    except csv.Error as err:
        raise error(f"{path}: not a readable CSV file ({err})") from None


def read_recording(path, joint_names, regenerate=None):
    """Read one recording: ``(times (T,), angles (T, D))`` for ``D = len(joint_names)``.

    Raises :class:`DemonstrationError` naming the file and the column for a
    file that is not UTF-8 CSV, a missing, extra or misnamed column, a value
    that is not a finite number, or a time column that does not strictly
    increase; ``TypeError`` for ``joint_names`` that are not a sequence of names.
    ``regenerate`` (a command) is named when the file is missing.
    """
    path = Path(path)
    joint_names = _joint_names(joint_names)
    if not path.is_file():
        raise FileNotFoundError(f"no recording {path}{_hint(regenerate)}")
    rows = read_rows(path)
    if not rows or not rows[0]:
        raise DemonstrationError(f"{path}: empty file, expected a header row")
    header, body = tuple(c.strip() for c in rows[0]), rows[1:]
    expected = ("time",) + joint_names
    if header != expected:
        missing = [c for c in expected if c not in header]
        extra = [c for c in header if c not in expected]
        raise DemonstrationError(
            f"{path}: columns {list(header)} do not match the expected {list(expected)}"
            + (f"; missing column(s) {missing}" if missing else "")
            + (f"; unexpected column(s) {extra}" if extra else "")
            + (f"; {len(header) - 1} joint columns instead of {len(joint_names)}"
               if len(header) != len(expected) else "")
        )
    if not body:
        raise DemonstrationError(f"{path}: no samples after the header")
    values = np.empty((len(body), len(expected)))
    for i, row in enumerate(body):
        if len(row) != len(expected):
            raise DemonstrationError(
                f"{path}: line {i + 2} has {len(row)} fields, expected {len(expected)}"
            )
        for j, cell in enumerate(row):
            try:
                values[i, j] = float(cell)
            except ValueError:
                raise DemonstrationError(
                    f"{path}: column {expected[j]!r}, line {i + 2}: {cell!r} is not a number"
                ) from None
            if not np.isfinite(values[i, j]):
                raise DemonstrationError(
                    f"{path}: column {expected[j]!r}, line {i + 2}: {cell!r} is not finite"
                )
    times = values[:, 0]
    step = np.diff(times)
    if (step <= 0).any():
        i = int(np.argmax(step <= 0)) + 1
        raise DemonstrationError(
            f"{path}: column 'time' does not strictly increase at line {i + 2} "
            f"({times[i - 1]} then {times[i]})"
        )
    return times, values[:, 1:]


def _manifest_value(path, line, row, column, parse):
    try:
        return parse(row[column])
    except (TypeError, ValueError):
        raise DemonstrationError(
            f"{path}, line {line} (file {row.get('file')!r}): column {column!r} has "
            f"{row[column]!r}"
        ) from None


def _training(value):
    if value not in ("0", "1"):
        raise ValueError(value)
    return value == "1"


def _cutoff(value):
    """A filtered copy's cut-off, a positive number of Hz; empty for the raw recording."""
    if not value:
        return None
    cutoff = float(value)
    if not (np.isfinite(cutoff) and cutoff > 0):
        raise ValueError(value)
    return cutoff


def _joint_names(joint_names):
    """``joint_names`` as a tuple; a string or a non-iterable raises ``TypeError`` naming it."""
    if not isinstance(joint_names, str):
        with contextlib.suppress(TypeError):
            return tuple(joint_names)
    raise TypeError(f"joint_names must be a sequence of joint names, got {joint_names!r}")


def _file_name(value):
    """A plain file name inside the folder: no directory part, not absolute, not hidden."""
    if not value or Path(value).name != value or value in (".", "..") or "\\" in value:
        raise ValueError(value)
    return value


def load_manifest(data_dir, regenerate=None):
    """The manifest's entries, in file order (list of :class:`ManifestEntry`).

    Raises :class:`DemonstrationError` naming the line and file for a bad value
    (``training`` must be ``0`` or ``1``; ``file`` a plain name inside
    ``data_dir``; ``cutoff_hz`` empty or a positive number), a file listed twice,
    or a recording in the folder that the manifest does not list.
    """
    data_dir = _data_dir(data_dir, regenerate)
    path = data_dir / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"no manifest {path}{_hint(regenerate)}")
    rows = read_rows(path)
    columns = tuple(rows[0]) if rows else ()
    if columns != MANIFEST_COLUMNS:
        raise DemonstrationError(
            f"{path}: columns {list(columns)} do not match the expected {list(MANIFEST_COLUMNS)}"
        )
    entries, seen = [], {}
    for line, cells in enumerate(rows[1:], start=2):
        if len(cells) != len(columns):
            raise DemonstrationError(
                f"{path}, line {line}: {len(cells)} fields, expected {len(columns)}"
            )
        row = dict(zip(columns, cells, strict=True))
        entry = ManifestEntry(
            file=_manifest_value(path, line, row, "file", _file_name),
            primitive=row["primitive"],
            repetition=_manifest_value(path, line, row, "repetition", int),
            cutoff_hz=_manifest_value(path, line, row, "cutoff_hz", _cutoff),
            training=_manifest_value(path, line, row, "training", _training),
            seed=_manifest_value(path, line, row, "seed", int),
            generator_version=row["generator_version"],
        )
        if entry.file in seen:
            raise DemonstrationError(
                f"{path}, line {line}: file {entry.file!r} is listed twice "
                f"(first on line {seen[entry.file]})"
            )
        if not entry.file.startswith(entry.primitive + "_"):
            raise DemonstrationError(
                f"{path}, line {line}: file {entry.file!r} is labelled primitive "
                f"{entry.primitive!r}, but its name does not begin with it"
            )
        seen[entry.file] = line
        entries.append(entry)
    unlisted = sorted(p.name for p in data_dir.glob("*.csv")
                      if p.name not in set(seen) | {MANIFEST})
    if unlisted:
        raise DemonstrationError(
            f"{data_dir}: recording(s) without a manifest entry: {unlisted}{_hint(regenerate)}"
        )
    return entries


def load_scenes(data_dir, regenerate=None):
    """The scene file (``scenes.json``) of a demonstrations folder, as a dict."""
    path = _data_dir(data_dir, regenerate) / SCENES_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no scene file {path}{_hint(regenerate)}")
    try:
        scenes = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as err:
        raise DemonstrationError(f"{path}: not UTF-8 text ({err})") from None
    except json.JSONDecodeError as err:
        raise DemonstrationError(f"{path}: not valid JSON ({err})") from None
    for key in ("sample_rate_hz", "joint_limits_rad", "primitives"):
        if key not in scenes:
            raise DemonstrationError(f"{path}: no {key!r} entry")
    rate = scenes["sample_rate_hz"]
    if not (isinstance(rate, int | float) and np.isfinite(rate) and rate > 0):
        raise DemonstrationError(f"{path}: sample_rate_hz must be a positive number; got "
                                 f"{rate!r}")
    return scenes


def joint_limits(scenes, joint_names, path=SCENES_FILE):
    """``(lower (D,), upper (D,))`` radians of ``joint_names`` from a scene file's dict."""
    limits = scenes["joint_limits_rad"]
    missing = [j for j in joint_names if j not in limits]
    if missing:
        raise DemonstrationError(f"{path}: no joint limits for {missing}")
    for j in joint_names:
        pair = limits[j]
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(v, int | float) and not isinstance(v, bool) for v in pair)):
            raise DemonstrationError(f"{path}: joint {j!r} has limits {pair!r}, expected "
                                     "[lower, upper] in radians")
    lower, upper = np.array([limits[j] for j in joint_names], dtype=float).T
    if not (lower < upper).all():
        j = int(np.argmax(~(lower < upper)))
        raise DemonstrationError(f"{path}: joint {joint_names[j]!r} has limits "
                                 f"{limits[joint_names[j]]}, lower not below upper")
    return lower, upper


def _repetition(scenes, entry, path):
    """The scene file's record of ``entry``'s repetition, checked against the manifest."""
    primitives = scenes["primitives"]
    if entry.primitive not in primitives:
        raise DemonstrationError(f"{path}: primitive {entry.primitive!r} of {entry.file} "
                                 f"is not in {SCENES_FILE} ({sorted(primitives)})")
    scene_file = path.parent / SCENES_FILE
    try:
        reps = {r["repetition"]: r for r in primitives[entry.primitive]["repetitions"]}
    except (KeyError, TypeError) as err:
        raise DemonstrationError(f"{scene_file}: the entry of {entry.primitive!r} lacks {err} "
                                 f"(needed to check {entry.file})") from None
    if entry.repetition not in reps:
        raise DemonstrationError(f"{path}: {entry.file} is repetition {entry.repetition} of "
                                 f"{entry.primitive!r}, which {SCENES_FILE} does not have")
    rep = reps[entry.repetition]
    missing = [key for key in ("seed", "duration_s") if key not in rep]
    if missing:
        raise DemonstrationError(f"{scene_file}: the entry of {entry.primitive!r} lacks "
                                 f"{missing[0]!r} (needed to check {entry.file})")
    if rep["seed"] != entry.seed:
        raise DemonstrationError(
            f"{path}: {entry.file} has seed {entry.seed} in the manifest, but {SCENES_FILE} "
            f"gives {entry.primitive!r} repetition {entry.repetition} seed {rep['seed']}"
        )
    return rep


def check_recording(path, times, angles, joint_names, lower, upper, duration_s,
                    sample_rate_hz):
    """Raise :class:`DemonstrationError` unless a read recording fits its scene.

    The recording must start at 0, step by 1 / ``sample_rate_hz``, last
    ``duration_s`` seconds (so it has ``round(duration_s * rate) + 1`` frames),
    and keep every angle within ``[lower, upper]`` (radians, per joint).
    """
    expected = int(round(duration_s * sample_rate_hz)) + 1
    if len(times) != expected or abs(times[-1] - duration_s) > TIME_TOLERANCE:
        raise DemonstrationError(
            f"{path}: {len(times)} frames ending at {times[-1]:.6f} s, but its scene lasts "
            f"{duration_s} s ({expected} frames at {sample_rate_hz:g} Hz): cut short, "
            "padded or another repetition's file"
        )
    step = np.abs(times - np.arange(len(times)) / sample_rate_hz)
    if step.max() > TIME_TOLERANCE:
        k = int(np.argmax(step))
        raise DemonstrationError(f"{path}: line {k + 2} has time {times[k]}, not on the "
                                 f"{sample_rate_hz:g} Hz grid ({k / sample_rate_hz:.6f} s)")
    excess = np.maximum(angles - upper, lower - angles)
    if (excess > 0).any():
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        raise DemonstrationError(
            f"{path}: column {joint_names[j]!r}, line {k + 2}: {angles[k, j]} rad is outside "
            f"the joint's limits [{lower[j]}, {upper[j]}] (a file in degrees, or columns "
            "swapped?)"
        )


def load_primitive(primitive, data_dir, joint_names, include_raw=False, regenerate=None):
    """The training sequences of ``primitive`` in ``data_dir`` and their groups.

    Returns :class:`Demonstrations` with one ``(T, len(joint_names))`` sequence
    per filtered recording, ordered by repetition then cut-off. With
    ``include_raw=True`` the unfiltered recordings are included too (they are
    not training data). Every file is checked against the manifest and the
    scene file (module docstring); ``regenerate`` is the command named in the
    errors of missing files.
    """
    data_dir = _data_dir(data_dir, regenerate)
    joint_names = _joint_names(joint_names)
    scenes = load_scenes(data_dir, regenerate)
    if primitive not in scenes["primitives"]:
        raise ValueError(f"unknown primitive {primitive!r}; {data_dir / SCENES_FILE} has "
                         f"{list(scenes['primitives'])}")
    lower, upper = joint_limits(scenes, joint_names, data_dir / SCENES_FILE)
    manifest = load_manifest(data_dir, regenerate)
    entries = [e for e in manifest if e.primitive == primitive and (e.training or include_raw)]
    if not entries:
        raise DemonstrationError(f"{data_dir / MANIFEST}: no recordings of {primitive!r}"
                                 f"{_hint(regenerate)}")
    copies = {}
    for e in entries:
        key = (e.repetition, e.cutoff_hz)
        if key in copies:
            raise DemonstrationError(
                f"{data_dir / MANIFEST}: {copies[key]} and {e.file} are both repetition "
                f"{e.repetition} of {primitive!r} at cut-off {e.cutoff_hz} Hz"
            )
        copies[key] = e.file
    entries.sort(key=lambda e: (e.repetition, -1.0 if e.cutoff_hz is None else e.cutoff_hz))
    times, sequences = [], []
    for e in entries:
        rep = _repetition(scenes, e, data_dir / MANIFEST)
        path = data_dir / e.file
        if path.resolve().parent != data_dir.resolve():
            raise DemonstrationError(f"{data_dir / MANIFEST}: {e.file} resolves to "
                                     f"{path.resolve()}, outside {data_dir}")
        t, angles = read_recording(path, joint_names, regenerate)
        check_recording(path, t, angles, joint_names, lower, upper, rep["duration_s"],
                        scenes["sample_rate_hz"])
        times.append(t)
        sequences.append(angles)
    return Demonstrations(
        primitive=primitive,
        sequences=sequences,
        groups=np.array([e.repetition for e in entries], dtype=int),
        times=times,
        joint_names=joint_names,
        files=tuple(data_dir / e.file for e in entries),
        cutoffs_hz=tuple(e.cutoff_hz for e in entries),
    )
