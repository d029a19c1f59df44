"""Learning the first natural frequency from a run-up or coast-down (a Bode plot of 1X).

Each analysis window adds one point (speed, 1X amplitude, 1X phase lag) of the monitored
plane. Points are kept per speed bin (the newest point of a bin wins), so run-ups,
coast-downs and dwells all fill the same curve. A resonance is accepted when the curve
shows both signs a person would look for on a Bode plot:

- an interior amplitude peak at least `min_amplification` times the amplitude at both ends
  of the speed range covered, and
- a phase-lag increase of at least `min_phase_shift_deg` across the range.

The natural frequency is taken where the lag has moved halfway through its total shift (for
a single-degree-of-freedom system the lag passes 90° exactly at the undamped natural
frequency, whatever the damping); the amplitude peak (the critical speed) is reported too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class NaturalFrequencyEstimate:
    """A resonance found on the Bode plot."""

    frequency_hz: float
    peak_speed_rpm: float
    amplification: float
    phase_shift_deg: float
    points: int


class NaturalFrequencyLearner:
    """Accumulates a 1X Bode plot and finds the first resonance on it."""

    def __init__(self, bin_rpm: float = 25.0, min_amplification: float = 1.5,
                 min_phase_shift_deg: float = 60.0, min_amplitude_um: float = 1.0,
                 min_points: int = 5) -> None:
        self.bin_rpm = bin_rpm
        self.min_amplification = min_amplification
        self.min_phase_shift_deg = min_phase_shift_deg
        self.min_amplitude_um = min_amplitude_um
        self.min_points = min_points
        self._bins: dict[int, tuple[float, float, float]] = {}
        self._estimate: NaturalFrequencyEstimate | None = None
        self._dirty = False

    def add(self, speed_rpm: float, amplitude_um: float, lag_deg: float) -> None:
        """Add one window's 1X point (amplitude: zero-to-peak µm, lag: degrees)."""
        if not (np.isfinite(speed_rpm) and np.isfinite(amplitude_um) and np.isfinite(lag_deg)):
            return
        if speed_rpm <= 0.0 or amplitude_um < self.min_amplitude_um:
            return
        self._bins[int(speed_rpm // self.bin_rpm)] = (speed_rpm, amplitude_um, lag_deg)
        self._dirty = True

    def estimate(self) -> NaturalFrequencyEstimate | None:
        """The resonance on the curve so far, or None if the curve shows none."""
        if self._dirty:
            self._estimate = self._find()
            self._dirty = False
        return self._estimate

    def _find(self) -> NaturalFrequencyEstimate | None:
        if len(self._bins) < self.min_points:
            return None
        points = np.array([self._bins[k] for k in sorted(self._bins)])
        speed, amp = points[:, 0], points[:, 1]
        lag = np.degrees(np.unwrap(np.radians(points[:, 2])))
        peak = int(np.argmax(amp))
        if peak == 0 or peak == amp.shape[0] - 1:
            return None
        amplification = float(amp[peak] / max(amp[0], amp[-1]))
        shift = float(lag[-1] - lag[0])
        if amplification < self.min_amplification or shift < self.min_phase_shift_deg:
            return None
        half = lag[0] + 0.5 * shift
        above = np.flatnonzero(lag >= half)
        i = int(above[0])
        if i == 0:
            crossing = speed[0]
        else:
            frac = (half - lag[i - 1]) / (lag[i] - lag[i - 1])
            crossing = speed[i - 1] + frac * (speed[i] - speed[i - 1])
        return NaturalFrequencyEstimate(frequency_hz=float(crossing / 60.0),
                                        peak_speed_rpm=float(speed[peak]),
                                        amplification=amplification, phase_shift_deg=shift,
                                        points=int(amp.shape[0]))
