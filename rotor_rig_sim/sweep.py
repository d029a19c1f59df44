"""Constant-speed runs and parameter sweeps: Poincaré sections, spectra, motion regimes.

Each point of a sweep is the rig at one constant speed (or one value of another parameter),
started from its static equilibrium, integrated with fixed-step RK4 at a whole number of
steps per revolution (as in the paper), a transient discarded, then sampled once per
revolution (the keyphasor's Poincaré section) and at a finer rate for spectra and orbits.
Points run in parallel on all cores (numba `prange`); results are deterministic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from .config import RigConfig
from .integrator import rk4_step
from .linear import static_equilibrium
from .model import N_PARAMS, N_STATE, P_OMEGA_START, P_OMEGA_TARGET, build_parameters
from .probe_layout import STATIONS
from .simulator import LiveParameters

TWO_PI = 2.0 * math.pi


MAX_REFINEMENT = 64


@njit(cache=True)
def _revolution(state: np.ndarray, p: np.ndarray, t0: float, h: float, steps: int, every: int,
                history: np.ndarray, row: int, record: bool, work: np.ndarray) -> bool:
    """One revolution of `steps` RK4 steps from t0; False if the state left the finite range."""
    for i in range(steps):
        rk4_step(t0 + i * h, state, h, p, work[0], work[1], work[2], work[3], work[4])
        if record and (i + 1) % every == 0:
            history[row + (i + 1) // every - 1, :] = state[:8]
    for i in range(N_STATE):
        if not math.isfinite(state[i]):
            return False
    return True


@njit(cache=True)
def _run_point(state: np.ndarray, p: np.ndarray, omega: float, n_transient: int, n_keep: int,
               steps_per_rev: int, history_every: int, poincare: np.ndarray, history: np.ndarray) -> int:
    """Integrate one sweep point; returns the largest step refinement any revolution needed.

    A revolution whose fixed step proves unstable (a hard journal-to-shell or rub impact)
    is redone from its start with 2, 4, … 64 times more steps, so no point ever holds NaN.
    """
    work = np.empty((5, N_STATE))
    saved = np.empty(N_STATE)
    period = TWO_PI / omega
    samples_per_rev = steps_per_rev // history_every
    worst = 1
    for rev in range(n_transient + n_keep):
        record = rev >= n_transient
        row = (rev - n_transient) * samples_per_rev
        saved[:] = state
        refinement = 1
        while True:
            steps = steps_per_rev * refinement
            ok = _revolution(state, p, rev * period, period / steps, steps, history_every * refinement,
                             history, row, record, work)
            if ok or refinement >= MAX_REFINEMENT:
                break
            state[:] = saved
            refinement *= 2
        worst = max(worst, refinement)
        if record:
            poincare[rev - n_transient, :] = state[:8]
    return worst


@njit(cache=True, parallel=True)
def _run_points(states: np.ndarray, ps: np.ndarray, omegas: np.ndarray, n_transient: int, n_keep: int,
                steps_per_rev: int, history_every: int, poincare: np.ndarray, history: np.ndarray,
                refinement: np.ndarray) -> None:
    for j in prange(omegas.shape[0]):
        refinement[j] = _run_point(states[j], ps[j], omegas[j], n_transient, n_keep, steps_per_rev,
                                   history_every, poincare[j], history[j])


@dataclass
class SweepResult:
    """Steady-state samples of a sweep, one row per point.

    Attributes:
        parameter: name of the swept quantity ("omega_rad_s" or a LiveParameters field).
        values: its value at each point.
        omega_rad_s: shaft speed at each point.
        poincare_m: once-per-revolution positions, (points, revolutions, 8), X_A..X_D, Y_A..Y_D.
        history_m: positions every 2π/samples_per_rev, (points, samples, 8).
        samples_per_rev: history samples per revolution.
    """

    parameter: str
    values: np.ndarray
    omega_rad_s: np.ndarray
    poincare_m: np.ndarray
    history_m: np.ndarray
    samples_per_rev: int
    config_name: str = ""
    meta: dict = field(default_factory=dict)

    def station_columns(self, station: str) -> tuple[int, int]:
        i = STATIONS.index(station)
        return i, 4 + i


def point_parameters(config: RigConfig, live: LiveParameters, omega: float) -> np.ndarray:
    return build_parameters(config, disk1_eccentricity_m=live.disk1_eccentricity,
                            disk2_eccentricity_m=live.disk2_eccentricity,
                            stator_stiffness_n_per_m=live.stator_stiffness,
                            rub_clearance_m=live.rub_clearance, rub_friction=live.rub_friction,
                            omega_rad_s=omega)


def run_sweep(config: RigConfig, live: LiveParameters, parameter: str, values: np.ndarray,
              omega_rad_s: float | None = None, n_transient: int = 200, n_keep: int = 100,
              steps_per_rev: int = 256, samples_per_rev: int = 32) -> SweepResult:
    """Run one constant-speed point per value of `parameter`.

    Args:
        parameter: "omega_rad_s" to sweep speed, or a LiveParameters field name
            (e.g. "disk2_eccentricity", "stator_stiffness") swept at `omega_rad_s`.
        values: the swept values.
        n_transient: revolutions discarded before sampling.
        n_keep: revolutions sampled.
        steps_per_rev: RK4 steps per revolution (the paper's nondimensional step 2π/steps).
        samples_per_rev: history samples per revolution (must divide steps_per_rev).
    """
    if steps_per_rev % samples_per_rev:
        raise ValueError(f"samples_per_rev = {samples_per_rev} must divide steps_per_rev = {steps_per_rev}")
    values = np.asarray(values, dtype=float)
    n = values.size
    omegas = np.empty(n)
    ps = np.empty((n, N_PARAMS))
    states = np.zeros((n, N_STATE))
    for j, value in enumerate(values):
        if parameter == "omega_rad_s":
            point_live, omega = live, float(value)
        else:
            if omega_rad_s is None:
                raise ValueError("sweeping a parameter other than speed needs omega_rad_s")
            point_live, omega = _replace(live, parameter, float(value)), omega_rad_s
        omegas[j] = omega
        ps[j] = point_parameters(config, point_live, omega)
        states[j, :8] = static_equilibrium(config, omega, ps[j])
    poincare = np.empty((n, n_keep, 8))
    history = np.empty((n, n_keep * samples_per_rev, 8))
    refinement = np.ones(n, dtype=np.int64)
    _run_points(states, ps, omegas, n_transient, n_keep, steps_per_rev, steps_per_rev // samples_per_rev,
                poincare, history, refinement)
    return SweepResult(parameter, values, omegas, poincare, history, samples_per_rev, config.name,
                       {"n_transient": n_transient, "n_keep": n_keep, "steps_per_rev": steps_per_rev,
                        "step_refinement": refinement})


def _replace(live: LiveParameters, name: str, value: float) -> LiveParameters:
    from dataclasses import replace  # noqa: PLC0415
    if not hasattr(live, name):
        raise ValueError(f"unknown sweep parameter {name!r}")
    return replace(live, **{name: value})
