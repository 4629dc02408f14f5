"""Two reward streams: the GAE of each, their sum, hand cases and a training smoke run."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.buffers import RecurrentRolloutBuffer

from callbacks.split_discount import SplitDiscountCallback
from hgg.learn.buffers import SplitDiscountRolloutBuffer, gae

OBS = spaces.Box(-np.inf, np.inf, (3,), np.float32)
ACT = spaces.Box(-1, 1, (2,), np.float32)


def _filled(buf, rng: np.random.Generator) -> None:
    """Fill a buffer's arrays as a rollout would (episodes start at random steps)."""
    buf.reset()
    shape = (buf.buffer_size, buf.n_envs)
    buf.observations = rng.normal(size=(*shape, 3)).astype(np.float32)
    buf.rewards = rng.normal(size=shape).astype(np.float32)
    buf.values = rng.normal(size=shape).astype(np.float32)
    buf.episode_starts = (rng.random(shape) < 0.1).astype(np.float32)


def _pair(gamma: float = 0.95, gamma_bonus: float = 0.995):
    kw = dict(gae_lambda=0.9, gamma=gamma, n_envs=4)
    hs = (1, 4, 5)
    return (RecurrentRolloutBuffer(16, OBS, ACT, hs, "cpu", **kw),
            SplitDiscountRolloutBuffer(16, OBS, ACT, hs, "cpu", max_length=16,
                                       gamma_bonus=gamma_bonus, **kw))


def test_without_a_bonus_the_split_buffer_is_sb3s() -> None:
    ref, split = _pair()
    for buf in (ref, split):
        _filled(buf, np.random.default_rng(0))
    last, dones = th.tensor(np.linspace(-1, 1, 4)), np.array([0, 1, 0, 0], bool)
    ref.compute_returns_and_advantage(last, dones)
    split.bonus_value_fn = lambda o: np.zeros(len(o))
    split.last_obs = np.zeros((4, 3), np.float32)
    split.compute_returns_and_advantage(last, dones)
    np.testing.assert_allclose(split.advantages, ref.advantages, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(split.returns, ref.returns, rtol=1e-6, atol=1e-6)
    # and gae() is SB3's recursion
    np.testing.assert_allclose(
        gae(ref.rewards, ref.values, ref.episode_starts, last.numpy(), dones, 0.95, 0.9),
        ref.advantages, rtol=1e-6, atol=1e-6)


def test_equal_discounts_give_single_stream_gae_of_the_summed_values() -> None:
    """GAE is linear: with gamma_bonus = gamma, A1 + A2 is the GAE of r with V1 + V2."""
    ref, split = _pair(gamma=0.97, gamma_bonus=0.97)
    rng = np.random.default_rng(1)
    _filled(split, rng)
    split.rewards_bonus = (rng.random((16, 4)) < 0.05).astype(np.float32) * 2.0
    split.rewards = split.rewards + split.rewards_bonus
    w = np.array([0.3, -0.2, 0.5])
    split.bonus_value_fn = lambda o: np.asarray(o) @ w
    split.last_obs = rng.normal(size=(4, 3)).astype(np.float32)
    last, dones = th.tensor(rng.normal(size=4)), np.array([0, 0, 1, 0], bool)
    split.compute_returns_and_advantage(last, dones)
    v2 = split.observations @ w
    expect = gae(split.rewards, split.values + v2, split.episode_starts,
                 last.numpy() + split.last_obs @ w, dones, 0.97, 0.9)
    np.testing.assert_allclose(split.advantages, expect, rtol=1e-5, atol=1e-5)


def test_hand_case_bonus_discounted_with_its_own_gamma() -> None:
    """One env, one 3-step episode ending in the bonus, lambda = 1, zero baselines."""
    r1 = np.array([[1.0], [0.5], [0.25]], np.float32)
    b = np.array([[0.0], [0.0], [20.0]], np.float32)
    starts = np.array([[1.0], [0.0], [0.0]], np.float32)
    zero = np.zeros((3, 1), np.float32)
    a1 = gae(r1, zero, starts, np.zeros(1), np.array([True]), 0.9, 1.0)
    a2 = gae(b, zero, starts, np.zeros(1), np.array([True]), 0.99, 1.0)
    assert a1[0, 0] == pytest.approx(1.0 + 0.9 * 0.5 + 0.81 * 0.25)
    assert a2[0, 0] == pytest.approx(0.99 ** 2 * 20.0)
    assert a2[2, 0] == pytest.approx(20.0)


class _VN:
    norm_reward, epsilon, clip_reward = True, 1e-8, 10.0

    class ret_rms:  # noqa: N801
        var = np.array(4.0)


class _Model:
    def __init__(self, buf) -> None:
        self.rollout_buffer = buf
        self.seed, self.num_timesteps = 0, 0

    def get_vec_normalize_env(self):
        return _VN()


def test_the_bonus_is_booked_where_the_env_paid_it() -> None:
    _ref, buf = _pair()
    buf.reset()
    cb = SplitDiscountCallback()
    cb.model = _Model(buf)  # type: ignore[assignment]
    cb._on_training_start()
    buf.pos = 3
    infos = [{"success": True, "end_reason": "heading_error"},
             {"success": True, "end_reason": "constraint_violation"},
             {"success": False, "end_reason": "altitude_floor"}, {}]
    cb.locals = {"dones": np.array([1, 1, 1, 0], bool), "infos": infos,
                 "new_obs": np.ones((4, 3), np.float32)}
    assert cb._on_step()
    # 20 / sqrt(4): in the normalised units of the stored rewards; no bonus for a violation
    np.testing.assert_allclose(buf.rewards_bonus[3], [10.0, 0.0, 0.0, 0.0])
    assert buf.last_obs is not None and buf.last_obs.shape == (4, 3)


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="gamma_bonus"):
        SplitDiscountCallback(gamma_bonus=1.5)
    with pytest.raises(ValueError, match="positive"):
        SplitDiscountCallback(epochs=0)


def test_training_with_two_streams_runs_and_fits_the_bonus_critic() -> None:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import VecNormalize

    from callbacks.truncated_bptt import TruncatedBPTTCallback
    from hgg.envs.vec import GlideVecEnv

    th.set_num_threads(1)
    env = VecNormalize(GlideVecEnv(4, "Optim", seed=0), gamma=0.95)
    model = RecurrentPPO("MlpLstmPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0,
                         gamma=0.95, policy_kwargs={"lstm_hidden_size": 8, "net_arch": [8]})
    cb = SplitDiscountCallback(epochs=1)
    model.learn(256, callback=[TruncatedBPTTCallback(max_length=8), cb])
    assert isinstance(model.rollout_buffer, SplitDiscountRolloutBuffer)
    assert model.rollout_buffer.max_length == 8
    assert np.isfinite(cb.last_loss)
    assert np.isfinite(model.rollout_buffer.advantages).all()
