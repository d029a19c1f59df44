"""`make demo`: the simulated rig and the monitor, live, driven through their parameter services.

Starts the two nodes as their own processes, as `ros2 run` would (the venv's `rig_sim` and
`diagnostics` scripts with `--ros-args --params-file config/rig_sim.yaml` and
`config/diagnostics.yaml`, plus a few overrides), on a private DDS domain (random
ROS_DOMAIN_ID, localhost discovery only). It then plays the paper's experiments through the
standard SetParameters services: run up through the first critical, light oil whirl at
2600 r/min, tighten the rub bar (the whirl goes), release it and run up to 4000 r/min (oil
whip), tighten it again (the whip stays). As an operator would, it also tells the monitor
the rub-bar gap it set (`rub_clearance_um`; without it a bar in permanent contact leaves
no spectral trace, see rotor_diagnostics.core.classifier).

While it runs it prints every change of `rotor/condition` with its evidence, and about
once a second a live line: sim time, speed, the condition, the evidence from `/diagnostics`
(strongest forward sub-synchronous line: frequency, ratio to 1X, amplitude; rub indicators;
ISO zones at the bearings), the vibration pk-pk at each probe station (from `rotor/probes`)
and the simulator's rub contact (from `rotor/rig_state`). At the end: one table of figures
per phase and one of verdicts, each phase's verdict (its last stable condition: the last
condition the monitor held for `STABLE_S` without a break) against the ground truth:

- *rub* from the **simulator's state**: `rotor/rig_state` `rub_contact_fraction` averaged
  over the phase's second half, rub when at least `RUB_MIN_FRACTION` (as the fault matrix);
- *whirl / whip* from the **phase's design** (`Phase.regime`): config/test_rig.yaml's
  documented regimes (whirl ~0.48X from ~2400 to ~3600 r/min, whip at 30-31 Hz from
  ~3800 r/min; the tightened bar removes the whirl, not the whip).

The live dashboard (`dashboard`, its URL printed at the start) serves the views of the
story on http://127.0.0.1:5006/ while it runs (`--dashboard-port`, 0 = none).

`--summary-json FILE` writes the same as JSON (phases, verdicts, truth, figures, the
condition timeline, the nodes' exit codes).

Timing: about 95 s of sim time; at the default real-time factor 3 (the rig paced; it holds
3-4 on two busy cores) that is 35-40 s of wall time with the start-up. The whip phase is
long (50 s) because the monitor judges the sub-synchronous line's trend over its
`history_s` (30 s): while the run-up's speed-tracking sightings are in that history it
calls the line at 4000 r/min whirl, and says whip only once they have aged out.

Exit code 0 when the demo ran, whether or not every phase agrees; 1 when a node fails to
start or dies. Ctrl-C (or SIGTERM) stops both nodes cleanly and exits 0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParametersAtomically
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray, String

from rotor_diagnostics.core.stream import STATIONS, LayoutError, decode_message

PACKAGE = "rotor_monitoring"
RIG_NODE = "rig_sim"
DIAG_NODE = "rotor_diagnostics"
DIAG_PREFIX = f"{DIAG_NODE}: "
REALTIME_FACTOR = 3.0
READY_TIMEOUT_S = 120.0      # the first start compiles the numba kernels
SERVICE_TIMEOUT_S = 20.0
PRINT_EVERY_S = 1.0          # wall seconds between live lines
WINDOW_S = 1.0               # sim seconds of probe data behind each pk-pk figure
SETTLED_FRACTION = 0.5       # figures and the rub truth use the last half of each phase
STABLE_S = 2.0               # a verdict: the last condition held this long (4 updates)
STOP_GRACE_S = 10.0
CONTACT_HOLD_S = 0.5         # sim seconds a contact change must last to be printed
RUB_MIN_FRACTION = 0.01      # truth: rub when ≥ 1 % of the settled samples touch (fault matrix)
OPEN_CLEARANCE_M = 2.0e-3    # test_rig's rub bar released
TIGHT_CLEARANCE_M = 0.05e-3  # tightened: inside the disk's static sag, permanent contact
NORMAL, UNKNOWN = "normal", "unknown"
CONDITION_ORDER = ("oil_whirl", "oil_whip", "rub")
MARKS = ["✓", "✗"]           # agree / disagree (plain letters where stdout cannot show them)


@dataclass(frozen=True)
class Phase:
    """One step of the story: parameter changes at its start, then `duration_s` of sim time.

    `changes` go to rig_sim, `monitor` to rotor_diagnostics (what the operator tells it);
    `regime` is the design truth for whirl/whip: `normal`, `oil_whirl` or `oil_whip`.
    """

    name: str
    duration_s: float
    changes: dict[str, float]
    expect: str
    regime: str = NORMAL
    monitor: dict[str, float] = field(default_factory=dict)


PHASES: tuple[Phase, ...] = (
    Phase("run-up through the critical to 2200 r/min", 14.0,
          {"speed_rpm": 2200.0, "speed_ramp_rpm_per_s": 200.0, "rub_clearance": OPEN_CLEARANCE_M},
          "1X peaks through the first critical (~1900 r/min); below the whirl threshold",
          NORMAL, {"rub_clearance_um": OPEN_CLEARANCE_M * 1e6}),
    Phase("light oil whirl at 2600 r/min", 12.0, {"speed_rpm": 2600.0},
          "a forward whirl near 0.48X grows within a few seconds", "oil_whirl"),
    Phase("rub bar tightened at 2600 r/min", 8.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "permanent rub contact; the whirl is gone within 1-2 s", NORMAL,
          {"rub_clearance_um": TIGHT_CLEARANCE_M * 1e6}),
    Phase("rub bar released, run-up to 4000 r/min", 50.0,
          {"rub_clearance": OPEN_CLEARANCE_M, "speed_rpm": 4000.0},
          "whirl returns, then whip locked near 31 Hz from ~3800 r/min", "oil_whip",
          {"rub_clearance_um": OPEN_CLEARANCE_M * 1e6}),
    Phase("rub bar tightened at 4000 r/min", 10.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "the whip stays, with a smaller amplitude", "oil_whip",
          {"rub_clearance_um": TIGHT_CLEARANCE_M * 1e6}),
)


def conditions_of(condition: str) -> frozenset[str]:
    """The set of faults in a condition string (`oil_whip+rub` → {oil_whip, rub})."""
    return frozenset(c for c in condition.split("+") if c and c not in (NORMAL, UNKNOWN))


def condition_text(faults: frozenset[str] | set[str]) -> str:
    """The condition string of a fault set, in the node's order (`oil_whirl+oil_whip+rub`)."""
    return "+".join(c for c in CONDITION_ORDER if c in faults) or NORMAL


# --------------------------------------------------------------------------- figures
@dataclass(frozen=True)
class Snapshot:
    """What one live line shows. pk-pk over the last `WINDOW_S` of probe data; the
    sub-synchronous line and 1X from the monitor's evidence (or the demo's own spectrum)."""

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
    condition: str = ""
    rub_indicators: str = ""
    zones: str = ""


@dataclass
class PhaseStats:
    """What one phase saw; `columns` summarises its settled part (figures)."""

    phase: Phase
    start_s: float
    snapshots: list[Snapshot] = field(default_factory=list)
    rub_fraction: list[tuple[float, float]] = field(default_factory=list)
    bearing_contact_blocks: int = 0
    end_s: float | None = None

    @property
    def settled_from_s(self) -> float:
        return self.start_s + SETTLED_FRACTION * self.phase.duration_s

    def settled_snapshots(self) -> list[Snapshot]:
        settled = [s for s in self.snapshots if s.time_s >= self.settled_from_s]
        return settled or self.snapshots[-1:]

    def settled_rub_fraction(self) -> float:
        values = [f for t, f in self.rub_fraction if t >= self.settled_from_s] or \
            [f for _, f in self.rub_fraction[-1:]]
        return float(np.mean(values)) if values else 0.0

    def figures(self) -> dict[str, float]:
        """Medians over the settled part (µm, Hz, r/min), for --summary-json."""
        settled = self.settled_snapshots()

        def median(values) -> float | None:
            values = [v for v in values if math.isfinite(v)]
            return round(float(np.median(values)), 3) if values else None

        out = {"speed_rpm": median(s.speed_rpm for s in settled),
               "subsync_hz": median(s.sub_hz for s in settled),
               "subsync_ratio": median(s.sub_ratio for s in settled),
               "subsync_um": median(s.sub_um for s in settled),
               "one_x_um": median(s.one_x_um for s in settled)}
        for station in STATIONS:
            out[f"{station}_pk_pk_um"] = median(s.pkpk_um[station] for s in settled)
        return out

    def columns(self) -> dict[str, str]:
        settled = self.settled_snapshots()
        if not settled:
            return {"phase": self.phase.name}

        def median(values) -> float:
            values = [v for v in values if math.isfinite(v)]
            return float(np.median(values)) if values else float("nan")

        cols = {
            "phase": self.phase.name,
            "r/min": f"{median(s.speed_rpm for s in settled):.0f}",
        }
        for station in STATIONS:
            cols[f"{station[-1].upper()} pk-pk um"] = \
                f"{median(s.pkpk_um[station] for s in settled):.0f}"
        sub = median(s.sub_um for s in settled)
        cols["sub-sync at C"] = (f"{median(s.sub_hz for s in settled):.1f} Hz "
                                 f"{median(s.sub_ratio for s in settled):.2f}X {sub:.0f} um"
                                 if sub >= 10.0 else "-")
        cols["1X at C um"] = f"{median(s.one_x_um for s in settled):.0f}"
        cols["ecc max"] = f"{max(s.eccentricity for s in settled):.2f}"
        cols["rub %"] = f"{100.0 * self.settled_rub_fraction():.0f}"
        cols["shell contact"] = "yes" if self.bearing_contact_blocks else "no"
        return cols


def print_table(rows: list[dict[str, str]], out=None) -> None:
    """Rows of equal keys as aligned columns (first row's keys and later ones, in order)."""
    out = out or sys.stdout
    headers = list(dict.fromkeys(key for row in rows for key in row))
    widths = {h: max(len(h), *(len(row.get(h, "")) for row in rows)) for h in headers}
    print("  ".join(h.ljust(widths[h]) for h in headers).rstrip(), file=out)
    print("  ".join("-" * widths[h] for h in headers), file=out)
    for row in rows:
        print("  ".join(row.get(h, "").ljust(widths[h]) for h in headers).rstrip(), file=out)


def print_summary(stats: list[PhaseStats], out=None) -> None:
    """One row per phase, columns from `PhaseStats.columns` (settled part of each phase)."""
    print_table([s.columns() for s in stats], out)


def strongest_subsynchronous(z: np.ndarray, sample_rate_hz: float, speed_rpm: float
                             ) -> tuple[float, float, float, float]:
    """(frequency Hz, ratio to 1X, amplitude µm, 1X amplitude µm) of the orbit x + j·y.

    The full spectrum separates forward (positive) from reverse whirl; the largest forward
    line between 0.1X and 0.9X is the whirl/whip candidate. The demo's own check, used for
    the live line while the monitor has no analysis window yet.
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


def _float(values: dict[str, str], key: str) -> float:
    try:
        return float(values.get(key, "nan"))
    except ValueError:
        return float("nan")


# --------------------------------------------------------------------------- verdicts
@dataclass(frozen=True)
class ConditionChange:
    """`rotor/condition` changed to `condition` at sim time `time_s` (the monitor's stamp)."""

    time_s: float
    condition: str
    previous: str | None
    speed_rpm: float
    message: str


def segments(timeline: list[ConditionChange], start_s: float, end_s: float
             ) -> list[tuple[str, float, float]]:
    """(condition, from, to) of the timeline clipped to `start_s`..`end_s`, merged."""
    out: list[tuple[str, float, float]] = []
    for i, change in enumerate(timeline):
        until = timeline[i + 1].time_s if i + 1 < len(timeline) else end_s
        a, b = max(change.time_s, start_s), min(until, end_s)
        if b <= a:
            continue
        if out and out[-1][0] == change.condition:
            out[-1] = (change.condition, out[-1][1], b)
        else:
            out.append((change.condition, a, b))
    return out


def held_durations(timeline: list[ConditionChange], start_s: float, end_s: float
                   ) -> dict[str, float]:
    """Sim seconds each condition was held between `start_s` and `end_s`."""
    held: dict[str, float] = {}
    for condition, a, b in segments(timeline, start_s, end_s):
        held[condition] = held.get(condition, 0.0) + (b - a)
    return held


def last_stable(timeline: list[ConditionChange], start_s: float, end_s: float,
                stable_s: float) -> str | None:
    """The last condition held for at least `stable_s` without a break within the span."""
    for condition, a, b in reversed(segments(timeline, start_s, end_s)):
        if b - a >= stable_s - 1e-9:
            return condition
    return None


@dataclass(frozen=True)
class PhaseVerdict:
    """One phase's verdict against its ground truth."""

    number: int
    name: str
    start_s: float
    end_s: float
    settled_from_s: float
    speed_rpm: float
    seen: list[str]
    held_s: dict[str, float]
    verdict: str
    dominant: str
    last: str
    design: str
    rub_contact_fraction: float
    truth: str

    @property
    def agree(self) -> bool:
        return conditions_of(self.verdict) == conditions_of(self.truth) and \
            self.verdict != UNKNOWN

    def row(self) -> dict[str, str]:
        return {"#": str(self.number), "phase": self.name, "r/min": f"{self.speed_rpm:.0f}",
                "conditions seen (phase)": " > ".join(self.seen) or "-",
                "verdict": self.verdict,
                "design: whirl/whip": self.design,
                "sim: rub contact": f"{100.0 * self.rub_contact_fraction:.0f} %",
                "truth": self.truth, "agree": MARKS[0] if self.agree else MARKS[1]}

    def as_dict(self) -> dict[str, Any]:
        return {"number": self.number, "name": self.name, "start_s": self.start_s,
                "end_s": self.end_s, "settled_from_s": self.settled_from_s,
                "speed_rpm": self.speed_rpm, "conditions_seen": self.seen,
                "held_s": self.held_s, "verdict": self.verdict, "dominant": self.dominant,
                "last": self.last,
                "truth": {"condition": self.truth, "whirl_whip_from_design": self.design,
                          "rub_from_simulator": RUB_MIN_FRACTION <= self.rub_contact_fraction,
                          "rub_contact_fraction": self.rub_contact_fraction},
                "agree": self.agree}


def judge_phase(number: int, stats: PhaseStats, timeline: list[ConditionChange]) -> PhaseVerdict:
    """One phase's verdict and its truth.

    The verdict is the last condition the monitor held for `STABLE_S` within the phase (its
    "last stable" condition); without one, the condition held longest over the settled part.
    """
    end = stats.end_s if stats.end_s is not None else stats.start_s + stats.phase.duration_s
    held = held_durations(timeline, stats.settled_from_s, end)
    dominant = max(held, key=lambda c: (held[c], c != UNKNOWN)) if held else UNKNOWN
    verdict = last_stable(timeline, stats.start_s, end, STABLE_S) or dominant
    seen = [c for c, _, _ in segments(timeline, stats.start_s, end)]
    last = seen[-1] if seen else UNKNOWN
    rub_fraction = stats.settled_rub_fraction()
    truth = set(conditions_of(stats.phase.regime))
    if rub_fraction >= RUB_MIN_FRACTION:
        truth.add("rub")
    settled = stats.settled_snapshots()
    speed = float(np.median([s.speed_rpm for s in settled])) if settled else float("nan")
    return PhaseVerdict(number, stats.phase.name, stats.start_s, end, stats.settled_from_s,
                        speed, seen, {k: round(v, 3) for k, v in held.items()}, verdict,
                        dominant, last, stats.phase.regime, rub_fraction, condition_text(truth))


def print_verdicts(verdicts: list[PhaseVerdict], out=None) -> None:
    """The verdict table and the count of phases that agree with the truth."""
    out = out or sys.stdout
    print_table([v.row() for v in verdicts], out)
    agree = sum(v.agree for v in verdicts)
    print(f"\nphases that agree with the truth: {agree} of {len(verdicts)}", file=out)
    for v in verdicts:
        if not v.agree:
            held = ", ".join(f"{c} {s:.1f} s" for c, s in sorted(v.held_s.items(),
                                                                key=lambda kv: -kv[1]))
            print(f"  {MARKS[1]} phase {v.number} ({v.name}): the monitor said {v.verdict}, "
                  f"the truth is {v.truth} (held over the phase's last half: "
                  f"{held or 'nothing'})", file=out)


TRUTH_NOTE = (
    "verdict: the last condition the monitor (rotor/condition) held for at least "
    f"{STABLE_S:g} s of sim time within the phase. truth: rub from the SIMULATOR'S STATE "
    "(rotor/rig_state rub_contact_fraction averaged over the phase's last "
    f"{100 * (1 - SETTLED_FRACTION):.0f} %, rub when >= {100 * RUB_MIN_FRACTION:g} %); "
    "whirl/whip from the PHASE'S DESIGN (test_rig's documented regimes: whirl ~0.48X from "
    "~2400 to ~3600 r/min, whip at 30-31 Hz from ~3800 r/min; the tightened bar removes the "
    "whirl, not the whip).")


# --------------------------------------------------------------------------- ROS side
class Watcher:
    """Subscribes to both nodes: probes (pk-pk), rig truth, /diagnostics and rotor/condition."""

    def __init__(self, node: Node):
        self.node = node
        self.blocks: deque = deque()
        self.latest_state: dict[str, str] = {}
        self.state_count = 0
        self.layout_errors = 0
        self.events: list[str] = []
        self.truth: list[tuple[float, float, bool]] = []   # (sim time, rub fraction, shell)
        self.diag: dict[str, tuple[int, str, dict[str, str]]] = {}
        self.diag_count = 0
        self.assessment_time_s: float | None = None
        self.assessment_condition = ""
        self.condition: str | None = None
        self.condition_count = 0
        self.timeline: list[ConditionChange] = []
        self.rejudging = ""          # set while the monitor's settings are being changed
        self.achieved_rtf: list[float] = []
        self._contact = {"rub": False, "bearing_contact": False}
        self._contact_since = {"rub": None, "bearing_contact": None}
        # Best effort as published, with room for a few seconds of blocks at realtime_factor > 1.
        node.create_subscription(Float64MultiArray, "rotor/probes", self._on_probes,
                                 QoSProfile(depth=200, history=HistoryPolicy.KEEP_LAST,
                                            reliability=ReliabilityPolicy.BEST_EFFORT))
        node.create_subscription(DiagnosticArray, "rotor/rig_state", self._on_state, 50)
        # /diagnostics before rotor/condition: the node publishes them in that order, so the
        # condition's sim time (the assessment's `time_s`) is known when the condition comes.
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)
        node.create_subscription(String, "rotor/condition", self._on_condition,
                                 QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                                            durability=DurabilityPolicy.TRANSIENT_LOCAL))

    @property
    def time_s(self) -> float:
        """Sim time of the latest probe sample received."""
        return float(self.blocks[-1].time_s[-1]) if self.blocks else 0.0

    @property
    def speed_rpm(self) -> float:
        return _float(self.latest_state, "speed_rpm")

    def status(self, check: str) -> tuple[int, str, dict[str, str]]:
        return self.diag.get(check, (-1, "", {}))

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
            t = _float(values, "sim_time_s")
            achieved = _float(values, "achieved_realtime_factor")
            if math.isfinite(achieved):
                self.achieved_rtf.append(achieved)
            fraction = _float(values, "rub_contact_fraction")
            self._note_contact("rub", values.get("rub_contact_b") == "true"
                               or values.get("rub_contact_c") == "true", t)
            self._note_contact("bearing_contact", values.get("bearing_contact") == "true", t)
            self.truth.append((t, fraction if math.isfinite(fraction) else 0.0,
                               values.get("bearing_contact") == "true"))

    def _note_contact(self, key: str, now: bool, t: float) -> None:
        """Print a contact change once it has lasted `CONTACT_HOLD_S` (intermittent contact
        of a whirl running around the bar would otherwise print every block)."""
        if now == self._contact[key]:
            self._contact_since[key] = None
            return
        since = self._contact_since[key]
        if since is None:
            self._contact_since[key] = t
            return
        if t - since >= CONTACT_HOLD_S:
            self._contact[key] = now
            self._contact_since[key] = None
            label = {"rub": "simulator: rub contact at the bar",
                     "bearing_contact": "simulator: journal at the bearing shell"}[key]
            self.events.append(f"  [{since:6.2f} s] {label} {'begins' if now else 'ends'}")

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        mine = {s.name[len(DIAG_PREFIX):]: (s.level[0] if isinstance(s.level, bytes) else
                                            int(s.level), s.message,
                                            {kv.key: kv.value for kv in s.values})
                for s in msg.status if s.name.startswith(DIAG_PREFIX)}
        if not mine:
            return
        self.diag_count += 1
        self.diag = mine
        condition = mine.get("condition")
        if condition is not None:
            t = _float(condition[2], "time_s")
            if math.isfinite(t):
                self.assessment_time_s = t
                self.assessment_condition = condition[2].get("condition", "")

    def _on_condition(self, msg: String) -> None:
        self.condition_count += 1
        if msg.data == self.condition:
            return
        t = self.assessment_time_s if self.assessment_time_s is not None else self.time_s
        previous, self.condition = self.condition, msg.data
        if self.timeline and t < self.timeline[-1].time_s:
            t = self.timeline[-1].time_s
        message = self.status("condition")[1]
        if self.rejudging:
            message = f"({self.rejudging}) {message}"
        self.timeline.append(ConditionChange(t, msg.data, previous, self.speed_rpm, message))
        self.events.append(f"  [{t:6.2f} s] {self.speed_rpm:5.0f} r/min  condition "
                           f"{previous or 'start'} -> {msg.data}"
                           + (f": {message}" if message else ""))

    def snapshot(self) -> Snapshot | None:
        if not self.blocks or not self.latest_state:
            return None
        blocks = list(self.blocks)
        displacement = np.concatenate([b.displacement_um for b in blocks], axis=1)
        times = np.concatenate([b.time_s for b in blocks])
        pkpk = {}
        for k, station in enumerate(STATIONS):
            pkpk[station] = float(max(np.ptp(displacement[2 * k]), np.ptp(displacement[2 * k + 1])))
        speed = self.speed_rpm
        _, _, whirl = self.status("oil whirl")
        if "frequency_hz" in whirl:
            sub_hz, ratio = _float(whirl, "frequency_hz"), _float(whirl, "ratio_to_1x")
            sub_um, one_x = _float(whirl, "amplitude_um"), _float(whirl, "one_x_um")
        else:  # no analysis window yet: the demo's own spectrum of disk C
            c = STATIONS.index("disk_c")
            rate = 1.0 / float(np.median(np.diff(times))) if times.size > 1 else 1.0
            sub_hz, ratio, sub_um, one_x = strongest_subsynchronous(
                displacement[2 * c] + 1j * displacement[2 * c + 1], rate, speed)
        ecc = max(_float(self.latest_state, "journal_eccentricity_a"),
                  _float(self.latest_state, "journal_eccentricity_d"))
        _, _, rub = self.status("rub")
        indicators = rub.get("indicators", "")
        near = _float(rub, "near_clearance_fraction")
        if indicators and math.isfinite(near) and near > 0.0:
            indicators += f" near {100 * near:.0f}%"
        _, _, level = self.status("vibration level")
        zones = " ".join(f"{st[-1].upper()}:{level[f'{st}_zone']}" for st in STATIONS
                         if f"{st}_zone" in level)
        return Snapshot(self.time_s, speed, pkpk, sub_hz, ratio, sub_um, one_x, ecc,
                        self._contact["rub"] or self.latest_state.get("rub_contact_c") == "true"
                        or self.latest_state.get("rub_contact_b") == "true",
                        self.latest_state.get("bearing_contact") == "true",
                        self.condition or "-", indicators, zones)


def format_live(s: Snapshot) -> str:
    """One live line."""
    pkpk = " ".join(f"{station[-1].upper()} {s.pkpk_um[station]:4.0f}" for station in STATIONS)
    sub = (f"{s.sub_hz:5.1f} Hz {s.sub_ratio:5.3f}X {s.sub_um:5.0f} um"
           if math.isfinite(s.sub_um) and s.sub_um >= 1.0 else f"{'-':>23}")
    flags = ("  RUB" if s.rub else "") + ("  SHELL" if s.bearing_contact else "")
    return (f"t {s.time_s:6.2f} s {s.speed_rpm:5.0f} r/min  {s.condition:<13} sub-sync {sub} "
            f"(1X {s.one_x_um:4.0f})  rub ind: {s.rub_indicators or '-':<18} pk-pk um {pkpk}"
            + (f"  ISO {s.zones}" if s.zones else "") + f"  sim:{flags or ' no contact'}")


# --------------------------------------------------------------------------- processes
def config_path(name: str) -> Path:
    """A shipped configuration file: the source tree's, else the installed share's."""
    local = Path(__file__).resolve().parents[2] / "config" / name
    if local.is_file():
        return local
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(PACKAGE)) / "config" / name
    except (ImportError, LookupError, ValueError):
        return local


def executable(script: str, module: str) -> list[str]:
    """The console script as `ros2 run` starts it: this venv's, else PATH's, else the module."""
    local = Path(sys.executable).parent / script
    if local.is_file() and os.access(local, os.X_OK):
        return [str(local)]
    found = shutil.which(script)
    return [found] if found else [sys.executable, "-m", module]


def rig_command(realtime_factor: float) -> list[str]:
    """rig_sim with its shipped parameters, paced at `realtime_factor`, bar released."""
    return executable("rig_sim", "rotor_rig_sim.ros.node") + [
        "--ros-args", "--params-file", str(config_path("rig_sim.yaml")),
        "-p", f"realtime_factor:={float(realtime_factor)!r}",
        "-p", f"rub_clearance:={OPEN_CLEARANCE_M!r}"]


def diagnostics_command() -> list[str]:
    """The monitor with its shipped parameters, told the rub-bar gap the operator set (as the
    fault matrix's `tell_rub_clearance`); each phase that moves the bar tells it again."""
    return executable("diagnostics", "rotor_diagnostics.ros.node") + [
        "--ros-args", "--params-file", str(config_path("diagnostics.yaml")),
        "-p", f"rub_clearance_um:={OPEN_CLEARANCE_M * 1e6!r}"]


def isolated_environment() -> dict[str, str]:
    """This process's environment on a private DDS domain, localhost only."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "0")
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH", "")) if p)
    return env


def start_processes(env: dict[str, str], log_dir: Path, realtime_factor: float
                    ) -> dict[str, subprocess.Popen]:
    """Start both nodes, each in its own session (Ctrl-C reaches only the demo, which stops
    them in order) with its output in a log file."""
    processes = {}
    for name, command in ((RIG_NODE, rig_command(realtime_factor)),
                          (DIAG_NODE, diagnostics_command())):
        log = open(log_dir / f"{name}.log", "w", encoding="utf-8")  # noqa: SIM115 (closed at stop)
        try:
            proc = subprocess.Popen(command, env=env, stdin=subprocess.DEVNULL, stdout=log,
                                    stderr=subprocess.STDOUT, start_new_session=True)
        except OSError as error:
            log.close()
            stop_processes(processes)
            raise DemoError(f"cannot start {name} ({' '.join(command)}): {error}") from None
        proc.log = log  # type: ignore[attr-defined]
        processes[name] = proc
        print(f"started {name} (pid {proc.pid}): {' '.join(command)}", flush=True)
    return processes


DASHBOARD_PORT = 5006


def start_dashboard(env: dict[str, str], log_dir: Path, port: int) -> subprocess.Popen | None:
    """The live dashboard beside the two nodes, serving http://127.0.0.1:PORT/ while the story
    runs (its own session, log in `log_dir`); None for port 0 or when it cannot start."""
    if port == 0:
        return None
    command = executable("dashboard", "rotor_diagnostics.ros.dashboard") + [
        "--port", str(port), "--params-file", str(config_path("diagnostics.yaml"))]
    log = open(log_dir / "dashboard.log", "w", encoding="utf-8")  # noqa: SIM115 (closed at stop)
    try:
        proc = subprocess.Popen(command, env=env, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)
    except OSError as error:
        log.close()
        print(f"dashboard not started ({error}); the demo goes on without it", flush=True)
        return None
    proc.log = log  # type: ignore[attr-defined]
    print(f"dashboard: http://127.0.0.1:{port}/ (pid {proc.pid}; open it to watch the story)",
          flush=True)
    return proc


def stop_processes(processes: dict[str, subprocess.Popen]) -> dict[str, int]:
    """Stop the nodes in the order they were started, the rig (the data source) first: SIGINT
    (their clean Ctrl-C path), then SIGKILL after `STOP_GRACE_S`. Returns the exit codes."""
    codes = {}
    for name, proc in processes.items():
        if proc.poll() is None:
            with_group(proc, signal.SIGINT)
        try:
            proc.wait(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            with_group(proc, signal.SIGKILL)
            proc.wait()
        codes[name] = proc.returncode
        proc.log.close()  # type: ignore[attr-defined]
    return codes


def with_group(proc: subprocess.Popen, sig: int) -> None:
    """Send `sig` to the process's group (it leads its own session)."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


class DemoError(RuntimeError):
    """The demo cannot go on (a node did not start, died or did not answer)."""


class Demo:
    """Drives the phases through both nodes' parameter services and collects their stats."""

    def __init__(self, context: Context, processes: dict[str, subprocess.Popen], log_dir: Path):
        self.node = Node("rotor_demo", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.watcher = Watcher(self.node)
        self.processes = processes
        self.log_dir = log_dir
        self.clients = {
            RIG_NODE: self.node.create_client(SetParametersAtomically,
                                              f"/{RIG_NODE}/set_parameters_atomically"),
            DIAG_NODE: self.node.create_client(SetParametersAtomically,
                                               f"/{DIAG_NODE}/set_parameters_atomically")}
        self.results: list[PhaseStats] = []
        self.started: dict[str, bool] = {RIG_NODE: False, DIAG_NODE: False}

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
        w = self.watcher
        print("waiting for both nodes (the first start compiles the model, ~10-30 s) ...",
              flush=True)
        end = time.monotonic() + READY_TIMEOUT_S

        def rig_ready() -> bool:
            return bool(w.blocks) and w.state_count > 0 and \
                self.clients[RIG_NODE].service_is_ready()

        def diag_ready() -> bool:
            return w.diag_count > 0 and self.clients[DIAG_NODE].service_is_ready()

        while not (self.started[RIG_NODE] and self.started[DIAG_NODE]):
            self._check_processes()
            for name, ready in ((RIG_NODE, rig_ready), (DIAG_NODE, diag_ready)):
                if not self.started[name] and ready():
                    self.started[name] = True
                    print(f"{name} is up (sim time {w.time_s:.2f} s)", flush=True)
            if time.monotonic() > end:
                missing = [n for n, ok in self.started.items() if not ok]
                raise DemoError(f"timed out after {READY_TIMEOUT_S:g} s waiting for "
                                f"{' and '.join(missing)} to start")
            self.executor.spin_once(timeout_sec=0.05)

    def set_parameters(self, node: str, changes: dict[str, float]) -> None:
        if not changes:
            return
        request = SetParametersAtomically.Request(parameters=[
            ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                         double_value=float(value)))
            for name, value in changes.items()])
        future = self.clients[node].call_async(request)
        self._spin_until(future.done, SERVICE_TIMEOUT_S, f"{node}'s parameter service")
        result = future.result().result
        if not result.successful:
            raise DemoError(f"{node} rejected {changes}: {result.reason}")

    def run(self, phases: tuple[Phase, ...]) -> list[PhaseStats]:
        self.wait_ready()
        w = self.watcher
        next_print = time.monotonic()
        for number, phase in enumerate(phases, 1):
            self.set_parameters(RIG_NODE, phase.changes)
            start = w.time_s  # the rig applies the change from its next block on
            if self.results:
                self.results[-1].end_s = start
            stats = PhaseStats(phase, start)
            self.results.append(stats)
            changes = ", ".join(f"{k} = {v:g}" for k, v in phase.changes.items()) or "no change"
            told = ", ".join(f"{k} = {v:g}" for k, v in phase.monitor.items())
            print(f"\n== phase {number}/{len(phases)} at {start:.2f} s: {phase.name} "
                  f"(rig_sim: {changes}" + (f"; monitor told: {told}" if told else "") + ")"
                  f"\n   expect: {phase.expect}", flush=True)
            if phase.monitor:
                # The node rebuilds its pipeline from its last seconds of blocks and publishes
                # that re-judgement at once, stamped with the time of those blocks.
                w.rejudging = f"re-judged by the monitor after being told {told}"
                self.set_parameters(DIAG_NODE, phase.monitor)
                self.executor.spin_once(timeout_sec=0.05)
                w.rejudging = ""
            while w.time_s < start + phase.duration_s:
                self._check_processes()
                self.executor.spin_once(timeout_sec=0.05)
                self._flush_events()
                if time.monotonic() >= next_print:
                    next_print = time.monotonic() + PRINT_EVERY_S
                    snap = w.snapshot()
                    if snap is not None:
                        stats.snapshots.append(snap)
                        print(format_live(snap), flush=True)
        # Let the assessment of the last samples arrive before judging the last phase.
        last_end = w.time_s
        wait_until = time.monotonic() + 2.0
        while time.monotonic() < wait_until and (w.assessment_time_s or 0.0) < last_end - 0.5:
            self._check_processes()
            self.executor.spin_once(timeout_sec=0.05)
        self._flush_events()
        if self.results:
            self.results[-1].end_s = last_end
        return self.results

    def assign_truth(self) -> None:
        """Hand each phase the rig's ground truth of its sim-time span (an interrupted last
        phase ends at the latest sample)."""
        if self.results and self.results[-1].end_s is None:
            self.results[-1].end_s = self.watcher.time_s
        for stats in self.results:
            end = stats.end_s if stats.end_s is not None else math.inf
            samples = [s for s in self.watcher.truth if stats.start_s <= s[0] < end]
            stats.rub_fraction = [(t, f) for t, f, _ in samples]
            stats.bearing_contact_blocks = sum(shell for t, _, shell in samples
                                               if t >= stats.settled_from_s)

    def _flush_events(self) -> None:
        for event in self.watcher.events:
            print(event, flush=True)
        self.watcher.events.clear()

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


def report(demo: Demo, wall_s: float, realtime_factor: float, interrupted: bool,
           out=None) -> dict[str, Any]:
    """Print the figures and verdict tables; the same as a dict (for --summary-json)."""
    out = out or sys.stdout
    demo.assign_truth()
    stats = [s for s in demo.results if s.snapshots or s.rub_fraction]
    timeline = demo.watcher.timeline
    verdicts = [judge_phase(i, s, timeline) for i, s in enumerate(stats, 1)]
    if interrupted and verdicts and stats[-1].end_s is not None and \
            stats[-1].end_s < stats[-1].start_s + stats[-1].phase.duration_s:
        verdicts[-1] = replace(verdicts[-1], name=f"{verdicts[-1].name} (interrupted)")
    sim_s = demo.watcher.time_s
    print(f"\nfigures per phase (settled last {100 * (1 - SETTLED_FRACTION):.0f} % of each phase; "
          f"pk-pk from rotor/probes, sub-sync and 1X at disk C from /diagnostics):\n",
          file=out)
    if stats:
        print_summary(stats, out)
    print(f"\nverdicts per phase ({wall_s:.0f} s wall, {sim_s:.1f} s sim, real-time factor "
          f"{realtime_factor:g} asked, {sim_s / wall_s if wall_s > 0 else 0:.2f} over the "
          "whole run incl. start-up):\n", file=out)
    if verdicts:
        print_verdicts(verdicts, out)
    print(f"\n{TRUTH_NOTE}", file=out)
    rtf = demo.watcher.achieved_rtf
    _, _, probes = demo.watcher.status("probes")
    counters = {k: probes.get(k, "?") for k in ("blocks_accepted", "gaps", "gap_time_s",
                                                 "duplicate_blocks", "out_of_order_blocks")}
    nan = float("nan")
    print(f"rig_sim achieved real-time factor: median {np.median(rtf) if rtf else nan:.2f}, "
          f"min {min(rtf) if rtf else nan:.2f} (asked {realtime_factor:g}); monitor: "
          + ", ".join(f"{k} {v}" for k, v in counters.items())
          + f"; {demo.watcher.condition_count} rotor/condition messages", file=out)
    return {
        "rig_achieved_realtime_factor": {"median": float(np.median(rtf)) if rtf else None,
                                         "min": float(min(rtf)) if rtf else None},
        "monitor_stream": counters,
        "nodes_started": dict(demo.started),
        "interrupted": interrupted,
        "realtime_factor": realtime_factor,
        "wall_s": wall_s,
        "sim_s": sim_s,
        "condition_messages": demo.watcher.condition_count,
        "diagnostics_messages": demo.watcher.diag_count,
        "phases": [dict(v.as_dict(), figures=s.figures()) for v, s in zip(verdicts, stats)],
        "agree": sum(v.agree for v in verdicts),
        "timeline": [{"time_s": c.time_s, "condition": c.condition, "previous": c.previous,
                      "speed_rpm": c.speed_rpm, "message": c.message} for c in timeline],
        "truth_note": TRUTH_NOTE,
    }


def _printable_marks() -> None:
    """Use ✓/✗ where stdout can encode them, else ok/NO; never fail on a µ in a message."""
    encoding = getattr(sys.stdout, "encoding", None) or "ascii"
    try:
        "✓✗µ".encode(encoding)
    except (UnicodeEncodeError, LookupError):
        MARKS[:] = ["ok", "NO"]
        if hasattr(sys.stdout, "reconfigure"):
            sys.stdout.reconfigure(errors="replace")


def main(argv: list[str] | None = None) -> int:
    """Run the demo; exit code 1 if a node fails, 0 otherwise (also on Ctrl-C)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--realtime-factor", type=float, default=REALTIME_FACTOR,
                        help=f"sim seconds per wall second (default {REALTIME_FACTOR:g})")
    parser.add_argument("--dashboard-port", type=int, default=DASHBOARD_PORT,
                        help=f"serve the live dashboard on this port (default {DASHBOARD_PORT}; "
                             "0 = no dashboard)")
    parser.add_argument("--summary-json", metavar="FILE",
                        help="write the phases, verdicts, truth and condition timeline as JSON")
    args = parser.parse_args(argv)
    if not 0.0 < args.realtime_factor <= 20.0:
        parser.error("--realtime-factor must be in (0, 20]: the rig is paced")

    def on_sigterm(_signum, _frame) -> None:
        raise KeyboardInterrupt

    previous_term = signal.signal(signal.SIGTERM, on_sigterm)
    # Ctrl-C interrupts even where the demo was started with SIGINT ignored (a background
    # job of a non-interactive shell); the nodes get their own SIGINT from stop_processes.
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    _printable_marks()
    env = isolated_environment()
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    log_dir = Path(tempfile.mkdtemp(prefix="rotor_demo_"))
    print(f"rotor_monitoring demo on ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']} (localhost only), "
          f"real-time factor {args.realtime_factor:g}; node logs in {log_dir} (removed after a "
          "clean run)", flush=True)
    started = time.monotonic()
    code = 0
    interrupted = False
    processes: dict[str, subprocess.Popen] = {}
    dashboard: subprocess.Popen | None = None
    context = Context()
    demo = None
    try:
        processes = start_processes(env, log_dir, args.realtime_factor)
        dashboard = start_dashboard(env, log_dir, args.dashboard_port)
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
        demo = Demo(context, processes, log_dir)
        demo.run(PHASES)
    except KeyboardInterrupt:
        interrupted = True
        print("\ninterrupted: stopping both nodes", flush=True)
    except DemoError as error:
        print(f"demo failed: {error}", file=sys.stderr, flush=True)
        code = 1
    summary = None
    try:
        if demo is not None and code == 0:
            summary = report(demo, time.monotonic() - started, args.realtime_factor, interrupted)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if demo is not None:
            demo.close()
        if context.ok():
            rclpy.shutdown(context=context)
        codes = stop_processes(processes)
        if dashboard is not None and stop_processes({"dashboard": dashboard})["dashboard"] != 0:
            tail = (log_dir / "dashboard.log").read_text(errors="replace")[-600:]
            print(f"dashboard exit code {dashboard.returncode}:\n{tail}", flush=True)
        signal.signal(signal.SIGTERM, previous_term)
        signal.signal(signal.SIGINT, previous_int)
    unclean = {n: c for n, c in codes.items() if c != 0}
    if unclean:
        print(f"node exit codes: {codes} (logs kept in {log_dir})", flush=True)
    elif code == 0:
        print("both nodes stopped cleanly (exit code 0)", flush=True)
        shutil.rmtree(log_dir, ignore_errors=True)
    if summary is not None and args.summary_json:
        summary["node_exit_codes"] = codes
        Path(args.summary_json).write_text(json.dumps(summary, indent=2) + "\n",
                                           encoding="utf-8")
        print(f"summary written to {args.summary_json}")
    print(f"done in {time.monotonic() - started:.0f} s wall", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
