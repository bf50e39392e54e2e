"""Motion generation from a proto symbol by averaging (Huang 2013 Sec. II-D)."""

import numpy as np

from .checks import check_positive_integer, check_random_state
from .hmm import check_fitted, sample_paths


def time_normalise(outputs, lengths, n_frames):
    """Resample each padded sequence to ``n_frames`` by linear interpolation (Huang Eq. 12).

    ``outputs`` is ``(K, T_max, D)`` with sequence k valid on its first
    ``lengths[k]`` frames; frame t of the result is sequence k at time
    t (T_k - 1) / (n_frames - 1), so first and last frames map onto each other.
    Returns ``(K, n_frames, D)``. Raises ``ValueError`` unless ``n_frames`` is a
    positive integer and each length an integer in 1..T_max.
    """
    check_positive_integer("n_frames", n_frames)
    lengths = np.asarray(lengths)
    if lengths.shape != (len(outputs),) or not np.issubdtype(lengths.dtype, np.integer):
        raise ValueError(f"lengths must be {len(outputs)} integers, one per sequence of outputs, "
                         f"got {lengths.dtype} values of shape {lengths.shape}")
    bad = np.flatnonzero((lengths < 1) | (lengths > outputs.shape[1]))
    if bad.size:
        raise ValueError(f"lengths[{bad[0]}] = {lengths[bad[0]]} must lie in "
                         f"1..{outputs.shape[1]}, the frames of outputs")
    if n_frames == 1:
        return outputs[:, :1]
    source = np.linspace(0.0, 1.0, n_frames)[None, :] * (lengths[:, None] - 1)
    lower = np.floor(source).astype(int)
    upper = np.minimum(lower + 1, lengths[:, None] - 1)
    weight = (source - lower)[..., None]
    rows = np.arange(len(outputs))[:, None]
    return (1.0 - weight) * outputs[rows, lower] + weight * outputs[rows, upper]


def sample_normalised(model, n_samples=30, random_state=None):
    """The sampled motions behind :func:`generate`, before averaging.

    Returns ``(samples, normalised)``: the ``n_samples`` sampled ``(T_k, D)``
    motions and the same time-normalised to ``(n_samples, T_u, D)`` (Eq. 12),
    T_u the rounded mean of the sampled lengths. ``random_state`` defaults to the
    model's own.
    """
    check_fitted(model)
    check_positive_integer("n_samples", n_samples)
    rng = check_random_state(model.random_state if random_state is None else random_state)
    outputs, lengths = sample_paths(model, n_samples, rng)
    normalised = time_normalise(outputs, lengths, int(round(lengths.mean())))
    return [out[:n] for out, n in zip(outputs, lengths, strict=True)], normalised


def generate(model, n_samples=30, random_state=None):
    """Generate one motion as the average of ``n_samples`` sampled ones.

    Each sample walks from the first state until it leaves the last one and
    draws each frame from its state's Gaussian; all samples are time-normalised
    to a common length T_u (Eq. 12) and averaged frame by frame. T_u is the
    rounded mean of the sampled lengths, so mixed durations carry over into the
    generated motion. Returns a ``(T_u, D)`` array in the units of the training data.
    ``random_state`` defaults to the model's own.

    The reference C++ code draws 30 output sequences over 10 state sequences;
    here every sample has its own state sequence.
    """
    return sample_normalised(model, n_samples, random_state)[1].mean(axis=0)
