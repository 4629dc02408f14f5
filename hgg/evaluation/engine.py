"""The evaluation engine: split episodes into chunks, fly them here or on workers, gather rows."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from hgg.evaluation.chunk import (
    DEFAULT_CHUNK,
    EPISODE_COLUMNS,
    columns_for,
    run_chunk,
    single_threaded_torch,
)
from hgg.evaluation.factory import ControllerSpec, check_controller
from hgg.evaluation.seeds import MAX_USER_SEED, SCENARIO_SEED_STRIDE
from hgg.evaluation.workers import run_processes, run_ray
from hgg.model.params import Scenario
from hgg.model.scenarios import TEST_SCENARIOS, get_scenario

__all__ = ["evaluate"]


def _chunks(episodes: int, chunk: int) -> list[tuple[int, int]]:
    return [(a, min(chunk, episodes - a)) for a in range(0, episodes, chunk)]


def _resolve(scenarios: str | Scenario | Sequence[str | Scenario]) -> list[Scenario]:
    """Each scenario as an object: a name is looked up here, once per evaluation.

    Everything below (the chunks, the workers, the seeds) receives the object, so a name is
    never looked up again; an object flies as given (the seeds follow its name).

    Raises:
        UnknownScenarioError: a name that is not in :data:`hgg.model.scenarios.SCENARIOS`.
    """
    if isinstance(scenarios, (str, Scenario)):
        scenarios = [scenarios]
    return [s if isinstance(s, Scenario) else get_scenario(s) for s in scenarios]


def _bars(flown: list[Scenario], episodes: int, progress: bool) -> list[Any]:
    from tqdm.auto import tqdm

    return [
        tqdm(total=episodes, desc=f"{s.name:>15}", unit="ep",
             position=k, leave=True, disable=not progress, dynamic_ncols=True)
        for k, s in enumerate(flown)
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
    if not 1 <= episodes <= SCENARIO_SEED_STRIDE:
        raise ValueError(f"episodes must be in [1, {SCENARIO_SEED_STRIDE}], got {episodes}")
    if not 0 <= seed <= MAX_USER_SEED:
        raise ValueError(f"seed must be in [0, {MAX_USER_SEED}], got {seed}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    if backend not in ("process", "ray"):
        raise ValueError(f"backend must be 'process' or 'ray', got {backend!r}")
    flown = _resolve(scenarios)
    local = controller.build() if isinstance(controller, ControllerSpec) else controller
    check_controller(local)
    tasks = [(k, s, a, n) for k, s in enumerate(flown) for a, n in _chunks(episodes, chunk_size)]
    bars = _bars(flown, episodes, progress)
    results: dict[tuple[int, int], list[dict[str, Any]]] = {}
    try:
        if backend == "ray":
            run_ray(controller, tasks, seed, workers, ray_address, bars, results)
        elif workers <= 1:
            with single_threaded_torch():
                for k, s, a, n in tasks:
                    results[(k, a)] = run_chunk(local, s, a, n, seed, bars[k].update)
        else:
            run_processes(controller, tasks, seed, workers, bars, results)
    finally:
        for b in bars:
            b.close()
    rows = [r for key in sorted(results) for r in results[key]]
    return _frame(rows, columns_for(flown))


def _frame(rows: list[dict[str, Any]], columns: tuple[str, ...] = EPISODE_COLUMNS) -> pd.DataFrame:
    df = pd.DataFrame(rows, columns=list(columns))
    for c in ("success", "violation", "viol_heating", "viol_dyn_pressure", "viol_load",
              "zone_entry"):
        if c in df:
            df[c] = df[c].astype(bool)
    for c in ("episode", "seed", "path_count", "episode_steps", "waypoints", "waypoints_passed",
              "zones", "bank_reversals"):
        if c in df:
            df[c] = df[c].astype(np.int64)
    return df
