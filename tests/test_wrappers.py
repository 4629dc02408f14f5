"""Domain-randomisation wrappers: distributions, seeding, and the divert (Tables 1, 4, 6; Eq. 4)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding

from hgg.envs import GlideEnv, make_env
from hgg.envs import wrappers as W
from hgg.model import kernel as kn
from hgg.model.randomisation import Episode, sample_episode

RE = 6378.0e3
D2R = math.pi / 180.0
N_SEEDS = 1000


def _episodes(wrapper, scenario, n=N_SEEDS, overrides=None) -> list[Episode]:
    env = wrapper(GlideEnv(scenario, overrides))
    out = []
    for seed in range(n):
        env.reset(seed=seed)
        out.append(env.unwrapped.episode)
    return out


def _assert_uniform(x, lo, hi, name):
    """Bounds respected, mean and spread those of U(lo, hi) within ~5 standard errors."""
    x = np.asarray(x)
    n = x.size
    width = hi - lo
    assert x.min() >= lo and x.max() <= hi, name
    assert abs(x.mean() - 0.5 * (lo + hi)) < 5 * width / math.sqrt(12 * n), name
    assert x.std() == pytest.approx(width / math.sqrt(12), rel=0.08), name
    # it actually spans the range
    assert x.min() < lo + 0.02 * width and x.max() > hi - 0.02 * width, name


def test_initial_condition_variation(gc_bearing, wrap):
    eps = _episodes(W.InitialConditionVariation, "ICV")
    s0 = np.array([e.state0 for e in eps])
    _assert_uniform(s0[:, 0] - RE, 99.8e3, 100.2e3, "altitude")
    _assert_uniform(s0[:, 3], 7430.0, 7470.0, "speed")
    _assert_uniform(s0[:, 1] / D2R, 0.0, 50.0, "longitude")
    _assert_uniform(s0[:, 2] / D2R, -30.0, 30.0, "latitude")
    _assert_uniform(s0[:, 4] / D2R, -0.55, -0.45, "flight-path angle")
    herr = [wrap(e.state0[5] - gc_bearing(e.state0[1], e.state0[2], e.target_lon, e.target_lat))
            for e in eps]
    _assert_uniform(np.array(herr) / D2R, -0.1 - 1e-7, 0.1 + 1e-7, "heading error")
    _assert_uniform([e.target_lat / D2R for e in eps], -30.0, 30.0, "target latitude")
    assert all(e.v_init == e.state0[3] for e in eps)
    # nothing else is touched
    assert all(e.lift_scale == 1.0 and e.gain_bank == 1.0 and e.act_noise is None for e in eps)


@pytest.mark.parametrize("scenario, v", [("Optim", 0.03), ("PV=10", 0.10)])
def test_aero_density_variation(scenario, v):
    eps = _episodes(W.AeroDensityVariation, scenario)
    lift = np.array([e.lift_scale for e in eps])
    drag = np.array([e.drag_scale for e in eps])
    rho = np.array([e.density_scale for e in eps])
    for x, name in [(lift, "lift"), (drag, "drag"), (rho, "density")]:
        _assert_uniform(x, 1 - v, 1 + v, name)
    # three independent draws
    assert abs(np.corrcoef([lift, drag, rho])[np.triu_indices(3, 1)]).max() < 0.12
    # this wrapper alone changes the model only, never the initial state
    assert all(e.state0 == eps[0].state0 for e in eps)


def test_mass_area_variation():
    eps = _episodes(W.MassAreaVariation, "MV/SV=10%")
    m = np.array([e.mass_kg for e in eps])
    a = np.array([e.area_m2 for e in eps])
    _assert_uniform(m, 1043.05 * 0.9, 1043.05 * 1.1, "mass")
    _assert_uniform(a, 3.9122 * 0.9, 3.9122 * 1.1, "area")
    assert abs(np.corrcoef(m, a)[0, 1]) < 0.12


def test_actuator_failure():
    eps = _episodes(W.ActuatorFailure, "Optim", n=3000)
    gb = np.array([e.gain_bank for e in eps])
    ga = np.array([e.gain_aoa for e in eps])
    fb, fa = gb != 1.0, ga != 1.0
    sd = math.sqrt(0.25 / len(eps))
    assert fb.mean() == pytest.approx(0.5, abs=5 * sd)
    assert fa.mean() == pytest.approx(0.5, abs=5 * sd)
    # independent per actuator: both failed in a quarter of the episodes
    assert (fb & fa).mean() == pytest.approx(0.25, abs=5 * math.sqrt(0.1875 / len(eps)))
    # a failed actuator delivers (1 + b) of its command, b ~ U(-0.3, 0)
    _assert_uniform(gb[fb], 0.7, 1.0, "bank gain")
    _assert_uniform(ga[fa], 0.7, 1.0, "aoa gain")


def test_actuator_failure_probability_override():
    eps = _episodes(W.ActuatorFailure, "Optim", n=600, overrides={"fail_prob": 1.0})
    assert all(e.gain_bank < 1.0 and e.gain_aoa < 1.0 for e in eps)
    eps = _episodes(W.ActuatorFailure, "Optim", n=200, overrides={"fail_prob": 0.0})
    assert all(e.gain_bank == 1.0 and e.gain_aoa == 1.0 for e in eps)


def test_actuator_noise():
    eps = _episodes(W.ActuatorNoise, "Optim", n=30)
    s = GlideEnv("Optim").scenario
    noise = np.stack([e.act_noise for e in eps])
    assert noise.shape == (30, kn.max_guidance_steps(s), 2)
    deg = noise / D2R
    assert deg.std() == pytest.approx(0.2, rel=0.02)  # 0.05 * 4 deg/s
    assert abs(deg.mean()) < 5 * 0.2 / math.sqrt(deg.size)
    for j in range(2):
        assert deg[..., j].std() == pytest.approx(0.2, rel=0.03)
    # fresh every guidance step, and independent of the other actuator
    assert abs(np.corrcoef(deg[:, :-1, 0].ravel(), deg[:, 1:, 0].ravel())[0, 1]) < 0.02
    assert abs(np.corrcoef(deg[..., 0].ravel(), deg[..., 1].ravel())[0, 1]) < 0.02
    # Gaussian: about 68.3 % within one standard deviation
    assert (abs(deg) < 0.2).mean() == pytest.approx(0.6827, abs=0.01)


def test_sensor_noise_distribution_and_effect():
    eps = _episodes(W.SensorNoise, "SN=1", n=30)
    noise = np.stack([e.obs_noise for e in eps])
    assert noise.shape[2] == 9
    _assert_uniform(noise.ravel(), -0.01, 0.01, "sensor scale factor")
    # applied as o (1 + eps): compare with a noise-free env on the same episode
    noisy = W.SensorNoise(GlideEnv("SN=1"))
    clean = GlideEnv("SN=1")
    o_n, _ = noisy.reset(seed=9)
    ep = noisy.unwrapped.episode
    clean.reset(seed=0)
    o_c, _ = clean.set_episode(ep.replace(obs_noise=None))
    for k in range(20):
        mask = np.abs(o_c) > 1e-3  # sigma starts at 0
        ratio = o_n[mask].astype(np.float64) / o_c[mask].astype(np.float64) - 1.0
        np.testing.assert_allclose(ratio, ep.obs_noise[k][mask], atol=2e-6)
        assert np.all(np.abs(ratio) <= 0.01 + 2e-6)
        a = np.array([0.3, -0.2])
        o_n, *_ = noisy.step(a)
        o_c, *_ = clean.step(a)


def test_divert_distribution():
    eps = _episodes(W.Divert, "Divert=1.0-480")
    dlon = np.array([(e.divert_lon - e.target_lon) / D2R for e in eps])
    dlat = np.array([(e.divert_lat - e.target_lat) / D2R for e in eps])
    _assert_uniform(dlon, -1.0, 1.0, "divert longitude")
    _assert_uniform(dlat, -1.0, 1.0, "divert latitude")
    assert all(e.divert_time_s == 480.0 for e in eps)
    assert abs(np.corrcoef(dlon, dlat)[0, 1]) < 0.12


@pytest.mark.parametrize("name, t_div", [("Divert=1.0-480", 480.0), ("Divert=1.0-720", 720.0)])
def test_divert_moves_target_at_the_right_time(name, t_div, gc_distance):
    env = make_env(name, enforce_constraints=False)
    obs, info = env.reset(seed=2)
    ep = env.unwrapped.episode
    assert (ep.divert_lon, ep.divert_lat) != (ep.target_lon, ep.target_lat)
    assert info["state"]["target_theta"] == ep.target_lon
    seen_after = False
    while True:
        obs, _, term, trunc, info = env.step(np.zeros(2))
        st = info["state"]
        if st["t"] < t_div:
            assert (st["target_theta"], st["target_phi"]) == (ep.target_lon, ep.target_lat)
        else:
            seen_after = True
            assert (st["target_theta"], st["target_phi"]) == (ep.divert_lon, ep.divert_lat)
        # the observed range is to the target in force
        assert obs[3] == pytest.approx(gc_distance(st["theta"], st["phi"], st["target_theta"],
                                                   st["target_phi"]), rel=1e-6)
        if term or trunc:
            break
    assert seen_after
    assert info["miss_m"] == pytest.approx(
        gc_distance(st["theta"], st["phi"], ep.divert_lon, ep.divert_lat), rel=1e-9)


# -- seeding ----------------------------------------------------------------------------------
def _episode_bytes(ep: Episode) -> bytes:
    parts = [np.array(ep.state0).tobytes()]
    for f in ("target_lon", "target_lat", "divert_lon", "divert_lat", "divert_time_s", "v_init",
              "mass_kg", "area_m2", "lift_scale", "drag_scale", "density_scale", "gain_bank",
              "gain_aoa"):
        parts.append(np.float64(getattr(ep, f)).tobytes())
    for f in ("act_noise", "obs_noise"):
        v = getattr(ep, f)
        parts.append(b"none" if v is None else np.ascontiguousarray(v).tobytes())
    return b"".join(parts)


ALL_ON = {"obs_noise": 0.01, "mass_var": 0.1, "area_var": 0.1, "divert_deg": 1.0,
          "divert_time_s": 300.0}


@pytest.mark.parametrize("scenario, overrides", [("Optim", None), ("SN=1", None),
                                                 ("Optim", ALL_ON)])
def test_one_seed_one_episode(scenario, overrides):
    env_a = make_env(scenario, overrides)
    env_b = make_env(scenario, overrides)
    np.random.seed(1)  # noqa: NPY002 - the legacy global generator must not matter
    oa, _ = env_a.reset(seed=42)
    ea = _episode_bytes(env_a.unwrapped.episode)
    env_b.reset(seed=7)
    env_b.step(np.zeros(2))
    np.random.seed(2)  # noqa: NPY002
    ob, _ = env_b.reset(seed=42)
    assert _episode_bytes(env_b.unwrapped.episode) == ea
    assert oa.tobytes() == ob.tobytes()
    for _ in range(30):
        ra, rb = env_a.step(np.array([0.4, -0.3])), env_b.step(np.array([0.4, -0.3]))
        assert ra[0].tobytes() == rb[0].tobytes()
        assert ra[1:4] == rb[1:4]
    env_b.reset(seed=43)
    assert _episode_bytes(env_b.unwrapped.episode) != ea


@pytest.mark.parametrize("scenario, overrides", [("Optim", None), ("Optim", ALL_ON),
                                                 ("PV=10", None)])
def test_wrapper_chain_draws_like_sample_episode(scenario, overrides):
    """The wrappers draw only from the env's generator, in the canonical order."""
    env = make_env(scenario, overrides)
    s = env.unwrapped.scenario
    for seed in (0, 5, 99):
        env.reset(seed=seed)
        rng, _ = seeding.np_random(seed)
        assert _episode_bytes(env.unwrapped.episode) == _episode_bytes(sample_episode(rng, s))


def test_every_randomisation_changes_the_episode():
    env = make_env("Optim", ALL_ON)
    env.reset(seed=3)
    ep = env.unwrapped.episode
    nominal = GlideEnv("Optim", ALL_ON)
    nominal.reset(seed=3)
    nom = nominal.episode
    assert ep.state0 != nom.state0
    assert ep.lift_scale != 1.0 and ep.drag_scale != 1.0 and ep.density_scale != 1.0
    assert ep.mass_kg != nom.mass_kg and ep.area_m2 != nom.area_m2
    assert ep.act_noise is not None and ep.obs_noise is not None
    assert ep.divert_time_s == 300.0


def test_wrapper_refuses_other_envs():
    with pytest.raises(TypeError, match="GlideEnv"):
        W.ActuatorNoise(gym.make("CartPole-v1"))


def test_episode_model_reaches_the_kernel():
    """Per-episode factors change the path quantities as Eqs. 2 and 8 say."""
    env = GlideEnv("Ideal")
    _, info0 = env.reset(seed=0)
    ep = env.episode.replace(density_scale=1.1, lift_scale=1.05, drag_scale=0.95,
                             mass_kg=1043.05 * 1.1, area_m2=3.9122 * 0.9)
    _, info1 = env.set_episode(ep)
    p0, p1 = info0["path"], info1["path"]
    assert p1["heating_w_m2"] / p0["heating_w_m2"] == pytest.approx(math.sqrt(1.1), rel=1e-12)
    assert p1["dyn_pressure_pa"] / p0["dyn_pressure_pa"] == pytest.approx(1.1, rel=1e-12)
    # load = q S sqrt(CL^2 + CD^2) / m at alpha = 40 deg (CL = 1.026935, CD = 0.96160232)
    cl, cd = 1.026935, 0.9616023196299136
    ratio = 1.1 * 0.9 / 1.1 * math.hypot(1.05 * cl, 0.95 * cd) / math.hypot(cl, cd)
    assert p1["load_mps2"] / p0["load_mps2"] == pytest.approx(ratio, rel=1e-10)
