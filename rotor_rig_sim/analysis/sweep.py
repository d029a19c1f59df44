"""Constant-speed runs and parameter sweeps: Poincaré sections, spectra, motion regimes.

Each point of a sweep is the rig at one constant speed (or one value of another parameter),
started from its static equilibrium, integrated with fixed-step RK4 at a whole number of
steps per revolution (as in the paper), a transient discarded, then sampled once per
revolution (the keyphasor's Poincaré section) and at a finer rate for spectra and orbits.
Points run in parallel on all cores (numba `prange`); each point depends only on its own
parameters, so results are bitwise identical whatever the thread count or chunking.

A sweep may run in chunks of points into an output directory: each chunk is saved as it
completes, and running the same sweep into the same directory again reuses the finished
chunks (a long sweep survives being interrupted).

**Regimes** (`classify_section`) are read from the Poincaré section of one station, with a
tolerance `tol` = max(0.1 % of the section's extent, 0.1 % of the bearing clearance C):

1. *P n* (n = 1 … 16): the smallest n for which every section point returns to within
   `tol` of itself after n revolutions, max |p[i+n] − p[i]| ≤ tol. A fixed point is P1.
2. *quasi-periodic*: not periodic, but the points lie on k ≤ 4 closed curves visited in
   turn, and on each curve the once-per-revolution map keeps the circular order of the
   points about the curve's centroid (a circle map of irrational rotation number does:
   if b follows a around the curve, b's image follows a's image). At least 90 % of the
   angular neighbours must stay neighbours. The mean angular advance per return is
   reported as the rotation number.
3. *chaotic*: neither — the order of the points is scrambled from one return to the next.
4. *unresolved*: too few revolutions to decide — not periodic, not on curves of at least
   20 points each, and fewer than 32 returns (periods up to 16 not all testable).

**Oil whirl and whip** (`oil_instability`) are read from the full spectrum of each point
instead: a forward sub-synchronous line whose frequency follows the speed is whirl, one
that has locked is whip.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from rotor_diagnostics.core.spectrum import HZ, FullSpectrum, full_spectrum

from rotor_rig_sim.core.config import RigConfig
from rotor_rig_sim.core.integrator import rk4_step
from rotor_rig_sim.core.linear import static_equilibrium
from rotor_rig_sim.core.model import N_PARAMS, N_STATE, build_parameters
from rotor_diagnostics.core.stream import STATIONS
from rotor_rig_sim.core.simulator import LiveParameters

TWO_PI = 2.0 * math.pi


MAX_REFINEMENT = 64


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, parallel=True, error_model="numpy")
def _run_points(states: np.ndarray, ps: np.ndarray, omegas: np.ndarray, n_transient: int, n_keep: int,
                steps_per_rev: int, history_every: int, poincare: np.ndarray, history: np.ndarray,
                refinement: np.ndarray) -> None:
    for j in prange(omegas.shape[0]):
        refinement[j] = _run_point(states[j], ps[j], omegas[j], n_transient, n_keep, steps_per_rev,
                                   history_every, poincare[j], history[j])



# --- regimes -----------------------------------------------------------------------------

MAX_PERIOD = 16
MAX_CURVES = 4
MIN_CURVE_POINTS = 20
RELATIVE_TOLERANCE = 1e-3
CLEARANCE_TOLERANCE = 1e-3
ORDER_THRESHOLD = 0.9

PERIODIC = "periodic"
QUASI_PERIODIC = "quasi-periodic"
CHAOTIC = "chaotic"
UNRESOLVED = "unresolved"


@dataclass(frozen=True)
class Regime:
    """The motion regime of one sweep point, with the evidence it was judged on.

    Attributes:
        kind: "periodic", "quasi-periodic", "chaotic" or "unresolved".
        period: n of a period-n motion (0 otherwise).
        curves: closed curves a quasi-periodic section lies on (0 otherwise).
        tolerance_m: distance under which two section points count as the same.
        extent_m: larger peak-to-peak of the section's x and y.
        return_error_m: max |p[i+n] − p[i]| at the period found (or at n = 1 when none).
        order_score: fraction of angular neighbours that stay neighbours after one return
            (on the best number of curves; 1 for a circle map, ≈ 1/points for scrambling).
        rotation: mean angular advance per return over 2π, on the curves (quasi-periodic).
    """

    kind: str
    period: int = 0
    curves: int = 0
    tolerance_m: float = 0.0
    extent_m: float = 0.0
    return_error_m: float = 0.0
    order_score: float = 0.0
    rotation: float = 0.0

    @property
    def label(self) -> str:
        """"P1" … "P16", "quasi-periodic", "chaotic" or "unresolved"."""
        return f"P{self.period}" if self.kind == PERIODIC else self.kind


def _order_score(points: np.ndarray) -> tuple[float, float]:
    """(fraction of angular neighbours whose images are neighbours, mean advance / 2π)."""
    m = points.shape[0]
    centre = points.mean(axis=0)
    angle = np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0])
    order = np.argsort(angle, kind="stable")
    rank = np.empty(m, dtype=np.int64)
    rank[order] = np.arange(m)
    follower = order[(rank + 1) % m]               # next point counter-clockwise
    index = np.arange(m)
    valid = (index < m - 1) & (follower < m - 1)   # both have an image in the record
    gap = (rank[follower[valid] + 1] - rank[index[valid] + 1]) % m
    advance = np.mod(np.diff(angle), 2.0 * np.pi)
    return float(np.mean(gap == 1)) if valid.any() else 0.0, float(advance.mean() / (2.0 * np.pi))


def classify_section(points: np.ndarray, clearance_m: float) -> Regime:
    """Regime of a Poincaré section (see the module docstring for the criteria).

    Args:
        points: (N, 2) section points in time order (x, y in metres, or any length unit
            consistent with `clearance_m`).
        clearance_m: the bearing clearance C, the absolute scale of the tolerance.
    """
    points = np.asarray(points, dtype=float)
    n = points.shape[0]
    extent = float(np.ptp(points, axis=0).max()) if n else 0.0
    tolerance = max(RELATIVE_TOLERANCE * extent, CLEARANCE_TOLERANCE * clearance_m)
    evidence = {"tolerance_m": tolerance, "extent_m": extent}
    if n < 2:
        return Regime(UNRESOLVED, **evidence)
    first_error = 0.0
    for period in range(1, min(MAX_PERIOD, n // 2) + 1):
        error = float(np.max(np.hypot(*(points[period:] - points[:-period]).T)))
        if period == 1:
            first_error = error
        if error <= tolerance:
            return Regime(PERIODIC, period=period, return_error_m=error, **evidence)
    evidence["return_error_m"] = first_error
    best = (0.0, 0, 0.0)
    for curves in range(1, MAX_CURVES + 1):
        if n // curves < MIN_CURVE_POINTS:
            break
        scores = [_order_score(points[k::curves]) for k in range(curves)]
        score = min(s for s, _ in scores)
        if score > best[0]:
            best = (score, curves, float(np.mean([r for _, r in scores])))
        if score >= ORDER_THRESHOLD:
            return Regime(QUASI_PERIODIC, curves=curves, order_score=score, rotation=best[2], **evidence)
    if best[1] == 0 or n < 2 * MAX_PERIOD:
        return Regime(UNRESOLVED, order_score=best[0], **evidence)
    return Regime(CHAOTIC, order_score=best[0], **evidence)


@dataclass(frozen=True)
class RegimeBand:
    """A contiguous run of sweep points with the same regime label.

    Attributes:
        label: the regime label ("P1", "quasi-periodic", …).
        start, end: swept values of the band's first and last point.
        first, last: their point indices (inclusive).
    """

    label: str
    start: float
    end: float
    first: int
    last: int

    @property
    def points(self) -> int:
        return self.last - self.first + 1


def bands_of(labels: Sequence[str], values: np.ndarray) -> list[RegimeBand]:
    """Contiguous runs of equal labels along the sweep."""
    bands: list[RegimeBand] = []
    for i, label in enumerate(labels):
        if bands and bands[-1].label == label:
            bands[-1] = replace(bands[-1], end=float(values[i]), last=i)
        else:
            bands.append(RegimeBand(label, float(values[i]), float(values[i]), i, i))
    return bands


# --- results -----------------------------------------------------------------------------

@dataclass(frozen=True)
class PointLines:
    """Spectral lines of every sweep point at one station (forward full spectrum, µm radius).

    Attributes:
        one_x_um: 1X amplitude.
        sub_hz, sub_um: strongest forward line between 0.1X and 0.9X (0 and 0 if none).
        two_x_um, three_x_um: 2X and 3X amplitudes (rub harmonics).
    """

    one_x_um: np.ndarray
    sub_hz: np.ndarray
    sub_um: np.ndarray
    two_x_um: np.ndarray
    three_x_um: np.ndarray

    def sub_ratio(self, omega_rad_s: np.ndarray) -> np.ndarray:
        """Sub-synchronous frequency over the running speed (≈ 0.5 for oil whirl)."""
        return self.sub_hz * 2.0 * math.pi / omega_rad_s


SAVED_ARRAYS = ("values", "omega_rad_s", "poincare_m", "history_m")


@dataclass
class SweepResult:
    """Steady-state samples of a sweep, one row per point.

    Attributes:
        parameter: name of the swept quantity ("omega_rad_s" or a LiveParameters field).
        values: its value at each point (SI: rad/s, m, N/m, …).
        omega_rad_s: shaft speed at each point.
        poincare_m: once-per-revolution positions, (points, revolutions, 8), X_A..X_D, Y_A..Y_D.
        history_m: positions every 2π/samples_per_rev, (points, samples, 8).
        samples_per_rev: history samples per revolution.
        config_name: the rig.
        meta: run settings (n_transient, n_keep, steps_per_rev, step_refinement,
            clearance_m, live parameters, compute_s of this call, reused_points and the
            reused_compute_s their chunks once took, …).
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

    @property
    def n_points(self) -> int:
        return int(self.values.shape[0])

    @property
    def clearance_m(self) -> float:
        return float(self.meta["clearance_m"])

    def section(self, station: str, point: int) -> np.ndarray:
        """(revolutions, 2) Poincaré points (x, y in m) of one station at one point."""
        ix, iy = self.station_columns(station)
        return self.poincare_m[point][:, [ix, iy]]

    def orbit(self, station: str, point: int) -> tuple[np.ndarray, np.ndarray]:
        """x and y (m) of one station at one point, samples_per_rev samples per revolution."""
        ix, iy = self.station_columns(station)
        return self.history_m[point, :, ix], self.history_m[point, :, iy]

    def sample_period_s(self, point: int) -> float:
        return 2.0 * math.pi / float(self.omega_rad_s[point]) / self.samples_per_rev

    def spectrum(self, station: str, point: int) -> FullSpectrum:
        """Full spectrum (Hz, µm radius, negative = reverse whirl) of one station at one point."""
        x, y = self.orbit(station, point)
        return full_spectrum(x * 1e6, y * 1e6, self.sample_period_s(point), HZ)

    def regimes(self, station: str = "disk_c") -> list[Regime]:
        """The regime of every point, from its Poincaré section at `station`."""
        return [classify_section(self.section(station, j), self.clearance_m) for j in range(self.n_points)]

    def regime_bands(self, station: str = "disk_c") -> list[RegimeBand]:
        """Contiguous bands of equal regime along the sweep."""
        return bands_of([r.label for r in self.regimes(station)], self.values)

    def lines(self, station: str = "disk_c") -> PointLines:
        """1X, 2X, 3X and the strongest forward sub-synchronous line of every point."""
        out = np.zeros((5, self.n_points))
        for j in range(self.n_points):
            spec = self.spectrum(station, j)
            f1 = float(self.omega_rad_s[j]) / (2.0 * math.pi)
            for row, order in ((0, 1.0), (3, 2.0), (4, 3.0)):
                out[row, j] = spec.line_near(order * f1).amplitude_um
            sub = spec.line(0.1 * f1, 0.9 * f1)
            if sub is not None:
                out[1, j], out[2, j] = sub.frequency, sub.amplitude_um
        return PointLines(*out)

    def nearest_point(self, value: float) -> int:
        """Index of the point whose swept value is nearest `value`."""
        return int(np.argmin(np.abs(self.values - value)))

    # --- persistence -----------------------------------------------------------------
    def save(self, directory: str | Path, station: str | None = None) -> dict[str, Path]:
        """Write `sweep.npz` (everything), `bifurcation.csv` and `regimes.csv` into `directory`.

        `bifurcation.csv` has one row per Poincaré point: point, swept value, speed,
        station, revolution, x and y in µm (every station, or only `station`).
        `regimes.csv` has one row per point with its regime at every station.

        Returns:
            The paths written, by kind ("npz", "csv", "regimes").
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        paths = {"npz": directory / "sweep.npz", "csv": directory / "bifurcation.csv",
                 "regimes": directory / "regimes.csv"}
        header = {"parameter": self.parameter, "samples_per_rev": self.samples_per_rev,
                  "config_name": self.config_name, "meta": _jsonable(self.meta)}
        _atomic(paths["npz"], lambda f: np.savez(f, header=np.array(json.dumps(header)),
                                                 **{name: getattr(self, name) for name in SAVED_ARRAYS}))
        stations = [station] if station else list(STATIONS)

        def write_sections(f):
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(["point", self.parameter, "omega_rad_s", "station", "revolution", "x_um", "y_um"])
            for j in range(self.n_points):
                for name in stations:
                    for rev, (x, y) in enumerate(self.section(name, j) * 1e6):
                        writer.writerow([j, repr(float(self.values[j])), repr(float(self.omega_rad_s[j])),
                                         name, rev, f"{x:.6f}", f"{y:.6f}"])

        def write_regimes(f):
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(["point", self.parameter, "omega_rad_s", *stations])
            per_station = [self.regimes(name) for name in stations]
            for j in range(self.n_points):
                writer.writerow([j, repr(float(self.values[j])), repr(float(self.omega_rad_s[j])),
                                 *(r[j].label for r in per_station)])

        _atomic(paths["csv"], write_sections, text=True)
        _atomic(paths["regimes"], write_regimes, text=True)
        return paths

    @classmethod
    def load(cls, path: str | Path) -> "SweepResult":
        """Read a result written by `save` (a directory or its `sweep.npz`).

        Raises:
            SweepError: the file is missing or not a saved sweep.
        """
        path = Path(path)
        if path.is_dir():
            path = path / "sweep.npz"
        try:
            with np.load(path, allow_pickle=False) as data:
                header = json.loads(str(data["header"]))
                arrays = {name: data[name] for name in SAVED_ARRAYS}
        except (OSError, KeyError, ValueError) as error:
            raise SweepError(f"{path}: not a saved sweep ({error})") from None
        meta = header["meta"]
        if "step_refinement" in meta:
            meta["step_refinement"] = np.asarray(meta["step_refinement"], dtype=np.int64)
        return cls(header["parameter"], arrays["values"], arrays["omega_rad_s"], arrays["poincare_m"],
                   arrays["history_m"], int(header["samples_per_rev"]), header["config_name"], meta)

    def plot(self, kind: str = "bifurcation", **options):
        """A matplotlib figure of this sweep: "bifurcation", "cascade" or "point" (give
        `point=index`); options go to the `plots` function of that name."""
        from rotor_rig_sim.tools import plots# noqa: PLC0415  (matplotlib only when a picture is asked for)
        draw = {"bifurcation": plots.bifurcation_diagram, "cascade": plots.cascade, "point": plots.point_figure}
        if kind not in draw:
            raise ValueError(f"unknown plot {kind!r} (known: {', '.join(draw)})")
        return draw[kind](self, **options)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    return value


def _atomic(path: Path, write: Callable, text: bool = False) -> None:
    """Write through a temporary file and rename, so no half-written file survives."""
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w" if text else "wb", **({"newline": ""} if text else {})) as f:
        write(f)
    os.replace(tmp, path)


# --- running -----------------------------------------------------------------------------

class SweepError(ValueError):
    """A sweep cannot run as asked (bad setting, or an output directory of another sweep)."""


class SweepIncomplete(RuntimeError):
    """`chunk_limit` stopped a sweep before its last chunk; rerun to finish it."""

    def __init__(self, done_points: int, total_points: int):
        super().__init__(f"sweep stopped after {done_points} of {total_points} points; "
                         "run it again into the same directory to finish")
        self.done_points = done_points
        self.total_points = total_points


SWEEPABLE = ("disk1_eccentricity", "disk2_eccentricity", "stator_stiffness", "rub_clearance", "rub_friction")
DEFAULT_CHUNK_POINTS = 16
ProgressCallback = Callable[[int, int], None]


def point_parameters(config: RigConfig, live: LiveParameters, omega: float) -> np.ndarray:
    return build_parameters(config, disk1_eccentricity_m=live.disk1_eccentricity,
                            disk2_eccentricity_m=live.disk2_eccentricity,
                            stator_stiffness_n_per_m=live.stator_stiffness,
                            rub_clearance_m=live.rub_clearance, rub_friction=live.rub_friction,
                            omega_rad_s=omega, bearing_preload_n=live.bearing_preload_n)


def run_sweep(config: RigConfig, live: LiveParameters, parameter: str, values: np.ndarray,
              omega_rad_s: float | None = None, n_transient: int = 200, n_keep: int = 100,
              steps_per_rev: int = 256, samples_per_rev: int = 32, *,
              output_dir: str | Path | None = None, chunk_points: int | None = None,
              progress: ProgressCallback | None = None, chunk_limit: int | None = None,
              overwrite: bool = False) -> SweepResult:
    """Run one constant-speed point per value of `parameter`.

    Args:
        parameter: "omega_rad_s" to sweep speed, or a LiveParameters field name
            (e.g. "disk2_eccentricity", "stator_stiffness") swept at `omega_rad_s`.
        values: the swept values (SI).
        n_transient: revolutions discarded before sampling.
        n_keep: revolutions sampled.
        steps_per_rev: RK4 steps per revolution (the paper's nondimensional step 2π/steps).
        samples_per_rev: history samples per revolution (must divide steps_per_rev).
        output_dir: where finished chunks are kept (`chunks/`); finished chunks of the same
            sweep found there are reused, not recomputed.
        chunk_points: points per chunk (default: all at once without output_dir or
            progress, else 16).
        progress: called as progress(done_points, total_points) at the start and after
            every chunk.
        chunk_limit: compute at most this many new chunks, then raise SweepIncomplete.
        overwrite: replace chunks of a different sweep in output_dir instead of failing.

    Raises:
        SweepError: a bad setting, or output_dir holds chunks of a different sweep.
        SweepIncomplete: chunk_limit was reached before the last chunk.
    """
    if steps_per_rev < 1 or samples_per_rev < 1 or steps_per_rev % samples_per_rev:
        raise SweepError(f"samples_per_rev = {samples_per_rev} must divide steps_per_rev = {steps_per_rev}")
    if n_transient < 0 or n_keep < 1:
        raise SweepError(f"need n_transient >= 0 and n_keep >= 1 revolutions, got {n_transient}, {n_keep}")
    values = np.atleast_1d(np.asarray(values, dtype=float))
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise SweepError("a sweep needs at least one finite value")
    n = values.size
    omegas, ps, states = _prepare(config, live, parameter, values, omega_rad_s)
    settings = {"n_transient": int(n_transient), "n_keep": int(n_keep), "steps_per_rev": int(steps_per_rev),
                "samples_per_rev": int(samples_per_rev)}
    if chunk_points is None:
        unchunked = output_dir is None and progress is None and chunk_limit is None
        chunk_points = n if unchunked else DEFAULT_CHUNK_POINTS
    chunk_points = max(1, min(int(chunk_points), n))
    starts = list(range(0, n, chunk_points))
    store = _ChunkStore(output_dir, _fingerprint(parameter, values, ps, states, settings, chunk_points),
                        len(starts), overwrite) if output_dir is not None else None

    poincare = np.empty((n, n_keep, 8))
    history = np.empty((n, n_keep * samples_per_rev, 8))
    refinement = np.ones(n, dtype=np.int64)
    pending = []
    done = 0
    reused_s = 0.0
    for index, start in enumerate(starts):
        stop = min(start + chunk_points, n)
        chunk = store.load(index, stop - start, n_keep, samples_per_rev) if store else None
        if chunk is None:
            pending.append((index, start, stop))
        else:
            poincare[start:stop], history[start:stop], refinement[start:stop], seconds = chunk
            reused_s += seconds
            done += stop - start
    if progress:
        progress(done, n)
    computed = 0
    started = time.perf_counter()
    for index, start, stop in pending:
        if chunk_limit is not None and computed >= chunk_limit:
            raise SweepIncomplete(done, n)
        sl = slice(start, stop)
        chunk_started = time.perf_counter()
        _run_chunk(states[sl].copy(), ps[sl], omegas[sl], settings, poincare[sl], history[sl], refinement[sl])
        if store:
            store.save(index, poincare[sl], history[sl], refinement[sl], time.perf_counter() - chunk_started)
        computed += 1
        done += stop - start
        if progress:
            progress(done, n)
    meta = {**settings, "step_refinement": refinement, "clearance_m": config.bearing.clearance_m,
            "live": {f.name: getattr(live, f.name) for f in fields(live)},
            "omega_rad_s": omega_rad_s, "compute_s": time.perf_counter() - started,
            "reused_compute_s": reused_s, "reused_points": n - sum(stop - start for _, start, stop in pending)}
    return SweepResult(parameter, values, omegas, poincare, history, samples_per_rev, config.name, meta)


def _prepare(config: RigConfig, live: LiveParameters, parameter: str, values: np.ndarray,
             omega_rad_s: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speed, parameter vector and initial state (static equilibrium) of every point."""
    if parameter != "omega_rad_s":
        if parameter not in SWEEPABLE:
            raise SweepError(f"unknown sweep parameter {parameter!r} (known: omega_rad_s, {', '.join(SWEEPABLE)})")
        if omega_rad_s is None or not omega_rad_s > 0.0:
            raise SweepError(f"sweeping {parameter} needs a positive speed omega_rad_s")
    elif np.any(values <= 0.0):
        raise SweepError("a speed sweep needs positive speeds")
    n = values.size
    omegas = np.empty(n)
    ps = np.empty((n, N_PARAMS))
    states = np.zeros((n, N_STATE))
    for j, value in enumerate(values):
        if parameter == "omega_rad_s":
            point_live, omega = live, float(value)
        else:
            point_live, omega = replace(live, **{parameter: float(value)}), float(omega_rad_s)
        omegas[j] = omega
        ps[j] = point_parameters(config, point_live, omega)
        states[j, :8] = static_equilibrium(config, omega, ps[j])
    return omegas, ps, states


def _run_chunk(states: np.ndarray, ps: np.ndarray, omegas: np.ndarray, settings: dict, poincare: np.ndarray,
               history: np.ndarray, refinement: np.ndarray) -> None:
    """Integrate the points of one chunk in parallel, handing points to threads one by one."""
    previous = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)     # points differ in cost (refined revolutions): dynamic
    try:
        _run_points(states, np.ascontiguousarray(ps), np.ascontiguousarray(omegas), settings["n_transient"],
                    settings["n_keep"], settings["steps_per_rev"],
                    settings["steps_per_rev"] // settings["samples_per_rev"], poincare, history, refinement)
    finally:
        numba.set_parallel_chunksize(previous)


def _fingerprint(parameter: str, values: np.ndarray, ps: np.ndarray, states: np.ndarray, settings: dict,
                 chunk_points: int) -> str:
    """Hash of everything that decides a sweep's numbers (parameters, start states, settings)."""
    digest = hashlib.sha256()
    digest.update(json.dumps({"parameter": parameter, "chunk_points": chunk_points, **settings},
                             sort_keys=True).encode())
    for array in (values, ps, states):
        digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return digest.hexdigest()


class _ChunkStore:
    """Finished chunks of one sweep in `directory/chunks`, checked against its fingerprint."""

    def __init__(self, directory: str | Path, fingerprint: str, n_chunks: int, overwrite: bool):
        self.directory = Path(directory) / "chunks"
        self.fingerprint = fingerprint
        manifest = self.directory / "manifest.json"
        if manifest.is_file():
            try:
                existing = json.loads(manifest.read_text()).get("fingerprint")
            except (OSError, ValueError):
                existing = None
            if existing != fingerprint:
                if not overwrite:
                    raise SweepError(f"{self.directory} holds chunks of a different sweep; not overwriting "
                                     "(choose another output directory, or overwrite)")
                for old in self.directory.glob("chunk_*.npz"):
                    old.unlink()
        self.directory.mkdir(parents=True, exist_ok=True)
        manifest.write_text(json.dumps({"fingerprint": fingerprint, "chunks": n_chunks}) + "\n")

    def _path(self, index: int) -> Path:
        return self.directory / f"chunk_{index:05d}.npz"

    def load(self, index: int, points: int, n_keep: int, samples_per_rev: int):
        path = self._path(index)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                if str(data["fingerprint"]) != self.fingerprint:
                    return None
                chunk = data["poincare"], data["history"], data["refinement"], float(data["seconds"])
        except (OSError, KeyError, ValueError):
            return None     # a damaged chunk is computed again
        if chunk[0].shape != (points, n_keep, 8) or chunk[1].shape != (points, n_keep * samples_per_rev, 8):
            return None
        return chunk

    def save(self, index: int, poincare: np.ndarray, history: np.ndarray, refinement: np.ndarray,
             seconds: float) -> None:
        """Write one finished chunk, with the wall time it took."""
        _atomic(self._path(index), lambda f: np.savez(f, fingerprint=np.array(self.fingerprint),
                                                      poincare=poincare, history=history, refinement=refinement,
                                                      seconds=np.array(seconds)))


# --- oil-film instability from the spectra -------------------------------------------------

NO_INSTABILITY = "none"
WHIRL = "whirl"
WHIP = "whip"
SUB_MIN_FRACTION_OF_1X = 0.05
SUB_MIN_FRACTION_OF_C = 0.01
LOCK_SLOPE = 0.25
WHIRL_MIN_RATIO = 0.42
SLOPE_WINDOW = 0.05


def has_subsynchronous(lines: PointLines, clearance_m: float) -> np.ndarray:
    """Points whose sub-synchronous line is at least 5 % of 1X and 1 % of the clearance C."""
    return (lines.sub_um >= SUB_MIN_FRACTION_OF_1X * lines.one_x_um) & \
        (lines.sub_um >= SUB_MIN_FRACTION_OF_C * clearance_m * 1e6)


def oil_instability(result: SweepResult, station: str = "disk_c",
                    lines: PointLines | None = None) -> list[str]:
    """"whirl", "whip" or "none" at every point, from its forward sub-synchronous line.

    A point has an oil-film instability when its strongest forward line between 0.1X and
    0.9X is at least 5 % of 1X and 1 % of the bearing clearance (`has_subsynchronous`).
    In a speed sweep it is *whirl* while that line's frequency follows the speed (slope
    d f_sub / d f_1X ≥ 0.25, fitted over the unstable points within ±5 % of its speed; oil
    whirl runs at ≈ 0.45–0.5X) and *whip* where the frequency has locked (slope below 0.25:
    the whirl has met a natural frequency and stays there while 1X rises).
    A point without an unstable neighbour, or any point of a sweep at constant speed, is
    judged by its ratio instead: whirl at ≥ 0.42X, whip below.
    """
    lines = lines or result.lines(station)
    present = has_subsynchronous(lines, result.clearance_m)
    ratio = lines.sub_ratio(result.omega_rad_s)
    f1 = result.omega_rad_s / (2.0 * math.pi)
    labels = []
    for j in range(result.n_points):
        if not present[j]:
            labels.append(NO_INSTABILITY)
            continue
        slope = None
        if result.parameter == "omega_rad_s":
            near = np.flatnonzero(present & (np.abs(f1 - f1[j]) <= SLOPE_WINDOW * f1[j]))
            if near.size < 3:
                near = np.array([k for k in (j - 1, j, j + 1) if 0 <= k < result.n_points and present[k]])
            if near.size >= 2 and np.ptp(f1[near]) > 0.0:
                slope = float(np.polyfit(f1[near], lines.sub_hz[near], 1)[0])
        if slope is None:
            labels.append(WHIRL if ratio[j] >= WHIRL_MIN_RATIO else WHIP)
        else:
            labels.append(WHIRL if slope >= LOCK_SLOPE else WHIP)
    return labels


def instability_bands(result: SweepResult, station: str = "disk_c",
                      lines: PointLines | None = None) -> list[RegimeBand]:
    """Contiguous bands of "whirl", "whip" and "none" (see `oil_instability`)."""
    return bands_of(oil_instability(result, station, lines), result.values)
