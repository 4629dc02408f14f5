"""Guidance geometry of Sec. IV.A: great circles, slerp, reference heading/flight path/speed,
the velocity-field error, and the mission placement of Table 1."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium.utils import seeding
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from hgg.core import geometry as geo
from hgg.model.randomisation import nominal_episode, sample_episode, sample_initial_conditions
from hgg.model.scenarios import get_scenario

RE = 6378.0e3
D2R = math.pi / 180.0


# -- reference heading ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "lon, lat, tlon, tlat, psi",
    [
        (0.0, 0.0, 10.0, 0.0, 0.0),  # due east
        (0.0, 0.0, 0.0, 10.0, 90.0),  # due north
        (0.0, 0.0, 0.0, -10.0, -90.0),  # due south
        (20.0, 30.0, 20.0, 50.0, 90.0),  # north along a meridian, off the equator
        (20.0, -30.0, 20.0, -60.0, -90.0),
        (170.0, 0.0, -170.0, 0.0, 0.0),  # east across the date line
    ],
)
def test_reference_heading_cardinal(lon, lat, tlon, tlat, psi):
    got = geo.reference_heading(lon * D2R, lat * D2R, tlon * D2R, tlat * D2R)
    assert got == pytest.approx(psi * D2R, abs=1e-9)


def test_reference_heading_due_west():
    got = geo.reference_heading(0.0, 0.0, -10 * D2R, 0.0)
    assert abs(abs(got) - math.pi) < 1e-9


def test_reference_heading_east_at_latitude_starts_north_of_east():
    # a great circle between two points on the 45 deg N parallel bulges poleward
    got = geo.reference_heading(0.0, 45 * D2R, 20 * D2R, 45 * D2R)
    assert 0.0 < got < math.pi / 2


@settings(max_examples=200, deadline=None)
@given(
    lon=st.floats(-math.pi, math.pi), lat=st.floats(-85 * D2R, 85 * D2R),
    tlon=st.floats(-math.pi, math.pi), tlat=st.floats(-85 * D2R, 85 * D2R),
)
def test_reference_heading_equals_initial_great_circle_course(lon, lat, tlon, tlat, gc_distance,
                                                               gc_bearing, wrap):
    d = gc_distance(lon, lat, tlon, tlat)
    assume(10e3 < d < math.pi * RE - 10e3)  # course undefined for coincident/antipodal points
    got = geo.reference_heading(lon, lat, tlon, tlat)
    assert abs(wrap(got - gc_bearing(lon, lat, tlon, tlat))) < 1e-7


# -- slerp -------------------------------------------------------------------------------------------
def _unit(lon, lat):
    return np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])


@pytest.mark.parametrize("a, b", [((0.1, 0.2), (1.0, -0.5)), ((0.0, 0.0), (math.pi / 2, 0.0)),
                                  ((2.0, 1.3), (-2.5, -1.2))])
def test_slerp_end_points_and_unit_norm(a, b):
    va, vb = _unit(*a), _unit(*b)
    np.testing.assert_allclose(geo.slerp(*va, *vb, 0.0), va, atol=1e-14)
    np.testing.assert_allclose(geo.slerp(*va, *vb, 1.0), vb, atol=1e-12)
    w = math.acos(va @ vb)
    for f in (1e-3, 0.25, 0.5, 0.9):
        v = np.array(geo.slerp(*va, *vb, f))
        assert np.linalg.norm(v) == pytest.approx(1.0, abs=1e-12)
        # a fraction f of the arc from a, the rest from b
        assert math.acos(min(1.0, v @ va)) == pytest.approx(f * w, abs=1e-7)
        assert math.acos(min(1.0, v @ vb)) == pytest.approx((1 - f) * w, abs=1e-7)
        # stays in the great-circle plane of a and b
        assert abs(np.cross(va, vb) @ v) < 1e-12


def test_slerp_vectorised():
    a = np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([0.0, 0.0])
    b = np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0])
    x, y, z = geo.slerp(*a, *b, 0.5)
    s = math.sqrt(0.5)
    np.testing.assert_allclose(x, [s, 0.0], atol=1e-14)
    np.testing.assert_allclose(y, [s, s], atol=1e-14)
    np.testing.assert_allclose(z, [0.0, s], atol=1e-14)


# -- Haversine ------------------------------------------------------------------------------------------
def test_haversine_known_distances():
    quarter = math.pi * RE / 2
    assert geo.haversine(0.0, 0.0, 0.0, math.pi / 2, RE) == pytest.approx(quarter, rel=1e-14)
    assert geo.haversine(0.3, 0.0, 0.3 + math.pi / 2, 0.0, RE) == pytest.approx(quarter, rel=1e-14)
    assert geo.haversine(0.0, 0.0, math.pi, 0.0, RE) == pytest.approx(math.pi * RE, rel=1e-12)
    assert geo.haversine(1.0, 0.5, 1.0, 0.5, RE) == 0.0
    # one degree of latitude on this sphere: 6378 km * pi / 180 = 111.3 km
    assert geo.haversine(0.2, 0.1, 0.2, 0.1 + D2R, RE) == pytest.approx(111317.0996, rel=1e-8)


@settings(max_examples=200, deadline=None)
@given(
    lon1=st.floats(-math.pi, math.pi), lat1=st.floats(-85 * D2R, 85 * D2R),
    lon2=st.floats(-math.pi, math.pi), lat2=st.floats(-85 * D2R, 85 * D2R),
)
@example(lon1=0.0, lat1=0.0, lon2=3.1415926535897927, lat2=1e-08)  # nearly antipodal
def test_haversine_symmetric_and_matches_vector_formula(lon1, lat1, lon2, lat2, gc_distance):
    d12 = geo.haversine(lon1, lat1, lon2, lat2, RE)
    d21 = geo.haversine(lon2, lat2, lon1, lat1, RE)
    assert d12 == pytest.approx(d21, rel=1e-12, abs=1e-6)
    # Near antipodal points the Haversine's a = sin^2(...) + ... rounds to 1 and the formula
    # loses half its digits: the error grows to about R sqrt(2 eps) = 0.13 m there (and such
    # points are 20,000 km apart, far beyond any mission). Elsewhere it is exact to 1 mm.
    antipodal = gc_distance(lon1, lat1, lon2, lat2) > 0.999 * math.pi * RE
    assert d12 == pytest.approx(gc_distance(lon1, lat1, lon2, lat2), rel=1e-9,
                                abs=0.2 if antipodal else 1e-3)
    assert 0.0 <= d12 <= math.pi * RE * (1 + 1e-12)


# -- reference flight path and speed (Eqs. 17-18a) ----------------------------------------------
def test_reference_flight_path_sign_and_values():
    # start of a mission: 75 km above the target altitude, 8000 km away -> -0.537 deg
    g0 = geo.reference_flight_path(75e3, 8000e3)
    assert g0 < 0
    assert g0 == pytest.approx(-math.atan(75.0 / 8000.0), rel=1e-14)
    assert g0 / D2R == pytest.approx(-0.5371, abs=1e-4)
    assert geo.reference_flight_path(-1e3, 10e3) > 0  # below the target: climb
    assert geo.reference_flight_path(0.0, 5e3) == 0.0
    # directly above the target: straight down, no domain error where arcsin(dh/d) would fail
    assert geo.reference_flight_path(5e3, 0.0) == pytest.approx(-math.pi / 2)
    assert geo.reference_flight_path(50e3, 1e3) == pytest.approx(-math.atan(50.0), rel=1e-14)


def test_reference_speed_end_values():
    vi, vt, tau = 7450.0, 1500.0, 2000e3
    assert geo.reference_speed(0.0, vi, vt, tau) == vt
    assert geo.reference_speed(1e9, vi, vt, tau) == pytest.approx(vi, rel=1e-12)
    assert geo.reference_speed(tau, vi, vt, tau) == pytest.approx(vt + (vi - vt) * (1 - 1 / math.e))
    # at the initial 8000 km: 1500 + 5950 (1 - e^-4) = 7341.0 m/s
    assert geo.reference_speed(8000e3, vi, vt, tau) == pytest.approx(7341.0220, abs=1e-3)
    d = np.linspace(0, 8000e3, 50)
    assert np.all(np.diff(geo.reference_speed(d, vi, vt, tau)) > 0)


def test_velocity_enu():
    np.testing.assert_allclose(geo.velocity_enu(100.0, 0.0, 0.0), (100.0, 0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(geo.velocity_enu(100.0, 0.0, math.pi / 2), (0.0, 100.0, 0.0),
                               atol=1e-12)
    np.testing.assert_allclose(geo.velocity_enu(100.0, math.pi / 2, 0.3), (0.0, 0.0, 100.0),
                               atol=1e-12)
    np.testing.assert_allclose(geo.velocity_enu(100.0, -math.pi / 6, math.pi),
                               (-100 * math.sqrt(3) / 2, 0.0, -50.0), atol=1e-12)


def test_wrap_angle():
    np.testing.assert_allclose(geo.wrap_angle(np.array([0.0, 3 * math.pi / 2, -3 * math.pi / 2,
                                                        2 * math.pi + 0.1])),
                               [0.0, -math.pi / 2, math.pi / 2, 0.1], atol=1e-12)
    assert geo.wrap_angle(math.pi) == pytest.approx(-math.pi)


# -- guidance (Eqs. 15-18 together) ---------------------------------------------------------------
GUID = dict(radius=RE, h_targ=25e3, v_init=7450.0, v_targ=1500.0, tau=2000e3)


def _guid(R, lon, lat, V, gamma, psi, tlon, tlat):
    return geo.guidance(R, lon, lat, V, gamma, psi, tlon, tlat, *GUID.values())


def test_guidance_zero_error_on_the_reference():
    d = 10 * D2R * RE  # target 10 deg due east on the equator
    dh = 40e3
    v_ref = 1500.0 + 5950.0 * (1 - math.exp(-d / 2000e3))
    g_ref = -math.atan2(dh, d)
    out = _guid(RE + 25e3 + dh, 0.0, 0.0, v_ref, g_ref, 0.0, 10 * D2R, 0.0)
    dist, psi_err, gamma_err, h_err, ve, vn, vu = out
    assert dist == pytest.approx(d, rel=1e-12)
    assert psi_err == pytest.approx(0.0, abs=1e-12)
    assert gamma_err == pytest.approx(0.0, abs=1e-15)
    assert h_err == pytest.approx(dh, abs=1e-8)
    np.testing.assert_allclose((ve, vn, vu), 0.0, atol=1e-9)


def test_guidance_errors_by_hand():
    # vehicle flies due north at 3000 m/s, level, target due east: psi_err = +90 deg and
    # v_err = (0, 3000, 0) - V_ref (cos g_ref, 0, sin g_ref)
    d = 5 * D2R * RE
    dh = 10e3
    out = _guid(RE + 25e3 + dh, 0.0, 0.0, 3000.0, 0.0, math.pi / 2, 5 * D2R, 0.0)
    _, psi_err, gamma_err, _, ve, vn, vu = out
    v_ref = 1500.0 + 5950.0 * (1 - math.exp(-d / 2000e3))
    g_ref = -math.atan2(dh, d)
    assert psi_err == pytest.approx(math.pi / 2, abs=1e-9)
    assert gamma_err == pytest.approx(-g_ref, rel=1e-12)
    np.testing.assert_allclose((ve, vn, vu), (-v_ref * math.cos(g_ref), 3000.0,
                                              -v_ref * math.sin(g_ref)), atol=1e-6)


def test_guidance_heading_error_wraps():
    # heading 179 deg towards a target due west (-180 deg): error +1 deg, not -359 deg
    out = _guid(RE + 50e3, 0.0, 0.0, 3000.0, 0.0, -179 * D2R, -5 * D2R, 0.0)
    assert out[1] == pytest.approx(1 * D2R, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(
    alt=st.floats(10e3, 120e3), lon=st.floats(-math.pi, math.pi),
    lat=st.floats(-85 * D2R, 85 * D2R), V=st.floats(1000.0, 8000.0),
    gamma=st.floats(-30 * D2R, 30 * D2R), psi=st.floats(-math.pi, math.pi),
    tlon=st.floats(-math.pi, math.pi), tlat=st.floats(-85 * D2R, 85 * D2R),
)
def test_guidance_finite_in_envelope(alt, lon, lat, V, gamma, psi, tlon, tlat):
    out = _guid(RE + alt, lon, lat, V, gamma, psi, tlon, tlat)
    assert np.isfinite(out).all(), out
    assert -math.pi <= out[1] < math.pi


def test_guidance_finite_at_degenerate_points():
    for tlon, tlat in [(0.3, 0.2), (0.3 + 1e-12, 0.2), (0.3 + math.pi, -0.2)]:
        out = _guid(RE + 30e3, 0.3, 0.2, 2000.0, 0.0, 0.0, tlon, tlat)
        assert np.isfinite(out).all(), (tlon, tlat, out)


# -- mission placement (Table 1) ------------------------------------------------------------------
@pytest.mark.parametrize("name, d_init", [("Optim", 8000e3), ("Short", 6500e3), ("ICV", 8000e3)])
def test_sampled_missions_start_at_d_init(name, d_init, gc_distance, gc_bearing, wrap):
    s = get_scenario(name)
    for seed in range(200):
        rng, _ = seeding.np_random(seed)
        ep = sample_episode(rng, s)
        lon, lat, psi = ep.state0[1], ep.state0[2], ep.state0[5]
        assert gc_distance(lon, lat, ep.target_lon, ep.target_lat) == pytest.approx(d_init,
                                                                                    abs=1.0)
        assert geo.haversine(lon, lat, ep.target_lon, ep.target_lat, RE) == pytest.approx(
            d_init, abs=1.0)
        assert ep.target_lon > lon  # target east of the start
        # initial heading along the great circle, plus at most 0.1 deg of heading error
        herr = wrap(psi - gc_bearing(lon, lat, ep.target_lon, ep.target_lat))
        assert abs(herr) <= 0.1 * D2R + 1e-9


def test_short_missions_from_high_latitudes_are_all_feasible():
    # At 6500 km (58.4 deg of arc) a start at 30 deg north cannot reach a target at 30 deg
    # south; the sampler must draw the target latitude within reach rather than fail.
    s = get_scenario("Short")
    reach = 6500e3 / RE / D2R
    starts = 0
    for seed in range(6000):
        rng, _ = seeding.np_random(seed)
        ep = sample_episode(rng, s)
        lat0, tlat = ep.state0[2] / D2R, ep.target_lat / D2R
        assert -30.0 <= tlat <= 30.0
        assert abs(tlat - lat0) <= reach
        starts += lat0 > 29.0
    assert starts > 0  # the corner that used to fail was sampled


def test_nominal_episode_of_ideal():
    ep = nominal_episode(get_scenario("Ideal"))
    R, lon, lat, V, gamma, psi, alpha, sigma = ep.state0
    assert (R, lon, lat, V) == (RE + 100e3, 25 * D2R, 0.0, 7450.0)
    assert gamma == pytest.approx(-0.5 * D2R)
    assert (alpha, sigma) == (40 * D2R, 0.0)
    # on the equator with the target on the equator: due east, 8000 km / R_E radians away
    assert psi == pytest.approx(0.0, abs=1e-12)
    assert ep.target_lat == 0.0
    assert ep.target_lon == pytest.approx(25 * D2R + 8000e3 / RE, rel=1e-12)


def test_target_longitude_infeasible_is_nan():
    # from the equator, no point at 89 deg latitude is only 8000 km (72 deg of arc) away
    assert math.isnan(geo.target_longitude(0.0, 0.0, 89 * D2R, 8000e3, RE))


def test_initial_conditions_sampler_only_changes_the_flight():
    s = get_scenario("ICV")
    rng, _ = seeding.np_random(3)
    base = nominal_episode(s)
    ep = sample_initial_conditions(rng, s, base)
    assert ep.state0 != base.state0
    assert (ep.mass_kg, ep.lift_scale, ep.gain_bank) == (base.mass_kg, 1.0, 1.0)
