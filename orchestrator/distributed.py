"""The cases of a sweep or an operations file on a Dask distributed cluster.

``run_cases_dask(systems, result_dirs, cluster)`` submits one task per case to a
``dask.distributed`` cluster: an existing one (``cluster`` = the scheduler's address,
``tcp://host:8786``) or a ``LocalCluster`` of ``workers`` processes, one thread each, started
here and closed afterwards (``cluster = "local"``).

Each task runs its case in a fresh Python interpreter started with :mod:`subprocess` on the
worker (pythonfmu FMUs must not be loaded twice in one interpreter, and a Dask worker is a
long-lived process; :mod:`subprocess` also works where the worker is a daemonic process,
which may not have multiprocessing children).  The child runs
:func:`orchestrator.master.simulate` into a private folder on the worker; the task sends the
:class:`~orchestrator.master.RunResult` and the folder's files back, and the client writes
them into ``result_dirs[i]`` (one sub-folder per case), so the workers need no shared file
system for results.  When a worker lacks an FMU file (a remote cluster), the FMUs are
shipped with the task (``client.scatter``, once per FMU) and written to a cache folder on the
worker.  A case that fails, whose child crashes or that raises in its task is returned with
status ``failed`` and a message naming the case; the others go on.  A progress bar counts
the finished cases (:class:`CaseProgress`, shared with the local worker processes of
:func:`orchestrator.master.run_cases`).

Limits: each case's result files travel through the scheduler's network to the client in
one message (a 100 m take-off grid with per-phase grids and observer spectra is some 10-50 MB;
Dask's default maximum message is large, but the client must hold it), and each worker needs
the memory of one case (the noise model holds the grid x bands arrays of a block, the
accumulators and the time series: a few hundred MB at most for the shipped scenarios).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from .signals import temporary_folder

__all__ = ["run_cases_dask", "local_cluster", "CaseProgress"]


class CaseProgress:
    """The progress of a set of cases (a sweep, the flights of an operations file): a tqdm bar
    counting the finished cases, with the number failed so far beside it, and at the end one
    line counting the cases done and naming each that did not end "done" with its message.

    ``names``: a name per case (its result folder's name, else "case i"); ``show``: draw the
    bar and the closing line (None: when ``stream`` is a terminal; a case that failed is
    named at the end even then); ``stream``: default ``sys.stderr``.  Used as a context
    manager or with :meth:`update` per finished case and :meth:`close`.
    """

    def __init__(self, names: Sequence[str], show: bool | None = None, stream=None):
        self.names = list(names)
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.show = bool(isatty if show is None else show)
        self.results: dict[int, object] = {}
        self.bar = None
        if self.show and self.names:
            from tqdm import tqdm

            self.bar = tqdm(total=len(self.names), unit="case", desc="cases", file=self.stream,
                            dynamic_ncols=True)

    @staticmethod
    def names_of(result_dirs: Sequence[Path | None]) -> list[str]:
        """A name per case: its result folder's name, or "case i" without a folder."""
        return [Path(d).name if d is not None else f"case {i}" for i, d in enumerate(result_dirs)]

    def failed(self) -> list[tuple[str, object]]:
        """(name, RunResult) of each finished case whose status is not "done", in case order."""
        return [(self.names[i], r) for i, r in sorted(self.results.items())
                if getattr(r, "status", "failed") != "done"]

    def update(self, i: int, result) -> None:
        """Case ``i`` finished with the RunResult ``result``."""
        self.results[i] = result
        if self.bar is not None:
            n_failed = len(self.failed())
            if n_failed:
                self.bar.set_postfix_str(f"{n_failed} failed", refresh=False)
            self.bar.update(1)

    def summary(self) -> str:
        """"cases: D/N done" and, for each case not done, its name, status and message (on
        one line)."""
        bad = self.failed()
        done = sum(1 for r in self.results.values() if getattr(r, "status", "") == "done")
        line = f"cases: {done}/{len(self.names)} done"
        if bad:
            line += f", {len(bad)} not done: " + "; ".join(
                f"{name} {r.status} ({' '.join(str(r.message).split())})" for name, r in bad)
        return line

    def close(self, results: Sequence | None = None) -> None:
        """Close the bar and print the closing line; ``results`` (a RunResult or None per
        case) adds the cases that ended without :meth:`update` (those an interrupt ended)."""
        for i, r in enumerate(results or ()):
            if r is not None and i not in self.results:
                self.results[i] = r
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        if self.show or self.failed():
            print(self.summary(), file=self.stream, flush=True)

    def __enter__(self) -> CaseProgress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _child_main() -> None:
    """Entry of the child interpreter: argv = input pickle (system, result folder), output
    pickle; runs the case and writes ("ok", RunResult) or ("scenario", problems) or ("error",
    text)."""
    from enoise.errors import ScenarioError

    from .master import simulate

    src, dst = sys.argv[1], sys.argv[2]
    with open(src, "rb") as f:
        system, result_dir = pickle.load(f)
    try:
        payload = ("ok", simulate(system, Path(result_dir), progress=False))
    except ScenarioError as exc:
        payload = ("scenario", exc.problems)
    except BaseException as exc:  # noqa: BLE001 - reported to the task
        payload = ("error", f"{type(exc).__name__}: {exc}")
    with open(dst, "wb") as f:
        pickle.dump(payload, f)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)  # skip the interpreter's shutdown (pythonfmu 0.7, see orchestrator.cli.entry)


def _fmu_cache() -> Path:
    path = Path(tempfile.gettempdir()) / "enoise-dask-fmus"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _with_local_fmus(system, shipped: dict):
    """The system with FMU paths the worker has; FMUs it lacks are written from ``shipped``
    (sha256 -> bytes) into the worker's cache folder."""
    comps = []
    for c in system.components:
        path = Path(c.fmu)
        if not path.is_file():
            digest = hashlib.sha256(str(path).encode()).hexdigest()[:16]
            blob = shipped.get(str(path))
            if blob is None:
                raise FileNotFoundError(f"FMU {path} is not on this worker and was not shipped")
            path = _fmu_cache() / digest / Path(c.fmu).name
            if not path.is_file():
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(".part")
                tmp.write_bytes(blob)
                os.replace(tmp, path)
        comps.append(replace(c, fmu=path))
    return replace(system, components=tuple(comps))


def _run_case(system, shipped: dict | None, timeout: float | None):
    """Dask task: run one case in a child interpreter; return (kind, payload, files) with files
    = {relative path: bytes} of the case's result folder."""
    system = _with_local_fmus(system, shipped or {})
    with temporary_folder("enoise-case-") as tmp:
        case_dir = tmp / "case"
        with open(tmp / "in.pkl", "wb") as f:
            pickle.dump((system, str(case_dir)), f)
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in [env.get("PYTHONPATH")] if p])
        cmd = [sys.executable, "-c", "from orchestrator.distributed import _child_main; _child_main()",
               str(tmp / "in.pkl"), str(tmp / "out.pkl")]
        try:
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
            code = proc.returncode
            tail = (proc.stderr or "").strip().splitlines()[-3:]
        except subprocess.TimeoutExpired:
            return "error", f"timed out after {timeout:g} s", {}
        if (tmp / "out.pkl").is_file():
            with open(tmp / "out.pkl", "rb") as f:
                kind, payload = pickle.load(f)
        else:
            kind, payload = "error", (f"the case's interpreter exited with code {code} without a result"
                                      + (": " + " | ".join(tail) if tail else ""))
        files = {}
        if case_dir.is_dir():
            for p in sorted(case_dir.rglob("*")):
                if p.is_file():
                    files[str(p.relative_to(case_dir))] = p.read_bytes()
    return kind, payload, files


def local_cluster(workers: int):
    """A ``LocalCluster`` of ``workers`` processes with one thread each, no dashboard."""
    from dask.distributed import LocalCluster

    return LocalCluster(n_workers=max(1, int(workers)), threads_per_worker=1, processes=True,
                        dashboard_address=None)


def _failed(i: int, result_dir, message: str):
    from .master import RunResult

    msg = f"case {i}: {message}"
    return RunResult(np.zeros(0), {}, "failed", msg, Path(result_dir) if result_dir else None,
                     [msg], 0.0, {"status": "failed", "message": msg})


def run_cases_dask(systems: Sequence, result_dirs: Sequence[Path | None] | None = None,
                   cluster: str = "local", workers: int = 2, timeout: float | None = None,
                   progress: bool | None = None, ship_fmus: bool | None = None) -> list:
    """Run each system as one task on a Dask cluster (module docstring); RunResults in the
    order of ``systems``.

    Parameters
    ----------
    systems : the cases.
    result_dirs : folder of each case (None: results are not written).
    cluster : ``"local"`` (a LocalCluster of ``workers`` processes started and closed here)
        or the address of a running scheduler.
    workers : processes of the local cluster.
    timeout : [s] per case, None for none.
    progress : progress bar of finished cases (:class:`CaseProgress`; default: on a terminal).
    ship_fmus : send the FMU files with the tasks (default: for a remote scheduler).
    """
    from dask.distributed import Client, as_completed

    systems = list(systems)
    dirs = list(result_dirs) if result_dirs is not None else [None] * len(systems)
    if len(dirs) != len(systems):
        raise ValueError(f"{len(systems)} systems but {len(dirs)} result folders")
    own = cluster == "local"
    local = local_cluster(workers) if own else None
    client = Client(local if own else cluster)
    results: list = [None] * len(systems)
    try:
        shipped = None
        if ship_fmus if ship_fmus is not None else not own:
            blobs = {str(c.fmu): Path(c.fmu).read_bytes()
                     for s in systems for c in s.components}
            shipped = client.scatter(blobs, broadcast=True) if blobs else None
        futures = {}
        for i, system in enumerate(systems):
            fut = client.submit(_run_case, system, shipped, timeout, pure=False,
                                key=f"enoise-case-{i}-{time.time_ns()}")
            futures[fut] = i
        with CaseProgress(CaseProgress.names_of(dirs), progress) as bar:
            for fut in as_completed(list(futures)):
                i = futures[fut]
                try:
                    kind, payload, files = fut.result()
                except Exception as exc:  # noqa: BLE001 - a task that raised fails its case only
                    results[i] = _failed(i, dirs[i], f"its task raised on the cluster: {type(exc).__name__}: {exc}")
                else:
                    if dirs[i] is not None:
                        d = Path(dirs[i])
                        for rel, data in files.items():
                            (d / rel).parent.mkdir(parents=True, exist_ok=True)
                            (d / rel).write_bytes(data)
                    if kind == "ok":
                        results[i] = replace(payload, result_dir=Path(dirs[i]) if dirs[i] else None)
                    elif kind == "scenario":
                        results[i] = _failed(i, dirs[i], "invalid case: " + "; ".join(payload))
                    else:
                        results[i] = _failed(i, dirs[i], f"raised in its worker: {payload}")
                bar.update(i, results[i])
    finally:
        client.close()
        if local is not None:
            local.close()
    return results
