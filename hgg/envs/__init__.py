"""Environments: the Gymnasium env, its randomisation wrappers, and the batched VecEnv."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from hgg import ENV_ID
from hgg.envs.glide import GlideEnv
from hgg.envs.vec import GlideVecEnv
from hgg.envs.wrappers import WRAPPER_FOR
from hgg.model.params import Scenario
from hgg.model.randomisation import randomisers

__all__ = ["GlideEnv", "GlideVecEnv", "make_env", "ENV_ID"]

def make_env(
    scenario: str | Scenario = "Optim",
    overrides: Mapping[str, Any] | None = None,
    enforce_constraints: bool | None = None,
) -> gym.Env[np.ndarray, np.ndarray]:
    """A :class:`GlideEnv` wrapped in the randomisation wrappers its scenario switches on.

    This is the entry point of ``hgg/HypersonicGlide-v0``; arguments as for
    :class:`GlideEnv`.
    """
    env: gym.Env[np.ndarray, np.ndarray] = GlideEnv(scenario, overrides, enforce_constraints)
    for sampler in randomisers(env.unwrapped.scenario):  # type: ignore[attr-defined]
        env = WRAPPER_FOR[sampler](env)
    return env
