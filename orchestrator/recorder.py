"""The master's record of a run and the files it writes.

:class:`Recorder` holds the signal buffer the FMUs exchange through (one slot per recorded
``instance.variable``: every connected output, the requested outputs, the stop conditions and
the progress output) and one row of it per communication point, grown by doubling (a run may
end early on its stop condition). :func:`run_metadata` is what ``metadata.json`` holds;
:func:`write_results` writes ``timeseries.csv``, ``timeseries.npz`` and ``metadata.json``
(each atomically, :mod:`enoise.results`), :func:`write_or_fall_back` writes them into a
fallback folder (:func:`orchestrator.resultdir.fallback_result_dir`) when the result folder
cannot be written after the run.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from enoise.results import write_csv_atomic, write_json_atomic, write_npz_atomic

from .resultdir import OUTPUT_PATH_SUFFIXES, fallback_result_dir
from .system import Component, System, stop_conditions

__all__ = ["RunResult", "Recorder", "recorded_names", "run_metadata", "write_results", "write_or_fall_back"]


@dataclass
class RunResult:
    """Outcome of one run.

    time [s] (n,); values: "instance.variable" -> (n,) array (Booleans as 0.0/1.0);
    status "done" | "failed" | "interrupted"; message: why it stopped; result_dir: where the
    files are (None if not written); log: the master's statements (cut choices, stop reason);
    wall_time [s]; metadata: what metadata.json holds.
    """

    time: np.ndarray
    values: dict[str, np.ndarray]
    status: Literal["done", "failed", "interrupted"]
    message: str
    result_dir: Path | None
    log: list[str] = field(default_factory=list)
    wall_time: float = 0.0
    metadata: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "time" else self.values[name]


def recorded_names(system: System) -> list[str]:
    """Every connected output, then the requested outputs, the stop conditions and the
    progress output, each once, in that order."""
    s = system.settings
    names = [f"{c.source}.{c.source_variable}" for c in system.connections]
    names += list(s.outputs) + list(stop_conditions(s)) + ([s.progress] if s.progress else [])
    return list(dict.fromkeys(names))


class Recorder:
    """Signal buffer and rows of a run of ``n_steps`` steps from ``t0`` with step ``h``.

    ``buf`` holds the current value of every name of ``names`` (index ``index[name]``);
    :meth:`record` copies it into row n (time ``t0 + n h``); :attr:`n_done` is the last row
    recorded (-1 before the first).
    """

    def __init__(self, names: list[str], t0: float, h: float, n_steps: int):
        self.names = names
        self.index = {q: i for i, q in enumerate(names)}
        self.buf = np.zeros(len(names))
        self.n_steps = n_steps
        self.rows = np.zeros((min(n_steps + 1, 4096), len(names)))
        self.times = t0 + h * np.arange(n_steps + 1)
        self.n_done = -1

    def record(self, n: int) -> None:
        """Row ``n`` := the buffer (the record doubles when full, up to n_steps + 1 rows)."""
        if n == self.rows.shape[0]:
            grown = np.zeros((min(self.n_steps + 1, 2 * self.rows.shape[0]), len(self.names)))
            grown[: self.rows.shape[0]] = self.rows
            self.rows = grown
        self.rows[n] = self.buf
        self.n_done = n

    def last_time(self, t0: float) -> float:
        """Time of the last recorded row (``t0`` before the first)."""
        return float(self.times[self.n_done]) if self.n_done >= 0 else t0

    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(time, values by name) of the rows recorded, copies."""
        n = self.n_done + 1
        return self.times[:n].copy(), {q: self.rows[:n, i].copy() for i, q in enumerate(self.names)}


# --------------------------------------------------------------------------- metadata


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def fmu_info(comp: Component, md, sha256: str) -> dict:
    """The metadata of one FMU: ``sha256`` is the hash of the file whose model description
    (GUID, ...) was read, taken at validation; the run checked the GUID of what it loaded."""
    return {
        "fmu": str(Path(comp.fmu).resolve()),
        "sha256": sha256,
        "model_name": md.modelName,
        "version": getattr(md, "version", None),
        "guid": md.guid,
        "generation_tool": md.generationTool,
        "generation_date": md.generationDateAndTime,
        "step_multiple": comp.step_multiple,
        "parameters": {k: (v if not isinstance(v, Path) else str(v)) for k, v in comp.parameters.items()},
    }


def scenario_info(system: System) -> dict:
    """Name, path, SHA-256 and (for a text file under 1 MB) the text of the file the system
    was read from."""
    src = getattr(system, "source", None)
    out: dict = {"name": system.name, "path": str(src) if src else None, "text": None, "sha256": None}
    if src and Path(src).is_file():
        p = Path(src)
        out["sha256"] = _sha256(p)
        if p.suffix.lower() in (".toml", ".json", ".txt") and p.stat().st_size < 1_000_000:
            out["text"] = p.read_text(encoding="utf-8", errors="replace")
    return out


def run_metadata(system: System, models: dict, recorder: Recorder, run: dict) -> dict:
    """What metadata.json holds: ``run`` (status, message, failed_stage, order, cuts, log,
    times) and, from the system and its model descriptions ``models`` (by instance,
    orchestrator.validation.ModelInfo), the scenario, package, FMUs and recorded variables."""
    import enoise

    s = system.settings
    units = {}
    for q in recorder.names:
        inst, _, name = q.partition(".")
        v = models[inst].variables[name]
        units[q] = {"unit": v.unit or "", "type": v.type, "description": v.description or ""}
    time = recorder.times[: recorder.n_done + 1]
    return {
        "status": run["status"],
        "message": run["message"],
        "failed_stage": run["failed_stage"] if run["status"] == "failed" else None,
        "scenario": scenario_info(system),
        "package": {"name": "enoise", "version": enoise.__version__},
        "python": sys.version.split()[0],
        "pid": os.getpid(),
        "fmus": {c.name: fmu_info(c, models[c.name].md, models[c.name].sha256) for c in system.components},
        "connections": [str(c) for c in system.connections],
        "scheme": s.scheme,
        "start": float(s.start),
        "stop": float(s.stop),
        "step": float(s.step),
        "order": run["order"],
        "cut": [str(c) for c in s.cut],
        "automatic_cut": [str(c) for c in run["auto_cut"]],
        "stop_when": s.stop_when,
        "progress": s.progress,
        "steps_completed": max(recorder.n_done, 0),
        "end_time": float(time[-1]) if len(time) else None,
        "wall_time_s": run["wall_time"],
        "loop_time_s": run["loop_time"],
        "log": run["log"],
        "variables": units,
    }


# --------------------------------------------------------------------------- writing


def write_results(result: RunResult, result_dir: Path) -> None:
    """Write timeseries.csv, timeseries.npz and metadata.json (each atomically; metadata last)."""
    result_dir = Path(result_dir)
    result_dir.mkdir(parents=True, exist_ok=True)
    columns = {"time": result.time, **result.values}
    status = result.metadata.get("status", result.status)
    write_csv_atomic(result_dir / "timeseries.csv", columns,
                     header_comment=f"E-NoiSE time series; status {status}; units in metadata.json")
    write_npz_atomic(result_dir / "timeseries.npz", **columns)
    write_json_atomic(result_dir / "metadata.json", result.metadata)


def _copy_fmu_files(system: System, result_dir: Path, fallback: Path) -> None:
    """Copy the files the FMUs wrote into ``result_dir`` at terminate (their output-path
    parameters) to the same places under ``fallback``, as far as they exist."""
    for comp in system.components:
        for key, value in comp.parameters.items():
            if not (isinstance(value, str) and key.endswith(OUTPUT_PATH_SUFFIXES) and value):
                continue
            src = Path(value) if Path(value).is_absolute() else result_dir / value
            try:
                if src.is_file() and result_dir in src.resolve().parents:
                    dst = fallback / src.resolve().relative_to(result_dir)
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(src, dst)
            except OSError:
                pass  # that file stays where the FMU wrote it (if anywhere)


def write_or_fall_back(result: RunResult, result_dir: Path, system: System) -> None:
    """Write ``result`` into ``result_dir``; if that fails (disk full, folder gone or read-only),
    write it into a fallback folder (orchestrator.resultdir.fallback_result_dir) with the FMUs'
    output files found so far, and mark the run failed at "writing results", naming both folders.
    If the fallback fails too, ``result.result_dir`` becomes None and the message says why."""
    try:
        write_results(result, result_dir)
        return
    except OSError as exc:
        error = f"{type(exc).__name__}: {exc}"
    run_status, run_message = result.status, result.message
    try:
        fallback = fallback_result_dir(system.name or "run")
    except OSError as exc:
        fallback = None
        where = f"no fallback folder could be created either ({type(exc).__name__}: {exc})"
    else:
        where = f"they were written to {fallback} instead"
    result.status = "failed"
    result.message = (f"the results could not be written to {result_dir} ({error}); {where};"
                      f" the run itself: {run_status}: {run_message}")
    result.log.append(result.message)
    result.metadata.update(status="failed", message=result.message, failed_stage="writing results",
                           run_status=run_status, run_message=run_message,
                           intended_result_dir=str(result_dir), write_error=error)
    result.result_dir = fallback
    if fallback is None:
        return
    _copy_fmu_files(system, result_dir, fallback)
    try:
        write_results(result, fallback)
    except OSError as exc:
        result.message += f"; writing the fallback folder failed as well ({type(exc).__name__}: {exc})"
        result.metadata["message"] = result.message
        result.result_dir = None
