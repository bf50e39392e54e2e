"""The second-order low-pass filter of Huang 2013 Sec. III."""

import numpy as np
import pytest

from mimesis.filtering import lowpass

FS = 30.0


def _gain_db(frequency, cutoff):
    """Steady-state gain (dB) of the filter as applied, measured on a long sine."""
    t = np.arange(int(60 * FS)) / FS
    x = np.sin(2 * np.pi * frequency * t)
    y = lowpass(np.column_stack([x, 2 * x]), cutoff, FS)
    tail = slice(len(t) // 2, None)  # well after the start-up transient
    # Amplitude by least squares on sin and cos: a sine near Nyquist has only
    # a few samples a period, so its peaks are not sampled.
    basis = np.column_stack([np.sin(2 * np.pi * frequency * t), np.cos(2 * np.pi * frequency * t)])
    coef, *_ = np.linalg.lstsq(basis[tail], y[tail], rcond=None)
    return 20 * np.log10(np.hypot(*coef) / [1, 2])


@pytest.mark.parametrize("cutoff", [1.0, 5.0, 10.0])
def test_gain_at_cutoff_is_minus_3_db(cutoff):
    np.testing.assert_allclose(_gain_db(cutoff, cutoff), -3.01, atol=0.05)


@pytest.mark.parametrize("cutoff", [1.0, 2.0])
def test_second_order_rolloff(cutoff):
    # A 2nd-order low-pass falls by about 12 dB per octave well above its cut-off
    # (bilinear warping makes it steeper near Nyquist, so stay below it).
    drop = _gain_db(2 * cutoff, cutoff) - _gain_db(4 * cutoff, cutoff)
    assert 11.0 < drop[0] < 16.0
    assert abs(_gain_db(cutoff / 10, cutoff)[0]) < 0.01


def test_starts_in_steady_state():
    x = np.full((50, 3), [0.3, -1.2, 2.0])
    np.testing.assert_allclose(lowpass(x, 1.0, FS), x, atol=1e-12)


def test_one_dimensional_signal_keeps_its_shape():
    x = np.linspace(0, 1, 40)
    y = lowpass(x, 5.0, FS)
    assert y.shape == x.shape
    np.testing.assert_allclose(y, lowpass(x[:, None], 5.0, FS)[:, 0])


@pytest.mark.parametrize("cutoff", [0.0, -1.0, 15.0, 20.0, np.nan])
def test_rejects_cutoffs_outside_zero_to_nyquist(cutoff):
    with pytest.raises(ValueError, match="cutoff_hz"):
        lowpass(np.zeros((10, 2)), cutoff, FS)


def test_rejects_non_finite_samples_naming_them():
    x = np.zeros((10, 2))
    x[4, 1] = np.nan
    with pytest.raises(ValueError, match="sample 4, column 1"):
        lowpass(x, 5.0, FS)


def test_rejects_bad_shapes_and_rates():
    with pytest.raises(ValueError, match="shape"):
        lowpass(np.zeros((2, 2, 2)), 5.0, FS)
    with pytest.raises(ValueError, match="sample_rate_hz"):
        lowpass(np.zeros((10, 2)), 5.0, sample_rate_hz=0.0)


@pytest.mark.parametrize("cutoff, rate, message", [
    (None, FS, "cutoff_hz must be a finite positive number, got None"),
    ("5", FS, "cutoff_hz must be a finite positive number, got '5'"),
    ([1.0, 2.0], FS, r"cutoff_hz must be a finite positive number, got \[1.0, 2.0\]"),
    (True, FS, "cutoff_hz must be a finite positive number, got True"),
    (5.0, None, "sample_rate_hz must be a finite positive number, got None"),
])
def test_cutoffs_and_rates_that_are_not_numbers_are_named(cutoff, rate, message):
    with pytest.raises(ValueError, match=message):
        lowpass(np.zeros((10, 2)), cutoff, rate)


@pytest.mark.parametrize("shape", [(5, 0), (0, 2), (0,)])
def test_signals_without_samples_or_columns_name_their_shape(shape):
    with pytest.raises(ValueError, match=rf"T, D >= 1; got shape \({shape[0]},"):
        lowpass(np.zeros(shape), 5.0, FS)
