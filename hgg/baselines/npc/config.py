"""The NPC's settings and the constant vector its compiled predictor reads."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from hgg.baselines.npc import predictor as pr
from hgg.core.aerodynamics import coefficients
from hgg.model.params import Scenario

__all__ = ["EVERY_CYCLE", "NPCConfig", "predictor_constants", "target_energy"]

D2R = math.pi / 180.0
TERMINAL_LAWS = ("newton", "reversal")
"""The values of :attr:`NPCConfig.terminal_law`."""
EVERY_CYCLE = {"reuse_slope": False, "alpha_tol_m": 0.0, "alpha_every": 1, "replan_every": 1}
"""The corrector before issue 23's item 4: every episode re-planned every cycle, a fixed first
secant step, an alpha_f side-solve at every correction (``NPCConfig(**EVERY_CYCLE)`` flies
the earlier default's episodes byte for byte, with fewer predictions counted: a solve no
longer predicts its best point a second time)."""


@dataclass(frozen=True)
class NPCConfig:
    """Everything that tunes the NPC (degrees, seconds, metres as the names say).

    Attributes:
        sigma_f_deg: bank magnitude at the target energy, the fixed end of the linear
            profile |sigma|(e) [deg].
        sigma_max_deg: largest bank magnitude the guidance commands [deg].
        alpha_f_init_deg: first value of the final AoA alpha_f (second degree of freedom)
            [deg].
        alpha_f_range_deg: (min, max) of alpha_f [deg].
        alpha_f_step_deg: largest change of alpha_f per guidance cycle [deg].
        d_alpha_deg: finite-difference step of the alpha_f secant [deg].
        correct_alpha: correct alpha_f at all (False: it stays at ``alpha_f_init_deg``).
        dt_pred_s: RK4 step of the predictor [s].
        dt_terminal_s: RK4 step of the terminal phase's (short) predictions [s].
        t_max_pred_s: longest prediction [s].
        cycle_in_profile, cycle_in_terminal: the profile's (terminal phase's) predictions
            fly the guidance law as the controller does, once per guidance period with the
            bank and AoA ramping to the command by the period's end (the lag-inverting rate
            commands), instead of re-evaluating it at every predictor step with the angles
            slewing at their rate limits. The terminal step should divide the period.
        predict_to_pass: the terminal phase's predictions end where the vehicle passes the
            target (where the flight ends), not at the target energy.
        tol_m: the corrector stops when |range to go at e_f| is below this [m].
        max_predictions: predictions per sigma_0 solve, at most.
        corridor_deg: (half-width at ``corridor_v0_mps`` and above, at the target speed) of
            the heading-error corridor [deg]; linear in speed between.
        corridor_v0_mps: speed from which the corridor has its widest half-width [m/s].
        margin_heating, margin_dyn_pressure, margin_load: fractions of each path-constraint
            limit (Eq. 8) the guidance aims to stay within.
        band_m: the bank limit acts within this height above the constraint altitude [m].
        tau_h_s, tau_gamma_s: time constants of the bank limit's altitude approach and
            flight-path steering [s].
        filters: estimate the lift and drag ratios (False: the ablation, ratios stay 1).
        beta: fading-memory factor of the filters per guidance cycle (0: no memory).
        beta_noisy: the factor used when the scenario has sensor noise.
        min_drag_acc: the filters update only above this model drag acceleration [m/s^2].
        max_bank_change_deg: the lift filter skips cycles whose bank changed more [deg].
        terminal_time_s: below this predicted time to go the terminal phase begins: the
            profile and the corridor give way to the terminal law [s].
        terminal_law: ``"newton"``: each cycle, the signed bank and alpha_f held to the end
            are re-solved together for zero predicted cross-range and the target altitude
            where the vehicle passes the target
            (:func:`hgg.baselines.npc.corrector.terminal_newton`); ``"reversal"``: the
            earlier law, the bank magnitude held and only its sign changed, by reversals
            timed by the predicted cross-range
            (:func:`hgg.baselines.npc.corrector.terminal_signs`), with alpha_f steering the
            altitude (``terminal_alpha``).
        terminal_xr_tol_m, terminal_alt_tol_m: the Newton law stops when the predicted
            cross-range and altitude error at the pass are within these [m].
        terminal_bank_step_deg, terminal_alpha_step_deg: largest Newton step on the signed
            bank and on alpha_f [deg].
        terminal_d_bank_deg: finite-difference step of the bank in the Newton law [deg]
            (alpha_f's is ``d_alpha_deg``).
        terminal_iters: Newton steps per guidance cycle, at most (each one prediction,
            after three for the point and its Jacobian).
        xr_deadband_m: reversal law: reversals only where the predicted miss exceeds
            this [m].
        dwell_s: reversal law: least time between two terminal reversals [s].
        terminal_alpha: reversal law: steer the altitude where the vehicle passes the
            target with alpha_f (:func:`hgg.baselines.npc.corrector.terminal_alpha`).
        reuse_slope: the sigma_0 solve's first secant step is a Newton step with the slope
            d(range to go)/d(sigma_0) of the episode's last solve, not a fixed 0.05 rad one
            (False: the law before issue 23's item 4).
        alpha_tol_m: alpha_f is left as it is while the predicted altitude at the target
            energy is within this of the target altitude [m] (0: stepped every correction).
        alpha_every: the alpha_f secant step takes its slope from a new side-solve (a second
            sigma_0 solve at alpha_f + d_alpha) every this many corrections of an episode,
            and reuses the last one's slope in between (1: a side-solve every correction).
        replan_every, replan_far_s: while the predicted time to go exceeds ``replan_far_s``
            [s], an episode is corrected only every ``replan_every``-th guidance cycle and
            flies its planned energy profile in between (1: every cycle); a new target (a
            divert) is re-planned at once.
        zone_lookahead_m, zone_buffer_m: the keep-out rule of
            :func:`hgg.baselines.npc.route.avoid_zones`: the bank turns away from a no-fly
            zone that the present great circle meets within ``zone_lookahead_m`` [m] of
            flight, nearer than its radius plus ``zone_buffer_m`` [m] (lookahead 0: off).
        skip_restarted: in an evaluation env (which restarts ended rows on the nominal
            episode and ignores them), do not fly the restarted rows.
        parallel: run the corrector on numba's threads.
    """

    sigma_f_deg: float = 50.0
    sigma_max_deg: float = 120.0
    alpha_f_init_deg: float = 10.0
    alpha_f_range_deg: tuple[float, float] = (0.0, 30.0)
    alpha_f_step_deg: float = 2.0
    d_alpha_deg: float = 1.0
    correct_alpha: bool = True
    dt_pred_s: float = 10.0
    dt_terminal_s: float = 2.5
    t_max_pred_s: float = 3000.0
    cycle_in_profile: bool = False
    cycle_in_terminal: bool = True
    predict_to_pass: bool = True
    tol_m: float = 200.0
    max_predictions: int = 8
    corridor_deg: tuple[float, float] = (8.0, 1.5)
    corridor_v0_mps: float = 7000.0
    margin_heating: float = 0.9
    margin_dyn_pressure: float = 0.97
    margin_load: float = 0.9
    band_m: float = 4000.0
    tau_h_s: float = 15.0
    tau_gamma_s: float = 10.0
    filters: bool = True
    beta: float = 0.8
    beta_noisy: float = 0.95
    min_drag_acc: float = 0.3
    max_bank_change_deg: float = 10.0
    terminal_time_s: float = 75.0
    terminal_law: str = "newton"
    terminal_xr_tol_m: float = 2.0
    terminal_alt_tol_m: float = 20.0
    terminal_bank_step_deg: float = 15.0
    terminal_alpha_step_deg: float = 3.0
    terminal_d_bank_deg: float = 1.0
    terminal_iters: int = 3
    xr_deadband_m: float = 50.0
    dwell_s: float = 5.0
    terminal_alpha: bool = True
    reuse_slope: bool = True
    alpha_tol_m: float = 50.0
    alpha_every: int = 3
    replan_every: int = 16
    replan_far_s: float = 200.0
    zone_lookahead_m: float = 2000.0e3
    zone_buffer_m: float = 50.0e3
    skip_restarted: bool = True
    parallel: bool = False

    def replace(self, **kw: Any) -> NPCConfig:
        """A copy with fields replaced (unknown names raise ``TypeError``)."""
        names = {f.name for f in fields(self)}
        bad = set(kw) - names
        if bad:
            raise TypeError(f"NPCConfig has no field(s) {sorted(bad)}; valid: {sorted(names)}")
        return replace(self, **kw)

    def __post_init__(self) -> None:
        if self.terminal_law not in TERMINAL_LAWS:
            raise ValueError(f"NPCConfig.terminal_law must be one of {TERMINAL_LAWS}, "
                             f"not {self.terminal_law!r}")
        if self.alpha_every < 1 or self.replan_every < 1:
            raise ValueError("NPCConfig.alpha_every and replan_every must be >= 1, not "
                             f"{self.alpha_every}, {self.replan_every}")

    def terminal_params(self) -> np.ndarray:
        """The Newton terminal law's settings as the vector
        :func:`hgg.baselines.npc.corrector.terminal_newton` reads (SI units, radians)."""
        return np.array([self.terminal_xr_tol_m, self.terminal_alt_tol_m,
                         self.terminal_bank_step_deg * D2R, self.terminal_alpha_step_deg * D2R,
                         self.terminal_d_bank_deg * D2R, self.d_alpha_deg * D2R,
                         float(self.terminal_iters)])


    def corrector_params(self) -> np.ndarray:
        """The settings :func:`hgg.baselines.npc.corrector.correct_batch` reads as ``cprm``."""
        return np.array([1.0 if self.reuse_slope else 0.0, self.alpha_tol_m])


def target_energy(s: Scenario) -> float:
    """Energy e = mu / r - V^2 / 2 at the target altitude and speed [m^2/s^2]."""
    r = s.earth.radius_m + s.mission.target_alt_m
    return s.earth.mu_m3_s2 / r - 0.5 * s.mission.target_speed_mps ** 2


def predictor_constants(s: Scenario, cfg: NPCConfig) -> np.ndarray:
    """Pack the *nominal* model of a scenario and the NPC settings into ``pc``.

    Only nominal values are used (mass, area, aerodynamic coefficients, density): the NPC
    does not know an episode's perturbations.
    """
    e, v, a, sim, m = s.earth, s.vehicle, s.actuator, s.simulation, s.mission
    pc = np.zeros(pr.NQ)
    pc[pr.Q_RE], pc[pr.Q_MU], pc[pr.Q_OMEGA] = e.radius_m, e.mu_m3_s2, e.omega_rad_s
    pc[pr.Q_RHO0], pc[pr.Q_HS] = e.rho0_kg_m3, e.scale_height_m
    pc[pr.Q_CL0], pc[pr.Q_CL1], pc[pr.Q_CL2] = v.lift_coeffs
    pc[pr.Q_CD0], pc[pr.Q_CD1], pc[pr.Q_CD2] = v.drag_coeffs
    pc[pr.Q_MASS], pc[pr.Q_AREA] = v.mass_kg, v.area_m2
    pc[pr.Q_KHEAT] = sim.heating_coeff
    pc[pr.Q_VHOLD], pc[pr.Q_AHOLD] = v.aoa_hold_speed_mps, v.aoa_hold_deg * D2R
    pc[pr.Q_BRATE] = a.bank_rate_max_deg_s * D2R
    pc[pr.Q_ARATE] = a.aoa_rate_max_deg_s * D2R
    pc[pr.Q_HTARG], pc[pr.Q_VTARG] = m.target_alt_m, m.target_speed_mps
    pc[pr.Q_EF] = target_energy(s)
    pc[pr.Q_QMAX] = sim.dyn_pressure_max_pa * cfg.margin_dyn_pressure
    pc[pr.Q_QDOTMAX] = sim.heating_max_w_m2 * cfg.margin_heating
    pc[pr.Q_NMAX] = sim.load_max_mps2 * cfg.margin_load
    pc[pr.Q_COR0], pc[pr.Q_COR1] = (x * D2R for x in cfg.corridor_deg)
    pc[pr.Q_COR_V0] = cfg.corridor_v0_mps
    pc[pr.Q_SIGF] = cfg.sigma_f_deg * D2R
    pc[pr.Q_DT], pc[pr.Q_TMAX] = cfg.dt_pred_s, cfg.t_max_pred_s
    pc[pr.Q_AMIN], pc[pr.Q_AMAX] = (x * D2R for x in v.aoa_limits_deg)
    pc[pr.Q_SIGMAX] = min(cfg.sigma_max_deg, v.bank_limits_deg[1]) * D2R
    pc[pr.Q_BAND], pc[pr.Q_TAU_H], pc[pr.Q_TAU_G] = cfg.band_m, cfg.tau_h_s, cfg.tau_gamma_s
    pc[pr.Q_TOL], pc[pr.Q_ITERS] = cfg.tol_m, cfg.max_predictions
    pc[pr.Q_DALPHA] = cfg.d_alpha_deg * D2R
    lo, hi = cfg.alpha_f_range_deg
    pc[pr.Q_AF_MIN] = max(lo, v.aoa_limits_deg[0]) * D2R
    pc[pr.Q_AF_MAX] = min(hi, v.aoa_limits_deg[1]) * D2R
    pc[pr.Q_AF_STEP] = cfg.alpha_f_step_deg * D2R
    pc[pr.Q_PERIOD] = sim.guidance_period_s if cfg.cycle_in_profile else 0.0
    # load table: sqrt(C_L^2 + C_D^2) over the AoA range, cut where it stops increasing
    alpha = np.linspace(v.aoa_limits_deg[0], v.aoa_limits_deg[1], 81) * D2R
    cl, cd = coefficients.py_func(alpha, *v.lift_coeffs, *v.drag_coeffs)  # type: ignore[attr-defined]
    c = np.hypot(cl, cd)
    start = int(np.argmin(c))
    alpha, c = alpha[start:], c[start:]
    keep = np.concatenate([[True], np.diff(c) > 0])
    alpha, c = alpha[keep], c[keep]
    pc[pr.Q_NTAB] = len(alpha)
    return np.concatenate([pc, alpha, c])
