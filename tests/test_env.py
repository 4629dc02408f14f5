"""The Gymnasium env ``hgg/HypersonicGlide-v0``: API, info contents, episode end, bad input."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import hgg
from hgg.envs import GlideEnv, make_env
from hgg.envs import wrappers as W

RE = 6378.0e3
D2R = math.pi / 180.0
STATE_KEYS = {"R", "theta", "phi", "V", "gamma", "psi", "alpha", "sigma", "target_theta",
              "target_phi"}
END_KEYS = {"miss_m", "miss_closest_m", "alt_err_m", "speed_err_mps", "success", "violation",
            "violations", "peak_heating_w_m2", "peak_dyn_pressure_pa", "peak_load_mps2",
            "end_reason", "flight_time_s", "episode_return", "episode_steps"}


def run_episode(env, action_fn, seed=0, max_steps=2000):
    """Fly one episode; returns the list of (obs, reward, term, trunc, info) and the reset pair."""
    first = env.reset(seed=seed)
    out = []
    for k in range(max_steps):
        a = action_fn(k)
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            return first, out
    raise AssertionError("episode did not end")


# -- checkers and registration ----------------------------------------------------------------
def test_registered_id_and_make():
    assert hgg.ENV_ID == "hgg/HypersonicGlide-v0"
    assert "hgg/HypersonicGlide-v0" in gym.registry
    env = gym.make("hgg/HypersonicGlide-v0", scenario="Optim")
    base = env.unwrapped
    assert isinstance(base, GlideEnv)
    assert base.scenario.name == "Optim"
    # the wrappers the Optim scenario switches on
    kinds = set()
    e = env
    while isinstance(e, gym.Wrapper):
        kinds.add(type(e))
        e = e.env
    assert {W.InitialConditionVariation, W.AeroDensityVariation, W.ActuatorFailure,
            W.ActuatorNoise} <= kinds
    assert not {W.SensorNoise, W.Divert, W.MassAreaVariation} & kinds
    obs, info = env.reset(seed=1)
    assert obs.shape == (9,) and obs.dtype == np.float32
    env.close()


def test_spaces():
    env = GlideEnv("Optim")
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    assert env.observation_space.shape == (9,)
    assert env.observation_space.dtype == np.float32


@pytest.mark.parametrize("scenario", ["Optim", "SN=1", "Divert=1.0-480"])
def test_gymnasium_check_env(scenario):
    env = gym.make(hgg.ENV_ID, scenario=scenario)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped, skip_render_check=True)
        gym_check_env(env, skip_render_check=True)
    env.close()
    # accepted: the unbounded observation Box (Eq. 19 has no bounds) and the note that a
    # wrapped env is being checked; anything else is a finding
    expected = ("infinity", "different from the unwrapped version")
    other = [str(w.message) for w in caught if not any(e in str(w.message) for e in expected)]
    assert not other, other


@pytest.mark.parametrize("scenario", ["Optim", "MV/SV=10%"])
def test_sb3_check_env(scenario):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(GlideEnv(scenario), warn=True)
        sb3_check_env(make_env(scenario), warn=True)
    assert not [str(w.message) for w in caught]


def test_docstring_is_the_spec():
    doc = GlideEnv.__doc__ or ""
    for word in ("Observation", "Action", "Reward", "Episode end", "miss_m", "miss_closest_m",
                 "6378", "enforce_constraints", "overrides", "v_err_east", "psi = 0 east"):
        assert word in doc, word


# -- info["state"] and the observation --------------------------------------------------------
def _check_state(st):
    assert STATE_KEYS <= set(st)
    for k in STATE_KEYS:
        assert isinstance(st[k], float) and math.isfinite(st[k]), k


def test_info_state_at_reset_units(gc_distance):
    env = make_env("Optim")
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        st = info["state"]
        _check_state(st)
        assert 99.8e3 <= st["R"] - RE <= 100.2e3  # m
        assert 7430.0 <= st["V"] <= 7470.0  # m/s
        assert 0.0 <= st["theta"] <= 50 * D2R  # rad
        assert -30 * D2R <= st["phi"] <= 30 * D2R
        assert -0.55 * D2R <= st["gamma"] <= -0.45 * D2R
        assert -30 * D2R <= st["target_phi"] <= 30 * D2R
        assert st["alpha"] == pytest.approx(40 * D2R)
        assert st["sigma"] == 0.0
        assert st["t"] == 0.0
        # the observation of Eq. 19 agrees with the state (float32)
        d = gc_distance(st["theta"], st["phi"], st["target_theta"], st["target_phi"])
        assert obs[3] == pytest.approx(8000e3, rel=1e-6)
        assert obs[3] == pytest.approx(d, rel=1e-6)
        assert obs[4] == pytest.approx(st["V"], rel=1e-6)
        assert obs[6] == pytest.approx(st["R"] - RE - 25e3, rel=1e-6)
        assert obs[7] == pytest.approx(st["alpha"], rel=1e-6)
        assert obs[8] == pytest.approx(st["sigma"], abs=1e-7)
        assert abs(obs[5]) <= 0.1 * D2R + 1e-6  # initial heading error of Table 1


def test_info_state_every_step_and_reward(gc_distance, gc_bearing, wrap):
    env = make_env("Optim")
    rng = np.random.default_rng(5)
    env.reset(seed=7)
    t_prev = 0.0
    for _ in range(60):
        a = rng.uniform(-1.5, 1.5, 2)
        obs, r, term, trunc, info = env.step(a)
        st = info["state"]
        _check_state(st)
        assert st["t"] == pytest.approx(t_prev + 5.0)
        t_prev = st["t"]
        # heading error and range from independent formulas
        brg = gc_bearing(st["theta"], st["phi"], st["target_theta"], st["target_phi"])
        assert obs[5] == pytest.approx(wrap(st["psi"] - brg), abs=1e-6)
        assert obs[3] == pytest.approx(gc_distance(st["theta"], st["phi"], st["target_theta"],
                                                   st["target_phi"]), rel=1e-6)
        # Eq. 20 with beta = -0.1 and sigma_v = 0.1 V (obs is float32)
        verr2 = float(np.sum(obs[:3].astype(np.float64) ** 2))
        u = np.clip(a, -1, 1)
        expect = math.exp(-verr2 / (0.1 * st["V"]) ** 2) - 0.1 * math.hypot(*u)
        assert r == pytest.approx(expect, abs=1e-5)
        path = info["path"]
        assert set(path) == {"heating_w_m2", "dyn_pressure_pa", "load_mps2"}
        assert all(math.isfinite(v) and v >= 0 for v in path.values())
        if term or trunc:
            break


def test_reward_matches_velocity_field_by_hand():
    """At reset of Ideal: v_err from V_ref of Eq. 18a and gamma_ref = -atan2(dh, d), due east."""
    env = GlideEnv("Ideal")
    obs, info = env.reset(seed=0)
    st = info["state"]
    d, dh = 8000e3, 75e3
    v_ref = 1500.0 + 5950.0 * (1 - math.exp(-d / 2000e3))
    g_ref = -math.atan2(dh, d)
    v, g = st["V"], st["gamma"]
    np.testing.assert_allclose(
        obs[:3], [v * math.cos(g) - v_ref * math.cos(g_ref), 0.0,
                  v * math.sin(g) - v_ref * math.sin(g_ref)], rtol=1e-5, atol=1e-3)


# -- end of episode ---------------------------------------------------------------------------
@pytest.mark.parametrize("scenario, action", [("Optim", (0.0, 0.0)), ("Ideal", (1.0, 0.0)),
                                              ("Ideal", (0.3, -0.5))])
def test_end_info(scenario, action, gc_distance):
    env = make_env(scenario, enforce_constraints=False)
    _, steps = run_episode(env, lambda k: np.array(action), seed=3)
    *_, (obs, r, term, trunc, info) = steps
    assert END_KEYS <= set(info)
    st = info["state"]
    miss = gc_distance(st["theta"], st["phi"], st["target_theta"], st["target_phi"])
    assert info["miss_m"] == pytest.approx(miss, rel=1e-9, abs=1e-6)
    assert 0.0 <= info["miss_closest_m"] <= info["miss_m"] + 1e-9
    assert info["alt_err_m"] == pytest.approx(st["R"] - RE - 25e3, abs=1e-6)
    assert info["speed_err_mps"] == pytest.approx(st["V"] - 1500.0, abs=1e-9)
    assert info["success"] == (info["miss_m"] < 1000 and abs(info["alt_err_m"]) < 1000)
    assert set(info["violations"]) == {"heating", "dyn_pressure", "load", "zone"}
    assert info["violation"] == any(info["violations"].values())
    # peaks are over integration steps, so at least the value at any guidance step
    for key, pk in [("heating_w_m2", "peak_heating_w_m2"), ("dyn_pressure_pa",
                                                           "peak_dyn_pressure_pa"),
                    ("load_mps2", "peak_load_mps2")]:
        assert info[pk] >= max(s[4]["path"][key] for s in steps) * (1 - 1e-12)
    # a violation is recorded exactly when a peak exceeds its limit
    assert info["violations"]["heating"] == (info["peak_heating_w_m2"] > 3.0e6)
    assert info["violations"]["dyn_pressure"] == (info["peak_dyn_pressure_pa"] > 5.0e4)
    assert info["violations"]["load"] == (info["peak_load_mps2"] > 7 * 9.81)
    assert info["episode_steps"] == len(steps)
    assert info["episode_return"] == pytest.approx(sum(s[1] for s in steps), rel=1e-9)
    assert info["flight_time_s"] == pytest.approx(st["t"])
    assert term and not trunc
    # the termination reason is true of the final state
    reason = info["end_reason"]
    if reason == "altitude_floor":
        assert st["R"] - RE < 10e3
    elif reason == "heading_error":
        assert abs(obs[5]) > math.pi / 2
    else:
        pytest.fail(f"unexpected end reason {reason}")
    for s in steps[:-1]:
        assert "miss_m" not in s[4]


def test_enforce_constraints_ends_at_violation_or_records_it():
    bank = lambda k: np.array([1.0, 0.0])  # noqa: E731 - bank to 150 deg and dive
    _, on = run_episode(GlideEnv("Ideal", enforce_constraints=True), bank)
    _, off = run_episode(GlideEnv("Ideal", enforce_constraints=False), bank)
    info_on, info_off = on[-1][4], off[-1][4]
    assert on[-1][2] and not on[-1][3]
    assert info_on["end_reason"] == "constraint_violation"
    assert info_on["violation"]
    assert info_on["success"] is False
    # the episode stops at the integration step of the violation: the final state is over
    path, viol = info_on["path"], info_on["violations"]
    assert viol["heating"] == (path["heating_w_m2"] > 3.0e6)
    assert viol["dyn_pressure"] == (path["dyn_pressure_pa"] > 5.0e4)
    assert viol["load"] == (path["load_mps2"] > 7 * 9.81)
    # ... and ends before the guidance period is over
    assert info_on["flight_time_s"] % 5.0 != 0.0
    # no bonus on a violation: reward <= shaping max (1)
    assert on[-1][1] <= 1.0
    # monitored only: same flight up to the violation, then it goes on
    assert len(off) > len(on)
    for a, b in zip(on[:-1], off, strict=False):
        np.testing.assert_array_equal(a[0], b[0])
    assert info_off["violation"]
    assert info_off["end_reason"] != "constraint_violation"
    # without enforcement no step before the end is cut short by a constraint
    assert GlideEnv("Ideal", enforce_constraints=False).scenario.simulation.enforce_constraints \
        is False


def test_truncation_at_max_time():
    env = make_env("Optim", overrides={"max_time_s": 50.0})
    _, steps = run_episode(env, lambda k: np.zeros(2), seed=1)
    assert len(steps) == 10
    obs, r, term, trunc, info = steps[-1]
    assert trunc and not term
    assert info["end_reason"] == "time_limit"
    assert info["flight_time_s"] == pytest.approx(50.0)
    assert info["state"]["t"] == pytest.approx(50.0)
    assert END_KEYS <= set(info)
    for s in steps[:-1]:
        assert not (s[2] or s[3])


def test_step_after_end_raises():
    env = make_env("Optim", overrides={"max_time_s": 10.0})
    env.reset(seed=0)
    env.step(np.zeros(2))
    *_, trunc, _ = env.step(np.zeros(2))
    assert trunc
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    env.step(np.zeros(2))  # fine again after a reset


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        GlideEnv("Optim").step(np.zeros(2))


# -- actions --------------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [[math.nan, 0.0], [0.0, math.inf], [-math.inf, 0.5],
                                 np.array([0.0, np.nan], dtype=np.float32)])
def test_non_finite_actions_raise(bad):
    for env in (GlideEnv("Optim"), gym.make(hgg.ENV_ID, scenario="Optim").unwrapped,
                make_env("Optim")):
        env.reset(seed=0)
        with pytest.raises(ValueError, match="not finite"):
            env.step(bad)


@pytest.mark.parametrize("bad", [[0.0], [0.0, 0.0, 0.0], np.zeros((2, 2))])
def test_wrong_action_shape_raises(bad):
    env = GlideEnv("Optim")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="2 numbers"):
        env.step(bad)


def test_out_of_range_actions_are_clipped():
    """Eq. 3 as read: each element clipped to [-1, 1] first, so a big action is a full one."""
    rng = np.random.default_rng(11)
    big = rng.uniform(-4, 4, size=(400, 2))
    big[::7] = [[1e6, -1e6]]
    clipped = np.clip(big, -1, 1)
    env_a = make_env("Optim", enforce_constraints=False)
    env_b = make_env("Optim", enforce_constraints=False)
    oa, ia = env_a.reset(seed=4)
    ob, ib = env_b.reset(seed=4)
    np.testing.assert_array_equal(oa, ob)
    n = 0
    for u, uc in zip(big, clipped, strict=True):
        ra, rb = env_a.step(u), env_b.step(uc)
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1:4] == rb[1:4]
        assert ra[4]["state"] == rb[4]["state"]
        n += 1
        if ra[2] or ra[3]:
            break
    # the flight went below the AoA hold speed, so the AoA clip was exercised too
    assert ra[4]["state"]["V"] < 4570.0, n


def test_seeded_reset_is_reproducible():
    env = make_env("Optim")
    o1, i1 = env.reset(seed=123)
    env.step(np.array([0.2, 0.1]))
    o2, i2 = env.reset(seed=123)
    np.testing.assert_array_equal(o1, o2)
    assert i1["state"] == i2["state"]
    o3, _ = env.reset(seed=124)
    assert not np.array_equal(o1, o3)
    o4, _ = env.reset()  # no seed: a new episode from the same generator
    assert not np.array_equal(o3, o4)


def test_base_env_is_deterministic():
    env = GlideEnv("Optim")
    o1, _ = env.reset(seed=1)
    o2, _ = env.reset(seed=2)
    np.testing.assert_array_equal(o1, o2)


def _final_approach(dist_m, speed, alt_above_target, overrides=None, lat_off_m=0.0):
    """Level flight due east along the equator towards a target ``dist_m`` ahead (and
    ``lat_off_m`` north of the track)."""
    env = GlideEnv("Ideal", overrides=overrides, enforce_constraints=False)
    env.reset(seed=0)
    lon0, tlon = 0.3, 0.3 + dist_m / RE
    ep = env.episode.replace(
        state0=(RE + 25e3 + alt_above_target, lon0, 0.0, speed, 0.0, 0.0, 5 * D2R, 0.0),
        target_lon=tlon, target_lat=lat_off_m / RE, divert_lon=tlon,
        divert_lat=lat_off_m / RE, v_init=speed)
    env.set_episode(ep)
    for _ in range(100):
        obs, r, term, trunc, info = env.step(np.zeros(2))
        if term or trunc:
            return r, info
    raise AssertionError("no end")


@pytest.mark.parametrize("dist, speed", [(40e3, 1500.0), (12e3, 1500.0), (40e3, 3000.0)])
def test_fine_step_near_target(dist, speed):
    """Within 10 km the step is 1 s / 20, so the end is found to within V * 0.05 s."""
    _, info = _final_approach(dist, speed, 500.0)
    assert info["end_reason"] == "heading_error"
    t = info["flight_time_s"]
    assert abs(t * 20 - round(t * 20)) < 1e-6  # a multiple of the fine step
    assert abs(t - round(t)) > 1e-6  # ... that is not a whole second
    assert info["miss_m"] <= speed * 0.05 + 1.0
    # the equatorial track goes straight over the target: the interpolated closest approach
    # is (nearly) zero whatever the step
    assert info["miss_closest_m"] < 1.0


def test_terminal_bonus():
    r, info = _final_approach(40e3, 1500.0, 500.0)
    assert info["success"] is True
    assert abs(info["alt_err_m"]) < 1000.0 and info["miss_m"] < 1000.0
    assert 20.0 - 1e-9 <= r <= 21.0  # bonus 20 plus shaping in [0, 1], no control penalty
    r, info = _final_approach(40e3, 1500.0, 3000.0)  # ends ~2.5 km above the target altitude
    assert info["alt_err_m"] > 1000.0
    assert info["success"] is False
    assert r <= 1.0


@pytest.mark.parametrize("speed", [1500.0, 1560.0, 1700.0])
def test_terminal_speed_term_pays_a_gaussian_of_the_speed_error_on_a_hit(speed):
    """The optional speed term adds w exp(-(dV / sigma)^2) to a hit's last reward, nothing else."""
    r0, info0 = _final_approach(40e3, speed, 500.0)
    r1, info1 = _final_approach(40e3, speed, 500.0, {"speed_bonus": 10.0, "speed_sigma_mps": 80.0})
    assert info1["success"] is True and info1["speed_err_mps"] == info0["speed_err_mps"]
    dv = info1["speed_err_mps"]
    assert dv < 0  # level flight at 25.5 km decelerates: the vehicle arrives below its start speed
    assert r1 - r0 == pytest.approx(10.0 * math.exp(-(dv / 80.0) ** 2), rel=1e-9)
    # a miss earns no speed term
    m0, _ = _final_approach(40e3, speed, 3000.0)
    m1, _ = _final_approach(40e3, speed, 3000.0, {"speed_bonus": 10.0})
    assert m1 == m0


@pytest.mark.parametrize("lat_off_m", [0.0, 120.0, 400.0])
def test_graded_miss_term_pays_a_gaussian_of_the_miss_on_a_hit(lat_off_m):
    """The optional miss term adds w exp(-(miss / sigma)^2) to a hit's last reward, nothing else.

    The target sits ``lat_off_m`` north of the equatorial track, so the final miss is known by
    hand to within the fine step: at least the offset, at most its hypotenuse with V * 0.05 s.
    """
    over = {"miss_bonus": 8.0, "miss_sigma_m": 200.0}
    r0, info0 = _final_approach(40e3, 1500.0, 500.0, lat_off_m=lat_off_m)
    r1, info1 = _final_approach(40e3, 1500.0, 500.0, over, lat_off_m=lat_off_m)
    assert info1["success"] is True and info1["miss_m"] == info0["miss_m"]
    miss = info1["miss_m"]
    assert lat_off_m - 1.0 <= miss <= math.hypot(lat_off_m, 1500.0 * 0.05) + 1.0
    assert r1 - r0 == pytest.approx(8.0 * math.exp(-(miss / 200.0) ** 2), rel=1e-9)
    # an altitude miss earns no miss term
    m0, _ = _final_approach(40e3, 1500.0, 3000.0, lat_off_m=lat_off_m)
    m1, _ = _final_approach(40e3, 1500.0, 3000.0, over, lat_off_m=lat_off_m)
    assert m1 == m0


@pytest.mark.parametrize("alt_above", [500.0, 1200.0, 1500.0])
def test_graded_altitude_term_pays_a_gaussian_of_the_altitude_error_on_a_hit(alt_above):
    """The optional altitude term adds w exp(-(h_err / sigma)^2) to a hit's last reward only.

    Flight straight over the target from ``alt_above`` m above the target altitude: over the
    40 km the vehicle sinks some 1.4-1.6 km, so it ends below the target altitude, inside the
    1 km window, by an amount that depends on the start height.
    """
    over = {"alt_bonus": 6.0, "alt_sigma_m": 500.0}
    r0, info0 = _final_approach(40e3, 1500.0, alt_above)
    r1, info1 = _final_approach(40e3, 1500.0, alt_above, over)
    assert info1["success"] is True and info1["alt_err_m"] == info0["alt_err_m"]
    h_err = info1["alt_err_m"]
    assert -1000.0 < h_err < 0.0
    assert r1 - r0 == pytest.approx(6.0 * math.exp(-(h_err / 500.0) ** 2), rel=1e-9)
    # an altitude miss (beyond the 1 km window) earns no altitude term
    m0, _ = _final_approach(40e3, 1500.0, 3000.0)
    m1, _ = _final_approach(40e3, 1500.0, 3000.0, over)
    assert m1 == m0


def test_closest_approach_is_interpolated():
    """Target 500 m north of an equatorial eastward track: the closest approach is 500 m."""
    env = GlideEnv("Ideal", enforce_constraints=False)
    env.reset(seed=0)
    lon0, tlon, tlat = 0.3, 0.3 + 30e3 / RE, 500.0 / RE
    ep = env.episode.replace(
        state0=(RE + 25.5e3, lon0, 0.0, 1500.0, 0.0, 0.0, 5 * D2R, 0.0),
        target_lon=tlon, target_lat=tlat, divert_lon=tlon, divert_lat=tlat, v_init=1500.0)
    env.set_episode(ep)
    while True:
        *_, term, trunc, info = env.step(np.zeros(2))
        if term or trunc:
            break
    assert info["end_reason"] == "heading_error"
    assert info["miss_closest_m"] == pytest.approx(500.0, abs=1.0)
    assert 500.0 - 1.0 <= info["miss_m"] <= math.hypot(500.0, 75.0) + 1.0
    # the final ground point lies east of the target and ~500 m south of it
    assert info["miss_north_m"] == pytest.approx(-500.0, abs=1.0)
    assert 0.0 <= info["miss_east_m"] <= 76.0


def test_make_passes_enforce_flag():
    env = gym.make(hgg.ENV_ID, scenario="Optim", enforce_constraints=False)
    assert env.unwrapped.scenario.simulation.enforce_constraints is False
    assert gym.make(hgg.ENV_ID).unwrapped.scenario.name == "Optim"  # the default scenario


def test_observation_agrees_with_the_current_geometry_source():
    """The kernel's observation equals the plain-Python guidance geometry (no stale cache)."""
    from hgg.core import geometry as geo

    env = make_env("Optim")
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        st = info["state"]
        ep = env.unwrapped.episode
        d, psi_err, _, h_err, ve, vn, vu = geo.guidance.py_func(
            st["R"], st["theta"], st["phi"], st["V"], st["gamma"], st["psi"],
            st["target_theta"], st["target_phi"], RE, 25e3, ep.v_init, 1500.0, 2000e3)
        expect = np.array([ve, vn, vu, d, st["V"], psi_err, h_err, st["alpha"], st["sigma"]],
                          dtype=np.float32)
        np.testing.assert_allclose(obs, expect, rtol=2e-6, atol=1e-4)


@settings(max_examples=80, deadline=None)
@given(
    alt=st.floats(10e3, 120e3), lon=st.floats(-math.pi, math.pi),
    lat=st.floats(-85 * D2R, 85 * D2R), V=st.floats(1000.0, 8000.0),
    gamma=st.floats(-30 * D2R, 30 * D2R), psi=st.floats(-math.pi, math.pi),
    alpha=st.floats(0.0, 40 * D2R), sigma=st.floats(-150 * D2R, 150 * D2R),
    tlon=st.floats(-math.pi, math.pi), tlat=st.floats(-85 * D2R, 85 * D2R),
    u=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
)
def test_no_nan_from_reset_or_step_anywhere_in_envelope(alt, lon, lat, V, gamma, psi, alpha,
                                                        sigma, tlon, tlat, u):
    env = _ENVELOPE_ENV
    env.reset(seed=0)
    ep = env.episode.replace(state0=(RE + alt, lon, lat, V, gamma, psi, alpha, sigma),
                             target_lon=tlon, target_lat=tlat, divert_lon=tlon,
                             divert_lat=tlat)
    obs, info = env.set_episode(ep)
    assert np.isfinite(obs).all(), obs
    assert all(math.isfinite(v) for v in info["path"].values())
    obs, r, term, trunc, info = env.step(np.array(u))
    assert np.isfinite(obs).all() and math.isfinite(r), (obs, r)
    assert all(math.isfinite(v) for v in info["state"].values())
    if term or trunc:
        assert all(math.isfinite(info[k]) for k in ("miss_m", "miss_closest_m", "alt_err_m"))


_ENVELOPE_ENV = GlideEnv("Optim", enforce_constraints=False)
