"""The batched training env: an SB3 ``VecEnv`` that advances N episodes in one kernel call."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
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

from hgg.envs.mix import draw_scenarios
from hgg.model import kernel as kn
from hgg.model.params import Scenario
from hgg.model.randomisation import nominal_episode, randomisers
from hgg.model.scenarios import get_scenario
from hgg.model.sim import BatchSim, check_actions

__all__ = ["GlideVecEnv", "ThreadChoice", "free_cores"]

#: fewest episodes for which the threaded kernel is tried: below, each of two threads would
#: get at most two blocks of 8 lanes, too little work to pay for waking a thread
MIN_THREADED_ENVS = 4 * kn.W


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def free_cores() -> float:
    """:func:`usable_cores` minus the 1-minute load average (can be negative).

    The load average counts this process too while it runs, so about 1 on an otherwise idle
    2-core machine means that one more core is free.
    """
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        load = 0.0
    return usable_cores() - load


def _run(sim: Any, kernel: Callable[..., Any], actions: np.ndarray) -> None:
    """One guidance period of ``sim`` on ``kernel`` (the same arguments as ``BatchSim.step``)."""
    kernel(sim.X, sim.T, sim.K, sim.P, sim.C, actions, sim.ANOISE, sim.ONOISE, sim.ACC,
           sim.OBS, sim.REW, sim.TERM, sim.TRUNC, sim.MET, sim.F)


class ThreadChoice:
    """Steps a :class:`~hgg.model.sim.BatchSim` on the threaded kernel only while that is faster.

    Numba's thread pool pays for large batches on idle cores, but a thread that waits for a
    busy core stalls the whole step: with the other core of a 2-core machine busy, the
    threaded kernel ran 100x slower than the serial one at N = 64. So threads are used only

    1. for batches of at least :data:`MIN_THREADED_ENVS` in a process that may use two or
       more cores (``os.sched_getaffinity``);
    2. while a core looks free (:func:`free_cores` >= 0.5, a cheap pre-check); and
    3. when a timed trial on this very batch says so: after one untimed call (the first use
       loads the compiled kernel and starts the pool), serial and threaded steps alternate,
       ``trial`` of each, and threads win only below 0.9 x the serial median.

    The two kernels give identical numbers, so trial steps are ordinary steps. While threads
    are in use, ``patience`` steps in a row slower than 1.25 x the serial median switch back
    to serial at once. The choice is re-examined every ``recheck`` steps; a re-examination
    that keeps the serial kernel doubles the interval (up to 64x), so that on a busy machine
    the trials cost less and less.

    Args:
        n: batch size.
        wanted: False: always the serial kernel.
        trial: timed steps of each kernel per trial.
        recheck: steps between re-examinations at first.
        patience: slow threaded steps in a row that trigger the fallback.
    """

    def __init__(self, n: int, wanted: bool, trial: int = 3, recheck: int = 256,
                 patience: int = 3) -> None:
        self.enabled = bool(wanted) and n >= MIN_THREADED_ENVS and usable_cores() >= 2
        self.trial, self.patience = int(trial), int(patience)
        self.base_recheck = int(recheck)
        self.threads = False  #: whether the threaded kernel is in use now
        #: (step, threads, reason) of each choice made, for reports such as ``make bench``
        self.decisions: list[tuple[int, bool, str]] = []
        self._recheck = self.base_recheck
        self._steps = 0
        self._next = 0  # step at which the next examination is due
        self._warm = False
        self._in_trial = False
        self._times: dict[bool, list[float]] = {False: [], True: []}
        self._serial_ref = float("inf")
        self._slow = 0

    def _decide(self, threads: bool, why: str) -> None:
        kept_serial = not threads and not self.threads
        self._recheck = (min(2 * self._recheck, 64 * self.base_recheck) if kept_serial
                         else self.base_recheck)
        self.threads, self._in_trial, self._slow = threads, False, 0
        self._next = self._steps + self._recheck
        self.decisions.append((self._steps, threads, why))

    def _trial_pick(self) -> bool | None:
        """The kernel of the next trial step (True: threaded); None once decided."""
        ts, tp = self._times[False], self._times[True]
        if ts and tp and tp[-1] > 4.0 * float(np.median(ts)):
            self._serial_ref = float(np.median(ts))
            self._decide(False, "trial: threads over 4x slower")
            return None
        if len(ts) >= self.trial and len(tp) >= self.trial:
            self._serial_ref = float(np.median(ts))
            faster = float(np.median(tp)) < 0.9 * self._serial_ref
            self._decide(faster, "trial: threads faster" if faster else "trial: serial faster")
            return None
        return len(tp) < len(ts)

    def step(self, sim: Any, actions: np.ndarray) -> None:
        """Advance ``sim`` one guidance period under checked ``actions``."""
        self._steps += 1
        if not self.enabled:
            _run(sim, kn.step_batch, actions)
            return
        if not self._in_trial and self._steps >= self._next:
            if free_cores() < 0.5:
                self._decide(False, "no free core (load average)")
            else:
                self._in_trial = True
                self._times = {False: [], True: []}
        threads = self.threads
        if self._in_trial:
            if not self._warm:
                self._warm = True
                _run(sim, kn.step_batch_parallel, actions)
                return
            pick = self._trial_pick()
            threads = self.threads if pick is None else pick
        t = time.perf_counter()
        _run(sim, kn.step_batch_parallel if threads else kn.step_batch, actions)
        dt = time.perf_counter() - t
        if self._in_trial:
            self._times[threads].append(dt)
        elif threads:
            self._slow = self._slow + 1 if dt > 1.25 * self._serial_ref else 0
            if self._slow >= self.patience:
                self._decide(False, "threaded steps slower than serial")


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
        scenario: scenario name or :class:`~hgg.model.params.Scenario` (default "Optim").
        overrides: parameter overrides, as for :class:`~hgg.envs.GlideEnv`.
        enforce_constraints: as for :class:`~hgg.envs.GlideEnv`.
        seed: if given, the seed of env 0 (env i gets ``seed + i``) at the first reset.
        parallel: ``True``: step the batch on numba's thread pool where that is faster
            than the calling thread alone, as :class:`ThreadChoice` measures on the way
            (never on a busy machine, never for small batches); ``"always"``: the threaded
            kernel at every step, whatever it costs (for benchmarks and tests). Results are
            identical either way. Off by default: in training the cores belong to torch.
        mix: other scenarios for some of the envs, as :func:`draw_scenarios` reads them
            (e.g. ``[{"scenario": "Optim", "envs": 16}]``: the last 16 envs draw Optim's
            episodes). ``scenario`` stays the env's own (what checks fly); the mixed ones
            change only what is drawn, and the envs they do not take keep their episodes.
    """

    def __init__(
        self,
        num_envs: int = 64,
        scenario: str | Scenario = "Optim",
        overrides: Mapping[str, Any] | None = None,
        enforce_constraints: bool | None = None,
        seed: int | None = None,
        parallel: bool | str = False,
        mix: Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        s = get_scenario(scenario, overrides, enforce_constraints)
        self.scenario: Scenario = s
        self.render_mode = None
        if parallel not in (True, False, "always"):
            raise ValueError(f"parallel must be True, False or 'always', got {parallel!r}")
        self.sim = BatchSim(s, num_envs, parallel=parallel == "always")
        #: the kernel choice of ``parallel=True`` (disabled for False and "always")
        self.threads = ThreadChoice(num_envs, parallel is True)
        #: the arguments the scenario was made with (what a mixed scenario is made with too)
        self.overrides = dict(overrides or {})
        self.enforce_constraints = enforce_constraints
        #: the scenario each env draws its episodes from (``s`` unless ``mix`` says otherwise)
        self.draws: list[Scenario] = [s] * num_envs
        # each scenario's nominal episode and samplers, made once (a route's plan is not free);
        # scenarios are frozen dataclasses, so they key the cache themselves
        self._made = {s: (nominal_episode(s), randomisers(s))}
        self._draw = [self._made[s]] * num_envs
        for i, d in enumerate(draw_scenarios(s, num_envs, mix, overrides, enforce_constraints)):
            if d is not s:
                self.draw_from(d, i)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._actions: np.ndarray | None = None
        self._t0 = time.perf_counter()
        obs_space = spaces.Box(-np.inf, np.inf, shape=(self.sim.n_obs,), dtype=np.float32)
        act_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        super().__init__(num_envs, obs_space, act_space)
        if seed is not None:
            self.seed(seed)

    # -- episodes ---------------------------------------------------------------------------
    def _new_episode(self, i: int) -> None:
        rng = self._rngs[i]
        assert rng is not None
        ep, samplers = self._draw[i]
        for sample in samplers:
            ep = sample(rng, self.draws[i], ep)
        self.sim.load(i, ep)

    def draw_from(self, scenario: Scenario, i: int) -> None:
        """Env ``i`` draws its episodes from ``scenario`` from its next episode on.

        ``scenario`` must share the batch's kernel (:func:`hgg.envs.mix.draw_scenarios`
        checks it); as ``env_method("draw_from", scenario, indices=[i])`` this is what
        :class:`hgg.envs.mix.ScenarioMix` calls.
        """
        self.draws[i] = scenario
        if scenario not in self._made:
            self._made[scenario] = (nominal_episode(scenario), randomisers(scenario))
        self._draw[i] = self._made[scenario]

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
        if self.threads.enabled:
            self.threads.step(sim, self._actions)
        else:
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
        if method_name == "draw_from":
            (scenario,) = method_args
            for i in self._indices(indices):
                self.draw_from(scenario, i)
            return [None for _ in self._indices(indices)]
        raise AttributeError(f"GlideVecEnv has no per-env method {method_name!r}")

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
