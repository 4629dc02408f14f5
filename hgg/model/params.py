"""Frozen parameter sets: Earth, vehicle, actuator, mission, randomisation, simulation, reward.

Every number that defines a flight lives here, in the units its field name states. A
:class:`Scenario` bundles one of each; domain randomisation samples per-episode values from a
scenario (see :mod:`hgg.model.randomisation`) and a named scenario of the paper's Table 6 is just a
particular :class:`Scenario` (see :mod:`hgg.model.scenarios`).

Field names are unique across the sub-parameter classes, so an override can name a field either
plainly (``"drag_var"``) or with its section (``"randomisation.drag_var"``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

__all__ = [
    "Earth",
    "Vehicle",
    "Actuator",
    "Mission",
    "Randomisation",
    "Simulation",
    "Reward",
    "Scenario",
    "ParameterError",
    "apply_overrides",
    "parameter_names",
    "observation_settings",
    "observation_size",
    "observation_size_of",
    "OBSERVATION_FIELDS",
    "VELOCITY_ERROR_FRAMES",
]

VELOCITY_ERROR_FRAMES = ("enu", "track")
"""Values of :attr:`Simulation.velocity_error_frame`."""

OBSERVATION_FIELDS = ("velocity_error_frame", "rotation_inputs", "mirror_frame")
"""Scenario fields that change what the observation (and, for ``mirror_frame``, the bank
command) means rather than the flight: a policy must fly every scenario with the values it was
trained with."""


class ParameterError(ValueError):
    """A parameter set or an override is invalid; the message names the offending field."""


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise ParameterError(msg)


def _finite(obj: Any) -> None:
    """Refuse NaN or infinite numbers in any numeric field."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        vals = v if isinstance(v, tuple) else (v,)
        for x in vals:
            if isinstance(x, float) and not math.isfinite(x):
                raise ParameterError(f"{type(obj).__name__}.{f.name} = {v!r} is not finite")


def _range(obj: Any, name: str, lo_bound: float | None = None) -> None:
    lo, hi = getattr(obj, name)
    _check(lo <= hi, f"{type(obj).__name__}.{name} = {(lo, hi)}: min must not exceed max")
    if lo_bound is not None:
        _check(lo >= lo_bound, f"{type(obj).__name__}.{name} = {(lo, hi)}: must be >= {lo_bound}")


@dataclass(frozen=True)
class Earth:
    """Spherical rotating Earth and exponential atmosphere (paper Sec. II.A, Eq. 2).

    Attributes:
        radius_m: Earth radius R_E, also the sphere on which ground distances are measured [m].
        mu_m3_s2: gravitational parameter; gravity is g = mu / R**2 [m^3/s^2].
        omega_rad_s: rotation rate Omega [rad/s].
        rho0_kg_m3: sea-level density of the exponential atmosphere [kg/m^3].
        scale_height_m: density scale height h_s [m].
    """

    radius_m: float = 6378.0e3
    mu_m3_s2: float = 3.986004418e14
    omega_rad_s: float = 7.292e-5
    rho0_kg_m3: float = 1.225
    scale_height_m: float = 7018.00344

    def __post_init__(self) -> None:
        _finite(self)
        _check(self.radius_m > 0, "Earth.radius_m must be positive")
        _check(self.mu_m3_s2 > 0, "Earth.mu_m3_s2 must be positive")
        _check(self.rho0_kg_m3 > 0, "Earth.rho0_kg_m3 must be positive")
        _check(self.scale_height_m > 0, "Earth.scale_height_m must be positive")


@dataclass(frozen=True)
class Vehicle:
    """Glider mass, aerodynamics and attitude limits (paper Table 3, Eqs. 6-7).

    Attributes:
        mass_kg: vehicle mass [kg].
        area_m2: aerodynamic reference area S_ref [m^2].
        lift_coeffs: (C_L0, C_L1, C_L2) of C_L = C_L0 + C_L1 a + C_L2 a^2, a in degrees.
        drag_coeffs: (C_D0, C_D1, C_D2) of C_D = C_D0 + C_D1 C_L + C_D2 C_L^2.
        bank_limits_deg: (min, max) bank angle; the bank state saturates there [deg].
        aoa_limits_deg: (min, max) angle of attack; the AoA state saturates there [deg].
        aoa_hold_deg: angle of attack held during the thermal-protection phase [deg].
        aoa_hold_speed_mps: the hold lasts while V >= this speed [m/s].
    """

    mass_kg: float = 1043.05
    area_m2: float = 3.9122
    lift_coeffs: tuple[float, float, float] = (-0.041065, 0.016292, 0.0002602)
    drag_coeffs: tuple[float, float, float] = (0.080505, -0.03026, 0.86495)
    bank_limits_deg: tuple[float, float] = (-150.0, 150.0)
    aoa_limits_deg: tuple[float, float] = (0.0, 40.0)
    aoa_hold_deg: float = 40.0
    aoa_hold_speed_mps: float = 4570.0

    def __post_init__(self) -> None:
        _finite(self)
        _check(self.mass_kg > 0, f"Vehicle.mass_kg = {self.mass_kg}: must be positive")
        _check(self.area_m2 > 0, f"Vehicle.area_m2 = {self.area_m2}: must be positive")
        _check(len(self.lift_coeffs) == 3, "Vehicle.lift_coeffs needs three numbers")
        _check(len(self.drag_coeffs) == 3, "Vehicle.drag_coeffs needs three numbers")
        _range(self, "bank_limits_deg")
        _range(self, "aoa_limits_deg")
        lo, hi = self.aoa_limits_deg
        _check(lo <= self.aoa_hold_deg <= hi, "Vehicle.aoa_hold_deg must lie within aoa_limits_deg")


@dataclass(frozen=True)
class Actuator:
    """Rate commands, failure, noise and lag (paper Eqs. 3-5, Table 3).

    Attributes:
        bank_rate_max_deg_s: bank-rate limit; action[0] = +-1 commands +-this [deg/s].
        aoa_rate_max_deg_s: AoA-rate limit; action[1] = +-1 commands +-this [deg/s].
        lag_s: first-order lag time constant tau_ctrl; 0 disables the lag [s].
        noise_sd_deg_s: standard deviation of the Gaussian rate noise, drawn every guidance
            step for each actuator [deg/s].
        fail_prob: probability, drawn once per episode and actuator, that it fails.
        fail_bias: (min, max) of the failure bias b; a failed actuator delivers (1 + b) times
            the command, b drawn once per episode.
    """

    bank_rate_max_deg_s: float = 10.0
    aoa_rate_max_deg_s: float = 4.0
    lag_s: float = 1.0
    noise_sd_deg_s: float = 0.2
    fail_prob: float = 0.5
    fail_bias: tuple[float, float] = (-0.3, 0.0)

    def __post_init__(self) -> None:
        _finite(self)
        _check(self.bank_rate_max_deg_s > 0, "Actuator.bank_rate_max_deg_s must be positive")
        _check(self.aoa_rate_max_deg_s > 0, "Actuator.aoa_rate_max_deg_s must be positive")
        _check(0 <= self.lag_s < math.inf, f"Actuator.lag_s = {self.lag_s}: must be >= 0")
        _check(self.noise_sd_deg_s >= 0, "Actuator.noise_sd_deg_s must be >= 0")
        _check(0 <= self.fail_prob <= 1, f"Actuator.fail_prob = {self.fail_prob}: not in [0, 1]")
        _range(self, "fail_bias", lo_bound=-1.0)


@dataclass(frozen=True)
class Mission:
    """Initial-state and target distributions (paper Tables 1-2) and the guidance law's settings.

    Each ``(min, max)`` pair is sampled uniformly per episode; min == max fixes the value.

    Attributes:
        range_m: initial great-circle range to target d_init [m].
        range_spread_m: per-episode offset added to ``range_m``, drawn uniformly from this
            range; (0, 0), the paper's missions, keeps every flight at ``range_m`` [m].
        alt_init_m: initial altitude range [m].
        speed_init_mps: initial speed range [m/s].
        lon_init_deg: initial longitude range [deg].
        lat_init_deg: initial latitude range [deg].
        fpa_init_deg: initial flight-path angle range [deg].
        heading_err_init_deg: initial heading error range, added to the great-circle
            heading [deg].
        target_lat_deg: target latitude range [deg]; the target longitude is solved so that
            the initial range equals ``range_m``, target east of the start.
        target_alt_m: target altitude h_targ [m].
        target_speed_mps: target speed V_targ [m/s].
        vref_tau_m: distance scale tau of the reference speed profile, Eq. 18a [m].
        max_time_s: flight time at which an episode is truncated; a whole number of guidance
            periods [s].
        vref_profile: empty for the guidance law of Eqs. 15-18 (the paper's guidance
            policy); otherwise the path of a reference profile (``.npz``, see
            :mod:`hgg.experiments.tracking`) whose speed, flight-path angle and heading offset, tabulated
            against range to go, replace the reference velocity field (the adaptive tracking
            controller of Sec. V.C).
    """

    range_m: float = 8000.0e3
    range_spread_m: tuple[float, float] = (0.0, 0.0)
    alt_init_m: tuple[float, float] = (99.8e3, 100.2e3)
    speed_init_mps: tuple[float, float] = (7430.0, 7470.0)
    lon_init_deg: tuple[float, float] = (0.0, 50.0)
    lat_init_deg: tuple[float, float] = (-30.0, 30.0)
    fpa_init_deg: tuple[float, float] = (-0.55, -0.45)
    heading_err_init_deg: tuple[float, float] = (-0.1, 0.1)
    target_lat_deg: tuple[float, float] = (-30.0, 30.0)
    target_alt_m: float = 25.0e3
    target_speed_mps: float = 1500.0
    vref_tau_m: float = 2000.0e3
    max_time_s: float = 4000.0
    vref_profile: str = ""

    def __post_init__(self) -> None:
        _finite(self)
        _check(self.range_m > 0, f"Mission.range_m = {self.range_m}: must be positive")
        _range(self, "range_spread_m")
        _check(self.range_m + self.range_spread_m[0] > 0,
               f"Mission.range_m + range_spread_m[0] = "
               f"{self.range_m + self.range_spread_m[0]}: the shortest range must be positive")
        _range(self, "alt_init_m", lo_bound=0.0)
        _range(self, "speed_init_mps", lo_bound=1e-3)
        _range(self, "lon_init_deg")
        _range(self, "lat_init_deg")
        _range(self, "fpa_init_deg")
        _range(self, "heading_err_init_deg")
        _range(self, "target_lat_deg")
        for name in ("lat_init_deg", "target_lat_deg"):
            lo, hi = getattr(self, name)
            _check(-89.0 <= lo and hi <= 89.0, f"Mission.{name} must lie within +-89 deg")
        _check(self.target_speed_mps > 0, "Mission.target_speed_mps must be positive")
        _check(self.vref_tau_m > 0, "Mission.vref_tau_m must be positive")
        _check(0 < self.max_time_s < math.inf, "Mission.max_time_s must be positive and finite")
        _check(isinstance(self.vref_profile, str), "Mission.vref_profile must be a path or ''")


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
        _finite(self)
        for f in fields(self):
            if f.name.endswith("_var"):
                v = getattr(self, f.name)
                _check(0 <= v < 1, f"Randomisation.{f.name} = {v}: must lie in [0, 1)")
        _check(0 <= self.obs_noise < 1, "Randomisation.obs_noise must lie in [0, 1)")
        _check(0 <= self.obs_bias < 1, "Randomisation.obs_bias must lie in [0, 1)")
        _check(self.divert_deg >= 0, "Randomisation.divert_deg must be >= 0")
        _check(self.divert_time_s >= 0, "Randomisation.divert_time_s must be >= 0")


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
            (:func:`observation_settings`).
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
    heating_max_w_m2: float = 3.0e6
    dyn_pressure_max_pa: float = 5.0e4
    load_max_mps2: float = 7 * 9.81
    heating_coeff: float = 1.65e-4
    enforce_constraints: bool = True
    velocity_error_frame: str = "enu"
    rotation_inputs: bool = False
    mirror_frame: bool = False

    def __post_init__(self) -> None:
        _finite(self)
        _check(isinstance(self.rotation_inputs, bool),
               f"Simulation.rotation_inputs must be true or false, got {self.rotation_inputs!r}")
        _check(isinstance(self.mirror_frame, bool),
               f"Simulation.mirror_frame must be true or false, got {self.mirror_frame!r}")
        _check(self.dt_s > 0, "Simulation.dt_s must be positive")
        _check(self.velocity_error_frame in VELOCITY_ERROR_FRAMES,
               f"Simulation.velocity_error_frame must be one of {', '.join(VELOCITY_ERROR_FRAMES)}, "
               f"got {self.velocity_error_frame!r}")
        _check(
            isinstance(self.fine_factor, int) and self.fine_factor >= 1,
            "Simulation.fine_factor must be a positive integer",
        )
        ratio = self.guidance_period_s / self.dt_s
        _check(
            ratio >= 1 and abs(ratio - round(ratio)) < 1e-9,
            "Simulation.guidance_period_s must be a positive integer multiple of dt_s",
        )
        _check(0 < self.heading_err_max_deg <= 180, "Simulation.heading_err_max_deg in (0, 180]")
        for name in ("heating_max_w_m2", "dyn_pressure_max_pa", "load_max_mps2"):
            _check(getattr(self, name) > 0, f"Simulation.{name} must be positive")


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
        _finite(self)
        _check(self.ctrl_weight <= 0, "Reward.ctrl_weight must be <= 0 (a penalty)")
        _check(self.bonus >= 0, "Reward.bonus must be >= 0")
        _check(self.bonus_miss_m > 0, "Reward.bonus_miss_m must be positive")
        _check(self.bonus_alt_m > 0, "Reward.bonus_alt_m must be positive")
        _check(self.speed_bonus >= 0, "Reward.speed_bonus must be >= 0")
        _check(self.speed_sigma_mps > 0, "Reward.speed_sigma_mps must be positive")
        _check(self.miss_bonus >= 0, "Reward.miss_bonus must be >= 0")
        _check(self.miss_sigma_m > 0, "Reward.miss_sigma_m must be positive")
        _check(self.alt_bonus >= 0, "Reward.alt_bonus must be >= 0")
        _check(self.alt_sigma_m > 0, "Reward.alt_sigma_m must be positive")


_SECTIONS = ("earth", "vehicle", "actuator", "mission", "randomisation", "simulation", "reward")


@dataclass(frozen=True)
class Scenario:
    """A complete, named description of the flights an env produces.

    Attributes:
        name: label, e.g. one of the rows of the paper's Table 6.
        earth: planet and atmosphere.
        vehicle: mass, aerodynamics, attitude limits.
        actuator: rate limits, failure, noise, lag.
        mission: initial-state and target distributions.
        randomisation: per-episode model variation, sensor noise, divert.
        simulation: integrator, termination and constraint settings.
        reward: the training reward (Eq. 20).
    """

    name: str = "custom"
    earth: Earth = field(default_factory=Earth)
    vehicle: Vehicle = field(default_factory=Vehicle)
    actuator: Actuator = field(default_factory=Actuator)
    mission: Mission = field(default_factory=Mission)
    randomisation: Randomisation = field(default_factory=Randomisation)
    simulation: Simulation = field(default_factory=Simulation)
    reward: Reward = field(default_factory=Reward)

    def __post_init__(self) -> None:
        kinds = (Earth, Vehicle, Actuator, Mission, Randomisation, Simulation, Reward)
        for section, kind in zip(_SECTIONS, kinds, strict=True):
            value = getattr(self, section)
            _check(
                isinstance(value, kind),
                f"Scenario.{section} must be a {kind.__name__}, got {type(value).__name__}",
            )
        steps = self.mission.max_time_s / self.simulation.guidance_period_s
        _check(
            abs(steps - round(steps)) < 1e-9,
            f"Mission.max_time_s = {self.mission.max_time_s} must be a whole number of guidance "
            f"periods ({self.simulation.guidance_period_s} s): episodes are truncated at the "
            "end of a guidance step",
        )
        # A tabulated reference is one particular trajectory, not mirror-symmetric.
        _check(
            not (self.simulation.mirror_frame and self.mission.vref_profile),
            "Simulation.mirror_frame cannot be combined with Mission.vref_profile: the tabulated "
            "reference is one trajectory, which has no mirror image in the table",
        )

    def replace(self, **overrides: Any) -> Scenario:
        """Return a copy with fields overridden; see :func:`apply_overrides`."""
        return apply_overrides(self, overrides)


def parameter_names() -> dict[str, str]:
    """Map each overridable field name to its section (e.g. ``"drag_var" -> "randomisation"``)."""
    out: dict[str, str] = {}
    defaults = Scenario()
    for s in _SECTIONS:
        for f in fields(getattr(defaults, s)):
            out[f.name] = s
    return out


def _coerce(section: str, name: str, old: Any, new: Any) -> Any:
    """Convert an override value to the type of the field it replaces, or refuse it."""
    where = f"{section}.{name}"
    if isinstance(old, bool):
        if not isinstance(new, bool):
            raise ParameterError(f"override {where}: expected true/false, got {new!r}")
        return new
    if isinstance(old, int):
        if isinstance(new, bool) or not isinstance(new, int):
            raise ParameterError(f"override {where}: expected an integer, got {new!r}")
        return new
    if isinstance(old, float):
        if isinstance(new, bool) or not isinstance(new, (int, float)):
            raise ParameterError(f"override {where}: expected a number, got {new!r}")
        return float(new)
    if isinstance(old, str):
        if not isinstance(new, str):
            raise ParameterError(f"override {where}: expected a string, got {new!r}")
        return new
    if isinstance(old, tuple):
        if isinstance(new, (int, float)) and not isinstance(new, bool):
            new = (new, new)[: len(old)] if len(old) == 2 else new
        if not isinstance(new, (list, tuple)) or len(new) != len(old):
            raise ParameterError(f"override {where}: expected {len(old)} numbers, got {new!r}")
        if any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in new):
            raise ParameterError(f"override {where}: expected numbers, got {new!r}")
        return tuple(float(x) for x in new)
    raise ParameterError(f"override {where}: unsupported field type")  # pragma: no cover


def apply_overrides(scenario: Scenario, overrides: Mapping[str, Any] | None) -> Scenario:
    """Return ``scenario`` with the named fields replaced.

    Args:
        scenario: the base scenario.
        overrides: ``{name: value}``; a name is a field (``"lag_s"``) or ``"section.field"``
            (``"actuator.lag_s"``), or ``"name"`` to rename the scenario. A ``(min, max)``
            field also accepts a single number, which fixes it.

    Returns:
        A new, validated :class:`Scenario`.

    Raises:
        ParameterError: an unknown name (the message lists the valid ones), a value of the
            wrong type, or a value that fails validation.
    """
    if not overrides:
        return scenario
    if not isinstance(overrides, Mapping):
        raise ParameterError(f"overrides must be a mapping of name -> value, got {overrides!r}")
    names = parameter_names()
    per_section: dict[str, dict[str, Any]] = {}
    new_name = scenario.name
    for key, value in overrides.items():
        if key == "name":
            new_name = str(value)
            continue
        if "." in key:
            section, fname = key.split(".", 1)
            if section not in _SECTIONS or names.get(fname) != section:
                raise ParameterError(
                    f"unknown parameter {key!r}; valid names: {', '.join(sorted(names))}"
                )
        else:
            fname = key
            if fname not in names:
                raise ParameterError(
                    f"unknown parameter {key!r}; valid names: {', '.join(sorted(names))}"
                )
            section = names[fname]
        old = getattr(getattr(scenario, section), fname)
        per_section.setdefault(section, {})[fname] = _coerce(section, fname, old, value)
    parts = {
        s: dataclasses.replace(getattr(scenario, s), **kw) for s, kw in per_section.items()
    }
    return dataclasses.replace(scenario, name=new_name, **parts)


def observation_size(scenario: Scenario) -> int:
    """Number of observation elements a scenario produces: 9 (Eq. 19), 12 with
    :attr:`Simulation.rotation_inputs`."""
    return 12 if scenario.simulation.rotation_inputs else 9


def observation_size_of(settings: Mapping[str, Any]) -> int:
    """:func:`observation_size` of the default scenario with these observation settings (a
    policy's, ``{field: value}`` of :data:`OBSERVATION_FIELDS`).

    Raises:
        ParameterError: a bad setting.
    """
    return observation_size(Scenario().replace(**dict(settings)))


def observation_settings(scenario: Scenario) -> dict[str, Any]:
    """The :data:`OBSERVATION_FIELDS` of a scenario, as ``{name: value}`` overrides."""
    sections = parameter_names()
    return {name: getattr(getattr(scenario, sections[name]), name) for name in OBSERVATION_FIELDS}
