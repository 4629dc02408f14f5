"""Learning from a teacher inside the reward: a bonus for acting as it would.

:class:`TeacherReward` wraps the training envs (a config's ``vec_env_wrapper``, inside the
normalisation, so it sees raw observations and rewards). At every step a teacher, any hgg
controller (the NPC by default, :func:`hgg.evaluation.build_controller`), is asked what it
would command from the state the *learner* is in, and the learner's reward gains

    weight * exp(-|clip(a, -1, 1) - a_teacher|^2 / width^2)

(both actions in [-1, 1]^2, the env's action units). The teacher never flies: the learner's
actions move the vehicle, so the teacher labels the states the learner visits (DAgger's
distribution; Ross et al., 2011), and the bonus turns those labels into a dense signal that
PPO follows like any other reward term. The task reward stays as it was, so the learner may
beat its teacher where the two disagree. The term is a bonus in [0, weight], shaped as Eq.
20's velocity term, and not a penalty: a per-step penalty larger than the task reward would
pay the learner to end its episodes early, which is what a first try with
``-weight * |a - a_teacher|^2`` learnt (episodes shortened from 80 to 60-75 steps over 1.3M).

The wrapper must sit on an hgg :class:`~hgg.envs.vec.GlideVecEnv` (the teacher reads its
navigation state, as in evaluation), possibly through other wrappers such as
:class:`~hgg.envs.mix.ScenarioMix`. When an episode of an env it applies to ends, its info
holds ``teacher_gap``, the episode's mean squared distance to the teacher's action.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvStepReturn, VecEnvWrapper

__all__ = ["TeacherReward"]


class TeacherReward(VecEnvWrapper):
    """Add a bonus that falls with the squared distance to a teacher's action.

    Args:
        venv: the training envs, an hgg ``GlideVecEnv`` (possibly wrapped).
        teacher: the controller kind, as ``hgg eval --controller`` takes it (``"npc"``,
            ``"lqr"``, ``"policy"`` with ``path``, ``"module:factory"``).
        path: the teacher's model or variant (``hgg eval --model``), or None.
        weight: the bonus for the teacher's own action; positive [reward units per step].
        width: the action distance at which the bonus has fallen to 1/e of ``weight``;
            positive [action units].
        envs: how many envs, counted from ``first``, learn from the teacher (None: all
            from ``first`` on).
        first: the index of the first env that learns from the teacher. With a
            :class:`~hgg.envs.mix.ScenarioMix` the mixed envs are the last ones, so
            ``envs`` alone keeps the teacher to the batch's own scenario, and ``first`` set
            to the mix's first env keeps it to the mix. A negative ``first`` counts from the
            end, as a Python index does: ``first=-16`` is the last 16 envs whatever
            ``n_envs`` is.

    Raises:
        ValueError: a non-positive weight, a bad ``envs`` or ``first``, or envs that are
            not hgg's.
    """

    def __init__(self, venv: VecEnv, teacher: str = "npc", path: str | None = None,
                 weight: float = 1.0, width: float = 0.5, envs: int | None = None,
                 first: int = 0) -> None:
        super().__init__(venv)
        from hgg.envs.vec import GlideVecEnv
        from hgg.evaluation import build_controller

        for name, value in (("weight", weight), ("width", width)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ValueError(f"{name} = {value!r}: expected a positive number")
        n = venv.num_envs
        if isinstance(first, bool) or not isinstance(first, int) or not -n <= first < n:
            raise ValueError(f"first = {first!r}: expected an integer from {-n} to {n - 1} "
                             f"(a batch of {n} envs; negative counts from the end)")
        first %= n
        if envs is not None and (isinstance(envs, bool) or not isinstance(envs, int)
                                 or not 1 <= envs <= n - first):
            raise ValueError(f"envs = {envs!r}: expected an integer from 1 to {n - first} "
                             f"(the envs from index {first} on)")
        if not isinstance(venv.unwrapped, GlideVecEnv):
            raise ValueError(f"TeacherReward needs hgg's GlideVecEnv (the teacher reads its "
                             f"state), got {type(venv.unwrapped).__name__}")
        self.glide = venv.unwrapped
        self.teacher = build_controller(teacher, path)
        self.weight = float(weight)
        self.width = float(width)
        self.mask = np.zeros(n, dtype=bool)
        self.mask[first: n if envs is None else first + envs] = True
        self._target: np.ndarray | None = None
        self._actions: np.ndarray | None = None
        self._gap_sum = np.zeros(n)
        self._steps = np.zeros(n)

    def _ask(self, obs: Any, starts: np.ndarray) -> None:
        self._target = np.asarray(self.teacher.act(obs, self.glide, starts), dtype=np.float64)

    def reset(self) -> Any:
        obs = self.venv.reset()
        self.teacher.reset(self.num_envs)
        self._gap_sum[:] = 0.0
        self._steps[:] = 0.0
        self._ask(obs, np.ones(self.num_envs, dtype=bool))
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
        self.venv.step_async(actions)

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        assert self._target is not None and self._actions is not None, "reset() first"
        gap = np.sum((self._actions - self._target) ** 2, axis=1)
        rewards = rewards + self.weight * np.exp(-gap / self.width**2) * self.mask
        self._gap_sum += gap
        self._steps += 1
        for i in np.flatnonzero(self.mask & dones):
            infos[i]["teacher_gap"] = float(self._gap_sum[i] / self._steps[i])
        self._gap_sum[dones] = 0.0
        self._steps[dones] = 0.0
        # ended rows were reset by the env: their new observation starts a new episode
        self._ask(obs, np.asarray(dones, dtype=bool))
        return obs, rewards.astype(np.float32), dones, infos
