"""Spreading chunks over worker processes or a Ray cluster.

Worker processes ignore Ctrl-C (the parent handles it, and stops them at once rather than
waiting for their running chunks) and exit by themselves within a second when their parent
dies, so that a killed evaluation leaves no process behind.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import pickle
import signal
import sys
import threading
import time
import zlib
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from hgg.common.interrupts import signals_deferred
from hgg.evaluation.chunk import run_chunk
from hgg.evaluation.factory import ControllerSpec, check_controller
from hgg.model.params import Scenario

__all__ = ["run_processes", "run_ray", "worker_chunk", "worker_init"]

PARENT_POLL_S = 0.5
"""How often a worker checks that its parent still lives."""
IN_FLIGHT_PER_WORKER = 2
"""Chunks submitted per worker at a time: one being flown, one queued behind it."""
WAIT_S = 0.1
"""Longest wait between two looks for Ctrl-C or SIGTERM, in seconds."""

_WORKER_CONTROLLERS: dict[str, Any] = {}


def limit_threads() -> None:
    """One thread per worker for torch and numba (the workers are the parallelism).

    torch is only set when the controller has loaded it: importing it costs seconds.
    """
    torch = sys.modules.get("torch")
    if torch is not None:
        with contextlib.suppress(Exception):
            torch.set_num_threads(1)
    with contextlib.suppress(Exception):
        import numba

        numba.set_num_threads(1)


def payload(controller: Any) -> tuple[str, Any]:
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


def _die_with_parent(parent_pid: int) -> None:
    """Make this process end when ``parent_pid`` ends.

    On Linux the kernel sends SIGKILL at the parent's death (``PR_SET_PDEATHSIG``); a
    daemon thread that polls the parent's id covers other systems and the moment before
    the request was made.
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            pr_set_pdeathsig = 1
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL))

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)  # no clean-up: the results would go nowhere
            time.sleep(PARENT_POLL_S)

    threading.Thread(target=watch, name="hgg-parent-watch", daemon=True).start()


def worker_init(payload: tuple[str, Any], parent_pid: int | None = None) -> None:
    """Initializer of a pool worker: signals, parent watch, threads, the controller."""
    # Ctrl-C reaches the whole process group; the parent alone decides what happens.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is not None:
        _die_with_parent(parent_pid)
    _controller_from(payload)
    limit_threads()


def worker_chunk(
    payload: tuple[str, Any], scenario: str | Scenario, first: int, n: int, seed: int
) -> list[dict[str, Any]]:
    limit_threads()
    return run_chunk(_controller_from(payload), scenario, first, n, seed)



@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """Block SIGINT in this thread while worker processes are started.

    A terminal's Ctrl-C goes to every process of the job. Blocked signals stay blocked
    across fork and exec, so a worker never sees it, not even while it is still importing,
    before its initializer could ignore it; the parent gets a Ctrl-C of that moment as soon
    as the mask is restored.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def run_processes(controller: Any, tasks: list[Any], seed: int, workers: int, bars: list[Any],
                   results: dict[Any, Any]) -> None:
    """Fly ``tasks`` on ``workers`` spawned processes, filling ``results`` as chunks end.

    At most ``IN_FLIGHT_PER_WORKER * workers`` chunks are submitted at a time, so that each
    wait looks at a few futures rather than at thousands; Ctrl-C and SIGTERM are acted on
    between waits (:func:`hgg.common.interrupts.signals_deferred`).
    """
    import multiprocessing as mp

    pay = payload(controller)
    ctx = mp.get_context("spawn")  # fork is unsafe with numba/torch thread pools
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=worker_init,
                               initargs=(pay, os.getpid()))
    queue = iter(tasks)
    pending: dict[Any, tuple[int, int, int]] = {}

    def top_up() -> None:
        for k, s, a, n in itertools.islice(queue, workers * IN_FLIGHT_PER_WORKER - len(pending)):
            pending[pool.submit(worker_chunk, pay, s, a, n, seed)] = (k, a, n)

    finished = False
    try:
        with signals_deferred() as check:
            with _sigint_blocked():  # the workers are started here and inherit the mask
                top_up()
            while pending:
                check()
                done, _ = wait(pending, timeout=WAIT_S, return_when=FIRST_COMPLETED)
                for fut in done:
                    k, a, n = pending.pop(fut)
                    results[(k, a)] = fut.result()
                    bars[k].update(n)
                top_up()
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            stop_pool(pool)


def stop_pool(pool: ProcessPoolExecutor, grace_s: float = 1.0) -> None:
    """Stop a pool now: cancel what is queued and end the running workers.

    ``shutdown(cancel_futures=True)`` alone waits for the chunks being flown, which can take
    minutes; after an error or Ctrl-C their results are not wanted.
    """
    # The executor keeps its processes in a private mapping; there is no public way to
    # reach them before Python 3.14's terminate_workers().
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(Exception):
            p.terminate()
    deadline = time.monotonic() + grace_s
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(grace_s)


def run_ray(controller: Any, tasks: list[Any], seed: int, workers: int,
             address: str | None, bars: list[Any], results: dict[Any, Any]) -> None:
    """Fly ``tasks`` on a Ray cluster, filling ``results`` as chunks end."""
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
        remote = ray.remote(num_cpus=1)(worker_chunk)
        ref = ray.put(payload(controller))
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
