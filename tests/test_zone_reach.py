"""The no-fly-zone problem of the zone reachability study (hgg.baselines.lqr.zone_problem).

Hand cases for the geometry and the zone parameters, then one coarse program (20 intervals
per phase): a zone laid across the great circle, which the unconstrained glide flies through
and the constrained one flies round, on the side away from the zone's centre.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.baselines.lqr import zone_problem as zp
from hgg.baselines.lqr.model import mission_scenario
from hgg.core.geometry import unit_vector
from hgg.core.zones import NoFlyZone
from hgg.experiments.zone_reach import geometry
from hgg.model import kernel as kn
from hgg.model.randomisation import nominal_episode
from hgg.model.route_draw import offset_point

RE = 6378.0e3
D2R = math.pi / 180.0


def _equator_episode(zones: tuple[NoFlyZone, ...]):  # type: ignore[no-untyped-def]
    ep = nominal_episode(mission_scenario("lat0"))
    return ep.replace(state0=(RE + 100e3, 0.0, 0.0) + ep.state0[3:], target_lon=90 * D2R,
                      target_lat=0.0, zones=zones)


def test_geometry_of_zones_on_the_equator() -> None:
    # Eastward along the equator, north is left: a zone 1 deg north at lon 30 lies a third
    # of the way, 111.3 km left; one 1 deg south at lon 60 two thirds, 111.3 km right.
    north = NoFlyZone(30 * D2R, 1 * D2R, 200e3)
    south = NoFlyZone(60 * D2R, -1 * D2R, 300e3)
    g = geometry(_equator_episode((north, south)), RE)
    assert g["zones"] == 2 and g["weave"]
    assert g["z1_frac"] == pytest.approx(1 / 3, abs=1e-12)
    assert g["z2_frac"] == pytest.approx(2 / 3, abs=1e-12)
    assert g["z1_offset_km"] == pytest.approx(RE * D2R / 1e3, rel=1e-12)
    assert g["z2_offset_km"] == pytest.approx(-RE * D2R / 1e3, rel=1e-12)
    assert (g["z1_radius_km"], g["z2_radius_km"]) == (200.0, 300.0)
    assert not geometry(_equator_episode((north, NoFlyZone(60 * D2R, 2 * D2R, 1e5))), RE)["weave"]


def test_zone_parameters_and_clearance_by_hand() -> None:
    zone = NoFlyZone(30 * D2R, 0.0, 200e3)
    zn = zp.ZoneNlp(P=zp.episode_problem(_equator_episode((zone,)), 10),
                    zones=np.array([[*unit_vector(zone.lon, zone.lat), zone.radius]]),
                    solver=None, guess=np.zeros(0), initial=np.zeros(0), lbx=np.zeros(0), ubx=np.zeros(0),
                    lbg=np.zeros(0), ubg=np.zeros(0), phases=[], xv=None)
    p = zp.zone_parameters(zn, 0.5, margin_m=10e3)
    assert p[3] == pytest.approx(math.cos((100e3 + 10e3) / float(zn.P.re)), rel=1e-15)
    assert p[7] == 1.0  # the empty slot: every point satisfies n . c <= 1
    assert zp.zone_parameters(zn, 0.0, margin_m=10e3)[3] == 1.0  # no zone at scale 0
    # points 1 deg and 5 deg of longitude from the centre, on the equator
    x = np.zeros((2, 8))
    x[:, kn.S_THETA] = [29 * D2R, 35 * D2R]
    assert zp.clearance_m(zn, x) == pytest.approx(float(zn.P.re) * D2R - 200e3, rel=1e-9)


@pytest.fixture(scope="module")
def across() -> tuple[zp.ZoneNlp, NoFlyZone]:
    # Optim's nominal glide, lon 25 -> 105 along the equator; a 150 km zone centred 30 km
    # right of the track, 60 % of the way (from a start along the great
    # circle the glide can turn off it by a few hundred km there, but hardly at all by 40 %)
    ep = nominal_episode(mission_scenario("lat0"))
    lon, lat = offset_point(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat, 0.6,
                            -30e3, RE)
    zone = NoFlyZone(lon, lat, 150e3)
    return zp.build(zp.episode_problem(ep.replace(zones=(zone,)), 20)), zone


def test_the_free_glide_enters_the_zone_and_the_constrained_one_flies_round(across) -> None:  # type: ignore[no-untyped-def]
    zn, zone = across
    free = zp.solve(zn, zp.ZoneSettings(scale=0.0))
    assert free.success and free.clearance_m < -10e3  # it enters the zone
    for sc in (0.5, 0.8, 1.0):
        o = zp.solve(zn, zp.ZoneSettings(scale=sc))
        assert o.success, o.status
    # every collocation point outside, to IPOPT's tolerance: 1e-8 on n . c - cos(r / R_E)
    # is 1e-8 / sin(r / R_E) rad, about 3 m at 150 km
    assert o.clearance_m > -10.0
    # it passes left of the track, away from the centre: the point nearest the centre lies
    # north of it (the points are 100-200 km apart here; between them the track is not
    # constrained, which the study's open-loop flights measure)
    n = np.stack(unit_vector(o.x[:, kn.S_THETA], o.x[:, kn.S_PHI]), axis=-1)
    k = int(np.argmax(n @ np.array(unit_vector(zone.lon, zone.lat))))
    assert o.x[k, kn.S_PHI] > zone.lat + 100e3 / RE
    ep = zn.P.episode
    assert o.x[-1, kn.S_THETA] == pytest.approx(ep.target_lon, abs=1e-9)
    assert o.x[-1, kn.S_PHI] == pytest.approx(ep.target_lat, abs=1e-9)
    assert o.x[-1, kn.S_V] == pytest.approx(1500.0, abs=1e-6)
