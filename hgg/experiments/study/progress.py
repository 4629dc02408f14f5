"""The progress display of a study's running jobs: seeds and env steps, read from each run's
``progress.csv``."""

from __future__ import annotations

import csv
import sys
import time
from collections.abc import Sequence
from typing import Any

from hgg.experiments.study.jobs import Job, job_dir, run_folder

__all__ = ["Display", "progress_of"]


def progress_of(runs_dir: str, job: Job) -> int:
    """Env steps a job's run has logged so far (its progress.csv), 0 if none."""
    run = run_folder(job_dir(runs_dir, job))
    if run is None or not (run / "progress.csv").is_file():
        return 0
    try:
        with open(run / "progress.csv") as f:
            rows = list(csv.DictReader(f))
        return int(float(rows[-1]["timesteps"])) if rows else 0
    except (OSError, ValueError, KeyError, TypeError):
        return 0


class Display:
    """Seeds and steps of the running jobs: a rich display on a terminal, else a line a minute."""

    def __init__(self, jobs: Sequence[Job], totals: dict[Job, int], runs: str, on: bool) -> None:
        self.jobs, self.totals, self.runs = list(jobs), totals, runs
        self.tty = on and sys.stderr.isatty()
        self.on = on
        self._last = 0.0
        self._bar: Any = None
        if self.tty:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

            self._bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), transient=False)
            self._tasks = {j: self._bar.add_task(f"{j.name} seed {j.seed}", total=totals[j])
                           for j in self.jobs}
            self._bar.start()

    def update(self, state: dict[Job, str]) -> None:
        if not self.on:
            return
        steps = {j: progress_of(self.runs, j) for j in self.jobs}
        if self._bar is not None:
            for j in self.jobs:
                desc = f"{j.name} seed {j.seed} [{state.get(j, 'queued')}]"
                self._bar.update(self._tasks[j], completed=min(steps[j], self.totals[j]),
                                 description=desc)
        elif time.monotonic() - self._last >= 60:
            self._last = time.monotonic()
            parts = [f"{j.name}/{j.seed}: {state.get(j, 'queued')} {steps[j] / 1e6:.2f}M"
                     for j in self.jobs if state.get(j) != "done"]
            if parts:
                print("hgg study: " + " | ".join(parts), flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
