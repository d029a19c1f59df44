"""Small numeric helpers shared by the diagnostics core."""

from __future__ import annotations

import numpy as np
from numba import njit


def median(values: np.ndarray) -> float:
    """np.median of a 1-D array, the same value, from one `np.partition` (np.median
    partitions for both middle elements of an even count, which costs several times more;
    the spike check and the noise floors take a median of thousands of values per window).
    """
    n = values.shape[0]
    if n == 0:
        return float("nan")
    half = n // 2
    part = np.partition(values, half)
    if n % 2:
        return float(part[half])
    return float((part[:half].max() + part[half]) / 2.0)


@njit(cache=True)
def peak_to_peak(values: np.ndarray) -> float:
    """np.ptp of a 1-D array (NaN if it holds one or is empty), in one pass instead of two
    reductions."""
    if values.shape[0] == 0:
        return np.nan
    lo = hi = values[0]
    for v in values:
        if v != v:
            return np.nan
        lo, hi = min(lo, v), max(hi, v)
    return hi - lo
