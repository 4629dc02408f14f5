"""The array layout of the compiled kernel (:mod:`hgg.model.kernel`): names of its columns and rows.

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
  :func:`hgg.model.kernel_pack.scenario_constants`, followed by the M points of a reference
  profile if any.
* ``ANOISE`` (N, Kmax, 2) actuator rate noise per guidance step [rad/s] (bank, AoA).
* ``ONOISE`` (N, Kmax, n_obs) sensor scale-factor error per guidance step [-] (per-step noise
  and any per-episode bias combined, see :func:`hgg.model.randomisation.sample_sensor_bias`).
* ``ACC`` (N, NA) per-episode accumulators, columns ``A_*``.
* ``MET`` (N, NM) terminal metrics, columns ``M_*``, written when an episode ends.
* ``F`` (ceil(N / W), NF * W) block workspace, rows ``F_*``, from :func:`make_workspace`.
"""

from __future__ import annotations

import numpy as np

__all__ = [  # every name: the kernel imports them all (``from ... import *``)
    "S_R", "S_THETA", "S_PHI", "S_V", "S_GAMMA", "S_PSI", "S_ALPHA", "S_SIGMA", "S_DSIGMA",
    "S_DALPHA", "NX", "STATE_NAMES", "P_MASS", "P_AREA", "P_CL_SCALE", "P_CD_SCALE",
    "P_RHO_SCALE", "P_GAIN_BANK", "P_GAIN_AOA", "P_TLON", "P_TLAT", "P_DIV_TLON", "P_DIV_TLAT",
    "P_DIV_TIME", "P_VINIT", "P_VINIT0", "P_MIRROR", "P_NWP", "P_NZONE", "P_WP0", "WP_COLS", "MAX_WP",
    "P_ZONE0", "ZONE_COLS", "MAX_ZONES", "NP", "C_RE", "C_MU", "C_OMEGA", "C_RHO0", "C_HS",
    "C_CL0", "C_CL1", "C_CL2", "C_CD0", "C_CD1", "C_CD2", "C_BANK_MIN", "C_BANK_MAX",
    "C_AOA_MIN", "C_AOA_MAX", "C_VHOLD", "C_BANK_RATE", "C_AOA_RATE", "C_LAG", "C_HTARG",
    "C_VTARG", "C_VTAU", "C_VDECAY", "C_TMAX", "C_DT", "C_NFINE", "C_FINE_R", "C_NGUID", "C_HFLOOR",
    "C_PSI_MAX", "C_QDOT_MAX", "C_Q_MAX", "C_N_MAX", "C_KHEAT", "C_ENFORCE", "C_BETA",
    "C_BONUS", "C_R_LIM", "C_H_LIM", "C_VBONUS", "C_VSIGMA", "C_MBONUS", "C_MSIGMA", "C_ABONUS",
    "C_ASIGMA", "C_VFRAME", "C_PROFILE_N", "NC", "A_PEAK_QDOT", "A_PEAK_Q", "A_PEAK_N",
    "A_VIOL", "A_SUM_QDOT", "A_SUM2_QDOT", "A_SUM_Q", "A_SUM2_Q", "A_SUM_N", "A_SUM2_N",
    "A_COUNT", "A_RETURN", "A_NEXT_WP", "A_ZCLEAR", "A_REVERSALS", "A_BANK_SIGN",
    "A_SUM2_BRATE", "A_XT0", "NA", "M_MISS", "M_MISS_CLOSEST", "M_MISS_NORTH", "M_MISS_EAST",
    "M_ALT_ERR", "M_SPEED_ERR", "M_TIME", "M_REASON", "NM", "VIOL_HEATING", "VIOL_DYN_PRESSURE",
    "VIOL_LOAD", "VIOL_ZONE", "REVERSAL_DEADBAND", "REASON_NONE", "REASON_FLOOR", "REASON_HEADING", "REASON_VIOLATION",
    "REASON_TIMEOUT", "REASON_NAMES", "NOBS", "NROT", "W", "F_X", "F_XPREV", "F_K", "F_PM",
    "F_CB", "F_CA", "F_H", "F_TX", "F_TY", "F_TZ", "F_CHORD2", "F_QDOT", "F_Q", "F_N",
    "F_PK_QDOT", "F_PK_Q", "F_PK_N", "F_T", "F_TEND", "F_NSTEP", "F_REASON", "F_VIOL",
    "F_ACTIVE", "F_VALID", "F_ENDTEST", "F_NZONE", "F_ZCLEAR", "F_ZONE0", "NF", "make_workspace",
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
    P_NWP,
    P_NZONE,
    P_VINIT0,
) = range(17)
"""``P_MIRROR`` is 1.0 for an episode flown in the mirror frame
(:attr:`hgg.model.params.Simulation.mirror_frame`), 0.0 otherwise (the default of a zeroed row).
``P_NWP`` and ``P_NZONE`` count the episode's waypoints and no-fly zones (0 in a zeroed row:
the great-circle guidance of Eq. 15 and no zones). ``P_VINIT0`` is the episode's initial speed,
to which ``P_VINIT`` returns with ``Mission.vref_decay_s``."""

MAX_WP = 6
"""Most waypoints an episode can carry (two no-fly zones take four)."""
WP_COLS = 5
"""Columns per waypoint from ``P_WP0``: longitude, latitude [rad], and its gate, the unit
tangent (x, y, z) of the start's route spline there (:func:`hgg.core.routes.waypoint_gates`)."""
P_WP0 = 17
MAX_ZONES = 4
"""Most no-fly zones an episode can carry."""
ZONE_COLS = 4
"""Columns per zone from ``P_ZONE0``: centre unit vector (x, y, z) and radius as an arc [rad]."""
P_ZONE0 = P_WP0 + WP_COLS * MAX_WP
NP = P_ZONE0 + ZONE_COLS * MAX_ZONES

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
    C_VDECAY,
) = range(47)
NC = 47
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
    A_NEXT_WP,
    A_ZCLEAR,
    A_REVERSALS,
    A_BANK_SIGN,
    A_SUM2_BRATE,
    A_XT0,
) = range(18)
NA = A_XT0 + MAX_WP
"""Route and control-effort accumulators: ``A_NEXT_WP`` the first waypoint not yet passed;
``A_ZCLEAR`` the least signed clearance from any zone so far [m] (+inf without zones);
``A_REVERSALS`` bank reversals counted; ``A_BANK_SIGN`` the sign of the last bank angle beyond
:data:`REVERSAL_DEADBAND` (0 before the first); ``A_SUM2_BRATE`` the sum over guidance steps
of the squared bank rate [rad^2/s^2]; ``A_XT0 + k`` the cross-track error at waypoint k's
gate [m], positive left of the route (NaN until passed)."""

# terminal metric columns
M_MISS, M_MISS_CLOSEST, M_MISS_NORTH, M_MISS_EAST, M_ALT_ERR, M_SPEED_ERR, M_TIME, M_REASON = range(8)
NM = 8

# violation bits and end reasons
VIOL_HEATING, VIOL_DYN_PRESSURE, VIOL_LOAD, VIOL_ZONE = 1, 2, 4, 8
REVERSAL_DEADBAND = 0.017453292519943295
"""A bank reversal is counted when the bank angle, sampled at the end of each guidance step,
goes beyond this magnitude [rad] (1 deg) on the side opposite to the last one that did: a
bank held near zero is not reversing."""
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
    F_T, F_TEND, F_NSTEP, F_REASON, F_VIOL, F_ACTIVE, F_VALID, F_ENDTEST, F_NZONE, F_ZCLEAR,
) = range(F_PM + 5, F_PM + 28)
F_ZONE0 = F_PM + 28
"""``F_ENDTEST`` is 1 where the pass-the-target test is armed (every waypoint passed);
``F_NZONE`` the lane's zone count, ``F_ZCLEAR`` its least clearance [m]; rows from ``F_ZONE0``
hold the zones, ``ZONE_COLS`` rows each, as in ``P``."""
NF = F_ZONE0 + ZONE_COLS * MAX_ZONES


def make_workspace(n: int) -> np.ndarray:
    """Scratch for :func:`hgg.model.kernel.step_batch` with ``n`` episodes: one flat slab of rows ``F_*``
    per block of W episodes."""
    return np.zeros(((n + W - 1) // W, NF * W))
