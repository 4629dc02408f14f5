"""Mission.vref_through_start: Eq. 18a's speed profile scaled to pass through the start."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgg.core.geometry import reference_speed
from hgg.model.params import ParameterError, apply_overrides
from hgg.model.randomisation import sample_episode
from hgg.model.scenarios import get_scenario

ON = {"vref_through_start": True}


@pytest.mark.parametrize("name", ["Optim", "Short"])
def test_the_profile_starts_at_the_initial_speed(name):
    s = apply_overrides(get_scenario(name), {**ON, "range_spread_m": (-1.0e6, 1.0e6)})
    m = s.mission
    rng = np.random.default_rng(3)
    for _ in range(20):
        ep = sample_episode(rng, s)
        lon, lat = ep.state0[1], ep.state0[2]
        # the initial range by hand (haversine), not by the code under test
        dlon, dlat = ep.target_lon - lon, ep.target_lat - lat
        a = math.sin(dlat / 2) ** 2 + math.cos(lat) * math.cos(ep.target_lat) * math.sin(dlon / 2) ** 2
        d = 2 * s.earth.radius_m * math.asin(math.sqrt(a))
        v0 = ep.state0[3]
        assert reference_speed(d, ep.v_init, m.target_speed_mps, m.vref_tau_m) == pytest.approx(
            v0, rel=1e-9)
        # and the scaling is the hand-derived one
        want = m.target_speed_mps + (v0 - m.target_speed_mps) / (1 - math.exp(-d / m.vref_tau_m))
        assert ep.v_init == pytest.approx(want, rel=1e-9)


def test_off_by_default_and_the_paper_profile_starts_below_the_initial_speed():
    s = get_scenario("Short")
    ep = sample_episode(np.random.default_rng(0), s)
    m = s.mission
    assert not m.vref_through_start and ep.v_init == ep.state0[3]
    # Eq. 18a at the 6500 km start: (V0 - V_targ) exp(-d0 / tau) below V0, about 231 m/s
    gap = ep.state0[3] - reference_speed(6500e3, ep.v_init, m.target_speed_mps, m.vref_tau_m)
    assert gap == pytest.approx((ep.state0[3] - 1500.0) * math.exp(-3.25), rel=1e-9)
    assert 225 < gap < 236


def test_only_the_reference_changes():
    """Same seed, same draws: the flight differs only through what the field says."""
    plain = sample_episode(np.random.default_rng(5), get_scenario("Optim"))
    scaled = sample_episode(np.random.default_rng(5), apply_overrides(get_scenario("Optim"), ON))
    assert plain.state0 == scaled.state0 and plain.target_lon == scaled.target_lon
    assert scaled.v_init > plain.v_init


def test_on_a_route_the_profile_starts_at_the_route_length():
    from hgg.core.routes import route_guidance, waypoint_arrays

    s = apply_overrides(get_scenario("Lateral-10%"), ON)
    m = s.mission
    ep = sample_episode(np.random.default_rng(2), s)
    plain = sample_episode(np.random.default_rng(2), get_scenario("Lateral-10%"))
    assert ep.waypoints and ep.state0 == plain.state0 and ep.waypoints == plain.waypoints
    wlon, wlat = waypoint_arrays(ep.waypoints)
    _, length = route_guidance(ep.state0[1], ep.state0[2], wlon, wlat, ep.target_lon,
                               ep.target_lat, s.earth.radius_m)
    assert length > 8000e3  # the divert makes the route longer than the great circle
    assert reference_speed(length, ep.v_init, m.target_speed_mps, m.vref_tau_m) == pytest.approx(
        ep.state0[3], rel=1e-9)


def test_refused_with_a_tabulated_profile():
    with pytest.raises(ParameterError, match="vref_through_start"):
        apply_overrides(get_scenario("Optim"), {**ON, "vref_profile": "x.npz"})
    with pytest.raises(ParameterError, match="true/false"):
        apply_overrides(get_scenario("Optim"), {"vref_through_start": 1})


def test_an_export_manifest_says_which_profile_the_policy_reads():
    from hgg.learn.export.manifest import observation_fields

    plain = observation_fields(get_scenario("Optim"))[0]["meaning"]
    scaled = observation_fields(apply_overrides(get_scenario("Optim"), ON))[0]["meaning"]
    assert "V_init the initial speed" in plain and "vref_through_start" not in plain
    assert "vref_through_start" in scaled and "d0" in scaled and "vref_decay_s" not in scaled
    decay = observation_fields(apply_overrides(get_scenario("Optim"),
                                               {**ON, "vref_decay_s": 200.0}))[0]["meaning"]
    assert "exp(-t / 200 s)" in decay and "vref_decay_s" in decay


def test_the_scaled_profile_returns_to_the_papers_with_vref_decay_s():
    """Same seed, same actions: the flights are the same, only v_ref differs. Along v_ref's
    direction the two errors then differ by |v_ref_paper| - |v_ref_scaled|, which by hand is
    (V0 - V_init(t))(1 - exp(-d / tau)) with V_init(t) = V0 + (V_init' - V0) exp(-t / T)."""
    from hgg.envs.vec import GlideVecEnv

    T = 200.0
    paper = GlideVecEnv(1, "Short", None, enforce_constraints=False, seed=4)
    decay = GlideVecEnv(1, "Short", {**ON, "vref_decay_s": T}, enforce_constraints=False, seed=4)
    oa, ob = paper.reset(), decay.reset()
    ep = decay.sim.episodes[0]
    m = decay.scenario.mission
    v0 = ep.state0[3]
    act = np.zeros((1, 2), dtype=np.float32)
    for k in range(150):
        assert paper.sim.X[0, 3] == decay.sim.X[0, 3]  # the same flight
        t, d = 5.0 * k, float(ob[0, 3])
        vinit = v0 + (ep.v_init - v0) * math.exp(-t / T)
        want = (vinit - v0) * (1.0 - math.exp(-d / m.vref_tau_m))
        got = np.linalg.norm(ob[0, :3].astype(np.float64) - oa[0, :3].astype(np.float64))
        assert got == pytest.approx(want, rel=2e-3, abs=2e-3), k
        oa = paper.step(act)[0]
        ob, _r, dones, _i = decay.step(act)
        if dones[0]:  # the env has reset to a new episode: stop
            break
    assert k >= 100 and want < 0.05 * 231.0  # 500 s on, the 231 m/s offset has all but gone


def test_vref_decay_s_needs_the_scaled_profile():
    with pytest.raises(ParameterError, match="vref_decay_s needs"):
        apply_overrides(get_scenario("Optim"), {"vref_decay_s": 100.0})
    with pytest.raises(ParameterError, match="vref_decay_s"):
        apply_overrides(get_scenario("Optim"), {**ON, "vref_decay_s": -1.0})
