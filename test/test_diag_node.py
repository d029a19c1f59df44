"""The `rotor_diagnostics` node as a user sees it, next to a running `rig_sim`.

Both nodes run as subprocesses (the venv's console scripts, as ``ros2 run`` would start
them) on this session's isolated DDS domain; an in-test rclpy node in its own context
listens to `/diagnostics`, `rotor/condition` and `rotor/spectrum`, publishes malformed
probe blocks and calls the parameter services. The diagnostics node reads the shipped
``config/diagnostics.yaml``. The rig runs test_rig at 4200 r/min, where its oil whip sits
near the 31 Hz first natural frequency well below ½X. Pure parts (parameter mapping,
spectrum layout, the classifier guard) are tested directly. Nothing sleeps blindly.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Callable, Iterator
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

from rotor_diagnostics.core.classifier import RuleThresholds, Verdict
from rotor_diagnostics.core.levels import Level
from rotor_diagnostics.core.monitor import ClassifierHealth, Monitor, classifier_factory
from rotor_diagnostics.core.parameters import ALL_PARAMETERS, RULE_PREFIX, settings_from_parameters
from rotor_diagnostics.ros.node import (SPECTRUM_BINS_LABEL, SPECTRUM_ROWS_LABEL, decode_spectrum,
                                        spectrum_message)
from rotor_diagnostics.ros.parameters import descriptor
from rotor_diagnostics.core.pipeline import CHECKS, DiagnosticsSettings, Spectrum
from rotor_diagnostics.core.synthetic import Component, PlaneMotion, SyntheticRig
from rotor_diagnostics.core.stream import CHANNEL_LABEL, CHANNELS, STATIONS

REPO_ROOT = Path(__file__).resolve().parent.parent
PARAMS_FILE = REPO_ROOT / "config" / "diagnostics.yaml"
READY_TIMEOUT_S = 60.0       # a cold first start compiles the rig's numba kernels
SERVICE_TIMEOUT_S = 20.0
WHIP_RPM = 4200.0
FIRST_NATURAL_HZ = 31.0
RIG = ["rig_sim", "--ros-args", "-p", "config_file:=test_rig.yaml", "-p",
       f"speed_rpm:={WHIP_RPM!r}", "-p", "realtime_factor:=3.0"]
DIAG = ["diagnostics", "--ros-args", "--params-file", str(PARAMS_FILE)]
PARAMS_KEY = "/**/rotor_diagnostics"   # any namespace
PREFIX = "rotor_diagnostics: "


def by_name(msg: DiagnosticArray) -> dict[str, DiagnosticStatus]:
    return {s.name: s for s in msg.status}


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


class DiagClient:
    """An in-test node: records what the diagnostics nodes publish, injects probe blocks."""

    def __init__(self, context: Context):
        self.node = Node("diag_test_client", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.arrays: list[DiagnosticArray] = []
        self.conditions: list[str] = []
        self.spectra: list[Float64MultiArray] = []
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.arrays.append, 50)
        self.node.create_subscription(String, "rotor/condition",
                                      lambda m: self.conditions.append(m.data), latched)
        self.node.create_subscription(Float64MultiArray, "rotor/spectrum", self.spectra.append, 5)
        self.probes = self.node.create_publisher(Float64MultiArray, "rotor/probes",
                                                 qos_profile_sensor_data)

    def latest(self, prefix: str = PREFIX) -> dict[str, DiagnosticStatus]:
        """The statuses of the newest /diagnostics message from the node named by prefix."""
        for msg in reversed(self.arrays):
            statuses = by_name(msg)
            if prefix + "condition" in statuses:
                return statuses
        return {}

    def spin_until(self, condition: Callable[[], bool], timeout_s: float, procs=(),
                   what: str = "condition") -> None:
        end = time.monotonic() + timeout_s
        while not condition():
            for proc in procs:
                if proc.poll() is not None:
                    pytest.fail(f"{proc.args[0]} exited with {proc.returncode} while waiting for "
                                f"{what}:\n" + proc.log_path.read_text()[-3000:])
            if time.monotonic() > end:
                pytest.fail(f"timed out after {timeout_s:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def set_parameters(self, node: str, *params: ParameterMsg) -> list:
        reply = self.call(SetParameters, f"/{node}/set_parameters",
                          SetParameters.Request(parameters=list(params)))
        return list(reply.results)

    def get_parameter(self, node: str, name: str) -> ParameterValue:
        reply = self.call(GetParameters, f"/{node}/get_parameters",
                          GetParameters.Request(names=[name]))
        return reply.values[0]

    def call(self, srv_type, name: str, request):
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=SERVICE_TIMEOUT_S):
                pytest.fail(f"service {name} not available")
            future = client.call_async(request)
            self.spin_until(future.done, SERVICE_TIMEOUT_S, what=f"the reply of {name}")
            return future.result()
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


@pytest.fixture
def client() -> Iterator[DiagClient]:
    context = Context()
    rclpy.init(context=context)
    diag_client = DiagClient(context)
    yield diag_client
    diag_client.close()
    rclpy.shutdown(context=context)


def block_message(label: str, sizes: tuple[int, ...], data: np.ndarray) -> Float64MultiArray:
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label if i == 0 else "sample", size=n, stride=n)
                      for i, n in enumerate(sizes)]
    msg.data = data.astype(np.float64).tolist()
    return msg


MALFORMED = {
    "wrong label": block_message("time,x,y", (10, 200), np.zeros(2000)),
    "wrong sizes": block_message(CHANNEL_LABEL, (10, 200), np.zeros(150)),
    "one dimension": block_message(CHANNEL_LABEL, (10,), np.zeros(10)),
}
NAN_BLOCK = block_message(CHANNEL_LABEL, (len(CHANNELS), 200), np.full(len(CHANNELS) * 200, np.nan))


def double(name: str, value: float) -> ParameterMsg:
    return ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                        double_value=value))


def integer(name: str, value: int) -> ParameterMsg:
    return ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_INTEGER,
                                                        integer_value=value))


# --- the node, end to end ---------------------------------------------------------------

def test_whip_bad_blocks_parameters_classifier_errors_and_stale(spawn_process, client,
                                                                 tmp_path) -> None:
    (tmp_path / "broken_rules.py").write_text(
        "def classify(features, context):\n    raise RuntimeError('broken on purpose')\n")
    rig = spawn_process(RIG)
    diag = spawn_process(DIAG)
    # A second monitor with a user classifier that raises, beside the first, on its own topics.
    broken = spawn_process(
        ["diagnostics", "--ros-args", "-r", "__node:=diag_broken", "-r",
         "rotor/condition:=broken/condition", "-r", "rotor/spectrum:=broken/spectrum",
         "-p", "classifier:=broken_rules:classify"],
        env={"PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO_ROOT)])})
    procs = (rig, diag, broken)

    # Oil whip, with its evidence: a forward line near f_n, locked while 1X is higher.
    client.spin_until(lambda: "oil_whip" in client.conditions, READY_TIMEOUT_S, procs,
                      "rotor/condition oil_whip")
    client.spin_until(lambda: client.latest().get(PREFIX + "oil whip") is not None and
                      client.latest()[PREFIX + "oil whip"].level == DiagnosticStatus.ERROR,
                      10.0, procs, "an oil whip status at ERROR")
    statuses = client.latest()
    assert set(statuses) == {PREFIX + c for c in CHECKS}
    whip = statuses[PREFIX + "oil whip"]
    evidence = values(whip)
    assert whip.hardware_id == "rotor"
    assert float(evidence["frequency_hz"]) == pytest.approx(FIRST_NATURAL_HZ, rel=0.12)
    assert float(evidence["ratio_to_1x"]) < 0.48
    assert float(evidence["speed_rpm"]) == pytest.approx(WHIP_RPM, rel=0.01)
    assert float(evidence["first_natural_hz"]) == FIRST_NATURAL_HZ
    assert evidence["present"] == "true" and "Hz" in whip.message
    assert values(statuses[PREFIX + "condition"])["condition"] == "oil_whip"
    client.spin_until(lambda: bool(client.spectra), 5.0, procs, "rotor/spectrum")
    spectrum = decode_spectrum(client.spectra[-1])
    assert np.all(np.diff(spectrum.frequency_hz) > 0) and spectrum.frequency_hz[0] < 0
    line = spectrum.frequency_hz[np.argmax(np.where(spectrum.frequency_hz > 5.0,
                                                    spectrum.amplitude_um, 0.0))]
    # The evidence refines the line between bins; the published spectrum is a later window.
    bin_hz = float(np.diff(spectrum.frequency_hz).mean())
    assert line == pytest.approx(float(evidence["frequency_hz"]), abs=bin_hz)

    # The broken classifier: every window unknown, its error reported, the node alive.
    client.spin_until(lambda: client.latest("diag_broken: ").get("diag_broken: condition")
                      is not None and client.latest("diag_broken: ")["diag_broken: condition"]
                      .level == DiagnosticStatus.ERROR, 10.0, procs,
                      "diag_broken's condition at ERROR")
    failed = client.latest("diag_broken: ")["diag_broken: condition"]
    assert "broken on purpose" in failed.message and "RuntimeError" in failed.message
    assert int(values(failed)["classifier_errors"]) >= 1
    assert values(failed)["classifier"] == "broken_rules:classify"

    # Malformed blocks are rejected, counted and shown in the probes status; NaN is counted.
    def counted() -> bool:
        probes = values(client.latest()[PREFIX + "probes"])
        return int(probes["rejected_blocks"]) >= len(MALFORMED) and \
            int(probes["malformed_blocks"]) >= 1
    end = time.monotonic() + 15.0
    while not counted():   # best effort: publish again until every kind has arrived
        assert time.monotonic() < end, values(client.latest()[PREFIX + "probes"])
        for msg in (*MALFORMED.values(), NAN_BLOCK):
            client.probes.publish(msg)
        client.spin_for(0.5)
    probes = client.latest()[PREFIX + "probes"]
    assert values(probes)["last_rejection"] != "-"
    assert any("rejected" in s.message and s.level >= DiagnosticStatus.WARN
               for m in client.arrays for n, s in by_name(m).items() if n == PREFIX + "probes")
    client.conditions.clear()
    client.spin_until(lambda: len(client.conditions) >= 2, 10.0, procs, "assessments go on")
    assert client.conditions[-1] == "oil_whip"

    # Live parameters: rejections name the limit and change nothing; an accepted change
    # rebuilds the pipeline from recent blocks, so the condition goes on without a gap.
    (result,) = client.set_parameters("rotor_diagnostics", integer("window_revolutions", 2))
    assert not result.successful and "Min: 4" in result.reason and "256" in result.reason
    (result,) = client.set_parameters("rotor_diagnostics", double("alert_um", 50.0))
    assert not result.successful and "give both set-points or neither" in result.reason
    (result,) = client.set_parameters("rotor_diagnostics", double("rules.whirl_ratio_max", 0.2))
    assert not result.successful and "rules.whirl_ratio_max" in result.reason
    assert client.get_parameter("rotor_diagnostics", "window_revolutions").integer_value == 32
    before = len(client.conditions)
    (result,) = client.set_parameters("rotor_diagnostics", integer("debounce_windows", 2))
    assert result.successful, result.reason
    client.spin_until(lambda: values(client.latest()[PREFIX + "oil whip"]).get(
        "debounce_windows") == "2", 10.0, procs, "whip evidence with the new debounce")
    client.spin_until(lambda: len(client.conditions) >= before + 2, 10.0, procs, "assessments")
    assert set(client.conditions[before:]) == {"oil_whip"}

    # The rig stops: the checks go STALE and the condition unknown within a few seconds.
    rig.send_signal(signal.SIGKILL)
    rig.wait(timeout=10)
    killed = time.monotonic()
    client.spin_until(lambda: client.conditions[-1] == "unknown", 5.0, (diag,),
                      "condition unknown after the rig stopped")
    client.spin_until(lambda: client.latest()[PREFIX + "condition"].level
                      == DiagnosticStatus.STALE, 5.0, (diag,), "STALE statuses")
    assert time.monotonic() - killed < 5.0
    statuses = client.latest()
    for check in CHECKS[:-1]:
        assert statuses[PREFIX + check].level == DiagnosticStatus.STALE, check
    assert "no probe data" in statuses[PREFIX + "condition"].message
    # The heartbeat repeats the STALE statuses while the data stays away.
    count = len(client.arrays)
    client.spin_until(lambda: len(client.arrays) >= count + 3, 5.0, (diag,), "heartbeats")
    probes = client.latest()[PREFIX + "probes"]
    assert float(values(probes)["last_block_age_s"]) > 1.0
    assert probes.level == DiagnosticStatus.WARN and "no probe data for" in probes.message

    for proc in (diag, broken):
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 0
        log = proc.log_path.read_text()
        assert "Traceback" not in log, log[-2000:]


def test_startup_errors_exit_2_with_one_line(spawn_process, tmp_path) -> None:
    (tmp_path / "raises_on_import.py").write_text("raise RuntimeError('no import today')\n")
    env = {"PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO_ROOT)])}
    cases = {
        "out of range": (["-p", "window_revolutions:=2"],
                         "window_revolutions = 2 is outside the allowed range [4, 256]"),
        "integer for a double": (["-p", "first_natural_hz:=31"], "first_natural_hz:=31.0"),
        "one set-point": (["-p", "alert_um:=50.0"], "give both set-points or neither"),
        "cross-field": (["-p", "rules.whirl_ratio_max:=0.3"], "rules.whirl_ratio_max = 0.3"),
        "station": (["-p", "monitored_station:=disk_z"], "monitored_station = 'disk_z'"),
        "missing classifier": (["-p", "classifier:=no_such_module:classify"], "no_such_module"),
        "classifier import fails": (["-p", "classifier:=raises_on_import:classify"],
                                    "no import today"),
    }
    procs = {what: spawn_process(["diagnostics", "--ros-args", *args], env=env)
             for what, (args, _) in cases.items()}
    for what, proc in procs.items():
        assert proc.wait(timeout=30) == 2, (what, proc.log_path.read_text())
        lines = [line for line in proc.log_path.read_text().splitlines() if line.strip()]
        assert len(lines) == 1, (what, lines)
        assert lines[0].startswith("rotor_diagnostics: ") and cases[what][1] in lines[0], \
            (what, lines)


# --- pure parts -------------------------------------------------------------------------

def _defaults() -> dict[str, object]:
    return {p.name: p.default for p in ALL_PARAMETERS}


def test_parameter_defaults_are_the_pipeline_defaults_and_every_rule_is_exposed() -> None:
    assert settings_from_parameters(_defaults()) == DiagnosticsSettings()
    exposed = {p.name for p in ALL_PARAMETERS}
    assert {RULE_PREFIX + f.name for f in fields(RuleThresholds)} <= exposed
    for p in ALL_PARAMETERS:
        assert p.description, p.name
        d = descriptor(p)
        if p.low is not None:
            assert d.integer_range or d.floating_point_range, p.name


def test_zero_means_none_and_the_shipped_file_is_valid() -> None:
    values = dict(_defaults(), first_natural_hz=31.0, alert_um=60.0, danger_um=120.0,
                  rub_clearance_um=0.0)
    s = settings_from_parameters(values)
    assert (s.first_natural_hz, s.alert_um, s.danger_um, s.rub_clearance_um) == \
        (31.0, 60.0, 120.0, None)
    shipped = yaml.safe_load(PARAMS_FILE.read_text())[PARAMS_KEY]["ros__parameters"]
    flat = dict(_defaults())
    for key, value in shipped.items():
        if isinstance(value, dict):
            flat.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            flat[key] = value
    names = {p.name for p in ALL_PARAMETERS}
    assert set(flat) == names, set(flat) - names   # no misspelt keys in the file
    for p in ALL_PARAMETERS:   # same ROS types as the declarations, or the node would not start
        assert type(flat[p.name]) is type(p.default), (p.name, flat[p.name])
    settings = settings_from_parameters(flat)
    assert settings.first_natural_hz == FIRST_NATURAL_HZ
    # The shipped rules, except that test_rig's only stator is at disk 2.
    assert settings.rules == replace(RuleThresholds(), rub_stations=("disk_c",))


def test_spectrum_layout_round_trips() -> None:
    freq = np.array([-20.0, -10.0, 0.0, 10.0, 20.0])
    amp = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    msg = spectrum_message(Spectrum(freq, amp))
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == \
        [(SPECTRUM_ROWS_LABEL, 2, 10), (SPECTRUM_BINS_LABEL, 5, 5)]
    back = decode_spectrum(msg)
    np.testing.assert_array_equal(back.frequency_hz, freq)
    np.testing.assert_array_equal(back.amplitude_um, amp)


def _rig_blocks(seconds: float):
    one_x = Component(order=1, forward_um=40.0, reverse_um=10.0)
    motions = {s: PlaneMotion((one_x,)) for s in STATIONS}
    return SyntheticRig(planes=motions, speed_points=((0.0, 3600.0),), noise_um=0.3).blocks(seconds)


@pytest.mark.parametrize("answer, error", [
    (RuntimeError("boom"), "RuntimeError: boom"),
    ("oil_whip", "TypeError: returned str, not a Verdict"),
])
def test_a_failing_classifier_makes_windows_unknown_and_is_counted(monkeypatch, tmp_path,
                                                                   answer, error) -> None:
    name = f"user_rules_{type(answer).__name__.lower()}"   # one module per case: imports are cached
    module = tmp_path / f"{name}.py"
    body = f"raise RuntimeError({str(answer)!r})" if isinstance(answer, Exception) \
        else f"return {answer!r}"
    module.write_text(f"def classify(features, context):\n    {body}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    health = ClassifierHealth()
    pipeline = Monitor(DiagnosticsSettings(), classifier_factory(f"{name}:classify", health)).pipeline
    out = [a for b in _rig_blocks(2.0) if (a := pipeline.process(b)) is not None]
    assert out and all(a.condition == "unknown" for a in out)
    assert health.errors == len(out) and error in health.last_error
    assert health.last_failed_window_s == out[-1].features.time_s
    assert "failed" in out[-1].status("condition").message
    assert out[-1].status("vibration level").level != Level.STALE   # the rest is still judged


def test_the_shipped_rules_run_guarded_and_judge_normally() -> None:
    health = ClassifierHealth()
    pipeline = Monitor(replace(DiagnosticsSettings(), first_natural_hz=31.0),
                       classifier_factory("", health)).pipeline
    out = [a for b in _rig_blocks(2.0) if (a := pipeline.process(b)) is not None]
    assert out[-1].condition == "normal" and health.errors == 0
    assert isinstance(pipeline.classifier.update(out[-1].features), Verdict)
