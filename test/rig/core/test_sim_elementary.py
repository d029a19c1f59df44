"""The inline arctangent (of a number and of a ratio) and tanh against libm (numpy's), in units
in the last place."""

import math

import numpy as np
import pytest
from numba import njit

from rotor_rig_sim.core.elementary import TANH_SATURATION, atan, atan_ratio, tanh


@njit(error_model="numpy", fastmath={"contract"})
def _apply_atan(values, out):
    for i in range(values.size):
        out[i] = atan(values[i])


@njit(error_model="numpy", fastmath={"contract"})
def _apply_tanh(values, out):
    for i in range(values.size):
        out[i] = tanh(values[i])


def _arguments(scale: float) -> np.ndarray:
    rng = np.random.default_rng(7)
    magnitudes = np.concatenate([rng.uniform(0.0, scale, 400_000), 10.0 ** rng.uniform(-300.0, 3.0, 100_000)])
    return np.concatenate([magnitudes, -magnitudes])


def _ulp_error(got: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.abs(got - reference) / np.spacing(np.abs(reference))


@pytest.mark.parametrize("name, apply, reference, scale", [
    ("atan", _apply_atan, np.arctan, 30.0),
    ("tanh", _apply_tanh, np.tanh, 25.0),
])
def test_within_two_ulp_of_libm_everywhere(name, apply, reference, scale):
    values = _arguments(scale)
    got = np.empty_like(values)
    apply(values, got)
    error = _ulp_error(got, reference(values))
    assert error.max() <= 2.0, f"{name}: {error.max()} ulp at {values[np.argmax(error)]}"
    assert np.mean(error == 0.0) > 0.6        # mostly the correctly rounded value itself


@njit(error_model="numpy", fastmath={"contract"})
def _apply_atan_ratio(numerators, denominators, out):
    for i in range(numerators.size):
        out[i] = atan_ratio(numerators[i], denominators[i])


def test_the_ratio_form_is_atan2_within_two_ulp():
    """atan(n/d) reduced from n and d themselves (the film's form, one division) against
    atan2(n, d), over ten decades of both, d > 0."""
    rng = np.random.default_rng(11)
    numerators = rng.normal(0.0, 1.0, 300_000) * 10.0 ** rng.uniform(-5.0, 5.0, 300_000)
    denominators = 10.0 ** rng.uniform(-5.0, 5.0, 300_000)
    got = np.empty_like(numerators)
    _apply_atan_ratio(numerators, denominators, got)
    error = _ulp_error(got, np.arctan2(numerators, denominators))
    assert error.max() <= 2.0, f"{error.max()} ulp at {numerators[np.argmax(error)]}/{denominators[np.argmax(error)]}"
    assert np.mean(error == 0.0) > 0.6


def test_special_values():
    values = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 1.0, TANH_SATURATION, 1e308])
    a = np.empty_like(values)
    t = np.empty_like(values)
    _apply_atan(values, a)
    _apply_tanh(values, t)
    assert a[0] == 0.0 and math.copysign(1.0, a[1]) == -1.0
    assert a[2] == math.pi / 2 and a[3] == -math.pi / 2 and math.isnan(a[4])
    assert a[5] == math.atan(1.0)
    assert t[0] == 0.0 and t[2] == 1.0 and t[3] == -1.0 and math.isnan(t[4])
    assert t[6] == 1.0 == math.tanh(TANH_SATURATION) and t[7] == 1.0


def test_tanh_is_one_from_its_saturation_point_on_as_libm_is_and_within_two_ulp_before():
    """Above 27.5 ln 2, 1 − tanh x is below half a unit below 1: both round to exactly 1."""
    x = np.linspace(15.0, 25.0, 100_001)
    got = np.empty_like(x)
    _apply_tanh(x, got)
    beyond = x >= TANH_SATURATION
    assert np.all(got[beyond] == 1.0) and np.all(np.tanh(x[beyond]) == 1.0)
    assert _ulp_error(got, np.tanh(x)).max() <= 1.0
