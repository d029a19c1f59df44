"""The shipped rigs reproduce the paper's regimes (model.md, "What the paper reports").

Spectra here are plain numpy FFTs of the simulated orbit, independent of the diagnostics
package, so these tests check the simulator, not the classifier.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from rotor_rig_sim.core import linear
from rotor_rig_sim.core.config import load_config
from rotor_rig_sim.core.simulator import LiveParameters
from rotor_rig_sim.analysis.sweep import run_sweep

RPM = math.pi / 30.0


def lines(result, point, station="disk_c"):
    """(1X amplitude, strongest forward sub-synchronous line (Hz, amplitude)) of one sweep point, µm."""
    ix, iy = result.station_columns(station)
    x, y = result.history_m[point, :, ix], result.history_m[point, :, iy]
    z = (x - x.mean()) + 1j * (y - y.mean())
    rate = result.omega_rad_s[point] / (2 * math.pi) * result.samples_per_rev
    window = np.hanning(z.size)
    amplitude = np.abs(np.fft.fft(z * window)) / window.sum() * 1e6
    freq = np.fft.fftfreq(z.size, 1.0 / rate)
    f1 = result.omega_rad_s[point] / (2 * math.pi)
    one_x = amplitude[np.abs(freq - f1) < 0.02 * f1].max()
    sub = (freq > 0.1 * f1) & (freq < 0.9 * f1)
    k = np.argmax(np.where(sub, amplitude, 0.0))
    return one_x, freq[k], amplitude[k]


@pytest.fixture(scope="module")
def paper_rig():
    return load_config("paper_rig.yaml")


@pytest.fixture(scope="module")
def paper_sweep(paper_rig):
    omegas = np.array([300.0, 750.0, 1200.0, 1400.0, 1600.0])
    return run_sweep(paper_rig, LiveParameters.from_config(paper_rig), "omega_rad_s", omegas,
                     n_transient=150, n_keep=64)


def test_paper_rig_is_asymmetric(paper_rig):
    assert paper_rig.mass_kg[1] != paper_rig.mass_kg[2]


def test_paper_rig_period_one_at_low_speed(paper_rig, paper_sweep):
    ix, iy = paper_sweep.station_columns("disk_c")
    section = paper_sweep.poincare_m[0][:, [ix, iy]]
    assert np.ptp(section, axis=0).max() < 0.01 * paper_rig.bearing.clearance_m


def test_paper_rig_forward_half_speed_whirl_in_the_middle_band(paper_sweep):
    one_x, f_sub, a_sub = lines(paper_sweep, 1)
    ratio = f_sub / (750.0 / (2 * math.pi))
    assert 0.42 < ratio < 0.5
    assert a_sub > 2 * one_x


def test_paper_rig_whip_locks_near_the_first_natural_frequency_while_1x_rises(paper_rig, paper_sweep):
    first_hz = linear.rigid_support_frequencies_hz(paper_rig)[0]
    whip = [lines(paper_sweep, j) for j in (2, 3, 4)]
    frequencies = np.array([w[1] for w in whip])
    assert np.all(np.abs(frequencies / first_hz - 1.0) < 0.12)
    assert np.ptp(frequencies) / frequencies.mean() < 0.1          # locked in Hz …
    assert np.all(frequencies / (paper_sweep.omega_rad_s[2:] / (2 * math.pi)) < 0.42)   # … ratio falls
    assert whip[2][0] > whip[0][0]                                   # 1X keeps rising


def test_paper_rig_whip_reaches_the_stator(paper_rig, paper_sweep):
    ix, iy = paper_sweep.station_columns("disk_c")
    radius = np.hypot(paper_sweep.history_m[3, :, ix], paper_sweep.history_m[3, :, iy])
    assert radius.max() > paper_rig.rub.clearance_m["disk_c"]


@pytest.fixture(scope="module")
def test_rig():
    return load_config("test_rig.yaml")


@pytest.fixture(scope="module")
def test_rig_runs(test_rig):
    speeds = np.array([3000.0, 4000.0]) * RPM
    open_bar = LiveParameters.from_config(test_rig)
    tight_bar = replace(open_bar, rub_clearance=0.05e-3)
    return {name: run_sweep(test_rig, live, "omega_rad_s", speeds, n_transient=150, n_keep=64)
            for name, live in (("open", open_bar), ("tight", tight_bar))}


def test_test_rig_first_critical_is_near_1900_rpm(test_rig):
    """The 1X unbalance response of disk 2 peaks where the paper's rig has its first critical."""
    speeds_rpm = np.arange(1500.0, 2300.0, 50.0)
    sweep = run_sweep(test_rig, LiveParameters.from_config(test_rig), "omega_rad_s", speeds_rpm * RPM,
                      n_transient=150, n_keep=32)
    one_x = [lines(sweep, j)[0] for j in range(speeds_rpm.size)]
    assert speeds_rpm[int(np.argmax(one_x))] == pytest.approx(1900.0, abs=150.0)


def test_test_rig_whip_at_4000_rpm_near_31_hz_larger_than_1x(test_rig_runs):
    one_x, f_sub, a_sub = lines(test_rig_runs["open"], 1)
    assert f_sub == pytest.approx(31.33, abs=1.5)
    assert a_sub > one_x


def test_test_rig_whirl_at_3000_rpm_is_half_speed(test_rig_runs):
    one_x, f_sub, a_sub = lines(test_rig_runs["open"], 0)
    assert 0.44 < f_sub / 50.0 < 0.5
    assert a_sub > one_x


def test_tightening_the_rub_bar_removes_whirl_but_not_whip(test_rig_runs):
    _, _, whirl_open = lines(test_rig_runs["open"], 0)
    _, _, whirl_tight = lines(test_rig_runs["tight"], 0)
    one_x_tight, whip_f, whip_tight = lines(test_rig_runs["tight"], 1)
    _, _, whip_open = lines(test_rig_runs["open"], 1)
    assert whirl_tight < 0.02 * whirl_open
    assert whip_tight > one_x_tight                       # whip stays …
    assert whip_f == pytest.approx(31.33, abs=2.5)
    assert whip_tight < whip_open                         # … with a smaller amplitude (paper)
