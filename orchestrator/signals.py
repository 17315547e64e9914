"""Stop requests (SIGINT, SIGTERM, SIGHUP) turned into a flag the master checks between FMU calls.

pythonfmu FMUs run their Python code in the master's interpreter, so a KeyboardInterrupt raised
by the default SIGINT handler can land inside an FMU's step, which pythonfmu answers with
fmi2Fatal; and the default SIGTERM/SIGHUP action ends the process before anything is written.
While a :class:`StopRequests` is active each of these signals only records that a stop was
asked for (any number of times); the master checks :attr:`StopRequests.requested` once per
communication step and between the FMUs' initialisation calls, stops as ``interrupted`` and
writes its results. On leaving, the previous handlers are restored.

:func:`terminate_as_interrupt` makes SIGTERM and SIGHUP raise :class:`Terminated` (a
KeyboardInterrupt) outside the master, so that a command ending on them still runs its
clean-up (temporary folders, atomic writers). :func:`temporary_folder` is a temporary folder
whose removal such a signal cannot cut short: the stop signals are held back while it is made
and removed, and delivered after.
"""

from __future__ import annotations

import contextlib
import shutil
import signal
import tempfile
import threading
from pathlib import Path

__all__ = ["StopRequests", "Terminated", "terminate_as_interrupt", "raise_terminated", "signal_name",
           "STOP_SIGNALS", "held_stop_signals", "temporary_folder"]

#: The signals that ask a run to stop.
STOP_SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None)


def signal_name(signum: int) -> str:
    """``SIGINT`` shown as "Ctrl-C (SIGINT)", others by their name."""
    name = signal.Signals(signum).name
    return "Ctrl-C (SIGINT)" if signum == signal.SIGINT else name


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP received outside a run (see :func:`terminate_as_interrupt`)."""


def raise_terminated(signum, frame):
    """Signal handler: raise :class:`Terminated` naming the signal."""
    raise Terminated(signal.Signals(signum).name)


def terminate_as_interrupt() -> None:
    """Make SIGTERM and SIGHUP raise :class:`Terminated` in the main thread (no-op elsewhere)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for s in STOP_SIGNALS:
        if s != signal.SIGINT:
            signal.signal(s, raise_terminated)


@contextlib.contextmanager
def held_stop_signals():
    """Hold back the stop signals for the ``with`` body: one that arrives meanwhile is recorded
    (a :class:`StopRequests`) and, when the body ends, handled as it would have been (raised as
    KeyboardInterrupt / :class:`Terminated`, or passed to an enclosing StopRequests). Python
    runs signal handlers in the main thread only, so elsewhere nothing needs holding back.
    (Blocking the signals with ``pthread_sigmask`` would not do: that holds them back from the
    calling thread only, and the process's other threads, numba's or an FMU's, take them.)"""
    with StopRequests() as held:
        yield
    if held.requested is not None:
        outer = getattr(signal.getsignal(held.requested), "__self__", None)
        if not isinstance(outer, StopRequests):  # (an enclosing StopRequests has been told)
            signal.raise_signal(held.requested)


@contextlib.contextmanager
def temporary_folder(prefix: str, dir: Path | None = None):
    """A new temporary folder (its Path; in ``dir``, default the system's temporary folder)
    removed when the ``with`` body ends, however it ends.
    Unlike :class:`tempfile.TemporaryDirectory` a stop signal (SIGINT, SIGTERM, SIGHUP) that
    arrives while the folder is made or removed cannot leave it behind: the signal is held
    back (:func:`held_stop_signals`) until the folder is made or gone, then raised as usual."""
    with held_stop_signals():
        path = Path(tempfile.mkdtemp(prefix=prefix, dir=dir))

    def remove():
        with held_stop_signals():
            shutil.rmtree(path, ignore_errors=True)

    try:
        yield path
    finally:
        try:
            remove()
        except KeyboardInterrupt:  # raised just before the signals were held: remove, then raise
            if path.exists():
                remove()
            raise


class StopRequests:
    """Context manager: while active, SIGINT/SIGTERM/SIGHUP set :attr:`requested` (the first
    signal's number) and count in :attr:`count`; nothing is raised. Outside the main thread
    (where Python cannot install handlers) it does nothing and signals act as usual."""

    def __init__(self) -> None:
        self.requested: int | None = None
        self.count = 0
        self._old: dict[int, object] = {}

    def _handler(self, signum, frame) -> None:
        self.count += 1
        if self.requested is None:
            self.requested = signum

    @property
    def reason(self) -> str:
        """What asked the run to stop, e.g. "Ctrl-C (SIGINT)" (empty when nothing did)."""
        return signal_name(self.requested) if self.requested is not None else ""

    def __enter__(self) -> "StopRequests":
        if threading.current_thread() is threading.main_thread():
            for s in STOP_SIGNALS:
                self._old[s] = signal.signal(s, self._handler)
                outer = getattr(self._old[s], "__self__", None)
                if isinstance(outer, StopRequests) and outer.requested is not None and self.requested is None:
                    self.requested, self.count = outer.requested, outer.count  # asked before we started
        return self

    def __exit__(self, *exc) -> None:
        for s, old in self._old.items():
            outer = getattr(old, "__self__", None)
            if isinstance(outer, StopRequests) and self.requested is not None and outer.requested is None:
                outer.requested = self.requested  # the enclosing scope learns of the stop too
            signal.signal(s, old)
        self._old.clear()
