"""Route splines on the sphere (hgg.core.routes): the curve, psi_ref, range to go, cross-track,
waypoint gates and the route checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from hgg.core import geometry as geo
from hgg.core import routes as rt

RE = 6378.0e3
D2R = math.pi / 180.0
NONE = np.empty(0)


def _random_pairs(n, seed):
    """Start/target pairs over the whole globe, up to 89 deg latitude, 10 km to 170 deg apart."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        lon, tlon = rng.uniform(-math.pi, math.pi, 2)
        lat, tlat = rng.uniform(-89.0, 89.0, 2) * D2R
        d = geo.haversine(lon, lat, tlon, tlat, 1.0)
        if 10e3 / RE < d < 170.0 * D2R:
            out.append((lon, lat, tlon, tlat))
    return out


# -- no waypoints: the great circle --------------------------------------------------------------
def test_no_waypoints_heading_is_eq15():
    worst = 0.0
    for lon, lat, tlon, tlat in _random_pairs(3000, 0):
        got = rt.route_heading(lon, lat, NONE, NONE, tlon, tlat)
        worst = max(worst, abs(geo.wrap_angle(got - geo.reference_heading(lon, lat, tlon, tlat))))
    assert worst < 1e-9


def test_no_waypoints_range_is_great_circle_distance():
    for lon, lat, tlon, tlat in _random_pairs(500, 1):
        psi, d = rt.route_guidance(lon, lat, NONE, NONE, tlon, tlat, RE)
        assert d == pytest.approx(geo.haversine(lon, lat, tlon, tlat, RE), rel=1e-9, abs=1e-6)
        assert psi == pytest.approx(geo.reference_heading(lon, lat, tlon, tlat), abs=1e-9)


def test_waypoints_on_the_great_circle_leave_it_unchanged():
    # Knots in one plane through the centre keep the spline in that plane: the curve is the arc.
    for lon, lat, tlon, tlat in _random_pairs(50, 2):
        a = np.array(geo.unit_vector(lon, lat))
        b = np.array(geo.unit_vector(tlon, tlat))
        w = [np.array(geo.slerp(*a, *b, f)) for f in (0.3, 0.55)]
        wlon = np.array([math.atan2(p[1], p[0]) for p in w])
        wlat = np.array([math.asin(p[2]) for p in w])
        psi, d = rt.route_guidance(lon, lat, wlon, wlat, tlon, tlat, RE)
        assert psi == pytest.approx(geo.reference_heading(lon, lat, tlon, tlat), abs=1e-9)
        assert d == pytest.approx(geo.haversine(lon, lat, tlon, tlat, RE), rel=1e-9)


# -- the curve -----------------------------------------------------------------------------------
WLON = np.array([20.0, 45.0, 70.0]) * D2R
WLAT = np.array([12.0, 20.0, 8.0]) * D2R
ROUTE = (-5.0 * D2R, 2.0 * D2R, WLON, WLAT, 95.0 * D2R, -3.0 * D2R)


def test_spline_passes_through_waypoints_and_target():
    lon, lat = rt.sample_route(*ROUTE, 16)
    knots_lon = np.r_[ROUTE[0], WLON, ROUTE[4]]
    knots_lat = np.r_[ROUTE[1], WLAT, ROUTE[5]]
    np.testing.assert_allclose(lon[::16], knots_lon, atol=1e-12)
    np.testing.assert_allclose(lat[::16], knots_lat, atol=1e-12)


def test_numba_spline_equals_scipy_natural_spline():
    s, pts, m = rt.fit_route(*ROUTE)
    ref = CubicSpline(s, pts, bc_type="natural", axis=0)
    for q in np.linspace(0.0, s[-1], 257):
        got = np.array(rt.spline_point(s, pts, m, q))
        np.testing.assert_allclose(got[:3], ref(q), atol=1e-12)
        np.testing.assert_allclose(got[3:], ref(q, 1), atol=1e-12)
    np.testing.assert_allclose(m, ref(s, 2), atol=1e-11)


def test_tangent_continuous_at_the_knots():
    s, pts, m = rt.fit_route(*ROUTE)
    for q in s[1:-1]:
        left = np.array(rt.curve_point(s, pts, m, q - 1e-9))
        right = np.array(rt.curve_point(s, pts, m, q + 1e-9))
        np.testing.assert_allclose(left, right, atol=1e-8)
    # and the knot's own tangent is the same from the segment that ends there
    x = np.array(rt.spline_point(s, pts, m, s[2]))
    y = np.array(rt.spline_point(s, pts, m, s[2] + 1e-13))
    np.testing.assert_allclose(x[3:], y[3:], atol=1e-9)


def test_range_to_go_is_the_curve_length():
    _, d = rt.route_guidance(*ROUTE, RE)
    lon, lat = rt.sample_route(*ROUTE, 4096)
    poly = geo.haversine(lon[:-1], lat[:-1], lon[1:], lat[1:], RE).sum()
    assert d == pytest.approx(poly, rel=1e-7)
    assert d > geo.haversine(ROUTE[0], ROUTE[1], ROUTE[4], ROUTE[5], RE)


def test_heading_turns_toward_a_lateral_waypoint():
    lon, lat, tlon, tlat = 0.0, 0.0, 80.0 * D2R, 0.0
    north = rt.route_heading(lon, lat, np.array([40.0 * D2R]), np.array([15.0 * D2R]), tlon, tlat)
    south = rt.route_heading(lon, lat, np.array([40.0 * D2R]), np.array([-15.0 * D2R]), tlon, tlat)
    assert north > 0.1 and south == pytest.approx(-north, abs=1e-12)


def test_vehicle_on_a_waypoint_is_not_a_zero_leg():
    psi, d = rt.route_guidance(20.0 * D2R, 12.0 * D2R, WLON, WLAT, ROUTE[4], ROUTE[5], RE)
    psi2, d2 = rt.route_guidance(20.0 * D2R, 12.0 * D2R, WLON[1:], WLAT[1:], ROUTE[4], ROUTE[5], RE)
    assert math.isfinite(psi) and psi == pytest.approx(psi2, abs=1e-12) and d == pytest.approx(d2)


# -- cross-track ---------------------------------------------------------------------------------
@pytest.mark.parametrize("lat_km", [100.0, -250.0, 0.0])
def test_cross_track_of_the_equator_route(lat_km):
    got = rt.cross_track(30.0 * D2R, lat_km * 1e3 / RE, 0.0, 0.0, NONE, NONE, 80.0 * D2R, 0.0, RE)
    assert got == pytest.approx(lat_km * 1e3, abs=0.01)


def test_cross_track_zero_on_the_curve_and_signed():
    lon, lat = rt.sample_route(*ROUTE, 7)
    for plon, plat in zip(lon[1:-1:3], lat[1:-1:3], strict=True):
        assert abs(rt.cross_track(plon, plat, *ROUTE, RE)) < 0.5
    # a point north of the middle waypoint is left of the eastbound route, at most 1 deg off
    north = rt.cross_track(45.0 * D2R, 21.0 * D2R, *ROUTE, RE)
    assert 0.99 * RE * D2R < north <= RE * D2R
    assert rt.cross_track(45.0 * D2R, 19.0 * D2R, *ROUTE, RE) < 0.0
    # symmetric route: the tangent at the waypoint is due east, so 1 deg north is 1 deg off
    sym = (0.0, 0.0, np.array([40.0 * D2R]), np.array([15.0 * D2R]), 80.0 * D2R, 0.0, RE)
    assert rt.cross_track(40.0 * D2R, 16.0 * D2R, *sym) == pytest.approx(RE * D2R, abs=0.01)
    assert rt.cross_track(40.0 * D2R, 14.0 * D2R, *sym) == pytest.approx(-RE * D2R, abs=0.01)


# -- passing waypoints ---------------------------------------------------------------------------
def test_gate_of_a_straight_route_is_the_local_east():
    g = rt.waypoint_gates(0.0, 0.0, np.array([45.0 * D2R]), np.array([0.0]), 90.0 * D2R, 0.0)
    np.testing.assert_allclose(g[0], [-math.sin(45 * D2R), math.cos(45 * D2R), 0.0], atol=1e-12)


def test_waypoints_pass_in_order_by_gate():
    gates = rt.waypoint_gates(*ROUTE)
    assert rt.next_waypoint(ROUTE[0], ROUTE[1], gates, 0) == 0
    assert rt.next_waypoint(19.0 * D2R, 12.0 * D2R, gates, 0) == 0
    assert rt.next_waypoint(21.0 * D2R, 12.0 * D2R, gates, 0) == 1
    # missed by 8 deg to either side: passed just beyond the gate's great circle, not before
    w = np.array(geo.unit_vector(WLON[0], WLAT[0]))
    for side in (1.0, -1.0):
        abeam = math.cos(8 * D2R) * w + side * math.sin(8 * D2R) * np.cross(gates[0], w)
        for step, want in ((1e-4, 1), (-1e-4, 0)):
            p = abeam + step * gates[0]
            plon, plat = math.atan2(p[1], p[0]), math.asin(p[2] / np.linalg.norm(p))
            assert rt.next_waypoint(plon, plat, gates, 0) == want
    assert rt.next_waypoint(ROUTE[4], ROUTE[5], gates, 0) == 3
    # never goes back
    assert rt.next_waypoint(ROUTE[0], ROUTE[1], gates, 2) == 2
    wlon, wlat, g = rt.drop_passed(50.0 * D2R, 15.0 * D2R, WLON, WLAT, gates)
    np.testing.assert_array_equal(wlon, WLON[2:])
    np.testing.assert_array_equal(wlat, WLAT[2:])
    assert g.shape == (1, 3)


# -- route checks --------------------------------------------------------------------------------
def test_good_route_passes_the_checks():
    rt.check_route(*ROUTE)
    rt.check_route(0.0, 0.0, NONE, NONE, 1.0, 0.5)


@pytest.mark.parametrize(
    "wlon, wlat, match",
    [
        ([100.0], [0.0], "waypoint 0: beyond the target"),
        ([-10.0], [0.0], "waypoint 0: not ahead of the start"),
        ([50.0, 30.0], [5.0, 5.0], "waypoint 1: not beyond waypoint 0"),
        ([40.0], [95.0], "latitude beyond"),
        ([float("nan")], [0.0], "not finite"),
        ([40.0, 60.0], [1.0], "2 longitudes but 1 latitudes"),
        ([2.0, 4.0], [60.0, -60.0], "turns back"),
    ],
)
def test_bad_waypoints_are_refused(wlon, wlat, match):
    with pytest.raises(rt.RouteError, match=match):
        rt.check_route(0.0, 0.0, np.array(wlon) * D2R, np.array(wlat) * D2R, 90.0 * D2R, 0.0)


def test_antipodal_or_coincident_ends_are_refused():
    with pytest.raises(rt.RouteError, match="not antipodal"):
        rt.check_route(0.0, 0.0, NONE, NONE, math.pi, 0.0)
    with pytest.raises(rt.RouteError, match="distinct"):
        rt.check_route(0.3, 0.2, NONE, NONE, 0.3, 0.2)
    assert issubclass(rt.RouteError, ValueError)
