"""A training run's folder: its name, the config it used, ``meta.json`` and ``command.txt``.

``meta.json`` says what made the run (seed, env seeds, package versions, host, start time,
git commit and dirty flag, from :mod:`hgg.common.provenance`) and holds one record per
segment (the first training and each resume). It is rewritten whole at the start and end of
every segment (:func:`hgg.common.atomic.atomic_write_json`), so a study reading it never sees
half a file.
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
import re
import shlex
from pathlib import Path
from typing import Any

from hgg.common.errors import UsageError

__all__ = ["RUNS_DIR", "RunFolderError", "begin_segment", "end_segment", "latest_checkpoint",
           "make_run_dir", "new_meta", "read_meta", "write_config", "write_meta"]

RUNS_DIR = Path("runs")
"""Where ``hgg train`` puts new run folders by default."""


class RunFolderError(UsageError, FileNotFoundError):
    """A run folder or checkpoint to resume from that is missing (a usage error for the CLI,
    and a FileNotFoundError for code that calls :func:`hgg.learn.train.train`)."""


def _now() -> str:
    return _dt.datetime.now().isoformat(timespec="seconds")


def make_run_dir(runs_dir: str | Path, env_id: str, config_path: str, seed: int) -> Path:
    """A new run folder ``<runs_dir>/<env>_<config>_<seed>_<YYYYmmdd-HHMMSS>``."""
    env = re.sub(r"[^A-Za-z0-9.-]+", "-", env_id).strip("-")
    stem = Path(config_path).stem
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(runs_dir) / f"{env}_{stem}_{seed}_{stamp}"
    path, k = base, 1
    while path.exists():
        path, k = Path(f"{base}-{k}"), k + 1
    path.mkdir(parents=True)
    return path


def write_config(path: Path, cfg: Any, source: str | Path) -> None:
    """Save the settings block used (loadable) followed by the source file as comments."""
    import yaml

    src_text = Path(source).read_text()
    path.write_text(
        f"# hgg train run config (block used, from {source})\n"
        + yaml.safe_dump({cfg.env_id: cfg.block}, sort_keys=False)
        + "\n# --- source file ---\n"
        + "".join(f"# {line}\n" for line in src_text.splitlines())
    )


def read_meta(run_dir: Path) -> dict[str, Any]:
    """The ``meta.json`` of a run to resume.

    Raises:
        RunFolderError: ``run_dir`` has no ``meta.json``.
    """
    meta_path = run_dir / "meta.json"
    if not meta_path.is_file():
        raise RunFolderError(f"{run_dir}: not a run folder (no meta.json)")
    meta: dict[str, Any] = json.loads(meta_path.read_text())
    return meta


def latest_checkpoint(run_dir: Path) -> Path:
    """The newest checkpoint ``.zip`` of a run (by modification time).

    Raises:
        RunFolderError: the run has none.
    """
    zips = sorted((run_dir / "checkpoints").glob("*.zip"), key=lambda p: p.stat().st_mtime)
    if not zips:
        raise RunFolderError(f"{run_dir}: no checkpoints to resume from")
    return zips[-1]


def new_meta(cfg: Any, config: str | Path, seed: int, n_timesteps: int,
             threads: int) -> dict[str, Any]:
    """The ``meta.json`` of a new run, before its first segment.

    Args:
        cfg: the checked config (its ``env_id``).
        config: the config file (written relative to the repository when inside it).
        seed: run seed.
        n_timesteps: the run's step budget.
        threads: torch CPU threads.
    """
    from hgg.common.provenance import git_fields, machine, package_versions
    from hgg.common.repo import repo_relative

    return {
        "env_id": cfg.env_id,
        "config_source": repo_relative(config),
        "seed": seed,
        "n_timesteps": n_timesteps,
        "created": _now(),
        "host": platform.node(),
        "machine": machine(),
        "versions": package_versions(),
        "torch_threads": threads,
        **git_fields(),
        "segments": [],
    }


def write_meta(run_dir: Path, meta: dict[str, Any]) -> None:
    """Write the run's ``meta.json`` whole (its keys in the order they were set)."""
    from hgg.common.atomic import atomic_write_json

    atomic_write_json(run_dir / "meta.json", meta, sort_keys=False)


def begin_segment(run_dir: Path, meta: dict[str, Any], segment: int, argv: list[str],
                  env_seed: int, start_timesteps: int, from_checkpoint: Path | None) -> None:
    """Record a segment's start in ``meta.json`` and its command line in ``command.txt``."""
    from hgg.common.provenance import git_fields

    meta.setdefault("segments", []).append(
        {
            "segment": segment,
            "command": shlex.join(argv),
            "started": _now(),
            "env_seed": env_seed,
            "config": meta.get("config_file", "config.yml"),
            "start_timesteps": int(start_timesteps),
            "from_checkpoint": None if from_checkpoint is None else str(from_checkpoint),
            # a resumed segment may run other code than the first: each records its own
            **git_fields(),
        }
    )
    with open(run_dir / "command.txt", "a") as f:
        f.write(shlex.join(argv) + "\n")
    write_meta(run_dir, meta)


def end_segment(run_dir: Path, meta: dict[str, Any], end_timesteps: int, wall_s: float,
                interrupted: bool, last_checkpoint: Path) -> None:
    """Record the end of the run's last segment in ``meta.json``."""
    meta["segments"][-1].update(
        ended=_now(),
        end_timesteps=int(end_timesteps),
        wall_s=round(wall_s, 1),
        interrupted=interrupted,
        last_checkpoint=str(last_checkpoint),
    )
    write_meta(run_dir, meta)
