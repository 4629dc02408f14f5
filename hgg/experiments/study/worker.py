"""Worker control: what a study's worker process does around its job, so that a stopping
or vanished study stops its jobs cleanly (each run saving a checkpoint)."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from hgg.experiments.study.jobs import Job
from hgg.experiments.study.runner import run_job

__all__ = ["job_entry", "stop_file"]


def _watch_parent() -> None:
    """Stop this worker (as a Ctrl-C: the run saves a checkpoint) once its parent has died."""
    import signal
    import threading

    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, daemon=True, name="hgg-parent-watch").start()


def stop_file(runs_dir: str, owner: int) -> Path:
    """The flag a stopping study raises for its own queued jobs.

    It names the study process (``owner``, its pid): two studies may share a runs folder,
    and stopping one must not stop the other.
    """
    return Path(runs_dir) / f".study-stop-{owner}"


def job_entry(job: Job, runs_dir: str, episodes: int, eval_seed: int,
              n_timesteps: int | None, chunk_size: int | None,
              stop_flag: str | None = None) -> list[dict[str, Any]]:
    """Worker-process entry: one torch thread; stops cleanly if the study process dies.

    ``stop_flag``: a file whose presence means the study is stopping (start nothing new).
    """
    if stop_flag is not None and Path(stop_flag).exists():
        raise KeyboardInterrupt
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    _watch_parent()
    import torch

    torch.set_num_threads(1)
    return run_job(job, runs_dir, episodes, eval_seed, n_timesteps, chunk_size)
