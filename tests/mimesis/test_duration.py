"""Lengths of generated motions: the geometric-stay formulas against sampling."""

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM, generate
from mimesis.duration import expected_length, generated_lengths, length_sd

STAY = np.array([2.0, 5.0, 1.0, 4.0])
MODEL = LeftToRightHMM.from_parameters(np.zeros((4, 2)), np.full((4, 2), 0.1),
                                       (STAY - 1.0) / STAY)


def test_expected_length_and_sd_known_answer():
    assert expected_length(MODEL) == pytest.approx(12.0)
    # a_ii s_i^2 = s_i (s_i - 1): 2 + 20 + 0 + 12 = 34 frames^2 per sample.
    assert length_sd(MODEL, 1) == pytest.approx(np.sqrt(34.0))
    assert length_sd(MODEL, 30) == pytest.approx(np.sqrt(34.0 / 30))


def test_generated_lengths_scatter_as_the_formula_says():
    lengths = generated_lengths(MODEL, 10, seeds=range(400))
    assert lengths.mean() == pytest.approx(expected_length(MODEL), abs=4 * length_sd(MODEL, 10)
                                           / np.sqrt(400) + 0.5)
    assert lengths.std(ddof=1) == pytest.approx(np.hypot(length_sd(MODEL, 10), np.sqrt(1 / 12)),
                                                rel=0.15)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="n_samples must be a positive integer, got 0"):
        length_sd(MODEL, 0)
    with pytest.raises(ValueError, match="n_samples must be a positive integer, got True"):
        length_sd(MODEL, True)
    with pytest.raises(NotFittedError):
        expected_length(LeftToRightHMM(n_states=3))
    with pytest.raises(TypeError, match="seeds must be an iterable of random states, got 5"):
        generated_lengths(MODEL, 3, 5)


def test_generated_lengths_are_the_lengths_of_generate():
    lengths = generated_lengths(MODEL, 5, seeds=[0, 7])
    assert lengths.tolist() == [len(generate(MODEL, 5, random_state=s)) for s in (0, 7)]
