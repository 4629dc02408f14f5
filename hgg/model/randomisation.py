"""Per-episode sampling: the mission and each domain randomisation, defined once.

An :class:`Episode` holds everything that is fixed for one flight. :func:`nominal_episode`
builds it from a scenario without any random draw (the centre of every range of Table 1);
each ``sample_*`` function then redraws one aspect from a NumPy generator. The Gymnasium
wrappers of :mod:`hgg.envs.wrappers` and the batched env both call these same functions, in the
order of :func:`randomisers`, so one seed gives one episode whichever env runs it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hgg.core.geometry import reference_heading, target_longitude
from hgg.core.routes import route_guidance, waypoint_arrays
from hgg.core.zones import NoFlyZone
from hgg.model.kernel import max_guidance_steps
from hgg.model.params import ParameterError, Scenario, observation_size

__all__ = [
    "Episode",
    "nominal_episode",
    "sample_initial_conditions",
    "sample_aero_density",
    "sample_mass_area",
    "sample_actuator_failure",
    "sample_actuator_noise",
    "sample_sensor_noise",
    "sample_divert",
    "sample_route",
    "sample_sensor_bias",
    "randomisers",
    "Randomiser",
]

D2R = math.pi / 180.0


@dataclass(frozen=True, eq=False)
class Episode:
    """Everything fixed for one flight (SI units, radians).

    Attributes:
        state0: initial (R, theta, phi, V, gamma, psi, alpha, sigma).
        target_lon, target_lat: target ground point [rad].
        divert_lon, divert_lat: target after the divert [rad].
        divert_time_s: flight time of the divert; ``inf`` for none [s].
        v_init: V_init of the reference speed profile, Eq. 18a: the initial speed, or with
            ``Mission.vref_through_start`` the value that puts V_ref(d0) at it [m/s].
        mass_kg, area_m2: vehicle mass [kg] and reference area [m^2] this episode.
        lift_scale, drag_scale, density_scale: model factors (1 + variation) [-].
        gain_bank, gain_aoa: actuator gains, (1 + failure bias) for a failed actuator, else 1.
        act_noise: (steps, 2) bank and AoA rate noise per guidance step [rad/s], or None.
        obs_noise: (steps, n_obs) sensor scale-factor error per guidance step [-], or None; each
            observation element is multiplied by (1 + obs_noise[k]) at guidance step k. A
            per-episode bias (:func:`sample_sensor_bias`) is folded in here too.
        waypoints: ((lon, lat), ...) [rad] of the route's waypoints in order; empty for the
            great circle of Eq. 15.
        zones: the no-fly zones of this flight.
    """

    state0: tuple[float, ...]
    target_lon: float
    target_lat: float
    divert_lon: float
    divert_lat: float
    divert_time_s: float
    v_init: float
    mass_kg: float
    area_m2: float
    lift_scale: float = 1.0
    drag_scale: float = 1.0
    density_scale: float = 1.0
    gain_bank: float = 1.0
    gain_aoa: float = 1.0
    act_noise: np.ndarray | None = None
    obs_noise: np.ndarray | None = None
    waypoints: tuple[tuple[float, float], ...] = ()
    zones: tuple[NoFlyZone, ...] = ()

    def replace(self, **kw: object) -> Episode:
        """A copy with fields replaced (names checked; no other validation).

        Called several times per reset, so it copies the instance dict directly rather than
        going through ``dataclasses.replace`` (about ten times slower).
        """
        unknown = kw.keys() - self.__dict__.keys()
        if unknown:
            raise TypeError(f"Episode has no field(s) {sorted(unknown)}")
        new = object.__new__(Episode)
        new.__dict__.update(self.__dict__)
        new.__dict__.update(kw)
        return new


def _mid(r: tuple[float, float]) -> float:
    return 0.5 * (r[0] + r[1])


def _place(
    s: Scenario, alt: float, speed: float, lon_deg: float, lat_deg: float, fpa_deg: float,
    herr_deg: float, tlat_deg: float, range_m: float, tlon: float | None = None,
) -> dict[str, object]:
    """Initial state and target for given initial conditions (Tables 1 and 2); ``tlon``
    [rad], if given, places the target there instead of solving for the range."""
    re = s.earth.radius_m
    lon, lat, tlat = lon_deg * D2R, lat_deg * D2R, tlat_deg * D2R
    if tlon is None:
        tlon = float(target_longitude(lon, lat, tlat, range_m, re))
    if not math.isfinite(tlon):
        raise ParameterError(
            f"no target at range {range_m:.0f} m from latitude {lat_deg:.3f} deg "
            f"lies at latitude {tlat_deg:.3f} deg; narrow Mission.lat_init_deg or "
            "Mission.target_lat_deg, or shorten Mission.range_m"
        )
    psi = float(reference_heading(lon, lat, tlon, tlat)) + herr_deg * D2R
    alpha = s.vehicle.aoa_hold_deg * D2R
    state0 = (re + alt, lon, lat, speed, fpa_deg * D2R, psi, alpha, 0.0)
    return dict(
        state0=state0, target_lon=tlon, target_lat=tlat, divert_lon=tlon, divert_lat=tlat,
        v_init=_profile_start(s, speed, range_m),
    )


def _profile_start(s: Scenario, speed: float, range_m: float) -> float:
    """V_init of Eq. 18a [m/s]: the initial speed, or with ``Mission.vref_through_start`` the
    value that puts V_ref at the initial speed at the initial range to go ``range_m``."""
    m = s.mission
    if not m.vref_through_start:
        return speed
    return m.target_speed_mps + (speed - m.target_speed_mps) / (
        1.0 - math.exp(-range_m / m.vref_tau_m))


def _by_bearing(s: Scenario, lon_deg: float, lat_deg: float, bearing_deg: float,
                range_m: float) -> tuple[float, float, float]:
    """Target (lat [deg], lon [rad]) at ``range_m`` along the great circle leaving the start at
    ``bearing_deg`` (clockwise from north), and the highest |latitude| on the way [deg]."""
    lat0, b = lat_deg * D2R, bearing_deg * D2R
    c = range_m / s.earth.radius_m
    arcs = np.linspace(0.0, c, 65)
    lats = np.arcsin(np.clip(np.sin(lat0) * np.cos(arcs) + np.cos(lat0) * np.sin(arcs) * math.cos(b),
                             -1.0, 1.0))
    tlat = float(lats[-1])
    tlon = lon_deg * D2R + math.atan2(math.sin(b) * math.sin(c) * math.cos(lat0),
                                      math.cos(c) - math.sin(lat0) * math.sin(tlat))
    return math.degrees(tlat), tlon, math.degrees(float(np.max(np.abs(lats))))


def _within_reach(s: Scenario, placed: dict[str, object], range_m: float) -> bool:
    """Whether ``range_m`` lies within the nominal glide's reach from the placed start on its
    heading (``Mission.target_within_reach``)."""
    from hgg.model.route_draw import reach_at_m  # it reaches nominal_episode for its table

    state0 = placed["state0"]
    assert isinstance(state0, tuple)
    return range_m <= reach_at_m(s, float(state0[2]), float(state0[5]))


POLE_LAT_MAX_DEG = 80.0
"""Highest latitude a great circle placed by bearing may reach before the target [deg]."""


def _with_route(rng: np.random.Generator | None, s: Scenario, ep: Episode) -> Episode:
    if not s.route.active:
        return ep
    from hgg.model.route_draw import episode_route  # it reaches nominal_episode for its bound

    lon, lat = ep.state0[1], ep.state0[2]
    wps, zones = episode_route(s, (lon, lat), (ep.target_lon, ep.target_lat), rng)
    if not wps:
        return ep.replace(waypoints=wps, zones=zones)
    # The flight starts along its route: the initial heading error of Table 1 is taken about
    # the route's reference heading instead of the great circle's.
    herr = ep.state0[5] - float(reference_heading(lon, lat, ep.target_lon, ep.target_lat))
    wlon, wlat = waypoint_arrays(wps)
    psi_ref, length = route_guidance(lon, lat, wlon, wlat, ep.target_lon, ep.target_lat,
                                     s.earth.radius_m)
    state0 = ep.state0[:5] + (float(psi_ref) + herr,) + ep.state0[6:]
    # the range to go is the route's length here, so the profile starts from it
    v_init = _profile_start(s, ep.state0[3], float(length))
    return ep.replace(waypoints=wps, zones=zones, state0=state0, v_init=v_init)


def nominal_episode(s: Scenario) -> Episode:
    """The episode at the centre of every mission range, nominal model, no noise.

    No random draw: the base env starts here and each randomiser then changes one aspect.
    Initial bank angle is 0 and the initial angle of attack is the hold value (40 deg). A
    route's fixed parts (waypoints, zones) are included; its drawn parts are not.
    """
    m = s.mission
    range_m = m.range_m + _mid(m.range_spread_m)
    tlat, tlon = _mid(m.target_lat_deg), None
    if m.target_by_bearing:
        tlat, tlon, _ = _by_bearing(s, _mid(m.lon_init_deg), _mid(m.lat_init_deg),
                                    _mid(m.target_bearing_deg), range_m)
    placed = _place(
        s, _mid(m.alt_init_m), _mid(m.speed_init_mps), _mid(m.lon_init_deg),
        _mid(m.lat_init_deg), _mid(m.fpa_init_deg), _mid(m.heading_err_init_deg),
        tlat, range_m, tlon,
    )
    ep = Episode(
        divert_time_s=math.inf, mass_kg=s.vehicle.mass_kg, area_m2=s.vehicle.area_m2,
        **placed,  # type: ignore[arg-type]
    )
    return _with_route(None, s, ep)


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1]))


def _pm(rng: np.random.Generator, v: float) -> float:
    """1 + U(-v, v), the multiplicative variation of Table 4."""
    return 1.0 + float(rng.uniform(-v, v))


def sample_initial_conditions(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """ICV: draw the initial state and target latitude uniformly from the mission ranges.

    Draw order: altitude, speed, longitude, latitude, flight-path angle, heading error,
    target latitude. The target longitude is then solved for the mission range and the
    heading set along the great circle plus the heading error.

    A target latitude more than the mission range (as an arc) away from the start latitude
    has no point at that range; the target latitude is therefore drawn from the part of its
    range within reach, ``[lat0 - c, lat0 + c]`` with c = range / R_E. For the paper's
    8000 km missions (c = 71.9 deg, latitudes within +-30 deg) that is the whole range; for
    "Short" (6500 km, c = 58.4 deg) it trims targets a start at 30 deg north cannot reach.

    With a range spread (``Mission.range_spread_m`` other than (0, 0)) the range is drawn
    first, ``range_m + U(spread)``; without one nothing is drawn for it, so the paper's
    scenarios keep their draws.
    """
    m = s.mission
    rng_m = m.range_m
    if m.range_spread_m[0] != m.range_spread_m[1]:
        rng_m += _u(rng, m.range_spread_m)
    elif m.range_spread_m[0] != 0.0:
        rng_m += m.range_spread_m[0]
    alt, speed = _u(rng, m.alt_init_m), _u(rng, m.speed_init_mps)
    lon, lat = _u(rng, m.lon_init_deg), _u(rng, m.lat_init_deg)
    fpa, herr = _u(rng, m.fpa_init_deg), _u(rng, m.heading_err_init_deg)
    if m.target_by_bearing:
        for _ in range(1000):
            tlat, tlon, top = _by_bearing(s, lon, lat, _u(rng, m.target_bearing_deg), rng_m)
            if top > POLE_LAT_MAX_DEG:
                continue
            placed = _place(s, alt, speed, lon, lat, fpa, herr, tlat, rng_m, tlon)
            if m.target_within_reach and not _within_reach(s, placed, rng_m):
                continue
            return ep.replace(**placed)
        raise ParameterError(
            f"no bearing in Mission.target_bearing_deg = {m.target_bearing_deg} keeps the great "
            f"circle from latitude {lat:.3f} deg within {POLE_LAT_MAX_DEG} deg of latitude"
            + (f" with the target ({rng_m:.0f} m) within the glide's reach"
               if m.target_within_reach else "")
        )
    reach = math.degrees(rng_m / s.earth.radius_m) - 1e-6
    lo = max(m.target_lat_deg[0], lat - reach)
    hi = min(m.target_lat_deg[1], lat + reach)
    if lo > hi:
        raise ParameterError(
            f"no target latitude in Mission.target_lat_deg = {m.target_lat_deg} lies within "
            f"{rng_m:.0f} m of the start latitude {lat:.3f} deg"
        )
    tlat = _u(rng, (lo, hi))
    return ep.replace(**_place(s, alt, speed, lon, lat, fpa, herr, tlat, rng_m))


def sample_aero_density(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Table 4: lift, drag and density factors 1 + U(-v, v), drawn in that order."""
    r = s.randomisation
    return ep.replace(
        lift_scale=_pm(rng, r.lift_var),
        drag_scale=_pm(rng, r.drag_var),
        density_scale=_pm(rng, r.density_var),
    )


def sample_mass_area(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """MV/SV: mass and reference area factors 1 + U(-v, v), drawn in that order."""
    r = s.randomisation
    return ep.replace(
        mass_kg=s.vehicle.mass_kg * _pm(rng, r.mass_var),
        area_m2=s.vehicle.area_m2 * _pm(rng, r.area_var),
    )


def sample_actuator_failure(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Eq. 4 failure: per actuator (bank, then AoA) a failure flag and a bias, per episode.

    Each actuator draws U(0, 1) < p_fail and a bias b ~ U(eps_ctrl); a failed actuator
    delivers (1 + b) times its command for the whole episode.
    """
    a = s.actuator
    gains = []
    for _ in range(2):
        failed = float(rng.uniform()) < a.fail_prob
        bias = float(rng.uniform(a.fail_bias[0], a.fail_bias[1]))
        gains.append(1.0 + bias if failed else 1.0)
    return ep.replace(gain_bank=gains[0], gain_aoa=gains[1])


def sample_actuator_noise(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Eq. 4 noise: N(0, sigma_ctrl) on each commanded rate, a fresh draw every guidance step.

    The whole episode's sequence is drawn at reset (one vectorised call), shape (steps, 2).
    """
    sd = s.actuator.noise_sd_deg_s * D2R
    return ep.replace(act_noise=rng.normal(0.0, sd, size=(max_guidance_steps(s), 2)))


def sample_sensor_noise(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Sec. II.C sensor scale factor: o_hat = o (1 + U(-eps, eps, n_obs)), fresh every step
    (n_obs = 9, or 12 with rotation inputs: :func:`hgg.model.params.observation_size`)."""
    e = s.randomisation.obs_noise
    return ep.replace(obs_noise=rng.uniform(-e, e, size=(max_guidance_steps(s),
                                                         observation_size(s))))


def sample_route(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """The route for this episode's start and target (:func:`hgg.model.route_draw.episode_route`):
    fixed waypoints, or drawn lateral waypoints, or the planner's around fixed and drawn
    zones. Applied after the initial conditions, whose start and target it routes."""
    return _with_route(rng, s, ep)


def sample_divert(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Table 6 divert: at ``divert_time_s`` the target moves by U(-D, D) deg in lon, then lat."""
    r = s.randomisation
    dlon = float(rng.uniform(-r.divert_deg, r.divert_deg)) * D2R
    dlat = float(rng.uniform(-r.divert_deg, r.divert_deg)) * D2R
    return ep.replace(
        divert_lon=ep.target_lon + dlon,
        divert_lat=ep.target_lat + dlat,
        divert_time_s=r.divert_time_s,
    )


def sample_sensor_bias(rng: np.random.Generator, s: Scenario, ep: Episode) -> Episode:
    """Per-episode sensor scale-factor bias: o_hat = o (1 + b), b ~ U(-b_max, b_max, n_obs) drawn
    once, held for the whole flight.

    The bias is folded into the per-step factors the kernel already applies, as
    (1 + b)(1 + e_k) - 1, so the kernel needs no new input and flights without a bias are
    untouched. It is applied last in :func:`randomisers` so that enabling it leaves every
    other draw of an episode as it was.
    """
    b_max = s.randomisation.obs_bias
    n_obs = observation_size(s)
    bias = rng.uniform(-b_max, b_max, size=n_obs)
    steps = max_guidance_steps(s)
    noise = np.zeros((steps, n_obs)) if ep.obs_noise is None else ep.obs_noise
    return ep.replace(obs_noise=(1.0 + bias) * (1.0 + noise) - 1.0)


Randomiser = Callable[[np.random.Generator, Scenario, Episode], Episode]


def randomisers(s: Scenario) -> list[Randomiser]:
    """The randomisers a scenario switches on, in the canonical order both envs apply them."""
    m, r, a = s.mission, s.randomisation, s.actuator
    out: list[Randomiser] = []
    ranges = (
        m.alt_init_m, m.speed_init_mps, m.lon_init_deg, m.lat_init_deg, m.fpa_init_deg,
        m.heading_err_init_deg, m.target_lat_deg, m.range_spread_m,
    ) + ((m.target_bearing_deg,) if m.target_by_bearing else ())
    if any(lo != hi for lo, hi in ranges):
        out.append(sample_initial_conditions)
    if r.lift_var > 0 or r.drag_var > 0 or r.density_var > 0:
        out.append(sample_aero_density)
    if r.mass_var > 0 or r.area_var > 0:
        out.append(sample_mass_area)
    if a.fail_prob > 0:
        out.append(sample_actuator_failure)
    if a.noise_sd_deg_s > 0:
        out.append(sample_actuator_noise)
    if r.obs_noise > 0:
        out.append(sample_sensor_noise)
    if r.divert_deg > 0:
        out.append(sample_divert)
    if r.obs_bias > 0:  # last: a new randomiser must not move the draws of the others
        out.append(sample_sensor_bias)
    # A route is drawn again when its drawn parts need the generator or the start and target
    # move; a fixed route between fixed ends is the nominal episode's, planned once.
    if s.route.active and (sample_initial_conditions in out or s.route.lateral
                           or s.route.zone_count):
        out.append(sample_route)  # after the others, for the same reason
    return out


def sample_episode(rng: np.random.Generator, s: Scenario) -> Episode:
    """Nominal episode, then every active randomiser in canonical order."""
    ep = nominal_episode(s)
    for f in randomisers(s):
        ep = f(rng, s, ep)
    return ep
