"""Force laws of the rig (model.md), as compiled scalar kernels.

Every function works in SI units on one station and returns the force (N) on the rotor.
They are `numba.njit` so that the integrator's right-hand side inlines them; called from
Python they behave like ordinary functions, which is how the tests use them.
"""

from __future__ import annotations

import math

from numba import njit

from rotor_rig_sim.core import elementary

HALF_PI = 0.5 * math.pi


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _short_bearing_parts(x: float, y: float, w_x: float, w_y: float, rho2: float,
                         coefficient: float) -> tuple:
    """The short-bearing (Capone) film force σ·ρ·g(x, y, α) with σ = `coefficient`, at the
    journal's position (x, y) over C (x² + y² < 1) and squeeze-corrected velocity w, ρ² = |w|²
    > 0, cos α = −w_x/ρ, sin α = −w_y/ρ (model.md); and the intermediates its derivative
    needs: ρ, 1/ρ, cos α, sin α, 1/sqrt(q), 1/q, s, u, a = π/2 + atan(u/sqrt(q)), g, v,
    s/(1 − s²), 1/(1 − s²) with g = 2a/sqrt(q), v = (2 + u g)/q.

    Most of the right-hand side's cost, and on its longest dependent chain, so written for a
    short one. The two square roots run side by side; then the arctangent's division (of the
    ratio ρu/(ρ sqrt q), `elementary.atan_ratio`) beside the one division that gives 1/ρ,
    1/sqrt(q) and 1/(1 − s²), as 1/(ρ sqrt(q) (ρ² − (ρs)²)); and the force is linear in the
    arctangent, F = A + B·atan t, with A and B formed while it is computed. model.md's form to
    rounding: within 3e-13 of the force up to ε = 0.95, where 1/q² ≈ 100 multiplies every
    rounding, as the direct form (test_sim_forces).
    """
    rho = math.sqrt(rho2)
    sqrt_q = math.sqrt(1.0 - x * x - y * y)
    rho_s = -(x * w_x + y * w_y)
    rho_u = x * w_y - y * w_x
    rho_sqrt_q = rho * sqrt_q
    rho2_one_s2 = rho2 - rho_s * rho_s          # ρ² (1 − s²)
    inv = 1.0 / (rho_sqrt_q * rho2_one_s2)
    atan_t = elementary.atan_ratio(rho_u, rho_sqrt_q)
    inv_rho = inv * sqrt_q * rho2_one_s2
    inv_sqrt_q = inv * rho * rho2_one_s2
    inv_q = inv_sqrt_q * inv_sqrt_q
    cos_a = -w_x * inv_rho
    sin_a = -w_y * inv_rho
    u = rho_u * inv_rho
    s_term = rho_s * rho2 * sqrt_q * inv
    # g = 2a/sqrt(q): gx = −(3x v − sin α g − 2 cos α s_term)/q = A_x + B_x a, likewise gy
    scale = coefficient * rho
    slope = -2.0 * scale * inv_q * inv_sqrt_q
    b_x = slope * (3.0 * x * u * inv_q - sin_a)
    b_y = slope * (3.0 * y * u * inv_q + cos_a)
    a_x = -2.0 * scale * inv_q * (3.0 * x * inv_q - cos_a * s_term) + b_x * HALF_PI
    a_y = -2.0 * scale * inv_q * (3.0 * y * inv_q - sin_a * s_term) + b_y * HALF_PI
    a = HALF_PI + atan_t
    g = (2.0 * inv_sqrt_q) * a
    v = (2.0 + u * g) * inv_q
    return (a_x + b_x * atan_t, a_y + b_y * atan_t, rho, inv_rho, cos_a, sin_a, inv_sqrt_q, inv_q,
            rho_s * inv_rho, u, a, g, v, s_term, rho2 * rho_sqrt_q * inv)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def short_bearing_force_nd_full(x: float, y: float, xp: float, yp: float) -> tuple[float, float]:
    """Nondimensional oil-film force (fx, fy) of model.md, with x' = dx/dτ, τ = ωt."""
    u_x = x - 2.0 * yp
    u_y = y + 2.0 * xp
    rho2 = u_x * u_x + u_y * u_y
    if rho2 == 0.0:   # journal at the centre and at rest: no film pressure
        return 0.0, 0.0
    return _film_force(x, y, u_x, u_y, rho2, 1.0)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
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
    squeeze_x = -2.0 * vel_y * inv_c
    squeeze_y = 2.0 * vel_x * inv_c
    if ecc2 <= contact_ratio * contact_ratio:   # within the film: no contact terms on this path
        fx, fy = _film_at(x, y, squeeze_x, squeeze_y, omega, film_coefficient)
        return fx, fy, math.sqrt(ecc2)
    return _film_in_contact(x, y, squeeze_x, squeeze_y, omega, film_coefficient, clearance, contact_ratio,
                            contact_stiffness)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def _film_in_contact(x: float, y: float, squeeze_x: float, squeeze_y: float, omega: float,
                     film_coefficient: float, clearance: float, contact_ratio: float,
                     contact_stiffness: float) -> tuple[float, float, float]:
    """`oil_film_force` beyond the contact ratio, given the nondimensional position and squeeze
    velocity. Not inlined: `oil_film_force` is, wherever it is called, and this rare path
    would double that code."""
    ecc = math.sqrt(x * x + y * y)
    scale, push = _contact_spring(ecc, contact_ratio, contact_stiffness, clearance)
    fx, fy = _film_at(x * scale, y * scale, squeeze_x, squeeze_y, omega, film_coefficient)
    return fx - push * x, fy - push * y, ecc


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _film_at(x: float, y: float, squeeze_x: float, squeeze_y: float, omega: float,
             film_coefficient: float) -> tuple[float, float]:
    """The film force (N) at nondimensional position (x, y), with the squeeze-corrected
    velocity w = ω (x, y) + squeeze; none without film pressure (w = 0)."""
    w_x = omega * x + squeeze_x
    w_y = omega * y + squeeze_y
    rho2 = w_x * w_x + w_y * w_y
    if rho2 == 0.0:
        return 0.0, 0.0
    return _film_force(x, y, w_x, w_y, rho2, film_coefficient)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _contact_spring(ecc: float, contact_ratio: float, contact_stiffness: float,
                    clearance: float) -> tuple[float, float]:
    """Beyond the contact ratio: the scale that brings the journal back onto it along its ray,
    and the contact spring's push per unit of nondimensional position (N)."""
    return contact_ratio / ecc, contact_stiffness * (ecc - contact_ratio) * clearance / ecc


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _film_force(xf: float, yf: float, w_x: float, w_y: float, rho2: float,
                film_coefficient: float) -> tuple[float, float]:
    """The film force σ ρ g at nondimensional position (xf, yf) and squeeze-corrected
    velocity w, ρ² = |w|² > 0."""
    parts = _short_bearing_parts(xf, yf, w_x, w_y, rho2, film_coefficient)
    return parts[0], parts[1]


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def oil_film_force_lane(pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
                        film_coefficient: float, clearance: float, contact_ratio: float,
                        contact_stiffness: float) -> tuple[float, float]:
    """`oil_film_force`'s (Fx, Fy) with selects for its branches, so that a loop over many
    journals (the sweep's lanes) compiles to vector instructions; the same value to rounding."""
    inv_c = 1.0 / clearance
    x = pos_x * inv_c
    y = pos_y * inv_c
    ecc2 = x * x + y * y
    contact = ecc2 > contact_ratio * contact_ratio
    scale, push = _contact_spring(math.sqrt(ecc2), contact_ratio, contact_stiffness, clearance)
    scale = scale if contact else 1.0
    push = push if contact else 0.0
    xf = x * scale
    yf = y * scale
    w_x = omega * xf - 2.0 * vel_y * inv_c
    w_y = omega * yf + 2.0 * vel_x * inv_c
    rho2 = w_x * w_x + w_y * w_y
    pressure = rho2 > 0.0
    fx, fy = _film_force(xf, yf, w_x if pressure else -1.0, w_y, rho2 if pressure else 1.0, film_coefficient)
    fx = fx if pressure else 0.0
    fy = fy if pressure else 0.0
    return fx - push * x, fy - push * y


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _short_bearing_directional(x: float, y: float, ca: float, sa: float, dx: float, dy: float,
                               dc: float, ds: float, inv_sq: float, inv_q: float, s: float,
                               u: float, a: float, g: float, v: float, s_term: float,
                               inv_one_t2: float, s_term_slope: float) -> tuple[float, float]:
    """Derivative of `_short_bearing_parts`' (gx, gy) along (dx, dy, d cos α, d sin α),
    given its intermediate values (forward-mode differentiation, written out), with
    d(atan t)/dt = 1/(1 + t²) and d(s/(1 − s²))/ds = (1 + s²)/(1 − s²)² from the caller:
    the same for all four directions, and no division here."""
    dq = -2.0 * (x * dx + y * dy)
    d_inv_sq = -0.5 * inv_sq * inv_q * dq
    d_inv_q = -dq * inv_q * inv_q
    d_s = ca * dx + sa * dy + x * dc + y * ds
    d_u = -sa * dx + ca * dy + y * dc - x * ds
    d_t = d_u * inv_sq + u * d_inv_sq
    d_a = d_t * inv_one_t2
    d_g = 2.0 * (d_inv_sq * a + inv_sq * d_a)
    d_v = (d_u * g + u * d_g) * inv_q + (2.0 + u * g) * d_inv_q
    d_s_term = d_s * s_term_slope
    px = 3.0 * x * v - sa * g - 2.0 * ca * s_term
    py = 3.0 * y * v + ca * g - 2.0 * sa * s_term
    d_px = 3.0 * (dx * v + x * d_v) - (ds * g + sa * d_g) - 2.0 * (dc * s_term + ca * d_s_term)
    d_py = 3.0 * (dy * v + y * d_v) + (dc * g + ca * d_g) - 2.0 * (ds * s_term + sa * d_s_term)
    return -(d_px * inv_q + px * d_inv_q), -(d_py * inv_q + py * d_inv_q)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def oil_film_force_jacobian(
    pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
    film_coefficient: float, clearance: float, contact_ratio: float,
) -> tuple[bool, float, float, float, float, float, float, float, float, float, float]:
    """`oil_film_force` within the film (ε below `contact_ratio`), the same value to
    rounding, and its exact derivatives, from one evaluation.

    Returns (ok, Fx, Fy, ∂Fx/∂X, ∂Fx/∂Y, ∂Fy/∂X, ∂Fy/∂Y, ∂Fx/∂Ẋ, ∂Fx/∂Ẏ, ∂Fy/∂Ẋ, ∂Fy/∂Ẏ)
    in SI; ok is False (and the rest zero) at journal-to-shell contact or with no film
    pressure, where a caller uses `oil_film_force` and differentiates numerically.
    F = σ·Φ(x, y, w) with the nondimensional position (x, y) = (X, Y)/C and
    w = (ωx − 2Ẏ/C, ωy + 2Ẋ/C); Φ = ρ·g(x, y, −w/ρ) is differentiated along x, y and w,
    then chained to (X, Y, Ẋ, Ẏ).
    """
    inv_c = 1.0 / clearance
    x = pos_x * inv_c
    y = pos_y * inv_c
    w_x = omega * x - 2.0 * vel_y * inv_c
    w_y = omega * y + 2.0 * vel_x * inv_c
    rho2 = w_x * w_x + w_y * w_y
    if x * x + y * y > contact_ratio * contact_ratio or rho2 == 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    fx, fy, rho, inv_rho, ca, sa, inv_sq, inv_q, s, u, a, g, v, s_term, inv_one_s2 = _short_bearing_parts(
        x, y, w_x, w_y, rho2, film_coefficient)
    # 1 + t² = (q + u²)/q and s² + u² = x² + y² (α only rotates the position): 1 + t² = (1 − s²)/q
    inv_one_t2 = (1.0 - x * x - y * y) * inv_one_s2
    s_term_slope = (1.0 + s * s) * inv_one_s2 * inv_one_s2
    gx_x, gy_x = _short_bearing_directional(x, y, ca, sa, 1.0, 0.0, 0.0, 0.0,
                                              inv_sq, inv_q, s, u, a, g, v, s_term, inv_one_t2, s_term_slope)
    gx_y, gy_y = _short_bearing_directional(x, y, ca, sa, 0.0, 1.0, 0.0, 0.0,
                                              inv_sq, inv_q, s, u, a, g, v, s_term, inv_one_t2, s_term_slope)
    # d(cos α, sin α)/d w_x and / d w_y, with (cos α, sin α) = −w/ρ
    inv_rho3 = inv_rho * inv_rho * inv_rho
    cross = w_x * w_y * inv_rho3
    gx_wx, gy_wx = _short_bearing_directional(x, y, ca, sa, 0.0, 0.0, -w_y * w_y * inv_rho3, cross,
                                              inv_sq, inv_q, s, u, a, g, v, s_term, inv_one_t2, s_term_slope)
    gx_wy, gy_wy = _short_bearing_directional(x, y, ca, sa, 0.0, 0.0, cross, -w_x * w_x * inv_rho3,
                                              inv_sq, inv_q, s, u, a, g, v, s_term, inv_one_t2, s_term_slope)
    # F = σ ρ g: ∂F/∂w = (w/ρ²) F + σ ρ ∂g/∂w
    inv_rho2 = inv_rho * inv_rho
    fx_wx = w_x * inv_rho2 * fx + film_coefficient * rho * gx_wx
    fy_wx = w_x * inv_rho2 * fy + film_coefficient * rho * gy_wx
    fx_wy = w_y * inv_rho2 * fx + film_coefficient * rho * gx_wy
    fy_wy = w_y * inv_rho2 * fy + film_coefficient * rho * gy_wy
    fx_x = film_coefficient * rho * gx_x
    fy_x = film_coefficient * rho * gy_x
    fx_y = film_coefficient * rho * gx_y
    fy_y = film_coefficient * rho * gy_y
    return (True, fx, fy,
            (fx_x + omega * fx_wx) * inv_c, (fx_y + omega * fx_wy) * inv_c,
            (fy_x + omega * fy_wx) * inv_c, (fy_y + omega * fy_wy) * inv_c,
            2.0 * fx_wy * inv_c, -2.0 * fx_wx * inv_c,
            2.0 * fy_wy * inv_c, -2.0 * fy_wx * inv_c)


SLIP_VELOCITY_M_S = 0.01
SATURATED_SLIP_M_S = elementary.TANH_SATURATION * SLIP_VELOCITY_M_S   # beyond: tanh rounds to ±1


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _friction_sign(slip: float) -> float:
    """tanh(slip / SLIP_VELOCITY_M_S), the friction's direction and fade near rolling: exactly
    ±1 beyond SATURATED_SLIP_M_S (every ordinary rub), where tanh rounds to it, without the
    division and the libm call."""
    if abs(slip) > SATURATED_SLIP_M_S:
        return math.copysign(1.0, slip)
    return math.tanh(slip / SLIP_VELOCITY_M_S)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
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
    nx, ny, normal, slip = _rub_contact(pos_x, pos_y, vel_x, vel_y, omega, r, 1.0 / r, clearance, stiffness,
                                        disk_radius)
    tangential = friction * normal * _friction_sign(slip)
    return -normal * nx + tangential * ny, -normal * ny - tangential * nx


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def _rub_contact(pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float, r: float,
                 inv_r: float, clearance: float, stiffness: float,
                 disk_radius: float) -> tuple[float, float, float, float]:
    """In contact (r > δ): the outward normal (nx, ny), the normal force (N) and the slip
    velocity at the contact point (m/s) along the counter-clockwise tangent (−ny, nx)."""
    nx = pos_x * inv_r
    ny = pos_y * inv_r
    return nx, ny, stiffness * (r - clearance), omega * disk_radius - vel_x * ny + vel_y * nx


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def rub_force_lane(pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
                   clearance: float, stiffness: float, friction: float,
                   disk_radius: float) -> tuple[float, float]:
    """`rub_force` with selects for its branch, and the inline tanh (`elementary`), for
    loops over many disks (the sweep's lanes); the same value to rounding (exactly the
    same while the slip is beyond 0.19 m/s, where tanh rounds to ±1)."""
    r = math.sqrt(pos_x * pos_x + pos_y * pos_y)
    contact = r > clearance
    inv_r = 1.0 / r
    nx, ny, normal, slip = _rub_contact(pos_x, pos_y, vel_x, vel_y, omega, r, inv_r if contact else 0.0,
                                        clearance, stiffness, disk_radius)
    normal = normal if contact else 0.0
    tangential = friction * normal * elementary.tanh(slip / SLIP_VELOCITY_M_S)
    return -normal * nx + tangential * ny, -normal * ny - tangential * nx


@njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always", _nrt=False)
def rub_force_jacobian(
    pos_x: float, pos_y: float, vel_x: float, vel_y: float, omega: float,
    clearance: float, stiffness: float, friction: float, disk_radius: float,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """`rub_force` (the same value to rounding) and its exact derivatives: (Fx, Fy,
    ∂Fx/∂X, ∂Fx/∂Y, ∂Fy/∂X, ∂Fy/∂Y, ∂Fx/∂Ẋ, ∂Fx/∂Ẏ, ∂Fy/∂Ẋ, ∂Fy/∂Ẏ); zero inside the
    clearance (the one-sided kink at r = δ belongs to the clear side)."""
    r = math.sqrt(pos_x * pos_x + pos_y * pos_y)
    if r <= clearance:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    inv_r = 1.0 / r
    nx, ny, normal, slip = _rub_contact(pos_x, pos_y, vel_x, vel_y, omega, r, inv_r, clearance, stiffness,
                                        disk_radius)
    th = _friction_sign(slip)
    tangential = friction * normal * th
    # ∂n/∂(X, Y) = (I − n nᵀ)/r; ∂slip/∂(X, Y) = (ny, −nx)·(v·n)/r; ∂slip/∂(Ẋ, Ẏ) = (−ny, nx)
    nxx, nxy, nyy = ny * ny * inv_r, -nx * ny * inv_r, nx * nx * inv_r
    radial_v = (vel_x * nx + vel_y * ny) * inv_r
    d_th = (1.0 - th * th) / SLIP_VELOCITY_M_S
    d_t_slip = friction * normal * d_th               # ∂T/∂slip
    t_x = friction * stiffness * nx * th + d_t_slip * ny * radial_v
    t_y = friction * stiffness * ny * th - d_t_slip * nx * radial_v
    fx_x = -stiffness * nx * nx - normal * nxx + t_x * ny + tangential * nxy
    fx_y = -stiffness * ny * nx - normal * nxy + t_y * ny + tangential * nyy
    fy_x = -stiffness * nx * ny - normal * nxy - t_x * nx - tangential * nxx
    fy_y = -stiffness * ny * ny - normal * nyy - t_y * nx - tangential * nxy
    t_u = -d_t_slip * ny
    t_v = d_t_slip * nx
    return (-normal * nx + tangential * ny, -normal * ny - tangential * nx,
            fx_x, fx_y, fy_x, fy_y, t_u * ny, t_v * ny, -t_u * nx, -t_v * nx)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def unbalance_force(
    mass_eccentricity: float, theta: float, omega: float, omega_dot: float,
) -> tuple[float, float]:
    """Unbalance force (N) of a disk with m·b = `mass_eccentricity` (kg·m) at angle θ + φ."""
    return unbalance_force_cs(mass_eccentricity, math.cos(theta), math.sin(theta), omega, omega_dot)


@njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)
def unbalance_force_cs(mass_eccentricity: float, c: float, s: float, omega: float,
                       omega_dot: float) -> tuple[float, float]:
    """`unbalance_force` given c = cos(θ + φ), s = sin(θ + φ)."""
    w2 = omega * omega
    return (mass_eccentricity * (w2 * c + omega_dot * s),
            mass_eccentricity * (w2 * s - omega_dot * c))
