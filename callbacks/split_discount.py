"""Discount the terminal bonus apart from the shaping reward (two reward streams).

The first author's public PPO code (Aerospace-AI/RL-Meta-Learning-ACTA, ``agent.py``) keeps
two reward streams with two discounts: the per-step shaping terms with a short horizon
(0.95 in its examples) and the terminal reward with a long one (0.995). hgg's single
discount, 0.99, makes every extra guidance step worth about one more unit of shaping reward
from 500 s out, which pays a policy to bleed energy early and stretch the flight: the trained
policies arrive slower than the paper's, and slower the longer they train, and they lose the
shorter range first (docs/rounds/round1.md).

:class:`SplitDiscountCallback` keeps the algorithm's ``gamma`` for the shaping stream and
discounts the bonus of Eq. 20c with ``gamma_bonus``. The algorithm's critic learns the shaping
stream; a small feed-forward critic of the bonus stream, trained here after each rollout,
gives the second stream's baseline. The policy learns from the sum of both streams'
GAE(lambda) advantages (:class:`hgg.learn.buffers.SplitDiscountRolloutBuffer`).

List it after :class:`callbacks.truncated_bptt.TruncatedBPTTCallback` (it keeps that
callback's sequence length). Episodes that end at the time limit are treated as the
algorithm treats them for the shaping stream; for the bonus stream (paid only at a
termination) they count as ended. The bonus critic is not saved with the model: a resumed
run learns it again within a few rollouts.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from torch import nn

__all__ = ["SplitDiscountCallback"]

_NO_BONUS_ENDS = ("constraint_violation", "time_limit")


class SplitDiscountCallback(BaseCallback):
    """Two reward streams: shaping at the algorithm's ``gamma``, the bonus at ``gamma_bonus``.

    Args:
        gamma_bonus: discount of the terminal bonus stream (per 5 s guidance step).
        bonus: the bonus the env pays at a successful termination (Eq. 20c, epsilon = 20).
        hidden: width of the bonus critic's two tanh layers.
        learning_rate: Adam step size of the bonus critic.
        epochs: passes over each rollout when fitting the bonus critic.
        batch_size: minibatch size of that fit.
        verbose: 1 prints the bonus critic's loss after each rollout.
    """

    def __init__(self, gamma_bonus: float = 0.995, bonus: float = 20.0, hidden: int = 64,
                 learning_rate: float = 1.0e-3, epochs: int = 5, batch_size: int = 2048,
                 verbose: int = 0) -> None:
        super().__init__(verbose)
        if not 0.0 < float(gamma_bonus) <= 1.0:
            raise ValueError(f"gamma_bonus must lie in (0, 1], got {gamma_bonus}")
        if float(bonus) <= 0 or int(hidden) < 1 or int(epochs) < 1 or int(batch_size) < 1:
            raise ValueError("bonus, hidden, epochs and batch_size must be positive")
        self.gamma_bonus = float(gamma_bonus)
        self.bonus = float(bonus)
        self.hidden = int(hidden)
        self.learning_rate = float(learning_rate)
        self.epochs = int(epochs)
        self.batch_size = int(batch_size)
        self.critic: nn.Module | None = None
        self.optimizer: th.optim.Optimizer | None = None
        self.last_loss = float("nan")

    # -- set-up ------------------------------------------------------------------------------
    def _on_training_start(self) -> None:
        from hgg.learn.buffers import ChunkedRecurrentRolloutBuffer, SplitDiscountRolloutBuffer

        m: Any = self.model
        buf = getattr(m, "rollout_buffer", None)
        if buf is None or not hasattr(buf, "hidden_state_shape"):
            raise TypeError("SplitDiscountCallback needs sb3-contrib's RecurrentPPO")
        if not isinstance(buf, SplitDiscountRolloutBuffer):
            length = buf.max_length if isinstance(buf, ChunkedRecurrentRolloutBuffer) \
                else buf.buffer_size
            buf = SplitDiscountRolloutBuffer.like(buf, length, gamma_bonus=self.gamma_bonus)
            m.rollout_buffer = buf
        buf.gamma_bonus = self.gamma_bonus
        obs_dim = int(np.prod(buf.obs_shape))
        if self.critic is None:
            gen = th.Generator().manual_seed(int(m.seed or 0) + 7919)
            self.critic = nn.Sequential(nn.Linear(obs_dim, self.hidden), nn.Tanh(),
                                        nn.Linear(self.hidden, self.hidden), nn.Tanh(),
                                        nn.Linear(self.hidden, 1))
            with th.no_grad():  # seeded from the run seed, apart from torch's global stream
                for p in self.critic.parameters():
                    p.copy_(th.empty_like(p).uniform_(-1, 1, generator=gen)
                            / np.sqrt(max(1, p.shape[-1])))
            self.optimizer = th.optim.Adam(self.critic.parameters(), lr=self.learning_rate)
        buf.bonus_value_fn = self.values

    def values(self, obs: np.ndarray) -> np.ndarray:
        """Bonus-stream values of (normalised) observations (M, obs_dim) -> (M,)."""
        assert self.critic is not None
        with th.no_grad():
            return self.critic(th.as_tensor(obs, dtype=th.float32)).squeeze(-1).numpy()

    # -- each step: which env was paid the bonus, in the buffer's reward units ------------
    def _reward_scale(self) -> tuple[float, float]:
        vn = self.model.get_vec_normalize_env()  # type: ignore[union-attr]
        if vn is None or not vn.norm_reward:
            return 1.0, float("inf")
        return float(np.sqrt(vn.ret_rms.var + vn.epsilon)), float(vn.clip_reward)

    def _on_step(self) -> bool:
        from hgg.learn.buffers import SplitDiscountRolloutBuffer

        buf: Any = getattr(self.model, "rollout_buffer", None)
        if not isinstance(buf, SplitDiscountRolloutBuffer):
            raise RuntimeError("the rollout buffer was replaced after SplitDiscountCallback "
                               "set it up; list this callback after TruncatedBPTTCallback")
        dones = self.locals["dones"]
        infos = self.locals["infos"]
        paid = np.array([bool(d) and bool(i.get("success")) and i.get("end_reason")
                         not in _NO_BONUS_ENDS for d, i in zip(dones, infos, strict=True)])
        scale, clip = self._reward_scale()
        # SB3 adds the step to the buffer right after this callback, at buf.pos.
        buf.rewards_bonus[buf.pos] = np.minimum(paid * (self.bonus / scale), clip)
        buf.last_obs = np.array(self.locals["new_obs"], dtype=np.float32, copy=True)
        return True

    # -- after each rollout: fit the bonus critic to its lambda-returns --------------------
    def _on_rollout_end(self) -> None:
        assert self.critic is not None and self.optimizer is not None
        buf: Any = getattr(self.model, "rollout_buffer", None)
        x = th.as_tensor(buf.observations.reshape((-1, *buf.obs_shape)), dtype=th.float32)
        y = th.as_tensor(buf.returns_bonus.reshape(-1), dtype=th.float32)
        gen = th.Generator().manual_seed(int(self.model.num_timesteps))  # type: ignore[union-attr]
        losses = []
        for _ in range(self.epochs):
            order = th.randperm(x.shape[0], generator=gen)
            for k in range(0, x.shape[0], self.batch_size):
                idx = order[k:k + self.batch_size]
                loss = nn.functional.mse_loss(self.critic(x[idx]).squeeze(-1), y[idx])
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                losses.append(loss.item())
        self.last_loss = float(np.mean(losses))
        self.logger.record("train/bonus_value_loss", self.last_loss)
        self.logger.record("train/bonus_value_mean", float(buf.values_bonus.mean()))
        if self.verbose:
            print(f"bonus critic loss {self.last_loss:.4g}")
