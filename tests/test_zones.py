"""No-fly zones (hgg.core.zones): clearance hand cases, entry, track clearance, the checks and
the tangent-waypoint planner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.core import geometry as geo
from hgg.core import routes as rt
from hgg.core import zones as zn

RE = 6378.0e3
D2R = math.pi / 180.0


# -- clearance -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "lon_km, lat_km, want_km",
    [
        (0.0, 0.0, -100.0),  # at the centre
        (300.0, 0.0, 200.0),  # east along the equator
        (0.0, -250.0, 150.0),  # south along the meridian
        (0.0, 100.0, 0.0),  # on the edge
    ],
)
def test_clearance_hand_cases(lon_km, lat_km, want_km):
    got = zn.clearance(lon_km * 1e3 / RE, lat_km * 1e3 / RE, 0.0, 0.0, 100e3, RE)
    assert got == pytest.approx(want_km * 1e3, abs=1e-6)


def test_inside_is_strict_and_vectorised():
    lon = np.array([0.0, 50e3, 99.9e3, 100e3, 100.1e3]) / RE
    got = zn.inside(lon, np.zeros(5), 0.0, 0.0, 100e3, RE)
    np.testing.assert_array_equal(got, [True, True, True, False, False])


def test_clearance_off_the_equator():
    # 60 deg north, 10 deg of longitude apart: the spherical law of cosines by hand
    d = math.acos(math.sin(60 * D2R) ** 2 + math.cos(60 * D2R) ** 2 * math.cos(10 * D2R)) * RE
    got = zn.clearance(10 * D2R, 60 * D2R, 0.0, 60 * D2R, 200e3, RE)
    assert got == pytest.approx(d - 200e3, abs=1e-6)


def test_distance_to_an_arc():
    a = geo.unit_vector(0.0, 0.0)
    b = geo.unit_vector(40 * D2R, 0.0)
    above = geo.unit_vector(20 * D2R, 5 * D2R)  # foot inside the arc: 5 deg
    beyond = geo.unit_vector(50 * D2R, 0.0)  # past the end: 10 deg to b
    below_end = geo.unit_vector(-3 * D2R, 4 * D2R)  # before the start: distance to a
    assert zn.arc_to_segment(*above, *a, *b) == pytest.approx(5 * D2R, abs=1e-12)
    assert zn.arc_to_segment(*beyond, *a, *b) == pytest.approx(10 * D2R, abs=1e-12)
    assert zn.arc_to_segment(*below_end, *a, *b) == pytest.approx(
        geo.haversine(-3 * D2R, 4 * D2R, 0.0, 0.0, 1.0), abs=1e-12)


def test_track_clearance_catches_an_entry_between_samples():
    # Two samples 40 deg apart, straight through a zone at the middle: entered by its radius.
    lon, lat = np.array([0.0, 40 * D2R]), np.array([0.0, 0.0])
    clon, clat, zr = np.array([20 * D2R, 20 * D2R]), np.array([0.0, 3 * D2R]), np.array([150e3, 150e3])
    got = zn.track_clearance(lon, lat, clon, clat, zr, RE)
    assert got[0] == pytest.approx(-150e3, abs=1e-6)
    assert got[1] == pytest.approx(3 * D2R * RE - 150e3, abs=1e-6)


# -- checks --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "zone, match",
    [
        (zn.NoFlyZone(45 * D2R, 0.0, -10e3), "radius must be positive"),
        (zn.NoFlyZone(45 * D2R, 0.0, float("nan")), "radius must be positive"),
        (zn.NoFlyZone(1 * D2R, 0.0, 200e3), "covers the start"),
        (zn.NoFlyZone(89 * D2R, 0.5 * D2R, 200e3), "covers the target"),
        (zn.NoFlyZone(45 * D2R, 2.0, 200e3), "bad centre"),
    ],
)
def test_bad_zones_are_refused(zone, match):
    with pytest.raises(rt.RouteError, match=match):
        zn.check_zones(0.0, 0.0, 90 * D2R, 0.0, [zone], RE)
    with pytest.raises(rt.RouteError, match=match):
        zn.plan_route(0.0, 0.0, 90 * D2R, 0.0, [zone], RE)


# -- planner -------------------------------------------------------------------------------------
def test_zone_on_the_midpoint_gives_two_tangent_waypoints():
    """Route along the equator, zone centred on its midpoint: hand-derived waypoints.

    The centre is on the great circle, so the detour goes left (north). P is rho due north of
    the centre; the waypoints are rho tan(beta) = rho (beta = 45 deg) west and east of P along
    the great circle tangent at P. In the right spherical triangle centre-P-waypoint,
    cos d = cos(rho) cos(rho) and tan(A) = tan(rho) / sin(rho), A the bearing from north.
    """
    margin = 50e3
    zone = zn.NoFlyZone(45 * D2R, 0.0, 300e3)
    wlon, wlat = zn.plan_route(0.0, 0.0, 90 * D2R, 0.0, [zone], RE, margin=margin)
    rho = (300e3 + margin) / RE
    d = math.acos(math.cos(rho) ** 2)
    bearing = math.atan2(math.tan(rho), math.sin(rho))
    lat = math.asin(math.sin(d) * math.cos(bearing))
    dlon = math.atan2(math.sin(bearing) * math.sin(d), math.cos(d))
    np.testing.assert_allclose(wlon, [45 * D2R - dlon, 45 * D2R + dlon], atol=1e-12)
    np.testing.assert_allclose(wlat, [lat, lat], atol=1e-12)
    dist = geo.haversine(wlon, wlat, zone.lon, zone.lat, RE)
    np.testing.assert_allclose(dist, d * RE, rtol=1e-12)


def test_planner_passes_on_the_side_away_from_the_centre():
    for clat, sign in ((0.7, -1.0), (-0.7, 1.0)):
        zone = zn.NoFlyZone(40 * D2R, clat * D2R, 300e3)
        wlon, wlat = zn.plan_route(0.0, 0.0, 80 * D2R, 0.0, [zone], RE)
        assert len(wlon) == 2 and np.all(np.sign(wlat) == sign)


def test_no_blocking_zone_no_waypoints():
    far = zn.NoFlyZone(40 * D2R, 10 * D2R, 300e3)  # 1100 km off the route
    wlon, wlat = zn.plan_route(0.0, 0.0, 80 * D2R, 0.0, [far], RE)
    assert wlon.size == 0 and wlat.size == 0
    assert zn.plan_route(0.0, 0.0, 80 * D2R, 0.0, [], RE)[0].size == 0


def _random_missions(n, seed):
    """Start anywhere within +-70 deg, 6000-9500 km, 1-2 zones of 150-400 km near the great
    circle between 30 % and 70 % of the way."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        lon0, lat0 = rng.uniform(-math.pi, math.pi), rng.uniform(-70, 70) * D2R
        brg, dist = rng.uniform(0, 2 * math.pi), rng.uniform(6000e3, 9500e3) / RE
        s = np.array(geo.unit_vector(lon0, lat0))
        e_, n_ = np.array(geo.east_north(lon0, lat0)).reshape(2, 3)
        t = math.cos(dist) * s + math.sin(dist) * (math.cos(brg) * e_ + math.sin(brg) * n_)
        left = np.cross(s, t) / np.linalg.norm(np.cross(s, t))
        zones = []
        fracs = [0.5] if rng.random() < 0.5 else [0.35, 0.65]
        for f in fracs:
            c = np.array(geo.slerp(*s, *t, f + rng.uniform(-0.05, 0.05)))
            c = c + rng.uniform(-150e3, 150e3) / RE * left
            c /= np.linalg.norm(c)
            zones.append(zn.NoFlyZone(math.atan2(c[1], c[0]), math.asin(c[2]), rng.uniform(150e3, 400e3)))
        yield lon0, lat0, math.atan2(t[1], t[0]), math.asin(t[2]), zones


@pytest.mark.parametrize("margin", [50e3, 20e3])
def test_planned_routes_clear_the_zones_by_the_margin(margin):
    worst = np.inf
    for lon0, lat0, tlon, tlat, zones in _random_missions(40, 3):
        wlon, wlat = zn.plan_route(lon0, lat0, tlon, tlat, zones, RE, margin=margin)
        assert wlon.size >= 2  # every zone here blocks the great circle
        rt.check_route(lon0, lat0, wlon, wlat, tlon, tlat)
        lon, lat = rt.sample_route(lon0, lat0, wlon, wlat, tlon, tlat, 512)
        worst = min(worst, zn.track_clearance(lon, lat, *zn.zone_arrays(zones), RE).min())
    assert worst >= margin - 200.0


def test_planner_refuses_a_bad_margin():
    with pytest.raises(rt.RouteError, match="margin"):
        zn.plan_route(0.0, 0.0, 80 * D2R, 0.0, [], RE, margin=-1.0)
