"""Routes in flight: the kernel's waypoints, zones and effort counters, the route scenarios, and
the refusal of routes that cannot be flown (the geometry itself: test_routes.py, test_zones.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.core.geometry import guidance, haversine
from hgg.core.routes import RouteError
from hgg.core.zones import NoFlyZone, check_zones
from hgg.envs import make_env
from hgg.envs.vec import GlideVecEnv
from hgg.model import kernel as kn
from hgg.model.params import ParameterError
from hgg.model.randomisation import nominal_episode, sample_episode
from hgg.model.route_draw import glide_bound_m, offset_point
from hgg.model.scenarios import ROUTE_SCENARIOS, ROUTE_VALIDATION_SCENARIOS, get_scenario
from hgg.model.sim import BatchSim

RE = 6378.0e3
D2R = math.pi / 180.0


def _fly(sim: BatchSim, action=(0.0, 0.0), steps: int = 2000) -> dict:
    a = np.tile(np.asarray(action, dtype=float), (sim.n, 1))
    for _ in range(steps):
        sim.step(a)
        if sim.TERM[0] or sim.TRUNC[0]:
            return sim.end_info(0)
    raise AssertionError("episode did not end")


def test_without_a_route_the_observation_is_eq15_bit_for_bit():
    """No waypoints: the kernel observes the great-circle guidance of Eqs. 15-18 exactly (the
    route code is not on the path), so the paper's episodes are unchanged."""
    s = get_scenario("ICV")
    sim = BatchSim(s, 1)
    ep = sample_episode(np.random.default_rng(4), s)
    assert ep.waypoints == () and ep.zones == ()
    sim.load(0, ep)
    sim.observe(np.array([0]))
    x = sim.X[0]
    d, psi_err, _g, h_err, ve, vn, vu = guidance(
        x[kn.S_R], x[kn.S_THETA], x[kn.S_PHI], x[kn.S_V], x[kn.S_GAMMA], x[kn.S_PSI],
        ep.target_lon, ep.target_lat, RE, 25.0e3, ep.v_init, 1500.0, 2000.0e3)
    want = np.array([ve, vn, vu, d, x[kn.S_V], psi_err, h_err, x[kn.S_ALPHA], x[kn.S_SIGMA]],
                    dtype=np.float32)
    np.testing.assert_array_equal(sim.OBS[0], want)
    assert sim.P[0, kn.P_NWP] == 0 and sim.P[0, kn.P_NZONE] == 0


def test_lateral_route_starts_along_the_spline_and_observes_its_range():
    s = get_scenario("Lateral-25%")
    env = make_env(s, enforce_constraints=False)
    obs, info = env.reset(seed=11)
    ep = env.unwrapped.episode
    assert len(ep.waypoints) == 1
    # the range to go is the curve's, longer than the great circle's by the detour
    gc = haversine(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, RE)
    assert obs[3] > gc * 1.05
    # the initial heading error is Table 1's, about the route's heading
    assert abs(obs[5]) < 0.11 * D2R


def test_waypoint_offset_is_a_fraction_of_the_range_to_one_side():
    lon0, lat0, tlon, tlat = 0.0, 0.0, 60.0 * D2R, 0.0
    lon, lat = offset_point(lon0, lat0, tlon, tlat, 0.5, 600.0e3, RE)
    assert lon == pytest.approx(30.0 * D2R, abs=1e-12)
    assert lat * RE == pytest.approx(600.0e3, rel=1e-12)  # north: left of an eastward track


def test_a_zone_on_the_track_is_entered_counted_and_ends_a_training_episode():
    """A zone the flight goes through (no waypoints around it, so nothing steers clear):
    the entry sets the zone bit, counts as a violation, and the clearance goes negative."""
    s = get_scenario("Ideal")
    ep = nominal_episode(s)
    lon, lat = offset_point(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, 0.1, 0.0, RE)
    zoned = ep.replace(zones=(NoFlyZone(lon, lat, 300.0e3),))
    for enforce, reason in ((False, None), (True, "constraint_violation")):
        sim = BatchSim(s.replace(enforce_constraints=enforce), 1)
        sim.load(0, zoned)
        end = _fly(sim)
        assert end["violations"]["zone"] and end["violation"]
        if reason:
            assert end["route"]["zone_clearance_m"] < 0.0  # ended at the entry
            assert end["end_reason"] == reason
        else:
            assert end["route"]["zone_clearance_m"] < -200.0e3  # through the middle
    clear = ep.replace(zones=(NoFlyZone(*offset_point(ep.state0[1], ep.state0[2], ep.target_lon,
                                                      ep.target_lat, 0.1, 400.0e3, RE), 100.0e3),))
    sim = BatchSim(s, 1)
    sim.load(0, clear)
    end = _fly(sim)
    assert not end["violations"]["zone"]
    assert 250.0e3 < end["route"]["zone_clearance_m"] < 350.0e3  # 400 km off, radius 100 km


def test_waypoints_are_passed_in_order_with_their_cross_track():
    """Flown wings-level from the start along its great circle, a route with waypoints on that
    great circle is passed in order, at cross-track errors of a few km at most."""
    s = get_scenario("Ideal")
    ep = nominal_episode(s)
    x0 = ep.state0
    wps = tuple(offset_point(x0[1], x0[2], ep.target_lon, ep.target_lat, f, 0.0, RE)
                for f in (0.2, 0.4))
    sim = BatchSim(s.replace(enforce_constraints=False), 1)
    sim.load(0, ep.replace(waypoints=wps))
    for _ in range(400):
        sim.step(np.zeros((1, 2)))
        if sim.ACC[0, kn.A_NEXT_WP] >= 2:
            break
    r = sim.route_info(0)
    assert r["waypoints_passed"] == 2
    assert all(abs(v) < 20.0e3 for v in r["xtrack_m"])


def test_bank_reversals_are_counted_with_a_dead_band():
    s = get_scenario("Ideal").replace(lag_s=0.0)
    sim = BatchSim(s, 1)
    sim.load(0, nominal_episode(s))
    for k in range(12):  # +10 deg/s for 10 s, then -10 deg/s for 20 s: one reversal
        sim.step(np.array([[1.0 if k < 2 else -1.0, 0.0]]))
    assert sim.route_info(0)["bank_reversals"] == 1
    assert sim.route_info(0)["bank_rate_rms_deg_s"] == pytest.approx(10.0, rel=1e-6)


@pytest.mark.parametrize("name", ROUTE_SCENARIOS + ROUTE_VALIDATION_SCENARIOS
                         + ("Train-Routes", "Train-Routes-8%"))
def test_route_scenarios_draw_valid_routes(name):
    s = get_scenario(name)
    for seed in range(20):
        ep = sample_episode(np.random.default_rng(seed), s)
        assert len(ep.waypoints) <= kn.MAX_WP and len(ep.zones) <= kn.MAX_ZONES


def test_global_targets_lie_at_the_range_and_any_bearing():
    s = get_scenario("Global")
    bearings, ranges, tops = [], [], []
    for seed in range(200):
        ep = sample_episode(np.random.default_rng(seed), s)
        lon, lat = ep.state0[1], ep.state0[2]
        ranges.append(haversine(lon, lat, ep.target_lon, ep.target_lat, RE))
        bearings.append(math.atan2(math.sin(ep.target_lon - lon) * math.cos(ep.target_lat),
                                   math.cos(lat) * math.sin(ep.target_lat)
                                   - math.sin(lat) * math.cos(ep.target_lat)
                                   * math.cos(ep.target_lon - lon)))
        tops.append(abs(lat))
    assert 6000.0e3 - 1.0 <= min(ranges) and max(ranges) <= 9500.0e3 + 1.0
    assert np.histogram(np.mod(bearings, 2 * math.pi), bins=4)[0].min() > 20
    assert max(tops) <= 70.0 * D2R


def test_a_zone_over_the_start_or_target_is_refused_before_flight():
    s = get_scenario("Ideal")
    ep = nominal_episode(s)
    for lon, lat, where in ((ep.state0[1], ep.state0[2], "start"),
                            (ep.target_lon, ep.target_lat, "target")):
        bad = s.replace(zones_deg=(math.degrees(lon), math.degrees(lat), 200.0))
        with pytest.raises(RouteError, match=f"covers the {where}"):
            make_env(bad)
        with pytest.raises(RouteError, match=f"covers the {where}"):
            GlideVecEnv(2, bad)


def test_a_negative_zone_radius_is_refused():
    with pytest.raises(ParameterError, match="radius .* must be positive"):
        get_scenario("Ideal", {"zones_deg": [50.0, 0.0, -100.0]})
    with pytest.raises(RouteError, match="radius must be positive"):
        check_zones(0.0, 0.0, 1.0, 0.0, [NoFlyZone(0.5, 0.2, -1.0)], RE)


def test_a_waypoint_beyond_the_target_is_refused():
    s = get_scenario("Ideal")
    ep = nominal_episode(s)
    lon, lat = offset_point(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, 1.1, 0.0, RE)
    with pytest.raises(RouteError, match="beyond the target"):
        make_env(s.replace(waypoints_deg=(math.degrees(lon), math.degrees(lat))))


def test_a_route_longer_than_the_glider_can_fly_is_refused():
    """With a 900 s time limit the glider's reach (its bound, flown due east) is shorter than
    a 25 % divert on 8000 km (about 8900 km)."""
    s = get_scenario("Ideal").replace(max_time_s=900.0)
    bound = glide_bound_m(s)
    assert 5000.0e3 < bound < 8000.0e3
    ep = nominal_episode(s)
    lon, lat = offset_point(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, 0.5,
                            2000.0e3, RE)
    with pytest.raises(RouteError, match="the glider can fly"):
        make_env(s.replace(waypoints_deg=(math.degrees(lon), math.degrees(lat))))


def test_route_overrides_are_checked():
    with pytest.raises(ParameterError, match="lateral_at"):
        get_scenario("Optim", {"lateral_at": [0.6, 0.4]})
    with pytest.raises(ParameterError, match="kind_weights"):
        get_scenario("Optim", {"lateral_at": [0.5], "zone_count": 1})
    s = get_scenario("Optim", {"lateral_at": [0.3, 0.6], "lateral_offset": [0.1, 0.1]})
    assert s.route.lateral_at == (0.3, 0.6)


def test_a_route_and_its_mirror_image_observe_the_same_in_the_mirror_frame():
    """The mirror frame negates the waypoints' latitudes with the state's: a route and its
    mirror image (south of the equator) observe the same, step for step, under one action
    sequence."""
    from hgg.envs.glide import GlideEnv

    x0 = (RE + 90.0e3, 0.3, 10.0 * D2R, 7400.0, -0.5 * D2R, 5.0 * D2R, 40.0 * D2R, 0.0)
    tlon, tlat = 0.3 + 7.0e6 / RE, 14.0 * D2R
    wp = offset_point(x0[1], x0[2], tlon, tlat, 0.5, 700.0e3, RE)

    def env(sign: float):
        e = GlideEnv("Ideal", overrides={"mirror_frame": True, "velocity_error_frame": "track"},
                     enforce_constraints=False)
        e.reset(seed=0)
        x = list(x0)
        x[2], x[5] = sign * x[2], sign * x[5]
        ep = e.episode.replace(state0=tuple(x), target_lon=tlon, target_lat=sign * tlat,
                               divert_lon=tlon, divert_lat=sign * tlat, v_init=7400.0,
                               waypoints=((wp[0], sign * wp[1]),))
        obs, _ = e.set_episode(ep)
        return e, obs

    (a, oa), (b, ob) = env(1.0), env(-1.0)
    assert abs(oa[5]) > 1e-3  # the route bends: a heading error to observe
    np.testing.assert_allclose(ob, oa, rtol=1e-6, atol=1e-3)
    rng = np.random.default_rng(5)
    for _ in range(60):
        act = rng.uniform(-1, 1, size=2).astype(np.float32)
        oa, *_ = a.step(act)
        ob, *_ = b.step(act)
        np.testing.assert_allclose(ob, oa, rtol=1e-6, atol=1e-3)
