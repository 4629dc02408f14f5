# ruff: noqa: F405  (the layout names come from the star import of hgg.model.kernel_layout)
"""The one compiled simulation kernel: N glide episodes advanced one guidance period at a time.

Both :class:`hgg.envs.GlideEnv` (N = 1) and :class:`hgg.envs.GlideVecEnv` (any N) call
:func:`step_batch` and :func:`observe_batch`; nothing else integrates the equations of motion.

How it is fast: episodes go through in blocks of W = 8 lanes. Within a guidance step, each
integration step runs the right-hand side (:func:`_rates_lane`) and the checks after the step
(:func:`_after_step`) as loops over the 8 lanes that LLVM turns into SIMD code, one
instruction for all 8 episodes (AVX-512; 2 x 4 on AVX2). That needs three things: the physics
written branch-free with scalar arguments and inlined into the loop, elementary functions the
vectoriser can widen (:mod:`hgg.core.vmath`; libm calls stay scalar), and a block workspace in
which the compiler can see that rows do not overlap (one flat array, rows at fixed offsets;
``F_*`` in :mod:`hgg.model.kernel_layout`). Everything else (actions, observation, reward,
metrics) runs once per episode per guidance step, in scalar code. Every lane runs the same
instructions, so an episode's numbers do not depend on its place in the batch (tested).

The arrays it works on, their columns and rows (``S_*``, ``P_*``, ``C_*``, ``A_*``,
``M_*``, ``F_*``) are in :mod:`hgg.model.kernel_layout`, and the packing of a scenario into
``C`` in :mod:`hgg.model.kernel_pack`; their names are imported here too, so ``kernel.S_R``
and ``kernel.scenario_constants`` keep working.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hgg.core import vmath
from hgg.core._jit import FASTMATH, jit, jit_inline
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
from hgg.core.integrator import make_rk4_lanes

# The layout's names are the kernel's: its compiled functions read them as constants, and
# callers use them as kernel.S_R and so on.
from hgg.model.kernel_layout import *  # noqa: F403
from hgg.model.kernel_pack import max_guidance_steps, scenario_constants  # noqa: F401
from hgg.model.kernel_route import (
    advance_waypoints,
    count_effort,
    load_zones,
    route_errors,
    zones_after_step,
)


@jit
def _rate_constants(c):  # type: ignore[no-untyped-def]
    """The scenario constants :func:`_rates_lane` needs, as a tuple of floats."""
    return (
        c[C_RE], c[C_RHO0], c[C_HS], c[C_CL0], c[C_CL1], c[C_CL2], c[C_CD0], c[C_CD1],
        c[C_CD2], c[C_MU], c[C_OMEGA], c[C_LAG], c[C_BANK_MIN], c[C_BANK_MAX], c[C_AOA_MIN],
        c[C_AOA_MAX], c[C_VHOLD],
    )


@jit_inline
def _rates_lane(R, th, ph, V, ga, ps, al, sg, dsg, dal, mass, area, cls, cds, rhos, cmd_bank, cmd_aoa, k):  # type: ignore[no-untyped-def]
    """Full-state derivative of one episode: Eq. 1 with the perturbed aerodynamics and
    density, the actuator lag of Eq. 5, the AoA hold and the attitude limits.

    Scalars in, scalars out and branch-free, so a loop over lanes vectorises; ``k`` is the
    tuple of scenario constants made by :func:`_rate_constants`.
    """
    re, rho0, hs, cl0, cl1, cl2, cd0, cd1, cd2, mu, omega, lag, bmin, bmax, amin, amax, vhold = k
    rho = density(R - re, rho0, hs, rhos)
    cl, cd = coefficients(al, cl0, cl1, cl2, cd0, cd1, cd2)
    lift, drag = lift_drag(rho, V, area, cl * cls, cd * cds)
    dR, dth, dph, dV, dga, dps = state_rates(R, ph, V, ga, ps, sg, lift, drag, mass, mu, omega)
    # Eq. 5: first-order lag, integrated with the state (no lag: the rates are set directly).
    ddsg = (cmd_bank - dsg) / lag if lag > 0.0 else 0.0
    ddal = (cmd_aoa - dal) / lag if lag > 0.0 else 0.0
    at_bank_limit = (sg >= bmax and dsg > 0.0) or (sg <= bmin and dsg < 0.0)
    rs = 0.0 if at_bank_limit else dsg  # Eq. 1h
    # Eq. 1g; Sec. II.C: AoA held (at 40 deg) while V >= 4570 m/s
    at_aoa_limit = (al >= amax and dal > 0.0) or (al <= amin and dal < 0.0)
    ra = 0.0 if (V >= vhold or at_aoa_limit) else dal
    return dR, dth, dph, dV, dga, dps, ra, rs, ddsg, ddal


@jit
def _rates(x, args, out):  # type: ignore[no-untyped-def]
    """:func:`_rates_lane` on one state vector ``x`` (NX,); ``args = (p, c, bank, aoa)``."""
    p, c, cmd_bank, cmd_aoa = args
    d = _rates_lane(
        x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9],
        p[P_MASS], p[P_AREA], p[P_CL_SCALE], p[P_CD_SCALE], p[P_RHO_SCALE], cmd_bank, cmd_aoa,
        _rate_constants(c),
    )
    for j in range(NX):
        out[j] = d[j]


@jit_inline
def _rates_block(F, src, dst, k):  # type: ignore[no-untyped-def]
    """:func:`_rates_lane` on the W lanes of a block workspace ``F``: reads the states in rows
    ``src .. src + NX - 1``, the lane parameters and commands in rows ``F_PM ..``, ``F_CB``,
    ``F_CA``, and writes the derivatives to rows ``dst ..``; ``k`` from :func:`_rate_constants`.
    Inlined, so ``src`` and ``dst`` are constants where it is used."""
    for lane in range(W):
        d = _rates_lane(
            F[src * W + lane], F[(src + 1) * W + lane], F[(src + 2) * W + lane],
            F[(src + 3) * W + lane], F[(src + 4) * W + lane], F[(src + 5) * W + lane],
            F[(src + 6) * W + lane], F[(src + 7) * W + lane], F[(src + 8) * W + lane],
            F[(src + 9) * W + lane], F[F_PM * W + lane], F[(F_PM + 1) * W + lane],
            F[(F_PM + 2) * W + lane], F[(F_PM + 3) * W + lane], F[(F_PM + 4) * W + lane],
            F[F_CB * W + lane], F[F_CA * W + lane], k,
        )
        for j in range(NX):
            F[(dst + j) * W + lane] = d[j]


_rk4_lanes = make_rk4_lanes(_rates_block, NX, W, F_X, F_K, F_H)


@jit_inline
def _path_lane(R, V, al, mass, area, cls, cds, rhos, k, kheat):  # type: ignore[no-untyped-def]
    """(heating rate [W/m^2], dynamic pressure [Pa], load [m/s^2]) of Eq. 8 at one state;
    ``k`` as for :func:`_rates_lane`, ``kheat`` the heating coefficient."""
    re, rho0, hs, cl0, cl1, cl2, cd0, cd1, cd2 = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8]
    rho = density(R - re, rho0, hs, rhos)
    cl, cd = coefficients(al, cl0, cl1, cl2, cd0, cd1, cd2)
    lift, drag = lift_drag(rho, V, area, cl * cls, cd * cds)
    return heating_rate(rho, V, kheat), dynamic_pressure(rho, V), load(lift, drag, mass)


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
def _to_track(ve, vn, psi_ref):  # type: ignore[no-untyped-def]
    """East/north components to (along, left of) a track of heading ``psi_ref`` (from east,
    counter-clockwise) [same unit as the inputs]."""
    cp, sp = math.cos(psi_ref), math.sin(psi_ref)
    return ve * cp + vn * sp, -ve * sp + vn * cp


@jit
def _observe_one(x, p, c, t_s, first_wp, onoise, out):  # type: ignore[no-untyped-def]
    """Eq. 19 observation, times (1 + sensor noise); returns |v_err| for the reward.

    ``first_wp`` is the first waypoint not yet passed: while any remain, the velocity field
    follows the route spline (:func:`hgg.model.kernel_route.route_errors`), else the great
    circle to the target (Eq. 15).
    """
    tlon, tlat = _target(p, t_s)
    ph, ps, sg = x[S_PHI], x[S_PSI], x[S_SIGMA]
    mirror = p[P_MIRROR] > 0.5
    if mirror:
        # Mirror frame: observe the state's mirror image about the equatorial plane
        # (latitude, heading from east and bank change sign, target latitude too).
        ph, ps, sg, tlat = -ph, -ps, -sg, -tlat
    vinit = p[P_VINIT]
    if c[C_VDECAY] > 0.0:
        # Mission.vref_decay_s: V_init of Eq. 18a returns from the value that starts the
        # profile at the initial speed to the initial speed itself (the paper's).
        vinit = p[P_VINIT0] + (vinit - p[P_VINIT0]) * math.exp(-t_s / c[C_VDECAY])
    if p[P_NWP] > first_wp:
        d, psi_err, _gerr, h_err, ve, vn, vu = route_errors(
            x, ph, ps, p, c, first_wp, mirror, tlon, tlat, vinit)
    else:
        d, psi_err, _gerr, h_err, ve, vn, vu = guidance(
            x[S_R], x[S_THETA], ph, x[S_V], x[S_GAMMA], ps, tlon, tlat,
            c[C_RE], c[C_HTARG], vinit, c[C_VTARG], c[C_VTAU],
        )
    if c[C_PROFILE_N] > 0:  # never with the mirror frame (hgg.model.params.Scenario refuses it)
        psi_err, ve, vn, vu = _tracking_error(x, c, d, psi_err)
    if c[C_VFRAME] > 0.5:
        # Along and across the reference track instead of east and north: a rotation by the
        # reference heading psi_ref = psi - psi_err, so |v_err| and the reward are unchanged,
        # and the same error reads the same whichever way the flight points.
        ve, vn = _to_track(ve, vn, ps - psi_err)
    raw = (ve, vn, vu, d, x[S_V], psi_err, h_err, x[S_ALPHA], sg)
    for j in range(NOBS):
        out[j] = raw[j] * (1.0 + onoise[j])
    if out.shape[0] >= NOBS + NROT:
        # The Earth's angular velocity as a unit vector, in the frame of elements 0-2:
        # (0, cos lat, sin lat) east/north/up, turned like the velocity error in the track
        # frame. With it the policy can tell how the Coriolis and transport terms of Eq. 1
        # act on its flight (they depend on latitude and heading).
        we, wn, wu = 0.0, math.cos(ph), math.sin(ph)
        if c[C_VFRAME] > 0.5:
            we, wn = _to_track(we, wn, ps - psi_err)
        rot = (we, wn, wu)
        for j in range(NROT):
            out[NOBS + j] = rot[j] * (1.0 + onoise[NOBS + j])
    return math.sqrt(ve * ve + vn * vn + vu * vu)


@jit
def _path(x, p, c):  # type: ignore[no-untyped-def]
    return _path_lane(
        x[S_R], x[S_V], x[S_ALPHA], p[P_MASS], p[P_AREA], p[P_CL_SCALE], p[P_CD_SCALE],
        p[P_RHO_SCALE], _rate_constants(c), c[C_KHEAT],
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


# -- the guidance step, W episodes side by side ------------------------------------------------

@jit
def _load_block(i0, m, X, T, P, C, actions, ANOISE, K, ACC, F):  # type: ignore[no-untyped-def]
    """Copy episodes i0 .. i0 + m - 1 into the lanes of a block and apply their actions.

    Lanes past ``m`` repeat the last episode, so every lane holds a valid state, and are
    marked invalid: they are computed and never written back.
    """
    c = C
    nfine = int(c[C_NFINE])
    dt_fine = c[C_DT] / nfine
    for lane in range(W):
        i = i0 + min(lane, m - 1)
        x, p = X[i], P[i]
        for j in range(NX):
            F[(F_X + j) * W + lane] = x[j]
        F[F_PM * W + lane] = p[P_MASS]
        F[(F_PM + 1) * W + lane] = p[P_AREA]
        F[(F_PM + 2) * W + lane] = p[P_CL_SCALE]
        F[(F_PM + 3) * W + lane] = p[P_CD_SCALE]
        F[(F_PM + 4) * W + lane] = p[P_RHO_SCALE]
        # Eq. 3 (reading notes): clip each action element to [-1, 1], scale by its rate limit.
        u0 = min(1.0, max(-1.0, actions[i, 0]))
        u1 = min(1.0, max(-1.0, actions[i, 1]))
        cmd_bank = u0 * c[C_BANK_RATE]
        if p[P_MIRROR] > 0.5:
            cmd_bank = -cmd_bank  # the policy commands the bank of the mirror image
        cmd_aoa = 0.0 if x[S_V] >= c[C_VHOLD] else u1 * c[C_AOA_RATE]  # ignored in the hold
        # Eq. 4: failure gain drawn per episode, Gaussian rate noise per guidance step.
        kk = min(K[i], ANOISE.shape[1] - 1)
        cb = cmd_bank * p[P_GAIN_BANK] + ANOISE[i, kk, 0]
        ca = cmd_aoa * p[P_GAIN_AOA] + ANOISE[i, kk, 1]
        F[F_CB * W + lane], F[F_CA * W + lane] = cb, ca
        if c[C_LAG] <= 0.0:
            F[(F_X + S_DSIGMA) * W + lane] = cb
            F[(F_X + S_DALPHA) * W + lane] = ca
        # A divert takes effect from the first guidance step at or after its time.
        tlon, tlat = _target(p, T[i] * dt_fine)
        tx, ty, tz = unit_vector(tlon, tlat)
        F[F_TX * W + lane], F[F_TY * W + lane], F[F_TZ * W + lane] = tx, ty, tz
        F[F_CHORD2 * W + lane] = _chord2(x, tx, ty, tz)
        F[F_PK_QDOT * W + lane] = ACC[i, A_PEAK_QDOT]
        F[F_PK_Q * W + lane] = ACC[i, A_PEAK_Q]
        F[F_PK_N * W + lane] = ACC[i, A_PEAK_N]
        F[F_QDOT * W + lane], F[F_Q * W + lane], F[F_N * W + lane] = 0.0, 0.0, 0.0
        F[F_T * W + lane] = T[i]
        F[F_TEND * W + lane] = T[i] + int(c[C_NGUID]) * nfine
        F[F_REASON * W + lane] = REASON_NONE
        F[F_VIOL * W + lane] = ACC[i, A_VIOL]
        F[F_VALID * W + lane] = 1.0 if lane < m else 0.0
        # The pass-the-target end test is armed once every waypoint is passed: on a route,
        # the heading error to the target is large by design until then.
        F[F_ENDTEST * W + lane] = 1.0 if ACC[i, A_NEXT_WP] >= p[P_NWP] else 0.0
        load_zones(p, ACC[i], F, lane)


@jit
def _integrate_block(C, F):  # type: ignore[no-untyped-def]
    """Integrate every lane of a block through one guidance period, or until its episode ends.

    Each pass takes one integration step on every lane still running: 1 s, or 1/20 of it
    within 10 km of the target, and never past the end of the guidance period; lanes that
    have finished rest (zero step). A block therefore costs as many passes as its slowest
    lane needs: 5 in the open, up to 100 when a lane is near the target.
    """
    c = C
    nfine = float(c[C_NFINE])
    dt_fine = c[C_DT] / nfine
    half = 0.5 * c[C_FINE_R] / c[C_RE]
    chord2_fine = 4.0 * math.sin(half) * math.sin(half)
    cos_psi_max = math.cos(c[C_PSI_MAX])
    k = _rate_constants(c)
    zones = False
    for lane in range(W):
        zones = zones or F[F_NZONE * W + lane] > 0.0
    while True:
        running = 0.0
        for lane in range(W):
            t, tend = F[F_T * W + lane], F[F_TEND * W + lane]
            go = F[F_VALID * W + lane] > 0.0 and F[F_REASON * W + lane] == REASON_NONE and t < tend
            n = 1.0 if F[F_CHORD2 * W + lane] <= chord2_fine else min(nfine, tend - t)
            F[F_NSTEP * W + lane] = n if go else 0.0
            F[F_ACTIVE * W + lane] = 1.0 if go else 0.0
            F[F_H * W + lane] = n * dt_fine if go else 0.0
            running += 1.0 if go else 0.0
        if running == 0.0:
            break
        for j in range(NX):
            for lane in range(W):
                x = F[(F_X + j) * W + lane]
                xp = F[(F_XPREV + j) * W + lane]
                F[(F_XPREV + j) * W + lane] = x if F[F_ACTIVE * W + lane] > 0.0 else xp
        _rk4_lanes(F, k)
        _after_step(c, F, k, cos_psi_max)
        if zones:
            zones_after_step(c, F)


@jit
def _after_step(c, F, k, cos_psi_max):  # type: ignore[no-untyped-def]
    """After an integration step, on every active lane: attitude limits, path quantities and
    their peaks, violations, the distance for the fine-step switch and the end tests.

    Only cheap tests run here: the fine-step switch compares chord lengths instead of
    Haversine distances, and the pass-the-target test uses
    cos(psi_err) = (a cos psi + b sin psi) / sqrt(a^2 + b^2), with (a, b) the east and north
    components of the target direction. Both are exact rewrites of the guidance geometry
    (the slerp direction of Eq. 15 projected on the horizontal is the target direction).
    """
    bmin, bmax, amin, amax = c[C_BANK_MIN], c[C_BANK_MAX], c[C_AOA_MIN], c[C_AOA_MAX]
    kheat, qdot_max, q_max, n_max = c[C_KHEAT], c[C_QDOT_MAX], c[C_Q_MAX], c[C_N_MAX]
    re, hfloor = c[C_RE], c[C_HFLOOR]
    enforce = c[C_ENFORCE] > 0.0
    for lane in range(W):
        on = F[F_ACTIVE * W + lane] > 0.0
        xsg, xal = F[(F_X + S_SIGMA) * W + lane], F[(F_X + S_ALPHA) * W + lane]
        al = min(amax, max(amin, xal)) if on else xal
        F[(F_X + S_SIGMA) * W + lane] = min(bmax, max(bmin, xsg)) if on else xsg
        F[(F_X + S_ALPHA) * W + lane] = al
        F[F_T * W + lane] += F[F_NSTEP * W + lane]
        R, V = F[(F_X + S_R) * W + lane], F[(F_X + S_V) * W + lane]
        qdot, q, nl = _path_lane(
            R, V, al, F[F_PM * W + lane], F[(F_PM + 1) * W + lane], F[(F_PM + 2) * W + lane],
            F[(F_PM + 3) * W + lane], F[(F_PM + 4) * W + lane], k, kheat,
        )
        pk0, pk1, pk2 = F[F_PK_QDOT * W + lane], F[F_PK_Q * W + lane], F[F_PK_N * W + lane]
        F[F_QDOT * W + lane] = qdot if on else F[F_QDOT * W + lane]
        F[F_Q * W + lane] = q if on else F[F_Q * W + lane]
        F[F_N * W + lane] = nl if on else F[F_N * W + lane]
        F[F_PK_QDOT * W + lane] = max(pk0, qdot) if on else pk0
        F[F_PK_Q * W + lane] = max(pk1, q) if on else pk1
        F[F_PK_N * W + lane] = max(pk2, nl) if on else pk2
        now = (
            (VIOL_HEATING if qdot > qdot_max else 0)
            | (VIOL_DYN_PRESSURE if q > q_max else 0)
            | (VIOL_LOAD if nl > n_max else 0)
        )
        viol = int(F[F_VIOL * W + lane])
        F[F_VIOL * W + lane] = float(viol | now) if on else F[F_VIOL * W + lane]
        th, ph = F[(F_X + S_THETA) * W + lane], F[(F_X + S_PHI) * W + lane]
        ps = F[(F_X + S_PSI) * W + lane]
        st, ct = vmath.sin(th), vmath.cos(th)
        sf, cf = vmath.sin(ph), vmath.cos(ph)
        sp, cp = vmath.sin(ps), vmath.cos(ps)
        tx, ty, tz = F[F_TX * W + lane], F[F_TY * W + lane], F[F_TZ * W + lane]
        dx, dy, dz = cf * ct - tx, cf * st - ty, sf - tz
        chord2 = dx * dx + dy * dy + dz * dz
        a = -st * tx + ct * ty
        b = -sf * ct * tx - sf * st * ty + cf * tz
        passed = (a * cp + b * sp < cos_psi_max * math.sqrt(a * a + b * b)) & (
            F[F_ENDTEST * W + lane] > 0.0)
        reason = (
            REASON_FLOOR if R - re < hfloor
            else (REASON_HEADING if passed
                  else (REASON_VIOLATION if (now != 0 and enforce) else REASON_NONE))
        )
        F[F_REASON * W + lane] = float(reason) if on else F[F_REASON * W + lane]
        F[F_CHORD2 * W + lane] = chord2 if on else F[F_CHORD2 * W + lane]


@jit
def _finish_one(i, lane, X, T, K, P, C, actions, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F):  # type: ignore[no-untyped-def]
    """Write lane ``lane`` back to episode ``i``: state, observation, reward of Eq. 20 and,
    if the episode has ended, its terminal metrics."""
    c = C
    x, p = X[i], P[i]
    lon0, lat0 = x[S_THETA], x[S_PHI]  # where this guidance step began
    for j in range(NX):
        x[j] = F[(F_X + j) * W + lane]
    T[i] = int(F[F_T * W + lane])
    ACC[i, A_PEAK_QDOT] = F[F_PK_QDOT * W + lane]
    ACC[i, A_PEAK_Q] = F[F_PK_Q * W + lane]
    ACC[i, A_PEAK_N] = F[F_PK_N * W + lane]
    ACC[i, A_VIOL] = F[F_VIOL * W + lane]
    ACC[i, A_ZCLEAR] = F[F_ZCLEAR * W + lane]
    advance_waypoints(lon0, lat0, x[S_THETA], x[S_PHI], p, ACC[i], c[C_RE])
    count_effort(x[S_SIGMA], x[S_DSIGMA], ACC[i])
    reason = int(F[F_REASON * W + lane])
    k = K[i]
    K[i] = k + 1
    nfine = int(c[C_NFINE])
    dt_fine = c[C_DT] / nfine
    t_s = T[i] * dt_fine
    if reason == REASON_NONE and t_s >= c[C_TMAX] - 1e-9:
        reason = REASON_TIMEOUT
    kn = min(k + 1, ONOISE.shape[1] - 1)
    verr = _observe_one(x, p, c, t_s, ACC[i, A_NEXT_WP], ONOISE[i, kn], OBS[i])
    # Eq. 20: shaping, control penalty, terminal bonus.
    u0 = min(1.0, max(-1.0, actions[i, 0]))
    u1 = min(1.0, max(-1.0, actions[i, 1]))
    sv = 0.1 * x[S_V]
    reward = math.exp(-(verr * verr) / (sv * sv)) + c[C_BETA] * math.sqrt(u0 * u0 + u1 * u1)
    qdot, q, nl = F[F_QDOT * W + lane], F[F_Q * W + lane], F[F_N * W + lane]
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
        # the target in force during this guidance step (set at its start)
        t0 = int(F[F_TEND * W + lane]) - int(c[C_NGUID]) * nfine
        tlon, tlat = _target(p, t0 * dt_fine)
        miss = haversine(x[S_THETA], x[S_PHI], tlon, tlat, c[C_RE])
        h_err = x[S_R] - c[C_RE] - c[C_HTARG]
        if reason != REASON_VIOLATION and reason != REASON_TIMEOUT:
            if miss < c[C_R_LIM] and abs(h_err) < c[C_H_LIM]:
                reward += c[C_BONUS]
                if c[C_VBONUS] > 0.0:
                    dv = (x[S_V] - c[C_VTARG]) / c[C_VSIGMA]
                    reward += c[C_VBONUS] * math.exp(-dv * dv)
                if c[C_MBONUS] > 0.0:
                    dm = miss / c[C_MSIGMA]
                    reward += c[C_MBONUS] * math.exp(-dm * dm)
                if c[C_ABONUS] > 0.0:
                    dh = h_err / c[C_ASIGMA]
                    reward += c[C_ABONUS] * math.exp(-dh * dh)
        ex, ey, ez, nx, ny, nz = east_north(tlon, tlat)
        vx, vy, vz = unit_vector(x[S_THETA], x[S_PHI])
        xprev = np.empty(NX)
        for j in range(NX):
            xprev[j] = F[(F_XPREV + j) * W + lane]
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
def _step_block(b, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F):  # type: ignore[no-untyped-def]
    i0 = b * W
    m = min(W, X.shape[0] - i0)
    Fb = F[b]
    _load_block(i0, m, X, T, P, C, actions, ANOISE, K, ACC, Fb)
    _integrate_block(C, Fb)
    for lane in range(m):
        _finish_one(
            i0 + lane, lane, X, T, K, P, C, actions, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, Fb
        )


@jit
def step_batch(X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F):  # type: ignore[no-untyped-def]
    """Advance every episode by one guidance period under ``actions`` (N, 2), in place.

    Episodes go through in blocks of :data:`W`, integrated side by side; ``F`` is the
    scratch from :func:`make_workspace`. Writes OBS (N, 9), REW (N,), TERM (N,) and
    TRUNC (N,); for episodes that end, MET rows. An episode's result does not depend on its
    block, its lane or the other episodes: every lane runs the same instructions.
    """
    for b in range(F.shape[0]):
        _step_block(b, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F)


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def step_batch_parallel(X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F):  # type: ignore[no-untyped-def]
    """:func:`step_batch` with the blocks spread over numba's threads.

    Blocks are independent, so the result is the same for any thread count. Worth it for
    large batches on an otherwise idle machine (evaluation); in training, torch wants the
    cores, and a spinning thread pool only gets in its way.
    """
    for b in prange(F.shape[0]):
        _step_block(b, X, T, K, P, C, actions, ANOISE, ONOISE, ACC, OBS, REW, TERM, TRUNC, MET, F)


@jit
def observe_batch(idx, X, T, K, P, C, ACC, ONOISE, OBS):  # type: ignore[no-untyped-def]
    """Write the observation of the episodes ``idx`` into ``OBS`` (used after a reset)."""
    for m in range(idx.shape[0]):
        i = idx[m]
        kn = min(K[i], ONOISE.shape[1] - 1)
        t_s = T[i] * C[C_DT] / C[C_NFINE]
        _observe_one(X[i], P[i], C, t_s, ACC[i, A_NEXT_WP], ONOISE[i, kn], OBS[i])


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


@jit
def propagate(x, p, c, h, steps, cmd_bank=0.0, cmd_aoa=0.0):  # type: ignore[no-untyped-def]
    """Integrate one state ``steps`` RK4 steps of ``h`` seconds with the kernel's integrator.

    Bare dynamics (Eq. 1 with the actuator model) under constant commanded rates [rad/s]:
    no attitude clamping, no end tests. Returns the new state (NX,); for tests and studies.
    """
    F = np.zeros(NF * W)
    for lane in range(W):
        for j in range(NX):
            F[(F_X + j) * W + lane] = x[j]
        F[F_PM * W + lane], F[(F_PM + 1) * W + lane] = p[P_MASS], p[P_AREA]
        F[(F_PM + 2) * W + lane], F[(F_PM + 3) * W + lane] = p[P_CL_SCALE], p[P_CD_SCALE]
        F[(F_PM + 4) * W + lane] = p[P_RHO_SCALE]
        F[F_CB * W + lane], F[F_CA * W + lane] = cmd_bank, cmd_aoa
        F[F_H * W + lane] = h
    k = _rate_constants(c)
    for _ in range(steps):
        _rk4_lanes(F, k)
    out = np.empty(NX)
    for j in range(NX):
        out[j] = F[(F_X + j) * W]
    return out
