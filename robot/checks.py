"""The checks shared by the robot modules: a number in a range, a box centre."""

from __future__ import annotations

import numpy as np

_REAL = (int, float, np.integer, np.floating)


def is_number(value, *, at_least=-np.inf, above=-np.inf, at_most=np.inf, below=np.inf,
              integer=False, scalar_arrays=False) -> bool:
    """Whether ``value`` is a finite real number (int, float or a numpy one, not a bool)
    with ``at_least <= value``, ``above < value``, ``value <= at_most`` and
    ``value < below``; a whole number if ``integer`` (an integer-valued float too); a 0-d
    numeric array counts if ``scalar_arrays``."""
    if isinstance(value, np.ndarray):
        if not (scalar_arrays and value.ndim == 0 and value.dtype.kind in "iuf"):
            return False
    elif isinstance(value, bool) or not isinstance(value, _REAL):
        return False
    return bool(-np.inf < value < np.inf and (not integer or int(value) == value)
                and at_least <= value and above < value and value <= at_most and value < below)


def _expected(at_least, above, at_most, below, integer) -> str:
    """The default ``expected`` of :func:`check_number`, e.g. "a positive finite number"."""
    words = ["integer" if integer else "finite number"]
    if above == 0 and at_least <= 0:
        words.insert(0, "positive")
    elif at_least == 0 and above < 0:
        words.insert(0, "non-negative")
    else:
        words += [f"at least {at_least}"] if at_least > -np.inf else []
        words += [f"above {above}"] if above > -np.inf else []
    words += [f"at most {at_most}"] if at_most < np.inf else []
    words += [f"below {below}"] if below < np.inf else []
    return ("an " if words[0][0] in "aeiou" else "a ") + " ".join(words)


def check_number(name, value, *, at_least=-np.inf, above=-np.inf, at_most=np.inf,
                 below=np.inf, integer=False, scalar_arrays=False, expected=None):
    """Return ``value`` if it :func:`is_number` with these bounds, or raise ``ValueError``
    "{name} must be {expected}; got {value!r}" (``expected`` defaults to words from the
    bounds, e.g. "a positive finite number" for ``above=0``)."""
    bounds = {"at_least": at_least, "above": above, "at_most": at_most, "below": below,
              "integer": integer}
    if not is_number(value, **bounds, scalar_arrays=scalar_arrays):
        raise ValueError(f"{name} must be {expected or _expected(**bounds)}; got {value!r}")
    return value


def check_centre(centre):
    """Return ``centre`` as a (3,) array, or raise ``ValueError`` naming it unless it is 3
    finite metres (a box centre)."""
    try:
        array = np.asarray(centre, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape != (3,) or not np.isfinite(array).all():
        raise ValueError(f"box centre must be 3 finite metres; got {centre!r}")
    return array
