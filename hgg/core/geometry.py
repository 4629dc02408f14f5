"""Guidance geometry of the paper's Sec. IV.A: great circles, reference velocity field.

Vectors are passed as separate components so that each function works unchanged on scalars
(inside the compiled kernel) and on NumPy arrays. Angles in radians, distances in metres.
Local frames are East-North-Up (ENU) at the point named.
"""

from __future__ import annotations

import numpy as np

from hgg.core._jit import jit


@jit
def unit_vector(lon, lat):  # type: ignore[no-untyped-def]
    """Earth-centred Cartesian unit vector of a ground point (x to lon 0, z to the north pole)."""
    c = np.cos(lat)
    return c * np.cos(lon), c * np.sin(lon), np.sin(lat)


@jit
def east_north(lon, lat):  # type: ignore[no-untyped-def]
    """Local east and north unit vectors at a ground point, Earth-centred Cartesian components.

    east = (z x n) / |z x n|, north = n x east, with n the local vertical and z the Earth axis
    (paper Eq. 16, with the sign resolved as in the reading notes).

    Returns:
        (ex, ey, ez, nx, ny, nz).
    """
    sl, cl = np.sin(lon), np.cos(lon)
    sf, cf = np.sin(lat), np.cos(lat)
    return -sl, cl, 0.0 * sl, -sf * cl, -sf * sl, cf


@jit
def haversine(lon1, lat1, lon2, lat2, radius):  # type: ignore[no-untyped-def]
    """Great-circle distance between two ground points by the Haversine formula [m]."""
    s1 = np.sin(0.5 * (lat2 - lat1))
    s2 = np.sin(0.5 * (lon2 - lon1))
    a = s1 * s1 + np.cos(lat1) * np.cos(lat2) * s2 * s2
    return 2.0 * radius * np.arcsin(np.sqrt(np.minimum(a, 1.0)))


@jit
def slerp(ax, ay, az, bx, by, bz, frac):  # type: ignore[no-untyped-def]
    """Spherical linear interpolation between unit vectors a and b (paper Eq. 15).

    Returns the unit vector a fraction ``frac`` of the way along the great-circle arc from a
    to b: a sin((1 - f) W) / sin W + b sin(f W) / sin W, W = arccos(a . b).
    """
    dot = np.minimum(np.maximum(ax * bx + ay * by + az * bz, -1.0), 1.0)
    w = np.arccos(dot)
    s = np.maximum(np.sin(w), 1e-300)
    wa = np.sin((1.0 - frac) * w) / s
    wb = np.sin(frac * w) / s
    return wa * ax + wb * bx, wa * ay + wb * by, wa * az + wb * bz


@jit
def reference_heading(lon, lat, tlon, tlat, dr=1e-3):  # type: ignore[no-untyped-def]
    """Heading that keeps the vehicle on the great circle to the target (Eqs. 15-16).

    A waypoint a fraction ``dr`` along the arc is found by slerp; the direction to it,
    projected onto the local horizontal plane, gives psi_ref = atan2(north, east).

    Args:
        lon, lat: vehicle ground point [rad].
        tlon, tlat: target ground point [rad].
        dr: slerp fraction of the waypoint (paper: 1e-3).

    Returns:
        psi_ref [rad], 0 = east, pi/2 = north.
    """
    nx, ny, nz = unit_vector(lon, lat)
    tx, ty, tz = unit_vector(tlon, tlat)
    wx, wy, wz = slerp(nx, ny, nz, tx, ty, tz, dr)
    dx, dy, dz = wx - nx, wy - ny, wz - nz
    # Projection onto the tangent plane is implicit: east and north are orthogonal to n.
    ex, ey, ez, qx, qy, qz = east_north(lon, lat)
    return np.arctan2(dx * qx + dy * qy + dz * qz, dx * ex + dy * ey + dz * ez)


@jit
def wrap_angle(a):  # type: ignore[no-untyped-def]
    """Wrap an angle to [-pi, pi) [rad]."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@jit
def reference_flight_path(dh, d):  # type: ignore[no-untyped-def]
    """Reference flight-path angle, the line-of-sight elevation to the target (Eq. 17).

    gamma_ref = -atan2(dh, d): negative while the vehicle is above the target altitude. The
    printed arcsin(dh / d) has the opposite sign to Eq. 1a's gamma and leaves its domain once
    d < dh (reading notes).

    Args:
        dh: altitude above the target altitude, h - h_targ [m].
        d: ground range to the target [m].
    """
    return -np.arctan2(dh, d)


@jit
def reference_speed(d, v_init, v_targ, tau):  # type: ignore[no-untyped-def]
    """Reference speed profile V_ref = V_targ + (V_init - V_targ)(1 - exp(-d / tau)) (Eq. 18a)."""
    return v_targ + (v_init - v_targ) * (1.0 - np.exp(-d / tau))


@jit
def velocity_enu(speed, gamma, psi):  # type: ignore[no-untyped-def]
    """Velocity components (east, north, up) from speed, flight-path angle and heading [m/s]."""
    cg = np.cos(gamma)
    return speed * cg * np.cos(psi), speed * cg * np.sin(psi), speed * np.sin(gamma)


@jit
def guidance(R, lon, lat, V, gamma, psi, tlon, tlat, radius, h_targ, v_init, v_targ, tau):  # type: ignore[no-untyped-def]
    """Everything the guidance law derives from the state (Eqs. 15-18).

    Args:
        R, lon, lat, V, gamma, psi: vehicle state [m, rad, rad, m/s, rad, rad].
        tlon, tlat: target ground point [rad].
        radius: Earth radius, R_E [m]; altitude is R - R_E, ranges are on this sphere.
        h_targ: target altitude [m].
        v_init, v_targ: initial and target speed of the speed profile [m/s].
        tau: distance scale of the speed profile [m].

    Returns:
        (d, psi_err, gamma_err, h_err, ve_e, ve_n, ve_u): ground range to the target [m],
        heading error psi - psi_ref wrapped to [-pi, pi) [rad], flight-path error [rad],
        altitude error h - h_targ [m], and the velocity-field error v - v_ref in the local ENU
        frame [m/s] (Eq. 18d).
    """
    d = haversine(lon, lat, tlon, tlat, radius)
    psi_ref = reference_heading(lon, lat, tlon, tlat)
    return guidance_along(R, V, gamma, psi, d, psi_ref, radius, h_targ, v_init, v_targ, tau)


@jit
def guidance_along(R, V, gamma, psi, d, psi_ref, radius, h_targ, v_init, v_targ, tau):  # type: ignore[no-untyped-def]
    """The errors of Eqs. 16-18 given the range to go ``d`` [m] and reference heading
    ``psi_ref`` [rad] of a track: the great circle (:func:`guidance`) or a route spline
    (:func:`hgg.core.routes.route_guidance`, where ``d`` is the length along the curve).

    Returns:
        The same tuple as :func:`guidance`.
    """
    h_err = R - radius - h_targ
    gamma_ref = reference_flight_path(h_err, d)
    v_ref = reference_speed(d, v_init, v_targ, tau)
    ve, vn, vu = velocity_enu(V, gamma, psi)
    re, rn, ru = velocity_enu(v_ref, gamma_ref, psi_ref)
    psi_err = wrap_angle(psi - psi_ref)
    return d, psi_err, gamma - gamma_ref, h_err, ve - re, vn - rn, vu - ru


@jit
def target_longitude(lon0, lat0, tlat, distance, radius):  # type: ignore[no-untyped-def]
    """Target longitude east of the start at a given great-circle distance (Table 1 note).

    Solves the spherical law of cosines cos(c) = sin(phi0) sin(phi_t) + cos(phi0) cos(phi_t)
    cos(dlon) for dlon >= 0. The caller must check feasibility (|cos dlon| <= 1).

    Returns:
        Target longitude [rad] (NaN where no such longitude exists).
    """
    c = distance / radius
    cosd = (np.cos(c) - np.sin(lat0) * np.sin(tlat)) / (np.cos(lat0) * np.cos(tlat))
    return lon0 + np.arccos(cosd)


def destination(lon, lat, heading, arc):  # type: ignore[no-untyped-def]
    """The point an arc ``arc`` [rad] from (lon, lat) along the great circle leaving it on
    ``heading`` (0 = east, pi/2 = north) [rad]: (lon, lat) [rad].

    Plain NumPy, not compiled, for set-up code and the baselines (scalars or arrays).
    """
    sn, cn = np.sin(heading), np.cos(heading)  # north and east components of the direction
    lat2 = np.arcsin(np.sin(lat) * np.cos(arc) + np.cos(lat) * np.sin(arc) * sn)
    lon2 = lon + np.arctan2(cn * np.sin(arc) * np.cos(lat),
                            np.cos(arc) - np.sin(lat) * np.sin(lat2))
    return lon2, lat2
