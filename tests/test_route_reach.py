"""The waypoint problem of the reachability study (hgg.baselines.lqr.waypoint_problem).

A coarse mesh (20 intervals per phase) keeps it fast; its bounds agree with the study's
60-interval ones to about 0.2 % of the range (docs/routes.md, "Reachability").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.lqr import waypoint_problem as wp
from hgg.baselines.lqr.solution import load_reference
from hgg.baselines.lqr.transcription import setup
from hgg.core.geometry import reference_heading
from hgg.model.randomisation import sample_episode
from hgg.model.route_draw import offset_point
from hgg.model.scenarios import get_scenario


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


def test_scenario_heading_is_the_episodes(problem: wp.WaypointNlp) -> None:
    # Lateral-10%'s drawn episodes start 16.4 deg off the great circle (Table 1's +-0.1 deg
    # heading error aside), on the side of their waypoint: what scenario_heading gives.
    h = math.degrees(wp.scenario_heading(problem.P, 0.5, 0.10))
    assert h == pytest.approx(16.44, abs=0.01)
    assert wp.scenario_heading(problem.P, 0.5, -0.10) == pytest.approx(-math.radians(h))
    rng = np.random.default_rng(0)
    s = get_scenario("Lateral-10%")
    for _ in range(4):
        ep = sample_episode(rng, s)
        x = ep.state0
        off = x[5] - float(reference_heading(x[1], x[2], ep.target_lon, ep.target_lat))
        assert abs(abs(math.degrees(math.remainder(off, 2 * math.pi))) - h) < 0.2


def test_scenario_start_flies_5_percent_through_the_waypoint(problem: wp.WaypointNlp) -> None:
    from hgg.experiments.route_reach import fly_check

    h = wp.scenario_heading(problem.P, 0.5, 0.05)
    hi = wp.solve(problem, wp.Settings(offset=None, side=1.0, heading=h), keep=False)
    lo = wp.solve(problem, wp.Settings(offset=None, side=-1.0, heading=h))
    assert lo.success and hi.success
    assert lo.offset < 0.05 < hi.offset  # the waypoint lies in the window of its start
    o = wp.solve(problem, wp.Settings(offset=0.05, heading=h), keep=False)
    assert o.success, o.status
    assert o.max_violation < 1e-5
    assert o.heading == pytest.approx(h, abs=1e-9)
    x, P = o.ref.x, problem.P
    # The collocated trajectory ends on the target at 25 km and 1500 m/s.
    assert abs(x[-1, 0] - P.re - 25e3) < 1.0 and abs(x[-1, 3] - 1500.0) < 0.1
    # Flown open loop in the simulator from the same start it passes the waypoint within a
    # few km and ends near the target: a real flight, not a transcription artefact.
    chk = fly_check(problem, o)
    assert abs(chk["sim_gate_err_km"]) < 10.0
    assert chk["sim_miss_km"] < 30.0


def test_lateral_10_from_its_start_passes_outside_the_waypoint(problem: wp.WaypointNlp) -> None:
    # From Lateral-10%'s start (16.4 deg off) the flight can only cross the gate beyond the
    # waypoint: the window starts just outside 10 % and reaches ~14 %.
    h = wp.scenario_heading(problem.P, 0.5, 0.10)
    lo = wp.solve(problem, wp.Settings(offset=None, side=-1.0, heading=h), keep=False)
    assert lo.success
    assert 0.100 < lo.offset < 0.11


def test_free_heading_reaches_far_beyond_the_great_circle_start(problem: wp.WaypointNlp) -> None:
    first = np.concatenate(problem.nlp.x_init)  # the great-circle reference: same start each
    gc = wp.solve(problem, wp.Settings(offset=None, side=1.0), guess=first, keep=False)
    free = wp.solve(problem, wp.Settings(offset=None, side=1.0, heading=None), guess=first,
                    keep=False)
    assert gc.success and free.success
    assert 0.025 < gc.offset < 0.035 and gc.heading == 0.0
    assert 0.14 < free.offset < 0.19 and free.heading > math.radians(15.0)
    assert not wp.solve(problem, wp.Settings(offset=0.25, heading=None), guess=first,
                        keep=False).success
