"""Flying controllers through many test episodes, and writing the results.

:func:`hgg.evaluation.engine.evaluate` flies a :class:`~hgg.envs.controller.Controller` (the
learned policy, the LQR tracker, or anything with the same three members) through many
episodes of named scenarios and returns one row per episode. Episodes are batched: a chunk
of up to ``chunk_size`` episodes of one scenario is one :class:`~hgg.envs.GlideVecEnv`, so the
controller is asked for a whole batch of actions per guidance step and the physics runs in
one compiled call. Constraints are monitored, not enforced (paper Sec. V). Only the first
episode of each env row counts; rows that end early keep flying a cheap nominal episode whose
outcome is thrown away, until the last row of the chunk has ended.

**Seeds** (:mod:`~hgg.evaluation.seeds`). Episode ``j`` (0-based) of scenario ``s`` under the
user seed ``S`` is the episode a Gymnasium env produces after ``reset(seed=...)`` with::

    seed = 1_000_000_000 * (1 + S) + 10_000_000 * k(s) + j

where ``k(s)`` is the position of ``s`` in :data:`hgg.model.scenarios.SCENARIOS` (new scenarios
are appended, so positions are stable; a named scenario with overridden parameters keeps
its name's position, so a parameter study flies the same draws; a :class:`~hgg.model.params.Scenario`
of any other name gets 90 plus a CRC of its name modulo 10). Training uses seeds below 10^9,
so evaluation episodes are never training episodes; scenarios get disjoint seed blocks of
10^7 episodes; different user seeds give disjoint blocks of 10^9. Seeds are stored as 64-bit
integers, so ``S`` is at most :data:`~hgg.evaluation.seeds.MAX_USER_SEED`.

**Determinism.** The CSV depends only on the controller, the scenarios, ``episodes``,
``seed`` and ``chunk_size``: not on ``workers``, the backend or the order chunks finish in
(rows are sorted, torch runs single-threaded during evaluation, and the kernel's parallel
loop is thread-count independent). Floats are written in round-trip precision.

**Workers** (:mod:`~hgg.evaluation.workers`). ``backend="process"`` spreads chunks over
``workers`` spawned processes; ``backend="ray"`` over a Ray cluster (the running one if
``ray.init`` was called or ``RAY_ADDRESS`` is set, else a local one with ``workers`` CPUs). A
controller is sent to workers either as a :class:`~hgg.evaluation.factory.ControllerSpec`
(each worker loads its own copy, the cheap option for a saved policy) or pickled.

Modules: :mod:`~hgg.evaluation.seeds` (episode seeds), :mod:`~hgg.evaluation.factory`
(building and checking controllers), :mod:`~hgg.evaluation.chunk` (the flight loop: one
chunk of episodes, and :func:`~hgg.evaluation.chunk.fly_episodes` for the checks during
training), :mod:`~hgg.evaluation.engine` (batched episodes),
:mod:`~hgg.evaluation.workers` (process and Ray backends), :mod:`~hgg.evaluation.trajectory`
(one recorded flight), :mod:`~hgg.evaluation.writers` (results folders),
:mod:`~hgg.evaluation.benchmark` (timing), :mod:`~hgg.cli.eval` (``hgg eval``).
Their public names are also reachable from this package (``from hgg import evaluation as
ev; ev.evaluate(...)``), loaded on first use so that importing one module does not import
them all.
"""

from __future__ import annotations

import importlib
from typing import Any

_HOMES: dict[str, tuple[str, ...]] = {
    "hgg.evaluation.benchmark": ("BenchPolicy", "benchmark"),
    "hgg.evaluation.chunk": ("DEFAULT_CHUNK", "EPISODE_COLUMNS", "ROUTE_COLUMNS", "EvalVecEnv", "fly_episodes",
                             "fly_first_episodes", "run_chunk"),
    "hgg.evaluation.factory": ("OBS_DIM", "ControllerSpec", "ModelMismatchError",
                               "build_controller", "check_controller", "controller_provenance",
                               "load_errors"),
    "hgg.evaluation.engine": ("evaluate",),
    "hgg.evaluation.seeds": ("EVAL_SEED_BASE", "MAX_USER_SEED", "SCENARIO_SEED_STRIDE",
                             "episode_seed"),
    "hgg.evaluation.trajectory": ("ROTATION_OBS", "TRAJECTORY_OBS", "record_trajectory"),
    "hgg.evaluation.writers": ("evaluate_to_dir", "write_csv", "write_episodes"),
    "hgg.model.scenarios": ("LQR_SCENARIOS", "ROUTE_SCENARIOS", "SCENARIOS", "TEST_SCENARIOS"),
}
_HOME_OF = {name: mod for mod, names in _HOMES.items() for name in names}

__all__ = sorted(_HOME_OF)


def __getattr__(name: str) -> Any:
    home = _HOME_OF.get(name)
    if home is None:
        raise AttributeError(f"module 'hgg.evaluation' has no attribute {name!r}")
    return getattr(importlib.import_module(home), name)

