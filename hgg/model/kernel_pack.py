# ruff: noqa: F405  (the C_* names come from the star import of hgg.model.kernel_layout)
"""Packing a scenario into the compiled kernel's constant vector, and sizing its arrays.

The layout (which column holds what) is :mod:`hgg.model.kernel_layout`'s; this module fills
it from the parameter objects of :mod:`hgg.model.params`. Its file name matches
``hgg/model/kernel*.py``, so :mod:`hgg.core._jit` hashes it into the numba cache name.
"""

from __future__ import annotations

import math

import numpy as np

from hgg.model.kernel_layout import *  # noqa: F403  (the C_* columns it fills)
from hgg.model.kernel_layout import NC
from hgg.model.params import Scenario
from hgg.model.vref_profile import load_profile

__all__ = ["max_guidance_steps", "scenario_constants"]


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
    c[C_VDECAY] = m.vref_decay_s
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
