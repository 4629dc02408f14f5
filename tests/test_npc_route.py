"""The NPC on a route: the steering point it plans for while waypoints remain (issue 22, item 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.npc import NPCController, NPCRefusedError
from hgg.baselines.npc.route import steering_targets
from hgg.core.geometry import haversine
from hgg.core.routes import route_guidance
from hgg.envs.vec import GlideVecEnv
from hgg.evaluation.chunk import run_chunk
from hgg.model import kernel as kn
from hgg.model.randomisation import nominal_episode, sample_episode
from hgg.model.route_draw import offset_point
from hgg.model.scenarios import get_scenario
from hgg.model.sim import BatchSim

RE = 6378.0e3


def _loaded(s, ep) -> tuple[BatchSim, np.ndarray, np.ndarray]:
    """A one-row simulator holding ``ep``, its navigation state in predictor order (only
    longitude and latitude are read) and its target."""
    sim = BatchSim(s, 1)
    sim.load(0, ep)
    x = np.zeros((1, 8))
    x[0, 1], x[0, 2] = sim.X[0, kn.S_THETA], sim.X[0, kn.S_PHI]
    return sim, x, np.array([[ep.target_lon, ep.target_lat]])


def _bearing(lon, lat, tlon, tlat) -> float:
    """Initial great-circle bearing from (lon, lat) to (tlon, tlat), 0 = east [rad]."""
    dl = tlon - lon
    north = math.cos(lat) * math.sin(tlat) - math.sin(lat) * math.cos(tlat) * math.cos(dl)
    east = math.sin(dl) * math.cos(tlat)
    return math.atan2(north, east)


def test_without_waypoints_the_target_is_kept_as_it_is():
    s = get_scenario("ICV")
    sim, x, tgt = _loaded(s, sample_episode(np.random.default_rng(3), s))
    assert steering_targets(x, tgt, sim) is tgt


def test_a_waypoint_on_the_great_circle_steers_for_the_target():
    """A spline through points of one great circle is that great circle: the steering point
    is the target (to well under a metre)."""
    s = get_scenario("Ideal")
    ep = nominal_episode(s)
    lon, lat = offset_point(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, 0.5, 0.0, RE)
    s = s.replace(waypoints_deg=(math.degrees(lon), math.degrees(lat)))
    sim, x, tgt = _loaded(s, nominal_episode(s))
    out = steering_targets(x, tgt, sim)
    assert haversine(out[0, 0], out[0, 1], tgt[0, 0], tgt[0, 1], RE) < 0.5


def test_off_the_great_circle_the_steering_point_lies_on_the_spline_heading_at_its_length():
    s = get_scenario("Lateral-25%")
    ep = sample_episode(np.random.default_rng(8), s)
    sim, x, tgt = _loaded(s, ep)
    wlon = np.array([w[0] for w in ep.waypoints])
    wlat = np.array([w[1] for w in ep.waypoints])
    psi_ref, length = route_guidance(x[0, 1], x[0, 2], wlon, wlat, tgt[0, 0], tgt[0, 1], RE)
    out = steering_targets(x, tgt, sim)
    assert _bearing(x[0, 1], x[0, 2], out[0, 0], out[0, 1]) == pytest.approx(psi_ref, abs=1e-9)
    assert haversine(x[0, 1], x[0, 2], out[0, 0], out[0, 1], RE) == pytest.approx(length, rel=1e-9)
    # the detour: the curve is longer than the great circle to the target
    assert length > 1.05 * haversine(x[0, 1], x[0, 2], tgt[0, 0], tgt[0, 1], RE)
    # once the waypoint is passed the target itself is the steering point again
    sim.ACC[0, kn.A_NEXT_WP] = 1.0
    assert steering_targets(x, tgt, sim) is tgt


def test_a_route_with_sensor_noise_is_refused():
    s = get_scenario("Lateral-10%", {"obs_noise": 0.01})
    env = GlideVecEnv(1, s, seed=0)
    with pytest.raises(NPCRefusedError, match="route with sensor noise"):
        NPCController().act(env.reset(), env, np.ones(1, dtype=bool))


def test_the_npc_flies_through_the_waypoint_gate():
    s = get_scenario("Lateral-10%")
    rows = run_chunk(NPCController(), s, 0, 2, seed=5)
    assert [r["waypoints_passed"] for r in rows] == [1, 1]
