"""Probe faults a real rack sees, applied to the rig's probe samples (never to the rotor).

The faults act at the probe stage, after the noise, on one displacement channel (and the
keyphasor): the rotor's truth (`RigState`, `RigSimulator.last_positions_m`) is the same
with or without them. All of it is vectorised over the block; nothing here is per sample.

They are selected by live parameters (`simulator.LIMITS`), so a scenario step or
`ros2 param set` switches them on and off:

- `probe_fault_channel`: 0 = none, 1..8 = the displacement channel in `CHANNELS` order
  (1 bearing_a_x, 2 bearing_a_y, 3 disk_b_x, 4 disk_b_y, 5 disk_c_x, 6 disk_c_y,
  7 bearing_d_x, 8 bearing_d_y);
- `probe_fault_kind`: 0 none, 1 dead (the channel reads exactly 0 µm, no noise),
  2 saturated (clipped at ±`probe_fault_range_um`, the probe's linear range around its
  calibrated zero: a waveform larger than the range is flat-topped at the rails),
  3 spikes (impulses of ±`probe_spike_um` on single samples, Poisson at
  `probe_spike_rate_hz`), 4 gap drift (a ramp of `probe_drift_um_per_s` from the fault's
  onset, clipped at the range like a real gap that leaves the linear range),
  5 runout (mechanical/electrical runout: a fixed once-per-turn pattern of
  `probe_runout_um` zero-to-peak 1X with 2X and 3X harmonics, locked to the shaft angle);
- `keyphasor_lost`: 1 = no keyphasor pulses at all.

No fault produces NaN or an infinite value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FAULT_NONE, FAULT_DEAD, FAULT_SATURATED, FAULT_SPIKES, FAULT_DRIFT, FAULT_RUNOUT = range(6)
FAULT_KINDS: tuple[str, ...] = ("none", "dead", "saturated", "spikes", "drift", "runout")
N_CHANNELS = 8

# The runout pattern on the faulted probe, as seen against the shaft angle θ (0 at the
# keyphasor mark): Σ a_m·R·cos(m·θ + φ_m). 1X has the given size; 2X and 3X follow, as a
# slow-roll waveform of a bowed or scratched probe track typically does.
RUNOUT_HARMONICS: tuple[tuple[int, float, float], ...] = (
    (1, 1.0, 40.0), (2, 0.4, 110.0), (3, 0.2, 200.0))


@dataclass(frozen=True)
class ProbeFaults:
    """The probe faults in force (see the module docstring for the codes and units)."""

    channel: int = 0
    kind: int = FAULT_NONE
    range_um: float = 1000.0
    spike_um: float = 50.0
    spike_rate_hz: float = 5.0
    drift_um_per_s: float = 5.0
    runout_um: float = 10.0
    keyphasor_lost: bool = False

    @property
    def active(self) -> bool:
        """A displacement fault is applied (a channel and a kind other than none)."""
        return 1 <= self.channel <= N_CHANNELS and self.kind != FAULT_NONE

    @property
    def in_force(self) -> bool:
        """Any fault is in force: a displacement fault, or the keyphasor lost."""
        return self.active or self.keyphasor_lost

    @property
    def row(self) -> int:
        """Row of the faulted channel in `ProbeBlock.displacement_um` (-1 when none)."""
        return self.channel - 1 if self.active else -1

    def describe(self) -> str:
        parts = []
        if self.active:
            parts.append(f"channel {self.channel}: {FAULT_KINDS[self.kind]}")
        if self.keyphasor_lost:
            parts.append("keyphasor lost")
        return ", ".join(parts) or "none"


def runout_pattern_um(theta_rad: np.ndarray, runout_um: float) -> np.ndarray:
    """The runout added to the faulted probe at shaft angles `theta_rad`."""
    out = np.zeros_like(theta_rad, dtype=np.float64)
    for order, gain, phase_deg in RUNOUT_HARMONICS:
        out += gain * runout_um * np.cos(order * theta_rad + np.radians(phase_deg))
    return out


def apply_probe_faults(time_s: np.ndarray, displacement_um: np.ndarray, keyphasor: np.ndarray,
                       theta_rad: np.ndarray, faults: ProbeFaults, rng: np.random.Generator,
                       onset_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The probe channels and keyphasor as the rack reads them with `faults` in force.

    Args:
        time_s: sample times, shape (N,).
        displacement_um: the probes' samples with noise, shape (8, N); not modified.
        keyphasor: the keyphasor channel, shape (N,); not modified.
        theta_rad: the shaft angle at each sample (0 at the keyphasor mark), for runout.
        faults: the faults in force.
        rng: the generator of the spike positions and signs (the rig keeps one for faults,
            apart from the probe noise's, so a fault never changes another channel's noise).
        onset_s: when the current fault began (gap drift starts from there).

    Returns:
        (displacement_um, keyphasor): new arrays when a fault applies, else the inputs.
    """
    if faults.keyphasor_lost:
        keyphasor = np.zeros_like(keyphasor)
    if not faults.active:
        return displacement_um, keyphasor
    out = displacement_um.copy()
    row = faults.row
    signal = out[row]
    rail = faults.range_um
    if faults.kind == FAULT_DEAD:
        signal[:] = 0.0
    elif faults.kind == FAULT_SATURATED:
        np.clip(signal, -rail, rail, out=signal)
    elif faults.kind == FAULT_SPIKES:
        n = signal.shape[0]
        dt = float(time_s[1] - time_s[0]) if n > 1 else 0.0
        hits = rng.random(n) < faults.spike_rate_hz * dt
        signs = np.where(rng.random(n) < 0.5, -1.0, 1.0)
        signal += np.where(hits, signs * faults.spike_um, 0.0)
    elif faults.kind == FAULT_DRIFT:
        offset = faults.drift_um_per_s * np.maximum(time_s - onset_s, 0.0)
        signal += offset
        np.clip(signal, -rail, rail, out=signal)
    elif faults.kind == FAULT_RUNOUT:
        signal += runout_pattern_um(theta_rad, faults.runout_um)
    return out, keyphasor
