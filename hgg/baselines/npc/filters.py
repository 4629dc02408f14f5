"""Fading-memory estimates of the true-to-model lift and drag ratios from the sensed motion.

An IMU measures the aerodynamic acceleration; the env gives none, but it gives the
navigation state every guidance period, and the change of state over the period is what an
IMU's integrated specific force would tell. Over one period of length dt, Eq. 1d, 1e and 1f
split into an aerodynamic part and the rest (gravity, Earth rate):

    dV/dt     = -D/m                               + n_V(x)
    dgamma/dt =  L cos(sigma) / (m V)              + n_gamma(x)
    dpsi/dt   =  L sin(sigma) / (m V cos(gamma))   + n_psi(x)

The non-aerodynamic parts n and the model's aerodynamic parts a (nominal lift and drag) are
averaged over the period by the trapezoidal rule at its two ends; the measured drag ratio is
then k_D = (dV/dt - n_V) / a_V over the period, and the lift ratio k_L is the least-squares
fit of the flight-path and heading changes, k_L = a . b / a . a with a = (a_gamma, a_psi),
b = (dgamma/dt - n_gamma, dpsi/dt - n_psi). The lift ratio is skipped in periods whose bank
changed by more than ``max_bank_change`` (the trapezoid of cos(sigma), sin(sigma) is then
poor), both are skipped where the model drag is below ``min_drag_acc`` (too little air).

Each estimate is filtered with fading memory, k <- beta k + (1 - beta) k_meas, the standard
adaptation of predictor-corrector entry guidance (Lu 2014, Sec. V). With sensor noise the
difference of two noisy states is noisy, but the noise of successive differences telescopes,
so a beta close to 1 still averages it out.
"""

from __future__ import annotations

import math

from hgg.baselines.npc import predictor as pr
from hgg.core._jit import jit
from hgg.core.eom import state_rates

__all__ = ["sensed_ratios", "update_filters"]


@jit
def _parts(x, pc):  # type: ignore[no-untyped-def]
    """(aero V, aero gamma, aero psi, rest V, rest gamma, rest psi) rates at nav state x."""
    lift, drag, _rho = pr._aero(x[0], x[3], x[7], 1.0, 1.0, pc)
    m, mu, om = pc[pr.Q_MASS], pc[pr.Q_MU], pc[pr.Q_OMEGA]
    full = state_rates(x[0], x[2], x[3], x[4], x[5], x[6], lift, drag, m, mu, om)
    rest = state_rates(x[0], x[2], x[3], x[4], x[5], x[6], 0.0, 0.0, m, mu, om)
    return (full[3] - rest[3], full[4] - rest[4], full[5] - rest[5], rest[3], rest[4],
            rest[5])


@jit
def sensed_ratios(x0, x1, dt, min_drag_acc, max_bank_change, pc):  # type: ignore[no-untyped-def]
    """Measured (k_D, k_L, drag valid, lift valid) over one period from x0 to x1.

    Args:
        x0, x1: (8,) navigation states (R, theta, phi, V, gamma, psi, sigma, alpha) at the
            start and end of the period.
        dt: its length [s].
        min_drag_acc: least model drag acceleration for a measurement [m/s^2].
        max_bank_change: largest bank change for a lift measurement [rad].
        pc: predictor constants.
    """
    p0 = _parts(x0, pc)
    p1 = _parts(x1, pc)
    av = 0.5 * (p0[0] + p1[0])
    ag = 0.5 * (p0[1] + p1[1])
    ap = 0.5 * (p0[2] + p1[2])
    nv = 0.5 * (p0[3] + p1[3])
    ng = 0.5 * (p0[4] + p1[4])
    npsi = 0.5 * (p0[5] + p1[5])
    kd, kl = 1.0, 1.0
    ok_d = -av > min_drag_acc
    if ok_d:
        kd = ((x1[3] - x0[3]) / dt - nv) / av
    dpsi = (x1[5] - x0[5] + math.pi) % (2.0 * math.pi) - math.pi
    bg = (x1[4] - x0[4]) / dt - ng
    bp = dpsi / dt - npsi
    aa = ag * ag + ap * ap
    ok_l = ok_d and abs(x1[6] - x0[6]) <= max_bank_change and aa > 0.0
    if ok_l:
        kl = (ag * bg + ap * bp) / aa
    return kd, kl, ok_d, ok_l


@jit
def update_filters(XP, XN, DT, KL, KD, VALID, beta, min_drag_acc, max_bank_change, pc):  # type: ignore[no-untyped-def]
    """One fading-memory update of every valid episode's lift and drag ratios, in place.

    Measurements outside [0.5, 1.5] (a ratio no Table 6 case reaches) are rejected as
    outliers.
    """
    for i in range(XP.shape[0]):
        if not VALID[i] or DT[i] <= 0.0:
            continue
        kd, kl, ok_d, ok_l = sensed_ratios(XP[i], XN[i], DT[i], min_drag_acc, max_bank_change,
                                           pc)
        if ok_d and 0.5 < kd < 1.5:
            KD[i] = beta * KD[i] + (1.0 - beta) * kd
        if ok_l and 0.5 < kl < 1.5:
            KL[i] = beta * KL[i] + (1.0 - beta) * kl

