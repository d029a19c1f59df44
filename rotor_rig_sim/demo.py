"""`make demo`: the simulated rig, driven live through its parameter services.

Starts the `rig_sim` node as its own process (as `ros2 run` would) on a private DDS domain
(random ROS_DOMAIN_ID, localhost discovery only), then plays the paper's story through the
standard SetParameters service while it watches `rotor/probes` and `rotor/rig_state`:
run up through the first critical, oil whirl at 2600 r/min, tighten the rub bar (the whirl
goes), retract it and run up to 4000 r/min (oil whip), tighten it again (the whip stays).
About once a second it prints sim time, speed, vibration pk-pk per probe station,
journal eccentricity and the strongest sub-synchronous component; contact events as they
happen; at the end a table per phase.

The phases are data (`PHASES`) and the summary is one function (`print_summary`), so
further processes (the diagnostics node) and columns can be added without changing the
flow: `start_processes` starts them, `PhaseStats.columns` reports them.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParametersAtomically
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray

from .probe_layout import STATIONS, LayoutError, decode_message

REALTIME_FACTOR = 3.0
READY_TIMEOUT_S = 120.0      # the first start compiles the numba kernels
PRINT_EVERY_S = 1.0          # wall seconds between live lines
WINDOW_S = 1.0               # sim seconds of probe data behind each figure
SETTLED_FRACTION = 0.5       # the summary uses the last half of each phase
STOP_GRACE_S = 10.0
OPEN_CLEARANCE_M = 2.0e-3    # test_rig's rub bar retracted
TIGHT_CLEARANCE_M = 0.05e-3  # tightened: inside the disk's static sag, permanent contact


@dataclass(frozen=True)
class Phase:
    """One step of the story: parameter changes at its start, then `duration_s` of sim time."""

    name: str
    duration_s: float
    changes: dict[str, float]
    expect: str


PHASES: tuple[Phase, ...] = (
    Phase("run-up to 2600 r/min", 13.0,
          {"speed_rpm": 2600.0, "speed_ramp_rpm_per_s": 200.0, "rub_clearance": OPEN_CLEARANCE_M},
          "1X peaks through the first critical (~1900 r/min)"),
    Phase("oil whirl at 2600 r/min", 8.0, {},
          "a forward whirl near 0.48X grows to ~2 mm"),
    Phase("rub bar tightened", 6.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "permanent rub contact; the whirl is gone within 1-2 s"),
    Phase("rub bar retracted, run-up to 4000 r/min", 8.0,
          {"rub_clearance": OPEN_CLEARANCE_M, "speed_rpm": 4000.0},
          "whirl returns and turns into whip locked near 31 Hz"),
    Phase("oil whip at 4000 r/min", 6.0, {},
          "whip near 31 Hz (~0.47X), much larger than 1X"),
    Phase("rub bar tightened at 4000 r/min", 6.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "the whip stays, with a smaller amplitude"),
)


@dataclass(frozen=True)
class Snapshot:
    """What one live line shows: figures over the last `WINDOW_S` of sim time."""

    time_s: float
    speed_rpm: float
    pkpk_um: dict[str, float]
    sub_hz: float
    sub_ratio: float
    sub_um: float
    one_x_um: float
    eccentricity: float
    rub: bool
    bearing_contact: bool


@dataclass
class PhaseStats:
    """Snapshots of one phase; `columns` summarises its settled part."""

    phase: Phase
    start_s: float
    snapshots: list[Snapshot] = field(default_factory=list)
    rub_fraction: list[float] = field(default_factory=list)
    bearing_contact_blocks: int = 0

    def columns(self) -> dict[str, str]:
        settled = [s for s in self.snapshots
                   if s.time_s >= self.start_s + SETTLED_FRACTION * self.phase.duration_s]
        settled = settled or self.snapshots[-1:]
        if not settled:
            return {"phase": self.phase.name}

        def median(values) -> float:
            return float(np.median(list(values)))

        cols = {
            "phase": self.phase.name,
            "r/min": f"{median(s.speed_rpm for s in settled):.0f}",
        }
        for station in STATIONS:
            cols[f"{station[-1].upper()} pk-pk um"] = f"{median(s.pkpk_um[station] for s in settled):.0f}"
        sub = median(s.sub_um for s in settled)
        cols["sub-sync at C"] = (f"{median(s.sub_hz for s in settled):.1f} Hz "
                                 f"{median(s.sub_ratio for s in settled):.2f}X {sub:.0f} um"
                                 if sub >= 10.0 else "-")
        cols["1X at C um"] = f"{median(s.one_x_um for s in settled):.0f}"
        cols["ecc max"] = f"{max(s.eccentricity for s in settled):.2f}"
        cols["rub %"] = f"{100.0 * (np.mean(self.rub_fraction) if self.rub_fraction else 0.0):.0f}"
        cols["shell contact"] = "yes" if self.bearing_contact_blocks else "no"
        return cols


def print_summary(stats: list[PhaseStats], out=sys.stdout) -> None:
    """One row per phase, columns from `PhaseStats.columns` (settled part of each phase)."""
    rows = [s.columns() for s in stats]
    headers = list(dict.fromkeys(key for row in rows for key in row))
    widths = {h: max(len(h), *(len(row.get(h, "")) for row in rows)) for h in headers}
    print("  ".join(h.ljust(widths[h]) for h in headers), file=out)
    print("  ".join("-" * widths[h] for h in headers), file=out)
    for row in rows:
        print("  ".join(row.get(h, "").ljust(widths[h]) for h in headers), file=out)


def strongest_subsynchronous(z: np.ndarray, sample_rate_hz: float, speed_rpm: float
                             ) -> tuple[float, float, float, float]:
    """(frequency Hz, ratio to 1X, amplitude µm, 1X amplitude µm) of the orbit x + j·y.

    The full spectrum separates forward (positive) from reverse whirl; the largest forward
    line between 0.1X and 0.9X is the whirl/whip candidate.
    """
    z = z - z.mean()
    window = np.hanning(z.size)
    spectrum = np.abs(np.fft.fft(z * window)) / window.sum()
    freqs = np.fft.fftfreq(z.size, 1.0 / sample_rate_hz)
    one_x = speed_rpm / 60.0
    if one_x <= 1.0:
        return 0.0, 0.0, 0.0, 0.0
    band = (freqs > 0.1 * one_x) & (freqs < 0.9 * one_x)
    near_one_x = np.abs(freqs - one_x) <= 2.0 * sample_rate_hz / z.size
    one_x_um = float(spectrum[near_one_x].max()) if near_one_x.any() else 0.0
    if not band.any():
        return 0.0, 0.0, 0.0, one_x_um
    i = int(np.argmax(np.where(band, spectrum, 0.0)))
    return float(freqs[i]), float(freqs[i] / one_x), float(spectrum[i]), one_x_um


class Watcher:
    """Subscribes to the rig, keeps the last second of probes and the latest ground truth."""

    def __init__(self, node: Node):
        self.node = node
        self.blocks: deque = deque()
        self.latest_state: dict[str, str] = {}
        self.state_count = 0
        self.layout_errors = 0
        self.events: list[str] = []
        self._contact = {"rub_contact_b": False, "rub_contact_c": False, "bearing_contact": False}
        self.stats: PhaseStats | None = None
        # Best effort as published, with room for a few seconds of blocks at realtime_factor > 1.
        node.create_subscription(Float64MultiArray, "rotor/probes", self._on_probes,
                                 QoSProfile(depth=200, history=HistoryPolicy.KEEP_LAST,
                                            reliability=ReliabilityPolicy.BEST_EFFORT))
        node.create_subscription(DiagnosticArray, "rotor/rig_state", self._on_state, 50)

    @property
    def time_s(self) -> float:
        return float(self.blocks[-1].time_s[-1]) if self.blocks else 0.0

    def _on_probes(self, msg: Float64MultiArray) -> None:
        try:
            block = decode_message(msg)
        except LayoutError as error:
            self.layout_errors += 1
            if self.layout_errors == 1:
                print(f"ignoring probe blocks with an unknown layout: {error}")
            return
        self.blocks.append(block)
        while self.blocks and block.time_s[-1] - self.blocks[0].time_s[0] > WINDOW_S:
            self.blocks.popleft()

    def _on_state(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name != "rig_sim: state":
                continue
            values = {kv.key: kv.value for kv in status.values}
            self.latest_state = values
            self.state_count += 1
            self._note_events(values)
            if self.stats is not None:
                self.stats.rub_fraction.append(float(values.get("rub_contact_fraction", 0.0)))
                self.stats.bearing_contact_blocks += values.get("bearing_contact") == "true"

    def _note_events(self, values: dict[str, str]) -> None:
        labels = {"rub_contact_b": "rub contact at disk B", "rub_contact_c": "rub contact at disk C",
                  "bearing_contact": "journal at the bearing shell"}
        for key, label in labels.items():
            now = values.get(key) == "true"
            if now != self._contact[key]:
                self._contact[key] = now
                self.events.append(f"  [{float(values.get('sim_time_s', 0.0)):6.2f} s] {label} "
                                   f"{'begins' if now else 'ends'}")

    def snapshot(self) -> Snapshot | None:
        if not self.blocks or not self.latest_state:
            return None
        blocks = list(self.blocks)
        displacement = np.concatenate([b.displacement_um for b in blocks], axis=1)
        times = np.concatenate([b.time_s for b in blocks])
        rate = 1.0 / float(np.median(np.diff(times))) if times.size > 1 else 1.0
        pkpk = {}
        for k, station in enumerate(STATIONS):
            pkpk[station] = float(max(np.ptp(displacement[2 * k]), np.ptp(displacement[2 * k + 1])))
        c = STATIONS.index("disk_c")
        speed = float(self.latest_state.get("speed_rpm", 0.0))
        sub_hz, ratio, sub_um, one_x = strongest_subsynchronous(
            displacement[2 * c] + 1j * displacement[2 * c + 1], rate, speed)
        ecc = max(float(self.latest_state.get("journal_eccentricity_a", 0.0)),
                  float(self.latest_state.get("journal_eccentricity_d", 0.0)))
        return Snapshot(self.time_s, speed, pkpk, sub_hz, ratio, sub_um, one_x, ecc,
                        self.latest_state.get("rub_contact_c") == "true"
                        or self.latest_state.get("rub_contact_b") == "true",
                        self.latest_state.get("bearing_contact") == "true")


def format_live(s: Snapshot) -> str:
    """One live line."""
    pkpk = " ".join(f"{station[-1].upper()} {s.pkpk_um[station]:5.0f}" for station in STATIONS)
    sub = f"{s.sub_hz:5.1f} Hz {s.sub_ratio:4.2f}X {s.sub_um:5.0f} um" if s.sub_um >= 10.0 \
        else f"{'-':>23}"
    flags = ("  RUB" if s.rub else "") + ("  SHELL" if s.bearing_contact else "")
    return (f"t {s.time_s:6.2f} s  {s.speed_rpm:5.0f} r/min  pk-pk um: {pkpk}  "
            f"sub-sync C: {sub}  1X {s.one_x_um:4.0f} um  ecc {s.eccentricity:.2f}{flags}")


def rig_command(realtime_factor: float) -> list[str]:
    """The rig node as `ros2 run` starts it: the installed script, else the module."""
    script = Path(sys.executable).parent / "rig_sim"
    base = [str(script)] if script.is_file() and os.access(script, os.X_OK) \
        else [sys.executable, "-m", "rotor_rig_sim.node"]
    return base + ["--ros-args", "-p", f"realtime_factor:={float(realtime_factor)!r}"]


def isolated_environment() -> dict[str, str]:
    """This process's environment on a private DDS domain, localhost only."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH", "")) if p)
    return env


def start_processes(env: dict[str, str], log_dir: Path, realtime_factor: float
                    ) -> dict[str, subprocess.Popen]:
    """Start the demo's nodes (the rig; later also the diagnostics), each with a log file."""
    processes = {}
    for name, command in (("rig_sim", rig_command(realtime_factor)),):
        log = open(log_dir / f"{name}.log", "w", encoding="utf-8")  # noqa: SIM115 (closed at stop)
        processes[name] = subprocess.Popen(command, env=env, stdin=subprocess.DEVNULL, stdout=log,
                                           stderr=subprocess.STDOUT, start_new_session=True)
        processes[name].log = log  # type: ignore[attr-defined]
    return processes


def stop_processes(processes: dict[str, subprocess.Popen]) -> None:
    """SIGINT each process (its clean Ctrl-C path), then SIGKILL what is left."""
    for proc in processes.values():
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in processes.values():
        try:
            proc.wait(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        proc.log.close()  # type: ignore[attr-defined]


class DemoError(RuntimeError):
    """The demo cannot go on (a node died or did not answer)."""


class Demo:
    """Drives the phases through the rig's parameter service and collects their stats."""

    def __init__(self, context: Context, processes: dict[str, subprocess.Popen], log_dir: Path):
        self.node = Node("rotor_demo", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.watcher = Watcher(self.node)
        self.processes = processes
        self.log_dir = log_dir
        self.client = self.node.create_client(SetParametersAtomically,
                                              "rig_sim/set_parameters_atomically")

    def _check_processes(self) -> None:
        for name, proc in self.processes.items():
            if proc.poll() is not None:
                tail = (self.log_dir / f"{name}.log").read_text(errors="replace")[-2000:]
                raise DemoError(f"{name} exited with code {proc.returncode}:\n{tail}")

    def _spin_until(self, condition, timeout_s: float, what: str) -> None:
        end = time.monotonic() + timeout_s
        while not condition():
            self._check_processes()
            if time.monotonic() > end:
                raise DemoError(f"timed out after {timeout_s:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def wait_ready(self) -> None:
        print("waiting for rig_sim (the first start compiles the model, ~10 s) ...", flush=True)
        self._spin_until(lambda: self.watcher.blocks and self.watcher.state_count > 0
                         and self.client.service_is_ready(), READY_TIMEOUT_S,
                         "the first probe blocks")

    def set_parameters(self, changes: dict[str, float]) -> None:
        if not changes:
            return
        request = SetParametersAtomically.Request(parameters=[
            ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                         double_value=float(value)))
            for name, value in changes.items()])
        future = self.client.call_async(request)
        self._spin_until(future.done, 20.0, "the parameter service")
        result = future.result().result
        if not result.successful:
            raise DemoError(f"rig_sim rejected {changes}: {result.reason}")

    def run(self, phases: tuple[Phase, ...]) -> list[PhaseStats]:
        self.wait_ready()
        results: list[PhaseStats] = []
        next_print = time.monotonic()
        for number, phase in enumerate(phases, 1):
            self.set_parameters(phase.changes)
            start = self.watcher.time_s
            stats = PhaseStats(phase, start)
            self.watcher.stats = stats
            results.append(stats)
            changes = ", ".join(f"{k} = {v:g}" for k, v in phase.changes.items()) or "no change"
            print(f"\n== phase {number}/{len(phases)} at {start:.2f} s: {phase.name} ({changes})"
                  f"\n   expect: {phase.expect}", flush=True)
            while self.watcher.time_s < start + phase.duration_s:
                self._check_processes()
                self.executor.spin_once(timeout_sec=0.05)
                for event in self.watcher.events:
                    print(event, flush=True)
                self.watcher.events.clear()
                if time.monotonic() >= next_print:
                    next_print = time.monotonic() + PRINT_EVERY_S
                    snap = self.watcher.snapshot()
                    if snap is not None:
                        stats.snapshots.append(snap)
                        print(format_live(snap), flush=True)
            snap = self.watcher.snapshot()
            if snap is not None:
                stats.snapshots.append(snap)
        self.watcher.stats = None
        return results

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


def main(argv: list[str] | None = None) -> int:
    """Run the demo; exit code 1 if a node fails, 0 otherwise (also on Ctrl-C)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--realtime-factor", type=float, default=REALTIME_FACTOR,
                        help=f"sim seconds per wall second (default {REALTIME_FACTOR:g})")
    args = parser.parse_args(argv)

    env = isolated_environment()
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    log_dir = Path(tempfile.mkdtemp(prefix="rotor_demo_"))
    print(f"rotor_monitoring demo on ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']} (localhost only); "
          f"node logs in {log_dir} (removed after a clean run)", flush=True)
    started = time.monotonic()
    processes = start_processes(env, log_dir, args.realtime_factor)
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    demo = Demo(context, processes, log_dir)
    code = 0
    try:
        results = demo.run(PHASES)
        print(f"\nsummary (settled last {100 * (1 - SETTLED_FRACTION):.0f} % of each phase; "
              f"{time.monotonic() - started:.0f} s wall):\n", flush=True)
        print_summary(results)
    except KeyboardInterrupt:
        print("\ninterrupted", flush=True)
    except DemoError as error:
        print(f"demo failed: {error}", file=sys.stderr)
        code = 1
    finally:
        demo.close()
        rclpy.shutdown(context=context)
        stop_processes(processes)
        if code == 0:
            shutil.rmtree(log_dir, ignore_errors=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
