# ruff: noqa: F405  (the layout names come from the star import of hgg.model.kernel_layout)
"""The compiled kernel's route parts: waypoints, no-fly zones and the control-effort counters.

:mod:`hgg.model.kernel` calls these once per episode per guidance step (waypoints, effort) or,
for blocks that carry zones, after each integration step (zones). An episode without waypoints
or zones never enters the route code, so its arithmetic is the great-circle guidance's, bit
for bit. The geometry (the spline, its gates) is :mod:`hgg.core.routes`'s; the rows and
columns are :mod:`hgg.model.kernel_layout`'s.
"""

from __future__ import annotations

import math

import numpy as np

from hgg.core._jit import jit
from hgg.core.geometry import guidance_along, unit_vector
from hgg.core.routes import arc_between, route_guidance
from hgg.model.kernel_layout import *  # noqa: F403


@jit
def remaining_waypoints(p, first, mirror):  # type: ignore[no-untyped-def]
    """Longitudes and latitudes [rad] of waypoints ``first`` .. of an episode's row ``p``;
    latitudes negated in the mirror frame."""
    first = int(first)
    n = int(p[P_NWP]) - first
    wlon = np.empty(n)
    wlat = np.empty(n)
    for j in range(n):
        o = P_WP0 + WP_COLS * (first + j)
        wlon[j] = p[o]
        wlat[j] = -p[o + 1] if mirror else p[o + 1]
    return wlon, wlat


@jit
def route_errors(x, ph, ps, p, c, first, mirror, tlon, tlat, vinit):  # type: ignore[no-untyped-def]
    """Eqs. 16-18 against the route spline (Sec. IV.A) instead of the great circle.

    The spline runs from the vehicle through the waypoints not yet passed to the target and is
    refitted at every call; psi_ref is its tangent at the vehicle and the range to go its
    length. ``ph``, ``ps``, ``tlat`` are latitude, heading and target latitude in the frame
    observed (negated in the mirror frame, as are the waypoints'); ``vinit`` the V_init of
    Eq. 18a in force [m/s].

    Returns:
        :func:`hgg.core.geometry.guidance`'s tuple (d, psi_err, gamma_err, h_err, ve, vn, vu).
    """
    wlon, wlat = remaining_waypoints(p, first, mirror)
    psi_ref, d = route_guidance(x[S_THETA], ph, wlon, wlat, tlon, tlat, c[C_RE])
    return guidance_along(x[S_R], x[S_V], x[S_GAMMA], ps, d, psi_ref, c[C_RE], c[C_HTARG],
                          vinit, c[C_VTARG], c[C_VTAU])


@jit
def advance_waypoints(lon0, lat0, lon1, lat1, p, acc, radius):  # type: ignore[no-untyped-def]
    """Mark the waypoints whose gates the ground track crossed between two points [rad].

    A waypoint is passed once the vehicle's unit vector n has g . n >= 0, g its gate
    (:func:`hgg.core.routes.next_waypoint`). For each one passed, the crossing point is
    interpolated linearly between the two ground points (a guidance step's 35 km at most, over
    which the track is straight to well under a metre), and its signed distance from the
    waypoint along the gate, positive left of the route, is the cross-track error there [m].
    """
    nw = int(p[P_NWP])
    k = int(acc[A_NEXT_WP])
    if k >= nw:
        return
    ax, ay, az = unit_vector(lon0, lat0)
    bx, by, bz = unit_vector(lon1, lat1)
    while k < nw:
        o = P_WP0 + WP_COLS * k
        gx, gy, gz = p[o + 2], p[o + 3], p[o + 4]
        sb = gx * bx + gy * by + gz * bz
        if sb < 0.0:
            break
        sa = gx * ax + gy * ay + gz * az
        f = sa / (sa - sb) if sa < 0.0 else 0.0
        cx, cy, cz = ax + f * (bx - ax), ay + f * (by - ay), az + f * (bz - az)
        wx, wy, wz = unit_vector(p[o], p[o + 1])
        lx, ly, lz = wy * gz - wz * gy, wz * gx - wx * gz, wx * gy - wy * gx  # w x g: left
        acc[A_XT0 + k] = radius * math.atan2(cx * lx + cy * ly + cz * lz, cx * wx + cy * wy + cz * wz)
        k += 1
    acc[A_NEXT_WP] = float(k)


@jit
def count_effort(sigma, dsigma, acc):  # type: ignore[no-untyped-def]
    """Bank reversals and the bank-rate sum of squares, from the state at a guidance step's end."""
    if abs(sigma) > REVERSAL_DEADBAND:
        side = 1.0 if sigma > 0.0 else -1.0
        if acc[A_BANK_SIGN] != 0.0 and side != acc[A_BANK_SIGN]:
            acc[A_REVERSALS] += 1.0
        acc[A_BANK_SIGN] = side
    acc[A_SUM2_BRATE] += dsigma * dsigma


@jit
def load_zones(p, acc, F, lane):  # type: ignore[no-untyped-def]
    """Copy an episode's zones and its least clearance so far into a block's lane."""
    nz = int(p[P_NZONE])
    F[F_NZONE * W + lane] = float(nz)
    F[F_ZCLEAR * W + lane] = acc[A_ZCLEAR]
    for z in range(nz):
        for j in range(ZONE_COLS):
            F[(F_ZONE0 + ZONE_COLS * z + j) * W + lane] = p[P_ZONE0 + ZONE_COLS * z + j]


@jit
def zones_after_step(c, F):  # type: ignore[no-untyped-def]
    """After an integration step, on every active lane with zones: the least clearance and
    entries.

    The clearance is the arc from the zone's centre minus its radius, times R_E [m]. Inside a
    zone the lane's violation bits get :data:`VIOL_ZONE`, and with constraints enforced its
    episode ends as a constraint violation, like an exceeded path limit.
    """
    enforce = c[C_ENFORCE] > 0.0
    for lane in range(W):
        nz = int(F[F_NZONE * W + lane])
        if nz == 0 or F[F_ACTIVE * W + lane] <= 0.0:
            continue
        ux, uy, uz = unit_vector(F[(F_X + S_THETA) * W + lane], F[(F_X + S_PHI) * W + lane])
        best = F[F_ZCLEAR * W + lane]
        entered = False
        for z in range(nz):
            o = F_ZONE0 + ZONE_COLS * z
            arc = arc_between(ux, uy, uz, F[o * W + lane], F[(o + 1) * W + lane], F[(o + 2) * W + lane])
            clr = c[C_RE] * (arc - F[(o + 3) * W + lane])
            best = min(best, clr)
            entered = entered or clr < 0.0
        F[F_ZCLEAR * W + lane] = best
        if entered:
            F[F_VIOL * W + lane] = float(int(F[F_VIOL * W + lane]) | VIOL_ZONE)
            if enforce and F[F_REASON * W + lane] == REASON_NONE:
                F[F_REASON * W + lane] = float(REASON_VIOLATION)
