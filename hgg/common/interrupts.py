"""Holding Ctrl-C and SIGTERM until a safe point while the main thread waits on futures.

``concurrent.futures.wait`` takes the lock of every future it is given, one after another,
and releases them only when it has them all. An exception raised by a signal handler in
that loop (KeyboardInterrupt, or :class:`hgg.common.errors.Terminated` from the CLI's SIGTERM
handler) leaves the locks taken so far held by the main thread for good. The executor's
manager thread then blocks on them when it cancels the queued work, and the interpreter
blocks at exit joining that thread: the command has said "interrupted" and never ends.

:func:`signals_deferred` replaces the handlers with ones that only note the signal; the
waiting loop calls the returned ``check`` between waits, where no lock is held, and
``check`` hands the signal back to the handler that was there before, with the effect it
would have had (an exception for a Python handler, the default action for ``SIG_DFL``).

:func:`stop_then_save` is for a job that must save what it has done when it is stopped
(a training run): the first signal stops the job, and every later one waits until the save
is over. A study's Ctrl-C reaches its workers twice, once from the terminal and once as the
SIGTERM the study sends them, and the second must not cut the first one's save short.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

__all__ = ["StopSignals", "signals_deferred", "stop_then_save"]


def _put_back(previous: dict[int, object]) -> None:
    """Reinstate the handlers ``previous`` holds and empty it, so a second call does nothing."""
    while previous:
        num, handler = previous.popitem()
        signal.signal(num, handler)  # type: ignore[arg-type]


@contextlib.contextmanager
def signals_deferred(
    signums: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM),
) -> Iterator[Callable[[], None]]:
    """Note ``signums`` instead of acting on them, until ``check()`` or the end of the block.

    Signals that are ignored are left ignored. Outside the main thread (where Python runs
    no signal handler) nothing changes and ``check`` does nothing.

    Yields:
        ``check``: call it where an exception is safe; if one of the signals arrived, it
        restores the previous handlers and delivers the first signal to them again.
    """
    if threading.current_thread() is not threading.main_thread():
        yield lambda: None
        return
    noted: list[int] = []
    previous: dict[int, object] = {}
    delivered = False

    def note(signum: int, _frame: object) -> None:
        noted.append(signum)

    def deliver() -> None:
        nonlocal delivered
        if noted and not delivered:
            delivered = True
            _put_back(previous)
            signal.raise_signal(noted[0])  # the old handler acts on it at once

    try:
        for num in signums:
            if signal.getsignal(num) is not signal.SIG_IGN:
                previous[num] = signal.signal(num, note)
        yield deliver
    finally:
        _put_back(previous)
        deliver()  # one that came after the last check, or while the block raised


class StopSignals:
    """What :func:`stop_then_save` yields: call :meth:`saving` when the job's work ends."""

    def __init__(self) -> None:
        self.noted: list[int] = []
        self.stopped = False  # the job was stopped (by one of the signals or otherwise)
        self._armed = True

    def saving(self, stopped: bool = False) -> None:
        """From now on every signal is only noted: the job is saving its work.

        Args:
            stopped: the job ended because it was stopped (a KeyboardInterrupt from anywhere);
                signals noted from then on are dropped, not delivered at the end.
        """
        self._armed = False
        self.stopped = self.stopped or stopped

    def _handle(self, signum: int, _frame: object) -> None:
        self.noted.append(signum)
        if self._armed:
            self._armed = False
            self.stopped = True
            raise KeyboardInterrupt


@contextlib.contextmanager
def stop_then_save(
    signums: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM),
) -> Iterator[StopSignals]:
    """The first of ``signums`` raises KeyboardInterrupt; later ones wait for the block's end.

    SIGINT is taken over only where Python's own KeyboardInterrupt handler has it, or where
    it is ignored (a job started in the background, so that ``kill -INT`` still stops it);
    a handler of the caller's own is left alone. Outside the main thread nothing changes.

    At the end of the block the previous handlers come back. A signal noted after the job
    ended by itself (while it saved) is then delivered to them, so the caller stops too; the
    ones that came after the job was stopped are dropped, as that stop is already under way.

    Yields:
        :class:`StopSignals`; call its ``saving(stopped)`` once the job's work is over, so
        that a signal from then on no longer raises.
    """
    state = StopSignals()
    if threading.current_thread() is not threading.main_thread():
        yield state
        return
    previous: dict[int, object] = {}
    try:
        for num in signums:
            old = signal.getsignal(num)
            if num == signal.SIGINT and old not in (signal.default_int_handler, signal.SIG_IGN):
                continue
            previous[num] = signal.signal(num, state._handle)
        yield state
    finally:
        _put_back(previous)
        if state.noted and not state.stopped:
            signal.raise_signal(state.noted[0])
