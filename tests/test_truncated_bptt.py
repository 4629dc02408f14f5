"""Truncated-BPTT training sequences: the chunked rollout buffer and its callback."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from sb3_contrib import RecurrentPPO
from sb3_contrib.common.recurrent.buffers import RecurrentRolloutBuffer
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from callbacks.truncated_bptt import TruncatedBPTTCallback
from hgg.envs.vec import GlideVecEnv
from hgg.learn.buffers import ChunkedRecurrentRolloutBuffer
from hgg.learn.policies import FusedLstmPolicy, table5_policy_kwargs

N_ENVS, N_STEPS = 4, 64


@pytest.fixture(scope="module")
def filled():
    """A model after one rollout and update, its buffer chunked every 10 steps."""
    th.set_num_threads(1)
    env = VecNormalize(GlideVecEnv(N_ENVS, "Optim", seed=3), gamma=0.99)
    model = RecurrentPPO(FusedLstmPolicy, env, n_steps=N_STEPS, batch_size=64, n_epochs=1,
                         policy_kwargs=table5_policy_kwargs(), seed=0)
    cb = TruncatedBPTTCallback(10)
    model.learn(N_ENVS * N_STEPS, callback=cb)
    return model


def _env_change(buf):
    ec = np.zeros((buf.buffer_size, buf.n_envs))
    ec[0] = 1.0
    return buf.swap_and_flatten(ec)


def test_callback_swaps_in_the_chunked_buffer_with_the_same_settings(filled):
    buf = filled.rollout_buffer
    assert isinstance(buf, ChunkedRecurrentRolloutBuffer) and buf.max_length == 10
    assert (buf.buffer_size, buf.n_envs, buf.gamma, buf.gae_lambda) == (
        N_STEPS, N_ENVS, filled.gamma, filled.gae_lambda)


def test_without_cuts_the_minibatch_is_the_parents_exactly(filled):
    buf = ChunkedRecurrentRolloutBuffer.like(filled.rollout_buffer, 10**6)
    src = filled.rollout_buffer
    for name in ("observations", "actions", "values", "log_probs", "advantages", "returns",
                 "episode_starts", "hidden_states_pi", "cell_states_pi", "hidden_states_vf",
                 "cell_states_vf"):
        setattr(buf, name, getattr(src, name).copy())
    ec = _env_change(buf)
    for start in (0, 37, 150):
        idx = np.arange(start, start + 100) % (N_ENVS * N_STEPS)
        ours = buf._get_samples(idx, ec)
        ref = RecurrentRolloutBuffer._get_samples(buf, idx, ec)
        for name in ours._fields:
            a, b = getattr(ours, name), getattr(ref, name)
            pairs = zip([*a.pi, *a.vf], [*b.pi, *b.vf], strict=True) if name == "lstm_states" else [(a, b)]
            for x, y in pairs:
                assert x.dtype == y.dtype and x.shape == y.shape and th.equal(x, y), name


def test_sequences_are_cut_and_resume_from_the_stored_state(filled):
    buf = filled.rollout_buffer
    idx = np.arange(N_ENVS * N_STEPS)
    s = buf._get_samples(idx, _env_change(buf))
    n_seq = s.lstm_states.pi[0].shape[1]
    length = s.mask.shape[0] // n_seq
    assert length <= 10
    mask = s.mask.reshape(n_seq, length).numpy()
    assert mask.sum() == len(idx)  # every step once, nothing lost
    # each sequence starts at a stored step: its initial state is the stored one there
    starts = idx[buf.seq_start_indices]
    np.testing.assert_array_equal(s.lstm_states.pi[0].numpy(),
                                  buf.hidden_states_pi[starts].swapaxes(0, 1))
    steps_in_env = starts % N_STEPS
    cut_only = steps_in_env % 10 == 0
    assert cut_only.sum() >= N_ENVS * (N_STEPS // 10)
    # a cut that is not an episode start keeps the stored state (episode_starts stays 0)
    first = s.episode_starts.reshape(n_seq, length)[:, 0].numpy()
    np.testing.assert_array_equal(first, buf.episode_starts[starts].ravel())


def test_bad_arguments_are_refused():
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ValueError, match="max_length"):
            TruncatedBPTTCallback(bad)  # type: ignore[arg-type]
    model = PPO("MlpPolicy", GlideVecEnv(2, seed=0), n_steps=8, batch_size=16)
    with pytest.raises(TypeError, match="recurrent"):
        model.learn(16, callback=TruncatedBPTTCallback(8))
