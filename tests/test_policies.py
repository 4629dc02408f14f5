"""Table 5 networks and the fused recurrent pass (exact against sb3-contrib's per-step path)."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.buffers import RecurrentRolloutBuffer
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from sb3_contrib.common.recurrent.type_aliases import RNNStates

from hgg.learn.policies import (
    FusedGruPolicy,
    FusedLstmPolicy,
    TanhMlpFeatures,
    table5_policy_kwargs,
)

OBS = spaces.Box(-np.inf, np.inf, shape=(9,), dtype=np.float32)
ACT = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


def _lr(_progress: float) -> float:
    return 1e-3


def _stock_kwargs() -> dict:
    return {
        "features_extractor_class": TanhMlpFeatures,
        "features_extractor_kwargs": {"features_dim": 90},
        "share_features_extractor": False,
        "lstm_hidden_size": 42,
        "net_arch": {"pi": [20], "vf": [5]},
        "activation_fn": th.nn.Tanh,
    }


def _filled_buffer(n_envs: int, n_steps: int, width: int, seed: int = 0) -> RecurrentRolloutBuffer:
    """A rollout buffer with random data and episode starts scattered through it."""
    rng = np.random.default_rng(seed)
    buf = RecurrentRolloutBuffer(n_steps, OBS, ACT, (n_steps, 1, n_envs, width), "cpu", n_envs=n_envs)
    for _t in range(n_steps):
        h = th.as_tensor(rng.normal(size=(1, n_envs, width)), dtype=th.float32)
        c = th.as_tensor(rng.normal(size=(1, n_envs, width)), dtype=th.float32)
        buf.add(
            rng.normal(size=(n_envs, 9)).astype(np.float32),
            rng.uniform(-1, 1, size=(n_envs, 2)).astype(np.float32),
            rng.normal(size=n_envs).astype(np.float32),
            rng.random(n_envs) < 0.04,
            th.zeros(n_envs),
            th.zeros(n_envs),
            lstm_states=RNNStates((h, c), (h.clone(), c.clone())),
        )
    buf.compute_returns_and_advantage(th.zeros(n_envs), np.zeros(n_envs))
    return buf


def test_fused_matches_stock_values_and_log_probs() -> None:
    th.manual_seed(0)
    stock = RecurrentActorCriticPolicy(OBS, ACT, _lr, **_stock_kwargs())
    fused = FusedLstmPolicy(OBS, ACT, _lr, **_stock_kwargs())
    fused.load_state_dict(stock.state_dict())
    buf = _filled_buffer(n_envs=8, n_steps=96, width=42)
    n_mid_starts = 0
    for batch in buf.get(8 * 96 // 4):
        starts = batch.episode_starts
        assert starts.sum() > 0  # the stock path steps one at a time here
        v0, lp0, ent0 = stock.evaluate_actions(batch.observations, batch.actions, batch.lstm_states, starts)
        v1, lp1, ent1 = fused.evaluate_actions(batch.observations, batch.actions, batch.lstm_states, starts)
        mask = batch.mask > 0
        assert th.allclose(v0.flatten()[mask], v1.flatten()[mask], atol=1e-6, rtol=0)
        assert th.allclose(lp0[mask], lp1[mask], atol=1e-6, rtol=0)
        # gradients agree too
        stock.zero_grad()
        fused.zero_grad()
        (v0.flatten()[mask].sum() + lp0[mask].sum()).backward()
        (v1.flatten()[mask].sum() + lp1[mask].sum()).backward()
        for (name, p0), p1 in zip(stock.named_parameters(), fused.parameters(), strict=True):
            if p0.grad is not None:
                assert th.allclose(p0.grad, p1.grad, atol=1e-4, rtol=1e-4), name
        n_mid_starts += int(starts.sum())
    assert n_mid_starts > 0


def test_fused_falls_back_when_episode_starts_inside_a_sequence() -> None:
    th.manual_seed(1)
    stock = RecurrentActorCriticPolicy(OBS, ACT, _lr, lstm_hidden_size=8)
    fused = FusedLstmPolicy(OBS, ACT, _lr, lstm_hidden_size=8)
    fused.load_state_dict(stock.state_dict())
    n_seq, L = 3, 10
    obs = th.randn(n_seq * L, 9)
    starts = th.zeros(n_seq * L)
    starts[[0, 4, 17]] = 1.0  # starts in the middle of sequences 0 and 1
    state = (th.randn(1, n_seq, 8), th.randn(1, n_seq, 8))
    states = RNNStates(state, state)
    act = th.rand(n_seq * L, 2)
    v0, lp0, _ = stock.evaluate_actions(obs, act, states, starts)
    v1, lp1, _ = fused.evaluate_actions(obs, act, states, starts)
    assert th.allclose(v0, v1, atol=1e-6) and th.allclose(lp0, lp1, atol=1e-6)


def test_table5_network_shapes() -> None:
    pol = FusedLstmPolicy(OBS, ACT, _lr, **table5_policy_kwargs())
    assert pol.pi_features_extractor.features_dim == 90
    assert pol.lstm_actor.hidden_size == 42 and pol.lstm_critic.hidden_size == 21
    assert [m.out_features for m in pol.mlp_extractor.policy_net if isinstance(m, th.nn.Linear)] == [20]
    assert [m.out_features for m in pol.mlp_extractor.value_net if isinstance(m, th.nn.Linear)] == [5]
    assert isinstance(pol.mlp_extractor.policy_net[1], th.nn.Tanh)
    # one step of acting on a batch of 5, state kept 42 wide (critic part zero-padded)
    obs = th.randn(5, 9)
    z = th.zeros(1, 5, 42)
    act, val, logp, st = pol(obs, RNNStates((z, z), (z, z)), th.ones(5))
    assert act.shape == (5, 2) and val.shape == (5, 1) and logp.shape == (5,)
    assert st.vf[0].shape == (1, 5, 42) and th.all(st.vf[0][..., 21:] == 0)


@pytest.mark.parametrize("cls", [FusedLstmPolicy, FusedGruPolicy])
def test_fused_equals_step_by_step(cls) -> None:
    th.manual_seed(2)
    pol = cls(OBS, ACT, _lr, **table5_policy_kwargs())
    n_seq, L = 4, 12
    feats = th.randn(n_seq * L, 90)
    starts = th.zeros(n_seq * L)
    starts[[0, 2 * L]] = 1.0  # sequences 0 and 2 begin an episode
    state = (th.randn(1, n_seq, 42), th.randn(1, n_seq, 42))
    for rnn in (pol.lstm_actor, pol.lstm_critic):
        out, _ = pol._process_sequence(feats, state, starts, rnn)
        # reference: one step at a time, state zeroed at the starts
        x = feats.reshape(n_seq, L, 90)
        hs = rnn.hidden_size
        keep = (1 - starts.reshape(n_seq, L)[:, 0]).view(1, n_seq, 1)
        h, c = keep * state[0][..., :hs], keep * state[1][..., :hs]
        ref = []
        for t in range(L):
            if isinstance(rnn, th.nn.LSTM):
                o, (h, c) = rnn(x[:, t].unsqueeze(0), (h, c))
            else:
                o, h = rnn(x[:, t].unsqueeze(0), h)
            ref.append(o[0])
        ref_t = th.stack(ref, 1).reshape(n_seq * L, hs)
        assert th.allclose(out, ref_t, atol=1e-6)


def test_gru_policy_trains() -> None:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    th.set_num_threads(1)
    env = VecNormalize(GlideVecEnv(8, "Optim", seed=5), gamma=0.99)
    model = RecurrentPPO(
        FusedGruPolicy, env, n_steps=64, batch_size=128, n_epochs=2, seed=0,
        policy_kwargs=table5_policy_kwargs(),
    )
    assert isinstance(model.policy.lstm_actor, th.nn.GRU)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(2 * 8 * 64)
    after = list(model.policy.parameters())
    assert model.num_timesteps == 2 * 8 * 64
    assert all(th.isfinite(p).all() for p in after)
    assert any(not th.equal(a, b) for a, b in zip(before, after, strict=True))
    changed_rnn = [not th.equal(a, b) for (n, _), a, b in zip(
        model.policy.named_parameters(), before, after, strict=True) if "lstm_actor" in n]
    assert any(changed_rnn)
    env.close()


class _CountingPolicy(FusedLstmPolicy):
    """Counts the length-bucketed passes (to check the fast path is the one tested)."""

    calls = 0

    def _bucketed_sequence(self, *args, **kwargs):
        type(self).calls += 1
        return super()._bucketed_sequence(*args, **kwargs)


def test_length_bucketed_pass_is_used_and_exact() -> None:
    th.manual_seed(3)
    kw = table5_policy_kwargs()
    fast = _CountingPolicy(OBS, ACT, _lr, **kw)
    plain = FusedLstmPolicy(OBS, ACT, _lr, **kw)
    plain.n_length_buckets = 1  # one call over the padded batch
    plain.load_state_dict(fast.state_dict())
    buf = _filled_buffer(n_envs=8, n_steps=96, width=42, seed=4)
    for batch in buf.get(8 * 96 // 3):
        args = (batch.observations, batch.actions, batch.lstm_states, batch.episode_starts)
        v0, lp0, _ = plain.evaluate_actions(*args)
        v1, lp1, _ = fast.evaluate_actions(*args)
        mask = batch.mask > 0
        assert th.allclose(v0.flatten()[mask], v1.flatten()[mask], atol=1e-6, rtol=0)
        assert th.allclose(lp0[mask], lp1[mask], atol=1e-6, rtol=0)
    assert _CountingPolicy.calls == 2 * 3  # actor and critic, 3 minibatches
