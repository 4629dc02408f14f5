"""The array layout of the compiled kernel (:mod:`hgg.model.kernel`), and the packing of a
scenario into it.

The kernel works on plain NumPy arrays; this module names their columns and rows. It holds no
compiled code, but the kernel's compiled functions read these integers as constants (numba
freezes a module's global numbers when it compiles), so an edit here changes compiled code:
the file name matches ``hgg/model/kernel*.py``, which :mod:`hgg.core._jit` hashes into the
name of the numba cache folder, and any edit starts a fresh cache.

Arrays (all float64 unless said):

* ``X`` (N, 10) state: R, theta, phi, V, gamma, psi, alpha, sigma [m, rad, rad, m/s, rad,
  rad, rad, rad] and the lagged actuator rates dsigma, dalpha [rad/s].
* ``T`` (N,) int64 flight time in fine integration ticks (``dt / fine_factor``).
* ``K`` (N,) int64 guidance steps taken.
* ``P`` (N, NP) per-episode parameters, columns ``P_*`` below.
* ``C`` (NC + 4 M,) scenario constants, columns ``C_*``, built by
  :func:`scenario_constants`, followed by the M points of a reference profile if any.
* ``ANOISE`` (N, Kmax, 2) actuator rate noise per guidance step [rad/s] (bank, AoA).
* ``ONOISE`` (N, Kmax, n_obs) sensor scale-factor error per guidance step [-] (per-step noise
  and any per-episode bias combined, see :func:`hgg.model.randomisation.sample_sensor_bias`).
* ``ACC`` (N, NA) per-episode accumulators, columns ``A_*``.
* ``MET`` (N, NM) terminal metrics, columns ``M_*``, written when an episode ends.
* ``F`` (ceil(N / W), NF * W) block workspace, rows ``F_*``, from :func:`make_workspace`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hgg.model.vref_profile import load_profile

if TYPE_CHECKING:
    from hgg.model.params import Scenario

__all__ = [  # every name: the kernel imports them all (``from ... import *``)
    "S_R", "S_THETA", "S_PHI", "S_V", "S_GAMMA", "S_PSI", "S_ALPHA", "S_SIGMA", "S_DSIGMA",
    "S_DALPHA", "NX", "STATE_NAMES", "P_MASS", "P_AREA", "P_CL_SCALE", "P_CD_SCALE",
    "P_RHO_SCALE", "P_GAIN_BANK", "P_GAIN_AOA", "P_TLON", "P_TLAT", "P_DIV_TLON", "P_DIV_TLAT",
    "P_DIV_TIME", "P_VINIT", "P_MIRROR", "NP", "C_RE", "C_MU", "C_OMEGA", "C_RHO0", "C_HS",
    "C_CL0", "C_CL1", "C_CL2", "C_CD0", "C_CD1", "C_CD2", "C_BANK_MIN", "C_BANK_MAX",
    "C_AOA_MIN", "C_AOA_MAX", "C_VHOLD", "C_BANK_RATE", "C_AOA_RATE", "C_LAG", "C_HTARG",
    "C_VTARG", "C_VTAU", "C_TMAX", "C_DT", "C_NFINE", "C_FINE_R", "C_NGUID", "C_HFLOOR",
    "C_PSI_MAX", "C_QDOT_MAX", "C_Q_MAX", "C_N_MAX", "C_KHEAT", "C_ENFORCE", "C_BETA",
    "C_BONUS", "C_R_LIM", "C_H_LIM", "C_VBONUS", "C_VSIGMA", "C_MBONUS", "C_MSIGMA", "C_ABONUS",
    "C_ASIGMA", "C_VFRAME", "C_PROFILE_N", "NC", "A_PEAK_QDOT", "A_PEAK_Q", "A_PEAK_N",
    "A_VIOL", "A_SUM_QDOT", "A_SUM2_QDOT", "A_SUM_Q", "A_SUM2_Q", "A_SUM_N", "A_SUM2_N",
    "A_COUNT", "A_RETURN", "NA", "M_MISS", "M_MISS_CLOSEST", "M_MISS_NORTH", "M_MISS_EAST",
    "M_ALT_ERR", "M_SPEED_ERR", "M_TIME", "M_REASON", "NM", "VIOL_HEATING", "VIOL_DYN_PRESSURE",
    "VIOL_LOAD", "REASON_NONE", "REASON_FLOOR", "REASON_HEADING", "REASON_VIOLATION",
    "REASON_TIMEOUT", "REASON_NAMES", "NOBS", "NROT", "W", "F_X", "F_XPREV", "F_K", "F_PM",
    "F_CB", "F_CA", "F_H", "F_TX", "F_TY", "F_TZ", "F_CHORD2", "F_QDOT", "F_Q", "F_N",
    "F_PK_QDOT", "F_PK_Q", "F_PK_N", "F_T", "F_TEND", "F_NSTEP", "F_REASON", "F_VIOL",
    "F_ACTIVE", "F_VALID", "NF", "scenario_constants", "max_guidance_steps", "make_workspace",
]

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
    P_MIRROR,
) = range(14)
NP = 14
"""``P_MIRROR`` is 1.0 for an episode flown in the mirror frame
(:attr:`hgg.model.params.Simulation.mirror_frame`), 0.0 otherwise (the default of a zeroed row)."""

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
    C_VBONUS,
    C_VSIGMA,
    C_MBONUS,
    C_MSIGMA,
    C_ABONUS,
    C_ASIGMA,
    C_VFRAME,
    C_PROFILE_N,
) = range(46)
NC = 46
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
"""Observation elements of Eq. 19; :attr:`hgg.model.params.Simulation.rotation_inputs` adds
``NROT`` more (:func:`hgg.model.params.observation_size`), and the OBS and ONOISE arrays are sized
for the scenario: the kernel reads the size from OBS."""
NROT = 3

W = 8
"""Lanes per block: episodes integrated side by side (8 doubles fill an AVX-512 register)."""

# Rows of a block's workspace: one flat float array, row r holding its W lanes at
# r * W .. r * W + W - 1. Everything a block touches while integrating lives in it at fixed
# offsets, so the compiler can prove that no two rows overlap and vectorise over the lanes
# without run-time alias checks. Integer quantities (ticks, reasons, flags) are stored as
# floats; they are small integers, exact in float64.
F_X, F_XPREV, F_K = 0, NX, 2 * NX  # state, state before the last step, RK4 k1..k4 and x_trial
F_PM = 7 * NX  # mass, area, lift scale, drag scale, density scale
(
    F_CB, F_CA, F_H, F_TX, F_TY, F_TZ, F_CHORD2, F_QDOT, F_Q, F_N, F_PK_QDOT, F_PK_Q, F_PK_N,
    F_T, F_TEND, F_NSTEP, F_REASON, F_VIOL, F_ACTIVE, F_VALID,
) = range(F_PM + 5, F_PM + 25)
NF = F_PM + 25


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
    # Reward of Eq. 20 (alpha = 1 on the shaping term, beta, epsilon, r_lim, h_lim), and the
    # optional graded terminal speed, miss and altitude terms (weights 0 by default).
    rw = s.reward
    c[C_BETA], c[C_BONUS] = rw.ctrl_weight, rw.bonus
    c[C_R_LIM], c[C_H_LIM] = rw.bonus_miss_m, rw.bonus_alt_m
    c[C_VBONUS], c[C_VSIGMA] = rw.speed_bonus, rw.speed_sigma_mps
    c[C_MBONUS], c[C_MSIGMA] = rw.miss_bonus, rw.miss_sigma_m
    c[C_ABONUS], c[C_ASIGMA] = rw.alt_bonus, rw.alt_sigma_m
    c[C_VFRAME] = 1.0 if sim.velocity_error_frame == "track" else 0.0
    if m.vref_profile:
        prof = load_profile(m.vref_profile)
        c[C_PROFILE_N] = prof.shape[0]
        c = np.concatenate([c, prof.T.ravel()])
    return c


def max_guidance_steps(s: Scenario) -> int:
    """Upper bound on guidance steps in an episode (sizes the per-step noise arrays)."""
    return int(math.ceil(s.mission.max_time_s / s.simulation.guidance_period_s)) + 2

def make_workspace(n: int) -> np.ndarray:
    """Scratch for :func:`hgg.model.kernel.step_batch` with ``n`` episodes: one flat slab of rows ``F_*``
    per block of W episodes."""
    return np.zeros(((n + W - 1) // W, NF * W))
