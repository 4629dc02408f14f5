"""Holding Ctrl-C and SIGTERM until a safe point while the main thread waits on futures.

``concurrent.futures.wait`` takes the lock of every future it is given, one after another,
and releases them only when it has them all. An exception raised by a signal handler in
that loop (KeyboardInterrupt, or :class:`hgg.errors.Terminated` from the CLI's SIGTERM
handler) leaves the locks taken so far held by the main thread for good. The executor's
manager thread then blocks on them when it cancels the queued work, and the interpreter
blocks at exit joining that thread: the command has said "interrupted" and never ends.

:func:`signals_deferred` replaces the handlers with ones that only note the signal; the
waiting loop calls the returned ``check`` between waits, where no lock is held, and
``check`` hands the signal back to the handler that was there before, with the effect it
would have had (an exception for a Python handler, the default action for ``SIG_DFL``).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

__all__ = ["signals_deferred"]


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

    def restore() -> None:
        while previous:
            num, handler = previous.popitem()
            signal.signal(num, handler)  # type: ignore[arg-type]

    def deliver() -> None:
        nonlocal delivered
        if noted and not delivered:
            delivered = True
            restore()
            signal.raise_signal(noted[0])  # the old handler acts on it at once

    try:
        for num in signums:
            if signal.getsignal(num) is not signal.SIG_IGN:
                previous[num] = signal.signal(num, note)
        yield deliver
    finally:
        restore()
        deliver()  # one that came after the last check, or while the block raised
