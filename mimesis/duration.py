"""How long the motions generated from a proto symbol last (Huang 2013 Eq. 5-6, Sec. II-D).

A sample of a left-to-right model stays n_i frames in state i, geometric with
P(n) = (1 - a_ii) a_ii^(n - 1), n >= 1: mean s_i = 1 / (1 - a_ii) (Eq. 5) and
variance a_ii s_i^2, independently per state. A sample's length is their sum,
and the generated motion's length T_u is the rounded mean of ``n_samples``
sample lengths (Eq. 12).
"""

from collections.abc import Iterable

import numpy as np

from .checks import check_positive_integer
from .generation import generate
from .hmm import check_fitted


def expected_length(model):
    """Expected length of one sample, sum_i s_i, in frames."""
    check_fitted(model)
    return float(np.sum(model.durations_))


def length_sd(model, n_samples):
    """Standard deviation (frames) of T_u, the mean of ``n_samples`` sample lengths.

    sqrt(sum_i a_ii s_i^2 / n_samples); the rounding of T_u to whole frames
    (variance 1/12 frame^2) is left out.
    """
    check_fitted(model)
    check_positive_integer("n_samples", n_samples)
    variance = np.sum(model.self_transition_ * np.asarray(model.durations_) ** 2)
    return float(np.sqrt(variance / n_samples))


def generated_lengths(model, n_samples, seeds):
    """Length in frames of the motion :func:`~mimesis.generate` makes with each seed, ``(S,)``."""
    if not isinstance(seeds, Iterable):
        raise TypeError(f"seeds must be an iterable of random states, got {seeds!r}")
    return np.array([len(generate(model, n_samples, random_state=s)) for s in seeds])
