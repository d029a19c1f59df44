"""Force laws of the rig (model.md), as compiled scalar kernels.

Every function works in SI units on one station and returns the force (N) on the rotor.
They are `numba.njit` so that the integrator's right-hand side inlines them; called from
Python they behave like ordinary functions, which is how the tests use them.
"""

from __future__ import annotations

import math

from numba import njit

HALF_PI = 0.5 * math.pi


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def short_bearing_force_nd(x: float, y: float, u_x: float, u_y: float) -> tuple[float, float]:
    """Nondimensional short-bearing (Capone) oil-film force on the journal, without ρ.

    Args:
        x, y: journal position over radial clearance C, x² + y² < 1.
        u_x, u_y: the two "squeeze-corrected" coordinates of model.md,
            u_x = x − 2y', u_y = y + 2x' (any positive common scale factor is allowed:
            only their direction enters here); not both zero.

    Returns:
        (gx, gy) with f = ρ · g, where ρ = |(u_x, u_y)| in nondimensional units.
    """
    return _short_bearing_scaled(x, y, u_x, u_y, 1.0 / math.sqrt(u_x * u_x + u_y * u_y))


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def _short_bearing_scaled(x: float, y: float, u_x: float, u_y: float, inv_rho: float) -> tuple[float, float]:
    """`short_bearing_force_nd` given 1/ρ; written for few divisions (one per call here,
    one square root, one arctangent) since it is most of the right-hand side's cost."""
    # α = atan2(u_y, u_x) − π, so cos α = −u_x/ρ and sin α = −u_y/ρ: no trigonometry needed.
    cos_a = -u_x * inv_rho
    sin_a = -u_y * inv_rho
    q = 1.0 - x * x - y * y
    sqrt_q = math.sqrt(q)
    s = x * cos_a + y * sin_a
    # One division for 1/sqrt(q), 1/q and 1/(1 − s²) together.
    inv = 1.0 / (sqrt_q * (1.0 - s * s))
    inv_sqrt_q = inv * (1.0 - s * s)
    inv_q = inv_sqrt_q * inv_sqrt_q
    u = y * cos_a - x * sin_a
    g = (2.0 * inv_sqrt_q) * (HALF_PI + math.atan(u * inv_sqrt_q))
    v = (2.0 + u * g) * inv_q
    s_term = s * inv * sqrt_q
    gx = -(3.0 * x * v - sin_a * g - 2.0 * cos_a * s_term) * inv_q
    gy = -(3.0 * y * v + cos_a * g - 2.0 * sin_a * s_term) * inv_q
    return gx, gy


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def short_bearing_force_nd_full(x: float, y: float, xp: float, yp: float) -> tuple[float, float]:
    """Nondimensional oil-film force (fx, fy) of model.md, with x' = dx/dτ, τ = ωt."""
    u_x = x - 2.0 * yp
    u_y = y + 2.0 * xp
    rho = math.sqrt(u_x * u_x + u_y * u_y)
    if rho == 0.0:   # journal at the centre and at rest: no film pressure
        return 0.0, 0.0
    gx, gy = short_bearing_force_nd(x, y, u_x, u_y)
    return rho * gx, rho * gy


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def oil_film_force(
    pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
    film_coefficient: float, clearance: float,
    contact_ratio: float, contact_stiffness: float,
) -> tuple[float, float, float]:
    """Oil-film force on one journal in newtons, and its eccentricity ratio.

    The dimensional form multiplies model.md's σ·f out so that ω never divides:
    σ ρ = μ R L³/(4C²) · |(ω x − 2Ẏ/C, ω y + 2Ẋ/C)|, which is exact for ω > 0 and
    gives the pure squeeze film at ω = 0.

    Beyond the eccentricity ratio `contact_ratio` (journal near the shell) the film force
    is evaluated at that ratio, on the same ray, and a radial contact spring
    `contact_stiffness` (N/m) pushes the journal back: finite forces for any state.

    Args:
        film_coefficient: μ R L³ / (4 C²) in N·s.
        clearance: C in metres.

    Returns:
        (Fx, Fy, ε) with ε the eccentricity ratio of the journal as given.
    """
    inv_c = 1.0 / clearance
    x = pos_x * inv_c
    y = pos_y * inv_c
    ecc2 = x * x + y * y
    xf = x
    yf = y
    extra_x = 0.0
    extra_y = 0.0
    if ecc2 > contact_ratio * contact_ratio:
        ecc = math.sqrt(ecc2)
        scale = contact_ratio / ecc
        xf = x * scale
        yf = y * scale
        push = contact_stiffness * (ecc - contact_ratio) * clearance / ecc
        extra_x = -push * x
        extra_y = -push * y
    w_x = omega * xf - 2.0 * vel_y * inv_c
    w_y = omega * yf + 2.0 * vel_x * inv_c
    rho2 = w_x * w_x + w_y * w_y
    if rho2 == 0.0:
        return extra_x, extra_y, math.sqrt(ecc2)
    # f = ρ g: with 1/ρ = 1/sqrt(ρ²), ρ = ρ² · (1/ρ); one square root, one division.
    inv_rho = 1.0 / math.sqrt(rho2)
    gx, gy = _short_bearing_scaled(xf, yf, w_x, w_y, inv_rho)
    scale_f = film_coefficient * rho2 * inv_rho
    return scale_f * gx + extra_x, scale_f * gy + extra_y, math.sqrt(ecc2)


SLIP_VELOCITY_M_S = 0.01


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def rub_force(
    pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
    clearance: float, stiffness: float, friction: float, disk_radius: float,
) -> tuple[float, float]:
    """Rub-impact force (N) on a disk against its stator (paper Eq. 3–4).

    Zero inside the clearance; beyond it a normal force Kc (r − δ) towards the centre and
    a Coulomb friction force f·F_N opposing the sliding velocity at the contact point,
    v_s = ω·R_disk + (disk-centre velocity along the counter-clockwise tangent).

    While the disk slides (v_s ≫ SLIP_VELOCITY_M_S, every ordinary rub) this is exactly the
    paper's law. Near rolling without slip (backward dry whip) the friction fades smoothly
    (tanh), which bounds dry whip as on a real machine; the paper's constant-direction
    friction would feed it without limit.
    """
    r = math.sqrt(pos_x * pos_x + pos_y * pos_y)
    if r <= clearance:
        return 0.0, 0.0
    normal = stiffness * (r - clearance)
    nx = pos_x / r
    ny = pos_y / r
    # Counter-clockwise tangent t = (−ny, nx).
    slip = omega * disk_radius - vel_x * ny + vel_y * nx
    tangential = friction * normal * math.tanh(slip / SLIP_VELOCITY_M_S)
    return -normal * nx + tangential * ny, -normal * ny - tangential * nx


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def unbalance_force(
    mass_eccentricity: float, theta: float, omega: float, omega_dot: float,
) -> tuple[float, float]:
    """Unbalance force (N) of a disk with m·b = `mass_eccentricity` (kg·m) at angle θ + φ."""
    return unbalance_force_cs(mass_eccentricity, math.cos(theta), math.sin(theta), omega, omega_dot)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def unbalance_force_cs(mass_eccentricity: float, c: float, s: float, omega: float,
                       omega_dot: float) -> tuple[float, float]:
    """`unbalance_force` given c = cos(θ + φ), s = sin(θ + φ)."""
    w2 = omega * omega
    return (mass_eccentricity * (w2 * c + omega_dot * s),
            mass_eccentricity * (w2 * s - omega_dot * c))
