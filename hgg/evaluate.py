"""The evaluation engine and the ``hgg eval`` command.

:func:`evaluate` flies a :class:`~hgg.controllers.Controller` (the learned policy, the LQR
tracker, or anything with the same three members) through many episodes of named scenarios
and returns one row per episode. Episodes are batched: a chunk of up to ``chunk_size``
episodes of one scenario is one :class:`~hgg.envs.GlideVecEnv`, so the controller is asked
for a whole batch of actions per guidance step and the physics runs in one compiled call.
Constraints are monitored, not enforced (paper Sec. V). Only the first episode of each env
row counts; rows that end early keep flying a cheap nominal episode whose outcome is thrown
away, until the last row of the chunk has ended.

**Seeds.** Episode ``j`` (0-based) of scenario ``s`` under the user seed ``S`` is the
episode a Gymnasium env produces after ``reset(seed=...)`` with::

    seed = 1_000_000_000 * (1 + S) + 10_000_000 * k(s) + j

where ``k(s)`` is the position of ``s`` in :data:`hgg.scenarios.SCENARIOS` (new scenarios
are appended, so positions are stable; a named scenario with overridden parameters keeps
its name's position, so a parameter study flies the same draws; a :class:`~hgg.params.Scenario`
of any other name gets 90 plus a CRC of its name modulo 10). Training uses seeds below 10^9, so evaluation episodes are
never training episodes; scenarios get disjoint seed blocks of 10^7 episodes; different
user seeds give disjoint blocks of 10^9.

**Determinism.** The CSV depends only on the controller, the scenarios, ``episodes``,
``seed`` and ``chunk_size``: not on ``workers``, the backend or the order chunks finish in
(rows are sorted, torch runs single-threaded during evaluation, and the kernel's parallel
loop is thread-count independent). Floats are written in round-trip precision.

**Workers.** ``backend="process"`` spreads chunks over ``workers`` spawned processes;
``backend="ray"`` over a Ray cluster (the running one if ``ray.init`` was called or
``RAY_ADDRESS`` is set, else a local one with ``workers`` CPUs). A controller is sent to
workers either as a :class:`ControllerSpec` (each worker loads its own copy, the cheap
option for a saved policy) or pickled.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib
import math
import os
import pickle
import sys
import time
import zlib
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hgg.envs.vec import GlideVecEnv
from hgg.io_utils import atomic_path, atomic_write_json, file_digest, provenance
from hgg.params import Scenario
from hgg.scenarios import SCENARIOS, TEST_SCENARIOS, get_scenario

__all__ = [
    "EVAL_SEED_BASE",
    "SCENARIO_SEED_STRIDE",
    "EPISODE_COLUMNS",
    "ControllerSpec",
    "ModelMismatchError",
    "episode_seed",
    "evaluate",
    "record_trajectory",
    "build_controller",
    "write_episodes",
    "benchmark",
    "add_arguments",
    "run",
]

EVAL_SEED_BASE = 1_000_000_000
"""Seeds of evaluation episodes start here; training seeds stay below it."""
SCENARIO_SEED_STRIDE = 10_000_000
"""Seed block of one scenario (so at most this many episodes per scenario)."""
OBS_DIM = 9
"""Observation size of the env (Eq. 19)."""
DEFAULT_CHUNK = 1000
"""Episodes per batched env; part of what fixes the results (see the module docstring)."""

EPISODE_COLUMNS: tuple[str, ...] = (
    "scenario", "episode", "seed", "controller",
    "miss_m", "miss_closest_m", "miss_north_m", "miss_east_m",
    "alt_err_m", "speed_err_mps", "flight_time_s", "end_reason",
    "success", "violation", "viol_heating", "viol_dyn_pressure", "viol_load",
    "peak_heating_w_m2", "peak_dyn_pressure_pa", "peak_load_mps2",
    "path_count", "heating_sum", "heating_sumsq", "dyn_pressure_sum", "dyn_pressure_sumsq",
    "load_sum", "load_sumsq",
    "episode_return", "episode_steps",
    "mass_kg", "area_m2", "lift_scale", "drag_scale", "density_scale",
    "gain_bank", "gain_aoa",
)
"""Columns of ``episodes.csv``, in order. Units are in the names (W/m^2, Pa, m/s^2, m, s).

``path_count`` and the ``*_sum``/``*_sumsq`` columns are sums over the episode's guidance
steps of the heating rate [W/m^2], dynamic pressure [Pa] and load [m/s^2] and of their
squares, from which :mod:`hgg.tables` pools Table 8's all-time-steps statistics exactly.
``gain_*`` below 1 mark a failed actuator.
"""


class ModelMismatchError(ValueError):
    """The controller was built for a different observation or action layout."""


# -- seeds -------------------------------------------------------------------------------------
def _scenario_index(s: str | Scenario) -> int:
    """Position of a scenario in SCENARIOS, by name; 90-99 for a scenario of another name.

    A named scenario with overridden parameters keeps its name's seeds, so that a parameter
    study flies the same initial conditions and draws as the named scenario.
    """
    if isinstance(s, str):
        get_scenario(s)  # raises for an unknown name
        return list(SCENARIOS).index(s)
    if s.name in SCENARIOS:
        return list(SCENARIOS).index(s.name)
    return 90 + zlib.crc32(s.name.encode()) % 10


def episode_seed(scenario: str | Scenario, episode: int, seed: int = 0) -> int:
    """The reset seed of evaluation episode ``episode`` of ``scenario`` (see module doc).

    Args:
        scenario: scenario name or object.
        episode: 0-based episode index, below :data:`SCENARIO_SEED_STRIDE`.
        seed: the user seed S >= 0.
    """
    if not 0 <= episode < SCENARIO_SEED_STRIDE:
        raise ValueError(f"episode index {episode} outside [0, {SCENARIO_SEED_STRIDE})")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    return EVAL_SEED_BASE * (1 + int(seed)) + SCENARIO_SEED_STRIDE * _scenario_index(scenario) \
        + int(episode)


# -- controllers -------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    """A recipe for a controller that each worker process can follow on its own.

    Attributes:
        kind: ``"policy"`` (:func:`hgg.policy_io.load_policy`), ``"lqr"``
            (:func:`hgg.lqr.tracker.make_lqr_controller`) or ``"module:callable"``, a
            factory called with ``path`` (or no argument when ``path`` is None).
        path: the model file for a policy, the reference for the LQR, the factory's argument.
    """

    kind: str = "policy"
    path: str | None = None

    def build(self) -> Any:
        """Build the controller (imports its module on demand)."""
        return build_controller(self.kind, self.path)


def build_controller(kind: str = "policy", path: str | None = None) -> Any:
    """Build a controller by kind; see :class:`ControllerSpec`.

    Raises:
        ValueError: unknown kind.
        ImportError: the controller's module is not available.
    """
    if kind == "policy":
        from hgg.policy_io import load_policy

        return load_policy(path)
    if kind == "lqr":
        from hgg.lqr.tracker import make_lqr_controller

        return make_lqr_controller(path)
    if ":" in kind:
        mod_name, _, attr = kind.partition(":")
        factory = getattr(importlib.import_module(mod_name), attr)
        return factory() if path is None else factory(path)
    raise ValueError(f"unknown controller kind {kind!r}; use 'policy', 'lqr' or 'module:factory'")


def check_controller(controller: Any) -> None:
    """Refuse a controller whose declared observation or action size differs from the env's.

    A controller may declare ``obs_dim`` and ``act_dim``; a learned policy loader should
    also refuse a mismatched normalisation itself. Controllers that declare nothing pass.

    Raises:
        ModelMismatchError: with both sizes in the message.
        TypeError: the object lacks ``reset`` or ``act``.
    """
    for member in ("reset", "act"):
        if not callable(getattr(controller, member, None)):
            raise TypeError(f"{controller!r} is not a Controller: it has no {member}() method")
    obs_dim = getattr(controller, "obs_dim", None)
    if obs_dim is not None and int(obs_dim) != OBS_DIM:
        raise ModelMismatchError(
            f"controller {getattr(controller, 'name', controller)!r} expects observations of "
            f"size {obs_dim}, but the glide env produces {OBS_DIM} (Eq. 19: v_err[3], d, V, "
            "psi_err, h_err, alpha, sigma); it was trained for a different env, refusing to "
            "evaluate it"
        )
    act_dim = getattr(controller, "act_dim", None)
    if act_dim is not None and int(act_dim) != 2:
        raise ModelMismatchError(
            f"controller {getattr(controller, 'name', controller)!r} outputs {act_dim} "
            "actions, the glide env takes 2 (bank rate, AoA rate); refusing to evaluate it"
        )


# -- the batched episode runner ----------------------------------------------------------------
class _EvalVecEnv(GlideVecEnv):
    """A GlideVecEnv that draws a random episode only at the first reset.

    Rows whose first episode has ended are restarted on the nominal episode, which needs no
    random draws (the draws cost about 0.4 ms per episode, as much as a hundred env steps);
    the evaluation ignores those rows from then on. When ``record`` is set, the state of a
    row just before such a restart (its terminal state) is kept in ``terminal_states``.
    """

    def __init__(self, *args: Any, record: bool = False, **kw: Any) -> None:
        self._resetting = False
        self._record = record
        self.terminal_states: dict[int, tuple[dict[str, float], dict[str, float]]] = {}
        super().__init__(*args, **kw)

    def reset(self):  # type: ignore[no-untyped-def]
        self._resetting = True
        try:
            out = super().reset()
        finally:
            self._resetting = False
        self.first_episodes = list(self.sim.episodes)
        return out

    def _new_episode(self, i: int) -> None:
        if self._resetting:
            super()._new_episode(i)
            return
        if self._record and i not in self.terminal_states:
            self.terminal_states[i] = (self.sim.state_info(i), self.sim.path_info(i))
        self.sim.load(i, self._nominal)


def _row(info: dict[str, Any], ep: Any) -> dict[str, Any]:
    v = info["violations"]
    ps = info["path_sums"]
    return {
        "miss_m": info["miss_m"],
        "miss_closest_m": info["miss_closest_m"],
        "miss_north_m": info["miss_north_m"],
        "miss_east_m": info["miss_east_m"],
        "alt_err_m": info["alt_err_m"],
        "speed_err_mps": info["speed_err_mps"],
        "flight_time_s": info["flight_time_s"],
        "end_reason": info["end_reason"],
        "success": bool(info["success"]),
        "violation": bool(info["violation"]),
        "viol_heating": bool(v["heating"]),
        "viol_dyn_pressure": bool(v["dyn_pressure"]),
        "viol_load": bool(v["load"]),
        "peak_heating_w_m2": info["peak_heating_w_m2"],
        "peak_dyn_pressure_pa": info["peak_dyn_pressure_pa"],
        "peak_load_mps2": info["peak_load_mps2"],
        "path_count": int(ps["count"]),
        "heating_sum": ps["heating"][0],
        "heating_sumsq": ps["heating"][1],
        "dyn_pressure_sum": ps["dyn_pressure"][0],
        "dyn_pressure_sumsq": ps["dyn_pressure"][1],
        "load_sum": ps["load"][0],
        "load_sumsq": ps["load"][1],
        "episode_return": info["episode_return"],
        "episode_steps": int(info["episode_steps"]),
        "mass_kg": float(ep.mass_kg),
        "area_m2": float(ep.area_m2),
        "lift_scale": float(ep.lift_scale),
        "drag_scale": float(ep.drag_scale),
        "density_scale": float(ep.density_scale),
        "gain_bank": float(ep.gain_bank),
        "gain_aoa": float(ep.gain_aoa),
    }


@contextlib.contextmanager
def _single_threaded_torch() -> Iterator[None]:
    """Run torch with one intra-op thread (bitwise-stable inference), restoring afterwards."""
    torch = sys.modules.get("torch")
    if torch is None:
        yield
        return
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(n)


def run_chunk(
    controller: Any,
    scenario: str | Scenario,
    first_episode: int,
    n: int,
    seed: int = 0,
    on_episode: Callable[[int], None] | None = None,
) -> list[dict[str, Any]]:
    """Fly episodes ``first_episode .. first_episode + n - 1`` of one scenario together.

    Args:
        controller: the controller; it is reset for ``n`` envs.
        scenario: scenario name or object.
        first_episode: index of the chunk's first episode within the scenario.
        n: number of episodes (env rows).
        seed: the user seed S.
        on_episode: called with the number of episodes that ended at each guidance step.

    Returns:
        One dict per episode, in episode order, with the :data:`EPISODE_COLUMNS`.
    """
    s = get_scenario(scenario)
    seed0 = episode_seed(scenario, first_episode, seed)
    env = _EvalVecEnv(n, s, enforce_constraints=False, seed=seed0)
    controller.reset(n)
    try:
        obs = env.reset()
    except Exception as exc:
        raise type(exc)(
            f"{s.name}: drawing episodes {first_episode}..{first_episode + n - 1} (reset seeds "
            f"{seed0}..{seed0 + n - 1}) failed: {exc}") from exc
    first = env.first_episodes
    starts = np.ones(n, dtype=bool)
    ended = np.zeros(n, dtype=bool)
    rows: list[dict[str, Any] | None] = [None] * n
    limit = env.sim.kmax + 2
    for _ in range(limit):
        actions = controller.act(obs, env, starts)
        obs, _rew, dones, infos = env.step(actions)
        new = np.flatnonzero(dones & ~ended)
        for e in new:
            rows[e] = _row(infos[e], first[e])
        ended |= dones
        starts = dones
        if on_episode is not None and new.size:
            on_episode(int(new.size))
        if ended.all():
            break
    else:  # pragma: no cover - the env truncates at the scenario's max flight time
        raise RuntimeError(f"{n} episodes of {s.name} did not end within {limit} steps")
    name = getattr(controller, "name", type(controller).__name__)
    out: list[dict[str, Any]] = []
    for i, r in enumerate(rows):
        assert r is not None
        j = first_episode + i
        out.append({"scenario": s.name, "episode": j, "seed": seed0 + i, "controller": name,
                    **r})
    return out


# -- worker side -------------------------------------------------------------------------------
_WORKER_CONTROLLERS: dict[str, Any] = {}


def _limit_threads() -> None:
    """One thread per worker for torch and numba (the workers are the parallelism)."""
    with contextlib.suppress(Exception):
        import torch

        torch.set_num_threads(1)
    with contextlib.suppress(Exception):
        import numba

        numba.set_num_threads(1)


def _payload(controller: Any) -> tuple[str, Any]:
    """What a worker needs to rebuild the controller: ("spec", spec) or ("pickle", bytes)."""
    if isinstance(controller, ControllerSpec):
        return ("spec", controller)
    try:
        return ("pickle", pickle.dumps(controller))
    except Exception as exc:
        raise TypeError(
            f"controller {controller!r} cannot be pickled for worker processes ({exc}); pass "
            "a ControllerSpec, or use workers=1"
        ) from exc


def _controller_from(payload: tuple[str, Any]) -> Any:
    key = repr(payload[1]) if payload[0] == "spec" else str(zlib.crc32(payload[1]))
    ctrl = _WORKER_CONTROLLERS.get(key)
    if ctrl is None:
        ctrl = payload[1].build() if payload[0] == "spec" else pickle.loads(payload[1])
        check_controller(ctrl)
        _WORKER_CONTROLLERS.clear()
        _WORKER_CONTROLLERS[key] = ctrl
    return ctrl


def _worker_init(payload: tuple[str, Any]) -> None:
    _limit_threads()
    _controller_from(payload)


def _worker_chunk(
    payload: tuple[str, Any], scenario: str | Scenario, first: int, n: int, seed: int
) -> list[dict[str, Any]]:
    _limit_threads()
    return run_chunk(_controller_from(payload), scenario, first, n, seed)


# -- the engine --------------------------------------------------------------------------------
def _chunks(episodes: int, chunk: int) -> list[tuple[int, int]]:
    return [(a, min(chunk, episodes - a)) for a in range(0, episodes, chunk)]


def _scenario_names(scenarios: str | Scenario | Sequence[str | Scenario]) -> list[Any]:
    if isinstance(scenarios, (str, Scenario)):
        scenarios = [scenarios]
    out = []
    for s in scenarios:
        get_scenario(s)  # fail early on an unknown name
        out.append(s)
    return out


def _bars(names: list[Any], episodes: int, progress: bool) -> list[Any]:
    from tqdm.auto import tqdm

    return [
        tqdm(total=episodes, desc=f"{(s if isinstance(s, str) else s.name):>15}", unit="ep",
             position=k, leave=True, disable=not progress, dynamic_ncols=True)
        for k, s in enumerate(names)
    ]


def evaluate(
    controller: Any,
    scenarios: str | Scenario | Sequence[str | Scenario] = TEST_SCENARIOS,
    episodes: int = 5000,
    seed: int = 0,
    workers: int = 1,
    backend: str = "process",
    progress: bool = True,
    chunk_size: int = DEFAULT_CHUNK,
    ray_address: str | None = None,
) -> pd.DataFrame:
    """Fly ``episodes`` episodes of each scenario and return one row per episode.

    Args:
        controller: a Controller, or a :class:`ControllerSpec` that is built here (and in
            each worker).
        scenarios: scenario names (or objects), in the order the rows should come.
        episodes: episodes per scenario.
        seed: user seed S >= 0; see the module docstring for the seed of each episode.
        workers: parallel worker processes (1 runs in this process).
        backend: ``"process"`` or ``"ray"``.
        progress: show a progress bar per scenario.
        chunk_size: episodes per batched env (results depend on it, slightly, through
            batched inference; keep the default to compare runs).
        ray_address: Ray cluster address; None uses a running Ray, ``RAY_ADDRESS``, or
            starts a local one.

    Returns:
        DataFrame with :data:`EPISODE_COLUMNS`, sorted by scenario order then episode.

    Raises:
        ModelMismatchError: the controller declares an observation/action size the env
            does not have.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    if backend not in ("process", "ray"):
        raise ValueError(f"backend must be 'process' or 'ray', got {backend!r}")
    names = _scenario_names(scenarios)
    local = controller.build() if isinstance(controller, ControllerSpec) else controller
    check_controller(local)
    tasks = [(k, s, a, n) for k, s in enumerate(names) for a, n in _chunks(episodes, chunk_size)]
    bars = _bars(names, episodes, progress)
    results: dict[tuple[int, int], list[dict[str, Any]]] = {}
    try:
        if backend == "ray":
            _run_ray(controller, tasks, seed, workers, ray_address, bars, results)
        elif workers <= 1:
            with _single_threaded_torch():
                for k, s, a, n in tasks:
                    results[(k, a)] = run_chunk(local, s, a, n, seed, bars[k].update)
        else:
            _run_processes(controller, tasks, seed, workers, bars, results)
    finally:
        for b in bars:
            b.close()
    rows = [r for key in sorted(results) for r in results[key]]
    return _frame(rows)


def _frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    df = pd.DataFrame(rows, columns=list(EPISODE_COLUMNS))
    for c in ("success", "violation", "viol_heating", "viol_dyn_pressure", "viol_load"):
        df[c] = df[c].astype(bool)
    for c in ("episode", "seed", "path_count", "episode_steps"):
        df[c] = df[c].astype(np.int64)
    return df


def _run_processes(controller: Any, tasks: list[Any], seed: int, workers: int, bars: list[Any],
                   results: dict[Any, Any]) -> None:
    import multiprocessing as mp

    payload = _payload(controller)
    ctx = mp.get_context("spawn")  # fork is unsafe with numba/torch thread pools
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init,
                             initargs=(payload,)) as pool:
        pending = {pool.submit(_worker_chunk, payload, s, a, n, seed): (k, a, n)
                   for k, s, a, n in tasks}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    k, a, n = pending.pop(fut)
                    results[(k, a)] = fut.result()
                    bars[k].update(n)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)  # fail fast, not after the rest
            raise


def _run_ray(controller: Any, tasks: list[Any], seed: int, workers: int,
             address: str | None, bars: list[Any], results: dict[Any, Any]) -> None:
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("the Ray backend needs ray: pip install 'hgg[ray]'") from exc
    started = not ray.is_initialized()
    if started:
        if address is None and not os.environ.get("RAY_ADDRESS"):
            ray.init(num_cpus=max(1, workers), include_dashboard=False,
                     log_to_driver=False, configure_logging=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(_worker_chunk)
        ref = ray.put(_payload(controller))
        pending = {remote.remote(ref, s, a, n, seed): (k, a, n) for k, s, a, n in tasks}
        try:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for obj in done:
                    k, a, n = pending.pop(obj)
                    results[(k, a)] = ray.get(obj)
                    bars[k].update(n)
        except BaseException:
            for obj in pending:
                with contextlib.suppress(Exception):
                    ray.cancel(obj, force=True)
            raise
    finally:
        if started:  # leave a cluster the caller connected to alone
            ray.shutdown()


# -- one recorded trajectory (Figs. 7-8) -------------------------------------------------------
TRAJECTORY_OBS = ("v_err_east", "v_err_north", "v_err_up", "range_m", "V_obs", "psi_err",
                  "h_err", "alpha_obs", "sigma_obs")


def record_trajectory(
    controller: Any, scenario: str | Scenario = "Optim", episode: int = 0, seed: int = 0
) -> pd.DataFrame:
    """Fly one evaluation episode and record it at every guidance step (Figs. 7 and 8).

    It is the same episode as row ``episode`` of :func:`evaluate` for this scenario and seed
    (flown alone, so a batched policy's output may differ in the last bits).

    Args:
        controller: the controller (reset for one env).
        scenario: scenario name or object.
        episode: episode index within the scenario.
        seed: the user seed S.

    Returns:
        One row per guidance step plus the terminal state: ``t`` [s], the state ``R, theta,
        phi, V, gamma, psi, alpha, sigma`` [m, rad, m/s, rad], ``target_theta,
        target_phi`` [rad], ``alt_m``, path quantities ``heating_w_m2, dyn_pressure_pa,
        load_mps2``, the observation (:data:`TRAJECTORY_OBS`), the action taken from this
        state ``u_bank, u_aoa`` (NaN on the last row), and derived ``v_err_mps`` (norm of
        the velocity-field error), ``gamma_ref`` and ``gamma_err`` [rad].
    """
    check_controller(controller)
    s = get_scenario(scenario)
    env = _EvalVecEnv(1, s, enforce_constraints=False, seed=episode_seed(scenario, episode, seed),
                      record=True)
    controller.reset(1)
    obs = env.reset()
    starts = np.ones(1, dtype=bool)
    rows: list[dict[str, float]] = []
    re = s.earth.radius_m

    def snap(state: dict[str, float], path: dict[str, float], o: np.ndarray,
             act: np.ndarray | None) -> None:
        r = dict(state)
        r.update(path)
        r["alt_m"] = state["R"] - re
        r.update({k: float(v) for k, v in zip(TRAJECTORY_OBS, o, strict=True)})
        r["u_bank"] = float(act[0]) if act is not None else math.nan
        r["u_aoa"] = float(act[1]) if act is not None else math.nan
        rows.append(r)

    with _single_threaded_torch():
        for _ in range(env.sim.kmax + 2):
            state, path = env.sim.state_info(0), env.sim.path_info(0)
            act = np.asarray(controller.act(obs, env, starts), dtype=np.float64).reshape(1, 2)
            snap(state, path, obs[0], act[0])
            obs, _r, dones, infos = env.step(act)
            starts = dones
            if dones[0]:
                st, pa = env.terminal_states[0]
                snap(st, pa, infos[0]["terminal_observation"], None)
                break
    df = pd.DataFrame(rows)
    df["v_err_mps"] = np.sqrt(df.v_err_east ** 2 + df.v_err_north ** 2 + df.v_err_up ** 2)
    df["gamma_ref"] = -np.arctan2(df.h_err, df.range_m)  # Eq. 17b as the reading notes give it
    df["gamma_err"] = df.gamma - df.gamma_ref
    df.insert(0, "scenario", s.name)
    df.insert(1, "episode", episode)
    df.insert(2, "seed", episode_seed(scenario, episode, seed))
    return df


# -- writing -----------------------------------------------------------------------------------
def write_csv(df: pd.DataFrame, path: str | os.PathLike[str]) -> Path:
    """Write a frame as CSV atomically, floats in round-trip precision, ``\\n`` line ends."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, lineterminator="\n")
    return Path(path)


def write_episodes(df: pd.DataFrame, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/episodes.csv`` atomically; returns its path."""
    return write_csv(df, Path(out_dir) / "episodes.csv")


def load_errors() -> tuple[type[BaseException], ...]:
    """Exceptions that mean "this model does not fit the env or cannot be loaded"."""
    errs: list[type[BaseException]] = [ModelMismatchError]
    with contextlib.suppress(ImportError):
        from hgg.policy_io import PolicyLoadError

        errs.append(PolicyLoadError)
    return tuple(errs)


def controller_provenance(controller: Any, spec: ControllerSpec | None) -> dict[str, Any]:
    """What identifies a controller: kind, name, model path and its SHA-256."""
    path = getattr(controller, "path", None) or getattr(controller, "model_path", None) \
        or (spec.path if spec else None)
    if path is None and spec is not None and spec.kind == "policy":
        with contextlib.suppress(ImportError, AttributeError):
            from hgg.policy_io import SHIPPED_MODEL_DIR

            path = SHIPPED_MODEL_DIR
    if spec is not None and spec.kind == "lqr" and not (path and Path(path).exists()):
        with contextlib.suppress(Exception):  # the LQR's reference cache file
            from hgg.lqr.reference import reference_path

            path = reference_path(str(path or "lat0"))
    return {
        "controller_kind": spec.kind if spec else type(controller).__name__,
        "controller_name": getattr(controller, "name", None),
        "model_path": str(path) if path else None,
        "model_sha256": file_digest(path) if path else None,
    }


def evaluate_to_dir(
    controller: Any,
    spec: ControllerSpec | None,
    scenarios: Sequence[str],
    episodes: int,
    seed: int,
    out_dir: str | os.PathLike[str],
    *,
    workers: int = 1,
    backend: str = "process",
    progress: bool = True,
    chunk_size: int = DEFAULT_CHUNK,
    trajectory: str | None = "auto",
    ray_address: str | None = None,
    label: str = "policy",
) -> pd.DataFrame:
    """Evaluate and write ``episodes.csv``, ``trajectory.csv`` and ``provenance.json``.

    Args:
        controller: the built controller (used in this process).
        spec: how workers rebuild it (None: pickle ``controller``).
        scenarios, episodes, seed, workers, backend, progress, chunk_size, ray_address: as
            for :func:`evaluate`.
        out_dir: results folder.
        trajectory: scenario whose episode 0 is recorded for Figs. 7-8; ``"auto"`` picks
            "Optim" (or "Optim-E", else the first scenario); None records none.
        label: which family of paper tables this run belongs to (``policy`` or ``lqr``).

    Returns:
        The per-episode frame.
    """
    out = Path(out_dir)
    t0 = time.perf_counter()
    remote = spec is not None and (workers > 1 or backend == "ray")
    df = evaluate(spec if remote else controller, scenarios,
                  episodes, seed, workers=workers, backend=backend, progress=progress,
                  chunk_size=chunk_size, ray_address=ray_address)
    wall = time.perf_counter() - t0
    write_episodes(df, out)
    names = [s if isinstance(s, str) else s.name for s in scenarios]
    if trajectory == "auto":
        trajectory = next((c for c in ("Optim", "Optim-E") if c in names), names[0])
    if trajectory:
        traj = record_trajectory(controller, trajectory, 0, seed)
        write_csv(traj, out / "trajectory.csv")
    atomic_write_json(out / "provenance.json", provenance(
        label=label,
        scenarios=names,
        episodes_per_scenario=episodes,
        seed=seed,
        seed_scheme="1e9*(1+seed) + 1e7*index(scenario in hgg.scenarios.SCENARIOS) + episode",
        first_seeds={n: episode_seed(s, 0, seed) for n, s in zip(names, scenarios, strict=True)},
        chunk_size=chunk_size,
        workers=workers,
        backend=backend,
        enforce_constraints=False,
        trajectory_scenario=trajectory,
        wall_time_s=round(wall, 3),
        **controller_provenance(controller, spec),
    ))
    return df


# -- benchmark ---------------------------------------------------------------------------------
def benchmark(
    controller: Any = None,
    scenarios: Sequence[str] = TEST_SCENARIOS,
    episodes: int = 5000,
    workers: int = 2,
    backend: str = "process",
) -> dict[str, float]:
    """Time a full evaluation (not a test): the issue's target is 10 x 5000 in <= 300 s.

    Args:
        controller: controller or spec; None uses :class:`BenchPolicy`, a stand-in with the
            paper's network size (Table 5) whose cost per step matches a real policy's.
        scenarios, episodes, workers, backend: as for :func:`evaluate`.

    Returns:
        ``wall_s``, ``cpu_s`` (CPU time of this process and its workers: on a shared
        machine, wall time over CPU time shows how much of the machine the run got),
        ``mean_episode_steps``, ``episodes``, ``env_steps`` (guidance steps of counted
        episodes), ``episodes_per_s``, ``us_per_env_step`` and ``success_pct``.
    """
    import resource

    def cpu() -> float:
        own, kids = resource.getrusage(resource.RUSAGE_SELF), \
            resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    if controller is None:
        controller = ControllerSpec("hgg.evaluate:BenchPolicy")
    t0, c0 = time.perf_counter(), cpu()
    df = evaluate(controller, scenarios, episodes, 0, workers=workers, backend=backend,
                  progress=False)
    wall, cpu_s = time.perf_counter() - t0, cpu() - c0  # pool workers are reaped by now
    steps = int(df.episode_steps.sum())
    return {
        "wall_s": wall,
        "cpu_s": cpu_s,
        "mean_episode_steps": steps / len(df),
        "episodes": float(len(df)),
        "env_steps": float(steps),
        "episodes_per_s": len(df) / wall,
        "us_per_env_step": wall / steps * 1e6,
        "success_pct": float(df.success.mean() * 100.0),
    }


class BenchPolicy:
    """Benchmark stand-in: a Table 5-sized recurrent network whose output is ignored.

    The actions come from a simple proportional law (bank against heading error, angle of
    attack against the vertical velocity-field error), so episodes have realistic lengths,
    while each call also runs a batched GRU network of the paper's size (90-42-20, tanh),
    so the timing includes a realistic inference cost. Not a guidance law to study.
    """

    name = "bench-standin"
    obs_dim = OBS_DIM

    def __init__(self) -> None:
        import torch

        g = torch.Generator().manual_seed(0)
        self._torch = torch
        self._l1 = torch.nn.Linear(9, 90)
        self._gru = torch.nn.GRUCell(90, 42)
        self._l3 = torch.nn.Linear(42, 20)
        self._out = torch.nn.Linear(20, 2)
        for m in (self._l1, self._gru, self._l3, self._out):
            for p in m.parameters():
                with torch.no_grad():
                    p.copy_(torch.randn(p.shape, generator=g) * 0.1)
        self._h: Any = None

    def reset(self, num_envs: int) -> None:
        self._h = self._torch.zeros(num_envs, 42)

    def act(self, obs: np.ndarray, env: Any, episode_start: np.ndarray) -> np.ndarray:
        torch = self._torch
        with torch.no_grad():
            x = torch.as_tensor(obs / np.array([1e3, 1e3, 1e3, 1e6, 1e3, 1, 1e4, 1, 1],
                                               dtype=np.float32))
            mask = torch.as_tensor(~episode_start, dtype=torch.float32).unsqueeze(1)
            self._h = self._gru(torch.tanh(self._l1(x)), self._h * mask)
            _ = self._out(torch.tanh(self._l3(torch.tanh(self._h))))
        a = np.zeros((obs.shape[0], 2))
        a[:, 0] = np.clip(-2.0 * obs[:, 5], -1, 1)
        a[:, 1] = np.clip(obs[:, 2] / 200.0, -1, 1)
        return a


# -- command line ------------------------------------------------------------------------------
def add_common_arguments(p: argparse.ArgumentParser, episodes: int) -> None:
    """Options shared by ``hgg eval``, ``hgg eval-all`` and ``hgg eval-lqr``."""
    p.add_argument("--episodes", type=int, default=episodes, help="episodes per scenario")
    p.add_argument("--seed", type=int, default=0, help="user seed S (see hgg.evaluate)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (1: in-process)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (backend ray)")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK,
                   help="episodes per batched env")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``hgg eval``."""
    p.add_argument("--scenarios", default=",".join(TEST_SCENARIOS),
                   help="comma-separated scenario names (default: all Table 7 rows)")
    add_common_arguments(p, 1000)
    p.add_argument("--controller", default="policy",
                   help="policy, lqr, module:factory, or bench (a timing stand-in for --benchmark)")
    p.add_argument("--model", default=None,
                   help="policy file (default: the shipped policy); the LQR's reference")
    p.add_argument("--out", default=None, help="results folder (episodes.csv, tables)")
    p.add_argument("--trajectory", default="auto",
                   help="scenario whose episode 0 is recorded for Figs. 7-8, or 'none'")
    p.add_argument("--benchmark", action="store_true",
                   help="time the evaluation and report episodes/s (writes bench.json)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a scenario parameter for every scenario flown (repeatable; "
                   "VALUE is read as YAML, e.g. --set lag_s=2.0 --set "
                   "vref_profile=models/tracking/ideal_profile.npz); seeds stay those of the "
                   "named scenario")


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``["lag_s=2.0", ...]`` -> ``{"lag_s": 2.0}``; values are parsed as YAML scalars/lists."""
    import yaml

    out: dict[str, Any] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--set expects NAME=VALUE, got {item!r}")
        out[name.strip()] = yaml.safe_load(value)
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``hgg eval``."""
    names = [s.strip() for s in args.scenarios.split(",") if s.strip()]
    overrides = parse_overrides(args.set)
    scenarios: list[Any] = [get_scenario(s, overrides) if overrides else s for s in names]
    spec = ControllerSpec(args.controller, args.model)
    if args.benchmark:
        res = benchmark(spec if args.controller != "bench" else None, scenarios,
                        args.episodes, args.workers, args.backend)
        print(f"{int(res['episodes'])} episodes ({len(scenarios)} scenarios) in "
              f"{res['wall_s']:.1f} s wall, {res['cpu_s']:.1f} s CPU: "
              f"{res['episodes_per_s']:.0f} episodes/s, {res['mean_episode_steps']:.0f} steps "
              f"per episode, {res['us_per_env_step']:.2f} us wall per env step, "
              f"workers={args.workers}")
        if args.out:
            atomic_write_json(Path(args.out) / "bench.json", provenance(**res))
        return 0
    if args.out is None:
        print("hgg eval: --out DIR is required", file=sys.stderr)
        return 2
    try:
        controller = spec.build()
        check_controller(controller)
    except load_errors() as exc:
        print(f"hgg eval: refusing the model: {exc}", file=sys.stderr)
        return 3
    label = "lqr" if args.controller == "lqr" else "policy"
    df = evaluate_to_dir(
        controller, spec, scenarios, args.episodes, args.seed, args.out,
        workers=args.workers, backend=args.backend, progress=not args.no_progress,
        chunk_size=args.chunk_size,
        trajectory=None if args.trajectory.lower() == "none" else args.trajectory,
        ray_address=args.ray_address, label=label,
    )
    from hgg import tables

    written = tables.write_run_tables(df, args.out, label=label)
    print(tables.accuracy_markdown(df))
    print(f"wrote {Path(args.out) / 'episodes.csv'} and {len(written)} table files")
    return 0
