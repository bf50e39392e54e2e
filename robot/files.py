"""The dataset files of the bodies: written whole or not at all, their angles checked.

The generators (:mod:`robot.demonstrator`, :mod:`robot.whole_body`) check
their output folder before any computing (:func:`check_out_dir`), compute every
file's text (:func:`recording_text`, :func:`csv_text`), then put the set in
place with :func:`write_files`; their readers check the recorded angles with
:func:`check_angles`.
"""

from __future__ import annotations

import csv
import io
import os
import signal
import tempfile
from pathlib import Path

import numpy as np


def check_out_dir(out_dir) -> Path:
    """``out_dir`` as a path if files can be written there; a ``ValueError`` naming it if not.

    It must be a folder, or not exist yet under a folder in which one can be
    made. Nothing is left behind.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"output folder {out_dir} exists and is not a folder")
    existing = out_dir
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"output folder {out_dir} cannot be created: {existing} is not a folder")
    try:
        if existing == out_dir:
            tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-check-").close()
        else:
            Path(tempfile.mkdtemp(prefix=".write-check-", dir=existing)).rmdir()
    except OSError as error:
        where = "written" if existing == out_dir else f"created in {existing}"
        raise ValueError(f"output folder {out_dir} cannot be {where}: {error.strerror}") from None
    return out_dir


def write_files(out_dir, texts: dict[str, str]) -> None:
    """Write ``texts`` (``{file name: text}``) into ``out_dir``, whole or not at all.

    Each text is first written to a temporary file in ``out_dir``; only when
    all are written are they renamed into place, in the order of ``texts`` (an
    index such as the manifest goes last), with SIGINT and SIGTERM held off
    meanwhile. A failure or an interrupt before that removes the temporary
    files and leaves the folder's files as they were. Files of ``out_dir`` not
    in ``texts`` are left alone.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    temporary = {}
    try:
        for name, text in texts.items():
            temporary[name] = out_dir / f".{name}.{os.getpid()}.tmp"
            temporary[name].write_text(text, encoding="utf-8", newline="")
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            for name, path in temporary.items():
                os.replace(path, out_dir / name)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)
    finally:
        for path in temporary.values():
            path.unlink(missing_ok=True)


def recording_text(times, angles, joint_names, decimals) -> str:
    """The CSV text of a recording: a ``time`` column and one per joint, ``decimals`` places."""
    lines = [",".join(("time",) + tuple(joint_names))]
    lines += [f"{t:.{decimals}f}," + ",".join(f"{a:.{decimals}f}" for a in row)
              for t, row in zip(times, angles, strict=True)]
    return "\n".join(lines) + "\n"


def csv_text(rows) -> str:
    """The CSV text of ``rows`` (the header, then the rows; sequences of strings), ``\\n`` ends."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue()


def check_angles(angles, lower, upper, joint_names, where, error=ValueError):
    """Raise ``error`` unless ``angles`` (T, D) has 2 or more frames, all within the limits.

    ``lower`` and ``upper`` are ``(D,)`` radians. The message names ``where``
    (a file, say), the joint, the frame and the value; a value beyond a full
    turn (|value| > 2 pi) is reported as probably in degrees.
    """
    if len(angles) < 2:
        raise error(f"{where}: {len(angles)} frame(s); a recording needs at least 2")
    excess = np.maximum(angles - upper, lower - angles)
    bad = np.argwhere(excess > 1e-9)
    if bad.size:
        t, j = bad[np.argmax(excess[tuple(bad.T)])]
        value = float(angles[t, j])
        hint = ("; the file looks like degrees, it must hold radians"
                if abs(value) > 2 * np.pi else "")
        raise error(f"{where}: {joint_names[j]} = {value!r} rad at frame {t} is beyond its "
                    f"limits [{lower[j]:.4f}, {upper[j]:.4f}] rad{hint}")
