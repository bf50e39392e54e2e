"""Families of mixing coefficients: which mixtures of proto symbols an effect is learned over.

Huang 2013 mixes two proto symbols along a segment, c = (1 - t, t) (Sec. II-C,
Tables I-IV); its conclusion asks for "control in multiple dimensions, through
interpolation between multiple proto symbols" (Sec. IV). A family maps ``d``
parameters ``t`` to ``m`` coefficients on the simplex (non-negative, summing to
1 inside the unit box of ``t``, negative outside: extrapolation, Sec. II-C) and
back, so that an effect can be regressed on ``t`` and inverted to coefficients.

- :class:`Segment`: two proto symbols, t = c_2 (the paper's regressor).
- :class:`BilinearSquare`: four proto symbols at the corners of the unit square
  (u, v), in cyclic order k_0 = (0, 0), k_1 = (1, 0), k_2 = (1, 1), k_3 = (0, 1):

      c = ((1-u)(1-v), u(1-v), u v, (1-u) v)

  Each coefficient is a product of two segment coefficients, so with (u, v) in
  [0, 1]^2 they are non-negative and sum to 1; at a corner one coefficient is 1
  and the mixture is that proto symbol; along an edge only its two corners mix
  (the paper's segment); and u = c_1 + c_2, v = c_2 + c_3 invert it exactly.
"""

from __future__ import annotations

import numpy as np

from .checks import real_array
from .interpolation import SUM_TOLERANCE


def _rows(coefficients, n_models):
    """``coefficients`` as finite ``(n, n_models)`` rows summing to 1, or raise naming them."""
    c = real_array(coefficients, "coefficients")
    if c.ndim != 2 or c.shape[1] != n_models:
        raise ValueError(f"coefficients must be (n, {n_models}) rows, one coefficient per proto "
                         f"symbol; got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError(f"coefficients must be finite, got {c.tolist()}")
    sums = c.sum(axis=1)
    bad = np.flatnonzero(np.abs(sums - 1.0) > SUM_TOLERANCE)
    if bad.size:
        raise ValueError(f"coefficient row {bad[0]} {c[bad[0]].tolist()} sums to "
                         f"{float(sums[bad[0]])!r}, not 1")
    return c


def _parameters(t, n_parameters):
    t = real_array(t, "parameters")
    if t.ndim != 2 or t.shape[1] != n_parameters:
        raise ValueError(f"parameters must be (n, {n_parameters}); got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"parameters must be finite, got {t.tolist()}")
    return t


class Segment:
    """Two proto symbols mixed as c = (1 - t, t): the paper's family (t = c_2)."""

    n_models = 2
    n_parameters = 1
    #: Parameters of each proto symbol alone, ``(m, d)``.
    vertices = np.array([[0.0], [1.0]])

    def coefficients(self, t):
        """``(n, 2)`` coefficient rows for ``(n, 1)`` parameters."""
        t = _parameters(t, 1)[:, 0]
        return np.column_stack([1.0 - t, t])

    def parameters(self, coefficients):
        """``(n, 1)`` values of c_2 for ``(n, 2)`` rows summing to 1."""
        return _rows(coefficients, 2)[:, 1:]

    def __repr__(self):
        return "Segment()"


class BilinearSquare:
    """Four proto symbols at the corners of the (u, v) unit square (module docstring)."""

    n_models = 4
    n_parameters = 2
    vertices = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    #: Largest distance, in coefficients, of a row from the family that still counts as on it.
    tolerance = 1e-6

    def coefficients(self, t):
        """``(n, 4)`` coefficient rows for ``(n, 2)`` parameters (u, v)."""
        t = _parameters(t, 2)
        u, v = t[:, 0], t[:, 1]
        return np.column_stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v])

    def parameters(self, coefficients):
        """``(n, 2)`` parameters (u, v) of rows on the family; raises naming a row off it."""
        c = _rows(coefficients, 4)
        t = np.column_stack([c[:, 1] + c[:, 2], c[:, 2] + c[:, 3]])
        off = np.abs(self.coefficients(t) - c).max(axis=1)
        bad = np.flatnonzero(off > self.tolerance)
        if bad.size:
            raise ValueError(f"coefficient row {bad[0]} {c[bad[0]].tolist()} is not on the "
                             f"bilinear family (c_0 c_2 != c_1 c_3; off by {off[bad[0]]:.3g})")
        return t

    def __repr__(self):
        return "BilinearSquare()"
