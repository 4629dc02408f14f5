"""A recurrent rollout buffer whose training sequences are at most a given length.

See :mod:`callbacks.truncated_bptt` for why and how it is switched on.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.recurrent.buffers import RecurrentRolloutBuffer
from sb3_contrib.common.recurrent.type_aliases import RecurrentRolloutBufferSamples, RNNStates

__all__ = ["ChunkedRecurrentRolloutBuffer", "SplitDiscountRolloutBuffer", "gae"]


class ChunkedRecurrentRolloutBuffer(RecurrentRolloutBuffer):
    """sb3-contrib's :class:`RecurrentRolloutBuffer`, with sequences cut every ``max_length``
    steps of each env as well as where an episode starts.

    A cut that is not an episode start keeps the recurrent state stored for that step (its
    ``episode_starts`` entry stays 0), so the policy resumes from where the rollout was.

    Args:
        *args: as :class:`RecurrentRolloutBuffer`.
        max_length: longest sequence [steps].
        **kwargs: as :class:`RecurrentRolloutBuffer`.
    """

    def __init__(self, *args: Any, max_length: int = 32, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if max_length < 1:
            raise ValueError(f"max_length must be at least 1, got {max_length}")
        self.max_length = int(max_length)
        # Flattened env-major like the buffer's own arrays: index env * buffer_size + step.
        step = np.arange(self.buffer_size)
        self._cuts = np.tile((step % self.max_length == 0).astype(np.float32), self.n_envs)

    @classmethod
    def like(cls, buf: RecurrentRolloutBuffer, max_length: int, **kwargs: Any) -> Any:
        """A new, empty buffer of this class with the settings of ``buf``, sequences cut at
        ``max_length``; ``kwargs`` are a subclass's own settings."""
        return cls(
            buf.buffer_size, buf.observation_space, buf.action_space, buf.hidden_state_shape,
            buf.device, gae_lambda=buf.gae_lambda, gamma=buf.gamma, n_envs=buf.n_envs,
            max_length=max_length, **kwargs,
        )

    def _get_samples(  # type: ignore[override]
        self, batch_inds: np.ndarray, env_change: np.ndarray, env: Any = None
    ) -> RecurrentRolloutBufferSamples:
        """The parent's minibatch, with the extra cuts, padded with array indexing.

        Same tensors as :meth:`RecurrentRolloutBuffer._get_samples` (tested), but the
        sequences are gathered by one index array instead of a Python loop over sequences,
        which would cost more than the update itself with hundreds of short sequences.
        """
        cuts = self._cuts.reshape(env_change.shape)  # SB3 flattens env_change to (N, 1)
        first = np.logical_or(
            self.episode_starts[batch_inds].ravel() > 0, np.maximum(env_change, cuts)[batch_inds].ravel() > 0
        )
        first[0] = True
        seq_start = np.flatnonzero(first)
        lengths = np.diff(np.append(seq_start, batch_inds.shape[0]))
        n_seq, max_len = seq_start.shape[0], int(lengths.max())
        t = np.arange(max_len)
        valid = t[None, :] < lengths[:, None]  # (n_seq, max_len)
        rows = batch_inds[np.where(valid, seq_start[:, None] + t[None, :], 0)]
        # kept for code that reads them after a call, as the parent's
        self.seq_start_indices = seq_start  # type: ignore[assignment]

        def padded(arr: np.ndarray) -> th.Tensor:
            out = arr[rows]
            out[~valid] = 0
            return self.to_torch(out.reshape((n_seq * max_len, *arr.shape[1:])))

        def flat(arr: np.ndarray) -> th.Tensor:
            return padded(arr.reshape(arr.shape[0])).flatten()

        starts = batch_inds[seq_start]

        def state(arr: np.ndarray) -> th.Tensor:
            # (N, layers, width) -> (layers, n_seq, width)
            return self.to_torch(arr[starts].swapaxes(0, 1)).contiguous()

        return RecurrentRolloutBufferSamples(
            observations=padded(self.observations),
            actions=padded(self.actions),
            old_values=flat(self.values),
            old_log_prob=flat(self.log_probs),
            advantages=flat(self.advantages),
            returns=flat(self.returns),
            lstm_states=RNNStates(
                (state(self.hidden_states_pi), state(self.cell_states_pi)),
                (state(self.hidden_states_vf), state(self.cell_states_vf)),
            ),
            episode_starts=flat(self.episode_starts),
            mask=self.to_torch(valid.astype(np.float32).ravel()),
        )


def gae(
    rewards: np.ndarray,
    values: np.ndarray,
    episode_starts: np.ndarray,
    last_values: np.ndarray,
    dones: np.ndarray,
    gamma: float,
    gae_lambda: float,
) -> np.ndarray:
    """GAE(lambda) advantages of one reward stream, as SB3's rollout buffer computes them.

    Args:
        rewards, values, episode_starts: (steps, n_envs) arrays of the rollout.
        last_values: (n_envs,) value of the observation after the last step.
        dones: (n_envs,) whether the last step ended its episode.
        gamma: discount of this stream.
        gae_lambda: GAE lambda.

    Returns:
        (steps, n_envs) advantages; the lambda-returns are ``advantages + values``.
    """
    adv = np.zeros_like(rewards)
    last = np.zeros(rewards.shape[1], dtype=rewards.dtype)
    for t in reversed(range(rewards.shape[0])):
        if t == rewards.shape[0] - 1:
            live, nxt = 1.0 - dones.astype(np.float32), last_values
        else:
            live, nxt = 1.0 - episode_starts[t + 1], values[t + 1]
        delta = rewards[t] + gamma * nxt * live - values[t]
        last = delta + gamma * gae_lambda * live * last
        adv[t] = last
    return adv


class SplitDiscountRolloutBuffer(ChunkedRecurrentRolloutBuffer):
    """A chunked recurrent buffer whose terminal bonus is discounted apart from the rest.

    The reward is split into two streams, as in the first author's public PPO code: the
    per-step shaping and control terms, discounted with the algorithm's ``gamma``, and the
    terminal bonus (Eq. 20c), discounted with ``gamma_bonus`` (closer to 1). Each stream has
    its own GAE; the policy learns from their sum, the algorithm's critic from the first
    stream's returns, and a separate bonus critic (``bonus_value_fn``, trained by
    :class:`callbacks.split_discount.SplitDiscountCallback`) from the second's.

    Why: with one discount near 1, a flight that lasts longer collects more shaping reward,
    which pays the policy to bleed energy early and arrive slow; a short shaping horizon
    removes that pull while the bonus still reaches back over the whole approach.

    Attributes set by the callback: ``gamma_bonus``; ``bonus_value_fn`` (normalised
    observations (M, obs_dim) -> values (M,)); ``last_obs`` (the observations after the
    rollout's last step); ``rewards_bonus`` filled step by step (in the buffer's reward
    units).
    """

    def __init__(self, *args: Any, gamma_bonus: float = 0.995, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.gamma_bonus = float(gamma_bonus)
        self.bonus_value_fn: Any = None
        self.last_obs: np.ndarray | None = None

    def reset(self) -> None:
        super().reset()
        self.rewards_bonus: np.ndarray = np.zeros((self.buffer_size, self.n_envs), np.float32)
        self.values_bonus: np.ndarray = np.zeros((self.buffer_size, self.n_envs), np.float32)
        self.returns_bonus: np.ndarray = np.zeros((self.buffer_size, self.n_envs), np.float32)

    def compute_returns_and_advantage(self, last_values: th.Tensor, dones: np.ndarray) -> None:
        if self.bonus_value_fn is None or self.last_obs is None:
            super().compute_returns_and_advantage(last_values, dones)
            return
        last_v = last_values.clone().cpu().numpy().flatten()
        # The stored rewards are the sum; the shaping stream is what the bonus leaves (it
        # also keeps SB3's time-limit bootstrap, which is added to the stored reward).
        shaping = self.rewards - self.rewards_bonus
        adv1 = gae(shaping, self.values, self.episode_starts, last_v, dones, self.gamma,
                   self.gae_lambda)
        obs = self.observations.reshape((-1, *self.obs_shape))
        vb: np.ndarray = np.asarray(self.bonus_value_fn(obs), dtype=np.float32)
        self.values_bonus = vb.reshape(self.values.shape)
        last_vb = np.asarray(self.bonus_value_fn(self.last_obs), dtype=np.float32).ravel()
        adv2 = gae(self.rewards_bonus, self.values_bonus, self.episode_starts, last_vb, dones,
                   self.gamma_bonus, self.gae_lambda)
        self.advantages = (adv1 + adv2).astype(np.float32)
        self.returns = (adv1 + self.values).astype(np.float32)  # the algorithm's critic
        self.returns_bonus = (adv2 + self.values_bonus).astype(np.float32)
