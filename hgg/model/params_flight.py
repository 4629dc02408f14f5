"""The flight's parameter sections: planet, glider, actuators and mission.

:class:`Earth`, :class:`Vehicle`, :class:`Actuator` and :class:`Mission` say what is flown and
where (paper Tables 1-3, Eqs. 2-7). They are reached through :mod:`hgg.model.params`, beside
the sections that say how an episode is varied, integrated and scored
(:mod:`hgg.model.params_episode`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hgg.model.params_checks import PUBLIC_MODULE, check, check_finite, check_range

__all__ = ["Earth", "Vehicle", "Actuator", "Mission"]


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
        check_finite(self)
        check(self.radius_m > 0, "Earth.radius_m must be positive")
        check(self.mu_m3_s2 > 0, "Earth.mu_m3_s2 must be positive")
        check(self.rho0_kg_m3 > 0, "Earth.rho0_kg_m3 must be positive")
        check(self.scale_height_m > 0, "Earth.scale_height_m must be positive")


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
        check_finite(self)
        check(self.mass_kg > 0, f"Vehicle.mass_kg = {self.mass_kg}: must be positive")
        check(self.area_m2 > 0, f"Vehicle.area_m2 = {self.area_m2}: must be positive")
        check(len(self.lift_coeffs) == 3, "Vehicle.lift_coeffs needs three numbers")
        check(len(self.drag_coeffs) == 3, "Vehicle.drag_coeffs needs three numbers")
        check_range(self, "bank_limits_deg")
        check_range(self, "aoa_limits_deg")
        lo, hi = self.aoa_limits_deg
        check(lo <= self.aoa_hold_deg <= hi, "Vehicle.aoa_hold_deg must lie within aoa_limits_deg")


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
        check_finite(self)
        check(self.bank_rate_max_deg_s > 0, "Actuator.bank_rate_max_deg_s must be positive")
        check(self.aoa_rate_max_deg_s > 0, "Actuator.aoa_rate_max_deg_s must be positive")
        check(0 <= self.lag_s < math.inf, f"Actuator.lag_s = {self.lag_s}: must be >= 0")
        check(self.noise_sd_deg_s >= 0, "Actuator.noise_sd_deg_s must be >= 0")
        check(0 <= self.fail_prob <= 1, f"Actuator.fail_prob = {self.fail_prob}: not in [0, 1]")
        check_range(self, "fail_bias", lo_bound=-1.0)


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
        target_by_bearing: place the target by its initial bearing from the start instead
            (``target_lat_deg`` is then unused): the point at the range along the great
            circle leaving the start at that bearing.
        target_bearing_deg: range of that bearing, clockwise from north [deg]. Great circles
            that would pass within 10 deg of a pole before the target are redrawn: Eq. 1's
            longitude and latitude are singular there.
        target_within_reach: with ``target_by_bearing``, also redraw the bearing while the
            range exceeds the nominal glider's wings-level reach from the start on that
            heading (:func:`hgg.model.route_draw.reach_at_m`, tabulated over start latitude
            and heading). The Earth's rotation puts long westward targets beyond any flight
            (docs/routes.md, reachability); a training distribution that keeps them teaches
            nothing with them. Not in the paper; for training distributions, not test rows.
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
        vref_through_start: scale Eq. 18a's profile so that it passes through the episode's
            start, V_ref(d0) = V0 at the initial range d0: V_init in Eq. 18a becomes
            V_targ + (V0 - V_targ) / (1 - exp(-d0 / tau)). The paper's profile (False) starts
            (V0 - V_targ) exp(-d0 / tau) below V0: 109 m/s at 8000 km, 231 m/s at 6500 km,
            so the shorter the flight, the harder the field asks for a slow-down in its
            first minutes, while the angle of attack is still held at 40 deg. Not in the
            paper; it changes what the velocity-field error means, so a policy carries it.
            On a route, d0 is the route's length from the start. Not with a tabulated
            ``vref_profile``.
        vref_decay_s: with ``vref_through_start``, a time constant T [s] over which V_init
            returns to the initial speed (the paper's profile): V_init(t) = V0 + (V_init' -
            V0) exp(-t / T), V_init' the scaled value. 0 (default) keeps the scaled profile
            for the whole flight. Not in the paper; a policy carries it.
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
    target_by_bearing: bool = False
    target_bearing_deg: tuple[float, float] = (0.0, 360.0)
    target_within_reach: bool = False
    target_alt_m: float = 25.0e3
    target_speed_mps: float = 1500.0
    vref_tau_m: float = 2000.0e3
    max_time_s: float = 4000.0
    vref_profile: str = ""
    vref_through_start: bool = False
    vref_decay_s: float = 0.0

    def __post_init__(self) -> None:
        check_finite(self)
        check(self.range_m > 0, f"Mission.range_m = {self.range_m}: must be positive")
        check_range(self, "range_spread_m")
        check(self.range_m + self.range_spread_m[0] > 0,
               f"Mission.range_m + range_spread_m[0] = "
               f"{self.range_m + self.range_spread_m[0]}: the shortest range must be positive")
        check_range(self, "alt_init_m", lo_bound=0.0)
        check_range(self, "speed_init_mps", lo_bound=1e-3)
        check_range(self, "lon_init_deg")
        check_range(self, "lat_init_deg")
        check_range(self, "fpa_init_deg")
        check_range(self, "heading_err_init_deg")
        check_range(self, "target_lat_deg")
        check_range(self, "target_bearing_deg")
        for name in ("lat_init_deg", "target_lat_deg"):
            lo, hi = getattr(self, name)
            check(-89.0 <= lo and hi <= 89.0, f"Mission.{name} must lie within +-89 deg")
        check(self.target_speed_mps > 0, "Mission.target_speed_mps must be positive")
        check(isinstance(self.target_within_reach, bool),
               f"Mission.target_within_reach must be true or false, got "
               f"{self.target_within_reach!r}")
        check(not self.target_within_reach or self.target_by_bearing,
               "Mission.target_within_reach needs Mission.target_by_bearing: it redraws the "
               "bearing")
        check(self.vref_tau_m > 0, "Mission.vref_tau_m must be positive")
        check(0 < self.max_time_s < math.inf, "Mission.max_time_s must be positive and finite")
        check(isinstance(self.vref_profile, str), "Mission.vref_profile must be a path or ''")
        check(isinstance(self.vref_through_start, bool),
               f"Mission.vref_through_start must be true or false, got {self.vref_through_start!r}")
        check(self.vref_decay_s >= 0.0,
               f"Mission.vref_decay_s = {self.vref_decay_s}: must be 0 or positive")
        check(self.vref_decay_s == 0.0 or self.vref_through_start,
               "Mission.vref_decay_s needs Mission.vref_through_start: it is the time over "
               "which the scaled profile returns to the paper's")
        check(not (self.vref_through_start and self.vref_profile),
               "Mission.vref_through_start cannot be combined with Mission.vref_profile: the "
               "tabulated profile replaces Eq. 18a")


for _cls in (Earth, Vehicle, Actuator, Mission):
    _cls.__module__ = PUBLIC_MODULE
