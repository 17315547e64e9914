"""Many cases, each in its own fresh worker process (or as tasks on a Dask cluster).

pythonfmu FMUs must not be loaded and freed repeatedly in one process (crashes at the second
instantiation and heap corruption at exit reported upstream,
github.com/NTNU-IHB/PythonFMU/issues/213 and /228), so :func:`run_cases` gives every case a
new interpreter (multiprocessing "spawn") that runs :func:`orchestrator.master.simulate`.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time as _time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from enoise.errors import ScenarioError

from .recorder import RunResult
from .signals import STOP_SIGNALS, StopRequests, raise_terminated
from .system import System

__all__ = ["run_cases"]


def _die_with_parent() -> None:
    """Ask Linux to send this worker SIGTERM when its parent dies (prctl PR_SET_PDEATHSIG), so
    that killing a sweep's parent, even with SIGKILL, stops its workers (each then ends as
    "interrupted" and writes its results); a parent already gone stops the worker at once."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass  # without prctl a worker outlives a killed parent; it still ends with its case
    parent = multiprocessing.parent_process()
    if parent is not None and os.getppid() != parent.pid:
        os.kill(os.getpid(), signal.SIGTERM)


def _worker(conn, system: System, result_dir: Path | None) -> None:
    def send(message) -> None:
        try:
            conn.send(message)
        except OSError:
            pass  # the parent is gone; the result folder holds the results

    try:
        with StopRequests():  # a stop asked for before the run starts is taken over by the run
            _die_with_parent()
            from .master import simulate

            res = simulate(system, result_dir, progress=False)
        send(("ok", res))
    except ScenarioError as exc:
        send(("scenario", exc.problems))
    except BaseException as exc:  # report anything to the parent rather than dying silently
        send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()
        # the result is sent: end without the interpreter's shutdown, which pythonfmu 0.7
        # FMUs can abort after a failed run (see orchestrator.cli.entry)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)


def _no_result(kind: str, msg: str, result_dir) -> RunResult:
    """The RunResult of a case without a run (``kind`` "failed" or "interrupted")."""
    return RunResult(np.zeros(0), {}, kind, msg, Path(result_dir) if result_dir else None,
                     [msg], 0.0, {"status": kind, "message": msg})


class _Workers:
    """The worker processes of :func:`run_cases`: started one per case, ``workers`` at a time,
    each sending its RunResult (or its problems) through a pipe."""

    def __init__(self, systems: list[System], dirs: list, workers: int, timeout: float | None,
                 bar=None):
        self.bar = bar
        self.ctx = multiprocessing.get_context("spawn")
        self.systems, self.dirs = systems, dirs
        self.workers, self.timeout = max(1, workers), timeout
        self.results: list[RunResult | None] = [None] * len(systems)
        self.pending = list(range(len(systems)))
        self.running: list[tuple[int, object, object, float]] = []
        self.stopping = False

    def failed(self, i: int, msg: str) -> RunResult:
        return _no_result("failed", msg, self.dirs[i])

    def interrupted(self, i: int, why: str = "not run") -> RunResult:
        return _no_result("interrupted", f"case {i}: {why} (interrupted)", self.dirs[i])

    def start_due(self) -> None:
        """Start pending cases while fewer than ``workers`` run."""
        while self.pending and len(self.running) < self.workers:
            i = self.pending.pop(0)
            parent, child = self.ctx.Pipe(duplex=False)
            proc = self.ctx.Process(target=_worker, args=(child, self.systems[i], self.dirs[i]), daemon=True)
            proc.start()
            child.close()
            self.running.append((i, proc, parent, _time.monotonic()))

    def finish(self, i: int, proc, parent) -> None:
        """Take case i's result from its pipe (or name why there is none) and end its worker."""
        try:
            if parent.poll():
                kind, payload = parent.recv()
                if kind == "ok":
                    self.results[i] = payload
                elif kind == "scenario":
                    self.results[i] = self.failed(i, "invalid case: " + "; ".join(payload))
                else:
                    self.results[i] = self.failed(i, f"case {i} raised in its worker: {payload}")
        except (EOFError, OSError):
            pass  # the worker died before it sent a result: reported just below
        proc.join(timeout=30)
        if self.results[i] is None and self.stopping:
            self.results[i] = self.interrupted(i, "stopped while its worker started")
        elif self.results[i] is None:
            self.results[i] = self.failed(i, f"case {i}: worker process exited with code {proc.exitcode} without a result")
        parent.close()

    def poll(self) -> None:
        """Finish the workers that are done, kill those past the timeout."""
        still = []
        for i, proc, parent, started in self.running:
            # a finished worker has sent its result (or died): the pipe is readable
            if parent.poll(0.05) or not proc.is_alive():
                self.finish(i, proc, parent)
                self._count(i)
            elif self.timeout is not None and _time.monotonic() - started > self.timeout:
                proc.kill()
                proc.join()
                self.results[i] = self.failed(i, f"case {i}: timed out after {self.timeout:g} s")
                parent.close()
                self._count(i)
            else:
                still.append((i, proc, parent, started))
        self.running = still

    def _count(self, i: int) -> None:
        if self.bar is not None:
            self.bar.update(i, self.results[i])

    def stop(self) -> None:
        """Ctrl-C on a terminal reaches the workers too, SIGTERM/SIGHUP to this process do not:
        every running worker is sent SIGTERM (to its run the same stop request), stops as
        "interrupted" and writes its results; collect those, mark the cases not started."""
        self.stopping = True
        for i in self.pending:
            self.results[i] = self.interrupted(i)
        self.pending = []
        for _, proc, _, _ in self.running:
            if proc.is_alive():
                proc.terminate()
        deadline = _time.monotonic() + 30
        for i, proc, parent, _ in self.running:
            if parent.poll(max(0.0, deadline - _time.monotonic())) or not proc.is_alive():
                self.finish(i, proc, parent)
            else:
                proc.kill()
                proc.join()
                self.results[i] = self.interrupted(i, "its worker did not stop within 30 s and was killed")
        self.running = []

    def kill_all(self) -> None:
        for _, proc, _, _ in self.running:
            proc.kill()
            proc.join()


def run_cases(
    systems: Sequence[System],
    result_dirs: Sequence[Path | None] | None = None,
    workers: int = 1,
    timeout: float | None = None,
    cluster: str | None = None,
    progress: bool | None = None,
) -> list[RunResult]:
    """Run each system in its own fresh worker process (multiprocessing "spawn"), or, with
    ``cluster`` ("local" or a Dask scheduler address), as tasks on a Dask cluster
    (:func:`orchestrator.distributed.run_cases_dask`, each case in its own interpreter there).

    Every case gets a new interpreter (module docstring); ``workers`` cases run at a time.
    A worker that crashes or times out (``timeout`` [s] per case) gives a RunResult with
    status "failed" naming the exit code; a ScenarioError in a case gives a "failed" result
    listing its problems. Results are returned in the order of ``systems``.

    Ctrl-C, SIGTERM or SIGHUP to this process stop the sweep: each running worker is sent
    SIGTERM, ends its case as "interrupted" and writes it; the cases not started are
    "interrupted" too. A worker also gets SIGTERM when this process dies (Linux).

    ``progress``: a bar on stderr counting the finished cases and, at the end, the cases not
    done named (:class:`orchestrator.distributed.CaseProgress`; None: on a terminal).
    """
    from .distributed import CaseProgress

    if cluster is not None:
        from .distributed import run_cases_dask

        return run_cases_dask(systems, result_dirs, cluster=cluster, workers=workers, timeout=timeout,
                              progress=progress)
    systems = list(systems)
    dirs = list(result_dirs) if result_dirs is not None else [None] * len(systems)
    if len(dirs) != len(systems):
        raise ValueError(f"{len(systems)} systems but {len(dirs)} result folders")
    pool = _Workers(systems, dirs, workers, timeout, CaseProgress(CaseProgress.names_of(dirs), progress))
    old_handlers = {}
    if threading.current_thread() is threading.main_thread():
        for sig in STOP_SIGNALS:
            if sig != signal.SIGINT:
                old_handlers[sig] = signal.signal(sig, raise_terminated)
    try:
        while pool.pending or pool.running:
            pool.start_due()
            pool.poll()
    except KeyboardInterrupt:
        pool.stop()
    finally:
        for sig, old in old_handlers.items():
            signal.signal(sig, old)
        pool.kill_all()
        pool.bar.close(pool.results)
    return list(pool.results)  # type: ignore[arg-type]
