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
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgg.core.geometry import destination
from hgg.core.routes import route_guidance
from hgg.model import kernel as kn
from hgg.model.kernel_route import remaining_waypoints

__all__ = ["steering_targets"]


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
