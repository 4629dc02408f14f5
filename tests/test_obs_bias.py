"""The per-episode sensor scale-factor bias ``obs_bias``: one factor per element per flight."""

from __future__ import annotations

import numpy as np
import pytest

from hgg.envs import GlideEnv, GlideVecEnv, make_env
from hgg.envs import wrappers as W
from hgg.model import randomisation as rnd
from hgg.model.params import ParameterError
from hgg.model.scenarios import SCENARIOS, get_scenario


def test_no_named_scenario_draws_a_bias():
    for name, s in SCENARIOS.items():
        assert s.randomisation.obs_bias == 0.0, name
        assert rnd.sample_sensor_bias not in rnd.randomisers(s), name
    with pytest.raises(ParameterError, match="obs_bias"):
        get_scenario("Optim", {"obs_bias": 1.0})


def test_bias_is_one_factor_per_element_held_all_flight():
    s = get_scenario("Optim", {"obs_bias": 0.05})
    assert rnd.randomisers(s)[-1] is rnd.sample_sensor_bias  # drawn last
    biases = []
    for seed in range(40):
        ep = rnd.sample_episode(np.random.default_rng(seed), s)
        f = ep.obs_noise
        assert f is not None and f.shape == (rnd.max_guidance_steps(s), 9)
        np.testing.assert_array_equal(f, np.broadcast_to(f[0], f.shape))  # constant in time
        biases.append(f[0])
    b = np.concatenate(biases)
    assert np.all(np.abs(b) <= 0.05) and b.min() < -0.04 and b.max() > 0.04
    assert len(np.unique(np.round(biases[0], 12))) == 9  # a different factor per element


def test_bias_multiplies_the_per_step_noise_and_leaves_other_draws_alone():
    noisy = get_scenario("SN=1")
    both = get_scenario("SN=1", {"obs_bias": 0.02})
    for seed in (3, 11):
        a = rnd.sample_episode(np.random.default_rng(seed), noisy)
        b = rnd.sample_episode(np.random.default_rng(seed), both)
        assert a.state0 == b.state0 and a.gain_bank == b.gain_bank  # same other draws
        np.testing.assert_array_equal(a.act_noise, b.act_noise)
        ratio = (1.0 + b.obs_noise) / (1.0 + a.obs_noise)
        np.testing.assert_allclose(ratio, np.broadcast_to(ratio[0], ratio.shape), rtol=1e-12)
        assert np.all(np.abs(ratio[0] - 1.0) <= 0.02 + 1e-12)


def test_observations_carry_the_bias():
    over = {"obs_bias": 0.03}
    env = W.SensorBias(GlideEnv("Optim", over))
    clean = GlideEnv("Optim", over)
    o_b, _ = env.reset(seed=5)
    ep = env.unwrapped.episode
    clean.reset(seed=0)
    o_c, _ = clean.set_episode(ep.replace(obs_noise=None))
    mask = np.abs(o_c) > 1e-3
    ratio = o_b[mask].astype(np.float64) / o_c[mask].astype(np.float64) - 1.0
    np.testing.assert_allclose(ratio, ep.obs_noise[0][mask], atol=2e-6)
    assert np.any(np.abs(ratio) > 1e-3)


def test_gym_and_batched_env_draw_the_same_biased_episode():
    over = {"obs_bias": 0.04, "obs_noise": 0.01}
    gym_env = make_env("Optim", over)
    assert isinstance(gym_env, W.SensorBias)
    vec = GlideVecEnv(1, "Optim", over, seed=123)
    o_vec = vec.reset()
    o_gym, _ = gym_env.reset(seed=123)
    np.testing.assert_array_equal(o_vec[0], o_gym)
    np.testing.assert_array_equal(vec.sim.episodes[0].obs_noise, gym_env.unwrapped.episode.obs_noise)
