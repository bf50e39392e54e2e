"""Interpolation of proto symbols: new HMMs as mixtures of old ones (Huang 2013 Eq. 5-11).

:func:`interpolate` is the paper's rule; the other functions describe what it does to
two proto symbols (stay times along c, the Eq. 8 interval, the Eq. 11 variance ratio)
and build the control mixture with linearly mixed variances.
"""

import warnings

import numpy as np

from .checks import real_array
from .distance import _stack
from .hmm import LeftToRightHMM

SUM_TOLERANCE = 1e-9


def check_coefficients(coefficients, n_models):
    """Validate ``n_models`` mixing coefficients that sum to 1; return them as an array.

    Negative coefficients (extrapolation, Huang Sec. II-C) are allowed with a
    ``UserWarning``: the result may lie outside what was demonstrated.
    """
    try:
        coefficients = real_array(coefficients, "coefficients")
    except (TypeError, ValueError):
        raise ValueError(f"need {n_models} mixing coefficients, one number per model, got "
                         f"{coefficients!r}") from None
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


def linear_variance_mixture(models, coefficients):
    """The Eq. 5-10 mixture of ``models`` but with variances mixed linearly, sum c_j sigma_j^2.

    Not the paper's rule (Eq. 11 mixes them with c_j^2): a control that shows how
    much of a mixture's place in the proto-symbol space its narrower variances decide.
    """
    coefficients = real_array(coefficients, "coefficients")
    models = list(models)
    mixed = interpolate(models, coefficients)
    variances = np.tensordot(coefficients, np.stack([m.variances_ for m in models]), axes=1)
    return LeftToRightHMM.from_parameters(mixed.means_, variances, mixed.self_transition_)


def _two_models(models):
    """``models`` as a list, checked to be two fitted HMMs of one shape."""
    models = list(models)
    if len(models) != 2:
        raise ValueError(f"need exactly two models, got {len(models)}")
    _stack(models)
    return models


def mixed_stay_times(models, coefficients):
    """Stay times s_i (frames, ``(K, N)``) of ``models[0]`` mixed with ``models[1]``.

    Row k is :func:`mimesis.interpolate` with coefficients ``(c_k, 1 - c_k)`` for the
    ``K`` values of ``coefficients`` (Eq. 6: linear in c). ``models`` must be two
    fitted models of one shape.
    """
    first, second = _two_models(models)
    return np.array([interpolate([first, second], [c, 1.0 - c]).durations_
                     for c in coefficients])


def eq8_interval(models):
    """The coefficients c for which mixing ``(c, 1 - c)`` of two models satisfies Eq. 8.

    Every mixed stay time s_i(c) = s_i^(2) + c (s_i^(1) - s_i^(2)) must be at least one
    frame. Returns ``(lo, hi)``, with ``-inf`` / ``inf`` where no state sets a bound;
    it always contains [0, 1], since every s_i^(j) >= 1. ``models`` must be two fitted
    models of one shape.
    """
    first, second = (np.asarray(m.durations_, dtype=float) for m in _two_models(models))
    slope = first - second
    bound = np.divide(1.0 - second, slope, out=np.zeros_like(slope), where=slope != 0)
    lo = bound[slope > 0].max(initial=-np.inf)
    hi = bound[slope < 0].min(initial=np.inf)
    return float(lo), float(hi)


def variance_ratio(models, coefficients):
    """Mean over states and joints of sum c_j^2 sigma_j^2 / sum c_j sigma_j^2 (Eq. 11).

    1 at a vertex; for two models of equal variances 1 - 2 c (1 - c), 0.5 at c = 0.5.
    """
    coefficients = real_array(coefficients, "coefficients")
    mixed = interpolate(models, coefficients)
    linear = np.tensordot(coefficients, np.stack([m.variances_ for m in models]), axes=1)
    return float(np.mean(mixed.variances_ / linear))
