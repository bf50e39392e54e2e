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
import shutil
import signal
import tempfile
from pathlib import Path

import numpy as np


def check_out_dir(out_dir) -> Path:
    """``out_dir`` as a path if files can be written there; a ``ValueError`` naming it if not.

    It must be a folder, or not exist yet under a folder in which one can be
    made (an empty name, which would mean the current folder, is refused). Nothing is
    left behind.
    """
    if not str(out_dir).strip():
        raise ValueError(f"output folder {str(out_dir)!r} is empty; name a folder")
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


#: Signals held off while a set of files is moved into place.
HELD_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})


def replace_all(moves, folder) -> None:
    """Rename every ``(new, target)`` pair of ``moves``, all of them or none.

    Each existing target is first moved aside into ``folder`` (a scratch folder on
    the targets' file system), then every new file is renamed into place, with
    :data:`HELD_SIGNALS` held off. If any rename fails (an immutable or undeletable
    target, say), the files already placed are removed and the moved-aside targets
    put back, so every target is as it was, and an ``OSError`` names the target and
    the reason. A target that is a folder is refused before anything moves.
    """
    moves = [(Path(new), Path(target)) for new, target in moves]
    for _, target in moves:
        if target.is_dir() and not target.is_symlink():
            raise IsADirectoryError(f"{target} is a folder, not a file it can replace: "
                                    "nothing replaced")
    aside, placed = [], []
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)
    try:
        target = None
        try:
            for k, (_, target) in enumerate(moves):
                if os.path.lexists(target):
                    os.rename(target, Path(folder) / f"{k}.old")
                    aside.append((target, Path(folder) / f"{k}.old"))
            for new, target in moves:
                os.rename(new, target)
                placed.append(target)
        except OSError as error:
            for path in placed:
                path.unlink(missing_ok=True)
            for path, old in reversed(aside):
                os.rename(old, path)
            raise type(error)(error.errno, f"cannot replace {target}: {error.strerror}; "
                              "no file of the set was replaced") from None
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_litter(folder, pattern, name_pid) -> list[Path]:
    """Remove what an interrupted writer left in ``folder``: the entries matching the glob
    ``pattern`` whose process (``name_pid(name)``, an int or ``None``) is no longer running.
    Returns what was removed."""
    removed = []
    for path in Path(folder).glob(pattern):
        pid = name_pid(path.name)
        if pid is None or pid == os.getpid() or _pid_alive(pid):
            continue
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
        removed.append(path)
    return removed


def _temporary_pid(name: str):
    """The process id in a temporary file name ``.NAME.PID.tmp`` or ``.NAME.PID.old``."""
    parts = name.rsplit(".", 2)
    return int(parts[1]) if len(parts) == 3 and parts[1].isdigit() else None


def write_files(out_dir, texts: dict[str, str]) -> None:
    """Write ``texts`` (``{file name: text}``) into ``out_dir``, whole or not at all.

    Temporary files that an interrupted earlier run left (``.NAME.PID.tmp`` of a
    process that is gone) are removed first. Each text is written to a temporary
    file in ``out_dir``; only when all are written are they moved into place
    together (:func:`replace_all`: all of them or none, an index such as the
    manifest among them). A failure or an interrupt before that removes the
    temporary files and leaves the folder's files as they were. Files of
    ``out_dir`` not in ``texts`` are left alone.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for suffix in ("tmp", "old"):
        remove_litter(out_dir, f".*.*.{suffix}", _temporary_pid)
    temporary = {}
    aside = Path(tempfile.mkdtemp(prefix=".aside-", suffix=f".{os.getpid()}.old", dir=out_dir))
    try:
        for name, text in texts.items():
            temporary[name] = out_dir / f".{name}.{os.getpid()}.tmp"
            temporary[name].write_text(text, encoding="utf-8", newline="")
        replace_all([(path, out_dir / name) for name, path in temporary.items()], aside)
    finally:
        for path in temporary.values():
            path.unlink(missing_ok=True)
        shutil.rmtree(aside, ignore_errors=True)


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
