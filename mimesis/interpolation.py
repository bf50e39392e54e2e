"""Interpolation of proto symbols: new HMMs as mixtures of old ones (Huang 2013 Eq. 5-11)."""

import warnings

import numpy as np

from .distance import _stack
from .hmm import LeftToRightHMM

SUM_TOLERANCE = 1e-9


def check_coefficients(coefficients, n_models):
    """Validate ``n_models`` mixing coefficients that sum to 1; return them as an array.

    Negative coefficients (extrapolation, Huang Sec. II-C) are allowed with a
    ``UserWarning``: the result may lie outside what was demonstrated.
    """
    coefficients = np.asarray(coefficients, dtype=float)
    if coefficients.shape != (n_models,):
        raise ValueError(f"need {n_models} mixing coefficients, one per model, got "
                         f"{coefficients.tolist()}")
    if not np.all(np.isfinite(coefficients)):
        raise ValueError(f"mixing coefficients must be finite, got {coefficients.tolist()}")
    total = coefficients.sum()
    if abs(total - 1.0) > SUM_TOLERANCE:
        raise ValueError(f"mixing coefficients {coefficients.tolist()} sum to "
                         f"{float(total)!r}, not 1")
    if np.any(coefficients < 0):
        warnings.warn(f"negative mixing coefficients {coefficients.tolist()}: extrapolating "
                      "beyond the demonstrated proto symbols", UserWarning, stacklevel=3)
    return coefficients


def interpolate(models, coefficients, **params):
    """Mix ``m`` HMMs with coefficients ``c_j`` into a new :class:`LeftToRightHMM`.

    Per state i (Huang Eq. 5-11): stay times s_i = 1 / (1 - a_ii) mix linearly,
    s_i = sum_j c_j s_i^(j) (Eq. 6), and a_ii = (s_i - 1) / s_i (Eq. 7), which needs
    s_i >= 1 (Eq. 8); means mix with c_j (Eq. 10) and variances with c_j^2 (Eq. 11).

    Eq. 11 is implemented exactly as the paper states it (and as the public C++
    reference code does): with c = (0.5, 0.5) the variances shrink to half of
    theirs, 0.5^2 + 0.5^2 = 0.5. It is the variance of the mixed random variable
    sum_j c_j x_j for independent x_j, not of the mixture density in Eq. 9.
    ``params`` go to the new model's constructor.
    """
    models = list(models)
    means, variances = _stack(models)
    coefficients = check_coefficients(coefficients, len(models))
    stay = coefficients @ np.stack([m.durations_ for m in models])
    bad = np.flatnonzero(stay < 1.0)
    if bad.size:
        raise ValueError(f"Eq. 8 violated in state {bad[0]}: the mixed stay time is "
                         f"{float(stay[bad[0]]):.6g} frames, below 1, for coefficients "
                         f"{coefficients.tolist()}")
    return LeftToRightHMM.from_parameters(
        means=np.tensordot(coefficients, means, axes=1),
        variances=np.tensordot(coefficients**2, variances, axes=1),
        self_transition=(stay - 1.0) / stay,
        **params,
    )
