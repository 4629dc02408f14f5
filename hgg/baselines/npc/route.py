"""The NPC on a route: the target it steers for while waypoints remain (issue 22, item 5).

The predictor-corrector plans a glide to one point: its corrector zeroes the predicted range to
go at the target energy, and its lateral logic keeps the heading inside a corridor about the
bearing to that point. On a route, both must refer to the route spline instead (Sec. IV.A):
the heading to hold is the spline's tangent at the vehicle, psi_ref, and the range to go is
the spline's length from the vehicle to the target.

Both are given by one *steering point*: the point the spline's length S away from the vehicle
along the great circle that leaves it on psi_ref. Its bearing from the vehicle is psi_ref and
its distance is S, so the corridor is centred on the spline's heading and the corrector plans
for the range along the curve, with no change to the predictor. The straightening is exact at
the vehicle and refreshed every guidance cycle, as the spline is; it ignores how the curve's
turns shorten the downrange a given energy buys, which the next cycles' corrections absorb.
Once every waypoint is passed the spline is the great circle to the target, the steering point
is the target itself, and the terminal law flies as on a great-circle flight. The zones need
nothing of their own here: the route's planner placed waypoints around them with a margin
(:mod:`hgg.model.route_draw`), and following the route keeps out of them.

A row without waypoints left keeps the true target, untouched, so a great-circle flight is the
same flight, bit for bit.

**Zones.** Following the spline keeps out of the zones only as well as the NPC tracks it, and
its reversal corridor lets the track wander a few hundred km off a tight route (two zones
either side of the great circle make the planner's route weave). :func:`avoid_zones` is
the NPC's own keep-out rule on top: while the great circle the vehicle is on now would take it
within a zone's radius plus a buffer in the next ``lookahead`` of flight, the bank turns away
from that zone, whatever the corridor says. It changes only the sign of the bank, so the
corrector's plan (its magnitude) is untouched, and the next corrections absorb the detour.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgg.core.geometry import destination, east_north, unit_vector
from hgg.core.routes import route_guidance
from hgg.model import kernel as kn
from hgg.model.kernel_route import remaining_waypoints

__all__ = ["avoid_zones", "steering_targets"]


def steering_targets(x: np.ndarray, tgt: np.ndarray, sim: Any) -> np.ndarray:
    """The point each episode steers for: its steering point while waypoints remain, else the
    target in force.

    Args:
        x: navigation states (N, 8) in predictor order (R, theta, phi, V, gamma, psi, ...)
            [m, rad, rad, m/s, rad, rad, ...].
        tgt: targets in force (N, 2), longitude and latitude [rad].
        sim: the env's simulator (its parameter rows ``P`` carry the waypoints, its
            accumulators ``ACC`` the index of the next one).

    Returns:
        (N, 2) longitude and latitude [rad]; ``tgt`` itself when no row has waypoints left.
    """
    left = np.flatnonzero(sim.P[:, kn.P_NWP] > sim.ACC[:, kn.A_NEXT_WP])
    if left.size == 0:
        return tgt
    re = sim.scenario.earth.radius_m
    out = np.array(tgt, dtype=np.float64, copy=True)
    for i in left:
        # the NPC refuses the mirror frame, so the waypoints are read as stored
        wlon, wlat = remaining_waypoints(sim.P[i], sim.ACC[i, kn.A_NEXT_WP], False)
        psi_ref, s = route_guidance(x[i, 1], x[i, 2], wlon, wlat, tgt[i, 0], tgt[i, 1], re)
        out[i] = destination(x[i, 1], x[i, 2], psi_ref, s / re)
    return out


def avoid_zones(x: np.ndarray, sim: Any, sign: np.ndarray, active: np.ndarray,
                lookahead_m: float, buffer_m: float, held: np.ndarray) -> np.ndarray:
    """Bank signs that turn away from a no-fly zone the present heading would run into.

    For each row with zones the great circle through the vehicle along its heading psi is
    checked against every zone: a zone whose centre lies ahead, within ``lookahead_m`` along
    it, and nearer the circle than its radius plus ``buffer_m``, is in the way. The bank
    then turns away from the nearest such zone: right (sign -1) when its centre lies left of
    the circle, left (+1) when right. The turn is held until that zone's centre is abeam
    (``held``), so that the corridor does not turn the vehicle back into the zone as soon as
    the new heading clears it.

    Args:
        x: navigation states (N, 8) in predictor order [m, rad, rad, m/s, rad, rad, ...].
        sim: the env's simulator (``P`` holds each row's zones, ``P_NZONE`` their count).
        sign: the bank signs the corridor chose (N,), +1 left (heading grows), -1 right.
        active: rows the rule may change (flying, not in the terminal phase) (N,).
        lookahead_m: how far ahead along the present great circle a zone counts [m].
        buffer_m: clearance added to each zone's radius [m].
        held: (N, 2) per row the zone being avoided (-1: none) and the sign held; updated.

    Returns:
        The signs (N,), ``sign`` itself where no row has a zone in the way.
    """
    rows = np.flatnonzero(active & (sim.P[:, kn.P_NZONE] > 0))
    if rows.size == 0:
        return sign
    re = sim.scenario.earth.radius_m
    lon, lat, psi = x[rows, 1], x[rows, 2], x[rows, 5]
    r = np.column_stack(unit_vector(lon, lat))
    en = east_north(lon, lat)
    east, north = np.column_stack(en[:3]), np.column_stack(en[3:])
    fwd = np.cos(psi)[:, None] * east + np.sin(psi)[:, None] * north
    left = np.cross(r, fwd)  # normal of the present great circle, on the left of travel
    out = sign.copy()
    zone, hold = held[rows, 0].astype(np.int64), held[rows, 1].copy()
    best = np.full(rows.size, np.inf)
    for z in range(kn.MAX_ZONES):
        o = kn.P_ZONE0 + kn.ZONE_COLS * z
        has = sim.P[rows, kn.P_NZONE] > z
        c = sim.P[rows, o:o + 3]
        side = np.einsum("ij,ij->i", c, left)
        along = np.arctan2(np.einsum("ij,ij->i", c, fwd), np.einsum("ij,ij->i", c, r))
        zone = np.where((zone == z) & (along <= 0.0), -1, zone)  # abeam: released
        gap = np.arcsin(np.clip(np.abs(side), 0.0, 1.0)) * re
        reach = sim.P[rows, o + 3] * re + buffer_m
        hit = (has & (zone < 0) & (along > 0.0) & (along * re < lookahead_m) & (gap < reach)
               & (along < best))
        best = np.where(hit, along, best)
        hold = np.where(hit, np.where(side > 0.0, -1.0, 1.0), hold)
        zone = np.where(hit, z, zone)
    held[rows, 0], held[rows, 1] = zone, hold
    out[rows] = np.where(zone >= 0, hold, sign[rows])
    return out
