"""The batched training env: an SB3 ``VecEnv`` that advances N episodes in one kernel call."""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from hgg.params import Scenario
from hgg.randomisation import nominal_episode, randomisers
from hgg.scenarios import get_scenario
from hgg.sim import BatchSim, check_actions

__all__ = ["GlideVecEnv"]


class GlideVecEnv(VecEnv):
    """N independent ``hgg/HypersonicGlide-v0`` episodes stepped together, compiled.

    Same scenarios, dynamics, observation and reward as :class:`hgg.envs.GlideEnv` wrapped
    by :func:`hgg.envs.make_env`, and the same episodes:
    env ``i`` owns a NumPy generator seeded like a Gymnasium env's ``reset(seed=seed + i)``
    and draws from it through the same functions, in the same order. Follows SB3's
    conventions: an ended episode is reset at once, its last observation is in
    ``info["terminal_observation"]``, ``info["TimeLimit.truncated"]`` marks truncation, and
    ``info["episode"]`` holds ``r`` (return), ``l`` (length) and ``t`` (wall time) as
    SB3's ``Monitor`` would write, so no ``Monitor`` wrapper is needed.

    Info is kept lean for speed: on a step where an env's episode goes on, its info dict is
    empty (no per-step ``state`` or ``path``; read ``env.sim`` or call
    ``env_method("state_info")`` when needed); when it ends, the info holds the same terminal
    metrics as :class:`~hgg.envs.GlideEnv`'s. ``reset_infos`` hold ``state``.

    Args:
        num_envs: number of episodes N.
        scenario: scenario name or :class:`~hgg.params.Scenario` (default "Optim").
        overrides: parameter overrides, as for :class:`~hgg.envs.GlideEnv`.
        enforce_constraints: as for :class:`~hgg.envs.GlideEnv`.
        seed: if given, the seed of env 0 (env i gets ``seed + i``) at the first reset.
        parallel: step the batch on numba's thread pool (see :class:`hgg.sim.BatchSim`);
            results are identical either way. Off by default: in training the cores belong
            to torch.
    """

    def __init__(
        self,
        num_envs: int = 64,
        scenario: str | Scenario = "Optim",
        overrides: Mapping[str, Any] | None = None,
        enforce_constraints: bool | None = None,
        seed: int | None = None,
        parallel: bool = False,
    ) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        s = get_scenario(scenario, overrides, enforce_constraints)
        self.scenario: Scenario = s
        self.render_mode = None
        self.sim = BatchSim(s, num_envs, parallel=parallel)
        self._nominal = nominal_episode(s)
        self._randomisers = randomisers(s)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._actions: np.ndarray | None = None
        self._t0 = time.perf_counter()
        obs_space = spaces.Box(-np.inf, np.inf, shape=(9,), dtype=np.float32)
        act_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        super().__init__(num_envs, obs_space, act_space)
        if seed is not None:
            self.seed(seed)

    # -- episodes ---------------------------------------------------------------------------
    def _new_episode(self, i: int) -> None:
        rng = self._rngs[i]
        assert rng is not None
        ep = self._nominal
        for sample in self._randomisers:
            ep = sample(rng, self.scenario, ep)
        self.sim.load(i, ep)

    def reset(self) -> VecEnvObs:
        for i in range(self.num_envs):
            if self._seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(self._seeds[i])
            self._new_episode(i)
        self._reset_seeds()
        self._reset_options()
        self.sim.observe(np.arange(self.num_envs))
        self.reset_infos = [{"state": self.sim.state_info(i)} for i in range(self.num_envs)]
        return self.sim.OBS.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, self.num_envs)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        sim = self.sim
        if self._rngs[0] is None:
            raise RuntimeError("reset() must be called before step()")
        sim.step(self._actions)
        self._actions = None
        dones = sim.TERM | sim.TRUNC
        rewards = sim.REW.astype(np.float32)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        ended = np.flatnonzero(dones)
        if ended.size:
            wall = round(time.perf_counter() - self._t0, 6)
            for i in ended:
                info = sim.end_info(int(i))
                info["terminal_observation"] = sim.OBS[i].copy()
                info["TimeLimit.truncated"] = bool(sim.TRUNC[i] and not sim.TERM[i])
                info["episode"] = {
                    "r": info["episode_return"], "l": info["episode_steps"], "t": wall,
                }
                infos[i] = info
                self._new_episode(int(i))
            sim.observe(ended)
        return sim.OBS.copy(), rewards, dones.copy(), infos

    def close(self) -> None:
        pass

    # -- VecEnv plumbing --------------------------------------------------------------------
    def _indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attributes are shared by all N episodes; returns the VecEnv's own, N times."""
        value = getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(
            f"GlideVecEnv shares one scenario between its episodes; cannot set {attr_name!r} "
            "per env. Build a new GlideVecEnv with the overrides instead."
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        if method_name == "state_info":
            return [self.sim.state_info(i) for i in self._indices(indices)]
        raise AttributeError(f"GlideVecEnv has no per-env method {method_name!r}")

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
