import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM, generate, interpolate
from mimesis.generation import REFERENCE_STATE_PATHS, averaged_states, time_normalise
from mimesis.hmm import MAX_SAMPLED_FRAMES, sample_paths, sample_states


def ramp_model(stay=0.8, n_states=6):
    means = np.column_stack([10.0 * np.arange(n_states), -5.0 * np.arange(n_states)])
    return LeftToRightHMM.from_parameters(means, np.full((n_states, 2), 1e-4),
                                          np.full(n_states, stay))


def test_passes_through_the_state_means_in_order():
    model = ramp_model()
    motion = generate(model, random_state=0)
    assert motion.shape[1] == 2
    np.testing.assert_allclose(motion[0], model.means_[0], atol=0.05)
    np.testing.assert_allclose(motion[-1], model.means_[-1], atol=0.05)
    nearest = [np.argmin(np.linalg.norm(motion - mean, axis=1)) for mean in model.means_]
    gaps = [np.linalg.norm(motion[t] - mean) for t, mean in zip(nearest, model.means_,
                                                                 strict=True)]
    assert np.all(np.diff(nearest) > 0)
    assert max(gaps) < 1.0  # state means are 11 apart


def test_one_frame_states_give_the_means():
    model = ramp_model(stay=0.0)
    motion = generate(model, n_samples=30, random_state=1)
    np.testing.assert_allclose(motion, model.means_, atol=0.01)


def test_length_is_the_mean_sampled_length_and_mixed_durations_carry_over():
    slow, fast = ramp_model(stay=0.9), ramp_model(stay=0.5)
    mixed = interpolate([slow, fast], [0.5, 0.5])  # 0.5 * 10 + 0.5 * 2 = 6 frames a state
    lengths = [len(generate(m, n_samples=400, random_state=2)) for m in (slow, fast, mixed)]
    assert lengths == pytest.approx([60, 12, 36], rel=0.05)


def test_seeded():
    np.testing.assert_array_equal(generate(ramp_model(), random_state=3),
                                  generate(ramp_model(), random_state=3))


def test_time_normalise_keeps_a_ramp_and_its_end_points():
    outputs = np.zeros((2, 5, 1))
    outputs[0, :5, 0] = np.linspace(0, 1, 5)
    outputs[1, :3, 0] = np.linspace(0, 1, 3)
    resampled = time_normalise(outputs, [5, 3], 9)
    np.testing.assert_allclose(resampled[..., 0], np.tile(np.linspace(0, 1, 9), (2, 1)),
                               atol=1e-12)


def test_bad_input():
    with pytest.raises(NotFittedError, match="not fitted"):
        generate(LeftToRightHMM())
    with pytest.raises(ValueError, match="n_samples must be a positive integer, got 0"):
        generate(ramp_model(), n_samples=0)
    with pytest.raises(ValueError, match="n_samples must be a positive integer, got True"):
        generate(ramp_model(), n_samples=True)


def test_default_seed_is_the_models_own():
    model = ramp_model()
    model.random_state = 4
    np.testing.assert_array_equal(generate(model), generate(ramp_model(), random_state=4))
    assert not np.array_equal(generate(model), generate(ramp_model(), random_state=5))


def test_a_state_that_is_almost_never_left_is_named_not_allocated():
    stay = np.full(6, 0.8)
    stay[-1] = 1 - 1e-9
    model = LeftToRightHMM.from_parameters(ramp_model().means_, np.full((6, 2), 1e-4), stay)
    with pytest.raises(ValueError, match=r"more than MAX_SAMPLED_FRAMES = 5000000: state 5 has "
                                         r"a_ii = 0.999999999, an expected duration of 1e\+09"):
        generate(model, random_state=6)


def test_the_frame_cap_counts_every_padded_sequence():
    """a_NN = 1 - 2e-6: one sequence of ~5e5 frames fits, thirty padded to the longest do not."""
    stay = np.full(6, 0.8)
    stay[-1] = 1 - 2e-6
    model = LeftToRightHMM.from_parameters(ramp_model().means_, np.full((6, 2), 1e-4), stay)
    assert len(model.sample(1, random_state=6)[0]) < MAX_SAMPLED_FRAMES
    with pytest.raises(ValueError, match=r"30 sampled sequences padded to \d+ frames"):
        generate(model, n_samples=30, random_state=6)


@pytest.mark.parametrize(("lengths", "n_frames", "message"), [
    ([4, 3], 0, "n_frames must be a positive integer, got 0"),
    ([4, 3], -1, "n_frames must be a positive integer, got -1"),
    ([4, 0], 3, r"lengths\[1\] = 0 must lie in 1..4, the frames of outputs"),
    ([4, 8], 3, r"lengths\[1\] = 8 must lie in 1..4, the frames of outputs"),
    ([4.0, 3.0], 3, r"lengths must be 2 integers, one per sequence of outputs, got float64"),
    ([4], 3, r"lengths must be 2 integers, one per sequence of outputs, got int64 values of "
             r"shape \(1,\)"),
])
def test_time_normalise_names_a_bad_length(lengths, n_frames, message):
    with pytest.raises(ValueError, match=message):
        time_normalise(np.zeros((2, 4, 1)), lengths, n_frames)


def peak_model(stay=0.8, variance=1e-8):
    """Three states with means 0, 1, 0 (a peak) and a stay of 1 / (1 - stay) frames each."""
    return LeftToRightHMM.from_parameters([[0.0], [1.0], [0.0]], np.full((3, 1), variance),
                                          np.full(3, stay))


def test_default_averages_independent_walks_of_sample_paths():
    # state_paths = 1 is the paper's averaging: hmm.sample_paths' walks, normalised, averaged
    model = ramp_model()
    outputs, lengths = sample_paths(model, 30, np.random.default_rng(7))
    expected = time_normalise(outputs, lengths, int(round(lengths.mean()))).mean(axis=0)
    np.testing.assert_array_equal(generate(model, 30, random_state=7), expected)
    np.testing.assert_array_equal(generate(model, 30, random_state=7, state_paths=1), expected)


def test_one_state_path_is_its_own_sequence():
    model = ramp_model()
    states, lengths = averaged_states(model, 25, 1, np.random.default_rng(8))
    expected_states, expected_lengths = sample_states(model, 25, np.random.default_rng(8))
    np.testing.assert_array_equal(states, expected_states)
    np.testing.assert_array_equal(lengths, expected_lengths)


def test_averaged_state_sequences_are_left_to_right_walks_of_the_mean_length():
    model = ramp_model(stay=0.7)
    rng = np.random.default_rng(9)
    states, lengths = averaged_states(model, 40, REFERENCE_STATE_PATHS, rng)
    for path, length in zip(states, lengths, strict=True):
        assert path[0] == 0 and path[length - 1] == 5 and np.all(path[length:] == 6)
        assert np.all(np.diff(path[:length]) >= 0)
    # each the rounded mean of 10 lengths of mean 6 / 0.3 = 20 frames
    assert abs(lengths.mean() - 20) < 1.5 and lengths.std() < np.sqrt(6 * 0.7) / 0.3 / 2


def exact_time_aligned_average(stay, n_frames, longest=80):
    """E[time-normalised sample] of :func:`peak_model`, every (n1, n2, n3) stay summed."""
    n = np.arange(1, longest + 1)
    p = (1 - stay) * stay ** (n - 1)
    n1, n2, n3 = np.meshgrid(n, n, n, indexing="ij")
    weight = p[:, None, None] * p[None, :, None] * p[None, None, :]
    length = n1 + n2 + n3
    # frame t of the normalised sample reads the sample at s = t (T - 1) / (n_frames - 1),
    # linearly between frames floor(s) and floor(s) + 1; frames n1 .. n1 + n2 - 1 are 1
    source = np.linspace(0, 1, n_frames)[:, None, None, None] * (length - 1)
    lower = np.floor(source)
    inside = lambda frame: ((frame >= n1) & (frame < n1 + n2)).astype(float)  # noqa: E731
    value = (1 - (source - lower)) * inside(lower) + (source - lower) * inside(lower + 1)
    return (value * weight).sum(axis=(1, 2, 3)) / weight.sum()


def test_time_aligned_averaging_flattens_a_peak_by_the_computable_amount():
    # 20000 walks of 3 x 5 frames: T_u = round(mean length) = 15 almost surely
    model = peak_model()
    motion = generate(model, 20_000, random_state=10)[:, 0]
    expected = exact_time_aligned_average(0.8, len(motion))
    assert len(motion) == 15
    np.testing.assert_allclose(motion, expected, atol=0.02)
    assert expected.max() < 0.75  # a peak of 1 in every sample, at most 3/4 in the average
    assert motion.max() == pytest.approx(expected.max(), abs=0.02)


def test_state_averaged_walks_keep_the_peak_of_the_state_means():
    # with many state paths behind each sample, all samples change state together
    model = peak_model()
    paper = generate(model, 30, random_state=11)[:, 0]
    reference = generate(model, 30, random_state=11, state_paths=REFERENCE_STATE_PATHS)[:, 0]
    many = generate(model, 30, random_state=11, state_paths=400)[:, 0]
    assert many.max() == pytest.approx(1.0, abs=1e-3)
    assert paper.max() < reference.max() < many.max() + 1e-3


def test_bad_state_paths_are_named():
    for value in (0, 2.5, True):
        with pytest.raises(ValueError, match=f"state_paths must be a positive integer, got "
                                             f"{value}"):
            generate(ramp_model(), state_paths=value)
