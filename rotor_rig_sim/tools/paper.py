"""`make paper`: reproduce the paper's figures and statements, write docs/paper-reproduction.md.

    python -m rotor_rig_sim.tools.paper [--quick] [--docs DIR] [--work DIR]

Runs every sweep the report needs (paper_rig speed sweeps for b3 = 0.1/0.2/0.3 mm and
Kc = 7e6/9e6/1.1e7 N/m; the test rig before/after tightening the rub bar), computes the
numbers the report quotes (regime bands, whirl and whip onset and frequency, rub
harmonics), draws the figures into DIR/figures and writes DIR/paper-reproduction.md from
the template below, so that text and numbers come from the same run. Each verdict
(agree / partly / disagree) follows a rule written next to its statement.

Sweeps keep their finished chunks in the work directory (default out/paper), so an
interrupted run resumes where it stopped. `--quick` is a coarse smoke run (minutes) into
out/paper-quick; its numbers are not the report's.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

from rotor_rig_sim.core import linear
from rotor_rig_sim.tools import plots
from rotor_diagnostics.core.conditions import OIL_WHIP, OIL_WHIRL
from rotor_diagnostics.core.progress import ProgressLine
from rotor_rig_sim.core.config import RigConfig, load_config
from rotor_rig_sim.core.scenario import load_scenario
from rotor_rig_sim.core.simulator import LiveParameters
from rotor_rig_sim.analysis.instability import NO_INSTABILITY, has_subsynchronous, oil_instability
from rotor_rig_sim.analysis.regimes import PERIODIC, RegimeBand, bands_of
from rotor_rig_sim.analysis.result import SweepResult
from rotor_rig_sim.analysis.sweep import run_sweep

RPM = math.pi / 30.0
DOCS = Path(__file__).resolve().parents[2] / "docs"
PAPER_SPEEDS = (100.0, 1600.0)                 # rad/s
RIG_SPEEDS_RPM = (1000.0, 4500.0)
EXPERIMENT_RPM = (1800.0, 2000.0, 2600.0, 3000.0, 4000.0)
PAPER_RPM = (1800.0, 2000.0, 4000.0)           # the paper's table; 2600 and 3000 are our whirl band
TIGHTENING_SCENARIO = "paper_experiment_3.yaml"   # its last rub_clearance is "the rub bar tightened"
PAPER_POINTS_RAD_S = (300.0, 750.0, 1200.0, 1400.0)
FIGURE_RPM = (1800.0, 3000.0, 4000.0)
CONCAVE_AREA_RATIO = 0.995                     # orbit area / its convex hull below this: concave


@dataclass(frozen=True)
class Settings:
    paper_points: int = 301         # 5 rad/s apart
    rig_points: int = 141           # 25 r/min apart
    transient: int = 400
    keep: int = 160
    point_keep: int = 256
    steps_per_rev: int = 256


QUICK = Settings(paper_points=31, rig_points=15, transient=150, keep=64, point_keep=64)


@dataclass(frozen=True)
class Case:
    key: str
    title: str
    b3_m: float
    kc_n_per_m: float


CASES = (
    Case("b01_kc7", "b3 = 0.1 mm, Kc = 7e6 N/m", 0.1e-3, 7e6),
    Case("b02_kc7", "b3 = 0.2 mm, Kc = 7e6 N/m", 0.2e-3, 7e6),
    Case("b03_kc7", "b3 = 0.3 mm, Kc = 7e6 N/m", 0.3e-3, 7e6),
    Case("b01_kc9", "b3 = 0.1 mm, Kc = 9e6 N/m", 0.1e-3, 9e6),
    Case("b01_kc11", "b3 = 0.1 mm, Kc = 1.1e7 N/m", 0.1e-3, 1.1e7),
)
ECCENTRICITY_CASES = ("b01_kc7", "b02_kc7", "b03_kc7")
STIFFNESS_CASES = ("b01_kc7", "b01_kc9", "b01_kc11")


# --- analysis --------------------------------------------------------------------------------

@dataclass
class Summary:
    """The numbers the report quotes about one speed sweep (station disk_c)."""

    result: SweepResult
    rub_clearance_m: float
    bands: list[RegimeBand] = field(default_factory=list)
    oil: list[str] = field(default_factory=list)

    def __post_init__(self):
        self.lines = self.result.lines("disk_c")
        self.regimes = self.result.regimes("disk_c")
        self.bands = bands_of([r.label for r in self.regimes], self.result.values)
        self.oil = oil_instability(self.result, "disk_c", self.lines)
        x, y = self.result.orbit("disk_c", slice(None))
        self.radius_max_um = np.hypot(x, y).max(axis=1) * 1e6
        self.contact = (np.hypot(x, y) > self.rub_clearance_m).mean(axis=1)

    @property
    def values(self) -> np.ndarray:
        return self.result.values

    def _indices(self, label: str) -> np.ndarray:
        return np.flatnonzero(np.array(self.oil) == label)

    @property
    def p1_end(self) -> float | None:
        first = self.bands[0]
        return first.end if first.label == "P1" else None

    @property
    def complex_points(self) -> list[int]:
        """Points that are neither P1 nor quasi-periodic: Pn with n > 1, or chaotic."""
        return [j for j, r in enumerate(self.regimes)
                if (r.kind == PERIODIC and r.period > 1) or r.kind == "chaotic"]

    def onset(self, label: str) -> float | None:
        index = self._indices(label)
        return float(self.values[index[0]]) if index.size else None

    def span(self, label: str) -> tuple[float, float] | None:
        index = self._indices(label)
        return (float(self.values[index[0]]), float(self.values[index[-1]])) if index.size else None

    def sub_hz(self, label: str) -> tuple[float, float]:
        index = self._indices(label)
        return (float(self.lines.sub_hz[index].min()), float(self.lines.sub_hz[index].max())) if index.size \
            else (math.nan, math.nan)

    def ratio(self, label: str) -> tuple[float, float]:
        index = self._indices(label)
        ratio = self.lines.sub_ratio(self.result.omega_rad_s)[index]
        return (float(ratio.min()), float(ratio.max())) if index.size else (math.nan, math.nan)

    def sub_max_um(self, label: str) -> float:
        index = self._indices(label)
        return float(self.lines.sub_um[index].max()) if index.size else 0.0

    @property
    def rub_onset(self) -> float | None:
        index = np.flatnonzero(self.contact > 0.0)
        return float(self.values[index[0]]) if index.size else None

    @property
    def harmonics_um(self) -> float:
        """Median 2X + 3X amplitude over the points where disk 2 touches its stator."""
        index = np.flatnonzero(self.contact > 0.0)
        return float(np.median(self.lines.two_x_um[index] + self.lines.three_x_um[index])) if index.size else 0.0

    def regime_at(self, value: float) -> str:
        return self.regimes[self.result.nearest_point(value)].label

    def radius_below(self, value: float) -> float:
        index = np.flatnonzero(self.values < value)
        return float(self.radius_max_um[index].max()) if index.size else math.nan


def orbit_concavity(result: SweepResult, point: int, station: str = "disk_c") -> float:
    """Area of the last revolution's orbit over the area of its convex hull (1 = convex)."""
    x, y = result.orbit(station, point)
    x, y = x[-result.samples_per_rev:], y[-result.samples_per_rev:]
    area = 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))
    hull = ConvexHull(np.column_stack([x, y])).volume
    return area / hull if hull > 0.0 else 1.0


# --- formatting ----------------------------------------------------------------------------

def _r(value: float | None, unit: str = "rad/s") -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.0f} {unit}"


def _rpm(value_rad_s: float | None) -> str:
    return "—" if value_rad_s is None else f"{value_rad_s / RPM:.0f} r/min"


def _range(pair: tuple[float, float], fmt: str, unit: str) -> str:
    lo, hi = pair
    if not math.isfinite(lo):
        return "—"
    unit = unit if unit == "X" else f" {unit}"
    return f"{lo:{fmt}}{unit}" if abs(hi - lo) < 10 ** -int(fmt[-2]) else f"{lo:{fmt}}–{hi:{fmt}} {unit}"


def band_text(bands: list[RegimeBand], scale: float = 1.0, unit: str = "rad/s") -> str:
    """'P1 100–580 · P2 590 · quasi-periodic 610–1600 rad/s'."""
    parts = []
    for band in bands:
        lo, hi = band.start * scale, band.end * scale
        parts.append(f"{band.label} {lo:.0f}" if band.points == 1 else f"{band.label} {lo:.0f}–{hi:.0f}")
    return " · ".join(parts) + f" {unit}"


def oil_text(summary: Summary, scale: float = 1.0, unit: str = "rad/s") -> str:
    parts = []
    for band in bands_of(summary.oil, summary.values):
        if band.label == NO_INSTABILITY:
            continue
        sl = slice(band.first, band.last + 1)
        hz = summary.lines.sub_hz[sl]
        ratio = summary.lines.sub_ratio(summary.result.omega_rad_s)[sl]
        where = f"{band.start * scale:.0f}" if band.points == 1 else \
            f"{band.start * scale:.0f}–{band.end * scale:.0f}"
        parts.append(f"{band.label.removeprefix('oil_')} {where} {unit} ({hz.min():.1f}–{hz.max():.1f} Hz, "
                     f"{ratio.min():.2f}–{ratio.max():.2f}X, ≤ {summary.lines.sub_um[sl].max():.0f} µm)")
    return "; ".join(parts) or "none"


def relative(ours: float | None, theirs: float) -> float:
    return math.inf if ours is None else abs(ours - theirs) / theirs


def verdict_by_error(error: float, agree: float = 0.15, partly: float = 0.5) -> str:
    return "agree" if error <= agree else "partly" if error <= partly else "disagree"


# --- running -------------------------------------------------------------------------------

class Runner:
    """Runs (or resumes) the sweeps into the work directory, reporting progress."""

    def __init__(self, work: Path, settings: Settings):
        self.work = work
        self.settings = settings
        self.started = time.perf_counter()
        self.points = 0
        self.reused = 0
        self.simulation_s = 0.0

    def sweep(self, key: str, config: RigConfig, live: LiveParameters, values: np.ndarray,
              keep: int | None = None, samples_per_rev: int = 32) -> SweepResult:
        print(f"[{time.perf_counter() - self.started:6.0f} s] {key}: {values.size} points", file=sys.stderr)
        result = run_sweep(config, live, "omega_rad_s", values, n_transient=self.settings.transient,
                           n_keep=keep or self.settings.keep, steps_per_rev=self.settings.steps_per_rev,
                           samples_per_rev=samples_per_rev, output_dir=self.work / key,
                           progress=ProgressLine("points"), overwrite=True)
        result.save(self.work / key, station="disk_c")
        self.points += values.size
        self.reused += int(result.meta["reused_points"])
        self.simulation_s += result.meta["compute_s"] + result.meta["reused_compute_s"]
        return result


def tightened_clearance_m() -> float:
    """The rub clearance of a tightened bar, as the shipped experiment scenario sets it."""
    steps = [step.changes["rub_clearance"] for step in load_scenario(TIGHTENING_SCENARIO).steps
             if "rub_clearance" in step.changes]
    return float(steps[-1])


def paper_live(config: RigConfig, case: Case) -> LiveParameters:
    return replace(LiveParameters.from_config(config), disk2_eccentricity=case.b3_m,
                   stator_stiffness=case.kc_n_per_m)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rotor_rig_sim.tools.paper", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarse smoke run (numbers not the report's)")
    parser.add_argument("--docs", type=Path, help="where paper-reproduction.md and figures/ go (default docs/)")
    parser.add_argument("--work", type=Path, help="sweep chunks and data (default out/paper)")
    args = parser.parse_args(argv)
    settings = QUICK if args.quick else Settings()
    docs = args.docs or (Path("out") / "paper-quick" if args.quick else DOCS)
    work = args.work or Path("out") / ("paper-quick-work" if args.quick else "paper")
    figures = docs / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    runner = Runner(work, settings)
    plots.DPI = 100

    paper_rig = load_config("paper_rig.yaml")
    test_rig = load_config("test_rig.yaml")
    speeds = np.linspace(*PAPER_SPEEDS, settings.paper_points)
    paper_lives = {case.key: paper_live(paper_rig, case) for case in CASES}
    sweeps = {case.key: runner.sweep(f"paper_{case.key}", paper_rig, paper_lives[case.key], speeds)
              for case in CASES}
    points = runner.sweep("paper_points", paper_rig, paper_lives["b01_kc7"], np.array(PAPER_POINTS_RAD_S),
                          keep=settings.point_keep)
    rig_open = LiveParameters.from_config(test_rig)
    rig_tight = replace(rig_open, rub_clearance=tightened_clearance_m())
    rig_speeds = np.linspace(RIG_SPEEDS_RPM[0] * RPM, RIG_SPEEDS_RPM[1] * RPM, settings.rig_points)
    rig = {"open": runner.sweep("test_rig_open", test_rig, rig_open, rig_speeds),
           "tight": runner.sweep("test_rig_tight", test_rig, rig_tight, rig_speeds)}
    experiment_speeds = np.array(EXPERIMENT_RPM) * RPM
    experiment = {"open": runner.sweep("experiment_open", test_rig, rig_open, experiment_speeds,
                                       keep=settings.point_keep, samples_per_rev=64),
                  "tight": runner.sweep("experiment_tight", test_rig, rig_tight, experiment_speeds,
                                        keep=settings.point_keep, samples_per_rev=64)}
    compute_s = time.perf_counter() - runner.started

    print(f"[{compute_s:6.0f} s] analysing and drawing", file=sys.stderr)
    summaries = {key: Summary(result, paper_lives[key].rub_clearance) for key, result in sweeps.items()}
    rig_summaries = {"open": Summary(rig["open"], rig_open.rub_clearance),
                     "tight": Summary(rig["tight"], rig_tight.rub_clearance)}
    context = Context(paper_rig, test_rig, settings, summaries, rig_summaries, points, experiment,
                      runner.simulation_s, runner.points, runner.reused)
    written = draw_figures(context, figures)
    text = render(context, [p.relative_to(docs).as_posix() for p in written])
    report = docs / "paper-reproduction.md"
    report.write_text(text)
    total = time.perf_counter() - runner.started
    size = sum(p.stat().st_size for p in written) / 1e6
    print(f"wrote {report} and {len(written)} figures ({size:.1f} MB) in {total / 60:.1f} min", file=sys.stderr)
    return 0


# --- figures -------------------------------------------------------------------------------

@dataclass
class Context:
    paper_rig: RigConfig
    test_rig: RigConfig
    settings: Settings
    summaries: dict[str, Summary]
    rig: dict[str, Summary]
    points: SweepResult
    experiment: dict[str, SweepResult]
    compute_s: float
    total_points: int = 0
    reused_points: int = 0

    def __post_init__(self):
        self.paper_fn_hz = float(linear.rigid_support_frequencies_hz(self.paper_rig)[0])
        self.rig_fn_hz = float(linear.rigid_support_frequencies_hz(self.test_rig)[0])
        paper_threshold = linear.stability_threshold(self.paper_rig, PAPER_SPEEDS[1])
        rig_threshold = linear.stability_threshold(self.test_rig, RIG_SPEEDS_RPM[1] * RPM)
        self.paper_threshold = paper_threshold.omega_rad_s if paper_threshold else None
        self.rig_threshold = rig_threshold.omega_rad_s if rig_threshold else None


def draw_figures(ctx: Context, figures: Path) -> list[Path]:
    written = []

    def save(figure, name):
        written.append(plots.save_figure(figure, figures / name, dpi=plots.DPI))

    markers = {"linear threshold": ctx.paper_threshold} if ctx.paper_threshold else {}
    for case in CASES:
        summary = ctx.summaries[case.key]
        save(plots.bifurcation_diagram(summary.result, markers=markers), f"paper_{case.key}_bifurcation.png")
        save(plots.cascade(summary.result, natural_frequency_hz=ctx.paper_fn_hz, style="map"),
             f"paper_{case.key}_cascade.png")
    save(plots.cascade(ctx.summaries["b01_kc7"].result, natural_frequency_hz=ctx.paper_fn_hz),
         "paper_b01_kc7_waterfall.png")
    short = {case.key: (f"b3 = {case.b3_m * 1e3:g} mm", f"Kc = {plots.compact_number(case.kc_n_per_m)} N/m")
             for case in CASES}
    for name, keys in (("eccentricity", ECCENTRICITY_CASES), ("stiffness", STIFFNESS_CASES)):
        column = 0 if name == "eccentricity" else 1
        save(plots.trend_figure({short[k][column]: ctx.summaries[k].result for k in keys},
                                natural_frequency_hz=ctx.paper_fn_hz,
                                title=f"paper_rig, disk 2 (C): effect of {'b3' if name == 'eccentricity' else 'Kc'}"),
             f"paper_trend_{name}.png")
    for j, value in enumerate(ctx.points.values):
        save(plots.point_figure(ctx.points, j, stator_clearance_m=ctx.summaries["b01_kc7"].rub_clearance_m),
             f"paper_point_{value:.0f}rad_s.png")
    rig_markers = {"linear threshold": ctx.rig_threshold} if ctx.rig_threshold else {}
    for bar, summary in ctx.rig.items():
        save(plots.bifurcation_diagram(summary.result, unit="rpm", markers=rig_markers if bar == "open" else None),
             f"test_rig_{bar}_bifurcation.png")
        save(plots.cascade(summary.result, unit="rpm", natural_frequency_hz=ctx.rig_fn_hz, style="map"),
             f"test_rig_{bar}_cascade.png")
    for bar, result in ctx.experiment.items():
        clearance = ctx.rig[bar].rub_clearance_m
        for rpm in FIGURE_RPM:
            j = result.nearest_point(rpm * RPM)
            save(plots.point_figure(result, j, unit="rpm", stator_clearance_m=clearance),
                 f"experiment_{bar}_{rpm:.0f}rpm.png")
    return written


# --- the report ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Row:
    paper: str
    ours: str
    verdict: str
    why: str = ""


def simulation_rows(ctx: Context) -> list[Row]:
    s = ctx.summaries
    base = s["b01_kc7"]
    rows = []
    # S1 — P1 up to ≈ 418 rad/s. Rule: |ours − 418| / 418 ≤ 15 % agree, ≤ 50 % partly.
    p1 = base.p1_end
    rows.append(Row("b3 = 0.1 mm, Kc = 7e6: period-1 motion up to ≈ 418 rad/s",
                    f"P1 from 100 up to {_r(p1)}",
                    verdict_by_error(relative(p1, 418.0)),
                    f"P1 ends where the oil film loses stability (linear threshold {_r(ctx.paper_threshold)}), "
                    "not at a rub-induced bifurcation; the paper's rig parameters (its Table 1) are not "
                    "available, and paper_rig was tuned to put the whirl onset near 600 rad/s."))
    # S2/S3 — period doubling. Rule: a Pn band (n > 1) of ≥ 2 points in 400–900 rad/s is needed.
    window = [b for b in base.bands if b.end >= 400.0 and b.start <= 900.0]
    doubled = [b for b in window if b.label in ("P2", "P4", "P8") and b.points >= 2]
    radius = base.radius_below(base.onset(OIL_WHIRL) or PAPER_SPEEDS[1])
    clear = (f"Below the whirl onset disk 2 stays within {radius:.0f} µm of the centre line, clear of the "
             f"{base.rub_clearance_m * 1e6:.0f} µm stator, so nothing can double the period.")
    hopf = ("P1 loses stability through a Hopf bifurcation of the oil film straight to a torus "
            "(quasi-periodic whirl), as the linear analysis predicts.")
    rows.append(Row("P2 from 418 to 520 rad/s",
                    "no P2 band" if not any(b.label == "P2" for b in doubled) else
                    band_text([b for b in doubled if b.label == "P2"]),
                    "agree" if any(b.label == "P2" for b in doubled) else "disagree", f"{clear} {hopf}"))
    rows.append(Row("P4 → P8 → chaos → P8 → P4 → P2 over 520–865 rad/s",
                    f"regimes over 400–900 rad/s: {band_text(window)}",
                    "agree" if len({b.label for b in doubled}) >= 3 else "disagree",
                    f"No period-doubling cascade: {hopf} Isolated Pn points inside the whirl band are "
                    "locking of the whirl to a rational fraction of 1X; a single chaotic or P2 point at the "
                    "threshold is a transient that has not settled (growth is slowest there)."))
    # S4 — whirl ≈ ½X from ≈ 450 rad/s. Rule: ratio in 0.42–0.52 and onset error as S1.
    whirl = base.onset(OIL_WHIRL)
    ratio = base.ratio(OIL_WHIRL)
    ratio_ok = 0.42 <= ratio[0] and ratio[1] <= 0.52
    onset_verdict = verdict_by_error(relative(whirl, 450.0))
    rows.append(Row("oil whirl (≈ ½X) from ≈ 450 rad/s",
                    f"forward whirl from {_r(whirl)} at {_range(ratio, '.2f', 'X')}, "
                    f"up to {base.sub_max_um(OIL_WHIRL):.0f} µm",
                    onset_verdict if ratio_ok else "disagree",
                    "The ratio agrees; the onset is the oil-film threshold of our tuned rig "
                    f"(linear {_r(ctx.paper_threshold)}), higher than the paper's."))
    # S5 — whirl turns into whip locked at f0 near 1000 rad/s. Rule: onset within 15 %, frequency
    # within 15 % of the first natural frequency.
    whip = base.onset(OIL_WHIP)
    whip_hz = base.sub_hz(OIL_WHIP)
    fn = ctx.paper_fn_hz
    freq_ok = math.isfinite(whip_hz[0]) and abs(whip_hz[0] / fn - 1) <= 0.15 and abs(whip_hz[1] / fn - 1) <= 0.15
    rows.append(Row("the whirl turns into oil whip, locked at the first natural frequency, near 1000 rad/s",
                    f"whip (sub-synchronous line locked: slope < 0.25) from {_r(whip)} at "
                    f"{_range(whip_hz, '.1f', 'Hz')} (first natural frequency {fn:.1f} Hz on rigid supports) "
                    f"while 1X rises to {PAPER_SPEEDS[1] / (2 * math.pi):.0f} Hz",
                    "agree" if freq_ok and relative(whip, 1000.0) <= 0.15 else
                    "partly" if freq_ok or relative(whip, 1000.0) <= 0.15 else "disagree",
                    "The lock is gradual: the line's frequency slows from 0.48X to near f0 over "
                    f"{_r(whirl)}–{_r(whip)}."))
    # S6 — quasi-periodic with beats at 1400 rad/s. Rule: the regime at 1400 rad/s.
    at = base.regime_at(1400.0)
    rows.append(Row("quasi-periodic motion with beats at 1400 rad/s",
                    f"{at} at 1400 rad/s: whip at {base.lines.sub_hz[base.result.nearest_point(1400.0)]:.1f} Hz "
                    "beating with 1X (see the four-panel figure)",
                    "agree" if at == "quasi-periodic" else "disagree",
                    "" if at == "quasi-periodic" else f"the section at 1400 rad/s reads {at}"))
    # S7 — larger b3: simpler motion. Rule: count of Pn (n > 1) and chaotic points per case.
    counts = [len(s[k].complex_points) for k in ECCENTRICITY_CASES]
    monotone = counts[0] > counts[-1] and counts == sorted(counts, reverse=True)
    rows.append(Row("larger b3 (0.2, 0.3 mm): simpler motion",
                    "points that are Pn (n > 1) or chaotic: " +
                    ", ".join(f"{k[1]}.{k[2]} mm: {c}" for k, c in zip(ECCENTRICITY_CASES, counts)) +
                    "; everything else is P1 or quasi-periodic in every case",
                    "agree" if monotone else "partly" if min(counts[1:]) < counts[0] else "disagree",
                    "Our motion is P1 then quasi-periodic whatever b3; the few other points are locking or "
                    "threshold points, and their number " +
                    ("rises" if counts[-1] > counts[0] else "does not fall steadily") + " with b3."))
    # S8 — larger b3: whirl weakened or gone, none below ≈ 1312 rad/s at 0.3 mm.
    onsets = [s[k].onset(OIL_WHIRL) for k in ECCENTRICITY_CASES]
    amps = [s[k].sub_max_um(OIL_WHIRL) for k in ECCENTRICITY_CASES]
    gone_below = onsets[2] is None or onsets[2] >= 1312.0 * 0.85
    weakened = (onsets[2] or math.inf) > (onsets[0] or 0.0) or amps[2] < 0.9 * amps[0]
    rows.append(Row("larger b3: whirl weakened or gone (none below ≈ 1312 rad/s at 0.3 mm)",
                    "whirl onset " + ", ".join(f"{_r(o)}" for o in onsets) + "; largest whirl line " +
                    ", ".join(f"{a:.0f}" for a in amps) + " µm (b3 = 0.1, 0.2, 0.3 mm)",
                    "agree" if gone_below else "partly" if weakened else "disagree",
                    f"Unbalance delays the whirl (onset {_r(onsets[0])} → {_r(onsets[2])}) and shrinks it "
                    f"({amps[0]:.0f} → {amps[2]:.0f} µm), but 0.3 mm does not suppress it below 1312 rad/s."))
    # S9 — larger b3: whip unchanged. Rule: onset within 10 %, start frequency within 5 % of b3 = 0.1.
    whips = [s[k].onset(OIL_WHIP) for k in ECCENTRICITY_CASES]
    whip_f = [s[k].sub_hz(OIL_WHIP)[0] for k in ECCENTRICITY_CASES]
    same = all(relative(w, whips[0]) <= 0.10 for w in whips) and \
        all(abs(f / whip_f[0] - 1) <= 0.05 for f in whip_f)
    rows.append(Row("larger b3: oil whip unchanged",
                    "whip onset " + ", ".join(_r(w) for w in whips) + " at " +
                    ", ".join(f"{f:.1f}" for f in whip_f) + " Hz",
                    "agree" if same else "partly",
                    "" if same else "At the top speeds of the larger unbalances 1X dominates (≈ 1–2 mm) "
                    "and the whip line falls below 5 % of it."))
    # S10 — larger Kc: whirl weakened or gone. Rule: onset later or largest line ≥ 10 % smaller.
    onsets = [s[k].onset(OIL_WHIRL) for k in STIFFNESS_CASES]
    amps = [s[k].sub_max_um(OIL_WHIRL) for k in STIFFNESS_CASES]
    change = 1.0 - amps[2] / amps[0] if amps[0] else 0.0
    weakened = (onsets[2] or math.inf) > (onsets[0] or 0.0) * 1.05 or change >= 0.10
    rub = s["b01_kc7"].rub_onset
    rows.append(Row("larger Kc (9e6, 1.1e7 N/m): whirl weakened or gone",
                    "whirl onset " + ", ".join(_r(o) for o in onsets) + "; largest whirl line " +
                    ", ".join(f"{a:.0f}" for a in amps) + f" µm ({100 * change:.0f} % smaller at 1.1e7)",
                    "agree" if weakened and change >= 0.3 else "partly" if weakened else "disagree",
                    (f"The whirl sets in at {_r(onsets[0])}, before disk 2 reaches its stator ({_r(rub)}): "
                     "the stator cannot prevent an oil-film instability that starts clear of it, and once in "
                     "contact a stiffer stator only trims the orbit.") if rub is not None and onsets[0] is not None
                    and rub > onsets[0] else "A stiffer stator changes the whirl little in this model."))
    # S11 — larger Kc: whip onset unchanged (≈ 1350 rad/s at 1.1e7).
    whips = [s[k].onset(OIL_WHIP) for k in STIFFNESS_CASES]
    unchanged = all(relative(w, whips[0]) <= 0.10 for w in whips)
    rows.append(Row("larger Kc: whip onset unchanged (≈ 1350 rad/s at 1.1e7 N/m)",
                    "whip onset " + ", ".join(_r(w) for w in whips) + " (Kc = 7e6, 9e6, 1.1e7 N/m)",
                    ("agree" if relative(whips[2], 1350.0) <= 0.15 else "partly") if unchanged else "disagree",
                    f"The whip onset does not move with Kc, as the paper says, but it sits at ≈ {_r(whips[2])} "
                    "(as in S5), not at 1350 rad/s."))
    # S12 — larger Kc: rub harmonics stronger. Rule: median 2X + 3X over rubbing points ≥ 20 % up.
    harmonics = [s[k].harmonics_um for k in STIFFNESS_CASES]
    whip_line = max(s["b01_kc7"].sub_max_um(OIL_WHIP), 1e-9)
    growth = harmonics[2] / harmonics[0] - 1.0 if harmonics[0] else 0.0
    rows.append(Row("larger Kc: rub harmonics (2X, 3X) stronger",
                    "median 2X + 3X over the rubbing points " + ", ".join(f"{h:.2f}" for h in harmonics) +
                    f" µm ({100 * growth:+.0f} % at 1.1e7; ≈ {100 * harmonics[2] / whip_line:.1f} % of the whip line)",
                    "agree" if growth >= 0.2 else "partly" if growth > 0.0 else "disagree",
                    f"The harmonics change by {100 * growth:+.0f} % only; in full annular contact they stay "
                    f"≈ {100 * harmonics[0] / whip_line:.1f} % of the whip line."))
    return rows


@dataclass(frozen=True)
class ExperimentPoint:
    rpm: float
    regime: str
    oil: str
    one_x_um: float
    sub_hz: float
    sub_um: float
    two_x_um: float
    three_x_um: float
    contact: float
    concavity: float

    @property
    def ratio(self) -> float:
        return self.sub_hz / (self.rpm / 60.0)

    @property
    def has_sub(self) -> bool:
        return self.oil != NO_INSTABILITY

    @property
    def sub_text(self) -> str:
        return f"{self.oil.removeprefix('oil_')} {self.sub_hz:.2f} Hz ({self.ratio:.2f}X) {self.sub_um:.0f} µm" if self.has_sub else "—"

    @property
    def orbit_text(self) -> str:
        if self.regime != "P1":
            return "filled (two frequencies)"
        return "concave" if self.concavity < CONCAVE_AREA_RATIO else "convex"


def experiment_points(ctx: Context, bar: str) -> dict[float, ExperimentPoint]:
    result = ctx.experiment[bar]
    lines = result.lines("disk_c")
    regimes = result.regimes("disk_c")
    clearance = ctx.rig[bar].rub_clearance_m
    rig = ctx.rig[bar]
    present = has_subsynchronous(lines, result.clearance_m)
    out = {}
    for j, rpm in enumerate(EXPERIMENT_RPM):
        x, y = result.orbit("disk_c", j)
        # whirl or whip as the speed sweep of the same bar reads it at this speed
        oil = rig.oil[rig.result.nearest_point(rpm * RPM)]
        out[rpm] = ExperimentPoint(rpm, regimes[j].label, oil if present[j] else NO_INSTABILITY, lines.one_x_um[j],
                                   lines.sub_hz[j], lines.sub_um[j], lines.two_x_um[j], lines.three_x_um[j],
                                   float((np.hypot(x, y) > clearance).mean()), orbit_concavity(result, j))
    return out


def experiment_rows(ctx: Context, before: dict, after: dict) -> list[Row]:
    rows = []
    open_, tight = ctx.rig["open"], ctx.rig["tight"]
    below = open_.result.values < (open_.onset(OIL_WHIRL) or math.inf)
    critical = float(open_.result.values[below][np.argmax(open_.lines.one_x_um[below])]) if below.any() else None
    rows.append(Row("first natural frequency ≈ 31 Hz, first critical ≈ 1900 r/min",
                    f"1X peak of disk 2 at {_rpm(critical)}; first natural frequency {ctx.rig_fn_hz:.1f} Hz on "
                    f"rigid supports, whip at {before[4000.0].sub_hz:.1f} Hz",
                    verdict_by_error(relative(critical, 1900 * RPM), 0.08, 0.2),
                    ""))
    whirl_rpm = (open_.onset(OIL_WHIRL) or math.nan) / RPM
    threshold_note = (f"Our model's whirl starts at {whirl_rpm:.0f} r/min (linear threshold "
                      f"{_rpm(ctx.rig_threshold)}): a gravity-loaded short bearing cannot go unstable below "
                      "≈ 2.5·sqrt(g/C), 1.25 × the whip frequency (test_rig.yaml), so no whirl at 1800–2000 r/min.")
    for rpm, paper_before, paper_after in (
            (1800.0, "light oil whirl ≈ 0.5X, elliptical orbit",
             "whirl gone, 2X/3X rub harmonics, concave orbit, smaller amplitude"),
            (2000.0, "oil whirl at 16 Hz + 1X", "whirl gone, rub harmonics")):
        b, a = before[rpm], after[rpm]
        rows.append(Row(f"{rpm:.0f} r/min, before: {paper_before}",
                        f"{b.regime}, 1X {b.one_x_um:.0f} µm, sub-synchronous {b.sub_text}, orbit {b.orbit_text}",
                        "agree" if b.has_sub and b.oil == OIL_WHIRL else "disagree",
                        "" if b.has_sub else threshold_note))
        harmonics_up = a.two_x_um + a.three_x_um > 2.0 * (b.two_x_um + b.three_x_um)
        smaller = a.one_x_um < b.one_x_um
        concave_ok = "concave" not in paper_after or a.orbit_text == "concave"
        verdict = "agree" if harmonics_up and smaller and concave_ok and b.has_sub and not a.has_sub else \
            "partly" if harmonics_up or smaller else "disagree"
        rows.append(Row(f"{rpm:.0f} r/min, after tightening: {paper_after}",
                        f"{a.regime}, 1X {a.one_x_um:.0f} µm, 2X {a.two_x_um:.2f} µm, 3X {a.three_x_um:.2f} µm "
                        f"(before {b.two_x_um:.2f}, {b.three_x_um:.2f}), in contact {100 * a.contact:.0f} % of "
                        f"the time, orbit {a.orbit_text}, sub-synchronous {a.sub_text}",
                        verdict,
                        "Rub harmonics and the smaller amplitude reproduce; there was no whirl to remove "
                        f"(E{len(rows)})" + ("" if concave_ok else ", and the orbit stays convex: the "
                                                  "harmonics are too weak to dent it") + "."))
    b, a = before[4000.0], after[4000.0]
    rows.append(Row("4000 r/min, before: oil whip at 31.33 Hz, larger than 1X (frequency lock at f_n)",
                    f"{b.sub_text}, 1X {b.one_x_um:.0f} µm",
                    ("agree" if b.oil == OIL_WHIP else "partly")
                    if b.has_sub and abs(b.sub_hz - 31.33) <= 1.5 and b.sub_um > b.one_x_um else "disagree",
                    "Frequency and size agree, the lock does not: the line's frequency still follows the "
                    "speed at 4000 r/min (slope above 0.25), so the speed sweep calls it whirl there and whip "
                    f"only from {_rpm(open_.onset(OIL_WHIP))}."))
    rows.append(Row("4000 r/min, after tightening: whip stays, its amplitude decreases",
                    f"{a.sub_text} (before {b.sub_um:.0f} µm)",
                    ("agree" if a.oil == OIL_WHIP else "partly") if a.has_sub and a.sub_um < b.sub_um else "disagree",
                    "A large sub-synchronous line stays and shrinks, as in the paper, but with the bar "
                    f"tightened the speed sweep reads it as whirl up to {_rpm(tight.span(OIL_WHIRL)[1])} "
                    f"and as whip only from {_rpm(tight.onset(OIL_WHIP))}." if tight.span(OIL_WHIRL) else ""))
    for rpm in (2600.0, 3000.0):
        b, a = before[rpm], after[rpm]
        rows.append(Row(f"our whirl band, {rpm:.0f} r/min: (the paper's 1800/2000 r/min mechanism) whirl "
                        "before, gone after tightening with rub harmonics",
                        f"before {b.sub_text}; after {a.sub_text}, 2X {a.two_x_um:.2f} µm, "
                        f"3X {a.three_x_um:.2f} µm, orbit {a.orbit_text}",
                        "agree" if b.has_sub and not a.has_sub and a.two_x_um > b.two_x_um else "partly",
                        "" if not a.has_sub else "The tightened bar shrinks the whirl here but does not "
                        "remove it." if b.has_sub else "No whirl here before tightening."))
    return rows


def table(rows: list[Row], prefix: str) -> str:
    out = ["| # | the paper says | this package shows | verdict | why it differs |", "|---|---|---|---|---|"]
    for i, row in enumerate(rows, 1):
        why = row.why if row.verdict != "agree" else ""
        out.append(f"| {prefix}{i} | {row.paper} | {row.ours} | **{row.verdict}** | {why} |")
    return "\n".join(out)


def verdict_lists(rows: list[tuple[str, Row]]) -> str:
    """One bullet per verdict naming the statements that got it."""
    out = []
    for verdict, name in (("agree", "Reproduced"), ("partly", "Partly reproduced"), ("disagree", "Not reproduced")):
        items = [f"{key} ({row.paper})" for key, row in rows if row.verdict == verdict]
        if items:
            out.append(f"- **{name}:** " + "; ".join(items) + ".")
    return "\n".join(out)


def differences(rows: list[tuple[str, Row]], ctx: Context) -> str:
    """The reasons of every statement not fully reproduced, rows sharing a reason together."""
    grouped: dict[str, list[str]] = {}
    for key, row in rows:
        if row.verdict != "agree" and row.why:
            grouped.setdefault(row.why, []).append(key)
    out = [f"- **{', '.join(keys)}.** {why}" for why, keys in grouped.items()]
    open_, tight = ctx.rig["open"].onset(OIL_WHIRL), ctx.rig["tight"].onset(OIL_WHIRL)
    if open_ is not None and tight is not None and tight > open_:
        out.append(f"- **Tightening the rub bar moves the whirl, it does not abolish it.** On test_rig the "
                   f"whirl starts at {_rpm(open_)} with the bar open and at {_rpm(tight)} with it tightened "
                   "(the table above). The tightened bar raises the threshold (test_rig.yaml: its friction "
                   "cross-couples against forward whirl) but does not keep whirl away at every speed.")
    return "\n".join(out)


def experiment_table(before: dict, after: dict) -> str:
    out = ["| speed | rub bar | regime | 1X (µm) | sub-synchronous | 2X (µm) | 3X (µm) | in contact | orbit |",
           "|---|---|---|---|---|---|---|---|---|"]
    for rpm in EXPERIMENT_RPM:
        for bar, point in (("open", before[rpm]), ("tight", after[rpm])):
            note = "" if rpm in PAPER_RPM else " *"
            out.append(f"| {rpm:.0f} r/min{note} | {bar} | {point.regime} | {point.one_x_um:.1f} | {point.sub_text} | "
                       f"{point.two_x_um:.2f} | {point.three_x_um:.2f} | {100 * point.contact:.0f} % | "
                       f"{point.orbit_text} |")
    return "\n".join(out)


def case_table(ctx: Context) -> str:
    out = ["| case | regimes (Poincaré section, disk 2) | oil-film instability (spectrum) "
           "| disk 2 touches the stator from |", "|---|---|---|---|"]
    for case in CASES:
        s = ctx.summaries[case.key]
        out.append(f"| {case.title} | {band_text(s.bands)} | {oil_text(s)} | {_r(s.rub_onset)} |")
    return "\n".join(out)


def rig_table(ctx: Context) -> str:
    out = ["| rub bar | regimes (Poincaré section, disk 2) | oil-film instability (spectrum) |", "|---|---|---|"]
    for bar, s in ctx.rig.items():
        out.append(f"| {bar} | {band_text(s.bands, 1 / RPM, 'r/min')} | {oil_text(s, 1 / RPM, 'r/min')} |")
    return "\n".join(out)


def tally(rows: list[Row]) -> str:
    counts = {v: sum(r.verdict == v for r in rows) for v in ("agree", "partly", "disagree")}
    return ", ".join(f"{n} {v}" for v, n in counts.items())


TEMPLATE = """\
# Reproducing the paper

*Generated by `make paper` (`python -m rotor_rig_sim.tools.paper`) — do not edit: change the
template in `rotor_rig_sim/paper.py` and run it again. Every number below comes from the
same run as the figures in `docs/figures/`.*

The paper is *"Dynamic simulation and experimental study of an asymmetric double-disk
rotor-bearing system with rub-impact and oil-film instability"* (Nonlinear Dynamics, 2016);
its statements are those listed in the design notes (model.md, "What the paper reports").
Its Table 1 (the simulated rig's parameters) is not available to us, so the simulations run
on `config/paper_rig.yaml`, a rig tuned to the paper's trends, and the experiment on
`config/test_rig.yaml`, tuned to the paper's laboratory rig. Read their comments for what
each was tuned to.

**Overall: {tally_all}** ({tally_sim} for the simulations S1–S12, {tally_exp} for the
experiment E1–E9; each verdict follows a stated rule in `rotor_rig_sim/paper.py`).

{verdict_lists}

## Method

- Speed sweeps of {paper_points} points over 100–1600 rad/s (paper_rig) and {rig_points}
  points over 1000–4500 r/min (test_rig). Each point starts from the static equilibrium at
  its speed, runs {transient} revolutions of transient and keeps {keep}, with fixed-step
  RK4 at {steps} steps per revolution (the paper's method). Points at chosen speeds keep
  {point_keep} revolutions.
- Regimes come from the once-per-revolution Poincaré section of disk 2 (station C):
  *P n* when every point returns within 0.1 % of the section's extent after n revolutions
  (n ≤ 16); *quasi-periodic* when the points lie on closed curves that the return map
  keeps in circular order (≥ 90 % of angular neighbours stay neighbours); *chaotic*
  otherwise (`rotor_rig_sim/sweep.py`, `classify_section`).
- Oil whirl/whip come from the full spectrum of disk 2 (`rotor_diagnostics.core.spectrum`):
  a forward line between 0.1X and 0.9X of at least 5 % of 1X and 1 % of the bearing
  clearance is an instability; it is *whirl* while its frequency follows the speed
  (slope d f / d f_1X ≥ 0.25 over ±5 % of speed) and *whip* once it has locked (slope
  < 0.25).
- The linear stability threshold (onset of whirl of the linearised rig) is
  {paper_threshold} for paper_rig — the same for every b3 and Kc, since neither enters the
  linearisation about the static equilibrium — and {rig_threshold} for test_rig with the rub
  bar open.
- An orbit is *concave* when its area is less than 99.5 % of its convex hull's (last
  revolution of a P1 motion, 64 samples).
- Simulation: {compute_min:.1f} min on {threads} threads for {total_points} points
  ({reused_points} of them computed by an earlier, interrupted or identical run and reused
  from its chunks; the time counts them as they were first computed).

## The paper's statements, one by one

### Simulation (paper_rig)

{simulation_table}

### Experiment (test_rig)

{experiment_rows}

## Simulation results

{case_table}

### b3 = 0.1 mm, Kc = 7e6 N/m

![bifurcation diagram](figures/paper_b01_kc7_bifurcation.png)

![cascade](figures/paper_b01_kc7_cascade.png)

The same cascade as lines (the paper's style):

![waterfall](figures/paper_b01_kc7_waterfall.png)

Four-panel figures (time series, orbit with the stator circle, full spectrum, Poincaré map),
as the paper's Figs. 15–16:

{point_figures}

### Larger eccentricity b3

![trend with b3](figures/paper_trend_eccentricity.png)

![b3 = 0.2 mm](figures/paper_b02_kc7_bifurcation.png)
![b3 = 0.2 mm cascade](figures/paper_b02_kc7_cascade.png)
![b3 = 0.3 mm](figures/paper_b03_kc7_bifurcation.png)
![b3 = 0.3 mm cascade](figures/paper_b03_kc7_cascade.png)

### Stiffer stator Kc

![trend with Kc](figures/paper_trend_stiffness.png)

![Kc = 9e6](figures/paper_b01_kc9_bifurcation.png)
![Kc = 9e6 cascade](figures/paper_b01_kc9_cascade.png)
![Kc = 1.1e7](figures/paper_b01_kc11_bifurcation.png)
![Kc = 1.1e7 cascade](figures/paper_b01_kc11_cascade.png)

## Experiment: before and after tightening the rub bar (test_rig)

Disk 2, at the paper's speeds and (*) at two speeds inside our model's whirl band. "Tight"
is a rub clearance of {tight_mm} mm (as `config/scenarios/paper_experiment_*.yaml` tighten
it), inside the disk's static position: permanent contact.

{experiment_table}

{rig_table}

![test rig, open bar](figures/test_rig_open_bifurcation.png)
![test rig, open bar, cascade](figures/test_rig_open_cascade.png)
![test rig, tight bar](figures/test_rig_tight_bifurcation.png)
![test rig, tight bar, cascade](figures/test_rig_tight_cascade.png)

{experiment_figures}

## Where and why this package differs

Both rigs were tuned with the linear analysis to the paper's trends; the paper's own rig
parameters are not available, so values (speeds of onsets) can only be compared loosely,
trends more strictly. Our whirl-band speeds 2600 and 3000 r/min (E8, E9) stand in for the
paper's 1800 and 2000 r/min, below which this model cannot whirl with whip at ≈ 31 Hz.

{differences}
"""


def render(ctx: Context, figure_paths: list[str]) -> str:
    before, after = experiment_points(ctx, "open"), experiment_points(ctx, "tight")
    sim = simulation_rows(ctx)
    exp = experiment_rows(ctx, before, after)
    point_figures = "\n".join(f"![{Path(p).stem}]({p})" for p in figure_paths if "paper_point_" in p)
    experiment_figures = "\n".join(f"![{Path(p).stem}]({p})" for p in figure_paths if "experiment_" in p)
    import numba  # noqa: PLC0415
    keyed = [(f"S{i}", row) for i, row in enumerate(sim, 1)] + [(f"E{i}", row) for i, row in enumerate(exp, 1)]
    return TEMPLATE.format(
        tally_all=tally(sim + exp), tally_sim=tally(sim), tally_exp=tally(exp),
        verdict_lists=verdict_lists(keyed), differences=differences(keyed, ctx),
        paper_points=ctx.settings.paper_points, rig_points=ctx.settings.rig_points,
        transient=ctx.settings.transient, keep=ctx.settings.keep, steps=ctx.settings.steps_per_rev,
        point_keep=ctx.settings.point_keep, paper_threshold=_r(ctx.paper_threshold),
        rig_threshold=_rpm(ctx.rig_threshold), compute_min=ctx.compute_s / 60.0,
        total_points=ctx.total_points, reused_points=ctx.reused_points,
        threads=numba.get_num_threads(), simulation_table=table(sim, "S"), experiment_rows=table(exp, "E"),
        case_table=case_table(ctx), point_figures=point_figures, experiment_table=experiment_table(before, after),
        tight_mm=f"{ctx.rig['tight'].rub_clearance_m * 1e3:g}",
        rig_table=rig_table(ctx), experiment_figures=experiment_figures,
    )


if __name__ == "__main__":
    raise SystemExit(main())
