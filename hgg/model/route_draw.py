"""Each episode's route: waypoints and no-fly zones from a scenario's :class:`~hgg.model.params.Route`.

:func:`episode_route` turns the route section into an episode's waypoints and zones, for the
episode's own start and target, and checks the result before any flight: the spline must be
well defined (:func:`hgg.core.routes.check_route`), no zone may cover the start or the target
(:func:`hgg.core.zones.check_zones`), and the route may not be longer than the glider can fly
(:func:`glide_bound_m`). Drawn parts come from the env's generator, in a fixed order; fixed
parts need none.

**Lateral waypoints.** A drawn waypoint at fraction f along the great circle from start to
target lies at the great-circle point there, moved straight across the track (along the great
circle perpendicular to it) by the offset, a fraction of the initial range: the construction
of the paper's Sec. IV.A, "lateral diverts on the order of 25 % of the initial distance".

**Zones.** Drawn zone centres are placed the same way, at fractions drawn within
:attr:`~hgg.model.params.Route.zone_at` and offsets within ``zone_offset_m``. Whenever an
episode has zones, fixed or drawn, its waypoints are the planner's
(:func:`hgg.core.zones.plan_route`), which routes the spline around them by
``planner_margin_m``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from hgg.core.aerodynamics import coefficients
from hgg.core.geometry import haversine, unit_vector
from hgg.core.routes import RouteError, check_route, route_guidance, waypoint_arrays
from hgg.core.zones import NoFlyZone, check_zones, plan_route
from hgg.model import kernel as kn
from hgg.model.params import Scenario

__all__ = ["REACH_TABLE_LAT_DEG", "REACH_TABLE_PSI_DEG", "episode_route", "glide_bound_m",
           "glide_reach_m", "offset_point", "reach_at_m", "reach_table_m"]


def offset_point(lon0: float, lat0: float, tlon: float, tlat: float, frac: float,
                 offset_m: float, radius: float) -> tuple[float, float]:
    """The point a fraction ``frac`` along the great circle from start to target, moved
    ``offset_m`` [m] across it (positive: left of the direction of travel) [rad]."""
    s = np.array(unit_vector(lon0, lat0))
    t = np.array(unit_vector(tlon, tlat))
    left = np.cross(s, t)
    left /= np.linalg.norm(left)
    arc = math.atan2(float(np.linalg.norm(np.cross(s, t))), float(np.dot(s, t)))
    fwd = np.cross(left, s)  # the track's direction at the start
    g = math.cos(frac * arc) * s + math.sin(frac * arc) * fwd
    d = offset_m / radius
    p = math.cos(d) * g + math.sin(d) * left
    return float(math.atan2(p[1], p[0])), float(math.atan2(p[2], math.hypot(p[0], p[1])))


@functools.lru_cache(maxsize=64)
def glide_bound_m(s: Scenario) -> float:
    """Longest ground track the nominal glider flies from the nominal altitude, speed and
    flight-path angle [m], on the most favourable heading.

    :func:`glide_reach_m` due east from the equator (where the Earth's rotation helps most). A
    route longer than this is out of the glider's reach from any start; a shorter one may
    still be too long on a less favourable heading (the guidance then fails in flight, and the
    results say so).
    """
    return _nominal_reach_m(s, 0.0, 0.0)


def _nominal_reach_m(s: Scenario, lat_rad: float, psi_rad: float) -> float:
    """:func:`glide_reach_m` of the scenario's nominal start (its route left out), moved to
    latitude ``lat_rad`` and heading ``psi_rad`` [m]."""
    from hgg.model.randomisation import nominal_episode  # the episode module imports this one

    ep = nominal_episode(s.replace(waypoints_deg=(), zones_deg=(), lateral_at=(), zone_count=0))
    x0 = list(ep.state0)
    x0[kn.S_PHI], x0[kn.S_PSI] = lat_rad, psi_rad
    return glide_reach_m(s, x0, ep.mass_kg, ep.area_m2)


def glide_reach_m(s: Scenario, state0: Sequence[float], mass_kg: float, area_m2: float) -> float:
    """Ground track the nominal glider flies from ``state0`` wings level [m].

    The angle of attack is held as the vehicle requires during the thermal phase and at the
    maximum lift-to-drag ratio after it; the ground distance is summed until the target
    speed, the ground or the mission's time limit. It is the usual estimate of the glide's
    maximum range on the start's own heading (Earth rotation included): a target much
    farther than this along that heading is out of reach.

    Args:
        s: the scenario (its vehicle, Earth and mission; the nominal model).
        state0: the start (R, theta, phi, V, gamma, psi, alpha, sigma) [m, rad, m/s].
        mass_kg, area_m2: vehicle mass [kg] and reference area [m^2].
    """
    c = kn.scenario_constants(s)
    p = np.zeros(kn.NP)
    p[kn.P_MASS], p[kn.P_AREA] = mass_kg, area_m2
    p[kn.P_CL_SCALE] = p[kn.P_CD_SCALE] = p[kn.P_RHO_SCALE] = 1.0
    v = s.vehicle
    aoa = np.radians(np.linspace(v.aoa_limits_deg[0], v.aoa_limits_deg[1], 4001))
    cl, cd = coefficients(aoa, *v.lift_coeffs, *v.drag_coeffs)  # Eqs. 6-7
    best = float(aoa[int(np.argmax(cl / cd))])
    x = np.zeros(kn.NX)
    x[:8] = state0
    re, dt, t, dist = s.earth.radius_m, 5.0, 0.0, 0.0
    while (x[kn.S_V] > s.mission.target_speed_mps and x[kn.S_R] > re
           and t < s.mission.max_time_s):
        if x[kn.S_V] < v.aoa_hold_speed_mps:
            x[kn.S_ALPHA] = best
        xn = kn.propagate(x, p, c, 1.0, int(dt))
        dist += float(haversine(x[kn.S_THETA], x[kn.S_PHI], xn[kn.S_THETA], xn[kn.S_PHI], re))
        x, t = xn, t + dt
    return dist


REACH_TABLE_LAT_DEG = np.arange(-80.0, 80.5, 10.0)
"""Start latitudes of :func:`reach_table_m` [deg]."""
REACH_TABLE_PSI_DEG = np.arange(0.0, 360.0, 30.0)
"""Start headings of :func:`reach_table_m`, the kernel's psi (0 east, 90 north) [deg]."""


@functools.lru_cache(maxsize=8)
def reach_table_m(s: Scenario) -> np.ndarray:
    """:func:`glide_reach_m` of the nominal start on a grid of start latitude and heading [m].

    Rows :data:`REACH_TABLE_LAT_DEG`, columns :data:`REACH_TABLE_PSI_DEG`; the start longitude
    does not matter (the Earth is a rotating sphere). About 200 nominal glides, built once per
    scenario and process (a few seconds).
    """
    return np.array([[_nominal_reach_m(s, math.radians(lat), math.radians(psi))
                      for psi in REACH_TABLE_PSI_DEG] for lat in REACH_TABLE_LAT_DEG])


def reach_at_m(s: Scenario, lat_rad: float, psi_rad: float) -> float:
    """The nominal glider's wings-level reach from latitude ``lat_rad`` on heading ``psi_rad``
    [m]: :func:`reach_table_m` interpolated bilinearly, periodic in heading."""
    table = reach_table_m(s)
    lat = min(max(math.degrees(lat_rad), REACH_TABLE_LAT_DEG[0]), REACH_TABLE_LAT_DEG[-1])
    fi = (lat - REACH_TABLE_LAT_DEG[0]) / (REACH_TABLE_LAT_DEG[1] - REACH_TABLE_LAT_DEG[0])
    i = min(int(fi), len(REACH_TABLE_LAT_DEG) - 2)
    step = REACH_TABLE_PSI_DEG[1] - REACH_TABLE_PSI_DEG[0]
    fj = (math.degrees(psi_rad) % 360.0) / step
    j = int(fj) % len(REACH_TABLE_PSI_DEG)
    j1 = (j + 1) % len(REACH_TABLE_PSI_DEG)
    a, b = fi - i, fj - int(fj)
    return float((1 - a) * ((1 - b) * table[i, j] + b * table[i, j1])
                 + a * ((1 - b) * table[i + 1, j] + b * table[i + 1, j1]))


def _lateral(rng: np.random.Generator, s: Scenario, start: tuple[float, float],
             target: tuple[float, float], range_m: float) -> list[tuple[float, float]]:
    """Drawn lateral waypoints. Draw order: sides, then per waypoint its offset and, with a
    drop probability, whether it is kept."""
    r = s.route
    n = len(r.lateral_at)
    if r.lateral_sides == "independent":
        sides = [1.0 if rng.uniform() < 0.5 else -1.0 for _ in range(n)]
    else:
        first = 1.0 if rng.uniform() < 0.5 else -1.0
        alt = r.lateral_sides == "alternate"
        sides = [first * (-1.0) ** k if alt else first for k in range(n)]
    out = []
    for frac, side in zip(r.lateral_at, sides, strict=True):
        offset = float(rng.uniform(r.lateral_offset[0], r.lateral_offset[1])) * range_m
        keep = r.drop_prob == 0.0 or rng.uniform() >= r.drop_prob
        if keep:
            out.append(offset_point(*start, *target, frac, side * offset, s.earth.radius_m))
    return out


ZONE_SPACING = 1.5
"""Drawn zones are redrawn until consecutive centres lie at least this many times the sum of
their grown radii (radius + planner margin) apart along the track: the planner's detours
(:func:`hgg.core.zones.plan_route`, tangent waypoints about 1.0 grown radius either side of a
centre) then do not overlap."""


def _drawn_zones(rng: np.random.Generator, s: Scenario, start: tuple[float, float],
                 target: tuple[float, float], range_m: float) -> list[NoFlyZone]:
    """Drawn zones. Draw order per zone: fraction along, radius, offset, side and, with a drop
    probability, whether it is kept; the whole set is redrawn while two detours would overlap
    (:data:`ZONE_SPACING`)."""
    r = s.route
    lo, hi = r.zone_at
    width = (hi - lo) / max(r.zone_count, 1)
    for _ in range(100):
        drawn = []
        for k in range(r.zone_count):
            frac = float(rng.uniform(lo + k * width, lo + (k + 1) * width))
            radius = float(rng.uniform(*r.zone_radius_m))
            offset = float(rng.uniform(*r.zone_offset_m))
            side = 1.0 if rng.uniform() < 0.5 else -1.0
            if r.drop_prob == 0.0 or rng.uniform() >= r.drop_prob:
                drawn.append((frac, radius, side * offset))
        grown = [rad + r.planner_margin_m for _, rad, _ in drawn]
        if all((b[0] - a[0]) * range_m >= ZONE_SPACING * (ga + gb) for a, b, ga, gb in
               zip(drawn, drawn[1:], grown, grown[1:], strict=False)):
            return [NoFlyZone(*offset_point(*start, *target, f, off, s.earth.radius_m), rad)
                    for f, rad, off in drawn]
    raise RouteError(f"Route: 100 draws of {r.zone_count} zones in Route.zone_at = {r.zone_at} "
                     "all overlapped; widen the window or shrink the zones")


def episode_route(s: Scenario, start: tuple[float, float], target: tuple[float, float],
                  rng: np.random.Generator | None) -> tuple[tuple[tuple[float, float], ...],
                                                            tuple[NoFlyZone, ...]]:
    """An episode's waypoints ((lon, lat), ... [rad]) and zones, checked.

    Args:
        s: the scenario.
        start, target: (lon, lat) of the start and the target [rad].
        rng: the env's generator for the drawn parts; None for the fixed parts only (the
            nominal episode).

    Raises:
        RouteError: a route that cannot be flown: a bad waypoint or zone, a zone over the
            start or the target, no way round the zones, or a route longer than
            :func:`glide_bound_m`.
    """
    r, re = s.route, s.earth.radius_m
    d2r = math.pi / 180.0
    wps = [(r.waypoints_deg[k] * d2r, r.waypoints_deg[k + 1] * d2r)
           for k in range(0, len(r.waypoints_deg), 2)]
    zones = [NoFlyZone(r.zones_deg[k] * d2r, r.zones_deg[k + 1] * d2r, r.zones_deg[k + 2] * 1e3)
             for k in range(0, len(r.zones_deg), 3)]
    if rng is not None and (r.lateral or r.zone_count):
        kind = 1 if r.lateral else 2
        if sum(r.kind_weights) > 0.0:
            w = np.asarray(r.kind_weights, dtype=float)
            kind = int(rng.choice(3, p=w / w.sum()))
        range_m = float(haversine(*start, *target, re))
        if kind == 1 and r.lateral:
            wps = _lateral(rng, s, start, target, range_m)
        elif kind == 2 and r.zone_count:
            zones += _drawn_zones(rng, s, start, target, range_m)
    if zones:
        check_zones(*start, *target, zones, re)
        wlon, wlat = plan_route(*start, *target, zones, re, margin=r.planner_margin_m)
        wps = list(zip(wlon.tolist(), wlat.tolist(), strict=True))
    if len(wps) > kn.MAX_WP or len(zones) > kn.MAX_ZONES:
        raise RouteError(f"route: {len(wps)} waypoints and {len(zones)} zones; at most "
                         f"{kn.MAX_WP} and {kn.MAX_ZONES} fit an episode")
    wlon_a, wlat_a = waypoint_arrays(wps)
    check_route(*start, wlon_a, wlat_a, *target)
    if wps:
        length = float(route_guidance(*start, wlon_a, wlat_a, *target, re)[1])
        bound = glide_bound_m(s)
        if length > bound:
            raise RouteError(f"route: {length / 1e3:.0f} km long, more than the "
                             f"{bound / 1e3:.0f} km the glider can fly (hgg.model.route_draw.glide_bound_m)")
    return tuple(wps), tuple(zones)
