"""The project's demonstrations of the human demonstrator (``data/demonstrations/``).

Written by :mod:`robot.demonstrator` (``python -m robot.demonstrator``) with the
human model of :mod:`robot.human`; read with the body-agnostic loader of
:mod:`mimesis.demonstrations`, to which this module gives the folder, the
recorded joints (:data:`~robot.kinematics.ARM_JOINTS`) and the command that
regenerates the files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mimesis import demonstrations as loader
from robot.files import check_angles
from robot.kinematics import ARM_JOINTS

#: The four primitives of Huang 2013 Sec. III, in the order of their seeds.
PRIMITIVES = ("small_box", "big_box", "low_box", "high_box")

#: Frames per second of the recordings (the Kinect's 30 Hz), and of every motion
#: generated from models trained on them.
SAMPLE_RATE_HZ = 30.0

#: The committed demonstrations, in the repository.
DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "demonstrations"

#: Largest magnitude of a recorded angle, radians: a full turn; beyond it a
#: file holds degrees.
FULL_TURN = 2 * np.pi

#: The command that regenerates them bit for bit.
REGENERATE = "python -m robot.demonstrator"


def load_primitive(primitive, data_dir=None, include_raw=False):
    """The 15 training sequences of ``primitive`` (5 repetitions x 3 cut-offs), checked.

    A :class:`mimesis.demonstrations.Demonstrations` of ``(T, 8)`` arrays in
    :data:`~robot.kinematics.ARM_JOINTS` order, radians; ``include_raw`` adds the
    unfiltered recordings. ``data_dir`` defaults to :data:`DATA_DIR`.
    """
    if primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {primitive!r}; expected one of {PRIMITIVES}")
    return loader.load_primitive(primitive, DATA_DIR if data_dir is None else data_dir,
                                 ARM_JOINTS, include_raw=include_raw, regenerate=REGENERATE)


def load_manifest(data_dir=None):
    """The manifest's entries (:class:`mimesis.demonstrations.ManifestEntry`), checked."""
    return loader.load_manifest(DATA_DIR if data_dir is None else data_dir, REGENERATE)


def load_scenes(data_dir=None):
    """The physical story of each primitive (``scenes.json``) as a dict."""
    return loader.load_scenes(DATA_DIR if data_dir is None else data_dir, REGENERATE)


def read_recording(path):
    """One recording of the human's arm joints: ``(times (T,), angles (T, 8))``, radians.

    Raises :class:`~mimesis.demonstrations.DemonstrationError` naming the file
    for what :func:`mimesis.demonstrations.read_recording` rejects, fewer than 2
    frames, or an angle beyond a full turn, +-2 pi (a file in degrees; see
    :func:`robot.files.check_angles`). The joint limits of the scene file are
    checked by :func:`load_primitive`.
    """
    times, angles = loader.read_recording(path, ARM_JOINTS, REGENERATE)
    turn = np.full(len(ARM_JOINTS), FULL_TURN)
    check_angles(angles, -turn, turn, ARM_JOINTS, path, loader.DemonstrationError)
    return times, angles
