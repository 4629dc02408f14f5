"""The one compiled simulation kernel: N glide episodes advanced one guidance period at a time.

Both :class:`hgg.envs.GlideEnv` (N = 1) and :class:`hgg.envs.GlideVecEnv` (any N) call
:func:`step_batch` and :func:`observe_batch`; nothing else integrates the equations of motion.

Array layout (all float64 unless said):

* ``X`` (N, 10) state: R, theta, phi, V, gamma, psi, alpha, sigma [m, rad, rad, m/s, rad,
  rad, rad, rad] and the lagged actuator rates dsigma, dalpha [rad/s].
* ``T`` (N,) int64 flight time in fine integration ticks (``dt / fine_factor``).
* ``K`` (N,) int64 guidance steps taken.
* ``P`` (N, NP) per-episode parameters, columns ``P_*`` below.
* ``C`` (NC + 4 M,) scenario constants, columns ``C_*``, built by
  :func:`scenario_constants`, followed by the M points of a reference profile if any.
* ``ANOISE`` (N, Kmax, 2) actuator rate noise per guidance step [rad/s] (bank, AoA).
* ``ONOISE`` (N, Kmax, 9) sensor scale-factor error per guidance step [-].
* ``ACC`` (N, NA) per-episode accumulators, columns ``A_*``.
* ``MET`` (N, NM) terminal metrics, columns ``M_*``, written when an episode ends.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hgg.core._jit import FASTMATH, jit
from hgg.core.aerodynamics import coefficients, lift_drag
from hgg.core.atmosphere import density
from hgg.core.constraints import dynamic_pressure, heating_rate, load
from hgg.core.eom import state_rates
from hgg.core.geometry import (
    east_north,
    guidance,
    haversine,
    unit_vector,
    velocity_enu,
    wrap_angle,
)
from hgg.core.integrator import make_rk4
from hgg.params import Scenario

# state columns
S_R, S_THETA, S_PHI, S_V, S_GAMMA, S_PSI, S_ALPHA, S_SIGMA, S_DSIGMA, S_DALPHA = range(10)
NX = 10
STATE_NAMES = ("R", "theta", "phi", "V", "gamma", "psi", "alpha", "sigma", "dsigma", "dalpha")

# per-episode parameter columns
(
    P_MASS,
    P_AREA,
    P_CL_SCALE,
    P_CD_SCALE,
    P_RHO_SCALE,
    P_GAIN_BANK,
    P_GAIN_AOA,
    P_TLON,
    P_TLAT,
    P_DIV_TLON,
    P_DIV_TLAT,
    P_DIV_TIME,
    P_VINIT,
) = range(13)
NP = 13

# scenario constant columns
(
    C_RE,
    C_MU,
    C_OMEGA,
    C_RHO0,
    C_HS,
    C_CL0,
    C_CL1,
    C_CL2,
    C_CD0,
    C_CD1,
    C_CD2,
    C_BANK_MIN,
    C_BANK_MAX,
    C_AOA_MIN,
    C_AOA_MAX,
    C_VHOLD,
    C_BANK_RATE,
    C_AOA_RATE,
    C_LAG,
    C_HTARG,
    C_VTARG,
    C_VTAU,
    C_TMAX,
    C_DT,
    C_NFINE,
    C_FINE_R,
    C_NGUID,
    C_HFLOOR,
    C_PSI_MAX,
    C_QDOT_MAX,
    C_Q_MAX,
    C_N_MAX,
    C_KHEAT,
    C_ENFORCE,
    C_BETA,
    C_BONUS,
    C_R_LIM,
    C_H_LIM,
    C_PROFILE_N,
) = range(39)
NC = 39
"""Length of the fixed part of ``C``. With a reference profile (tracking mode), ``C`` goes on
with the profile's ``C_PROFILE_N`` points as four consecutive blocks: range to go [m]
(ascending), speed [m/s], flight-path angle [rad], heading offset from the great circle [rad]."""

# accumulator columns
(
    A_PEAK_QDOT,
    A_PEAK_Q,
    A_PEAK_N,
    A_VIOL,
    A_SUM_QDOT,
    A_SUM2_QDOT,
    A_SUM_Q,
    A_SUM2_Q,
    A_SUM_N,
    A_SUM2_N,
    A_COUNT,
    A_RETURN,
) = range(12)
NA = 12

# terminal metric columns
M_MISS, M_MISS_CLOSEST, M_MISS_NORTH, M_MISS_EAST, M_ALT_ERR, M_SPEED_ERR, M_TIME, M_REASON = range(8)
NM = 8

# violation bits and end reasons
VIOL_HEATING, VIOL_DYN_PRESSURE, VIOL_LOAD = 1, 2, 4
REASON_NONE, REASON_FLOOR, REASON_HEADING, REASON_VIOLATION, REASON_TIMEOUT = 0, 1, 2, 3, 4
REASON_NAMES = ("running", "altitude_floor", "heading_error", "constraint_violation", "time_limit")

NOBS = 9


def scenario_constants(s: Scenario) -> np.ndarray:
    """Pack a scenario's fixed numbers into the kernel's constant vector ``C`` (SI, radians)."""
    d2r = math.pi / 180.0
    c = np.zeros(NC)
    e, v, a, m, sim = s.earth, s.vehicle, s.actuator, s.mission, s.simulation
    c[C_RE], c[C_MU], c[C_OMEGA] = e.radius_m, e.mu_m3_s2, e.omega_rad_s
    c[C_RHO0], c[C_HS] = e.rho0_kg_m3, e.scale_height_m
    c[C_CL0], c[C_CL1], c[C_CL2] = v.lift_coeffs
    c[C_CD0], c[C_CD1], c[C_CD2] = v.drag_coeffs
    c[C_BANK_MIN], c[C_BANK_MAX] = (x * d2r for x in v.bank_limits_deg)
    c[C_AOA_MIN], c[C_AOA_MAX] = (x * d2r for x in v.aoa_limits_deg)
    c[C_VHOLD] = v.aoa_hold_speed_mps
    c[C_BANK_RATE] = a.bank_rate_max_deg_s * d2r
    c[C_AOA_RATE] = a.aoa_rate_max_deg_s * d2r
    c[C_LAG] = a.lag_s
    c[C_HTARG], c[C_VTARG], c[C_VTAU] = m.target_alt_m, m.target_speed_mps, m.vref_tau_m
    c[C_TMAX] = m.max_time_s
    c[C_DT], c[C_NFINE], c[C_FINE_R] = sim.dt_s, sim.fine_factor, sim.fine_radius_m
    c[C_NGUID] = round(sim.guidance_period_s / sim.dt_s)
    c[C_HFLOOR] = sim.alt_floor_m
    c[C_PSI_MAX] = sim.heading_err_max_deg * d2r
    c[C_QDOT_MAX], c[C_Q_MAX], c[C_N_MAX] = (
        sim.heating_max_w_m2,
        sim.dyn_pressure_max_pa,
        sim.load_max_mps2,
    )
    c[C_KHEAT] = sim.heating_coeff
    c[C_ENFORCE] = 1.0 if sim.enforce_constraints else 0.0
    # Reward of Eq. 20 (alpha = 1 on the shaping term, beta, epsilon, r_lim, h_lim).
    c[C_BETA], c[C_BONUS], c[C_R_LIM], c[C_H_LIM] = -0.1, 20.0, 1000.0, 1000.0
    if m.vref_profile:
        from hgg.tracking import load_profile

        prof = load_profile(m.vref_profile)
        c[C_PROFILE_N] = prof.shape[0]
        c = np.concatenate([c, prof.T.ravel()])
    return c


def max_guidance_steps(s: Scenario) -> int:
    """Upper bound on guidance steps in an episode (sizes the per-step noise arrays)."""
    return int(math.ceil(s.mission.max_time_s / s.simulation.guidance_period_s)) + 2


@jit
def _aero(x, p, c):  # type: ignore[no-untyped-def]
    """Density, lift and drag at state x with the episode's perturbed model."""
    rho = density(x[S_R] - c[C_RE], c[C_RHO0], c[C_HS], p[P_RHO_SCALE])
    cl, cd = coefficients(
        x[S_ALPHA], c[C_CL0], c[C_CL1], c[C_CL2], c[C_CD0], c[C_CD1], c[C_CD2]
    )
    lift, drag = lift_drag(rho, x[S_V], p[P_AREA], cl * p[P_CL_SCALE], cd * p[P_CD_SCALE])
    return rho, lift, drag


@jit
def _rates(x, args, out):  # type: ignore[no-untyped-def]
    """Full-state derivative: Eq. 1 plus the actuator lag of Eq. 5 and the attitude limits."""
    p, c, cmd_bank, cmd_aoa = args
    rho, lift, drag = _aero(x, p, c)
    dR, dth, dph, dV, dga, dps = state_rates(
        x[S_R], x[S_PHI], x[S_V], x[S_GAMMA], x[S_PSI], x[S_SIGMA], lift, drag, p[P_MASS],
        c[C_MU], c[C_OMEGA],
    )
    out[S_R], out[S_THETA], out[S_PHI] = dR, dth, dph
    out[S_V], out[S_GAMMA], out[S_PSI] = dV, dga, dps
    lag = c[C_LAG]
    if lag > 0.0:
        # Eq. 5: first-order lag, integrated with the state.
        out[S_DSIGMA] = (cmd_bank - x[S_DSIGMA]) / lag
        out[S_DALPHA] = (cmd_aoa - x[S_DALPHA]) / lag
    else:
        out[S_DSIGMA] = 0.0
        out[S_DALPHA] = 0.0
    rs = x[S_DSIGMA]
    if (x[S_SIGMA] >= c[C_BANK_MAX] and rs > 0.0) or (x[S_SIGMA] <= c[C_BANK_MIN] and rs < 0.0):
        rs = 0.0
    ra = x[S_DALPHA]
    if x[S_V] >= c[C_VHOLD]:
        ra = 0.0  # Sec. II.C: AoA held (at 40 deg) while V >= 4570 m/s
    elif (x[S_ALPHA] >= c[C_AOA_MAX] and ra > 0.0) or (x[S_ALPHA] <= c[C_AOA_MIN] and ra < 0.0):
        ra = 0.0
    out[S_SIGMA] = rs  # Eq. 1h
    out[S_ALPHA] = ra  # Eq. 1g


_rk4 = make_rk4(_rates)


@jit
def _chord2(x, tx, ty, tz):  # type: ignore[no-untyped-def]
    """Squared chord between the vehicle's and the target's unit ground vectors."""
    ux, uy, uz = unit_vector(x[S_THETA], x[S_PHI])
    dx, dy, dz = ux - tx, uy - ty, uz - tz
    return dx * dx + dy * dy + dz * dz


@jit
def _target(p, t_s):  # type: ignore[no-untyped-def]
    if t_s >= p[P_DIV_TIME]:
        return p[P_DIV_TLON], p[P_DIV_TLAT]
    return p[P_TLON], p[P_TLAT]


@jit
def _geometry(x, p, c, tlon, tlat):  # type: ignore[no-untyped-def]
    return guidance(
        x[S_R], x[S_THETA], x[S_PHI], x[S_V], x[S_GAMMA], x[S_PSI], tlon, tlat,
        c[C_RE], c[C_HTARG], p[P_VINIT], c[C_VTARG], c[C_VTAU],
    )


@jit
def _tracking_error(x, c, d, psi_err):  # type: ignore[no-untyped-def]
    """Velocity error against a tabulated reference (paper Sec. V.C, tracking controller).

    The reference speed, flight-path angle and heading offset from the great circle are
    interpolated in the range to go ``d``; the heading reference is the great-circle heading
    (psi - psi_err) plus that offset. Returns (psi_err, ve, vn, vu) against that reference.
    """
    m = int(c[C_PROFILE_N])
    dg = c[NC : NC + m]
    v_ref = np.interp(d, dg, c[NC + m : NC + 2 * m])
    g_ref = np.interp(d, dg, c[NC + 2 * m : NC + 3 * m])
    psi_ref = x[S_PSI] - psi_err + np.interp(d, dg, c[NC + 3 * m : NC + 4 * m])
    ve, vn, vu = velocity_enu(x[S_V], x[S_GAMMA], x[S_PSI])
    re, rn, ru = velocity_enu(v_ref, g_ref, psi_ref)
    return wrap_angle(x[S_PSI] - psi_ref), ve - re, vn - rn, vu - ru


@jit
def _observe_one(x, p, c, t_s, onoise, out):  # type: ignore[no-untyped-def]
    """Eq. 19 observation, times (1 + sensor noise); returns |v_err| for the reward."""
    tlon, tlat = _target(p, t_s)
    d, psi_err, _gerr, h_err, ve, vn, vu = _geometry(x, p, c, tlon, tlat)
    if c[C_PROFILE_N] > 0:
        psi_err, ve, vn, vu = _tracking_error(x, c, d, psi_err)
    raw = (ve, vn, vu, d, x[S_V], psi_err, h_err, x[S_ALPHA], x[S_SIGMA])
    for j in range(NOBS):
        out[j] = raw[j] * (1.0 + onoise[j])
    return math.sqrt(ve * ve + vn * vn + vu * vu)


@jit
def _path(x, p, c):  # type: ignore[no-untyped-def]
    rho, lift, drag = _aero(x, p, c)
    return (
        heating_rate(rho, x[S_V], c[C_KHEAT]),
        dynamic_pressure(rho, x[S_V]),
        load(lift, drag, p[P_MASS]),
    )


@jit
def _closest(xa, xb, tlon, tlat, radius):  # type: ignore[no-untyped-def]
    """Closest approach of the ground track to the target between two states [m].

    The two ground points are projected on the target's tangent plane, the nearest point of
    the segment between them is found, and its great-circle distance is returned.
    """
    ex, ey, ez, nx, ny, nz = east_north(tlon, tlat)
    ax, ay, az = unit_vector(xa[S_THETA], xa[S_PHI])
    bx, by, bz = unit_vector(xb[S_THETA], xb[S_PHI])
    pa_e, pa_n = ax * ex + ay * ey + az * ez, ax * nx + ay * ny + az * nz
    pb_e, pb_n = bx * ex + by * ey + bz * ez, bx * nx + by * ny + bz * nz
    de, dn = pb_e - pa_e, pb_n - pa_n
    dd = de * de + dn * dn
    s = 0.0
    if dd > 0.0:
        s = min(1.0, max(0.0, -(pa_e * de + pa_n * dn) / dd))
    cx, cy, cz = ax + s * (bx - ax), ay + s * (by - ay), az + s * (bz - az)
    norm = math.sqrt(cx * cx + cy * cy + cz * cz)
    lon = math.atan2(cy, cx)
    lat = math.asin(min(1.0, max(-1.0, cz / norm)))
    return haversine(lon, lat, tlon, tlat, radius)


@jit
def _step_one(i, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, work, xprev):  # type: ignore[no-untyped-def]
    x = X[i]
    p = P[i]
    c = C
    k = K[i]
    # Eq. 3 (reading notes): clip each action element to [-1, 1], scale by its rate limit.
    u0 = min(1.0, max(-1.0, actions[i, 0]))
    u1 = min(1.0, max(-1.0, actions[i, 1]))
    cmd_bank = u0 * c[C_BANK_RATE]
    cmd_aoa = u1 * c[C_AOA_RATE]
    if x[S_V] >= c[C_VHOLD]:
        cmd_aoa = 0.0  # AoA commands are ignored during the hold
    # Eq. 4: failure gain drawn per episode, Gaussian rate noise per guidance step.
    kk = min(k, ANOISE.shape[1] - 1)
    af_bank = cmd_bank * p[P_GAIN_BANK] + ANOISE[i, kk, 0]
    af_aoa = cmd_aoa * p[P_GAIN_AOA] + ANOISE[i, kk, 1]
    if c[C_LAG] <= 0.0:
        x[S_DSIGMA] = af_bank
        x[S_DALPHA] = af_aoa
    nfine = int(c[C_NFINE])
    dt_fine = c[C_DT] / nfine
    t0 = T[i]
    t_end = t0 + int(c[C_NGUID]) * nfine
    # A divert takes effect from the first guidance step at or after its time.
    tlon, tlat = _target(p, t0 * dt_fine)
    tx, ty, tz = unit_vector(tlon, tlat)
    # Within an integration step only cheap tests run: the fine-step switch compares chord
    # lengths instead of Haversine distances, and the pass-the-target test uses
    # cos(psi_err) = (a cos psi + b sin psi) / sqrt(a^2 + b^2), with (a, b) the east and north
    # components of the target direction. Both are exact rewrites of the guidance geometry
    # (the slerp direction of Eq. 15 projected on the horizontal is the target direction).
    half = 0.5 * c[C_FINE_R] / c[C_RE]
    chord2_fine = 4.0 * math.sin(half) * math.sin(half)
    cos_psi_max = math.cos(c[C_PSI_MAX])
    chord2 = _chord2(x, tx, ty, tz)
    args = (p, c, af_bank, af_aoa)
    reason = REASON_NONE
    viol = int(ACC[i, A_VIOL])
    qdot, q, nl = 0.0, 0.0, 0.0  # the loop runs at least once and sets them at the end state
    while T[i] < t_end:
        n = 1 if chord2 <= chord2_fine else min(nfine, t_end - T[i])
        for j in range(NX):
            xprev[j] = x[j]
        _rk4(x, n * dt_fine, args, work)
        x[S_SIGMA] = min(c[C_BANK_MAX], max(c[C_BANK_MIN], x[S_SIGMA]))
        x[S_ALPHA] = min(c[C_AOA_MAX], max(c[C_AOA_MIN], x[S_ALPHA]))
        T[i] += n
        qdot, q, nl = _path(x, p, c)
        ACC[i, A_PEAK_QDOT] = max(ACC[i, A_PEAK_QDOT], qdot)
        ACC[i, A_PEAK_Q] = max(ACC[i, A_PEAK_Q], q)
        ACC[i, A_PEAK_N] = max(ACC[i, A_PEAK_N], nl)
        now = 0
        if qdot > c[C_QDOT_MAX]:
            now |= VIOL_HEATING
        if q > c[C_Q_MAX]:
            now |= VIOL_DYN_PRESSURE
        if nl > c[C_N_MAX]:
            now |= VIOL_LOAD
        viol |= now
        st, ct = math.sin(x[S_THETA]), math.cos(x[S_THETA])
        sf, cf = math.sin(x[S_PHI]), math.cos(x[S_PHI])
        dx, dy, dz = cf * ct - tx, cf * st - ty, sf - tz
        chord2 = dx * dx + dy * dy + dz * dz
        a = -st * tx + ct * ty
        b = -sf * ct * tx - sf * st * ty + cf * tz
        along = a * math.cos(x[S_PSI]) + b * math.sin(x[S_PSI])
        if x[S_R] - c[C_RE] < c[C_HFLOOR]:
            reason = REASON_FLOOR
        elif along < cos_psi_max * math.sqrt(a * a + b * b):
            reason = REASON_HEADING
        elif now != 0 and c[C_ENFORCE] > 0.0:
            reason = REASON_VIOLATION
        if reason != REASON_NONE:
            break
    ACC[i, A_VIOL] = viol
    K[i] = k + 1
    t_s = T[i] * dt_fine
    if reason == REASON_NONE and t_s >= c[C_TMAX] - 1e-9:
        reason = REASON_TIMEOUT
    kn = min(k + 1, ONOISE.shape[1] - 1)
    verr = _observe_one(x, p, c, t_s, ONOISE[i, kn], OBS[i])
    # Eq. 20: shaping, control penalty, terminal bonus.
    sv = 0.1 * x[S_V]
    reward = math.exp(-(verr * verr) / (sv * sv)) + c[C_BETA] * math.sqrt(u0 * u0 + u1 * u1)
    ACC[i, A_SUM_QDOT] += qdot
    ACC[i, A_SUM2_QDOT] += qdot * qdot
    ACC[i, A_SUM_Q] += q
    ACC[i, A_SUM2_Q] += q * q
    ACC[i, A_SUM_N] += nl
    ACC[i, A_SUM2_N] += nl * nl
    ACC[i, A_COUNT] += 1.0
    TERM[i] = reason != REASON_NONE and reason != REASON_TIMEOUT
    TRUNC[i] = reason == REASON_TIMEOUT
    if reason != REASON_NONE:
        miss = haversine(x[S_THETA], x[S_PHI], tlon, tlat, c[C_RE])
        h_err = x[S_R] - c[C_RE] - c[C_HTARG]
        if reason != REASON_VIOLATION and reason != REASON_TIMEOUT:
            if miss < c[C_R_LIM] and abs(h_err) < c[C_H_LIM]:
                reward += c[C_BONUS]
        ex, ey, ez, nx, ny, nz = east_north(tlon, tlat)
        vx, vy, vz = unit_vector(x[S_THETA], x[S_PHI])
        MET[i, M_MISS] = miss
        MET[i, M_MISS_CLOSEST] = min(miss, _closest(xprev, x, tlon, tlat, c[C_RE]))
        MET[i, M_MISS_EAST] = c[C_RE] * (vx * ex + vy * ey + vz * ez)
        MET[i, M_MISS_NORTH] = c[C_RE] * (vx * nx + vy * ny + vz * nz)
        MET[i, M_ALT_ERR] = h_err
        MET[i, M_SPEED_ERR] = x[S_V] - c[C_VTARG]
        MET[i, M_TIME] = t_s
        MET[i, M_REASON] = reason
    ACC[i, A_RETURN] += reward
    REW[i] = reward


@jit
def step_batch(X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, WORK):  # type: ignore[no-untyped-def]
    """Advance every episode by one guidance period under ``actions`` (N, 2), in place.

    ``WORK`` is scratch of shape (N, 6, NX). Writes OBS (N, 9), REW (N,), TERM (N,) and
    TRUNC (N,); for episodes that end, MET rows.
    """
    for i in range(X.shape[0]):
        _step_one(
            i, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET,
            WORK[i, :5], WORK[i, 5],
        )


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def step_batch_parallel(X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, WORK):  # type: ignore[no-untyped-def]
    """:func:`step_batch` with the episodes spread over numba's threads.

    Episodes are independent, so the result is the same for any thread count. Worth it for
    large batches on an otherwise idle machine (evaluation); in training, torch wants the
    cores, and a spinning thread pool only gets in its way.
    """
    for i in prange(X.shape[0]):
        _step_one(
            i, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET,
            WORK[i, :5], WORK[i, 5],
        )


@jit
def observe_batch(idx, X, T, K, P, C, ONOISE, OBS):  # type: ignore[no-untyped-def]
    """Write the observation of the episodes ``idx`` into ``OBS`` (used after a reset)."""
    for m in range(idx.shape[0]):
        i = idx[m]
        kn = min(K[i], ONOISE.shape[1] - 1)
        t_s = T[i] * C[C_DT] / C[C_NFINE]
        _observe_one(X[i], P[i], C, t_s, ONOISE[i, kn], OBS[i])


@jit
def derivatives(x, p, c, cmd_bank, cmd_aoa):  # type: ignore[no-untyped-def]
    """Full-state derivative at one state, for tests and linearisation (rates in rad/s)."""
    out = np.zeros(NX)
    _rates(x, (p, c, cmd_bank, cmd_aoa), out)
    return out


@jit
def path_quantities(x, p, c):  # type: ignore[no-untyped-def]
    """(heating rate [W/m^2], dynamic pressure [Pa], load [m/s^2]) at one state."""
    return _path(x, p, c)
