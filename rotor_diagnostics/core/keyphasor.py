"""Speed and shaft angle from the once-per-turn keyphasor.

The rig sets `keyphasor = 1.0` on the first sample *after* the shaft passes its mark, so the
mark was passed somewhere in the preceding sample period; the unbiased estimate of the pulse
time is the sample time minus half a sample period (`delay_samples = 0.5`). Without this
correction every 1X phase would lag by half a sample (≈ 1.2° at 4000 r/min and 10 kHz).

Angle convention: θ = 0 at every keyphasor pulse and grows in the direction of rotation —
from +x towards +y (counter-clockwise in the x–y plane). A forward whirl turns the same way
and shows at positive frequencies of the full spectrum of z = x + j·y.
"""

from __future__ import annotations

import numpy as np
from numba import njit

TWO_PI = 2.0 * np.pi


def pulse_times(time_s: np.ndarray, keyphasor: np.ndarray, sample_period_s: float,
                delay_samples: float = 0.5) -> np.ndarray:
    """Estimated times (s) at which the shaft passed its mark.

    Only rising edges count, so a keyphasor stuck high for several samples gives one pulse.

    Args:
        time_s: sample times, shape (N,).
        keyphasor: the keyphasor channel, shape (N,); > 0.5 means "pulse".
        sample_period_s: sampling period of the stream.
        delay_samples: how many sample periods the pulse sample lags the mark.
    """
    return time_s[_rising_edges(keyphasor)] - delay_samples * sample_period_s


@njit(cache=True)
def _rising_edges(keyphasor: np.ndarray) -> np.ndarray:
    """Indices of the samples > 0.5 whose predecessor is not (the first sample counts if
    high); one pass, since the pipeline scans its whole buffer every assessment."""
    out = np.empty(keyphasor.shape[0], dtype=np.int64)
    n, was_high = 0, False
    for i in range(keyphasor.shape[0]):
        high = keyphasor[i] > 0.5
        if high and not was_high:
            out[n] = i
            n += 1
        was_high = high
    return out[:n]


def speed_per_revolution(pulses_s: np.ndarray) -> np.ndarray:
    """Mean speed (r/min) of each revolution between consecutive pulses, shape (P-1,)."""
    return 60.0 / np.diff(pulses_s)


def irregular_revolutions(pulses_s: np.ndarray, max_step: float = 0.3) -> int:
    """Number of revolutions whose period differs from the previous one by more than `max_step`.

    A missed pulse doubles one period, a spurious one halves it; a real speed change moves the
    period by well under 30 % from one revolution to the next.
    """
    periods = np.diff(pulses_s)
    if periods.size < 2:
        return 0
    return int(np.count_nonzero(np.abs(periods[1:] / periods[:-1] - 1.0) > max_step))


def shaft_angle(time_s: np.ndarray, pulses_s: np.ndarray) -> np.ndarray:
    """Unwrapped shaft angle (rad) at `time_s`: 2πk at pulse k, linear in time between pulses.

    Outside the first/last pulse the angle is extrapolated with the speed of the first/last
    revolution. Needs at least two pulses.

    Raises:
        ValueError: fewer than two pulses (no speed is defined).
    """
    if pulses_s.shape[0] < 2:
        raise ValueError(f"shaft angle needs at least 2 keyphasor pulses, got {pulses_s.shape[0]}")
    revs = TWO_PI * np.arange(pulses_s.shape[0], dtype=np.float64)
    theta = np.interp(time_s, pulses_s, revs)
    before = time_s < pulses_s[0]
    after = time_s > pulses_s[-1]
    if before.any():
        w0 = TWO_PI / (pulses_s[1] - pulses_s[0])
        theta[before] = (time_s[before] - pulses_s[0]) * w0
    if after.any():
        w1 = TWO_PI / (pulses_s[-1] - pulses_s[-2])
        theta[after] = revs[-1] + (time_s[after] - pulses_s[-1]) * w1
    return theta


def grid_times(pulses_s: np.ndarray, samples_per_rev: int) -> np.ndarray:
    """Times at which the shaft reaches the uniform angle grid 2π·i/S between the pulses.

    The inverse of `shaft_angle` over the pulses given: S points per revolution, the first at
    `pulses_s[0]`, the last one step before `pulses_s[-1]`; shape ((P-1)·S,).
    """
    n_revs = pulses_s.shape[0] - 1
    grid = np.arange(n_revs * samples_per_rev, dtype=np.float64) / samples_per_rev
    return np.interp(grid, np.arange(pulses_s.shape[0], dtype=np.float64), pulses_s)
