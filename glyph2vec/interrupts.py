"""Stops from outside, handled as one: Ctrl-C (SIGINT), SIGTERM (what Slurm, Kubernetes and ``kill``
send) and SIGHUP (a closed terminal) all raise :class:`Interrupted` in the main thread, so that every
``finally`` and ``except BaseException`` (staging removed, workers stopped, a batch's summary written)
runs as it does for Ctrl-C; the command line then exits with 128 + the signal's number. A block that
must not be cut in two (several outputs moved into place) defers them to its end."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

#: The signals handled as Ctrl-C, where the platform has them (Windows has no SIGHUP).
STOP_SIGNALS = tuple(s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP")) if s is not None)


class Interrupted(KeyboardInterrupt):
    """A stop from outside: ``signum`` names the signal (SIGINT for Ctrl-C)."""

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_status(self) -> int:
        """The shell's convention for a process ended by a signal: 128 + its number (130, 143, 129)."""
        return 128 + self.signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name


def exit_status(exc: KeyboardInterrupt) -> int:
    """The exit status of a stop: its signal's (:attr:`Interrupted.exit_status`), 130 for a plain Ctrl-C."""
    return exc.exit_status if isinstance(exc, Interrupted) else 128 + signal.SIGINT


def _raise(signum, frame):
    raise Interrupted(signum)


@contextmanager
def _stops_handled_by(handler):
    """Inside the block, SIGINT, SIGTERM and SIGHUP go to ``handler`` (a stop ignored by whoever started us,
    as nohup does, stays ignored); the handlers before it are restored after it. Outside the main thread
    (where no handler can be set) it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    for s in STOP_SIGNALS:
        if before[s] is not signal.SIG_IGN:
            signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in before.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


@contextmanager
def stops_raised():
    """Inside the block, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted`."""
    with _stops_handled_by(_raise):
        yield


@contextmanager
def stops_deferred():
    """Inside the block a stop is only noted; it is raised (as :class:`Interrupted`) when the block ends, so
    that what the block writes is written whole (a font and its SVGs, curves, preview and report)."""
    noted: list[int] = []
    with _stops_handled_by(lambda signum, frame: noted.append(signum)):
        yield
    if noted:
        raise Interrupted(noted[0])
