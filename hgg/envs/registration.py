"""The env's Gymnasium id, its registration, and the factory the registry calls.

``import hgg`` registers ``hgg/HypersonicGlide-v0`` from here. This module imports nothing
heavy at load time, so registering costs no compilation: the env modules (and numba's kernel)
load only when an env is made.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from hgg.model.params import Scenario

__all__ = ["ENV_ID", "make_env", "register"]

ENV_ID = "hgg/HypersonicGlide-v0"
"""The Gymnasium id of the glide env."""


def register() -> None:
    """Register :data:`ENV_ID` with Gymnasium (once; a second call does nothing)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="hgg.envs:make_env")


def make_env(
    scenario: str | Scenario = "Optim",
    overrides: Mapping[str, Any] | None = None,
    enforce_constraints: bool | None = None,
) -> gym.Env[np.ndarray, np.ndarray]:
    """A :class:`~hgg.envs.glide.GlideEnv` wrapped in the randomisation wrappers its scenario
    switches on.

    This is the entry point of ``hgg/HypersonicGlide-v0``; arguments as for
    :class:`~hgg.envs.glide.GlideEnv`.
    """
    from hgg.envs.glide import GlideEnv
    from hgg.envs.wrappers import WRAPPER_FOR
    from hgg.model.randomisation import randomisers

    env: gym.Env[np.ndarray, np.ndarray] = GlideEnv(scenario, overrides, enforce_constraints)
    for sampler in randomisers(env.unwrapped.scenario):  # type: ignore[attr-defined]
        env = WRAPPER_FOR[sampler](env)
    return env
