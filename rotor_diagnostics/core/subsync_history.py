"""The history of the sub-synchronous line: is it one line that tracks speed, or sits still?

The monitored plane's strongest forward sub-synchronous line is recorded every window and
followed per line (see `SubsyncHistory`); its trend (`features.SubsyncTrend`) tells whirl,
locked in orders, from whip, locked at the first natural frequency.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from rotor_diagnostics.core.features import SpectralLine, SubsyncTrend


@dataclass(frozen=True)
class _Sighting:
    time_s: float
    speed_rpm: float
    frequency_hz: float
    line: int


class SubsyncHistory:
    """Sightings of the sub-synchronous line over the last `duration_s`, followed per line.

    A window's line is recorded only if it stands clear of noise: amplitude ≥
    `min_amplitude_um` and ≥ `min_snr` × the spectrum's noise floor. A sighting continues the
    current line when it follows the previous one within `max_gap_s`, the speed moved by no
    more than `max_jump` (|Δ ln n| ≤ max_jump: a step of speed loses the line's identity),
    and its frequency by no more than the speed did plus `max_jump` (|Δ ln f| ≤ |Δ ln n| +
    max_jump: a line that tracks speed on a run-up stays one line); otherwise it starts a
    new line.
    The trend (`trend`) is that of the current line only, fitted over its newest sightings
    spanning `fit_speed_span` of speed and no older than `fit_max_s` before the newest: it
    says how the line moves now. After that long at constant speed it is undetermined, and
    the classifier judges the line by where it sits (f_n, ½X) instead.
    """

    def __init__(self, duration_s: float = 30.0, min_amplitude_um: float = 2.0,
                 min_snr: float = 6.0, max_jump: float = 0.1, max_gap_s: float = 2.0,
                 fit_speed_span: float = 0.06, fit_max_s: float = 5.0) -> None:
        self.duration_s = duration_s
        self.min_amplitude_um = min_amplitude_um
        self.min_snr = min_snr
        self.max_jump = max_jump
        self.max_gap_s = max_gap_s
        self.fit_speed_span = fit_speed_span
        self.fit_max_s = fit_max_s
        self._sightings: deque[_Sighting] = deque()
        self._line = 0

    def clear(self) -> None:
        self._sightings.clear()

    def add(self, time_s: float, speed_rpm: float, line: SpectralLine | None,
            noise_floor_um: float) -> None:
        """Record a window's line (if it is clear of noise) and forget old sightings."""
        if line is not None and line.amplitude_um >= max(self.min_amplitude_um,
                                                          self.min_snr * noise_floor_um) \
                and line.frequency_hz > 0.0 and speed_rpm > 0.0:
            if self._sightings and not self._continues(self._sightings[-1], time_s, speed_rpm,
                                                       line.frequency_hz):
                self._line += 1
            self._sightings.append(_Sighting(time_s, speed_rpm, line.frequency_hz, self._line))
        while self._sightings and self._sightings[0].time_s < time_s - self.duration_s:
            self._sightings.popleft()

    def _continues(self, last: _Sighting, time_s: float, speed_rpm: float, frequency_hz: float) -> bool:
        if time_s - last.time_s > self.max_gap_s or time_s < last.time_s:
            return False
        moved = abs(math.log(frequency_hz / last.frequency_hz))
        speed_moved = abs(math.log(speed_rpm / last.speed_rpm))
        # a step of speed between two sightings loses the line's identity as well
        return speed_moved <= self.max_jump and moved <= speed_moved + self.max_jump

    def trend(self) -> SubsyncTrend:
        """Trend of the current line (see `SubsyncTrend`)."""
        if not self._sightings:
            return SubsyncTrend.empty()
        current = self._sightings[-1].line
        line = [s for s in self._sightings if s.line == current]
        lines = len({s.line for s in self._sightings})
        # newest sightings back until they span fit_speed_span of speed
        fit = [line[-1]]
        low = high = line[-1].speed_rpm
        for s in reversed(line[:-1]):
            if (high - low) / (0.5 * (high + low)) >= self.fit_speed_span or \
                    s.time_s < line[-1].time_s - self.fit_max_s:
                break
            fit.append(s)
            low, high = min(low, s.speed_rpm), max(high, s.speed_rpm)
        # a few points: plain floats, where numpy's calls would cost more than the sums
        speed = [s.speed_rpm for s in fit]
        freq = [s.frequency_hz for s in fit]
        ratio = [f / (n / 60.0) for f, n in zip(freq, speed)]
        log_n, log_f = [math.log(n) for n in speed], [math.log(f) for f in freq]
        mean_n, mean_f = math.fsum(log_n) / len(fit), math.fsum(log_f) / len(fit)
        spread = math.fsum((a - mean_n) ** 2 for a in log_n)
        slope = math.fsum((a - mean_n) * (b - mean_f) for a, b in zip(log_n, log_f)) / spread \
            if len(fit) >= 2 and spread > 1e-12 else float("nan")
        return SubsyncTrend(points=len(fit), slope=slope,
                            speed_span=(max(speed) - min(speed)) / (math.fsum(speed) / len(fit)),
                            speed_min_rpm=min(speed), speed_max_rpm=max(speed),
                            frequency_min_hz=min(freq), frequency_max_hz=max(freq),
                            ratio_min=min(ratio), ratio_max=max(ratio),
                            line_points=len(line), line_start_s=float(line[0].time_s), lines=lines)
