"""The fault matrix: simulated scenarios with ground truth, and the scores of a classifier on them.

A matrix file (`config/fault_matrix.yaml`) lists rigs and scenarios. Each scenario runs
offline through the same `RigSimulator` the `rig_sim` node drives and through a
`DiagnosticsPipeline` with the classifier under test; every assessment window is labelled
with the truth *from the simulator*, never from the classifier or its features.

**Truth of one window** (the W revolutions `[start_time_s, time_s]` the pipeline analysed):

- *rub*: the fraction of the window's samples in which a disk touches its stator
  (`RigState.rub_contact_fraction`, weighted by each block's overlap with the window) is at
  least `rub_min_fraction`.
- *sub-synchronous instability* (oil whirl or whip): the rig runs above its linear stability
  threshold (`rotor_rig_sim.core.linear.stability_threshold`, the same model linearised) **and**
  the noise-free journal motion — the simulator's state before probe noise is added — has a
  forward line in `subsync_band` (orders of the window's true mean speed) of at least
  `subsync_min_fraction` × the bearing clearance. The line is the largest bin of a plain
  Hann-windowed FFT of z = x + j·y at either journal (zero-padded 4×, amplitude as the
  radius of the forward circle).
- *whip or whirl*: the lock frequency `lock_hz` is the frequency at which this rig's whip
  locks (the first natural frequency on the oil film, measured from noise-free
  constant-speed runs; see the matrix file). An instability is **oil whip** when ½X has
  passed the lock, ½·f1x ≥ (1 + `lock_band`)·`lock_hz`, and **oil whirl** when
  ½·f1x ≤ (1 − `lock_band`)·`lock_hz`. In between the whirl turns into whip gradually (its
  ratio slides from ≈0.49X to below 0.47X); such *transition* windows are not scored.

**Scoring.** A window is scored unless it is a transition window, or its end lies within
`grace_revolutions` (shaft revolutions, counted from the keyphasor) of a change of the
window truth or of the start of the run (the rotor starts from its static equilibrium),
or the pipeline could not form an analysis window (no features: speed too low for W
revolutions in the buffer). Scores are multi-label per window over `CLASSES`: `normal`
(no fault), `oil_whirl`, `oil_whip`, `rub`; an `unknown` verdict with features is a miss.

- confusion matrix: truth condition string × reported condition string (scored windows);
- precision and recall per class and their macro averages;
- detection latency: for every onset of a fault in the truth (the end of the first window
  showing it), the time until the reported condition first includes it (0 when it already
  did); an onset never detected while the fault lasts counts as infinitely late;
- false alarms on healthy scenarios: episodes (maximal runs of scored windows) reporting a
  fault the truth does not have, per hour of healthy simulated time.

**What the monitor is told.** Each rig's `diagnostics` are DiagnosticsSettings overrides
(first natural frequency, rub stations …). With `tell_rub_clearance` the monitor also gets
the rub-bar gap of the start of each run, and the new gap whenever a step moves the bar:
the pipeline is then rebuilt and the last `buffer_s` of blocks fed to it again, as the
`diagnostics` node does on a live parameter change.

Runs are deterministic: each scenario's seed fixes the probe noise, the rest is
deterministic integration. Scenarios run in parallel processes (spawn-safe top-level
functions) and no ROS graph is involved.
"""

from __future__ import annotations

import copy
import importlib
import importlib.util
import json
import math
import multiprocessing
import os
import sys
import time
from collections import deque
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from rotor_diagnostics.core.pipeline import Assessment, DiagnosticsPipeline, DiagnosticsSettings
from rotor_rig_sim.core.config import ConfigError, RigConfig, load_config, read_yaml
from rotor_rig_sim.core.scenario import ScenarioError, ScenarioPlayer, resolve_path, scenario_from_dict
from rotor_diagnostics.core.stream import ProbeBlock
from rotor_rig_sim.core.simulator import LIMITS, LiveParameters, ParameterError, RigSimulator, validate_change

NORMAL = "normal"
WHIRL = "oil_whirl"
WHIP = "oil_whip"
RUB = "rub"
FAULTS: tuple[str, ...] = (WHIRL, WHIP, RUB)
CLASSES: tuple[str, ...] = (NORMAL, WHIRL, WHIP, RUB)
UNKNOWN = "unknown"
DEFAULT_MATRIX = "fault_matrix.yaml"

# Columns of the simulator's state: positions X_A..X_D, Y_A..Y_D in metres (rotor_rig_sim.core.model).
_JOURNALS = ((0, 4), (3, 7))
_TOP_KEYS = ("name", "description", "grace_revolutions", "block_samples", "rigs", "scenarios")
_RIG_KEYS = ("config", "lock_hz", "lock_band", "rub_min_fraction", "subsync_min_fraction",
             "subsync_band", "threshold_rpm", "diagnostics", "tell_rub_clearance")
_SCENARIO_KEYS = ("name", "description", "rig", "seed", "noise_um", "healthy", "start", "from_rest",
                  "scenario", "steps", "sweep", "end_s", "diagnostics")
_SWEEP_KEYS = ("parameter", "values", "first_at_s", "every_s")


class MatrixError(ConfigError):
    """A matrix file is missing, not YAML, or has an invalid entry; the message names it."""


class ClassifierSpecError(ValueError):
    """A `--classifier` specification cannot be loaded; the message says why."""


class ScenarioRunError(RuntimeError):
    """A scenario could not be run to its end (typically: the classifier under test raised)."""


# ================================================================== matrix description
@dataclass(frozen=True)
class TruthSettings:
    """How the truth of a window is read from the simulator (see the module docstring).

    Attributes:
        lock_hz: frequency at which the rig's oil whip locks (Hz).
        lock_band: relative half-width of the whirl-to-whip transition around the lock.
        rub_min_fraction: least fraction of a window's samples in contact that is rub.
        subsync_min_fraction: least forward sub-synchronous journal radius, ratio to the
            bearing clearance, that is an instability.
        subsync_band: (low, high) orders of running speed searched for that line.
        threshold_rpm: linear stability threshold; None = compute it from the rig model.
    """

    lock_hz: float
    lock_band: float = 0.04
    rub_min_fraction: float = 0.01
    subsync_min_fraction: float = 0.02
    subsync_band: tuple[float, float] = (0.15, 0.85)
    threshold_rpm: float | None = None


@dataclass(frozen=True)
class MatrixRig:
    """One rig of the matrix: its configuration, truth settings and diagnostics settings."""

    name: str
    config_path: str
    truth: TruthSettings
    diagnostics: Mapping[str, Any] = field(default_factory=dict)
    #: the monitor is told the rub-bar gap: at the start of each run, and again (pipeline
    #: rebuilt, recent blocks replayed, as the node does on a live parameter change)
    #: whenever a step moves the bar
    tell_rub_clearance: bool = False


@dataclass(frozen=True)
class MatrixScenario:
    """One run of the matrix (after `noise_um` lists were expanded).

    Attributes:
        start: live parameters at t = 0 (the rotor starts at static equilibrium at
            `start.speed_rpm`, or from rest when `from_rest`).
        steps: timed live changes, as in a scenario file.
        healthy: counted for false alarms per hour (its truth must stay normal).
    """

    name: str
    rig: str
    seed: int
    noise_um: float
    end_s: float
    start: Mapping[str, float]
    steps: tuple[tuple[float, Mapping[str, float]], ...]
    healthy: bool = False
    from_rest: bool = False
    description: str = ""
    diagnostics: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class FaultMatrix:
    name: str
    rigs: Mapping[str, MatrixRig]
    scenarios: tuple[MatrixScenario, ...]
    grace_revolutions: float = 64.0
    block_samples: int = 200
    description: str = ""
    path: str = ""

    def select(self, names: Sequence[str]) -> FaultMatrix:
        """The matrix restricted to scenarios named in `names` (exact name, or the name
        before its `@noise` suffix, or a shell-style pattern such as `tr_whirl*`).

        Raises:
            MatrixError: a name matches no scenario.
        """
        from fnmatch import fnmatchcase  # noqa: PLC0415

        chosen: list[MatrixScenario] = []
        for name in names:
            hits = [s for s in self.scenarios
                    if s.name == name or s.name.split("@")[0] == name or fnmatchcase(s.name, name)]
            if not hits:
                known = ", ".join(sorted({s.name.split("@")[0] for s in self.scenarios}))
                raise MatrixError(f"no scenario named {name!r} in {self.path or self.name} (known: {known})")
            chosen += [h for h in hits if h not in chosen]
        return replace(self, scenarios=tuple(chosen))

    @property
    def healthy_s(self) -> float:
        return sum(s.end_s for s in self.scenarios if s.healthy)

    @property
    def total_s(self) -> float:
        return sum(s.end_s for s in self.scenarios)


def _where(path: str, what: str) -> str:
    return f"{path}: {what}" if path else what


def _mapping(value: Any, where: str, keys: Sequence[str]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise MatrixError(f"{where}: expected a mapping, got {value!r}")
    unknown = sorted(set(value) - set(keys), key=str)
    if unknown:
        raise MatrixError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(keys)})")
    return value


def _float(value: Any, where: str, low: float = -math.inf, high: float = math.inf) -> float:
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MatrixError(f"{where}: expected a finite number, got {value!r}")
    if not low <= value <= high:
        raise MatrixError(f"{where} = {value:g} is outside [{low:g}, {high:g}]")
    return float(value)


def _live(values: Any, where: str) -> dict[str, float]:
    """Validated live parameter values (the simulator's own limits)."""
    if not isinstance(values, dict):
        raise MatrixError(f"{where}: expected a mapping of live parameters, got {values!r}")
    base = LiveParameters(**{n: lim.low for n, lim in LIMITS.items()})
    out: dict[str, float] = {}
    for name, value in values.items():
        try:
            checked = validate_change(base, {name: _float(value, f"{where}.{name}")})
        except ParameterError as error:
            raise MatrixError(f"{where}.{name}: {error}") from None
        out[str(name)] = float(getattr(checked, name))
    return out


def _diagnostics(values: Any, where: str) -> dict[str, Any]:
    """DiagnosticsSettings overrides, checked by building the settings once."""
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise MatrixError(f"{where}: expected a mapping of DiagnosticsSettings fields, got {values!r}")
    try:
        diagnostics_settings(values).validate()
    except (TypeError, ValueError) as error:
        raise MatrixError(f"{where}: {error}") from None
    return dict(values)


def diagnostics_settings(*overrides: Mapping[str, Any]) -> DiagnosticsSettings:
    """DiagnosticsSettings from field overrides (later ones win; `rules` is a mapping of
    RuleThresholds fields; lists become tuples).

    Raises:
        TypeError: an unknown field.
    """
    from rotor_diagnostics.core.classifier import RuleThresholds  # noqa: PLC0415 (settings type only)

    merged: dict[str, Any] = {}
    rules: dict[str, Any] = {}
    for o in overrides:
        for key, value in o.items():
            if key == "rules":
                if not isinstance(value, dict):
                    raise TypeError(f"rules must be a mapping of RuleThresholds fields, got {value!r}")
                rules.update(value)
            else:
                merged[key] = value
    known = {f.name for f in fields(DiagnosticsSettings)}
    for key in merged:
        if key not in known:
            raise TypeError(f"unknown DiagnosticsSettings field {key!r}")
    tuple_it = {k: tuple(v) if isinstance(v, list) else v for k, v in merged.items()}
    rule_known = {f.name for f in fields(RuleThresholds)}
    for key in rules:
        if key not in rule_known:
            raise TypeError(f"unknown RuleThresholds field {key!r}")
    if rules:
        tuple_it["rules"] = RuleThresholds(**{k: tuple(v) if isinstance(v, list) else v
                                              for k, v in rules.items()})
    return DiagnosticsSettings(**tuple_it)


def _rig(name: str, data: Any, where: str) -> MatrixRig:
    data = _mapping(data, where, _RIG_KEYS)
    if "config" not in data or "lock_hz" not in data:
        raise MatrixError(f"{where}: needs config and lock_hz")
    band = data.get("subsync_band", (0.15, 0.85))
    if not isinstance(band, (list, tuple)) or len(band) != 2:
        raise MatrixError(f"{where}.subsync_band: expected [low, high] orders, got {band!r}")
    low, high = (_float(b, f"{where}.subsync_band", 0.01, 0.99) for b in band)
    if low >= high:
        raise MatrixError(f"{where}.subsync_band: low {low:g} is not below high {high:g}")
    threshold = data.get("threshold_rpm")
    truth = TruthSettings(
        lock_hz=_float(data["lock_hz"], f"{where}.lock_hz", 0.1, 1e4),
        lock_band=_float(data.get("lock_band", 0.04), f"{where}.lock_band", 0.0, 0.5),
        rub_min_fraction=_float(data.get("rub_min_fraction", 0.01), f"{where}.rub_min_fraction", 0.0, 1.0),
        subsync_min_fraction=_float(data.get("subsync_min_fraction", 0.02),
                                    f"{where}.subsync_min_fraction", 0.0, 10.0),
        subsync_band=(low, high),
        threshold_rpm=None if threshold is None else _float(threshold, f"{where}.threshold_rpm", 0.0, 1e5))
    tell = data.get("tell_rub_clearance", False)
    if not isinstance(tell, bool):
        raise MatrixError(f"{where}.tell_rub_clearance: expected true or false, got {tell!r}")
    return MatrixRig(name, str(data["config"]), truth, _diagnostics(data.get("diagnostics"),
                                                                     f"{where}.diagnostics"), tell)


def _steps(data: dict[str, Any], where: str, base_dir: Path | None) -> tuple[list[tuple[float, dict]], float | None]:
    """Steps and end_s of a scenario entry: a shipped scenario file, own steps, a sweep."""
    steps: list[tuple[float, dict[str, float]]] = []
    end_s = None
    if data.get("scenario") is not None:
        from rotor_rig_sim.core.scenario import load_scenario  # noqa: PLC0415

        ref = str(data["scenario"])
        if base_dir is not None and (base_dir / ref).is_file():
            ref = str(base_dir / ref)
        try:
            shipped = load_scenario(ref)
        except ScenarioError as error:
            raise MatrixError(f"{where}.scenario: {error}") from None
        steps += [(s.at_s, dict(s.changes)) for s in shipped.steps]
        end_s = shipped.end_s
    if data.get("steps") is not None:
        try:
            own = scenario_from_dict({"name": "steps", "steps": data["steps"]})
        except ScenarioError as error:
            raise MatrixError(f"{where}.{error}") from None
        steps += [(s.at_s, dict(s.changes)) for s in own.steps]
    if data.get("sweep") is not None:
        sweep = _mapping(data["sweep"], f"{where}.sweep", _SWEEP_KEYS)
        for key in _SWEEP_KEYS:
            if key not in sweep:
                raise MatrixError(f"{where}.sweep.{key}: missing")
        parameter = str(sweep["parameter"])
        values = sweep["values"]
        if not isinstance(values, list) or not values:
            raise MatrixError(f"{where}.sweep.values: expected a non-empty list, got {values!r}")
        first = _float(sweep["first_at_s"], f"{where}.sweep.first_at_s", 0.0, 1e6)
        every = _float(sweep["every_s"], f"{where}.sweep.every_s", 0.01, 1e6)
        for i, value in enumerate(values):
            steps.append((first + i * every, _live({parameter: value}, f"{where}.sweep.values[{i}]")))
    merged: dict[float, dict[str, float]] = {}
    for at_s, changes in sorted(steps, key=lambda s: s[0]):
        merged.setdefault(round(at_s, 9), {}).update(changes)
    return sorted(merged.items()), end_s


def _scenarios(data: Any, index: int, rigs: Mapping[str, MatrixRig], base_dir: Path | None) -> list[MatrixScenario]:
    where = f"scenarios[{index}]"
    data = _mapping(data, where, _SCENARIO_KEYS)
    for key in ("name", "rig", "seed"):
        if key not in data:
            raise MatrixError(f"{where}.{key}: missing")
    name = str(data["name"])
    where = f"scenarios[{index}] ({name})"
    if data["rig"] not in rigs:
        raise MatrixError(f"{where}.rig: {data['rig']!r} is not one of the rigs ({', '.join(rigs)})")
    seed = data["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise MatrixError(f"{where}.seed: expected a non-negative integer, got {seed!r}")
    start = _live(data.get("start", {}), f"{where}.start")
    steps, shipped_end = _steps(data, where, base_dir)
    if not steps and "speed_rpm" not in start:
        raise MatrixError(f"{where}: give start.speed_rpm or steps (nothing would turn)")
    end_s = data.get("end_s", shipped_end)
    if end_s is None:
        raise MatrixError(f"{where}.end_s: missing")
    end_s = _float(end_s, f"{where}.end_s", 1.0, 1e6)
    if steps and steps[-1][0] > end_s:
        raise MatrixError(f"{where}.end_s = {end_s:g} s is before its last step at {steps[-1][0]:g} s")
    noise = data.get("noise_um")
    noises = noise if isinstance(noise, list) else [noise]
    for flag in ("healthy", "from_rest"):
        if not isinstance(data.get(flag, False), bool):
            raise MatrixError(f"{where}.{flag}: expected true or false, got {data[flag]!r}")
    diagnostics = _diagnostics(data.get("diagnostics"), f"{where}.diagnostics")
    out = []
    for k, level in enumerate(noises):
        if level is None:
            level_um = None
        else:
            level_um = _live({"probe_noise_um": level}, f"{where}.noise_um")["probe_noise_um"]
        suffix = f"@{level_um:g}um" if isinstance(noise, list) and level_um is not None else ""
        out.append(MatrixScenario(
            name=name + suffix, rig=str(data["rig"]), seed=seed + 1000 * k,
            noise_um=math.nan if level_um is None else level_um, end_s=end_s,
            start=start, steps=tuple((t, dict(c)) for t, c in steps),
            healthy=bool(data.get("healthy", False)), from_rest=bool(data.get("from_rest", False)),
            description=" ".join(str(data.get("description", "")).split()), diagnostics=diagnostics))
    return out


def load_matrix(path: str | os.PathLike[str] = DEFAULT_MATRIX) -> FaultMatrix:
    """Load and validate a matrix file (a path, or a name in the package's config folder).

    Raises:
        MatrixError: missing file, bad YAML, or an invalid entry (named in the message).
    """
    try:
        file = resolve_path(str(path), "", "fault matrix")
    except ConfigError as error:
        raise MatrixError(str(error)) from None
    data = read_yaml(file, MatrixError)
    try:
        return matrix_from_dict(data, str(file), file.parent)
    except MatrixError as error:
        raise MatrixError(f"{file}: {error}") from None


def matrix_from_dict(data: Any, path: str = "", base_dir: Path | None = None) -> FaultMatrix:
    """Build and validate a FaultMatrix from parsed YAML (see `load_matrix`)."""
    data = _mapping(data, "matrix", _TOP_KEYS)
    rigs_data = data.get("rigs")
    if not isinstance(rigs_data, dict) or not rigs_data:
        raise MatrixError("rigs: expected a mapping of rig names to rig entries")
    rigs = {str(n): _rig(str(n), r, f"rigs.{n}") for n, r in rigs_data.items()}
    raw = data.get("scenarios")
    if not isinstance(raw, list) or not raw:
        raise MatrixError("scenarios: expected a non-empty list")
    scenarios: list[MatrixScenario] = []
    for i, entry in enumerate(raw):
        scenarios += _scenarios(entry, i, rigs, base_dir)
    names = [s.name for s in scenarios]
    doubles = sorted({n for n in names if names.count(n) > 1})
    if doubles:
        raise MatrixError(f"scenario names must be unique: {', '.join(doubles)}")
    grace = _float(data.get("grace_revolutions", 64), "grace_revolutions", 0.0, 1e5)
    block = data.get("block_samples", 200)
    if isinstance(block, bool) or not isinstance(block, int) or not 10 <= block <= 100_000:
        raise MatrixError(f"block_samples: expected an integer in [10, 100000], got {block!r}")
    return FaultMatrix(name=str(data.get("name", Path(path).stem or "matrix")), rigs=rigs,
                       scenarios=tuple(scenarios), grace_revolutions=grace, block_samples=block,
                       description=" ".join(str(data.get("description", "")).split()), path=path)


# ================================================================== classifier loading
def load_classifier_spec(spec: str | None) -> Any:
    """The classifier object named by `spec`, not yet instantiated.

    `spec` is `package.module:name` (importable) or `path/to/file.py:name`; None is the
    package's rules. The object is a `classify(features, context)` function, a class with
    `update(features)`, or such an instance (see `rotor_diagnostics.core.classifier`).

    Raises:
        ClassifierSpecError: malformed spec, module or file not found, name missing, or
            the object is none of the accepted shapes.
    """
    if spec is None:
        return None
    where, sep, attr = spec.rpartition(":")
    if not sep or not where or not attr:
        raise ClassifierSpecError(f"classifier {spec!r}: expected 'module:name' or 'file.py:name'")
    if where.endswith(".py") or os.sep in where or "/" in where:
        file = Path(where).expanduser()
        if not file.is_file():
            raise ClassifierSpecError(f"classifier {spec!r}: no file {str(file)!r}")
        module_name = f"_user_classifier_{abs(hash(str(file.resolve())))}"
        module = sys.modules.get(module_name)
        if module is None:
            loader_spec = importlib.util.spec_from_file_location(module_name, file)
            if loader_spec is None or loader_spec.loader is None:
                raise ClassifierSpecError(f"classifier {spec!r}: {file} is not a Python file")
            module = importlib.util.module_from_spec(loader_spec)
            sys.modules[module_name] = module
            try:
                loader_spec.loader.exec_module(module)
            except Exception as error:  # noqa: BLE001 (user code: report any failure in one line)
                del sys.modules[module_name]
                raise ClassifierSpecError(f"classifier {spec!r}: importing {file} failed: "
                                          f"{type(error).__name__}: {error}") from error
    else:
        try:
            module = importlib.import_module(where)
        except Exception as error:  # noqa: BLE001
            raise ClassifierSpecError(f"classifier {spec!r}: cannot import {where!r}: "
                                      f"{type(error).__name__}: {error}") from error
    if not hasattr(module, attr):
        raise ClassifierSpecError(f"classifier {spec!r}: {where!r} has no {attr!r}")
    obj = getattr(module, attr)
    if not callable(obj) and not callable(getattr(obj, "update", None)):
        raise ClassifierSpecError(f"classifier {spec!r}: {attr!r} is neither a classify(features, "
                                  "context) function nor a class or object with update(features)")
    if isinstance(obj, type) and not callable(getattr(obj, "update", None)):
        raise ClassifierSpecError(f"classifier {spec!r}: class {attr!r} has no update(features) method")
    return obj


def _fresh(obj: Any) -> Any:
    """A classifier with no state from an earlier scenario (instances are copied)."""
    if obj is None or isinstance(obj, type) or not callable(getattr(obj, "update", None)):
        return obj
    return copy.deepcopy(obj)


# ================================================================== truth
@dataclass(frozen=True)
class WindowTruth:
    """The simulator's truth over one analysis window."""

    labels: tuple[str, ...]          # present faults, in FAULTS order
    transition: bool                 # whirl/whip type not defined (½X near the lock)
    speed_rpm: float
    contact_fraction: float
    subsync_hz: float
    subsync_ratio: float             # line radius / bearing clearance

    @property
    def condition(self) -> str:
        return "+".join(self.labels) or NORMAL


def forward_subsync_line(t: np.ndarray, z: np.ndarray, speed_hz: float,
                         band: tuple[float, float]) -> tuple[float, float]:
    """Frequency (Hz) and radius of the largest forward line of z(t) = x + j·y in `band` orders.

    Plain Hann-windowed FFT, zero-padded 4×, mean removed; a forward circle of radius r at
    a bin frequency reads r. Returns (nan, 0) when there are too few samples.
    """
    n = z.shape[0]
    if n < 16 or speed_hz <= 0.0:
        return math.nan, 0.0
    dt = (t[-1] - t[0]) / (n - 1)
    w = np.hanning(n)
    spectrum = np.fft.fft((z - z.mean()) * w, 4 * n) / w.sum()
    freq = np.fft.fftfreq(4 * n, dt)
    inside = (freq >= band[0] * speed_hz) & (freq <= band[1] * speed_hz)
    if not inside.any():
        return math.nan, 0.0
    amp = np.where(inside, np.abs(spectrum), 0.0)
    k = int(np.argmax(amp))
    return float(freq[k]), float(amp[k])


class TruthTracker:
    """Keeps the recent noise-free motion and rig states; labels analysis windows.

    Args:
        truth: the rig's truth settings.
        clearance_m: bearing radial clearance C.
        threshold_rpm: linear stability threshold of the rig.
        keep_s: how much history to keep (at least the longest analysis window).
    """

    def __init__(self, truth: TruthSettings, clearance_m: float, threshold_rpm: float, keep_s: float):
        self.truth = truth
        self.clearance_m = clearance_m
        self.threshold_rpm = threshold_rpm
        self.keep_s = keep_s
        self._blocks: deque[tuple[np.ndarray, np.ndarray, float, float]] = deque()

    def add(self, time_s: np.ndarray, positions_m: np.ndarray, speed_rpm: float,
            contact_fraction: float) -> None:
        """One block: sample times, noise-free positions (N×8), true speed, contact fraction."""
        self._blocks.append((time_s, positions_m, speed_rpm, contact_fraction))
        while self._blocks and self._blocks[0][0][-1] < time_s[-1] - self.keep_s:
            self._blocks.popleft()

    def label(self, start_s: float, end_s: float) -> WindowTruth:
        """Truth of the window [start_s, end_s] (see the module docstring)."""
        tr = self.truth
        parts_t, parts_p, weights, speeds, contacts = [], [], [], [], []
        for times, pos, speed, contact in self._blocks:
            inside = (times >= start_s) & (times <= end_s)
            m = int(inside.sum())
            if m:
                parts_t.append(times[inside])
                parts_p.append(pos[inside])
                weights.append(m)
                speeds.append(speed)
                contacts.append(contact)
        if not weights:
            return WindowTruth((), False, math.nan, 0.0, math.nan, 0.0)
        wsum = float(sum(weights))
        speed_rpm = float(np.dot(weights, speeds) / wsum)
        contact = float(np.dot(weights, contacts) / wsum)
        t = np.concatenate(parts_t)
        pos = np.vstack(parts_p)
        f_line, radius = math.nan, 0.0
        for ix, iy in _JOURNALS:
            f, r = forward_subsync_line(t, pos[:, ix] + 1j * pos[:, iy], speed_rpm / 60.0, tr.subsync_band)
            if r > radius:
                f_line, radius = f, r
        ratio = radius / self.clearance_m
        labels: list[str] = []
        transition = False
        if speed_rpm > self.threshold_rpm and ratio >= tr.subsync_min_fraction:
            half_x = 0.5 * speed_rpm / 60.0
            if half_x >= (1.0 + tr.lock_band) * tr.lock_hz:
                labels.append(WHIP)
            elif half_x <= (1.0 - tr.lock_band) * tr.lock_hz:
                labels.append(WHIRL)
            else:
                transition = True
        if contact >= tr.rub_min_fraction and contact > 0.0:
            labels.append(RUB)
        labels.sort(key=FAULTS.index)
        return WindowTruth(tuple(labels), transition, speed_rpm, contact, f_line, ratio)


_THRESHOLDS: dict[str, float] = {}


def linear_threshold_rpm(config: RigConfig, config_key: str) -> float:
    """Linear stability threshold of a rig in r/min (cached per process); inf if stable
    up to 8× its first rigid-support frequency."""
    if config_key not in _THRESHOLDS:
        from rotor_rig_sim.core.linear import rigid_support_frequencies_hz, stability_threshold  # noqa: PLC0415

        top = 8.0 * 2.0 * math.pi * float(rigid_support_frequencies_hz(config)[0])
        found = stability_threshold(config, top)
        _THRESHOLDS[config_key] = math.inf if found is None else found.speed_rpm
    return _THRESHOLDS[config_key]


# ================================================================== running
@dataclass(frozen=True)
class WindowRecord:
    """One assessment: what the pipeline reported and what the simulator says was true."""

    time_s: float                   # when the assessment was made (stream time)
    revolutions: float              # shaft revolutions since the start of the run
    reported: str                   # condition string (or `unknown`)
    has_features: bool
    truth: str
    transition: bool
    speed_rpm: float
    contact_fraction: float
    subsync_hz: float
    subsync_ratio: float
    evidence: str = ""
    window_start_s: float = math.nan   # the analysed window whose truth this is
    window_end_s: float = math.nan

    @property
    def reported_labels(self) -> frozenset[str]:
        return frozenset(c for c in self.reported.split("+") if c in FAULTS)

    @property
    def truth_labels(self) -> frozenset[str]:
        return frozenset(c for c in self.truth.split("+") if c in FAULTS)


@dataclass(frozen=True)
class ScenarioRun:
    """All windows of one scenario, with how long it took."""

    name: str
    rig: str
    healthy: bool
    duration_s: float
    noise_um: float
    windows: tuple[WindowRecord, ...]
    wall_s: float
    threshold_rpm: float
    description: str = ""


def _evidence(assessment: Assessment) -> str:
    """A compact line of the classifier's evidence (its findings' messages)."""
    parts = [f.message for f in assessment.verdict.findings]
    if assessment.verdict.unknown_reason:
        parts.append(assessment.verdict.unknown_reason)
    return " | ".join(parts)[:400]


def run_scenario(matrix: FaultMatrix, scenario: MatrixScenario, classifier: Any = None) -> ScenarioRun:
    """Run one scenario through the simulator and a fresh pipeline; label every window.

    Args:
        matrix: for the rig entry and the block size.
        scenario: the scenario.
        classifier: a loaded classifier object (`load_classifier_spec`), or None for the rules.
    """
    began = time.perf_counter()
    rig = matrix.rigs[scenario.rig]
    config = load_config(rig.config_path)
    settings = diagnostics_settings(rig.diagnostics, scenario.diagnostics)
    threshold = rig.truth.threshold_rpm if rig.truth.threshold_rpm is not None \
        else linear_threshold_rpm(config, rig.config_path)
    params = LiveParameters.from_config(config)
    start = dict(scenario.start)
    if not math.isnan(scenario.noise_um):
        start["probe_noise_um"] = scenario.noise_um
    params = validate_change(params, start)
    if rig.tell_rub_clearance and "rub_clearance_um" not in scenario.diagnostics:
        # The operator configures the gap they set at the start of the run.
        settings = replace(settings, rub_clearance_um=params.rub_clearance * 1e6)
    sim = RigSimulator(config, params, seed=scenario.seed)
    if scenario.from_rest:
        sim.reset(at_speed=False)
    pipeline = DiagnosticsPipeline(settings, classifier=_fresh(classifier))
    tracker = TruthTracker(rig.truth, config.bearing.clearance_m, threshold, settings.buffer_s + 1.0)
    player = ScenarioPlayer(scenario_from_dict({
        "name": scenario.name,
        "steps": [{"at_s": t, "set": dict(c)} for t, c in scenario.steps] or
                 [{"at_s": 0.0, "set": {"speed_rpm": params.speed_rpm}}]}))
    n = matrix.block_samples
    revolutions = 0.0
    windows: list[WindowRecord] = []
    recent: deque[ProbeBlock] = deque()
    tell = rig.tell_rub_clearance and "rub_clearance_um" not in scenario.diagnostics
    while sim.time_s < scenario.end_s - 1e-9:
        for step in player.due(sim.time_s):
            sim.set_parameters(**step.changes)
            if tell and "rub_clearance" in step.changes:
                # The operator tells the monitor the new gap, as `ros2 param set` does on the
                # node: a new pipeline and classifier, the last buffer_s of blocks replayed.
                settings = replace(settings, rub_clearance_um=step.changes["rub_clearance"] * 1e6)
                pipeline = DiagnosticsPipeline(settings, classifier=_fresh(classifier))
                for old in recent:
                    pipeline.process(old)
        block, state = sim.advance(n)
        recent.append(block)
        while recent and recent[0].time_s[-1] < block.time_s[-1] - settings.buffer_s:
            recent.popleft()
        tracker.add(block.time_s, sim.last_positions_m, state.speed_rpm, state.rub_contact_fraction)
        revolutions += float(block.keyphasor.sum())
        assessment = pipeline.process(block)
        if assessment is None:
            continue
        feats = assessment.features
        if feats is not None:
            span = (feats.start_time_s, feats.time_s)
        else:
            span = (assessment.time_s - 1.0, assessment.time_s)
        truth = tracker.label(*span)
        wrong = feats is not None and (assessment.condition != truth.condition)
        windows.append(WindowRecord(
            time_s=float(assessment.time_s), revolutions=revolutions, reported=assessment.condition,
            has_features=feats is not None, truth=truth.condition, transition=truth.transition,
            speed_rpm=truth.speed_rpm, contact_fraction=truth.contact_fraction,
            subsync_hz=truth.subsync_hz, subsync_ratio=truth.subsync_ratio,
            evidence=_evidence(assessment) if wrong else "", window_start_s=float(span[0]),
            window_end_s=float(span[1])))
    return ScenarioRun(scenario.name, scenario.rig, scenario.healthy, scenario.end_s, scenario.noise_um,
                       tuple(windows), time.perf_counter() - began, threshold, scenario.description)


def _run_guarded(matrix: FaultMatrix, scenario: MatrixScenario, classifier: Any, spec: str | None) -> ScenarioRun:
    try:
        return run_scenario(matrix, scenario, classifier)
    except Exception as error:  # noqa: BLE001 (user classifiers: name the scenario, keep one line)
        raise ScenarioRunError(f"scenario {scenario.name} with classifier {spec or 'rules (default)'} "
                               f"failed: {type(error).__name__}: {error}") from None


def _run_job(job: tuple[FaultMatrix, MatrixScenario, str | None]) -> ScenarioRun:
    """Process-pool entry point (top level, so it works with the spawn start method)."""
    matrix, scenario, spec = job
    return _run_guarded(matrix, scenario, load_classifier_spec(spec), spec)


def run_matrix(matrix: FaultMatrix, classifier: str | None = None, jobs: int | None = None,
               progress: Callable[[str], None] | None = None) -> EvaluationResult:
    """Run every scenario of `matrix` and score the classifier named by `classifier`.

    Args:
        matrix: the (possibly `select`-ed) matrix.
        classifier: `module:name` or `file.py:name`; None = the package's rules.
        jobs: worker processes (default: the CPU count); 1 runs in this process.
        progress: called with one line per finished scenario.

    Raises:
        ClassifierSpecError: the classifier cannot be loaded (checked before any run).
        ScenarioRunError: a scenario failed (the classifier raised or returned no Verdict).
    """
    loaded = load_classifier_spec(classifier)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(matrix.scenarios)))
    began = time.perf_counter()
    # Longest first, so the last scenario to start is a short one.
    order = sorted(matrix.scenarios, key=lambda s: -s.end_s)
    runs: dict[str, ScenarioRun] = {}
    total = len(order)

    def report(run: ScenarioRun) -> None:
        if progress is not None:
            progress(f"[{len(runs)}/{total}] {run.name}: {run.duration_s:g} s sim in {run.wall_s:.1f} s "
                     f"({time.perf_counter() - began:.0f} s elapsed)")

    if jobs == 1:
        for scenario in order:
            run = _run_guarded(matrix, scenario, loaded, classifier)
            runs[run.name] = run
            report(run)
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            futures = [pool.submit(_run_job, (matrix, s, classifier)) for s in order]
            try:
                for future in as_completed(futures):
                    run = future.result()
                    runs[run.name] = run
                    report(run)
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
    ordered = [runs[s.name] for s in matrix.scenarios]
    return score(ordered, matrix.grace_revolutions, classifier=classifier or "rules (default)",
                 matrix_name=matrix.name, wall_s=time.perf_counter() - began, jobs=jobs)


# ================================================================== scoring
@dataclass(frozen=True)
class Targets:
    """What the package's classifier must reach on its shipped matrix."""

    macro_recall: float = 0.95
    macro_precision: float = 0.95
    median_latency_s: float = 2.0
    false_alarms: int = 0
    healthy_min_s: float = 1800.0


@dataclass(frozen=True)
class Onset:
    scenario: str
    condition: str
    onset_s: float
    latency_s: float            # inf when never detected while the fault lasted


@dataclass(frozen=True)
class FalseAlarm:
    scenario: str
    start_s: float
    end_s: float
    reported: str
    truth: str


def _scored_mask(windows: Sequence[WindowRecord], grace_revolutions: float) -> list[bool]:
    """Which windows are scored: features present, not a transition, not within the grace
    period of a truth change or of the run's start."""
    changes = [0.0]   # the run's start (revolution 0)
    previous = None
    for w in windows:
        if not w.has_features:
            continue
        key = (w.truth, w.transition)
        if previous is not None and key != previous:
            changes.append(w.revolutions)
        previous = key
    mask = []
    for w in windows:
        near = any(abs(w.revolutions - c) < grace_revolutions for c in changes)
        mask.append(w.has_features and not w.transition and not near)
    return mask


def _onsets(run: ScenarioRun, grace_revolutions: float) -> list[Onset]:
    """Every onset of a fault in the truth of a run, with its detection latency."""
    windows = [w for w in run.windows if w.has_features]
    out = []
    for cond in FAULTS:
        i = 0
        while i < len(windows):
            w = windows[i]
            before = windows[i - 1].truth_labels if i > 0 else frozenset()
            if cond in w.truth_labels and cond not in before and not w.transition:
                end = i
                while end + 1 < len(windows) and (cond in windows[end + 1].truth_labels
                                                  or windows[end + 1].transition):
                    end += 1
                # detection may come up to the grace period after the fault ended
                limit = windows[end].revolutions + grace_revolutions
                latency = math.inf
                for j in range(i, len(windows)):
                    if windows[j].revolutions > limit:
                        break
                    if cond in windows[j].reported_labels:
                        latency = max(0.0, windows[j].time_s - w.time_s)
                        break
                out.append(Onset(run.name, cond, w.time_s, latency))
                i = end + 1
            else:
                i += 1
    return out


def _false_alarms(run: ScenarioRun, mask: Sequence[bool]) -> list[FalseAlarm]:
    """Episodes of scored windows reporting a fault the truth does not have."""
    out: list[FalseAlarm] = []
    current: FalseAlarm | None = None
    for w, scored in zip(run.windows, mask):
        if not scored:
            continue
        extra = w.reported_labels - w.truth_labels
        if extra:
            if current is None:
                current = FalseAlarm(run.name, w.time_s, w.time_s, w.reported, w.truth)
            else:
                current = replace(current, end_s=w.time_s)
        elif current is not None:
            out.append(current)
            current = None
    if current is not None:
        out.append(current)
    return out


def _percentile(values: Sequence[float], q: float) -> float:
    """Nearest-rank percentile (inf values allowed); nan for no values."""
    if not values:
        return math.nan
    ordered = sorted(values)
    rank = max(1, math.ceil(q / 100.0 * len(ordered)))
    return ordered[rank - 1]


def _median(values: Sequence[float]) -> float:
    if not values:
        return math.nan
    ordered = sorted(values)
    n = len(ordered)
    if n % 2:
        return ordered[n // 2]
    lo, hi = ordered[n // 2 - 1], ordered[n // 2]
    return hi if math.isinf(hi) else 0.5 * (lo + hi)


def score(runs: Sequence[ScenarioRun], grace_revolutions: float, classifier: str = "",
          matrix_name: str = "", wall_s: float = 0.0, jobs: int = 1,
          targets: Targets | None = None) -> EvaluationResult:
    """Score runs (see the module docstring for every definition)."""
    confusion: dict[str, dict[str, int]] = {}
    counts = {c: {"tp": 0, "fp": 0, "fn": 0} for c in CLASSES}
    onsets: list[Onset] = []
    alarms: list[FalseAlarm] = []
    healthy_alarms: list[FalseAlarm] = []
    summaries = []
    healthy_s = 0.0
    for run in runs:
        mask = _scored_mask(run.windows, grace_revolutions)
        scored = 0
        wrong = 0
        for w, ok in zip(run.windows, mask):
            if not ok:
                continue
            scored += 1
            confusion.setdefault(w.truth, {}).setdefault(w.reported, 0)
            confusion[w.truth][w.reported] += 1
            truth = set(w.truth_labels) or {NORMAL}
            reported = set(w.reported_labels) or ({NORMAL} if w.reported == NORMAL else set())
            wrong += truth != reported
            for c in CLASSES:
                if c in truth and c in reported:
                    counts[c]["tp"] += 1
                elif c in reported:
                    counts[c]["fp"] += 1
                elif c in truth:
                    counts[c]["fn"] += 1
        run_alarms = _false_alarms(run, mask)
        alarms += run_alarms
        if run.healthy:
            healthy_s += run.duration_s
            healthy_alarms += run_alarms
        run_onsets = _onsets(run, grace_revolutions)
        onsets += run_onsets
        truth_seen = sorted({w.truth for w, ok in zip(run.windows, mask) if ok})
        summaries.append({
            "name": run.name, "rig": run.rig, "healthy": run.healthy, "duration_s": run.duration_s,
            "noise_um": run.noise_um, "windows": len(run.windows), "scored": scored, "wrong": wrong,
            "truth": truth_seen, "onsets": len(run_onsets),
            "missed_onsets": sum(math.isinf(o.latency_s) for o in run_onsets),
            "false_alarms": len(run_alarms), "wall_s": run.wall_s, "threshold_rpm": run.threshold_rpm,
            "healthy_truth_faults": sum(1 for w, ok in zip(run.windows, mask)
                                        if ok and run.healthy and w.truth_labels)})
    return EvaluationResult(
        matrix=matrix_name, classifier=classifier, grace_revolutions=grace_revolutions,
        confusion=confusion, counts=counts, onsets=tuple(onsets), false_alarms=tuple(alarms),
        healthy_false_alarms=tuple(healthy_alarms), healthy_s=healthy_s,
        total_s=sum(r.duration_s for r in runs), scenarios=tuple(summaries), wall_s=wall_s, jobs=jobs,
        targets=targets or Targets(), runs=tuple(runs))


def _ratio(num: int, den: int) -> float:
    return num / den if den else math.nan


@dataclass(frozen=True)
class TargetCheck:
    name: str
    value: float
    goal: str
    passed: bool


@dataclass(frozen=True)
class EvaluationResult:
    """Scores of one classifier on a matrix; `.table()` prints them, `.save()` keeps them."""

    matrix: str
    classifier: str
    grace_revolutions: float
    confusion: Mapping[str, Mapping[str, int]]
    counts: Mapping[str, Mapping[str, int]]
    onsets: tuple[Onset, ...]
    false_alarms: tuple[FalseAlarm, ...]
    healthy_false_alarms: tuple[FalseAlarm, ...]
    healthy_s: float
    total_s: float
    scenarios: tuple[Mapping[str, Any], ...]
    wall_s: float = 0.0
    jobs: int = 1
    targets: Targets = field(default_factory=Targets)
    runs: tuple[ScenarioRun, ...] = field(default=(), repr=False, compare=False)

    # ---------------------------------------------------------------- metrics
    def precision(self, cls: str) -> float:
        c = self.counts[cls]
        return _ratio(c["tp"], c["tp"] + c["fp"])

    def recall(self, cls: str) -> float:
        c = self.counts[cls]
        return _ratio(c["tp"], c["tp"] + c["fn"])

    def support(self, cls: str) -> int:
        c = self.counts[cls]
        return c["tp"] + c["fn"]

    @property
    def macro_precision(self) -> float:
        """Mean precision over the classes in the truth or in the reports (a class in the
        truth that is never reported has precision 0); nan if there are none."""
        vals = [self.precision(c) if not math.isnan(self.precision(c)) else 0.0
                for c in CLASSES if self.support(c) > 0 or self.counts[c]["fp"] > 0]
        return float(np.mean(vals)) if vals else math.nan

    @property
    def macro_recall(self) -> float:
        """Mean recall over the classes present in the truth; nan if there are none."""
        vals = [self.recall(c) for c in CLASSES if self.support(c) > 0]
        return float(np.mean(vals)) if vals else math.nan

    @property
    def latencies_s(self) -> list[float]:
        return [o.latency_s for o in self.onsets]

    @property
    def median_latency_s(self) -> float:
        return _median(self.latencies_s)

    @property
    def p95_latency_s(self) -> float:
        return _percentile(self.latencies_s, 95.0)

    @property
    def false_alarms_per_hour(self) -> float:
        return len(self.healthy_false_alarms) / (self.healthy_s / 3600.0) if self.healthy_s > 0 else math.nan

    def checks(self) -> list[TargetCheck]:
        t = self.targets
        med = self.median_latency_s
        return [
            TargetCheck("macro recall", self.macro_recall, f">= {t.macro_recall:g}",
                        self.macro_recall >= t.macro_recall),
            TargetCheck("macro precision", self.macro_precision, f">= {t.macro_precision:g}",
                        self.macro_precision >= t.macro_precision),
            TargetCheck("median detection latency (s)", med, f"<= {t.median_latency_s:g} s",
                        not math.isnan(med) and med <= t.median_latency_s),
            TargetCheck("false alarms on healthy runs", float(len(self.healthy_false_alarms)),
                        f"{t.false_alarms} over >= {t.healthy_min_s / 60:g} min healthy",
                        len(self.healthy_false_alarms) <= t.false_alarms
                        and self.healthy_s >= t.healthy_min_s),
        ]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks())

    # ---------------------------------------------------------------- output
    def table(self, failures: int = 12) -> str:
        """The scores as text: confusion matrix, per class, latency, false alarms, targets."""
        lines = [f"fault matrix {self.matrix!r}, classifier {self.classifier}: "
                 f"{len(self.scenarios)} scenarios, {self.total_s / 60:.1f} min sim "
                 f"({self.healthy_s / 60:.1f} min healthy), {self.wall_s:.0f} s on {self.jobs} "
                 f"process{'es' if self.jobs > 1 else ''}; grace {self.grace_revolutions:g} rev"]
        cols = sorted({p for row in self.confusion.values() for p in row}, key=_condition_key)
        rows = sorted(self.confusion, key=_condition_key)
        width = max([len(r) for r in rows] + [14])
        cw = max([len(c) for c in cols] + [6])
        lines.append("")
        lines.append("confusion matrix (rows: truth, columns: reported; scored windows)")
        lines.append(" " * width + "  " + "  ".join(f"{c:>{cw}}" for c in cols))
        for r in rows:
            lines.append(f"{r:<{width}}  " + "  ".join(f"{self.confusion[r].get(c, 0):>{cw}d}" for c in cols))
        lines.append("")
        lines.append(f"{'class':<10} {'precision':>9} {'recall':>7} {'support':>8} {'tp':>6} {'fp':>6} {'fn':>6}")
        for c in CLASSES:
            k = self.counts[c]
            lines.append(f"{c:<10} {_fmt(self.precision(c)):>9} {_fmt(self.recall(c)):>7} {self.support(c):>8d} "
                         f"{k['tp']:>6d} {k['fp']:>6d} {k['fn']:>6d}")
        lines.append(f"{'macro':<10} {_fmt(self.macro_precision):>9} {_fmt(self.macro_recall):>7}")
        lines.append("")
        missed = sum(math.isinf(x) for x in self.latencies_s)
        lines.append(f"detection latency after onset: median {_fmt_s(self.median_latency_s)}, "
                     f"95th percentile {_fmt_s(self.p95_latency_s)} over {len(self.onsets)} onsets "
                     f"({missed} never detected)")
        for cond in FAULTS:
            lat = [o.latency_s for o in self.onsets if o.condition == cond]
            if lat:
                lines.append(f"  {cond:<10} median {_fmt_s(_median(lat))}, 95th {_fmt_s(_percentile(lat, 95))}"
                             f" ({len(lat)} onsets)")
        lines.append(f"false alarms on healthy runs: {len(self.healthy_false_alarms)} episodes in "
                     f"{self.healthy_s / 60:.1f} min = {_fmt(self.false_alarms_per_hour)} per hour "
                     f"(all runs: {len(self.false_alarms)} episodes)")
        for fa in self.healthy_false_alarms[:failures]:
            lines.append(f"  {fa.scenario} {fa.start_s:.1f}-{fa.end_s:.1f} s: reported {fa.reported}, "
                         f"truth {fa.truth}")
        bad_healthy = [s["name"] for s in self.scenarios if s["healthy_truth_faults"]]
        if bad_healthy:
            lines.append(f"warning: healthy scenarios whose truth shows a fault: {', '.join(bad_healthy)}")
        worst = sorted((s for s in self.scenarios if s["wrong"] or s["missed_onsets"]),
                       key=lambda s: -s["wrong"])[:failures]
        if worst:
            lines.append("")
            lines.append("scenarios with wrong windows (wrong / scored, missed onsets):")
            for s in worst:
                lines.append(f"  {s['name']:<34} {s['wrong']:>4d} / {s['scored']:<4d} missed {s['missed_onsets']}"
                             f"  truth {', '.join(s['truth'])}")
        lines.append("")
        lines.append("targets:")
        for c in self.checks():
            value = _fmt_s(c.value) if "latency" in c.name else (
                f"{c.value:.0f}" if "false" in c.name else _fmt(c.value))
            lines.append(f"  {'PASS' if c.passed else 'FAIL'}  {c.name}: {value} (target {c.goal})")
        lines.append(f"overall: {'PASS' if self.passed else 'FAIL'}")
        return "\n".join(lines)

    def failures(self, limit: int = 50) -> list[dict[str, Any]]:
        """Episodes of consecutive wrong scored windows, with the classifier's evidence."""
        out: list[dict[str, Any]] = []
        for run in self.runs:
            mask = _scored_mask(run.windows, self.grace_revolutions)
            current = None
            for w, ok in zip(run.windows, mask):
                bad = ok and w.reported != w.truth
                if bad and current is not None and current["reported"] == w.reported \
                        and current["truth"] == w.truth:
                    current["end_s"] = w.time_s
                    current["windows"] += 1
                    continue
                if current is not None:
                    out.append(current)
                    current = None
                if bad:
                    current = {"scenario": run.name, "start_s": w.time_s, "end_s": w.time_s,
                               "windows": 1, "truth": w.truth, "reported": w.reported,
                               "speed_rpm": w.speed_rpm, "contact_fraction": w.contact_fraction,
                               "truth_line_hz": w.subsync_hz, "truth_line_ratio_c": w.subsync_ratio,
                               "evidence": w.evidence}
            if current is not None:
                out.append(current)
        out.sort(key=lambda f: -f["windows"])
        return out[:limit]

    def to_dict(self) -> dict[str, Any]:
        """Everything as JSON-ready data (inf latencies as null)."""
        def clean(x: Any) -> Any:
            if isinstance(x, float) and not math.isfinite(x):
                return None
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            if isinstance(x, (list, tuple)):
                return [clean(v) for v in x]
            return x

        return clean({
            "matrix": self.matrix, "classifier": self.classifier,
            "grace_revolutions": self.grace_revolutions, "wall_s": self.wall_s, "jobs": self.jobs,
            "total_s": self.total_s, "healthy_s": self.healthy_s,
            "classes": {c: {"precision": self.precision(c), "recall": self.recall(c),
                            "support": self.support(c), **self.counts[c]} for c in CLASSES},
            "macro_precision": self.macro_precision, "macro_recall": self.macro_recall,
            "median_latency_s": self.median_latency_s, "p95_latency_s": self.p95_latency_s,
            "false_alarms_per_hour": self.false_alarms_per_hour,
            "confusion": {k: dict(v) for k, v in self.confusion.items()},
            "onsets": [asdict(o) for o in self.onsets],
            "false_alarms": [asdict(f) for f in self.false_alarms],
            "healthy_false_alarms": [asdict(f) for f in self.healthy_false_alarms],
            "targets": [asdict(c) for c in self.checks()], "passed": self.passed,
            "scenarios": [dict(s) for s in self.scenarios],
            "failures": self.failures(),
            "windows": {r.name: {key: [getattr(w, key) for w in r.windows]
                                 for key in ("time_s", "reported", "truth", "transition", "speed_rpm",
                                             "contact_fraction", "subsync_ratio")}
                        for r in self.runs},
        })

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write `to_dict()` as JSON; returns the path."""
        out = Path(path)
        out.write_text(json.dumps(self.to_dict(), indent=1))
        return out

    def plot(self, path: str | os.PathLike[str]) -> Path:
        """Confusion matrix and latency histogram as an image (needs matplotlib)."""
        import matplotlib  # noqa: PLC0415

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: PLC0415

        rows = sorted(self.confusion, key=_condition_key)
        cols = sorted({p for row in self.confusion.values() for p in row}, key=_condition_key)
        data = np.array([[self.confusion[r].get(c, 0) for c in cols] for r in rows], dtype=float)
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
        ax1.imshow(np.log1p(data), cmap="Blues")
        ax1.set_xticks(range(len(cols)), cols, rotation=45, ha="right")
        ax1.set_yticks(range(len(rows)), rows)
        for i in range(len(rows)):
            for j in range(len(cols)):
                ax1.text(j, i, f"{int(data[i, j])}", ha="center", va="center", fontsize=8)
        ax1.set_xlabel("reported")
        ax1.set_ylabel("truth")
        ax1.set_title("confusion matrix (scored windows)")
        finite = [x for x in self.latencies_s if math.isfinite(x)]
        ax2.hist(finite, bins=20)
        ax2.axvline(self.targets.median_latency_s, color="r", linestyle="--", label="median target")
        ax2.set_xlabel("detection latency after onset (s, sim time)")
        ax2.set_ylabel("onsets")
        ax2.legend()
        fig.tight_layout()
        out = Path(path)
        fig.savefig(out, dpi=100)
        plt.close(fig)
        return out


def _condition_key(cond: str) -> tuple[int, int, str]:
    if cond == NORMAL:
        return (0, 0, cond)
    if cond == UNKNOWN:
        return (9, 0, cond)
    parts = cond.split("+")
    return (len(parts), sum(FAULTS.index(p) if p in FAULTS else 5 for p in parts), cond)


def _fmt(x: float) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3f}"


def _fmt_s(x: float) -> str:
    if isinstance(x, float) and math.isnan(x):
        return "-"
    return "never" if math.isinf(x) else f"{x:.2f} s"

