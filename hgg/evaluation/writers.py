"""Writing per-episode results: CSV files and whole results folders.

A results folder (``episodes.csv``, ``trajectory.csv``, tables, ``provenance.json``) is
built in a temporary sibling and moved into place in one rename
(:class:`hgg.common.results_folder.ResultsFolder`): a run that fails or is interrupted leaves the
previous results as they were, and a rerun replaces the files hgg wrote there before
(listed in ``provenance.json``), never the user's own.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hgg.common.atomic import atomic_path
from hgg.common.provenance import provenance
from hgg.common.results_folder import ResultsFolder, write_provenance
from hgg.evaluation.chunk import DEFAULT_CHUNK
from hgg.evaluation.engine import evaluate
from hgg.evaluation.factory import ControllerSpec, controller_provenance
from hgg.evaluation.seeds import SEED_SCHEME, episode_seed
from hgg.evaluation.trajectory import record_trajectory

__all__ = ["write_csv", "write_episodes", "evaluate_to_dir"]


def write_csv(df: pd.DataFrame, path: str | os.PathLike[str]) -> Path:
    """Write a frame as CSV atomically, floats in round-trip precision, ``\\n`` line ends."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, lineterminator="\n")
    return Path(path)


def write_episodes(df: pd.DataFrame, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/episodes.csv`` atomically; returns its path."""
    return write_csv(df, Path(out_dir) / "episodes.csv")


def evaluate_to_dir(
    controller: Any,
    spec: ControllerSpec | None,
    scenarios: Sequence[Any],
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
    tables: bool = False,
    staged: bool = True,
) -> pd.DataFrame:
    """Evaluate and write ``episodes.csv``, ``trajectory.csv`` and ``provenance.json``.

    Args:
        controller: the built controller (used in this process).
        spec: how workers rebuild it (None: pickle ``controller``).
        scenarios, episodes, seed, workers, backend, progress, chunk_size, ray_address: as
            for :func:`hgg.evaluation.engine.evaluate`.
        out_dir: results folder.
        trajectory: scenario whose episode 0 is recorded for Figs. 7-8; ``"auto"`` picks
            "Optim" (or "Optim-E", else the first scenario); None records none. When it
            names a scenario being flown, that scenario's overrides apply.
        label: which family of paper tables this run belongs to (``policy`` or ``lqr``).
        tables: also write the run's accuracy and constraint tables into the folder.
        staged: build the folder beside ``out_dir`` and move it into place when complete
            (False: write straight into ``out_dir``, for a caller that stages a larger
            folder around it).

    Returns:
        The per-episode frame.
    """
    if not staged:
        return _evaluate_into(controller, spec, scenarios, episodes, seed, Path(out_dir),
                              workers=workers, backend=backend, progress=progress,
                              chunk_size=chunk_size, trajectory=trajectory,
                              ray_address=ray_address, label=label, tables=tables)
    with ResultsFolder(out_dir) as folder:
        df = _evaluate_into(controller, spec, scenarios, episodes, seed, folder.path,
                            workers=workers, backend=backend, progress=progress,
                            chunk_size=chunk_size, trajectory=trajectory,
                            ray_address=ray_address, label=label, tables=tables)
        folder.commit()
    return df


def _evaluate_into(controller: Any, spec: ControllerSpec | None, scenarios: Sequence[Any],
                   episodes: int, seed: int, out: Path, *, workers: int, backend: str,
                   progress: bool, chunk_size: int, trajectory: str | None,
                   ray_address: str | None, label: str, tables: bool) -> pd.DataFrame:
    t0 = time.perf_counter()
    remote = spec is not None and (workers > 1 or backend == "ray")
    df = evaluate(spec if remote else controller, scenarios,
                  episodes, seed, workers=workers, backend=backend, progress=progress,
                  chunk_size=chunk_size, ray_address=ray_address)
    wall = time.perf_counter() - t0
    out.mkdir(parents=True, exist_ok=True)
    write_episodes(df, out)
    names = [s if isinstance(s, str) else s.name for s in scenarios]
    if trajectory == "auto":
        trajectory = next((c for c in ("Optim", "Optim-E") if c in names), names[0])
    if trajectory:
        flown = dict(zip(names, scenarios, strict=True))
        traj = record_trajectory(controller, flown.get(trajectory, trajectory), 0, seed)
        write_csv(traj, out / "trajectory.csv")
    if tables:
        from hgg.results import tables as tb

        tb.write_run_tables(df, out, label=label)
    write_provenance(out, provenance(
        label=label,
        scenarios=names,
        episodes_per_scenario=episodes,
        seed=seed,
        seed_scheme=SEED_SCHEME,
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
