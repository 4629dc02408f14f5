"""What flies the glider in an evaluation: a learned policy or the LQR tracker.

A controller acts on a :class:`~hgg.envs.GlideVecEnv` batch. It is given the observations the
env returned and the env itself (so a state-feedback controller such as the LQR can read the
navigation state ``env.sim.X`` and the flight time ``env.sim.T``), plus the episode-start flags
SB3 uses to reset recurrent state.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from hgg.envs.vec import GlideVecEnv

__all__ = ["Controller"]


@runtime_checkable
class Controller(Protocol):
    """Maps a batch of observations to a batch of actions in [-1, 1]^2."""

    name: str

    def reset(self, num_envs: int) -> None:
        """Forget all internal state; the next call starts ``num_envs`` new episodes."""

    def act(self, obs: np.ndarray, env: GlideVecEnv, episode_start: np.ndarray) -> np.ndarray:
        """Actions (N, 2) for observations ``obs`` (N, 9).

        Args:
            obs: observations as the env returned them (unnormalised, float32).
            env: the batched env being flown (read-only use).
            episode_start: (N,) bool, True where an episode has just begun.
        """
