"""The waypoint problem of the reachability bound (hgg.baselines.lqr.waypoint_problem).

A coarse mesh (20 intervals per phase) keeps it fast; the bound it measures is mesh-converged
already there to about 1e-4 of the range (docs/routes.md, "Reachability").
"""

from __future__ import annotations

import numpy as np
import pytest

from hgg.baselines.lqr import waypoint_problem as wp
from hgg.baselines.lqr.solution import load_reference
from hgg.baselines.lqr.transcription import setup
from hgg.model.route_draw import offset_point


@pytest.fixture(scope="module")
def problem() -> wp.WaypointNlp:
    return wp.build(setup("lat0", 20, None), load_reference("lat0"))


def test_gate_is_the_scenarios_waypoint(problem: wp.WaypointNlp) -> None:
    # The point the gate constraints pin is the one route_draw places for Lateral-X.
    P, gate = problem.P, problem.gate
    lon, lat = offset_point(P.x0[1], P.x0[2], P.episode.target_lon, P.episode.target_lat,
                            0.5, 0.02 * gate.range_m, P.re)
    along, cross = gate.cross(np.array([lon]), np.array([lat]))
    assert abs(along[0]) < 1e-12
    assert cross[0] == pytest.approx(0.02 * gate.range_m, rel=1e-9)


def test_small_offset_is_flown_through_the_waypoint(problem: wp.WaypointNlp) -> None:
    from hgg.experiments.route_reach import fly_check

    o = wp.solve(problem, wp.Settings(offset=0.02))
    assert o.success, o.status
    assert o.max_violation < 1e-5
    x, P = o.ref.x, problem.P
    # The collocated trajectory ends on the target at 25 km and 1500 m/s.
    assert abs(x[-1, 0] - P.re - 25e3) < 1.0 and abs(x[-1, 3] - 1500.0) < 0.1
    # Flown open loop in the simulator it passes the waypoint within a few km and ends near
    # the target: the answer is a real flight, not a transcription artefact.
    chk = fly_check(problem, o)
    assert abs(chk["sim_gate_err_km"]) < 5.0
    assert chk["sim_miss_km"] < 20.0


def test_largest_offset_is_far_below_lateral_25(problem: wp.WaypointNlp) -> None:
    left = wp.solve(problem, wp.Settings(offset=None, side=1.0), keep=False)
    right = wp.solve(problem, wp.Settings(offset=None, side=-1.0), keep=False)
    assert left.success and right.success
    assert 0.02 < left.offset < 0.05
    # At the equator the problem is mirror-symmetric about the track.
    assert right.offset == pytest.approx(-left.offset, abs=1e-4)
    pinned = wp.solve(problem, wp.Settings(offset=0.10), keep=False)
    assert not pinned.success
