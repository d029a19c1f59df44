"""The mean of every channel over each whole revolution of a moving window, kept between calls.

The gap-drift check (`probe_faults`) fits a line through these means over the last few
seconds, judged every half second: most revolutions of the window were whole in it last
time, and their samples have not changed since. So the sums of the revolutions seen before
are kept, keyed by the time of their first sample and their length, and only the new ones
are summed — the same sums, bitwise: `_segment_sums` adds the same samples in the same order
wherever they lie. Only the current window's revolutions are kept, so the store stays the
window's size; `clear()` forgets them when the stream restarts (a time reset).

A NaN sample is interpolated from its neighbours in the current window (`fill_nan`), which
the next window may not hold: a channel with a NaN sum is summed again from its filled row,
every time, and the kept sums stay the raw ones.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rotor_diagnostics.core.buffer import fill_nan


class RevolutionMeans:
    """Per-revolution channel means of successive windows of one contiguous stream."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        """Forget the kept revolutions."""
        self._first = np.empty(0)
        self._length = np.empty(0, dtype=np.int64)
        self._sums = np.empty((0, 0))

    def __call__(self, t: np.ndarray, d: np.ndarray,
                 pulse_index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(mid time of each whole revolution, channel means per revolution (channels × revs))
        of the window's channels d (time t), cut at the samples `pulse_index` (two or more)."""
        first = t[pulse_index[:-1]]
        length = np.diff(pulse_index)
        at, kept = _kept(self._first, self._length, first, length)
        new = np.array([_segment_sums(row, pulse_index[kept:]) for row in d])
        sums = np.hstack([self._sums[:, at:at + kept], new]) if kept else new
        self._first, self._length, self._sums = first, length, sums
        bad = np.flatnonzero(np.isnan(sums).any(axis=1))
        if bad.size:                    # NaN samples in a revolution: interpolate them
            sums = sums.copy()
            for row in bad:
                sums[row] = _segment_sums(fill_nan(d[row]), pulse_index)
        mid = 0.5 * (t[pulse_index[:-1]] + t[pulse_index[1:] - 1])
        return mid, sums / length


@njit(cache=True)
def _kept(kept_first: np.ndarray, kept_length: np.ndarray, first: np.ndarray,
          length: np.ndarray) -> tuple[int, int]:
    """(index among the kept, count) of the leading revolutions (first sample time, length)
    that are kept; (0, 0) if they are not all there."""
    at = np.searchsorted(kept_first, first[0])
    count = min(kept_first.shape[0] - at, first.shape[0])
    for k in range(count):
        if kept_first[at + k] != first[k] or kept_length[at + k] != length[k]:
            return 0, 0
    return at, count


@njit(cache=True, fastmath={"reassoc"})
def _segment_sums(x: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Sums of x[bounds[k]:bounds[k + 1]] for every k (np.add.reduceat's sums)."""
    out = np.empty(bounds.shape[0] - 1)
    for k in range(out.shape[0]):
        acc = 0.0
        for i in range(bounds[k], bounds[k + 1]):
            acc += x[i]
        out[k] = acc
    return out
