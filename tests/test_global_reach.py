"""The wings-level glide reach on a start's own heading (hgg.model.route_draw.glide_reach_m)
and the Global reachability experiment built on it."""

from __future__ import annotations

import math

from hgg.experiments.global_reach import reach_markdown, reach_table
from hgg.model.randomisation import nominal_episode
from hgg.model.route_draw import glide_bound_m, glide_reach_m
from hgg.model.scenarios import get_scenario


def _reach(lat_deg: float, heading_deg: float) -> float:
    s = get_scenario("Optim")
    ep = nominal_episode(s)
    x = list(ep.state0)
    x[2], x[5] = math.radians(lat_deg), math.radians(heading_deg)
    return glide_reach_m(s, x, ep.mass_kg, ep.area_m2)


def test_the_earth_rotation_orders_the_reach_by_heading():
    """The same glide flown east, north and west from the equator: the Earth's rotation adds
    inertial speed to the eastward flight and takes it from the westward one, so the reach
    falls in that order (and the due-east one is the bound routes are checked against)."""
    east, north, west = _reach(0.0, 0.0), _reach(0.0, 90.0), _reach(0.0, 180.0)
    assert east > north > west > 5000.0e3
    assert math.isclose(east, glide_bound_m(get_scenario("Optim")), rel_tol=1e-12)


def test_reach_table_marks_the_targets_within_reach():
    t = reach_table(3)
    assert list(t.episode) == [0, 1, 2]
    assert ((t.range_km < t.reach_km) == t.within).all()
    assert t.range_km.between(5999.0, 9501.0).all()
    md = reach_markdown(t, {})
    assert "of 3 Global episodes" in md
