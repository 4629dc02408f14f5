"""The episode's parameter sections: model variation, integration and limits, reward.

:class:`Randomisation`, :class:`Simulation` and :class:`Reward` say how an episode is varied,
integrated, ended and scored. They are reached through :mod:`hgg.model.params`, beside the
sections that say what is flown (:mod:`hgg.model.params_flight`).

The path limits of Eq. 8 are defined once, here (:data:`HEATING_MAX_W_M2`,
:data:`DYN_PRESSURE_MAX_PA`, :data:`LOAD_MAX_MPS2`, also reached through
:mod:`hgg.model.params`): they are :class:`Simulation`'s defaults, and code that needs the
paper's limits without a scenario (the results tables and figures) imports them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from hgg.model.params_checks import PUBLIC_MODULE, check, check_finite

__all__ = [
    "Randomisation",
    "Simulation",
    "Reward",
    "VELOCITY_ERROR_FRAMES",
    "HEATING_MAX_W_M2",
    "DYN_PRESSURE_MAX_PA",
    "LOAD_MAX_MPS2",
]

VELOCITY_ERROR_FRAMES = ("enu", "track")
"""Values of :attr:`Simulation.velocity_error_frame`."""

HEATING_MAX_W_M2 = 3.0e6
"""Heating-rate limit of Eq. 8a, 3000 kW/m^2 [W/m^2]."""
DYN_PRESSURE_MAX_PA = 5.0e4
"""Dynamic-pressure limit of Eq. 8b, 50 kPa [Pa]."""
LOAD_MAX_MPS2 = 7 * 9.81
"""Load limit of Eq. 8c, 7 g with g = 9.81 m/s^2 [m/s^2]."""


@dataclass(frozen=True)
class Randomisation:
    """Per-episode model variation (paper Table 4, Table 6) and sensor noise.

    Attributes:
        lift_var: C_L is scaled by (1 + U(-v, v)) per episode.
        drag_var: C_D is scaled by (1 + U(-v, v)) per episode.
        density_var: atmospheric density is scaled by (1 + U(-v, v)) per episode.
        mass_var: mass is scaled by (1 + U(-v, v)) per episode.
        area_var: reference area is scaled by (1 + U(-v, v)) per episode.
        obs_noise: sensor scale-factor error eps_obs; every guidance step each observation
            element is multiplied by (1 + U(-eps, eps)).
        obs_bias: per-episode sensor scale-factor bias b; each observation element is
            multiplied by (1 + U(-b, b)), one factor per element drawn at reset and held for
            the whole flight (on top of ``obs_noise``). 0 disables it.
        divert_deg: divert size Delta; at ``divert_time_s`` the target longitude and latitude
            are each shifted by U(-Delta, Delta) [deg]. 0 disables the divert.
        divert_time_s: flight time of the divert [s].
    """

    lift_var: float = 0.0
    drag_var: float = 0.0
    density_var: float = 0.0
    mass_var: float = 0.0
    area_var: float = 0.0
    obs_noise: float = 0.0
    divert_deg: float = 0.0
    divert_time_s: float = 0.0
    obs_bias: float = 0.0

    def __post_init__(self) -> None:
        check_finite(self)
        for f in fields(self):
            if f.name.endswith("_var"):
                v = getattr(self, f.name)
                check(0 <= v < 1, f"Randomisation.{f.name} = {v}: must lie in [0, 1)")
        check(0 <= self.obs_noise < 1, "Randomisation.obs_noise must lie in [0, 1)")
        check(0 <= self.obs_bias < 1, "Randomisation.obs_bias must lie in [0, 1)")
        check(self.divert_deg >= 0, "Randomisation.divert_deg must be >= 0")
        check(self.divert_time_s >= 0, "Randomisation.divert_time_s must be >= 0")


@dataclass(frozen=True)
class Simulation:
    """Integration, termination and path-constraint settings (paper Secs. II.A, II.C, IV.B).

    Attributes:
        dt_s: RK4 step far from the target [s].
        fine_factor: the step is divided by this within ``fine_radius_m`` of the target.
        fine_radius_m: ground range below which the fine step is used [m].
        guidance_period_s: time between policy actions [s]; a multiple of ``dt_s``.
        alt_floor_m: the episode ends when altitude falls below this [m].
        heading_err_max_deg: the episode ends when |heading error| exceeds this [deg]
            (the vehicle has flown past the target).
        heating_max_w_m2: heating-rate limit of Eq. 8a [W/m^2].
        dyn_pressure_max_pa: dynamic-pressure limit of Eq. 8b [Pa].
        load_max_mps2: load limit of Eq. 8c, 7 g [m/s^2].
        heating_coeff: the constant k of Qdot = k sqrt(rho) V^3.13 (SI inputs, W/m^2).
        enforce_constraints: True (training): a path-constraint violation ends the episode.
            False (testing, paper Sec. V): violations are only recorded.
        velocity_error_frame: frame of observation elements 0-2, the velocity-field error:
            ``"enu"`` (default) east, north, up at the vehicle; ``"track"`` along the
            reference track, to its left, up. A policy reads the frame it was trained on, so
            evaluation applies a policy's own frame to every scenario it flies
            (:func:`hgg.model.params.observation_settings`).
        rotation_inputs: also observe the Earth's rotation: three more elements (9-11), the
            unit vector of the Earth's angular velocity in the frame of elements 0-2
            (``enu``: east, north, up; ``track``: along, left, up), i.e. (0, cos lat, sin lat)
            turned by the reference heading in the track frame. It tells the policy how the
            Coriolis and transport terms of Eq. 1 act on its flight, which neither frame of
            the velocity error says. Not in the paper; default False (9 elements).
        mirror_frame: observe, and command the bank, in the mirror image about the equatorial
            plane for every episode whose track to the target has its midpoint south of the
            equator (sin(lat0) + sin(lat_target) < 0, decided once at the start, before any
            divert). The observation is then that of the mirrored state (latitudes, headings
            and bank negated) and the bank-rate command is negated; info["state"] stays
            physical. The equations of motion are symmetric under that mirror (the Earth's
            rotation axis is normal to the equatorial plane), so a policy trained this way is
            equivariant by construction: an episode and its mirror image fly mirror-image
            trajectories, and the policy only ever sees tracks centred north of the equator.
            Not in the paper; default False. Controllers that command the physical bank (the
            LQR, the predictor-corrector) refuse it.
    """

    dt_s: float = 1.0
    fine_factor: int = 20
    fine_radius_m: float = 10.0e3
    guidance_period_s: float = 5.0
    alt_floor_m: float = 10.0e3
    heading_err_max_deg: float = 90.0
    heating_max_w_m2: float = HEATING_MAX_W_M2
    dyn_pressure_max_pa: float = DYN_PRESSURE_MAX_PA
    load_max_mps2: float = LOAD_MAX_MPS2
    heating_coeff: float = 1.65e-4
    enforce_constraints: bool = True
    velocity_error_frame: str = "enu"
    rotation_inputs: bool = False
    mirror_frame: bool = False

    def __post_init__(self) -> None:
        check_finite(self)
        check(isinstance(self.rotation_inputs, bool),
               f"Simulation.rotation_inputs must be true or false, got {self.rotation_inputs!r}")
        check(isinstance(self.mirror_frame, bool),
               f"Simulation.mirror_frame must be true or false, got {self.mirror_frame!r}")
        check(self.dt_s > 0, "Simulation.dt_s must be positive")
        check(self.velocity_error_frame in VELOCITY_ERROR_FRAMES,
               f"Simulation.velocity_error_frame must be one of {', '.join(VELOCITY_ERROR_FRAMES)}, "
               f"got {self.velocity_error_frame!r}")
        check(
            isinstance(self.fine_factor, int) and self.fine_factor >= 1,
            "Simulation.fine_factor must be a positive integer",
        )
        ratio = self.guidance_period_s / self.dt_s
        check(
            ratio >= 1 and abs(ratio - round(ratio)) < 1e-9,
            "Simulation.guidance_period_s must be a positive integer multiple of dt_s",
        )
        check(0 < self.heading_err_max_deg <= 180, "Simulation.heading_err_max_deg in (0, 180]")
        for name in ("heating_max_w_m2", "dyn_pressure_max_pa", "load_max_mps2"):
            check(getattr(self, name) > 0, f"Simulation.{name} must be positive")


@dataclass(frozen=True)
class Reward:
    """The per-step reward of Eq. 20 (READING-NOTES.md), plus optional graded terminal terms.

    r = exp(-|v_err|^2 / (0.1 V)^2) + ctrl_weight * |u| at every guidance step, plus
    ``bonus`` when the episode ends within ``bonus_miss_m`` and ``bonus_alt_m`` of the
    target; the defaults are the paper's. Three terms are not in the paper (their default
    weights are 0). An episode that earns the bonus also earns
    ``speed_bonus * exp(-(V - V_targ)^2 / speed_sigma_mps^2)``, so the terminal speed the
    paper reports (Table 7, "V err") is scored, and
    ``miss_bonus * exp(-miss^2 / miss_sigma_m^2)``, so the miss is graded inside the hit
    radius, where Eq. 20 pays the same bonus for 10 m as for 900 m, and
    ``alt_bonus * exp(-h_err^2 / alt_sigma_m^2)``, which grades the terminal altitude error the
    same way inside the 1 km window.

    Attributes:
        ctrl_weight: beta, the weight of the control-effort norm; negative, a penalty [-].
        bonus: epsilon, the terminal bonus for a hit [-].
        bonus_miss_m: r_lim, the miss below which the bonus is paid [m].
        bonus_alt_m: h_lim, the |altitude error| below which the bonus is paid [m].
        speed_bonus: weight of the terminal speed term; 0 leaves Eq. 20 as printed [-].
        speed_sigma_mps: width of the terminal speed term [m/s].
        miss_bonus: weight of the graded terminal miss term; 0 leaves Eq. 20 as printed [-].
        miss_sigma_m: width of the graded miss term [m].
        alt_bonus: weight of the graded terminal altitude term; 0 leaves Eq. 20 as printed [-].
        alt_sigma_m: width of the graded altitude term [m].
    """

    ctrl_weight: float = -0.1
    bonus: float = 20.0
    bonus_miss_m: float = 1000.0
    bonus_alt_m: float = 1000.0
    speed_bonus: float = 0.0
    speed_sigma_mps: float = 50.0
    miss_bonus: float = 0.0
    miss_sigma_m: float = 150.0
    alt_bonus: float = 0.0
    alt_sigma_m: float = 150.0

    def __post_init__(self) -> None:
        check_finite(self)
        check(self.ctrl_weight <= 0, "Reward.ctrl_weight must be <= 0 (a penalty)")
        check(self.bonus >= 0, "Reward.bonus must be >= 0")
        check(self.bonus_miss_m > 0, "Reward.bonus_miss_m must be positive")
        check(self.bonus_alt_m > 0, "Reward.bonus_alt_m must be positive")
        check(self.speed_bonus >= 0, "Reward.speed_bonus must be >= 0")
        check(self.speed_sigma_mps > 0, "Reward.speed_sigma_mps must be positive")
        check(self.miss_bonus >= 0, "Reward.miss_bonus must be >= 0")
        check(self.miss_sigma_m > 0, "Reward.miss_sigma_m must be positive")
        check(self.alt_bonus >= 0, "Reward.alt_bonus must be >= 0")
        check(self.alt_sigma_m > 0, "Reward.alt_sigma_m must be positive")


for _cls in (Randomisation, Simulation, Reward):
    _cls.__module__ = PUBLIC_MODULE
