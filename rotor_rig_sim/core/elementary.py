"""Arctangent and hyperbolic tangent as straight-line compiled arithmetic, without a libm call.

A loop that calls libm cannot be vectorised: the sweep's lanes (`analysis.lanes`) run the
oil film and the rub for many points at once, four to a vector instruction, and need these.
Both are polynomials after a range reduction, with selects instead of branches, within
2 units in the last place of libm's results (test_sim_elementary compares them).
"""

from __future__ import annotations

import math

from numba import njit

TAN_3PI_8 = 1.0 + math.sqrt(2.0)      # the arctangent's reduction points, tan(3π/8)
TAN_PI_8 = math.sqrt(2.0) - 1.0       # and tan(π/8)
HALF_PI_LOW = 6.123233995736766e-17   # π/2 − float(π/2)

# atan r = r + r³ P(r²) for |r| ≤ tan(π/8): a Chebyshev fit of degree 10 in r² to the exact
# series, absolute error below 2.4e-17.
ATAN_COEFFICIENTS = (-0.3333333333333335, 0.1999999999999609, -0.14285714284774537,
                     0.11111111022164978, -0.09090904809023269, 0.0769218774023578,
                     -0.06664567070908371, 0.05858575864362712, -0.050874515530553645,
                     0.039284048060636775, -0.019235528356457112)

TANH_SERIES_BELOW = 0.625
TANH_SATURATION = 19.1   # above 27.5·ln 2 = 19.06, 1 − tanh x < 2⁻⁵⁴: tanh rounds to ±1
# tanh x = x + x³ Q(x²) for |x| ≤ 0.625: a Chebyshev fit of degree 10 in x², relative error
# below 9e-17.
TANH_COEFFICIENTS = (-0.33333333333333337, 0.13333333333326844, -0.05396825396155791,
                     0.021869488265823533, -0.008863229919650566, 0.00359205984328599,
                     -0.001455314459815284, 0.0005874563815780756, -0.00023081892014246348,
                     7.965262216875026e-05, -1.7272882024596298e-05)
LN2_HIGH = 0.6931471803691238         # ln 2 in two parts (Cody and Waite): k·LN2_HIGH is exact
LN2_LOW = 1.9082149292705877e-10
INV_LN2 = 1.0 / math.log(2.0)
EXP_TAYLOR = tuple(1.0 / math.factorial(k) for k in range(14))   # to r¹³: 4e-18 at |r| ≤ ln2/2
POWERS_OF_HALF = tuple((float(b), 2.0 ** -b) for b in (32, 16, 8, 4, 2, 1))


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _poly10(c: tuple, z: float) -> float:
    """c[0] + c[1] z + … + c[10] z¹⁰ by Estrin's scheme (a chain of four steps, not ten)."""
    z2 = z * z
    z4 = z2 * z2
    low = (c[0] + c[1] * z) + (c[2] + c[3] * z) * z2 + ((c[4] + c[5] * z) + (c[6] + c[7] * z) * z2) * z4
    return low + ((c[8] + c[9] * z) + c[10] * z2) * (z4 * z4)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def atan(t: float) -> float:
    """Arctangent of t (rad)."""
    return atan_ratio(t, 1.0)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def atan_ratio(n: float, d: float) -> float:
    """Arctangent of n/d (rad) for d > 0, reduced to |r| ≤ tan(π/8) by atan a = π/2 − atan(1/a)
    and atan a = π/4 + atan((a − 1)/(a + 1)) with a = |n|/d, in one division: a caller with
    n/d as a ratio saves the division that would form it (the oil film's longest chain)."""
    a = abs(n)
    big = a > TAN_3PI_8 * d
    mid = a > TAN_PI_8 * d
    numerator = -d if big else (a - d if mid else a)
    denominator = a if big else (a + d if mid else d)
    base = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    low = HALF_PI_LOW if big else (0.5 * HALF_PI_LOW if mid else 0.0)
    r = numerator / denominator
    z = r * r
    return math.copysign(base + (r + (r * z * _poly10(ATAN_COEFFICIENTS, z) + low)), n)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _exp_negative(y: float) -> float:
    """e^y for −40 ≤ y ≤ 0: y = k ln 2 + r, |r| ≤ ln2/2, e^r by its Taylor series, and 2^k
    as a product of exact powers of two chosen by the bits of −k."""
    k = math.floor(y * INV_LN2 + 0.5)
    r = (y - k * LN2_HIGH) - k * LN2_LOW
    c = EXP_TAYLOR
    r2 = r * r
    r4 = r2 * r2
    low = (c[0] + c[1] * r) + (c[2] + c[3] * r) * r2 + ((c[4] + c[5] * r) + (c[6] + c[7] * r) * r2) * r4
    high = (c[8] + c[9] * r) + (c[10] + c[11] * r) * r2 + (c[12] + c[13] * r) * r4
    e = low + high * (r4 * r4)
    m = -k
    for bit, factor in POWERS_OF_HALF:
        take = m >= bit
        e = e * factor if take else e
        m = m - bit if take else m
    return e


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def tanh(x: float) -> float:
    """Hyperbolic tangent: a series below |x| = 0.625, (1 − e)/(1 + e) with e = exp(−2|x|)
    above, exactly ±1 from 19.1 on."""
    a = min(abs(x), TANH_SATURATION)
    e = _exp_negative(-2.0 * a)
    z = x * x
    series = x + x * z * _poly10(TANH_COEFFICIENTS, z)
    return series if a < TANH_SERIES_BELOW else math.copysign((1.0 - e) / (1.0 + e), x)
