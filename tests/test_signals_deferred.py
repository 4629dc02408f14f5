"""hgg.common.interrupts.signals_deferred: signals held until a safe point, then handed back."""

from __future__ import annotations

import signal
import threading

import pytest

from hgg.common.interrupts import signals_deferred


class Boom(Exception):
    pass


def _boom(signum, _frame):
    raise Boom(signum)


@pytest.fixture(autouse=True)
def python_handles_ctrl_c():
    """SIGINT as in a program started from a terminal: Python's KeyboardInterrupt handler.

    A pytest-xdist worker may have SIGINT ignored (something earlier in the same worker can
    leave it so), and an ignored signal is left ignored by design.
    """
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


@pytest.fixture
def sigterm_raises_boom():
    old = signal.signal(signal.SIGTERM, _boom)
    yield
    signal.signal(signal.SIGTERM, old)


def test_ctrl_c_waits_for_check_then_raises_keyboard_interrupt():
    before = signal.getsignal(signal.SIGINT)
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred() as check:
            signal.raise_signal(signal.SIGINT)
            reached.append("after the signal")  # not raised in the middle of the work
            check()
            reached.append("after check")
    assert reached == ["after the signal"]
    assert signal.getsignal(signal.SIGINT) is before


def test_check_without_a_signal_does_nothing(sigterm_raises_boom):
    with signals_deferred() as check:
        check()
        check()
    assert signal.getsignal(signal.SIGTERM) is _boom


def test_sigterm_goes_to_the_previous_python_handler(sigterm_raises_boom):
    with pytest.raises(Boom) as info:
        with signals_deferred() as check:
            signal.raise_signal(signal.SIGTERM)
            check()
    assert info.value.args == (signal.SIGTERM,)
    assert signal.getsignal(signal.SIGTERM) is _boom


def test_a_signal_after_the_last_check_is_delivered_on_leaving():
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred():
            signal.raise_signal(signal.SIGINT)


def test_a_signal_while_the_block_raises_is_not_lost():
    with pytest.raises(KeyboardInterrupt) as info:
        with signals_deferred():
            signal.raise_signal(signal.SIGINT)
            raise RuntimeError("the work failed")
    assert isinstance(info.value.__context__, RuntimeError)


def test_only_the_first_signal_is_delivered(sigterm_raises_boom):
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred() as check:
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGTERM)
            check()
    assert signal.getsignal(signal.SIGTERM) is _boom


def test_an_ignored_signal_stays_ignored():
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with signals_deferred() as check:
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            signal.raise_signal(signal.SIGINT)
            check()
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, old)


def test_outside_the_main_thread_nothing_changes():
    seen, here = [], signal.getsignal(signal.SIGINT)

    def body():
        with signals_deferred() as check:
            seen.append(signal.getsignal(signal.SIGINT))
            check()

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [here]


# -- stop_then_save: the first signal stops the job, later ones wait for its save -----------------
def test_first_signal_stops_the_job_and_a_second_one_waits_for_the_save(sigterm_raises_boom):
    from hgg.common.interrupts import stop_then_save

    saved = []
    with stop_then_save() as stops:
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)  # Ctrl-C from the terminal
        stops.saving(stopped=True)
        signal.raise_signal(signal.SIGTERM)  # the study's own stop, a moment later
        saved.append("checkpoint")  # not cut short
    # the job was already stopping: the later signal is dropped, the handlers are back
    assert saved == ["checkpoint"] and stops.noted == [signal.SIGINT, signal.SIGTERM]
    assert signal.getsignal(signal.SIGTERM) is _boom
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_signal_while_a_finished_job_saves_is_delivered_after_the_save(sigterm_raises_boom):
    from hgg.common.interrupts import stop_then_save

    saved = []
    with pytest.raises(Boom):
        with stop_then_save() as stops:
            stops.saving()  # the job ended by itself
            signal.raise_signal(signal.SIGTERM)
            saved.append("final model")
    assert saved == ["final model"]  # saved first, then the caller's handler acted


def test_two_signals_before_saving_raise_once(sigterm_raises_boom):
    from hgg.common.interrupts import stop_then_save

    with stop_then_save() as stops:
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGTERM)
        signal.raise_signal(signal.SIGINT)  # still unwinding from the first: only noted
        assert stops.stopped and stops.noted == [signal.SIGTERM, signal.SIGINT]


def test_a_callers_own_sigint_handler_is_left_alone():
    from hgg.common.interrupts import stop_then_save

    old = signal.signal(signal.SIGINT, _boom)
    try:
        with stop_then_save():
            assert signal.getsignal(signal.SIGINT) is _boom
            with pytest.raises(Boom):
                signal.raise_signal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, old)


def test_stop_then_save_outside_the_main_thread_changes_nothing():
    from hgg.common.interrupts import stop_then_save

    seen = []

    def body():
        with stop_then_save() as stops:
            seen.append((signal.getsignal(signal.SIGINT), stops.stopped))

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [(signal.default_int_handler, False)]
