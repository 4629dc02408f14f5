"""The NPC's predictor, compiled with numba: one flight of the guidance law, flown ahead.

**Predictor.** :func:`predict_one` integrates the equations of motion of :mod:`hgg.core`
(Eq. 1, drag polar, exponential atmosphere, the same functions the kernel calls) from the
current navigation state to the target energy with the *nominal* model, the lift and drag of
which are scaled by the filters' estimates ``k_L``, ``k_D``. It flies the guidance law the
controller flies:

* bank magnitude linear in the energy e = mu / r - V^2 / 2 (FNPEG, Lu 2014, Eq. 16 there):
  |sigma|(e) = sigma_0 + (sigma_f - sigma_0) (e - e_now) / (e_f - e_now);
* bank sign from the heading-error corridor (:func:`corridor`), with the bank slewing at the
  actuator's rate limit, so that a predicted reversal costs what a flown one costs;
* AoA held at 40 deg while V >= 4570 m/s, then linear in V down to the free final AoA
  ``alpha_f`` at the target speed (the second degree of freedom), slewing at 4 deg/s;
* the path-constraint limits of :func:`bank_limit` (heating, dynamic pressure) and
  :func:`aoa_limit` (load), whose peaks it records.

RK4 in time with step ``dt`` (default 10 s); the terminal values are interpolated linearly in
energy between the last two steps. Two switches in ``pc`` serve the terminal phase:
``Q_PERIOD`` > 0 evaluates the law once per guidance period with the angles ramping to the
command by the period's end (the controller's lag-inverting rate commands), and
``Q_TO_PASS`` > 0 makes a ``hold_sign`` prediction run on past the target energy to where
the vehicle passes the target (where the flight ends). The state vector is (R, theta, phi, V, gamma, psi, sigma,
alpha).

The corrector that searches over these predictions is :mod:`hgg.baselines.npc.corrector`.

All functions take a constant vector ``pc`` (:func:`hgg.baselines.npc.config.predictor_constants`,
the columns ``Q_*`` below) and work in SI units and radians. :func:`predict_one` is one
compiled function of about 150 lines and stays whole: split, its loop could be compiled (and
rounded) differently.
"""

from __future__ import annotations

import math

import numpy as np

from hgg.core._jit import jit
from hgg.core.aerodynamics import coefficients, lift_drag
from hgg.core.atmosphere import density
from hgg.core.constraints import dynamic_pressure, heating_rate
from hgg.core.eom import state_rates
from hgg.core.geometry import haversine

# predictor constant columns
(
    Q_RE, Q_MU, Q_OMEGA, Q_RHO0, Q_HS, Q_CL0, Q_CL1, Q_CL2, Q_CD0, Q_CD1, Q_CD2, Q_MASS,
    Q_AREA, Q_KHEAT, Q_VHOLD, Q_AHOLD, Q_BRATE, Q_ARATE, Q_HTARG, Q_VTARG, Q_EF, Q_QMAX,
    Q_QDOTMAX, Q_NMAX, Q_COR0, Q_COR1, Q_COR_V0, Q_SIGF, Q_DT, Q_TMAX, Q_AMIN, Q_AMAX,
    Q_SIGMAX, Q_BAND, Q_TAU_H, Q_TAU_G, Q_TOL, Q_ITERS, Q_DALPHA, Q_AF_MIN, Q_AF_MAX,
    Q_AF_STEP, Q_PERIOD, Q_TO_PASS, Q_NTAB,
) = range(45)
NQ = 45
"""Length of the fixed part of ``pc``; the load table (AoA [rad], sqrt(C_L^2 + C_D^2))
follows as two blocks of ``pc[Q_NTAB]`` numbers."""

# prediction outputs
(O_S, O_H, O_V, O_T, O_PK_QDOT, O_PK_Q, O_PK_N, O_REV, O_GAMMA, O_OK, O_XR, O_HX, O_LON,
 O_LAT) = range(14)
NO = 14


@jit
def energy(R, V, mu):  # type: ignore[no-untyped-def]
    """FNPEG energy-like variable e = mu / r - V^2 / 2 [m^2/s^2]; it grows as drag slows the
    vehicle, from about 3.38e7 at the start to 6.11e7 at the target (25 km, 1500 m/s)."""
    return mu / R - 0.5 * V * V


@jit
def corridor(V, pc):  # type: ignore[no-untyped-def]
    """Half-width of the heading-error corridor [rad], linear in speed: pc[Q_COR0] at
    pc[Q_COR_V0] and above, pc[Q_COR1] at the target speed and below."""
    vt, v0 = pc[Q_VTARG], pc[Q_COR_V0]
    w = min(1.0, max(0.0, (V - vt) / (v0 - vt)))
    return pc[Q_COR1] + (pc[Q_COR0] - pc[Q_COR1]) * w


@jit
def bearing(lon, lat, tlon, tlat):  # type: ignore[no-untyped-def]
    """Great-circle heading from a point to the target [rad], 0 east, pi/2 north (the same
    direction as the env's psi_ref, Eqs. 15-16, written in closed form)."""
    dl = tlon - lon
    a = math.cos(tlat) * math.sin(dl)
    b = math.cos(lat) * math.sin(tlat) - math.sin(lat) * math.cos(tlat) * math.cos(dl)
    return math.atan2(b, a)


@jit
def wrap(a):  # type: ignore[no-untyped-def]
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@jit
def aoa_limit(q, kL, kD, pc):  # type: ignore[no-untyped-def]
    """Largest AoA [rad] whose load sqrt(L^2 + D^2) / m (Eq. 8c) stays within pc[Q_NMAX]
    at dynamic pressure ``q`` [Pa], with lift and drag scaled by the estimates.

    Inverts the tabulated sqrt(C_L^2 + C_D^2)(alpha), increasing over the table, linearly.
    """
    m = int(pc[Q_NTAB])
    a_tab = pc[NQ:NQ + m]
    c_tab = pc[NQ + m:NQ + 2 * m]
    k = max(kL, kD)
    cmax = pc[Q_NMAX] * pc[Q_MASS] / (max(q, 1e-9) * pc[Q_AREA] * k)
    if cmax >= c_tab[m - 1]:
        return a_tab[m - 1]
    if cmax <= c_tab[0]:
        return a_tab[0]
    j = np.searchsorted(c_tab, cmax) - 1
    w = (cmax - c_tab[j]) / (c_tab[j + 1] - c_tab[j])
    return a_tab[j] + w * (a_tab[j + 1] - a_tab[j])


@jit
def min_altitude(V, pc):  # type: ignore[no-untyped-def]
    """Altitude [m] below which the heating (Eq. 8a) or dynamic-pressure (Eq. 8b) limit,
    with its margin, would be exceeded at speed V (nominal density)."""
    rho_q = 2.0 * pc[Q_QMAX] / (V * V)
    r = pc[Q_QDOTMAX] / (pc[Q_KHEAT] * V ** 3.13)
    rho_lim = min(rho_q, r * r)
    return -pc[Q_HS] * math.log(rho_lim / pc[Q_RHO0])


@jit
def min_altitude_slope(V, pc):  # type: ignore[no-untyped-def]
    """d(min_altitude)/dV [s]: 2 h_s / V on the dynamic-pressure boundary (rho ~ V^-2),
    6.26 h_s / V on the heating boundary (rho ~ V^-6.26), whichever is the higher."""
    rho_q = 2.0 * pc[Q_QMAX] / (V * V)
    r = pc[Q_QDOTMAX] / (pc[Q_KHEAT] * V ** 3.13)
    return (2.0 if rho_q <= r * r else 6.26) * pc[Q_HS] / V


@jit
def bank_limit(R, V, gamma, lift_acc, drag_acc, pc):  # type: ignore[no-untyped-def]
    """Largest bank magnitude [rad] that keeps the flight above :func:`min_altitude`.

    Within pc[Q_BAND] of that altitude the flight-path angle is steered towards the one
    whose altitude rate follows the boundary (which falls as the vehicle slows, at
    d h_min/dV x dV/dt) and closes the margin exponentially (time constant pc[Q_TAU_H]);
    the vertical lift this needs, a = (g - V^2 / r) cos(gamma) + V (gamma_des - gamma) /
    pc[Q_TAU_G] (Eq. 1e without the Earth-rate terms), bounds cos|sigma| from below. This is
    how FNPEG turns a path constraint into a bank limit.
    """
    h = R - pc[Q_RE]
    dh = h - min_altitude(V, pc)
    if dh > pc[Q_BAND]:
        return pc[Q_SIGMAX]
    g = pc[Q_MU] / (R * R)
    vdot = -drag_acc - g * math.sin(gamma)
    hdot_des = min_altitude_slope(V, pc) * vdot - max(dh, 0.0) / pc[Q_TAU_H]
    gamma_des = math.asin(max(-0.5, min(0.5, hdot_des / V)))
    a_req = (g - V * V / R) * math.cos(gamma) + V * (gamma_des - gamma) / pc[Q_TAU_G]
    c = a_req / max(lift_acc, 1e-9)
    if c >= 1.0:
        return 0.0
    if c <= math.cos(pc[Q_SIGMAX]):
        return pc[Q_SIGMAX]
    return math.acos(c)


@jit
def aoa_schedule(V, alpha_f, pc):  # type: ignore[no-untyped-def]
    """Commanded AoA [rad]: the hold value while V >= V_hold, then linear in V from it down
    to ``alpha_f`` at the target speed (the NPC's second degree of freedom)."""
    vh, vt = pc[Q_VHOLD], pc[Q_VTARG]
    if V >= vh:
        return pc[Q_AHOLD]
    w = max(0.0, (V - vt) / (vh - vt))
    return alpha_f + (pc[Q_AHOLD] - alpha_f) * w


@jit
def _aero(R, V, alpha, kL, kD, pc):  # type: ignore[no-untyped-def]
    """(lift, drag [N], density [kg/m^3]) of the nominal model scaled by the estimates."""
    rho = density(R - pc[Q_RE], pc[Q_RHO0], pc[Q_HS], 1.0)
    cl, cd = coefficients(alpha, pc[Q_CL0], pc[Q_CL1], pc[Q_CL2], pc[Q_CD0], pc[Q_CD1],
                          pc[Q_CD2])
    lift, drag = lift_drag(rho, V, pc[Q_AREA], cl * kL, cd * kD)
    return lift, drag, rho


@jit
def _rhs(x, sigma, alpha, kL, kD, pc, out):  # type: ignore[no-untyped-def]
    """Eq. 1a-1f at state ``x`` with the given bank and AoA; writes 6 rates to ``out``."""
    lift, drag, _rho = _aero(x[0], x[3], alpha, kL, kD, pc)
    d = state_rates(x[0], x[2], x[3], x[4], x[5], sigma, lift, drag, pc[Q_MASS], pc[Q_MU],
                    pc[Q_OMEGA])
    for j in range(6):
        out[j] = d[j]


@jit
def _slew(a0, a_cmd, rate, t):  # type: ignore[no-untyped-def]
    """Angle ``t`` seconds after ``a0`` when it slews towards ``a_cmd`` at ``rate`` [rad/s]."""
    d = a_cmd - a0
    step = rate * t
    return a_cmd if abs(d) <= step else a0 + math.copysign(step, d)


@jit
def _end_here(out, x, s_cur, t, re):  # type: ignore[no-untyped-def]
    """A prediction's terminal values from its current state (no interpolation): signed range
    to go, altitude, speed, time, flight-path angle and ground point."""
    out[O_S] = s_cur
    out[O_H] = x[0] - re
    out[O_V] = x[3]
    out[O_T] = t
    out[O_GAMMA] = x[4]
    out[O_LON], out[O_LAT] = x[1], x[2]


@jit
def predict_one(x0, tlon, tlat, sign0, sigma0, alpha_f, kL, kD, pc, out, hold_sign=False):  # type: ignore[no-untyped-def]
    """Fly the guidance law ahead from navigation state ``x0`` to the target energy.

    Args:
        x0: (8,) R, theta, phi, V, gamma, psi, sigma, alpha [m, rad, rad, m/s, rad x 4].
        tlon, tlat: target ground point [rad].
        sign0: current bank sign (+1 or -1) of the lateral logic.
        sigma0: bank magnitude now, the profile's free parameter [rad].
        alpha_f: AoA at the target speed [rad].
        kL, kD: lift and drag ratios (true / model) the prediction assumes.
        pc: predictor constants.
        hold_sign: terminal mode: keep the bank sign ``sign0`` and the magnitude ``sigma0``
            to the end (no corridor reversals, no profile).
        out: (NO,) written: signed range to go at the target energy (negative: past the
            target) [m], altitude [m], speed [m/s], time to go [s], peak heating [W/m^2],
            peak dynamic pressure [Pa], peak load [m/s^2], number of reversals, flight-path
            angle [rad] there, 1.0 if the target energy was reached (else 0.0, with the
            values at the last state), and the signed cross-range where the vehicle passes
            the target (d sin(psi_err) where d cos(psi_err) changes sign; the last value if
            it does not pass) [m], the altitude there [m], and the longitude and latitude at
            the target energy [rad].
    """
    mu, re = pc[Q_MU], pc[Q_RE]
    ef = pc[Q_EF]
    h_dt = pc[Q_DT]
    x = np.empty(6)
    for j in range(6):
        x[j] = x0[j]
    sig = x0[6]
    alp = x0[7]
    sign = 1.0 if sign0 >= 0.0 else -1.0
    e_now = energy(x[0], x[3], mu)
    den = ef - e_now
    if den <= 0.0:
        den = 1e-9
    brate, arate = pc[Q_BRATE], pc[Q_ARATE]
    period = pc[Q_PERIOD]
    t_cyc = 0.0
    s_cmd = 0.0
    a_cmd = 0.0
    xs = np.empty(6)
    k1 = np.empty(6)
    k2 = np.empty(6)
    k3 = np.empty(6)
    k4 = np.empty(6)
    pk_qdot = 0.0
    pk_q = 0.0
    pk_n = 0.0
    rev = 0.0
    t = 0.0
    e_prev = e_now
    s_prev = 0.0
    h_prev = 0.0
    v_prev = 0.0
    g_prev = 0.0
    lon_prev, lat_prev = x[1], x[2]
    ok = 0.0
    s_cur = 0.0
    along_prev = 1.0
    cross_prev = 0.0
    xr = 0.0
    hx = 0.0
    h_last = x[0] - re
    passed = False
    while True:
        # guidance at the start of the step (held over it, as the flown law is held for 5 s)
        e = energy(x[0], x[3], mu)
        d = haversine(x[1], x[2], tlon, tlat, re)
        psi_err = wrap(x[5] - bearing(x[1], x[2], tlon, tlat))
        along, cross = d * math.cos(psi_err), d * math.sin(psi_err)
        if not passed:
            if along < 0.0 and t > 0.0:
                w = along_prev / (along_prev - along)
                xr = cross_prev + w * (cross - cross_prev)
                hx = h_last + w * (x[0] - re - h_last)
                passed = True
            else:
                xr = cross
                hx = x[0] - re
        # signed range to go: negative once past the target, even if the path turns back
        s_cur = -d if (passed or along < 0.0) else d
        h_last = x[0] - re
        along_prev, cross_prev = along, cross
        # the terminal mode may fly on past e_f: the flight ends where it passes the target
        to_pass = hold_sign and pc[Q_TO_PASS] > 0.0
        if to_pass and (passed or x[3] < 0.5 * pc[Q_VTARG]):
            _end_here(out, x, s_cur, t, re)
            ok = 1.0 if passed else 0.0
            break
        if (e >= ef and not to_pass) or t >= pc[Q_TMAX] or x[0] - re < 0.0:
            if e >= ef and t > 0.0:
                w = (ef - e_prev) / (e - e_prev) if e > e_prev else 1.0
                out[O_S] = s_prev + w * (s_cur - s_prev)
                out[O_H] = h_prev + w * (x[0] - re - h_prev)
                out[O_V] = v_prev + w * (x[3] - v_prev)
                out[O_T] = t - h_dt + w * h_dt
                out[O_GAMMA] = g_prev + w * (x[4] - g_prev)
                out[O_LON] = lon_prev + w * (x[1] - lon_prev)
                out[O_LAT] = lat_prev + w * (x[2] - lat_prev)
                ok = 1.0
            else:
                _end_here(out, x, s_cur, t, re)
                ok = 1.0 if e >= ef else 0.0
            break
        lift, drag, rho = _aero(x[0], x[3], alp, kL, kD, pc)
        q = dynamic_pressure(rho, x[3])
        if period <= 0.0 or t >= t_cyc - 1e-6:
            # the guidance law: every step, or (period > 0) once per guidance cycle, held
            # over it, with bank and AoA ramping to the command by the cycle's end as the
            # controller's lag-inverting rate commands make them do
            cor = corridor(x[3], pc)
            if hold_sign:
                pass
            elif psi_err > cor and sign > 0.0:
                sign = -1.0
                rev += 1.0
            elif psi_err < -cor and sign < 0.0:
                sign = 1.0
                rev += 1.0
            # FNPEG's linear profile; held constant in the terminal mode (hold_sign)
            mag = sigma0 if hold_sign else sigma0 + (pc[Q_SIGF] - sigma0) * (e - e_now) / den
            mag = min(pc[Q_SIGMAX], max(0.0, mag))
            a_cmd = aoa_schedule(x[3], alpha_f, pc)
            a_cmd = min(a_cmd, aoa_limit(q, kL, kD, pc))
            if x[3] >= pc[Q_VHOLD]:
                a_cmd = pc[Q_AHOLD]
            mag = min(mag, bank_limit(x[0], x[3], x[4], lift / pc[Q_MASS], drag / pc[Q_MASS],
                                      pc))
            s_cmd = sign * mag
            if period > 0.0:
                brate = min(pc[Q_BRATE], abs(s_cmd - sig) / period)
                arate = min(pc[Q_ARATE], abs(a_cmd - alp) / period)
                t_cyc = t + period
        # path quantities at the step start (Eq. 8), for the constraint check
        pk_qdot = max(pk_qdot, heating_rate(rho, x[3], pc[Q_KHEAT]))
        pk_q = max(pk_q, q)
        pk_n = max(pk_n, math.sqrt(lift * lift + drag * drag) / pc[Q_MASS])
        hold = x[3] >= pc[Q_VHOLD]
        # RK4 (Eq. 1) with bank and AoA slewing at their rate limits within the step
        sg1, al1 = sig, alp
        sg2 = _slew(sig, s_cmd, brate, 0.5 * h_dt)
        al2 = alp if hold else _slew(alp, a_cmd, arate, 0.5 * h_dt)
        sg4 = _slew(sig, s_cmd, brate, h_dt)
        al4 = alp if hold else _slew(alp, a_cmd, arate, h_dt)
        _rhs(x, sg1, al1, kL, kD, pc, k1)
        for j in range(6):
            xs[j] = x[j] + 0.5 * h_dt * k1[j]
        _rhs(xs, sg2, al2, kL, kD, pc, k2)
        for j in range(6):
            xs[j] = x[j] + 0.5 * h_dt * k2[j]
        _rhs(xs, sg2, al2, kL, kD, pc, k3)
        for j in range(6):
            xs[j] = x[j] + h_dt * k3[j]
        _rhs(xs, sg4, al4, kL, kD, pc, k4)
        e_prev, s_prev, h_prev, v_prev, g_prev = e, s_cur, x[0] - re, x[3], x[4]
        lon_prev, lat_prev = x[1], x[2]
        for j in range(6):
            x[j] += h_dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        sig, alp = sg4, al4
        t += h_dt
    out[O_PK_QDOT] = pk_qdot
    out[O_PK_Q] = pk_q
    out[O_PK_N] = pk_n
    out[O_REV] = rev
    out[O_OK] = ok
    out[O_XR] = xr
    out[O_HX] = hx
