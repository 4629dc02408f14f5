"""The wings-level glide reach on a start's own heading (hgg.model.route_draw.glide_reach_m)
and the Global reachability experiment built on it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.core.geometry import haversine
from hgg.experiments.global_reach import reach_markdown, reach_table
from hgg.model.params import ParameterError, apply_overrides
from hgg.model.randomisation import nominal_episode, sample_initial_conditions
from hgg.model.route_draw import (
    REACH_TABLE_LAT_DEG,
    REACH_TABLE_PSI_DEG,
    glide_bound_m,
    glide_reach_m,
    reach_at_m,
    reach_table_m,
)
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


def test_reach_at_is_the_glide_at_the_grid_points_and_between_them():
    """The tabulated reach equals the glide itself on its grid, and between grid points lies
    within the neighbouring values (bilinear, periodic in heading across 360 deg)."""
    s = get_scenario("Optim")
    table = reach_table_m(s)
    i, j = list(REACH_TABLE_LAT_DEG).index(40.0), list(REACH_TABLE_PSI_DEG).index(180.0)
    assert table[i, j] == _reach(40.0, 180.0)
    assert reach_at_m(s, math.radians(40.0), math.radians(180.0)) == table[i, j]
    assert reach_at_m(s, math.radians(40.0), math.radians(180.0 + 360.0)) == table[i, j]
    mid = reach_at_m(s, math.radians(45.0), math.radians(195.0))
    corners = table[i:i + 2, j:j + 2]
    assert corners.min() <= mid <= corners.max()
    # across 0 deg: between the 330 and 0 deg columns
    last = reach_at_m(s, math.radians(40.0), math.radians(345.0))
    assert last == (table[i, -1] + table[i, 0]) / 2.0


def test_target_within_reach_redraws_the_bearing_and_nothing_else():
    """With Mission.target_within_reach every drawn Global target lies within the tabulated
    reach of its start on its heading; without it a fifth of them do not (docs/routes.md);
    the option needs a target placed by bearing."""
    base = get_scenario("Global")
    within = apply_overrides(base, {"target_within_reach": True})
    beyond = {False: 0, True: 0}
    for s in (base, within):
        rng = np.random.default_rng(7)
        ep0 = nominal_episode(s)
        for _ in range(300):
            ep = sample_initial_conditions(rng, s, ep0)
            rng_m = haversine(ep.state0[1], ep.state0[2], ep.target_lon, ep.target_lat,
                              s.earth.radius_m)
            out = rng_m > reach_at_m(s, ep.state0[2], ep.state0[5]) * (1 + 1e-9)
            beyond[s is within] += int(out)
    assert beyond[True] == 0
    assert beyond[False] > 30  # about a fifth of 300
    with pytest.raises(ParameterError, match="target_within_reach needs"):
        apply_overrides(get_scenario("Optim"), {"target_within_reach": True})
