"""Input checks shared by the model's modules: each returns the checked value or raises
``ValueError`` naming the parameter and the bad value, before any computing."""

import numbers

import numpy as np


def real_array(value, name):
    """``value`` as a float array (``np.asarray(value, dtype=float)``), refusing complex input.

    numpy would drop the imaginary part with only a ``ComplexWarning``; here a complex
    array raises ``ValueError`` naming ``name`` and its first value with an imaginary part
    (and where it is). Other values numpy cannot make floats of raise numpy's
    ``ValueError`` or ``TypeError`` as before.
    """
    array = np.asarray(value)
    if np.iscomplexobj(array):
        imaginary = np.flatnonzero(array.imag)
        if imaginary.size:
            index = tuple(int(i) for i in np.unravel_index(imaginary[0], array.shape))
            where = f": {complex(array[index])} at index {index}"
        else:
            where = f" ({array.dtype}, imaginary parts all zero)"
        raise ValueError(f"{name} must be real numbers, got a complex array{where}")
    return np.asarray(array, dtype=float)


def check_positive_integer(name, value):
    """Raise ``ValueError`` naming ``name`` unless ``value`` is an int >= 1 (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")


def check_real(name, value, positive):
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a finite real number (not a
    bool), ``> 0`` if ``positive``, ``>= 0`` if it is False, of either sign if None."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value)
            or (positive is not None and (value < 0 or (positive and value == 0)))):
        kind = {True: " positive", False: " non-negative", None: ""}[positive]
        raise ValueError(f"{name} must be a finite{kind} number, got {value!r}")


def check_seed(value, name="random_state"):
    """Return ``value`` unless it is not a seed of ``numpy.random.SeedSequence``: a
    non-negative int (not a bool), or None for fresh entropy; else ``ValueError`` naming it."""
    if not _is_seed(value):
        raise ValueError(f"{name} must be None or a non-negative integer, got {value!r}")
    return value


def _is_seed(value):
    return value is None or (isinstance(value, numbers.Integral) and not isinstance(value, bool)
                             and value >= 0)


def check_random_state(value, name="random_state"):
    """``numpy.random.default_rng(value)``, after checking that ``value`` is a seed numpy takes.

    ``value`` is None (fresh entropy), a non-negative int (not a bool) or a numpy
    ``Generator`` (used as is), ``BitGenerator``, ``SeedSequence`` or ``RandomState``;
    anything else raises ``ValueError`` naming ``name`` and the value.
    """
    generators = (np.random.Generator, np.random.BitGenerator, np.random.SeedSequence,
                  np.random.RandomState)
    if not (_is_seed(value) or isinstance(value, generators)):
        raise ValueError(f"{name} must be None, a non-negative integer or a numpy Generator, "
                         f"got {value!r}")
    return np.random.default_rng(value)
