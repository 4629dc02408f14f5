"""Curved routes on the sphere: the cubic-spline guidance of the paper's Sec. IV.A.

A route is the vehicle's ground point, the waypoints not yet passed, and the target. At each
guidance step a cubic spline is fitted through these knots; the reference heading psi_ref is
the direction of its tangent at the vehicle, and the range to go is its length.

**How the spline is made on the sphere.** Each knot becomes its Earth-centred unit vector, and
each of the three Cartesian components is interpolated by a cubic spline in one parameter, the
cumulative great-circle arc between knots [rad]. A point of the curve is the spline's vector
renormalised onto the unit sphere. We chose this over a tangent-plane projection because:

- it has no preferred centre: the curve depends only on the knots (it turns with the Earth
  under any rotation), whereas a gnomonic or azimuthal projection makes the curve's shape
  depend on where the plane touches, and distorts badly at the 60-85 deg arcs of Table 1;
- it is singular only where the interpolated vector passes through the Earth's centre, i.e.
  for consecutive knots (nearly) antipodal: :func:`check_route` refuses legs over 170 deg;
- with no waypoints the two-knot spline is the straight chord from vehicle to target, whose
  renormalisation *is* the great-circle arc, so psi_ref and the range to go reduce exactly to
  Eq. 15's heading and the great-circle distance (tested to 1e-9 rad).

**End conditions: natural** (zero second derivative at the vehicle and at the target). Among
C2 interpolants it minimises the bending integral, and its ends behave like great circles:
at the vehicle end the heading does not extrapolate the curvature of the next leg, which
matters because the first leg shrinks to nothing each time the vehicle nears a waypoint
(a not-a-knot end would copy that leg's curvature onto the vehicle). With two knots both
conditions give the same straight chord.

**When a waypoint is passed.** Each waypoint gets a fixed *gate* when the route is made: the
unit tangent g of the full route's spline (start, all waypoints, target) at the waypoint. The
great circle through the waypoint perpendicular to the route there is the plane g . n = 0, and
the next waypoint counts as passed once the vehicle's unit vector n has g . n >= 0, i.e. once
its along-track coordinate passes the waypoint's. Waypoints are passed in order, one gate at a
time. A capture radius was rejected: a vehicle that misses a waypoint by more than the radius
would turn back to chase it, whereas a gate is always crossed by a vehicle flying the route,
and never makes it turn round.

Functions are numba-compiled (:func:`hgg.core._jit.jit`) over small float arrays, so that the
compiled kernel can refit the spline at every 5 s guidance step; they also run on NumPy input.
Angles in radians, distances in metres (``radius`` is the sphere's), unit-sphere arcs in rad.
Waypoint longitudes and latitudes are 1-D arrays, possibly empty.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hgg.core._jit import jit
from hgg.core.geometry import east_north, unit_vector

# Gauss-Legendre nodes and weights on [0, 1] for the arc length, applied to pieces of at most
# GL_PIECE of parameter. The speed of a long chord peaks where it passes near the centre; with
# 16 nodes per 30 deg the length of a great-circle chord is exact to 1e-10 up to MAX_LEG_ARC.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
GL_NODES = 0.5 * (_GL_X + 1.0)
GL_WEIGHTS = 0.5 * _GL_W
GL_PIECE = np.pi / 6.0
MAX_LEG_ARC = 170.0 * np.pi / 180.0  # longest leg between consecutive knots [rad]

# Knots closer than this on the unit sphere [rad] (about 6 mm on the Earth) are merged: the
# vehicle on top of a waypoint it has not yet passed would otherwise give a zero-length leg.
MIN_KNOT_ARC = 1e-9


class RouteError(ValueError):
    """A route, a waypoint or a no-fly zone is invalid; the message names what is wrong."""


@jit
def arc_between(ax, ay, az, bx, by, bz):  # type: ignore[no-untyped-def]
    """Angle between two unit vectors [rad], accurate at every separation (atan2 form)."""
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz)


@jit
def route_knots(lon, lat, wlon, wlat, tlon, tlat):  # type: ignore[no-untyped-def]
    """Unit vectors (K, 3) and arc parameters (K,) of vehicle, waypoints and target.

    A waypoint within :data:`MIN_KNOT_ARC` of the previous knot is skipped (and so is the
    target if a waypoint lies on it), so the parameter is strictly increasing.
    """
    nw = wlon.shape[0]
    pts = np.empty((nw + 2, 3))
    s = np.empty(nw + 2)
    pts[0, 0], pts[0, 1], pts[0, 2] = unit_vector(lon, lat)
    s[0] = 0.0
    k = 1
    for i in range(nw + 1):
        if i < nw:
            x, y, z = unit_vector(wlon[i], wlat[i])
        else:
            x, y, z = unit_vector(tlon, tlat)
        d = arc_between(pts[k - 1, 0], pts[k - 1, 1], pts[k - 1, 2], x, y, z)
        if d < MIN_KNOT_ARC:
            if i == nw:  # the target sits on the last waypoint: end the route there
                pts[k - 1, 0], pts[k - 1, 1], pts[k - 1, 2] = x, y, z
            continue
        pts[k, 0], pts[k, 1], pts[k, 2] = x, y, z
        s[k] = s[k - 1] + d
        k += 1
    return pts[:k], s[:k]


@jit
def natural_moments(s, pts):  # type: ignore[no-untyped-def]
    """Second derivatives (K, 3) of the natural cubic spline through ``pts`` at ``s``.

    Solves the tridiagonal system h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] =
    6 (slope[i] - slope[i-1]) for the interior knots (Thomas algorithm; the matrix is
    diagonally dominant for any spacing), with M = 0 at both ends.
    """
    k = s.shape[0]
    m = np.zeros((k, 3))
    if k < 3:
        return m
    n = k - 2
    diag = np.empty(n)
    rhs = np.empty((n, 3))
    for j in range(n):
        h0 = s[j + 1] - s[j]
        h1 = s[j + 2] - s[j + 1]
        diag[j] = 2.0 * (h0 + h1)
        for c in range(3):
            rhs[j, c] = 6.0 * ((pts[j + 2, c] - pts[j + 1, c]) / h1 - (pts[j + 1, c] - pts[j, c]) / h0)
    for j in range(1, n):  # forward elimination: sub-diagonal h0 of row j, super h1 of row j-1
        w = (s[j + 1] - s[j]) / diag[j - 1]
        diag[j] -= w * (s[j + 1] - s[j])
        for c in range(3):
            rhs[j, c] -= w * rhs[j - 1, c]
    for j in range(n - 1, -1, -1):
        for c in range(3):
            upper = (s[j + 2] - s[j + 1]) * m[j + 2, c] if j < n - 1 else 0.0
            m[j + 1, c] = (rhs[j, c] - upper) / diag[j]
    return m


@jit
def spline_point(s, pts, m, q):  # type: ignore[no-untyped-def]
    """Spline vector and its derivative d/dq at parameter ``q`` (clamped to the knots' range).

    Returns:
        (x, y, z, dx, dy, dz): not yet renormalised; see :func:`curve_point`.
    """
    k = s.shape[0]
    q = min(max(q, s[0]), s[k - 1])
    i = 0
    while i < k - 2 and q > s[i + 1]:
        i += 1
    h = s[i + 1] - s[i]
    a = s[i + 1] - q
    b = q - s[i]
    # the three components written out: this runs tens of times per guidance step, and an
    # output array allocated per call cost more than the arithmetic
    x, dx = _cubic_piece(m[i, 0], m[i + 1, 0], pts[i, 0], pts[i + 1, 0], a, b, h)
    y, dy = _cubic_piece(m[i, 1], m[i + 1, 1], pts[i, 1], pts[i + 1, 1], a, b, h)
    z, dz = _cubic_piece(m[i, 2], m[i + 1, 2], pts[i, 2], pts[i + 1, 2], a, b, h)
    return x, y, z, dx, dy, dz


@jit
def _cubic_piece(m0, m1, p0, p1, a, b, h):  # type: ignore[no-untyped-def]
    """Value and derivative of one component of a cubic spline piece of length ``h``, at
    distances ``a`` to its end and ``b`` from its start (moments m0, m1; values p0, p1)."""
    value = (m0 * a * a * a + m1 * b * b * b) / (6.0 * h) + (p0 / h - m0 * h / 6.0) * a \
        + (p1 / h - m1 * h / 6.0) * b
    slope = (m1 * b * b - m0 * a * a) / (2.0 * h) + (p1 - p0) / h - (m1 - m0) * h / 6.0
    return value, slope


@jit
def curve_point(s, pts, m, q):  # type: ignore[no-untyped-def]
    """Point of the curve on the unit sphere and its tangent, d(point)/dq, at parameter ``q``.

    The tangent of the renormalised curve u = S / |S| is (S' - (S' . u) u) / |S|: the spline's
    derivative with its radial part removed. Its norm is the curve's speed on the unit sphere.

    Returns:
        (ux, uy, uz, tx, ty, tz).
    """
    x, y, z, dx, dy, dz = spline_point(s, pts, m, q)
    r = np.sqrt(x * x + y * y + z * z)
    ux, uy, uz = x / r, y / r, z / r
    radial = dx * ux + dy * uy + dz * uz
    return ux, uy, uz, (dx - radial * ux) / r, (dy - radial * uy) / r, (dz - radial * uz) / r


@jit
def fit_route(lon, lat, wlon, wlat, tlon, tlat):  # type: ignore[no-untyped-def]
    """Fit the route spline: (s, pts, m) for :func:`curve_point` and friends."""
    pts, s = route_knots(lon, lat, wlon, wlat, tlon, tlat)
    return s, pts, natural_moments(s, pts)


@jit
def heading_of(lon, lat, s, pts, m):  # type: ignore[no-untyped-def]
    """psi_ref of a fitted route at its first knot, the vehicle [rad], 0 = east, pi/2 = north."""
    _, _, _, tx, ty, tz = curve_point(s, pts, m, s[0])
    ex, ey, ez, nx, ny, nz = east_north(lon, lat)
    return np.arctan2(tx * nx + ty * ny + tz * nz, tx * ex + ty * ey + tz * ez)


@jit
def length_of(s, pts, m, q0):  # type: ignore[no-untyped-def]
    """Arc length on the unit sphere of a fitted curve from parameter ``q0`` to its end [rad].

    Gauss-Legendre quadrature of the curve's speed, :data:`GL_NODES` per piece of at most
    :data:`GL_PIECE` of each segment.
    """
    total = 0.0
    for i in range(s.shape[0] - 1):
        lo = max(s[i], q0)
        if lo >= s[i + 1]:
            continue
        pieces = 1 + int((s[i + 1] - lo) / GL_PIECE)
        h = (s[i + 1] - lo) / pieces
        for p in range(pieces):
            for j in range(GL_NODES.shape[0]):
                _, _, _, tx, ty, tz = curve_point(s, pts, m, lo + (p + GL_NODES[j]) * h)
                total += GL_WEIGHTS[j] * h * np.sqrt(tx * tx + ty * ty + tz * tz)
    return total


@jit
def route_guidance(lon, lat, wlon, wlat, tlon, tlat, radius):  # type: ignore[no-untyped-def]
    """Reference heading and range to go of the route from the vehicle (Sec. IV.A).

    Args:
        lon, lat: vehicle ground point [rad].
        wlon, wlat: the waypoints not yet passed, in order [rad], 1-D arrays (may be empty).
        tlon, tlat: target ground point [rad].
        radius: sphere radius [m].

    Returns:
        (psi_ref [rad], range to go along the curve [m]). With no waypoints these are Eq. 15's
        great-circle heading (:func:`hgg.core.geometry.reference_heading`) and the
        great-circle distance.
    """
    s, pts, m = fit_route(lon, lat, wlon, wlat, tlon, tlat)
    return heading_of(lon, lat, s, pts, m), radius * length_of(s, pts, m, s[0])


@jit
def route_heading(lon, lat, wlon, wlat, tlon, tlat):  # type: ignore[no-untyped-def]
    """psi_ref from the tangent of the route spline at the vehicle [rad] (see :func:`route_guidance`)."""
    s, pts, m = fit_route(lon, lat, wlon, wlat, tlon, tlat)
    return heading_of(lon, lat, s, pts, m)


@jit
def sample_route(lon, lat, wlon, wlat, tlon, tlat, per_segment):  # type: ignore[no-untyped-def]
    """Ground points along the route spline, ``per_segment`` intervals per leg, both ends included.

    Returns:
        (lon, lat) arrays [rad] of (legs * per_segment + 1) points, from vehicle to target.
    """
    s, pts, m = fit_route(lon, lat, wlon, wlat, tlon, tlat)
    legs = s.shape[0] - 1
    n = legs * per_segment + 1
    out_lon = np.empty(n)
    out_lat = np.empty(n)
    for i in range(legs):
        for j in range(per_segment + (1 if i == legs - 1 else 0)):
            q = s[i] + (s[i + 1] - s[i]) * j / per_segment
            ux, uy, uz, _, _, _ = curve_point(s, pts, m, q)
            out_lon[i * per_segment + j] = np.arctan2(uy, ux)
            out_lat[i * per_segment + j] = np.arctan2(uz, np.sqrt(ux * ux + uy * uy))
    return out_lon, out_lat


@jit
def _closeness(s, pts, m, q, px, py, pz):  # type: ignore[no-untyped-def]
    ux, uy, uz, _, _, _ = curve_point(s, pts, m, q)
    return ux * px + uy * py + uz * pz


@jit
def cross_track(plon, plat, lon, lat, wlon, wlat, tlon, tlat, radius):  # type: ignore[no-untyped-def]
    """Signed distance of a ground point from the route spline [m], positive left of the route.

    The nearest point of the curve is found on 64 samples per leg, then refined by a golden
    section search of the neighbouring interval (40 steps, far below a metre).

    Args:
        plon, plat: the point [rad].
        lon, lat, wlon, wlat, tlon, tlat: the route, as in :func:`route_guidance`.
        radius: sphere radius [m].
    """
    s, pts, m = fit_route(lon, lat, wlon, wlat, tlon, tlat)
    px, py, pz = unit_vector(plon, plat)
    n = 64 * (s.shape[0] - 1)
    best, qbest = -2.0, 0.0
    step = s[s.shape[0] - 1] / n
    for j in range(n + 1):
        c = _closeness(s, pts, m, j * step, px, py, pz)
        if c > best:
            best, qbest = c, j * step
    lo, hi = max(qbest - step, 0.0), min(qbest + step, s[s.shape[0] - 1])
    g = 0.5 * (np.sqrt(5.0) - 1.0)
    for _ in range(40):
        q1 = hi - g * (hi - lo)
        q2 = lo + g * (hi - lo)
        if _closeness(s, pts, m, q1, px, py, pz) >= _closeness(s, pts, m, q2, px, py, pz):
            hi = q2
        else:
            lo = q1
    ux, uy, uz, tx, ty, tz = curve_point(s, pts, m, 0.5 * (lo + hi))
    dist = arc_between(ux, uy, uz, px, py, pz)
    # u x t points to the left of the direction of travel (up x east = north).
    side = (uy * tz - uz * ty) * px + (uz * tx - ux * tz) * py + (ux * ty - uy * tx) * pz
    return radius * dist if side >= 0.0 else -radius * dist


@jit
def waypoint_gates(lon0, lat0, wlon, wlat, tlon, tlat):  # type: ignore[no-untyped-def]
    """Gate of each waypoint: the unit tangent (W, 3) of the full route's spline there.

    Fitted once, from the route's start, so the gates do not move as the vehicle flies.
    """
    nw = wlon.shape[0]
    s, pts, m = fit_route(lon0, lat0, wlon, wlat, tlon, tlat)
    gates = np.zeros((nw, 3))
    for i in range(min(nw, s.shape[0] - 2)):
        _, _, _, tx, ty, tz = curve_point(s, pts, m, s[i + 1])
        norm = np.sqrt(tx * tx + ty * ty + tz * tz)
        gates[i, 0], gates[i, 1], gates[i, 2] = tx / norm, ty / norm, tz / norm
    return gates


@jit
def next_waypoint(lon, lat, gates, first):  # type: ignore[no-untyped-def]
    """Index of the first waypoint not yet passed, starting from ``first`` (never going back).

    Waypoint k is passed once the vehicle is on the far side of its gate, gates[k] . n >= 0.
    Returns ``len(gates)`` when all are passed.
    """
    x, y, z = unit_vector(lon, lat)
    k = first
    while k < gates.shape[0] and gates[k, 0] * x + gates[k, 1] * y + gates[k, 2] * z >= 0.0:
        k += 1
    return k


def waypoint_arrays(waypoints: Sequence[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Longitudes and latitudes [rad] of ((lon, lat), ...) waypoints as float arrays (empty
    arrays for none), the form the compiled route functions take."""
    return (np.array([w[0] for w in waypoints], dtype=float),
            np.array([w[1] for w in waypoints], dtype=float))


def drop_passed(lon: float, lat: float, wlon: np.ndarray, wlat: np.ndarray,
                gates: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The waypoints (and their gates) the vehicle at (lon, lat) [rad] has not yet passed."""
    k = next_waypoint(lon, lat, np.ascontiguousarray(gates, dtype=float), 0)
    return wlon[k:], wlat[k:], gates[k:]


def along_track(lon0: float, lat0: float, tlon: float, tlat: float, plon: np.ndarray,
                plat: np.ndarray) -> np.ndarray:
    """Along-track angle of points on the great circle from start to target [rad].

    The angle from the start, in the direction of the target, of each point's projection onto
    the great circle's plane; it lies in (-pi, pi], and the target's is the start-target arc.
    """
    s = np.array(unit_vector(lon0, lat0))
    t = np.array(unit_vector(tlon, tlat))
    e = t - np.dot(t, s) * s
    e /= np.linalg.norm(e)
    p = np.array(unit_vector(np.asarray(plon, dtype=float), np.asarray(plat, dtype=float)))
    return np.asarray(np.arctan2(np.tensordot(e, p, 1), np.tensordot(s, p, 1)))


def check_route(lon0: float, lat0: float, wlon: np.ndarray, wlat: np.ndarray, tlon: float,
                tlat: float) -> None:
    """Refuse a route whose spline or passing rule would be ill-defined.

    Checks (angles in rad): finite coordinates and latitudes within +-pi/2; start and target
    neither the same point nor antipodal; every waypoint ahead of the start and short of the
    target along the start-target great circle, in increasing order; no leg between knots
    (nearly) antipodal; the start behind and the target beyond every waypoint's gate. The
    energy check (a route longer than the vehicle can glide) needs the vehicle model and is
    made one layer up.

    Raises:
        RouteError: naming the first thing wrong.
    """
    wlon = np.atleast_1d(np.asarray(wlon, dtype=float))
    wlat = np.atleast_1d(np.asarray(wlat, dtype=float))
    if wlon.shape != wlat.shape or wlon.ndim != 1:
        raise RouteError(f"waypoints: {wlon.shape[0]} longitudes but {wlat.shape[0]} latitudes")
    for name, v in (("start", np.array([lon0, lat0])), ("target", np.array([tlon, tlat])),
                    ("waypoint longitudes", wlon), ("waypoint latitudes", wlat)):
        if not np.all(np.isfinite(v)):
            raise RouteError(f"route {name}: not finite ({v.tolist()})")
    for name, lat in (("start", np.array([lat0])), ("target", np.array([tlat])), ("waypoint", wlat)):
        if np.any(np.abs(lat) > 0.5 * np.pi):
            raise RouteError(f"route {name} latitude beyond +-90 deg: {np.degrees(lat).tolist()}")
    knots = np.array([unit_vector(lo, la) for lo, la in
                      zip(np.r_[lon0, wlon, tlon], np.r_[lat0, wlat, tlat], strict=True)])
    total = float(arc_between(*knots[0], *knots[-1]))
    if total < MIN_KNOT_ARC or total > MAX_LEG_ARC:
        raise RouteError(f"route: start and target are {np.degrees(total):.6g} deg apart; "
                         f"they must be distinct and at most {np.degrees(MAX_LEG_ARC):.4g} deg "
                         "apart (not antipodal)")
    for i in range(len(knots) - 1):
        leg = float(arc_between(*knots[i], *knots[i + 1]))
        if leg > MAX_LEG_ARC:
            raise RouteError(f"route leg {i}: {np.degrees(leg):.4g} deg long, more than "
                             f"{np.degrees(MAX_LEG_ARC):.4g} deg (nearly antipodal ends)")
    a = along_track(lon0, lat0, tlon, tlat, wlon, wlat)
    for i, ai in enumerate(a):
        if ai <= 0.0:
            raise RouteError(f"waypoint {i}: not ahead of the start along the route "
                             f"(along-track {np.degrees(ai):.4g} deg)")
        if ai >= total:
            raise RouteError(f"waypoint {i}: beyond the target (along-track {np.degrees(ai):.4g} deg, "
                             f"target at {np.degrees(total):.4g} deg)")
        if i and ai <= a[i - 1]:
            raise RouteError(f"waypoint {i}: not beyond waypoint {i - 1} along the route")
    gates = waypoint_gates(lon0, lat0, wlon, wlat, tlon, tlat)
    for i, g in enumerate(gates):
        if np.dot(g, knots[0]) >= 0.0 or np.dot(g, knots[-1]) <= 0.0:
            raise RouteError(f"waypoint {i}: the route turns back there (its gate does not "
                             "separate the start from the target)")
