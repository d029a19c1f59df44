"""Revolution means kept between calls (core.revolution_means): bitwise those of a fresh start."""

from __future__ import annotations

import numpy as np

from rotor_diagnostics.core.revolution_means import RevolutionMeans
from rotor_diagnostics.core.synthetic import Component, PlaneMotion, SyntheticRig

WINDOW, STEP = 40_000, 5_000         # 4 s judged every 0.5 s, at 10 kHz


def stream(seed: int = 0):
    motion = PlaneMotion((Component(order=1, forward_um=30.0),), dc_x_um=5.0)
    rig = SyntheticRig(planes={"disk_c": motion}, speed_points=((0.0, 2400.0),), noise_um=0.5, seed=seed)
    record = rig.record(9.0)
    # the rows live in one buffer, as the probe buffer's window does
    buffer = np.vstack([record.time_s, record.displacement_um, record.keyphasor])
    return buffer[0], buffer[1:9], buffer[9]


def windows(t, d, k):
    for end in range(WINDOW, t.shape[0] + 1, STEP):
        window = slice(end - WINDOW, end)
        yield t[window], d[:, window], np.flatnonzero(k[window] > 0.5)


def same(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> bool:
    return all(x.shape == y.shape and x.tobytes() == y.tobytes() for x, y in zip(a, b))


def test_kept_sums_are_the_sums_of_a_fresh_start():
    kept = RevolutionMeans()
    for t, d, pulses in windows(*stream()):
        assert same(kept(t, d, pulses), RevolutionMeans()(t, d, pulses))


def test_a_nan_is_filled_from_the_current_window_every_time():
    t, d, k = stream()
    d = d.copy()
    d[3, 20_000:20_300] = np.nan          # a hole across a keyphasor pulse
    d[6, 40_000] = np.nan
    kept = RevolutionMeans()
    for t_w, d_w, pulses in windows(t, d, k):
        mid, means = kept(t_w, d_w, pulses)
        assert not np.isnan(means).any()
        assert same((mid, means), RevolutionMeans()(t_w, d_w, pulses))


def test_clear_forgets_the_revolutions_of_the_last_stream():
    kept = RevolutionMeans()
    for window in windows(*stream(seed=1)):
        kept(*window)
    kept.clear()
    *_, (t, d, pulses) = windows(*stream(seed=2))   # the same times, other samples
    assert same(kept(t, d, pulses), RevolutionMeans()(t, d, pulses))
