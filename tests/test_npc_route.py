"""The NPC on a route: the steering point it plans for while waypoints remain (issue 22, item 5)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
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


class _ZoneSim:
    """The parts of a simulator :func:`avoid_zones` reads: zones in ``P``, the Earth's radius."""

    def __init__(self, zones: list[tuple[float, float, float]]) -> None:
        self.P = np.zeros((1, kn.NP))
        self.P[0, kn.P_NZONE] = len(zones)
        for z, (lon, lat, radius) in enumerate(zones):
            o = kn.P_ZONE0 + kn.ZONE_COLS * z
            self.P[0, o:o + 3] = kn.unit_vector(lon, lat)
            self.P[0, o + 3] = radius / RE
        self.scenario = get_scenario("NFZ-1")


def _avoid(zones, lon=0.0, sign=1.0, held=None, lookahead=2000.0e3):
    """avoid_zones for one vehicle on the equator at ``lon`` heading east (psi = 0)."""
    from hgg.baselines.npc.route import avoid_zones

    x = np.zeros((1, 8))
    x[0, 1] = lon
    held = np.array([[-1.0, 0.0]]) if held is None else held
    out = avoid_zones(x, _ZoneSim(zones), np.array([sign]), np.array([True]), lookahead,
                      50.0e3, held)
    return float(out[0]), held


def test_keep_out_turns_away_from_a_zone_ahead_and_holds_until_abeam():
    """Heading east on the equator: a zone 1000 km ahead and 100 km north of the track is
    in the way (radius 300 km), so the bank turns right (-1), away from it; one south turns
    left (+1). The turn is held while the zone is ahead, even once the heading would clear
    it, and released once it is abeam."""
    d = 1000.0e3 / RE
    north = [(d, 100.0e3 / RE, 300.0e3)]
    s, held = _avoid(north, sign=1.0)
    assert s == -1.0 and held[0, 0] == 0 and held[0, 1] == -1.0
    assert _avoid([(d, -100.0e3 / RE, 300.0e3)], sign=-1.0)[0] == 1.0
    # held: the same zone, now 500 km off the track (it would not be in the way any more)
    far_off = [(d, 500.0e3 / RE, 300.0e3)]
    assert _avoid(far_off, sign=1.0, held=held.copy())[0] == -1.0
    assert _avoid(far_off, sign=1.0)[0] == 1.0  # not held: left as the corridor chose
    # abeam (the centre no longer ahead): released, the corridor's sign again
    s, h = _avoid(north, lon=d + 0.01, sign=1.0, held=held.copy())
    assert s == 1.0 and h[0, 0] == -1.0


def test_keep_out_leaves_zones_behind_beyond_reach_or_far_ahead_alone():
    d = 1000.0e3 / RE
    assert _avoid([(-d, 0.0, 300.0e3)], sign=1.0)[0] == 1.0  # behind
    assert _avoid([(d, 400.0e3 / RE, 300.0e3)], sign=1.0)[0] == 1.0  # 50 km beyond reach
    assert _avoid([(d, 0.0, 300.0e3)], sign=1.0, lookahead=900.0e3)[0] == 1.0  # too far ahead


def test_keep_out_changes_no_flight_without_zones():
    """Optim has no zones: the rule on and off fly the same episodes, byte for byte."""
    from hgg.baselines.npc import NPCConfig

    on = run_chunk(NPCController(), "Optim", 0, 2)
    off = run_chunk(NPCController(NPCConfig(zone_lookahead_m=0.0)), "Optim", 0, 2)
    assert pd.DataFrame(on).equals(pd.DataFrame(off))  # NaN route columns compare equal
