"""Small numeric helpers shared by the diagnostics core."""

from __future__ import annotations

import numpy as np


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
