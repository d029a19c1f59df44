"""Compiled time integration of the rig model.

Three steppers over the one right-hand side `model.rhs`:

- `integrate_samples`: Dormand–Prince 5(4) with step-size control and 4th-order dense
  output, sampling the state on a fixed grid (the probe sample rate). Steps are as long as
  accuracy allows — longer than a sample where the motion is smooth, much shorter at rub
  impacts and journal-to-shell contact.
- `integrate_samples_stiff`: the linearly implicit Rosenbrock-W method ROS34PW2 with the
  same interface, for when a journal orbits near the shell and the squeeze film makes the
  equations stiff (explicit steps would then be limited by stability, not accuracy).
  The simulator picks whichever is cheaper, block by block (with a third, Bogacki–Shampine
  3(2) in `explicit.py`, for explicit steps bound by stability).
- `rk4_step`: classical fixed-step RK4, used by the sweeps with a whole number of steps
  per revolution at constant speed, as in the paper (nondimensional step 2π/steps).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_rig_sim.core.model import N_STATE, P_CLEARANCE, THETA, acceleration_jacobian, rhs, speed_at

# Dormand–Prince 5(4) tableau (Dormand & Prince 1980; dense output of Hairer, Nørsett & Wanner).
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                          22.0 / 525.0, -1.0 / 40.0)
D1, D3, D4, D5, D6, D7 = (-12715105075.0 / 11282082432.0, 87487479700.0 / 32700410799.0,
                          -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                          -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0)

MIN_STEP_S = 1e-10
# DP5 PI step control: err^(−α) · err_old^β. At paper_rig_handtuned's stability-bound whip (1400 rad/s)
# β = 0.06 takes 5.8 % fewer steps than 0.08 with no rejections; 0.04 (Hairer's) 7.7 %,
# but it multiplies the smooth 1X regime's rejections by 5.6 (0.06: by 2.8, +3 % work).
PI_BETA = 0.06
PI_ALPHA = 0.2 - 0.75 * PI_BETA
VELOCITY_SCALE_MIN_RAD_S = 50.0

STAT_STEPS = 0
STAT_REJECTED = 1
STAT_FORCED = 2  # steps accepted at the minimum step size without meeting the tolerance


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _error_norm(y0: np.ndarray, y1: np.ndarray, err: np.ndarray, clearance: float, omega: float,
                tolerance: float) -> float:
    """RMS of the local error scaled by tolerance·(C + |x|) for positions, ·C·ω for velocities."""
    velocity_scale = clearance * max(omega, VELOCITY_SCALE_MIN_RAD_S)
    total = 0.0
    for i in range(16):
        base = clearance if i < 8 else velocity_scale
        scale = tolerance * (base + max(abs(y0[i]), abs(y1[i])))
        total += (err[i] / scale) ** 2
    total += (err[THETA] / (tolerance * 1.0)) ** 2
    return math.sqrt(total / 17.0)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _sample_at_step(out: np.ndarray, state: np.ndarray, t0: float, sample_dt: float,
                    n_samples: int, next_sample: int, t: float) -> int:
    """Write `state` into every sample slot that falls exactly at time t; the next slot."""
    while next_sample < n_samples and t0 + next_sample * sample_dt <= t + 1e-15:
        out[next_sample, :] = state
        next_sample += 1
    return next_sample


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _hermite_samples(out: np.ndarray, state: np.ndarray, y1: np.ndarray, f0: np.ndarray,
                     f1: np.ndarray, t: float, h: float, t0: float, sample_dt: float,
                     n_samples: int, next_sample: int) -> int:
    """Cubic Hermite samples for the slots inside (t, t + h]; the next slot."""
    t_new = t + h
    n = N_STATE
    while next_sample < n_samples and t0 + next_sample * sample_dt <= t_new + 1e-15:
        s = (t0 + next_sample * sample_dt - t) / h
        s2 = s * s
        s3 = s2 * s
        h00 = 2.0 * s3 - 3.0 * s2 + 1.0
        h10 = s3 - 2.0 * s2 + s
        h01 = -2.0 * s3 + 3.0 * s2
        h11 = s3 - s2
        for i in range(n):
            out[next_sample, i] = h00 * state[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]
        next_sample += 1
    return next_sample


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _retry_step(h: float, error: float, finite: bool, alpha: float) -> float:
    """The step to try again after a rejected one (error norm `error` > 1, or a non-finite
    state), for a pair whose controller exponent is `alpha`."""
    if not finite and h <= MIN_STEP_S:
        raise FloatingPointError("non-finite state at the minimum step size")
    if finite:
        return max(MIN_STEP_S, h * max(0.1, 0.9 * error ** -alpha))
    return max(MIN_STEP_S, 0.1 * h)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _pi_factor(error: float, error_old: float, rejected: bool, alpha: float) -> float:
    """Growth of the next step after an accepted one (PI control: err^(−α) · err_old^β).

    Where the step is limited by stability (a stiff mode at the edge of the explicit
    method's region), the error oscillates from step to step; the integral term damps that,
    and about a third of all steps were rejections without it. No growth after a rejection.
    """
    factor = min(5.0, max(0.2, 0.9 * error ** -alpha * error_old ** PI_BETA))
    return min(factor, 1.0) if rejected else factor


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def integrate_samples(state: np.ndarray, t0: float, sample_dt: float, n_samples: int,
                      p: np.ndarray, h: float, tolerance: float, max_step: float,
                      out: np.ndarray, stats: np.ndarray, max_steps: int = -1) -> float:
    """Integrate from t0, writing the state at t0 + k·sample_dt, k = 0 … n_samples−1, into out.

    On return `state` holds the state at t0 + n_samples·sample_dt (the first sample of the
    next block). The step size h carries over between calls; the next one is returned.
    `stats` accumulates step counts (STAT_* slots). With max_steps ≥ 0 the call gives up
    after that many accepted steps and returns −1 (state and out are then partial).
    """
    n = N_STATE
    k1 = np.empty(n); k2 = np.empty(n); k3 = np.empty(n); k4 = np.empty(n)
    k5 = np.empty(n); k6 = np.empty(n); k7 = np.empty(n)
    y1 = np.empty(n); tmp = np.empty(n); err = np.empty(n)
    clearance = p[P_CLEARANCE]
    t = t0
    t_end = t0 + n_samples * sample_dt
    next_sample = 0
    taken = 0
    error_old = 1e-4      # PI step control (Gustafsson; Hairer & Wanner's DOPRI5 settings)
    rejected = False
    rhs(t, state, p, k1)
    while True:
        next_sample = _sample_at_step(out, state, t0, sample_dt, n_samples, next_sample, t)
        if t >= t_end - 1e-15:
            break
        h = min(h, max_step, t_end - t)
        rejected = False
        while True:
            for i in range(n):
                tmp[i] = state[i] + h * A21 * k1[i]
            rhs(t + 0.2 * h, tmp, p, k2)
            for i in range(n):
                tmp[i] = state[i] + h * (A31 * k1[i] + A32 * k2[i])
            rhs(t + 0.3 * h, tmp, p, k3)
            for i in range(n):
                tmp[i] = state[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
            rhs(t + 0.8 * h, tmp, p, k4)
            for i in range(n):
                tmp[i] = state[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
            rhs(t + (8.0 / 9.0) * h, tmp, p, k5)
            for i in range(n):
                tmp[i] = state[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                                         + A65 * k5[i])
            rhs(t + h, tmp, p, k6)
            finite = True
            for i in range(n):
                y1[i] = state[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
                if not math.isfinite(y1[i]):
                    finite = False
            if finite:
                rhs(t + h, y1, p, k7)
                for i in range(n):
                    err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i]
                                  + E7 * k7[i])
                omega, _ = speed_at(t, p)
                error = _error_norm(state, y1, err, clearance, omega, tolerance)
            else:
                error = math.inf
            if error <= 1.0 or (h <= MIN_STEP_S and finite):
                if error > 1.0:
                    stats[STAT_FORCED] += 1
                break
            stats[STAT_REJECTED] += 1
            rejected = True
            h = _retry_step(h, error, finite, PI_ALPHA)
        # Dense output for the samples inside (t, t + h].
        t_new = t + h
        while next_sample < n_samples and t0 + next_sample * sample_dt <= t_new + 1e-15:
            theta = (t0 + next_sample * sample_dt - t) / h
            theta1 = 1.0 - theta
            for i in range(n):
                ydiff = y1[i] - state[i]
                bspl = h * k1[i] - ydiff
                r5 = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i])
                out[next_sample, i] = state[i] + theta * (ydiff + theta1 * (
                    bspl + theta * (ydiff - h * k7[i] - bspl + theta1 * r5)))
            next_sample += 1
        t = t_new
        for i in range(n):
            state[i] = y1[i]
            k1[i] = k7[i]
        stats[STAT_STEPS] += 1
        taken += 1
        error = max(error, 1e-4)
        h = h * _pi_factor(error, error_old, rejected, PI_ALPHA)
        error_old = error
        if max_steps >= 0 and taken >= max_steps and t < t_end - 1e-15:
            return -1.0
    return h


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def rk4_step(t: float, state: np.ndarray, h: float, p: np.ndarray, k1: np.ndarray, k2: np.ndarray,
             k3: np.ndarray, k4: np.ndarray, tmp: np.ndarray) -> None:
    """One classical RK4 step of length h, in place."""
    n = state.shape[0]
    h6 = h / 6.0
    rhs(t, state, p, k1)
    for i in range(n):
        tmp[i] = state[i] + 0.5 * h * k1[i]
    rhs(t + 0.5 * h, tmp, p, k2)
    for i in range(n):
        tmp[i] = state[i] + 0.5 * h * k2[i]
    rhs(t + 0.5 * h, tmp, p, k3)
    for i in range(n):
        tmp[i] = state[i] + h * k3[i]
    rhs(t + h, tmp, p, k4)
    for i in range(n):
        state[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


# ROS34PW2 (Rang & Angermann 2005): a 4-stage, order-3 L-stable Rosenbrock-W method with an
# embedded order-2 solution. A W-method keeps its order with an approximate Jacobian.
RW_GAMMA = 0.43586652150845900
RW_A21 = 0.87173304301691801
RW_A31, RW_A32 = 0.84457060015369423, -0.11299064236484185
RW_G21 = -0.87173304301691801
RW_G31, RW_G32 = -0.90338057013044082, 0.054180672388095326
RW_G41, RW_G42, RW_G43 = 0.24212380706095346, -1.2232505839045147, 0.54526025533510214
RW_B = (0.24212380706095346, -1.2232505839045147, 1.5452602553351020, 0.43586652150845900)
RW_E = (0.24212380706095346 - 0.37810903145819369, -1.2232505839045147 + 0.096042292212423178,
        1.5452602553351020 - 0.5, 0.43586652150845900 - 0.21793326075422950)
RW_C2 = RW_A21
RW_C3 = RW_A31 + RW_A32


def _transformed_tableau():
    """ROS34PW2 in the variables u_i = Σ_j Γ_ij k_j (Hairer & Wanner II, IV.7, eq. 7.25):
    (I − hγJ) u_i = hγ f(y + Σ a_ij u_j) + γ Σ c_ij u_j — no Jacobian-vector products.

    Returns (a, c, m, e): a = αΓ⁻¹, c = diag(1/γ) − Γ⁻¹, m = bΓ⁻¹, e = (b − b̂)Γ⁻¹.
    """
    g = RW_GAMMA
    gamma = np.array([[g, 0, 0, 0], [RW_G21, g, 0, 0], [RW_G31, RW_G32, g, 0],
                      [RW_G41, RW_G42, RW_G43, g]])
    alpha = np.array([[0, 0, 0, 0], [RW_A21, 0, 0, 0], [RW_A31, RW_A32, 0, 0], [0, 0, 1.0, 0]])
    inverse = np.linalg.inv(gamma)
    return (alpha @ inverse, np.diag(np.full(4, 1.0 / g)) - inverse, np.array(RW_B) @ inverse,
            np.array(RW_E) @ inverse)


_TA, _TC, _TM, _TE = _transformed_tableau()
T_A21 = float(_TA[1, 0])
T_A31, T_A32 = float(_TA[2, 0]), float(_TA[2, 1])
T_A41, T_A42, T_A43 = float(_TA[3, 0]), float(_TA[3, 1]), float(_TA[3, 2])
T_C21 = float(_TC[1, 0])
T_C31, T_C32 = float(_TC[2, 0]), float(_TC[2, 1])
T_C41, T_C42, T_C43 = float(_TC[3, 0]), float(_TC[3, 1]), float(_TC[3, 2])
T_M = tuple(float(v) for v in _TM)
T_E = tuple(float(v) for v in _TE)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _invert(m: np.ndarray, work: np.ndarray, inverse: np.ndarray) -> None:
    """inverse = m⁻¹ (8×8) by Gauss–Jordan elimination with partial pivoting on [m | I].

    Each elimination updates whole 16-wide rows, independent across columns (vectorised);
    the four stage solves of a step are then plain matrix-vector products instead of
    sequential forward and back substitutions (4 × 160 ns → 4 × ~30 ns).
    """
    n = 8
    for i in range(n):
        for j in range(n):
            work[i, j] = m[i, j]
            work[i, n + j] = 1.0 if i == j else 0.0
    for col in range(n):
        best = col
        for row in range(col + 1, n):
            if abs(work[row, col]) > abs(work[best, col]):
                best = row
        if best != col:
            for k in range(2 * n):
                work[col, k], work[best, k] = work[best, k], work[col, k]
        inv = 1.0 / work[col, col]
        for k in range(2 * n):
            work[col, k] *= inv
        for row in range(n):
            if row != col:
                factor = work[row, col]
                for k in range(2 * n):
                    work[row, k] -= factor * work[col, k]
    for i in range(n):
        for j in range(n):
            inverse[i, j] = work[i, n + j]


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _stage_solve(inverse: np.ndarray, d_pos: np.ndarray, hg: float, r: np.ndarray,
                 k: np.ndarray, tmp8: np.ndarray) -> None:
    """k = (I − hγJ)⁻¹ r for J = [[0, I], [A, B]] via the 8×8 Schur complement S:
    k_vel = S⁻¹ (r_vel + hγ A r_pos), k_pos = r_pos + hγ k_vel, with S⁻¹ = `inverse`."""
    for i in range(8):
        acc = 0.0
        for j in range(8):
            acc += d_pos[i, j] * r[j]
        tmp8[i] = r[8 + i] + hg * acc
    for i in range(8):
        acc = 0.0
        for j in range(8):
            acc += inverse[i, j] * tmp8[j]
        k[8 + i] = acc
        k[i] = r[i] + hg * acc
    k[THETA] = r[THETA]


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def integrate_samples_stiff(state: np.ndarray, t0: float, sample_dt: float, n_samples: int,
                            p: np.ndarray, h: float, tolerance: float, max_step: float,
                            out: np.ndarray, stats: np.ndarray, max_steps: int = -1) -> float:
    """As `integrate_samples`, with the linearly implicit ROS34PW2 method.

    The squeeze film at a journal near the shell is a very stiff damper on a light mass;
    explicit steps must then be tiny for stability alone. This method treats the film's
    (and the rub's) linearisation implicitly, so steps follow accuracy. Samples between
    steps come from cubic Hermite interpolation (3rd order, like the method).
    """
    n = N_STATE
    f0 = np.empty(n); f1 = np.empty(n); fs = np.empty(n)
    k1 = np.empty(n); k2 = np.empty(n); k3 = np.empty(n); k4 = np.empty(n)
    y1 = np.empty(n); ys = np.empty(n); r = np.empty(n)
    err = np.empty(n); tmp8 = np.empty(8)
    d_pos = np.empty((8, 8)); d_vel = np.empty((8, 8)); lu = np.empty((8, 8))
    inverse = np.empty((8, 8)); work = np.empty((8, 16))
    clearance = p[P_CLEARANCE]
    t = t0
    t_end = t0 + n_samples * sample_dt
    next_sample = 0
    taken = 0
    rhs(t, state, p, f0)
    while True:
        next_sample = _sample_at_step(out, state, t0, sample_dt, n_samples, next_sample, t)
        if t >= t_end - 1e-15:
            break
        h = min(h, max_step, t_end - t)
        acceleration_jacobian(t, state, p, d_pos, d_vel)
        while True:
            hg = h * RW_GAMMA
            for i in range(8):
                for j in range(8):
                    lu[i, j] = -hg * d_vel[i, j] - hg * hg * d_pos[i, j]
                lu[i, i] += 1.0
            _invert(lu, work, inverse)
            # Stages in the transformed variables u_i (k1..k4 hold u1..u4).
            for i in range(n):
                r[i] = hg * f0[i]
            _stage_solve(inverse, d_pos, hg, r, k1, tmp8)
            for i in range(n):
                ys[i] = state[i] + T_A21 * k1[i]
            rhs(t + RW_C2 * h, ys, p, fs)
            for i in range(n):
                r[i] = hg * fs[i] + RW_GAMMA * (T_C21 * k1[i])
            _stage_solve(inverse, d_pos, hg, r, k2, tmp8)
            for i in range(n):
                ys[i] = state[i] + T_A31 * k1[i] + T_A32 * k2[i]
            rhs(t + RW_C3 * h, ys, p, fs)
            for i in range(n):
                r[i] = hg * fs[i] + RW_GAMMA * (T_C31 * k1[i] + T_C32 * k2[i])
            _stage_solve(inverse, d_pos, hg, r, k3, tmp8)
            for i in range(n):
                ys[i] = state[i] + T_A41 * k1[i] + T_A42 * k2[i] + T_A43 * k3[i]
            rhs(t + h, ys, p, fs)
            for i in range(n):
                r[i] = hg * fs[i] + RW_GAMMA * (T_C41 * k1[i] + T_C42 * k2[i] + T_C43 * k3[i])
            _stage_solve(inverse, d_pos, hg, r, k4, tmp8)
            finite = True
            for i in range(n):
                y1[i] = state[i] + T_M[0] * k1[i] + T_M[1] * k2[i] + T_M[2] * k3[i] + T_M[3] * k4[i]
                err[i] = T_E[0] * k1[i] + T_E[1] * k2[i] + T_E[2] * k3[i] + T_E[3] * k4[i]
                if not math.isfinite(y1[i]):
                    finite = False
            if finite:
                omega, _ = speed_at(t, p)
                error = _error_norm(state, y1, err, clearance, omega, tolerance)
            else:
                error = math.inf
            if error <= 1.0 or (h <= MIN_STEP_S and finite):
                if error > 1.0:
                    stats[STAT_FORCED] += 1
                break
            stats[STAT_REJECTED] += 1
            h = _retry_step(h, error, finite, 1.0 / 3.0)
        t_new = t + h
        rhs(t_new, y1, p, f1)
        next_sample = _hermite_samples(out, state, y1, f0, f1, t, h, t0, sample_dt, n_samples,
                                       next_sample)
        t = t_new
        for i in range(n):
            state[i] = y1[i]
            f0[i] = f1[i]
        stats[STAT_STEPS] += 1
        taken += 1
        h = h * (min(4.0, max(0.2, 0.9 * error ** (-1.0 / 3.0))) if error > 0.0 else 4.0)
        if max_steps >= 0 and taken >= max_steps and t < t_end - 1e-15:
            return -1.0
    return h
