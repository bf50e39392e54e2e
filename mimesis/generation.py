"""Motion generation from a proto symbol by averaging (Huang 2013 Sec. II-D)."""

import numpy as np

from .checks import check_positive_integer, check_random_state
from .hmm import check_fitted, sample_outputs, sample_states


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


#: State paths the reference C++ code averages into the state sequence of each sampled
#: motion (``GEN_NUM_Q`` in ``JHMM.h`` of t-inamura/mimesis, used by ``JHMM::AverageQ``).
REFERENCE_STATE_PATHS = 10


def averaged_states(model, n_sequences, state_paths, rng):
    """State sequences drawn as the reference code's ``JHMM::AverageQ`` draws them.

    Each of the ``n_sequences`` sequences is the mean of ``state_paths`` sampled
    state paths (:func:`~mimesis.hmm.sample_states`), each path's state indices
    time-normalised (Eq. 12) to the rounded mean of their lengths, rounded half up
    to a state. One path (``state_paths = 1``) is its own sequence. Returns
    ``states`` ``(n_sequences, T_max)``, padded with N after each sequence's end as
    :func:`~mimesis.hmm.sample_states` pads, and ``lengths`` ``(n_sequences,)``.
    """
    check_positive_integer("state_paths", state_paths)
    paths, path_lengths = sample_states(model, n_sequences * state_paths, rng)
    lengths = np.rint(path_lengths.reshape(n_sequences, state_paths).mean(axis=1)).astype(int)
    states = np.full((n_sequences, lengths.max()), len(model.self_transition_))
    for k, length in enumerate(lengths):
        group = slice(k * state_paths, (k + 1) * state_paths)
        index = time_normalise(paths[group, :, None].astype(float), path_lengths[group], length)
        states[k, :length] = np.floor(index[..., 0].mean(axis=0) + 0.5)
    return states, lengths


def sample_normalised(model, n_samples=30, random_state=None, state_paths=1):
    """The sampled motions behind :func:`generate`, before averaging.

    Returns ``(samples, normalised)``: the ``n_samples`` sampled ``(T_k, D)``
    motions and the same time-normalised to ``(n_samples, T_u, D)`` (Eq. 12),
    T_u the rounded mean of the sampled lengths. ``random_state`` defaults to the
    model's own; ``state_paths`` as in :func:`generate`.
    """
    check_fitted(model)
    check_positive_integer("n_samples", n_samples)
    rng = check_random_state(model.random_state if random_state is None else random_state)
    states, lengths = averaged_states(model, n_samples, state_paths, rng)
    outputs = sample_outputs(model, states, rng)
    normalised = time_normalise(outputs, lengths, int(round(lengths.mean())))
    return [out[:n] for out, n in zip(outputs, lengths, strict=True)], normalised


def generate(model, n_samples=30, random_state=None, state_paths=1):
    """Generate one motion as the average of ``n_samples`` sampled ones.

    Each sample walks from the first state until it leaves the last one and
    draws each frame from its state's Gaussian; all samples are time-normalised
    to a common length T_u (Eq. 12) and averaged frame by frame. T_u is the
    rounded mean of the sampled lengths, so mixed durations carry over into the
    generated motion. Returns a ``(T_u, D)`` array in the units of the training data.
    ``random_state`` defaults to the model's own.

    ``state_paths`` is the number of sampled state paths behind each sample's state
    sequence. The default, 1, is the paper's text (Sec. II-D, steps 1-5: each sample
    follows its own state walk) and this project's headline generation. The
    reference C++ code (``JHMM::GenerateBehavior``, 30 samples) instead draws each
    sample along the rounded average of :data:`REFERENCE_STATE_PATHS` time-normalised
    state walks (:func:`averaged_states`): its samples change state at nearly the
    same normalised times, so averaging them keeps short phases (a lift after a
    grasp) that the paper's averaging of independent walks smears over the
    neighbouring states (chapter 5, "The lift"). That is a stated variant here,
    not the default.
    """
    return sample_normalised(model, n_samples, random_state, state_paths)[1].mean(axis=0)
