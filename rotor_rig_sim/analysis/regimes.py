"""Motion regimes of sweep points, read from the keyphasor's Poincaré section.

**Regimes** (`classify_section`) are read from the Poincaré section of one station, with a
tolerance `tol` = max(0.1 % of the section's extent, 0.1 % of the bearing clearance C):

1. *P n* (n = 1 … 16): the smallest n for which every section point returns to within
   `tol` of itself after n revolutions, max |p[i+n] − p[i]| ≤ tol. A fixed point is P1.
2. *quasi-periodic*: not periodic, but the points lie on k ≤ 4 closed curves visited in
   turn, and on each curve the once-per-revolution map keeps the circular order of the
   points about the curve's centroid (a circle map of irrational rotation number does:
   if b follows a around the curve, b's image follows a's image). At least 90 % of the
   angular neighbours must stay neighbours. The mean angular advance per return is
   reported as the rotation number.
3. *chaotic*: neither — the order of the points is scrambled from one return to the next.
4. *unresolved*: too few revolutions to decide — not periodic, not on curves of at least
   20 points each, and fewer than 32 returns (periods up to 16 not all testable).

`bands_of` groups equal labels along a sweep (regimes, or the whirl/whip labels of
`instability`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

MAX_PERIOD = 16
MAX_CURVES = 4
MIN_CURVE_POINTS = 20
RELATIVE_TOLERANCE = 1e-3
CLEARANCE_TOLERANCE = 1e-3
ORDER_THRESHOLD = 0.9

PERIODIC = "periodic"
QUASI_PERIODIC = "quasi-periodic"
CHAOTIC = "chaotic"
UNRESOLVED = "unresolved"


@dataclass(frozen=True)
class Regime:
    """The motion regime of one sweep point, with the evidence it was judged on.

    Attributes:
        kind: "periodic", "quasi-periodic", "chaotic" or "unresolved".
        period: n of a period-n motion (0 otherwise).
        curves: closed curves a quasi-periodic section lies on (0 otherwise).
        tolerance_m: distance under which two section points count as the same.
        extent_m: larger peak-to-peak of the section's x and y.
        return_error_m: max |p[i+n] − p[i]| at the period found (or at n = 1 when none).
        order_score: fraction of angular neighbours that stay neighbours after one return
            (on the best number of curves; 1 for a circle map, ≈ 1/points for scrambling).
        rotation: mean angular advance per return over 2π, on the curves (quasi-periodic).
    """

    kind: str
    period: int = 0
    curves: int = 0
    tolerance_m: float = 0.0
    extent_m: float = 0.0
    return_error_m: float = 0.0
    order_score: float = 0.0
    rotation: float = 0.0

    @property
    def label(self) -> str:
        """"P1" … "P16", "quasi-periodic", "chaotic" or "unresolved"."""
        return f"P{self.period}" if self.kind == PERIODIC else self.kind


def _order_score(points: np.ndarray) -> tuple[float, float]:
    """(fraction of angular neighbours whose images are neighbours, mean advance / 2π)."""
    m = points.shape[0]
    centre = points.mean(axis=0)
    angle = np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0])
    order = np.argsort(angle, kind="stable")
    rank = np.empty(m, dtype=np.int64)
    rank[order] = np.arange(m)
    follower = order[(rank + 1) % m]               # next point counter-clockwise
    index = np.arange(m)
    valid = (index < m - 1) & (follower < m - 1)   # both have an image in the record
    gap = (rank[follower[valid] + 1] - rank[index[valid] + 1]) % m
    advance = np.mod(np.diff(angle), 2.0 * np.pi)
    return float(np.mean(gap == 1)) if valid.any() else 0.0, float(advance.mean() / (2.0 * np.pi))


def classify_section(points: np.ndarray, clearance_m: float) -> Regime:
    """Regime of a Poincaré section (see the module docstring for the criteria).

    Args:
        points: (N, 2) section points in time order (x, y in metres, or any length unit
            consistent with `clearance_m`).
        clearance_m: the bearing clearance C, the absolute scale of the tolerance.
    """
    points = np.asarray(points, dtype=float)
    n = points.shape[0]
    extent = float(np.ptp(points, axis=0).max()) if n else 0.0
    tolerance = max(RELATIVE_TOLERANCE * extent, CLEARANCE_TOLERANCE * clearance_m)
    evidence = {"tolerance_m": tolerance, "extent_m": extent}
    if n < 2:
        return Regime(UNRESOLVED, **evidence)
    first_error = 0.0
    for period in range(1, min(MAX_PERIOD, n // 2) + 1):
        error = float(np.max(np.hypot(*(points[period:] - points[:-period]).T)))
        if period == 1:
            first_error = error
        if error <= tolerance:
            return Regime(PERIODIC, period=period, return_error_m=error, **evidence)
    evidence["return_error_m"] = first_error
    best = (0.0, 0, 0.0)
    for curves in range(1, MAX_CURVES + 1):
        if n // curves < MIN_CURVE_POINTS:
            break
        scores = [_order_score(points[k::curves]) for k in range(curves)]
        score = min(s for s, _ in scores)
        if score > best[0]:
            best = (score, curves, float(np.mean([r for _, r in scores])))
        if score >= ORDER_THRESHOLD:
            return Regime(QUASI_PERIODIC, curves=curves, order_score=score, rotation=best[2], **evidence)
    if best[1] == 0 or n < 2 * MAX_PERIOD:
        return Regime(UNRESOLVED, order_score=best[0], **evidence)
    return Regime(CHAOTIC, order_score=best[0], **evidence)


@dataclass(frozen=True)
class RegimeBand:
    """A contiguous run of sweep points with the same regime label.

    Attributes:
        label: the regime label ("P1", "quasi-periodic", …).
        start, end: swept values of the band's first and last point.
        first, last: their point indices (inclusive).
    """

    label: str
    start: float
    end: float
    first: int
    last: int

    @property
    def points(self) -> int:
        return self.last - self.first + 1


def bands_of(labels: Sequence[str], values: np.ndarray) -> list[RegimeBand]:
    """Contiguous runs of equal labels along the sweep."""
    bands: list[RegimeBand] = []
    for i, label in enumerate(labels):
        if bands and bands[-1].label == label:
            bands[-1] = replace(bands[-1], end=float(values[i]), last=i)
        else:
            bands.append(RegimeBand(label, float(values[i]), float(values[i]), i, i))
    return bands
