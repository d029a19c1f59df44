"""The `rotor_diagnostics` node: online condition monitoring on ROS 2 (interfaces.md).

A thin adapter around `DiagnosticsPipeline`: it declares the parameters, decodes every
`rotor/probes` block (`probe_layout.decode_message`), feeds the pipeline and publishes each
new `Assessment` (one per `update_period_s` of stream time):

- `/diagnostics` (`diagnostic_msgs/DiagnosticArray`): one status per check, named
  `<node name>: <check>` (`rotor_diagnostics: condition`, `… oil whirl`, `… oil whip`,
  `… rub`, `… vibration level`, `… probes`), `hardware_id` the monitored rig (parameter
  `hardware_id`, default the node's namespace, `rotor` at the root), the pipeline's level
  byte and message, and its evidence as `KeyValue`s. Republished once a second of wall time
  when nothing new came (a heartbeat, as `diagnostic_updater` does).
- `rotor/condition` (`std_msgs/String`, reliable, transient local so a late subscriber gets
  the current value): `normal`, `oil_whirl`, `oil_whip`, `rub`, combinations joined by `+`,
  or `unknown`.
- `rotor/spectrum` (`std_msgs/Float64MultiArray`): the full spectrum of the monitored plane.
  Layout: `dim[0]` label `frequency_hz,amplitude_um`, size 2, stride 2·N; `dim[1]` label
  `bin`, size N, stride N; `data` row-major: N frequencies in Hz (ascending; negative =
  reverse whirl), then the N amplitudes in µm (zero-to-peak radius of each line).

**Rejected blocks.** A block whose layout, label or sizes do not match the contract is
dropped with a rate-limited warning and counted; the count (`rejected_blocks`) and the last
reason are in the `probes` status values, which go to WARN while new rejections arrive. Bad
values inside a well-formed block (NaN, gaps, duplicates…) are the pipeline's job and show
in the same status.

**Staleness.** The pipeline's clock is the stream's `time` channel. A steady (wall-clock)
timer calls `pipeline.tick(now)` with now = the latest stream time received + the wall time
elapsed since that block arrived, so STALE comes when blocks stop arriving for longer than
the window (or `keyphasor_timeout_s`) of wall time, whether or not `use_sim_time` is set: the
node's ROS clock would freeze with `/clock` when the rig stops, and could not notice it.
The elapsed time passed on is capped just past that limit (so the pipeline's update clock
never runs far ahead of a stream that resumes) and the STALE statuses are then repeated by
the heartbeat, with `last_block_age_s` in the `probes` values. A stream whose keyphasor
stops while data flows is STALE through the pipeline itself. Header stamps use the node's
clock (sim time with `use_sim_time`).

**Live parameters.** Every parameter except `classifier` and `hardware_id` can be set while
the node runs. A change builds new `DiagnosticsSettings` and validates them (cross-checks
included: alert below danger, both set-points or neither…); a rejected change returns
`successful=False` with the reason naming the field and its range, and the running pipeline
is kept. An accepted change builds a new pipeline and classifier and replays the blocks of
the last `buffer_s` seconds into it, so the next assessment follows at once and equals what
the new settings would have given over that stretch. History older than that is not kept:
the sub-synchronous trend and a first natural frequency learnt from an earlier run-up start
again from those seconds (set `first_natural_hz` to keep it fixed). Set `alert_um` and
`danger_um` together (`set_parameters_atomically`, or `ros2 param load`) when switching
between set-points and ISO zones.

**Classifier.** `classifier` is `module:name` (see `rotor_diagnostics.core.classifier`), empty
for the shipped rules, and is read at start-up. Whatever it raises or returns wrongly makes
that window `unknown`; the `condition` status turns ERROR naming the error, and the count is
in its values (`classifier_errors`). The node keeps running.

Start-up errors (a parameter out of range, inconsistent settings, a classifier that cannot
be loaded) print one line on stderr and exit with status 2.
"""

from __future__ import annotations

import array
import collections
import math
import re
import sys
import time
from dataclasses import dataclass, fields, replace
from typing import Any, Mapping

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, \
    SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

from rotor_diagnostics.core.classifier import Classifier, RuleClassifier, RuleThresholds, Verdict, \
    check_verdict, load_classifier
from rotor_diagnostics.core.levels import Level
from rotor_diagnostics.core.pipeline import Assessment, CheckStatus, DiagnosticsPipeline, \
    DiagnosticsSettings, Spectrum
from rotor_diagnostics.core.validation import SettingsError
from rotor_diagnostics.ros.node_main import StartupError, run_node
from rotor_diagnostics.core.stream import STATIONS, LayoutError, ProbeBlock, decode_message

NODE_NAME = "rotor_diagnostics"

SPECTRUM_ROWS_LABEL = "frequency_hz,amplitude_um"
SPECTRUM_BINS_LABEL = "bin"

#: Wall seconds between two staleness checks.
TICK_PERIOD_S = 0.25
#: Wall seconds after which the last statuses are published again when nothing new came.
HEARTBEAT_S = 1.0
#: Wall seconds between two warnings about rejected blocks.
REJECT_LOG_PERIOD_S = 5.0
#: Wall seconds between two errors about a failing classifier.
CLASSIFIER_LOG_PERIOD_S = 10.0
#: Probe blocks the subscription queues (best effort, keep last): 1 s at 50 blocks/s, so a
#: parameter change (which replays `buffer_s` of blocks) loses none.
PROBE_QUEUE_DEPTH = 50

_DEFAULTS = DiagnosticsSettings()
_RULES = RuleThresholds()



# --------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: ROS default, description and the range its descriptor shows."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = False
    constraints: str = ""

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(name=self.name, description=self.description,
                                read_only=self.read_only,
                                additional_constraints=self.constraints)
        integer = isinstance(self.default, int) and not isinstance(self.default, bool)
        if self.low is not None and integer:
            d.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high),
                                            step=1)]
        elif self.low is not None:
            d.floating_point_range = [FloatingPointRange(from_value=float(self.low),
                                                         to_value=float(self.high), step=0.0)]
        return d


def _zero_or(value: float | None) -> float:
    return 0.0 if value is None else float(value)


_STATION_CHOICES = "one of " + ", ".join(STATIONS)

SETTINGS_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("monitored_station", _DEFAULTS.monitored_station,
                  "plane whose full spectrum is judged for whirl/whip and published [-], live",
                  constraints=_STATION_CHOICES),
    ParameterSpec("window_revolutions", _DEFAULTS.window_revolutions,
                  "revolutions W per analysis window; order resolution 1/W [rev], live", 4, 256),
    ParameterSpec("samples_per_rev", _DEFAULTS.samples_per_rev,
                  "order-tracking samples per revolution (× W ≤ 65536) [-], live", 16, 1024),
    ParameterSpec("update_period_s", _DEFAULTS.update_period_s,
                  "stream (sim) time between two assessments [s], live", 0.01, 60.0),
    ParameterSpec("keyphasor_timeout_s", _DEFAULTS.keyphasor_timeout_s,
                  "no keyphasor pulse (or no data) for longer than this, and the window, "
                  "is STALE [s], live", 0.01, 60.0),
    ParameterSpec("probe_range_um", _DEFAULTS.probe_range_um,
                  "linear range of the probes; beyond it a probe is not OK [µm], live", 0.0, 1e5),
    ParameterSpec("first_natural_hz", _zero_or(_DEFAULTS.first_natural_hz),
                  "first natural frequency f_n, the oil whip reference; 0 = learn it from a "
                  "run-up (1X Bode plot) [Hz], live", 0.0, 1000.0),
    ParameterSpec("learn_first_natural", _DEFAULTS.learn_first_natural,
                  "learn f_n from a run-up when first_natural_hz is 0 [-], live"),
    ParameterSpec("rub_clearance_um", _zero_or(_DEFAULTS.rub_clearance_um),
                  "radial rotor-stator clearance at the disks; 0 = unknown (near-clearance "
                  "rub indicator off) [µm], live", 0.0, 1e5),
    ParameterSpec("alert_um", _zero_or(_DEFAULTS.alert_um),
                  "Alert set-point of peak-to-peak displacement (with danger_um); 0 = "
                  "ISO 7919-3 zones [µm pk-pk], live", 0.0, 1e5),
    ParameterSpec("danger_um", _zero_or(_DEFAULTS.danger_um),
                  "Danger set-point of peak-to-peak displacement (with alert_um); 0 = "
                  "ISO 7919-3 zones [µm pk-pk], live", 0.0, 1e5),
    ParameterSpec("debounce_windows", _DEFAULTS.debounce_windows,
                  "consecutive windows that must agree before a condition appears or "
                  "clears [-], live", 1, 100),
    ParameterSpec("history_s", _DEFAULTS.history_s,
                  "stream time over which the sub-synchronous line's trend is judged [s], live",
                  1.0, 3600.0),
    ParameterSpec("spectrum_max_hz", _DEFAULTS.spectrum_max_hz,
                  "published spectrum covers -spectrum_max_hz..+spectrum_max_hz [Hz], live",
                  1.0, 1e5),
)

#: RuleThresholds exposed as `rules.<field>`: (field, description, low, high). Ranges as in
#: `RuleThresholds.validate()`; limits that depend on another field are checked there.
_RULE_TABLE: tuple[tuple[str, str, float, float], ...] = (
    ("subsync_min_um", "smallest sub-synchronous line that counts [µm 0-pk]", 0.0, 1e4),
    ("subsync_min_ratio_to_1x", "… and at least this times forward 1X [-]", 0.0, 10.0),
    ("subsync_min_snr", "… and at least this times the noise floor [-]", 0.0, 1e6),
    ("whirl_ratio_min", "lowest ratio to 1X called oil whirl [-]", 0.05, 0.95),
    ("whirl_ratio_max", "highest ratio to 1X called oil whirl (≥ whirl_ratio_min) [-]", 0.05, 0.95),
    ("whip_max_ratio", "highest ratio to 1X of a line fixed in Hz called oil whip when f_n is "
                       "unknown [-]", 0.05, 0.95),
    ("whip_fn_tolerance", "relative distance to f_n within which a line is locked at f_n "
                          "(> 0) [-]", 0.0, 0.5),
    ("whip_min_speed_factor", "oil whip needs 1X ≥ this × f_n [-]", 1.0, 5.0),
    ("whip_half_x_margin", "oil whip at f_n needs ½X ≥ (1 + this) × f_n [-]", 0.0, 0.5),
    ("trend_tracks_min_slope", "d ln f / d ln speed from which a line tracks speed [-]", 0.0, 2.0),
    ("trend_fixed_max_slope", "|d ln f / d ln speed| up to which a line is fixed in Hz "
                              "(≤ trend_tracks_min_slope) [-]", 0.0, 2.0),
    ("trend_min_points", "sightings needed to judge the trend [-]", 2, 10_000),
    ("trend_min_speed_span", "relative speed span needed to judge the trend (> 0) [-]", 0.0, 10.0),
    ("rub_min_1x_um", "rub is judged only with 1X at least this [µm 0-pk]", 0.0, 1e4),
    ("rub_harmonic_ratio", "(2X² + 3X²)^½ / 1X from which harmonics indicate rub (> 0) [-]",
     0.0, 10.0),
    ("rub_subharmonic_ratio", "exact ½X or ⅓X over 1X from which it indicates rub (> 0) [-]",
     0.0, 10.0),
    ("exact_order_tolerance", "how close to ½X / ⅓X a line is exact (> 0) [order]", 0.0, 0.1),
    ("rub_reverse_fraction", "reverse energy fraction that indicates rub (> 0) [-]", 0.0, 1.0),
    ("rub_flattening", "orbit flattening that indicates rub (> 0) [-]", 0.0, 1.0),
    ("rub_near_clearance_fraction", "fraction of samples near rub_clearance_um that alone "
                                    "means rub (> 0) [-]", 0.0, 1.0),
    ("rub_min_indicators", "spectral/orbit rub indicators needed for partial rub [-]", 1, 4),
    ("full_annular_reverse_ratio", "reverse over forward line from which rub is full "
                                   "annular (> 0) [-]", 0.0, 100.0),
)
RULE_PREFIX = "rules."
RULE_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    ParameterSpec(RULE_PREFIX + name, getattr(_RULES, name), f"{text}, live", low, high)
    for name, text, low, high in _RULE_TABLE
) + (ParameterSpec(RULE_PREFIX + "rub_stations", list(_RULES.rub_stations),
                   "stations checked for rub [-], live", constraints="each " + _STATION_CHOICES),)

STARTUP_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("classifier", "", "replacement classifier as 'module:name' (a classify("
                  "features, context) function or a Classifier class); empty = the shipped "
                  "rules; start-up only", read_only=True),
    ParameterSpec("hardware_id", "", "hardware_id of the published statuses; empty = the "
                  "node's namespace (rotor at the root namespace); start-up only", read_only=True),
)

LIVE_PARAMETERS = SETTINGS_PARAMETERS + RULE_PARAMETERS
ALL_PARAMETERS = LIVE_PARAMETERS + STARTUP_PARAMETERS
_SPEC = {p.name: p for p in ALL_PARAMETERS}
_DOUBLES = {p.name for p in ALL_PARAMETERS if isinstance(p.default, float)}


def _none_if_zero(value: Any) -> float | None:
    return None if float(value) == 0.0 else float(value)


def settings_from_parameters(values: Mapping[str, Any]) -> DiagnosticsSettings:
    """DiagnosticsSettings for parameter values (0 = None where the descriptions say so).

    Raises:
        SettingsError: a value is out of its range or the settings are inconsistent.
    """
    rules = {}
    for field in fields(RuleThresholds):
        name = RULE_PREFIX + field.name
        if name in values:
            value = values[name]
            rules[field.name] = tuple(value) if field.name == "rub_stations" else value
    settings = DiagnosticsSettings(
        monitored_station=str(values["monitored_station"]),
        window_revolutions=int(values["window_revolutions"]),
        samples_per_rev=int(values["samples_per_rev"]),
        update_period_s=float(values["update_period_s"]),
        keyphasor_timeout_s=float(values["keyphasor_timeout_s"]),
        probe_range_um=float(values["probe_range_um"]),
        first_natural_hz=_none_if_zero(values["first_natural_hz"]),
        learn_first_natural=bool(values["learn_first_natural"]),
        rub_clearance_um=_none_if_zero(values["rub_clearance_um"]),
        alert_um=_none_if_zero(values["alert_um"]),
        danger_um=_none_if_zero(values["danger_um"]),
        debounce_windows=int(values["debounce_windows"]),
        history_s=float(values["history_s"]),
        spectrum_max_hz=float(values["spectrum_max_hz"]),
        rules=replace(_RULES, **rules),
    )
    settings.validate()
    return settings


def parameter_text(error: SettingsError) -> str:
    """A settings error in the node's parameter names (`rules.x` for `RuleThresholds.x`,
    0 for a setting that is None)."""
    text = str(error).replace("DiagnosticsSettings.", "").replace("RuleThresholds.", RULE_PREFIX)
    return re.sub(r"\b(\w+) = None\b", r"\1 = 0", text)


def _declare_error_text(spec: ParameterSpec, text: str) -> str:
    """One line for a start-up parameter rclpy would not accept."""
    text = text.removesuffix(f": {spec.name}")  # rclpy appends the name
    given = re.search(r"\((.*?)\) for parameter\. Reason: .*out of range", text)
    if given and spec.low is not None:
        return (f"parameter {spec.name} = {given.group(1)} is outside the allowed range "
                f"[{spec.low:g}, {spec.high:g}]")
    typed = re.search(r"to '(.*?)' of type 'INTEGER', expecting type 'DOUBLE'", text)
    if typed:
        return (f"parameter {spec.name} = {typed.group(1)} is an integer, expected a double: "
                f"write it with a decimal point, {spec.name}:={typed.group(1)}.0")
    return f"parameter {spec.name}: {text}"


# --------------------------------------------------------------------------- classifier
class ClassifierHealth:
    """Failures of the classifier since the node started (kept across rebuilds)."""

    def __init__(self) -> None:
        self.errors = 0
        self.last_error = ""
        self.last_failed_window_s: float | None = None

    def failed(self, window_end_s: float, error: str) -> None:
        self.errors += 1
        self.last_error = error
        self.last_failed_window_s = window_end_s


class GuardedClassifier:
    """Runs a classifier so that whatever it raises or returns wrongly makes the window
    `unknown` (and is counted in `health`) instead of stopping the pipeline."""

    def __init__(self, inner: Classifier, label: str, health: ClassifierHealth) -> None:
        self.inner = inner
        self.label = label
        self.health = health

    def update(self, features) -> Verdict:
        try:
            verdict = check_verdict(self.inner.update(features))
        except Exception as error:  # noqa: BLE001 (a user's code: anything may come)
            text = f"{type(error).__name__}: {error}"
            self.health.failed(features.time_s, text)
            return Verdict.unknown(f"classifier {self.label} failed: {text}")
        return verdict


def build_pipeline(settings: DiagnosticsSettings, spec: str,
                   health: ClassifierHealth) -> DiagnosticsPipeline:
    """A pipeline with the shipped rules (`spec` empty) or `spec`'s classifier, guarded.

    Raises:
        StartupError: the classifier cannot be loaded.
    """
    if not spec:
        inner: Classifier = RuleClassifier(settings.rules)
    else:
        try:
            inner = load_classifier(spec, settings.rules)
        except Exception as error:  # noqa: BLE001 (import or construction of user code)
            text = str(error) if isinstance(error, (ValueError, TypeError)) and \
                str(error).startswith("classifier") else \
                f"classifier {spec!r}: {type(error).__name__}: {error}"
            raise StartupError(text) from None
    return DiagnosticsPipeline(settings, GuardedClassifier(inner, spec or "rules", health))


# --------------------------------------------------------------------------- messages
def _value_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def status_message(check: CheckStatus, prefix: str, hardware_id: str) -> DiagnosticStatus:
    """One `DiagnosticStatus` for one check: name `<prefix>: <check>`, evidence as KeyValues."""
    return DiagnosticStatus(
        level=bytes([int(check.level)]), name=f"{prefix}: {check.name}", message=check.message,
        hardware_id=hardware_id,
        values=[KeyValue(key=str(k), value=str(v)) for k, v in check.values.items()])


def spectrum_message(spectrum: Spectrum) -> Float64MultiArray:
    """The `rotor/spectrum` message: rows frequency_hz, amplitude_um over N bins."""
    freq = np.asarray(spectrum.frequency_hz, dtype=np.float64)
    amp = np.asarray(spectrum.amplitude_um, dtype=np.float64)
    n = int(freq.shape[0])
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=SPECTRUM_ROWS_LABEL, size=2, stride=2 * n),
                      MultiArrayDimension(label=SPECTRUM_BINS_LABEL, size=n, stride=n)]
    msg.data = array.array("d", np.concatenate([freq, amp]).tobytes())
    return msg


def decode_spectrum(msg: Float64MultiArray) -> Spectrum:
    """Read a `rotor/spectrum` message back (for tools and tests).

    Raises:
        LayoutError: the layout is not the one `spectrum_message` writes.
    """
    dims = msg.layout.dim
    if len(dims) != 2 or dims[0].label != SPECTRUM_ROWS_LABEL or dims[0].size != 2 \
            or dims[1].label != SPECTRUM_BINS_LABEL:
        raise LayoutError(f"not a rotor/spectrum layout: {[(d.label, d.size) for d in dims]}")
    data = np.frombuffer(msg.data, dtype=np.float64) if not isinstance(msg.data, np.ndarray) \
        else msg.data
    n = dims[1].size
    if data.size != 2 * n:
        raise LayoutError(f"spectrum payload has {data.size} values, layout says 2x{n}")
    return Spectrum(data[:n].copy(), data[n:].copy())


# --------------------------------------------------------------------------- node
class DiagnosticsNode(Node):
    """The monitoring node. Raises StartupError when it cannot start."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._values = {p.name: self._declare(p) for p in ALL_PARAMETERS}
        self._spec = str(self._values["classifier"])
        namespace = self.get_namespace().strip("/")
        self._hardware_id = str(self._values["hardware_id"]) or namespace or "rotor"
        self._health = ClassifierHealth()
        try:
            settings = settings_from_parameters(self._values)
        except SettingsError as error:
            raise StartupError(f"parameter {parameter_text(error)}") from None
        self._pipeline = build_pipeline(settings, self._spec, self._health)

        self._recent: collections.deque[ProbeBlock] = collections.deque()
        self._last_block_wall: float | None = None
        self._window_s = 0.0
        self._rejected = 0
        self._rejected_reported = 0
        self._last_rejection = "-"
        self._analysis_errors = 0
        self._last: Assessment | None = None
        self._last_publish_wall = -math.inf
        self._condition: str | None = None

        self.add_pre_set_parameters_callback(self._coerce_integers)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        sensor = qos_profile_sensor_data
        probes_qos = QoSProfile(depth=PROBE_QUEUE_DEPTH, reliability=sensor.reliability,
                                durability=sensor.durability, history=sensor.history)
        self.create_subscription(Float64MultiArray, "rotor/probes", self._on_probes, probes_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._condition_pub = self.create_publisher(
            String, "rotor/condition",
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self._spectrum_pub = self.create_publisher(Float64MultiArray, "rotor/spectrum", 5)
        self.create_timer(TICK_PERIOD_S, self._on_tick,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        s = settings
        self.get_logger().info(
            f"monitoring {self.resolve_topic_name('rotor/probes')} as {self._hardware_id!r}: "
            f"{s.monitored_station}, W = {s.window_revolutions} rev, update every "
            f"{s.update_period_s:g} s, f_n "
            + (f"{s.first_natural_hz:g} Hz" if s.first_natural_hz else "learnt from a run-up")
            + f", classifier {self._spec or 'rules'}")

    # --- parameters ----------------------------------------------------------------------
    def _declare(self, spec: ParameterSpec) -> Any:
        try:
            return self.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        except ParameterException as error:
            raise StartupError(_declare_error_text(spec, str(error))) from None

    def _coerce_integers(self, parameters: list[Parameter]) -> list[Parameter]:
        """`ros2 param set /rotor_diagnostics first_natural_hz 31` sends an integer: 31.0."""
        return [Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
                if p.name in _DOUBLES and p.type_ == Parameter.Type.INTEGER else p
                for p in parameters]

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters if p.name in _SPEC}
        if not changes or all(self._values.get(k) == v for k, v in changes.items()):
            return SetParametersResult(successful=True)
        values = dict(self._values, **changes)
        try:
            settings = settings_from_parameters(values)
            pipeline = build_pipeline(settings, self._spec, self._health)
        except SettingsError as error:
            return SetParametersResult(successful=False, reason=parameter_text(error))
        except StartupError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._values = values
        self._pipeline = pipeline
        latest = self._replay()
        if self._last_block_wall is not None:
            # The replay took wall time the stream did not lose: do not count it as silence.
            self._last_block_wall = time.monotonic()
        self.get_logger().info(
            "settings changed (" + ", ".join(f"{k} = {_value_text(v)}" for k, v in changes.items())
            + f"): pipeline rebuilt from the last {len(self._recent)} blocks")
        if latest is not None:
            self._publish(latest)
        return SetParametersResult(successful=True)

    def _replay(self) -> Assessment | None:
        """Feed the recent blocks to a new pipeline; its latest assessment (not published)."""
        latest = None
        for block in self._recent:
            result = self._process(block)
            if result is not None:
                latest = result
        return latest

    # --- data ----------------------------------------------------------------------------
    def _on_probes(self, msg: Float64MultiArray) -> None:
        try:
            block = decode_message(msg)
        except (LayoutError, ValueError) as error:
            self._rejected += 1
            self._last_rejection = str(error)
            self.get_logger().warning(
                f"rejected a block on {self.resolve_topic_name('rotor/probes')}: {error} "
                f"({self._rejected} rejected so far; expected the probe block layout of "
                "interfaces.md)", throttle_duration_sec=REJECT_LOG_PERIOD_S)
            return
        self._remember(block)
        self._last_block_wall = time.monotonic()
        assessment = self._process(block)
        if assessment is not None:
            self._publish(assessment)

    def _remember(self, block: ProbeBlock) -> None:
        recent = self._recent
        if recent and block.n_samples and recent[-1].n_samples and \
                block.time_s[0] < recent[-1].time_s[0]:
            recent.clear()  # the stream restarted: older blocks belong to another run
        recent.append(block)
        if block.n_samples and np.isfinite(block.time_s[-1]):
            horizon = block.time_s[-1] - self._pipeline.settings.buffer_s
            while len(recent) > 1 and not (recent[0].n_samples and recent[0].time_s[-1] >= horizon):
                recent.popleft()

    def _process(self, block: ProbeBlock) -> Assessment | None:
        try:
            assessment = self._pipeline.process(block)
        except Exception as error:  # noqa: BLE001 (the monitor must outlive a core bug)
            self._analysis_errors += 1
            self.get_logger().error(f"analysis failed on a block ({self._analysis_errors} so "
                                    f"far): {type(error).__name__}: {error}",
                                    throttle_duration_sec=CLASSIFIER_LOG_PERIOD_S)
            return None
        if assessment is not None and assessment.features is not None:
            f = assessment.features
            self._window_s = f.time_s - f.start_time_s
        return assessment

    def _stale_limit_s(self) -> float:
        """How long without data the pipeline waits before STALE (as `tick` judges it)."""
        return max(self._pipeline.settings.keyphasor_timeout_s, self._window_s)

    def _stream_now(self, wall_now: float) -> float:
        """Stream time for `tick`: latest sample time + wall time since it came (capped)."""
        latest = self._pipeline.buffer.latest_time_s
        if latest is None or self._last_block_wall is None:
            return 0.0  # before any data: one STALE "no probe data yet"
        return latest + min(wall_now - self._last_block_wall,
                            self._stale_limit_s() + 2.0 * TICK_PERIOD_S)

    def _on_tick(self) -> None:
        wall_now = time.monotonic()
        assessment = self._pipeline.tick(self._stream_now(wall_now))
        if assessment is not None:
            self._publish(assessment)
        elif self._last is not None and wall_now - self._last_publish_wall >= HEARTBEAT_S:
            self._publish_diagnostics(self._last)

    # --- publishing ----------------------------------------------------------------------
    def _publish(self, assessment: Assessment) -> None:
        self._publish_diagnostics(assessment)
        self._condition_pub.publish(String(data=assessment.condition))
        if assessment.spectrum is not None:
            self._spectrum_pub.publish(spectrum_message(assessment.spectrum))
        if assessment.condition != self._condition:
            self.get_logger().info(f"condition {self._condition or '-'} -> "
                                   f"{assessment.status('condition').message}")
            self._condition = assessment.condition

    def _publish_diagnostics(self, assessment: Assessment) -> None:
        self._last = assessment
        self._last_publish_wall = time.monotonic()
        statuses = [self._condition_check(assessment, s) if s.name == "condition"
                    else self._probes_check(s) if s.name == "probes" else s
                    for s in assessment.statuses]
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [status_message(s, self.get_name(), self._hardware_id) for s in statuses]
        self._diag_pub.publish(msg)

    def _condition_check(self, assessment: Assessment, check: CheckStatus) -> CheckStatus:
        h = self._health
        values = dict(check.values, classifier=self._spec or "rules",
                      classifier_errors=str(h.errors), analysis_errors=str(self._analysis_errors))
        if h.errors:
            values["classifier_last_error"] = h.last_error
        failed_now = assessment.features is not None and \
            h.last_failed_window_s == assessment.features.time_s
        if failed_now:
            return CheckStatus(check.name, Level.ERROR,
                               f"classifier {self._spec or 'rules'} failed ({h.errors} windows so "
                               f"far): {h.last_error}", values)
        return replace(check, values=values)

    def _probes_check(self, check: CheckStatus) -> CheckStatus:
        new = self._rejected - self._rejected_reported
        self._rejected_reported = self._rejected
        age = time.monotonic() - self._last_block_wall if self._last_block_wall is not None \
            else float("nan")
        values = dict(check.values, rejected_blocks=str(self._rejected),
                      last_rejection=self._last_rejection, last_block_age_s=_value_text(age))
        problems = []
        if self._last_block_wall is None:
            problems.append("no probe data yet")
        elif age > self._stale_limit_s():
            problems.append(f"no probe data for {age:.3g} s")
        if new > 0:
            problems.append(f"{new} blocks with a wrong layout rejected ({self._rejected} in "
                            f"all): {self._last_rejection}")
        if not problems:
            return replace(check, values=values)
        text = "; ".join(problems)
        message = text if check.message == "all probes OK" else f"{check.message}; {text}"
        return CheckStatus(check.name, max(check.level, Level.WARN), message, values)


def main(args: list[str] | None = None) -> int:
    """Run the node until Ctrl-C; exit code 2 (and one line on stderr) if it cannot start."""
    return run_node(DiagnosticsNode, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
