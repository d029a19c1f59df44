"""The demo's story: its phases, each with what the monitor should say, and its constants."""

from __future__ import annotations

from dataclasses import dataclass, field


from rotor_diagnostics.core.conditions import NORMAL, OIL_WHIP, OIL_WHIRL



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
          "a forward whirl near 0.48X grows within a few seconds", OIL_WHIRL),
    Phase("rub bar tightened at 2600 r/min", 8.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "permanent rub contact; the whirl is gone within 1-2 s", NORMAL,
          {"rub_clearance_um": TIGHT_CLEARANCE_M * 1e6}),
    Phase("rub bar released, run-up to 4000 r/min", 50.0,
          {"rub_clearance": OPEN_CLEARANCE_M, "speed_rpm": 4000.0},
          "whirl returns, then whip locked near 31 Hz from ~3800 r/min", OIL_WHIP,
          {"rub_clearance_um": OPEN_CLEARANCE_M * 1e6}),
    Phase("rub bar tightened at 4000 r/min", 10.0, {"rub_clearance": TIGHT_CLEARANCE_M},
          "the whip stays, with a smaller amplitude", OIL_WHIP,
          {"rub_clearance_um": TIGHT_CLEARANCE_M * 1e6}),
)
