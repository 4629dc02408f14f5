"""A recurrent SB3 policy as a deterministic, batched :class:`hgg.envs.controller.Controller`."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from hgg.envs.vec import GlideVecEnv
from hgg.model.params import (
    OBSERVATION_FIELDS,
    ParameterError,
    Scenario,
    observation_settings,
    observation_size_of,
)

__all__ = ["PRECISIONS", "PolicyController", "PolicyLoadError", "check_observation",
           "controller_for_model", "training_observation"]

PRECISIONS: dict[str, th.dtype] = {"float32": th.float32, "float64": th.float64}
"""Floating-point precisions a policy can fly in (:meth:`PolicyController.with_precision`):
float32 is how it was trained; float64 is the reference for a double-precision export."""


class PolicyLoadError(RuntimeError):
    """A policy file that is missing, unreadable or made for another problem."""


class PolicyController:
    """A recurrent SB3 policy flying a :class:`GlideVecEnv` batch, deterministically.

    Applies the saved observation normalisation, keeps the recurrent state of each of the N
    envs across calls and zeroes it where ``episode_start`` is set.

    Args:
        policy: a ``RecurrentActorCriticPolicy`` (or subclass), in eval mode on CPU.
        obs_mean: (obs_dim,) running mean of the raw observations (SI units).
        obs_var: (obs_dim,) running variance.
        clip_obs: normalised observations are clipped to +-clip_obs.
        epsilon: added to the variance before the square root.
        name: label used in reports.
        observation: the observation settings it was trained with
            (:func:`hgg.model.params.observation_settings`); every scenario it flies gets them
            (:func:`hgg.model.scenarios.scenario_for`). ``None``: the defaults.
    """

    def __init__(
        self,
        policy: Any,
        obs_mean: np.ndarray | None,
        obs_var: np.ndarray | None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        name: str = "meta-RL",
        observation: dict[str, Any] | None = None,
    ) -> None:
        self.policy = policy
        self.observation = check_observation(observation or {}, name)
        #: observation elements it reads (params.observation_size: 9, 12 with rotation inputs)
        self.obs_dim = observation_size_of(self.observation)
        self.policy.set_training_mode(False)
        self.name = name
        self.obs_mean = None if obs_mean is None else np.asarray(obs_mean, dtype=np.float64)
        self.obs_std = None if obs_var is None else np.sqrt(np.asarray(obs_var) + epsilon)
        self.clip_obs = float(clip_obs)
        self._state: tuple[th.Tensor, th.Tensor] | None = None
        self._n = 0
        #: the VecNormalize file the statistics came from (checkpoint .zip loads), else None
        self.stats_path: Path | None = None
        #: the model file flown when the path given named a folder holding several (an
        #: rl_zoo3 run), so that provenance records that file; else None
        self.path: Path | None = None
        #: the network's floating-point precision (a key of PRECISIONS)
        self.precision = "float32"

    def with_precision(self, precision: str) -> PolicyController:
        """This policy flown in ``precision``: ``self`` for its own, else a copy whose network
        parameters are cast (the normaliser, recurrent state and every layer then compute in
        that precision; the policy this controller holds is not changed).

        Raises:
            ValueError: an unknown precision.
            PolicyLoadError: a policy that only its float32 path can fly (squashed or gSDE
                actions, a non-Gaussian action distribution, a non-Box observation space).
        """
        if precision not in PRECISIONS:
            raise ValueError(f"unknown precision {precision!r}; use {', '.join(PRECISIONS)}")
        if precision == self.precision:
            return self
        if precision != "float32":
            _check_plain_gaussian(self.policy, self.name)
        twin = copy.copy(self)
        twin.policy = copy.deepcopy(self.policy).to(PRECISIONS[precision])
        twin.precision = precision
        twin._state, twin._n = None, 0
        return twin

    def reset(self, num_envs: int) -> None:
        """Zero the recurrent state of ``num_envs`` new episodes."""
        shape = self.policy.lstm_hidden_state_shape
        zeros = th.zeros((shape[0], num_envs, shape[2]), dtype=PRECISIONS[self.precision])
        self._state = (zeros, zeros.clone())
        self._n = num_envs

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        """Observations as the network saw them in training (float32; float64 in float64)."""
        dtype = np.float64 if self.precision == "float64" else np.float32
        if self.obs_mean is None or self.obs_std is None:
            return np.asarray(obs, dtype=dtype)
        z = (np.asarray(obs, dtype=np.float64) - self.obs_mean) / self.obs_std
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(dtype)

    def act(
        self, obs: np.ndarray, env: GlideVecEnv | None, episode_start: np.ndarray
    ) -> np.ndarray:
        """Deterministic actions (N, 2) in [-1, 1] for raw observations (N, obs_dim)."""
        obs = np.asarray(obs)
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(f"expected observations of shape (N, {self.obs_dim}), got {obs.shape}")
        if self._state is None or self._n != obs.shape[0]:
            self.reset(obs.shape[0])
        assert self._state is not None
        x = th.as_tensor(self.normalise(obs))
        starts = th.as_tensor(np.asarray(episode_start, dtype=np.float32).reshape(-1))
        with th.no_grad():
            actions = self._deterministic_action(x, starts)
        return np.clip(actions.numpy(), -1.0, 1.0)

    def _deterministic_action(self, x: th.Tensor, starts: th.Tensor) -> th.Tensor:
        """The actor's deterministic action (N, 2), carrying ``self._state``."""
        p = self.policy
        if self.precision == "float32":
            dist, self._state = p.get_distribution(x, self._state, starts)
            return dist.get_actions(deterministic=True)
        # SB3's get_distribution casts observations to float32 (preprocess_obs), so another
        # precision calls the same modules in the same order without that cast; the
        # deterministic action of an unsquashed Gaussian is its mean, action_net's output
        assert self._state is not None
        features = p.pi_features_extractor(x)
        latent, self._state = p._process_sequence(features, self._state, starts, p.lstm_actor)
        return p.action_net(p.mlp_extractor.forward_actor(latent))


def _check_plain_gaussian(policy: Any, where: str) -> None:
    """Refuse a policy whose deterministic action is not action_net's output on a flat Box.

    Raises:
        PolicyLoadError: squashed or gSDE actions, another distribution, a non-Box space.
    """
    from gymnasium import spaces
    from stable_baselines3.common.distributions import DiagGaussianDistribution

    if (getattr(policy, "squash_output", False) or getattr(policy, "use_sde", False)
            or not isinstance(getattr(policy, "action_dist", None), DiagGaussianDistribution)
            or not isinstance(getattr(policy, "observation_space", None), spaces.Box)):
        raise PolicyLoadError(f"{where}: only an unsquashed Gaussian policy on a flat Box "
                              "observation flies in float64")


def check_observation(obs: Any, where: Any) -> dict[str, Any]:
    """Validated observation settings (``{field: value}``, fields of OBSERVATION_FIELDS).

    Raises:
        PolicyLoadError: not such a mapping, or a value the scenario refuses.
    """
    if not isinstance(obs, dict) or any(k not in OBSERVATION_FIELDS for k in obs):
        raise PolicyLoadError(
            f"{where}: observation settings must map {', '.join(OBSERVATION_FIELDS)} to values, "
            f"got {obs!r}")
    try:
        Scenario().replace(**obs)
    except ParameterError as exc:
        raise PolicyLoadError(f"{where}: bad observation settings: {exc}") from None
    return dict(obs)


def training_observation(model: Any) -> dict[str, Any]:
    """The observation settings of the env a model trains in (defaults if it has none)."""
    env = model.get_env() if hasattr(model, "get_env") else None
    try:
        scenario = env.get_attr("scenario")[0] if env is not None else None
    except (AttributeError, IndexError):
        scenario = None
    return observation_settings(scenario) if isinstance(scenario, Scenario) else {}


def controller_for_model(model: Any) -> PolicyController:
    """A deterministic controller for a model being trained: its policy, and the observation
    statistics of its VecNormalize wrapper if it normalises observations (read now, so later
    updates of the running statistics do not change this controller's view)."""
    vn = model.get_vec_normalize_env()
    obs = training_observation(model)
    if vn is not None and vn.norm_obs:
        return PolicyController(
            model.policy, vn.obs_rms.mean.copy(), vn.obs_rms.var.copy(), vn.clip_obs, vn.epsilon,
            observation=obs,
        )
    return PolicyController(model.policy, None, None, observation=obs)
