"""Circular no-fly zones on the sphere: clearance, entry, and a planner that routes around them.

A zone is a centre (longitude, latitude) [rad] and a radius [m] on the sphere of radius
``radius`` [m]. A point's signed clearance is its great-circle distance from the centre minus
the zone's radius: negative inside.

**The planner** (:func:`plan_route`) starts from the great circle from start to target. Each
zone whose circle, grown by ``margin``, comes nearer the great circle than its grown radius
rho is *blocking*, and is passed on the shorter side: the side of the great circle away from
its centre (the detour is rho - |x| rather than rho + |x|, x the centre's cross-track offset;
a centre exactly on the great circle is passed on the left). Two *tangent waypoints* are
placed for it: from the grown circle's point farthest to that side, P (distance rho from the
centre, straight across the route), the great circle tangent to the grown circle at P is
followed rho tan(beta) back and forward; those two points are the waypoints. With
beta = 45 deg they lie about 1.41 rho from the centre (on the sphere, cos d = cos(rho)
cos(rho tan beta)), 45 deg either side of the perpendicular as seen from the centre. The polygon start - W- - W+ -
target then lies outside the grown circle, and the segment W- W+ touches it at P; the spline
through the waypoints bulges outward between them, so it clears the zone by about the margin.
The planner checks this on a densely sampled spline and, where a zone is cleared by less
than ``margin - tol``, moves that zone's waypoints outward (P at 1.2 times the distance) and
tries again; a zone the detour of another runs into is given waypoints of its own the same way.

**The margin** defaults to 50 km: well above the cross-track error a route-following guidance
keeps on a smooth spline, and above the change of the spline between refits from the
vehicle's moving position, while small beside zones of a few hundred km.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hgg.core._jit import jit
from hgg.core.geometry import haversine, unit_vector
from hgg.core.routes import RouteError, arc_between, check_route, sample_route

DEFAULT_MARGIN = 50.0e3  # [m]
DEFAULT_BETA = np.pi / 4.0  # half-angle of the tangent waypoints about the perpendicular [rad]


@dataclass(frozen=True)
class NoFlyZone:
    """A circular keep-out region: centre ``lon``, ``lat`` [rad] and ``radius`` [m]."""

    lon: float
    lat: float
    radius: float


@jit
def clearance(lon, lat, clon, clat, zone_radius, radius):  # type: ignore[no-untyped-def]
    """Signed clearance of a ground point from a zone [m]: distance to its centre minus its radius."""
    return haversine(lon, lat, clon, clat, radius) - zone_radius


@jit
def inside(lon, lat, clon, clat, zone_radius, radius):  # type: ignore[no-untyped-def]
    """True where the ground point lies strictly inside the zone."""
    return clearance(lon, lat, clon, clat, zone_radius, radius) < 0.0


@jit
def arc_to_segment(px, py, pz, ax, ay, az, bx, by, bz):  # type: ignore[no-untyped-def]
    """Angle from unit vector p to the shorter great-circle arc from a to b [rad]."""
    nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    da = arc_between(px, py, pz, ax, ay, az)
    db = arc_between(px, py, pz, bx, by, bz)
    if norm < 1e-15:
        return min(da, db)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    off = px * nx + py * ny + pz * nz
    fx, fy, fz = px - off * nx, py - off * ny, pz - off * nz  # foot on the arc's great circle
    # The foot lies between a and b when a x f and f x b both point along n.
    s1 = (ay * fz - az * fy) * nx + (az * fx - ax * fz) * ny + (ax * fy - ay * fx) * nz
    s2 = (fy * bz - fz * by) * nx + (fz * bx - fx * bz) * ny + (fx * by - fy * bx) * nz
    if s1 >= 0.0 and s2 >= 0.0:
        return np.arctan2(abs(off), np.sqrt(fx * fx + fy * fy + fz * fz))
    return min(da, db)


@jit
def track_clearance(lon, lat, clon, clat, zone_radius, radius):  # type: ignore[no-untyped-def]
    """Minimum clearance of a sampled track from each zone [m].

    Consecutive samples are joined by great-circle arcs, and the distance to each arc is exact,
    so a zone passed between two samples is not missed.

    Args:
        lon, lat: track samples [rad], 1-D arrays of at least one point.
        clon, clat, zone_radius: zone centres [rad] and radii [m], 1-D arrays.
        radius: sphere radius [m].

    Returns:
        (Z,) array: each zone's minimum clearance over the track (negative: it was entered).
    """
    nz = clon.shape[0]
    out = np.empty(nz)
    for k in range(nz):
        cx, cy, cz = unit_vector(clon[k], clat[k])
        ax, ay, az = unit_vector(lon[0], lat[0])
        best = arc_between(cx, cy, cz, ax, ay, az)
        for i in range(1, lon.shape[0]):
            bx, by, bz = unit_vector(lon[i], lat[i])
            best = min(best, arc_to_segment(cx, cy, cz, ax, ay, az, bx, by, bz))
            ax, ay, az = bx, by, bz
        out[k] = radius * best - zone_radius[k]
    return out


def zone_arrays(zones: Sequence[NoFlyZone]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre longitudes, latitudes [rad] and radii [m] of ``zones`` as float arrays."""
    return (np.array([z.lon for z in zones], dtype=float), np.array([z.lat for z in zones], dtype=float),
            np.array([z.radius for z in zones], dtype=float))


def check_zones(lon0: float, lat0: float, tlon: float, tlat: float, zones: Sequence[NoFlyZone],
                radius: float) -> None:
    """Refuse zones with a bad radius or centre, or that cover the start or the target.

    Raises:
        RouteError: naming the zone and what is wrong.
    """
    for i, z in enumerate(zones):
        if not (np.isfinite(z.lon) and np.isfinite(z.lat) and abs(z.lat) <= 0.5 * np.pi):
            raise RouteError(f"no-fly zone {i}: bad centre (lon {z.lon!r}, lat {z.lat!r} rad)")
        if not np.isfinite(z.radius) or z.radius <= 0.0:
            raise RouteError(f"no-fly zone {i}: radius must be positive, got {z.radius!r} m")
        if z.radius >= 0.5 * np.pi * radius:
            raise RouteError(f"no-fly zone {i}: radius {z.radius:.6g} m covers a hemisphere")
        for name, lo, la in (("start", lon0, lat0), ("target", tlon, tlat)):
            c = float(clearance(lo, la, z.lon, z.lat, z.radius, radius))
            if c <= 0.0:
                raise RouteError(f"no-fly zone {i} covers the {name} ({-c / 1e3:.1f} km inside it)")


def _tangent_waypoints(s: np.ndarray, t: np.ndarray, c: np.ndarray, rho: float, side: float,
                       beta: float) -> tuple[np.ndarray, np.ndarray]:
    """The two tangent waypoints (unit vectors) of a zone centred at c, grown radius rho [rad]."""
    nrm = np.cross(s, t)
    nrm /= np.linalg.norm(nrm)  # left of the route
    d_c = side * (nrm - np.dot(nrm, c) * c)
    d_c /= np.linalg.norm(d_c)  # at c, straight across the route, to the detour side
    p = np.cos(rho) * c + np.sin(rho) * d_c
    radial = -np.sin(rho) * c + np.cos(rho) * d_c  # at p, away from c
    tang = np.cross(p, radial)
    foot = c - np.dot(c, nrm) * nrm
    if np.dot(tang, np.cross(nrm, foot)) < 0.0:  # point it along the route
        tang = -tang
    length = rho * np.tan(beta)
    return np.cos(length) * p - np.sin(length) * tang, np.cos(length) * p + np.sin(length) * tang


def _lonlat(u: np.ndarray) -> tuple[float, float]:
    return float(np.arctan2(u[1], u[0])), float(np.arctan2(u[2], np.hypot(u[0], u[1])))


def plan_route(lon0: float, lat0: float, tlon: float, tlat: float, zones: Sequence[NoFlyZone],
               radius: float, margin: float = DEFAULT_MARGIN, beta: float = DEFAULT_BETA,
               tol: float = 100.0, max_rounds: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints that take the route spline around the zones by at least ``margin``.

    Args:
        lon0, lat0, tlon, tlat: start and target [rad].
        zones: the no-fly zones (checked by :func:`check_zones`).
        radius: sphere radius [m].
        margin: clearance to keep from every zone [m].
        beta: half-angle of the tangent waypoints about the perpendicular [rad], in (0, pi/2).
        tol: shortfall of the sampled clearance accepted [m].
        max_rounds: rounds of moving waypoints out before giving up.

    Returns:
        (wlon, wlat) [rad] in order along the route; empty when no zone blocks the great circle.

    Raises:
        RouteError: bad zones, or no route found (zones too close together for this planner).
    """
    if not (np.isfinite(margin) and margin >= 0.0):
        raise RouteError(f"planner margin must be >= 0, got {margin!r} m")
    if not 0.0 < beta < 0.5 * np.pi:
        raise RouteError(f"planner beta must be in (0, pi/2) rad, got {beta!r}")
    check_zones(lon0, lat0, tlon, tlat, zones, radius)
    clon, clat, zr = zone_arrays(zones)
    s, t = np.array(unit_vector(lon0, lat0)), np.array(unit_vector(tlon, tlat))
    nrm = np.cross(s, t)
    nrm /= np.linalg.norm(nrm)
    scale = np.zeros(len(zones))  # 0: no waypoints for the zone; else its grown radius factor
    track_lon, track_lat = np.array([lon0, tlon]), np.array([lat0, tlat])
    wlon = wlat = np.empty(0)
    for rnd in range(max_rounds + 1):
        short = track_clearance(track_lon, track_lat, clon, clat, zr, radius) < margin - tol
        if not short.any():
            return wlon, wlat
        if rnd == max_rounds:
            break
        scale[short] = np.where(scale[short] == 0.0, 1.0, 1.2 * scale[short])
        pts: list[np.ndarray] = []
        for k in np.flatnonzero(scale):
            c = np.array(unit_vector(clon[k], clat[k]))
            side = -1.0 if np.dot(c, nrm) > 0.0 else 1.0
            rho = scale[k] * (zr[k] + margin) / radius
            pts.extend(_tangent_waypoints(s, t, c, rho, side, beta))
        order = np.argsort([np.arctan2(np.dot(np.cross(nrm, s), p), np.dot(s, p)) for p in pts])
        wlon = np.array([_lonlat(pts[i])[0] for i in order])
        wlat = np.array([_lonlat(pts[i])[1] for i in order])
        try:
            check_route(lon0, lat0, wlon, wlat, tlon, tlat)
        except RouteError as exc:
            raise RouteError(f"no route around the no-fly zones: the planner's waypoints fail ({exc})") from exc
        track_lon, track_lat = sample_route(lon0, lat0, wlon, wlat, tlon, tlat, 256)
    raise RouteError(f"no route around the no-fly zones clears them by {margin:.6g} m "
                     f"after {max_rounds} rounds")
