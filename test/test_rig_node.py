"""The `rig_sim` node as a user sees it: topics, parameters, services, start-up errors.

The node runs as a subprocess (``python -m rotor_rig_sim.ros.node``, as ``ros2 run`` would run
the console script) on this session's isolated DDS domain; an in-test rclpy node in its own
context subscribes and calls the services. Pure parts (scenario loading and playing, block
pacing) are tested directly. The first start of a node may compile numba kernels (~10 s),
so readiness waits are generous; nothing sleeps blindly.
"""

from __future__ import annotations

import math
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from rotor_rig_sim.tools.demo import PHASES, PhaseStats, Snapshot, print_summary, \
    strongest_subsynchronous
from rotor_rig_sim.ros.node import Pacer
from rotor_diagnostics.core.stream import CHANNEL_LABEL, CHANNELS, decode_message
from rotor_rig_sim.core.scenario import ScenarioError, ScenarioPlayer, load_scenario, \
    scenario_from_dict

NODE = ["-m", "rotor_rig_sim.ros.node", "--ros-args"]
READY_TIMEOUT_S = 90.0     # first start compiles the numba kernels
SERVICE_TIMEOUT_S = 20.0
SAMPLE_RATE_HZ = 10_000.0
BLOCK_SAMPLES = 200
PROBE_QOS = QoSProfile(depth=500, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.BEST_EFFORT)
REPO_ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ("paper_experiment_1", "paper_experiment_2", "paper_experiment_3", "run_up_4000")


def rig_args(**parameters: object) -> list[str]:
    """``--ros-args -p name:=value ...`` for the node (floats keep their decimal point)."""
    args = list(NODE)
    for name, value in parameters.items():
        text = repr(float(value)) if isinstance(value, float) else \
            str(value).lower() if isinstance(value, bool) else str(value)
        args += ["-p", f"{name}:={text}"]
    return args


class RigClient:
    """An in-test node that records what rig_sim publishes and calls its services."""

    def __init__(self, context: Context):
        self.node = Node("rig_test_client", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.blocks: list = []
        self.states: list[DiagnosticStatus] = []
        self.clock: list[float] = []
        # Best effort like the publisher, with room for a few seconds of blocks: a loaded
        # CI machine may not spin this process for a while.
        self.node.create_subscription(Float64MultiArray, "rotor/probes", self._on_probes,
                                      PROBE_QOS)
        self.node.create_subscription(DiagnosticArray, "rotor/rig_state", self._on_state, 50)
        self.node.create_subscription(Clock, "/clock", self._on_clock, 50)
        self.raw_layouts: list = []

    def _on_probes(self, msg: Float64MultiArray) -> None:
        self.raw_layouts.append([(d.label, d.size, d.stride) for d in msg.layout.dim])
        self.blocks.append(decode_message(msg))

    def _on_state(self, msg: DiagnosticArray) -> None:
        self.states.extend(msg.status)

    def _on_clock(self, msg: Clock) -> None:
        self.clock.append(msg.clock.sec + msg.clock.nanosec * 1e-9)

    def reset_records(self) -> None:
        self.blocks.clear()
        self.states.clear()
        self.clock.clear()
        self.raw_layouts.clear()

    def spin_until(self, condition: Callable[[], bool], timeout_s: float,
                   proc: subprocess.Popen | None = None, what: str = "condition") -> None:
        end = time.monotonic() + timeout_s
        while not condition():
            if proc is not None and proc.poll() is not None:
                pytest.fail(f"rig_sim exited with {proc.returncode} while waiting for {what}:\n"
                            + proc.log_path.read_text()[-3000:])
            if time.monotonic() > end:
                pytest.fail(f"timed out after {timeout_s:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def wait_ready(self, proc: subprocess.Popen) -> None:
        self.spin_until(lambda: len(self.blocks) >= 2 and len(self.states) >= 2, READY_TIMEOUT_S,
                        proc, "the first probe blocks and rig states")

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

    def set_parameters(self, *params: ParameterMsg) -> list:
        reply = self.call(SetParameters, "/rig_sim/set_parameters",
                          SetParameters.Request(parameters=list(params)))
        return list(reply.results)

    def set_atomically(self, *params: ParameterMsg):
        reply = self.call(SetParametersAtomically, "/rig_sim/set_parameters_atomically",
                          SetParametersAtomically.Request(parameters=list(params)))
        return reply.result

    def get_parameters(self, *names: str) -> dict[str, object]:
        reply = self.call(GetParameters, "/rig_sim/get_parameters",
                          GetParameters.Request(names=list(names)))
        return {name: _value(v) for name, v in zip(names, reply.values)}

    def latest_values(self) -> dict[str, str]:
        return {kv.key: kv.value for kv in self.states[-1].values}

    def wait_for_state(self, condition: Callable[[dict[str, str]], bool], timeout_s: float,
                       proc: subprocess.Popen, what: str) -> dict[str, str]:
        """The values of the first rig state from now on that meets `condition`.

        States published before a change may still be on their way: this looks at every
        state that arrives instead of only the next one.
        """
        cursor = len(self.states)
        found: list[dict[str, str]] = []

        def arrived() -> bool:
            nonlocal cursor
            while cursor < len(self.states) and not found:
                values = {kv.key: kv.value for kv in self.states[cursor].values}
                cursor += 1
                if condition(values):
                    found.append(values)
            return bool(found)

        self.spin_until(arrived, timeout_s, proc, what)
        return found[0]

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


def _value(value: ParameterValue) -> object:
    return {ParameterType.PARAMETER_DOUBLE: value.double_value,
            ParameterType.PARAMETER_INTEGER: value.integer_value,
            ParameterType.PARAMETER_STRING: value.string_value,
            ParameterType.PARAMETER_BOOL: value.bool_value}.get(value.type)


def double(name: str, value: float) -> ParameterMsg:
    return ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                        double_value=value))


def integer(name: str, value: int) -> ParameterMsg:
    return ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_INTEGER,
                                                        integer_value=value))


def string(name: str, value: str) -> ParameterMsg:
    return ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                        string_value=value))


@pytest.fixture
def client() -> Iterator[RigClient]:
    context = Context()
    rclpy.init(context=context)
    rig_client = RigClient(context)
    yield rig_client
    rig_client.close()
    rclpy.shutdown(context=context)


def contiguous_run(blocks: list) -> list:
    """The longest run of received blocks whose sample times follow on without a gap."""
    best: list = []
    run: list = []
    dt = 1.0 / SAMPLE_RATE_HZ
    for block in blocks:
        if run and abs(block.time_s[0] - (run[-1].time_s[-1] + dt)) > 0.1 * dt:
            run = []
        run.append(block)
        if len(run) > len(best):
            best = list(run)
    return best


# --- the node, end to end ---------------------------------------------------------------

def test_real_time_blocks_layout_keyphasor_and_clean_exit(spawn_process, client) -> None:
    proc = spawn_process(rig_args(speed_rpm=1800.0, realtime_factor=1.0))
    client.wait_ready(proc)
    client.reset_records()
    wall_start = time.monotonic()
    client.spin_for(3.0)
    wall = time.monotonic() - wall_start

    assert client.raw_layouts, "no probe blocks in 3 s"
    for dims in client.raw_layouts:
        assert dims == [(CHANNEL_LABEL, len(CHANNELS), len(CHANNELS) * BLOCK_SAMPLES),
                        ("sample", BLOCK_SAMPLES, BLOCK_SAMPLES)]
    for block in client.blocks:
        assert np.isfinite(block.displacement_um).all() and np.isfinite(block.time_s).all()
        np.testing.assert_allclose(np.diff(block.time_s), 1.0 / SAMPLE_RATE_HZ, rtol=1e-6)
        assert set(np.unique(block.keyphasor)) <= {0.0, 1.0}
    # Paced by the wall clock: 10000 samples per wall second (loose: shared CI machines).
    samples = sum(b.n_samples for b in client.blocks)
    assert 0.8 * SAMPLE_RATE_HZ * wall < samples < 1.2 * SAMPLE_RATE_HZ * wall, (samples, wall)
    # Sample times follow on: 10000 samples per sim second, 30 keyphasor pulses at 1800 r/min.
    run = contiguous_run(client.blocks)
    span_s = run[-1].time_s[-1] - run[0].time_s[0] + 1.0 / SAMPLE_RATE_HZ
    assert span_s >= 2.0, f"only {span_s:.2f} s of gap-free blocks"
    assert sum(b.n_samples for b in run) == pytest.approx(SAMPLE_RATE_HZ * span_s, abs=0.5)
    pulses = sum(int(b.keyphasor.sum()) for b in run)
    assert abs(pulses - 1800.0 / 60.0 * span_s) <= 1.0, (pulses, span_s)

    state = client.states[-1]
    assert state.name == "rig_sim: state" and state.hardware_id == "test_rig"
    assert state.level == DiagnosticStatus.OK
    values = client.latest_values()
    for key in ("speed_rpm", "journal_eccentricity_a", "journal_eccentricity_d",
                "disk_b_radius_um", "disk_c_radius_um", "rub_contact_b", "rub_contact_c",
                "rub_force_b_n", "rub_force_c_n", "bearing_contact", "stator_stiffness",
                "disk1_eccentricity", "disk2_eccentricity", "rub_clearance", "rub_friction",
                "speed_ramp_rpm_per_s", "probe_noise_um", "speed_target_rpm"):
        assert key in values, key
    assert float(values["speed_rpm"]) == pytest.approx(1800.0)
    assert values["rub_contact_c"] in ("true", "false")
    assert len(client.states) >= 10 * wall, "rotor/rig_state below 10 Hz"

    proc.send_signal(2)  # SIGINT, as Ctrl-C
    assert proc.wait(timeout=10) == 0
    log = proc.log_path.read_text()
    assert "Traceback" not in log and "Error" not in log, log[-2000:]


def test_live_parameters_rejections_reset_and_clock(spawn_process, client) -> None:
    proc = spawn_process(rig_args(speed_rpm=1800.0, realtime_factor=5.0, publish_clock=True))
    client.wait_ready(proc)

    # Accepted live changes, through the real SetParameters service (an integer is a number).
    results = client.set_parameters(double("stator_stiffness", 2.5e5),
                                    double("disk2_eccentricity", 0.15e-3),
                                    integer("speed_ramp_rpm_per_s", 600))
    assert [r.successful for r in results] == [True, True, True], [r.reason for r in results]
    values = client.wait_for_state(
        lambda v: float(v["stator_stiffness"]) == pytest.approx(2.5e5), 10.0, proc,
        "the new stator_stiffness in rotor/rig_state")
    assert float(values["disk2_eccentricity"]) == pytest.approx(0.15e-3)
    assert float(values["speed_ramp_rpm_per_s"]) == pytest.approx(600.0)
    assert float(values["speed_rpm"]) == pytest.approx(1800.0)  # not reset by the change

    # Rejected values: the reason names the limit; nothing changes, the rig runs on.
    before = client.get_parameters("stator_stiffness", "disk2_eccentricity", "rub_clearance")
    time_before = float(client.latest_values()["sim_time_s"])
    bad = {
        "out of range": (double("stator_stiffness", 5e9), "1000000000"),
        "NaN": (double("disk2_eccentricity", math.nan), "0.002"),
        "text": (string("rub_clearance", "tight"), "DOUBLE"),
        "read-only": (double("realtime_factor", 2.0), "read-only"),
    }
    for what, (param, limit) in bad.items():
        (result,) = client.set_parameters(param)
        assert not result.successful, what
        assert limit in result.reason, (what, result.reason)
    atomic = client.set_atomically(double("stator_stiffness", 3e5), double("rub_clearance", 0.0))
    assert not atomic.successful and "rub_clearance" in atomic.reason
    assert client.get_parameters("stator_stiffness", "disk2_eccentricity", "rub_clearance") == before
    later = client.wait_for_state(lambda v: float(v["sim_time_s"]) > time_before + 1.0, 20.0, proc,
                                  "the rig to run on after the rejections")
    assert float(later["stator_stiffness"]) == pytest.approx(2.5e5)
    assert float(later["disk2_eccentricity"]) == pytest.approx(0.15e-3)
    assert float(later["rub_clearance"]) == pytest.approx(2.0e-3)
    assert float(later["speed_rpm"]) == pytest.approx(1800.0)

    # /clock follows the probes' sim time.
    client.reset_records()
    client.spin_until(lambda: len(client.clock) >= 5 and client.blocks, 10.0, proc, "/clock")
    assert all(b > a for a, b in zip(client.clock, client.clock[1:]))
    assert abs(client.clock[-1] - client.blocks[-1].time_s[-1]) < 1.0

    # Reset: the rotor restarts from rest and runs up at 600 r/min/s; sim time goes on.
    time_before = float(client.latest_values()["sim_time_s"])
    reply = client.call(Trigger, "/rig_sim/reset", Trigger.Request())
    assert reply.success, reply.message
    restarted = client.wait_for_state(lambda v: float(v["speed_rpm"]) < 1000.0, 30.0, proc,
                                      "the rotor restarted from rest")
    assert float(restarted["sim_time_s"]) > time_before
    client.wait_for_state(lambda v: float(v["speed_rpm"]) > 1799.0, 60.0, proc,
                          "the run-up after reset")
    assert all(np.isfinite(b.displacement_um).all() for b in client.blocks)
    times = [t for b in client.blocks for t in (b.time_s[0], b.time_s[-1])]
    assert all(b > a for a, b in zip(times, times[1:])), "sample time went back at reset"


def test_scenario_steps_are_applied_as_parameters(spawn_process, client, tmp_path) -> None:
    scenario = tmp_path / "stiffen.yaml"
    scenario.write_text(yaml.safe_dump({
        "name": "stiffen",
        "steps": [{"at_s": 0.0, "set": {"speed_rpm": 1800}},
                  {"at_s": 1.0, "set": {"stator_stiffness": 4.0e5, "rub_friction": 0.2}}],
    }))
    proc = spawn_process(rig_args(scenario_file=str(scenario), realtime_factor=0.0,
                                  sample_rate_hz=5000.0, block_period_s=0.04))
    client.wait_ready(proc)
    block = client.blocks[-1]
    assert block.n_samples == 200  # 0.04 s at the overridden 5 kHz
    np.testing.assert_allclose(np.diff(block.time_s), 1.0 / 5000.0, rtol=1e-6)
    client.spin_until(lambda: float(client.latest_values()["sim_time_s"]) > 1.1, 30.0, proc,
                      "sim time past the second step")
    assert client.get_parameters("speed_rpm", "stator_stiffness", "rub_friction") == {
        "speed_rpm": 1800.0, "stator_stiffness": 4.0e5, "rub_friction": 0.2}
    values = client.latest_values()
    assert float(values["stator_stiffness"]) == pytest.approx(4.0e5)
    assert values["scenario_steps_applied"] == "2/2"
    # Ctrl-C in the middle of an unpaced batch of blocks exits cleanly too.
    proc.send_signal(2)
    assert proc.wait(timeout=10) == 0
    assert "Traceback" not in proc.log_path.read_text()


def test_startup_errors_exit_2_with_one_line(spawn_process, tmp_path) -> None:
    bad_config = tmp_path / "bad_rig.yaml"
    config = yaml.safe_load((REPO_ROOT / "config" / "test_rig.yaml").read_text())
    config["bearing"]["clearance_m"] = -1.0
    bad_config.write_text(yaml.safe_dump(config))
    bad_scenario = tmp_path / "bad_scenario.yaml"
    bad_scenario.write_text("steps:\n  - {at_s: 1.0, set: {rub_clearance: 5.0}}\n")
    cases = {
        "missing config": (rig_args(config_file="/nonexistent/rig.yaml"), "/nonexistent/rig.yaml"),
        "invalid config": (rig_args(config_file=str(bad_config)), "bearing.clearance_m"),
        "invalid scenario": (rig_args(scenario_file=str(bad_scenario)), "steps[0].set.rub_clearance"),
        "out-of-range value": (rig_args(speed_rpm=1e6), "speed_rpm"),
    }
    procs = {what: spawn_process(args) for what, (args, _) in cases.items()}
    for what, proc in procs.items():
        assert proc.wait(timeout=READY_TIMEOUT_S) == 2, (what, proc.log_path.read_text())
        lines = [line for line in proc.log_path.read_text().splitlines() if line.strip()]
        assert len(lines) == 1, (what, lines)
        assert lines[0].startswith("rig_sim: ") and cases[what][1] in lines[0], (what, lines)


# --- scenarios (pure) -------------------------------------------------------------------

@pytest.mark.parametrize("name", SCENARIOS)
def test_shipped_scenarios_load(name: str) -> None:
    scenario = load_scenario(name)
    assert scenario.name == name
    assert scenario.description and scenario.duration_s > scenario.steps[-1].at_s
    assert scenario.steps[0].at_s == 0.0 and "speed_rpm" in scenario.steps[0].changes


def test_paper_experiment_1_tightens_the_rub_bar_at_46_81_s() -> None:
    scenario = load_scenario("paper_experiment_1")
    player = ScenarioPlayer(scenario)
    assert [s.changes for s in player.due(0.0)] == [
        {"speed_rpm": 1800.0, "speed_ramp_rpm_per_s": 200.0, "rub_clearance": 2.0e-3}]
    assert player.due(46.80) == []
    (tighten,) = player.due(46.82)
    assert list(tighten.changes) == ["rub_clearance"] and tighten.changes["rub_clearance"] < 0.3e-3
    assert player.due(1e3) == [] and player.finished(61.81) and not player.finished(61.0)
    player.rewind()
    assert len(player.due(1e3)) == 2


@pytest.mark.parametrize("text, message", [
    ("steps: [{at_s: 1, set: {rub_clearance: 5}}]",
     "steps[0].set.rub_clearance: rub_clearance = 5 m is outside [1e-06, 0.1] m"),
    ("steps: [{at_s: 0, set: {speed_rpm: 1}}, {at_s: 1, set: {rub_clearence: 1e-4}}]",
     "steps[1].set.rub_clearence: unknown parameter"),
    ("steps: [{at_s: 2, set: {speed_rpm: 1}}, {at_s: 1, set: {speed_rpm: 2}}]",
     "steps[1].at_s = 1 s is not after steps[0].at_s = 2 s"),
    ("steps: [{at_s: -1, set: {speed_rpm: 1}}]", "steps[0].at_s = -1 s is outside"),
    ("steps: [{at_s: 0, set: {speed_rpm: fast}}]", "steps[0].set.speed_rpm: speed_rpm must be a number"),
    ("steps: [{at_s: 0, set: {speed_rpm: .nan}}]", "speed_rpm must be finite"),
    ("steps: [{at_s: 0, sett: {speed_rpm: 1}}]", "steps[0].sett: unknown key"),
    ("steps: [{at_s: 5, set: {speed_rpm: 1}}]\nend_s: 1", "end_s = 1 s is before the last step"),
    ("name: x", "steps: expected a non-empty list"),
])
def test_invalid_scenarios_name_step_field_and_limit(text: str, message: str) -> None:
    with pytest.raises(ScenarioError) as raised:
        scenario_from_dict(yaml.safe_load(text))
    assert message in str(raised.value)


def test_scenario_numbers_written_without_a_dot_are_numbers() -> None:
    scenario = scenario_from_dict(yaml.safe_load("steps: [{at_s: 0, set: {rub_clearance: 1e-4}}]"))
    assert scenario.steps[0].changes == {"rub_clearance": 1e-4}


def test_missing_scenario_names_where_it_looked() -> None:
    with pytest.raises(ScenarioError, match="scenario file 'no_such_scenario' not found"):
        load_scenario("no_such_scenario")


# --- pacing (pure) ----------------------------------------------------------------------

def test_pacer_catches_up_without_drift_and_drops_a_hopeless_backlog() -> None:
    pacer = Pacer(wall_period_s=0.02, now_s=100.0, max_lag_s=1.0)
    assert pacer.due(100.0) == 1
    pacer.produced()
    assert pacer.due(100.01) == 0
    assert pacer.due(100.095) == 4      # a late timer: blocks 1..4 are due
    for _ in range(4):
        pacer.produced()
    assert pacer.due(100.1) == 1        # block 5 at exactly 100.10: on schedule, no drift
    assert pacer.due(105.0) == 1 and pacer.dropped == 1   # 4.9 s behind: start again from now
    assert Pacer(0.0, 0.0).due(123.0) == Pacer.UNLIMITED


# --- demo helpers (pure) ----------------------------------------------------------------

def test_demo_finds_a_forward_half_speed_whirl_and_tabulates_phases() -> None:
    rate, speed_rpm = 10_000.0, 2600.0
    t = np.arange(10_000) / rate
    one_x = speed_rpm / 60.0
    orbit = 800.0 * np.exp(2j * np.pi * 0.48 * one_x * t) + 30.0 * np.exp(2j * np.pi * one_x * t) \
        + 200.0 * np.exp(-2j * np.pi * 0.48 * one_x * t)   # a weaker reverse line is not whirl
    hz, ratio, amplitude, one_x_um = strongest_subsynchronous(orbit, rate, speed_rpm)
    assert ratio == pytest.approx(0.48, abs=0.01) and hz > 0
    assert amplitude == pytest.approx(800.0, rel=0.05) and one_x_um == pytest.approx(30.0, rel=0.1)

    stats = PhaseStats(PHASES[1], start_s=13.0)
    stats.snapshots = [Snapshot(13.0 + k, speed_rpm, {s: 100.0 for s in
                                                      ("bearing_a", "disk_b", "disk_c", "bearing_d")},
                                hz, ratio, amplitude, one_x_um, 0.85, False, False)
                       for k in range(8)]
    lines: list[str] = []

    class Out:
        def write(self, text: str) -> None:
            lines.append(text)

    print_summary([stats], out=Out())
    table = "".join(lines).splitlines()
    assert len(table) == 3 and "C pk-pk um" in table[0] and PHASES[1].name in table[2]
    assert "0.48X" in table[2]
