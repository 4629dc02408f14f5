"""The Ray backend of a study: one job per Ray task (``--backend ray``).

A job that fails is reported as the process backend reports it, one line with the job's own
exception (not Ray's wrapper and its traceback), and the other jobs go on; the study then
ends with :class:`~hgg.experiments.study.jobs.JobsFailed`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from hgg.experiments.study.jobs import Job, Tally
from hgg.experiments.study.progress import Display
from hgg.experiments.study.worker import job_entry

__all__ = ["run_ray", "task_error"]


def task_error(exc: BaseException) -> BaseException:
    """The job's own exception behind a Ray error.

    ``ray.get`` raises a ``RayTaskError`` whose text is the remote traceback; the exception
    the task raised is its ``cause``. Errors without one (a worker that died, a lost object)
    are kept, with their text cut to its first line.
    """
    cause = getattr(exc, "cause", None)
    if isinstance(cause, BaseException):
        return cause
    text = str(exc).strip().splitlines()
    if len(text) > 1:  # the report is one line
        return RuntimeError(f"{type(exc).__name__}: {text[0]}")
    return exc


def run_ray(todo: list[Job], args: tuple, n_workers: int, address: str | None,
            finished: Callable[[Job, list[dict[str, Any]]], None],
            totals: dict[Job, int], progress: bool) -> None:
    """Run ``todo`` as Ray tasks, on ``address`` or a local Ray of ``n_workers`` CPUs.

    Args:
        todo: the jobs to run.
        args: :func:`~hgg.experiments.study.worker.job_entry`'s arguments after the job
            (runs folder first).
        n_workers: CPUs of a local Ray started here (one per task).
        address: a Ray cluster's address (None: ``RAY_ADDRESS``, or a local Ray); a Ray
            already initialised in this process is used as it is.
        finished: called in this process with each job's rows as it ends.
        totals: each job's env steps, for the display.
        progress: show the display.

    Raises:
        ImportError: Ray is not installed.
        JobsFailed: some jobs failed (each reported as one line when it did); every other
            job ran to its end.
    """
    try:
        import ray
    except ImportError as exc:
        raise ImportError("--backend ray needs Ray: pip install 'hgg[ray]'") from exc
    if not ray.is_initialized():
        ray.init(address=address or os.environ.get("RAY_ADDRESS"), num_cpus=None if address
                 else n_workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(job_entry)
    refs = {remote.remote(j, *args): j for j in todo}
    display = Display(todo, totals, args[0], progress)
    tally = Tally(finished)
    tally.state.update({j: "training" for j in todo})
    try:
        pending = list(refs)
        while pending:
            display.update(tally.state)
            ready, pending = ray.wait(pending, num_returns=1, timeout=2.0)
            for r in ready:
                try:
                    rows = ray.get(r)
                except Exception as exc:  # the task's failure; ray.get itself worked
                    tally.failed(refs[r], task_error(exc))
                    continue
                tally.done(refs[r], rows)
    finally:
        display.close()
    tally.close()
