"""The second-order low-pass filter Huang 2013 (Sec. III) applies to the recordings.

The paper filters each Kinect recording at 1, 5 and 10 Hz with "second-order
low-pass filters" and keeps every filtered copy as training data; it does not
say which design or whether the filter ran forwards only. We use a 2nd-order
Butterworth run causally (``scipy.signal.sosfilt``), started in its steady state
at the first sample (``sosfilt_zi``) so a recording that begins at rest does not
start with a transient. Causal, it is a true 2nd-order filter with its -3 dB
point exactly at the cut-off, and it carries the lag a real-time tracker's
filter has (the 1 Hz copy trails the motion by about 0.2-0.3 s). A zero-phase
``sosfiltfilt`` would square the gain (-6 dB at the cut-off, 4th order).
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from .checks import check_real, real_array

#: Order of the Butterworth filter (the paper's "second-order").
ORDER = 2


def lowpass(x, cutoff_hz, sample_rate_hz):
    """Low-pass filter each column of a ``(T, D)`` signal; returns a new ``(T, D)`` array.

    Parameters
    ----------
    x : array_like, shape (T, D)
        Samples at ``sample_rate_hz`` (a 1-D signal is treated as one column).
    cutoff_hz : float
        The -3 dB frequency, Hz; must lie strictly between 0 and Nyquist.
    sample_rate_hz : float
        Sampling rate, Hz (the recording's: no default, the model knows no sensor).

    Raises ``ValueError`` naming the shape of a signal that is not ``(T, D)`` with
    ``T, D >= 1``, a non-finite sample, or a rate or cut-off that is not a number in range.
    """
    x = real_array(x, "x")
    one_d = x.ndim == 1
    if one_d:
        x = x[:, None]
    if x.ndim != 2 or 0 in x.shape:
        raise ValueError(f"the signal must be a (T, D) array with T, D >= 1; got shape "
                         f"{x.shape}")
    if not np.isfinite(x).all():
        t, d = np.argwhere(~np.isfinite(x))[0]
        raise ValueError(f"the signal has {x[t, d]} at sample {t}, column {d}")
    check_real("sample_rate_hz", sample_rate_hz, positive=True)
    check_real("cutoff_hz", cutoff_hz, positive=True)
    nyquist = sample_rate_hz / 2.0
    if not 0 < cutoff_hz < nyquist:
        raise ValueError(
            f"cutoff_hz must lie in (0, {nyquist}) Hz (Nyquist at {sample_rate_hz} Hz); "
            f"got {cutoff_hz!r}"
        )
    sos = signal.butter(ORDER, cutoff_hz, btype="low", fs=sample_rate_hz, output="sos")
    zi = signal.sosfilt_zi(sos)[:, :, None] * x[0][None, None, :]
    y, _ = signal.sosfilt(sos, x, axis=0, zi=zi)
    return y[:, 0] if one_d else y
