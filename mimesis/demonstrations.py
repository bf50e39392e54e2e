"""Load the demonstrations (``data/demonstrations/``) as training sequences.

Huang 2013 (Sec. III) records each primitive five times and low-pass filters
every recording at 1, 5 and 10 Hz; all filtered copies are training data, so a
primitive has 15 sequences in 5 groups (the repetition each was filtered from,
which cross-validation must keep together). This module only reads the files:
it knows joint names and columns, not bodies. The files are written by
``python -m robot.demonstrator``; their format is described in ``data/README.md``.

A recording is a CSV file with the header ``time,<8 joint names>``: time in
seconds (strictly increasing), joint angles in radians. ``manifest.csv`` lists
every file with its primitive, repetition, filter cut-off (empty for the raw,
unfiltered recording), whether it is training data, its seed and the generator
version.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: The four primitives of Huang 2013 Sec. III.
PRIMITIVES = ("small_box", "big_box", "low_box", "high_box")

#: The recorded joints, in column order (the iCub's names for the paper's 8 DOF).
JOINT_NAMES = (
    "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
    "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
)

#: The committed demonstrations, next to the package.
DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "demonstrations"

MANIFEST = "manifest.csv"
MANIFEST_COLUMNS = ("file", "primitive", "repetition", "cutoff_hz", "training", "seed",
                    "generator_version")
REGENERATE = "python -m robot.demonstrator"


class DemonstrationError(ValueError):
    """A demonstration file or the manifest is missing or malformed."""


@dataclass(frozen=True)
class Demonstrations:
    """The training sequences of one primitive, ready for ``LeftToRightHMM.fit``."""

    primitive: str
    sequences: list  #: of (T_k, 8) float arrays, radians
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


def _data_dir(data_dir):
    data_dir = DATA_DIR if data_dir is None else Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(
            f"no demonstrations directory {data_dir}; regenerate it with `{REGENERATE}`"
        )
    return data_dir


def read_recording(path):
    """Read one recording: ``(times (T,), angles (T, 8), joint_names)``.

    Raises :class:`DemonstrationError` naming the file and the column for a
    missing, extra or misnamed column, a value that is not a finite number, or a
    time column that does not strictly increase.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no recording {path}; regenerate it with `{REGENERATE}`")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or not rows[0]:
        raise DemonstrationError(f"{path}: empty file, expected a header row")
    header, body = tuple(c.strip() for c in rows[0]), rows[1:]
    expected = ("time",) + JOINT_NAMES
    if header != expected:
        missing = [c for c in expected if c not in header]
        extra = [c for c in header if c not in expected]
        raise DemonstrationError(
            f"{path}: columns {list(header)} do not match the expected {list(expected)}"
            + (f"; missing column(s) {missing}" if missing else "")
            + (f"; unexpected column(s) {extra}" if extra else "")
            + (f"; {len(header) - 1} joint columns instead of {len(JOINT_NAMES)}"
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
    return times, values[:, 1:], JOINT_NAMES


def load_manifest(data_dir=None):
    """The manifest's entries, in file order (list of :class:`ManifestEntry`)."""
    data_dir = _data_dir(data_dir)
    path = data_dir / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"no manifest {path}; regenerate it with `{REGENERATE}`")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
        columns = tuple(rows[0].keys()) if rows else ()
    if columns != MANIFEST_COLUMNS:
        raise DemonstrationError(
            f"{path}: columns {list(columns)} do not match the expected {list(MANIFEST_COLUMNS)}"
        )
    entries = []
    for line, row in enumerate(rows, start=2):
        try:
            entries.append(ManifestEntry(
                file=row["file"],
                primitive=row["primitive"],
                repetition=int(row["repetition"]),
                cutoff_hz=float(row["cutoff_hz"]) if row["cutoff_hz"] else None,
                training=row["training"] == "1",
                seed=int(row["seed"]),
                generator_version=row["generator_version"],
            ))
        except (TypeError, ValueError) as err:
            raise DemonstrationError(
                f"{path}, line {line} (file {row.get('file')!r}): {err}"
            ) from None
    listed = {e.file for e in entries}
    unlisted = sorted(p.name for p in data_dir.glob("*.csv") if p.name not in listed | {MANIFEST})
    if unlisted:
        raise DemonstrationError(
            f"{data_dir}: recording(s) without a manifest entry: {unlisted}; "
            f"regenerate with `{REGENERATE}`"
        )
    return entries


def load_primitive(primitive, data_dir=None, include_raw=False):
    """The training sequences of ``primitive`` and their demonstration groups.

    Returns :class:`Demonstrations` with one sequence per filtered recording
    (5 repetitions x 3 cut-offs), ordered by repetition then cut-off. With
    ``include_raw=True`` the unfiltered recordings are included too (they are
    not training data; the book uses them to show what the filters do).
    """
    if primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {primitive!r}; expected one of {PRIMITIVES}")
    data_dir = _data_dir(data_dir)
    entries = [e for e in load_manifest(data_dir)
               if e.primitive == primitive and (e.training or include_raw)]
    if not entries:
        raise DemonstrationError(
            f"{data_dir / MANIFEST}: no recordings of {primitive!r}; "
            f"regenerate with `{REGENERATE}`"
        )
    entries.sort(key=lambda e: (e.repetition, -1.0 if e.cutoff_hz is None else e.cutoff_hz))
    times, sequences = [], []
    for e in entries:
        t, angles, _ = read_recording(data_dir / e.file)
        times.append(t)
        sequences.append(angles)
    return Demonstrations(
        primitive=primitive,
        sequences=sequences,
        groups=np.array([e.repetition for e in entries], dtype=int),
        times=times,
        joint_names=JOINT_NAMES,
        files=tuple(data_dir / e.file for e in entries),
        cutoffs_hz=tuple(e.cutoff_hz for e in entries),
    )


def load_scenes(data_dir=None):
    """The physical story of each primitive (``scenes.json``) as a dict."""
    path = _data_dir(data_dir) / "scenes.json"
    if not path.is_file():
        raise FileNotFoundError(f"no scene file {path}; regenerate it with `{REGENERATE}`")
    return json.loads(path.read_text())
