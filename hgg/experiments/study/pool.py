"""The process-pool backend of a study: one job per spawned worker process."""

from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing as mp
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hgg.common.interrupts import signals_deferred
from hgg.experiments.study.jobs import Job, Tally
from hgg.experiments.study.progress import Display
from hgg.experiments.study.worker import job_entry, stop_file

__all__ = ["run_pool"]


def run_pool(todo: list[Job], args: tuple, n_workers: int,
             finished: Callable[[Job, list[dict[str, Any]]], None],
             totals: dict[Job, int], progress: bool) -> None:
    """Run ``todo`` on ``n_workers`` worker processes.

    Args:
        todo: the jobs to run.
        args: :func:`~hgg.experiments.study.worker.job_entry`'s arguments after the job
            (runs folder first).
        n_workers: worker processes.
        finished: called in this process with each job's rows as it ends.
        totals: each job's env steps, for the display.
        progress: show the display.

    Raises:
        JobsFailed: some jobs failed (each reported as one line when it did); every other
            job ran to its end.
        KeyboardInterrupt: the study was stopped; the running jobs saved a checkpoint.
    """
    display = Display(todo, totals, args[0], progress)
    tally = Tally(finished)
    stop = stop_file(args[0], os.getpid())
    stop.unlink(missing_ok=True)
    pool = cf.ProcessPoolExecutor(n_workers, mp_context=mp.get_context("spawn"))
    try:
        # Signals are acted on between waits, never inside one (see hgg.common.interrupts).
        with signals_deferred() as check:
            job_args: tuple[Any, ...] = (*args, str(stop))
            futs = {pool.submit(job_entry, j, *job_args): j for j in todo}
            _wait_all(futs, tally, display, check)
    except BaseException:
        _stop_workers(pool, stop)
        raise
    finally:
        display.close()
    pool.shutdown(wait=True)
    stop.unlink(missing_ok=True)
    tally.close()


def _wait_all(futs: dict[cf.Future, Job], tally: Tally, display: Display,
              check: Callable[[], None]) -> None:
    """Hand each job's outcome to ``tally`` as it ends, refreshing the display meanwhile."""
    pending = set(futs)
    shown = -math.inf
    while pending:
        check()
        if time.monotonic() - shown >= 2.0:  # the display reads each run's files
            shown = time.monotonic()
            for f, j in futs.items():
                if f.running():
                    tally.state.setdefault(j, "training")
            display.update(tally.state)
        done, pending = cf.wait(pending, timeout=0.5, return_when=cf.FIRST_COMPLETED)
        for f in done:
            exc = f.exception()
            if exc is not None:
                tally.failed(futs[f], exc)
            else:
                tally.done(futs[f], f.result())


def _stop_workers(pool: cf.ProcessPoolExecutor, stop: Path) -> None:
    """Stop a study's workers and wait for them.

    Jobs already queued to a worker must not start (the flag), and the running ones stop as
    on Ctrl-C, each saving a checkpoint.
    """
    import signal

    stop.parent.mkdir(parents=True, exist_ok=True)
    stop.touch()
    for proc in list(getattr(pool, "_processes", {}).values()):
        try:
            os.kill(proc.pid, signal.SIGTERM)
        except (ProcessLookupError, OSError):
            pass
    pool.shutdown(wait=True, cancel_futures=True)
    stop.unlink(missing_ok=True)  # every worker has ended: the flag has done its work
