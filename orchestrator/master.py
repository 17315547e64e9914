"""Lock-step co-simulation master for FMI 2.0 co-simulation FMUs, on fmpy.

Algorithm: fixed communication step h, time t_n = start + n h (never
accumulated):

1. validate the whole system first (instances, FMU files, variables, connection types, cut
   edges, stop condition, recorded names, step multiples); every problem is reported at once
   in a :class:`~enoise.errors.ScenarioError`;
2. load each FMU with fmpy (``FMU2Slave``), instantiate, ``setupExperiment``, set parameters
   (Real/Integer/Boolean/String by the type in ``modelDescription.xml``; keys ending in
   ``_deg``/``_kt``/``_ft`` are converted to SI when the FMU has the SI name), enter and
   exit initialisation mode;
3. copy every post-initialisation output into the inputs it is connected to (as Ecos does);
4. each step n -> n+1:

   - **Gauss-Seidel** (default): FMUs in dependency order from the connection graph
     (topological sort). An algebraic loop is cut at the connections listed in
     ``Settings.cut``; if a loop remains, the master cuts the incoming loop connections of the
     loop member that comes first in the declaration order (fewest incoming loop edges
     first) and states the choice in ``RunResult.log`` and the metadata. For each FMU in that
     order: set its inputs from the latest outputs (already at t_{n+1} for FMUs earlier in
     the order, at t_n across a cut), doStep(t_n, h), get its outputs.
   - **Jacobi**: set every FMU's inputs from the outputs at t_n, then doStep every FMU, then
     get every output.

   An FMU with ``step_multiple`` m is stepped only when n is a multiple of m, from t_n with
   step m h; its new outputs belong to t_n + m h and are published to the other FMUs (and
   the record) when that communication point is reached, held in between (multi-rate).
5. record every connected output and every ``Settings.outputs`` name at t_{n+1};
6. stop at the stop time, or after the step at which the Boolean ``Settings.stop_when``
   becomes true.

Failures: an FMU returning fmi2Discard/fmi2Error/fmi2Fatal, or a non-finite Real output,
stops the run with a message naming the instance, the time, the status and the FMU's last
inputs; an FMU failing at fmi2Terminate fails a run that was done. SIGINT (any number of
times), SIGTERM and SIGHUP only set a flag (:mod:`orchestrator.signals`) that is checked
between the initialisation calls and once per step; the run then stops as ``interrupted``.
The results up to the last completed step are kept and written with that status.

Before any FMU is loaded the result folder is created, probed for writing and locked
(:mod:`orchestrator.resultdir`; a second run into it is refused); if writing it fails after
the run, the results go to a fallback folder that the run's message names.

Result folder (each file written atomically with :mod:`enoise.results`):
``timeseries.csv`` (``time`` + one column per recorded ``instance.variable``),
``timeseries.npz`` (same arrays, keyed by the same names), ``metadata.json`` (scenario,
package version, FMUs with SHA-256, scheme, step, order, cuts, wall time, status, message,
units of the recorded variables).

String parameters whose name ends with ``result_path`` or ``output_path`` are output files an
FMU writes: relative values are placed inside the result folder, and values that would leave
it are rejected (:func:`safe_result_path`); without a result folder they are passed unchanged.

Per-step overhead is kept low: value references and ctypes buffers are resolved once, each FMU
gets one fmi2SetReal / fmi2GetReal call per step for all its connected Reals.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import multiprocessing
import os
import shutil
import signal
import sys
import tempfile
import threading
import time as _time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from enoise.errors import ScenarioError
from enoise.results import write_csv_atomic, write_json_atomic, write_npz_atomic

from .resultdir import ResultDirLock, fallback_result_dir, prepare_result_dir
from .signals import STOP_SIGNALS, StopRequests, raise_terminated
from .system import Component, Connection, System, stop_conditions
from .units import to_si

_logger = logging.getLogger("orchestrator.master")

__all__ = ["RunResult", "simulate", "run_cases", "safe_result_path", "gauss_seidel_order", "OUTPUT_PATH_SUFFIXES"]

#: String parameters with these name endings are output files placed in the result folder.
OUTPUT_PATH_SUFFIXES = ("result_path", "output_path")

_STATUS = {0: "fmi2OK", 1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal", 5: "fmi2Pending"}
_TYPES = ("Real", "Integer", "Boolean")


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


def safe_result_path(result_dir: Path, relative: str | os.PathLike) -> Path:
    """``result_dir / relative``, resolved; raise ScenarioError if it would leave ``result_dir``.

    Absolute paths are accepted only if they lie inside ``result_dir``; ``..`` components and
    symbolic links are resolved before the check.
    """
    base = Path(result_dir).resolve()
    rel = Path(relative)
    if str(relative).strip() == "":
        raise ScenarioError(f"output path {relative!r} is empty")
    candidate = (rel if rel.is_absolute() else base / rel).resolve()
    if candidate != base and base not in candidate.parents:
        raise ScenarioError(
            f"output path {str(relative)!r} resolves to {candidate}, outside the result folder {base}"
        )
    if candidate == base:
        raise ScenarioError(f"output path {str(relative)!r} is the result folder itself, not a file in it")
    return candidate


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def gauss_seidel_order(
    names: Sequence[str], connections: Sequence[Connection], cut: Sequence[Connection] = ()
) -> tuple[list[str], list[Connection], list[str]]:
    """Dependency order of instances for Gauss-Seidel.

    Returns (order, automatically cut connections, log lines). Edges in ``cut`` are ignored.
    Instances whose inputs are all ready are taken in declaration order. When none is ready
    the remaining graph has a loop: among its strongly connected components that no other
    remaining component feeds, the first (declaration order) is opened at the member with the
    fewest incoming edges from inside the component (ties: declaration order), whose incoming
    loop edges are cut (it steps with the previous-step values there).
    """
    cut_set = {(c.source, c.source_variable, c.target, c.target_variable) for c in cut}
    edges = [
        c for c in connections
        if (c.source, c.source_variable, c.target, c.target_variable) not in cut_set and c.source != c.target
    ]
    remaining = list(names)
    order: list[str] = []
    auto_cut: list[Connection] = []
    log: list[str] = []

    def reach(start: str, nodes: set[str]) -> set[str]:
        seen, stack = set(), [start]
        while stack:
            u = stack.pop()
            for e in edges:
                if e.source == u and e.target in nodes and e.target not in seen:
                    seen.add(e.target)
                    stack.append(e.target)
        return seen

    while remaining:
        rem = set(remaining)
        free = [n for n in remaining if not any(e.target == n and e.source in rem for e in edges)]
        if free:
            nxt = free[0]
        else:
            reachable = {n: reach(n, rem) for n in remaining}
            scc = {n: frozenset({n} | {m for m in reachable[n] if n in reachable[m]}) for n in remaining}
            sources = [n for n in remaining
                       if not any(e.target in scc[n] and e.source in rem and e.source not in scc[n] for e in edges)]
            comp = scc[sources[0]]
            inner = {n: [e for e in edges if e.target == n and e.source in comp] for n in comp}
            nxt = min((n for n in remaining if n in comp), key=lambda n: (len(inner[n]), remaining.index(n)))
            auto_cut.extend(inner[nxt])
            members = [n for n in remaining if n in comp]
            log.append(
                "algebraic loop among {" + ", ".join(members) + "}: cut automatically at "
                + "; ".join(str(e) for e in inner[nxt])
                + f" ({nxt} steps first, with the previous-step values of these inputs)"
            )
        order.append(nxt)
        remaining.remove(nxt)
    return order, auto_cut, log


# --------------------------------------------------------------------------------------------
# validation


@dataclass
class _Var:
    name: str
    vr: int
    type: str
    causality: str
    variability: str
    unit: str | None
    description: str | None


def _read_variables(fmu: Path):
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    variables = {}
    for v in md.modelVariables:
        unit = v.unit if getattr(v, "unit", None) else (v.declaredType.unit if v.declaredType is not None and getattr(v.declaredType, "unit", None) else None)
        variables[v.name] = _Var(v.name, v.valueReference, v.type, v.causality, v.variability, unit, v.description)
    return md, variables


def _coerce(value, vtype: str):
    """Convert a parameter value to the FMI type; raise ValueError with the reason."""
    if vtype == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(float(value)):
            raise ValueError(f"expected a finite number, got {value!r}")
        return float(value)
    if vtype in ("Integer", "Enumeration"):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or float(value) != int(value):
            raise ValueError(f"expected an integer, got {value!r}")
        return int(value)
    if vtype == "Boolean":
        if isinstance(value, bool) or value in (0, 1):
            return bool(value)
        raise ValueError(f"expected a Boolean, got {value!r}")
    if vtype == "String":
        if not isinstance(value, str):
            raise ValueError(f"expected a string, got {type(value).__name__} {value!r}")
        return value
    raise ValueError(f"variables of type {vtype} cannot be set")


def _split(name: str) -> tuple[str, str]:
    inst, _, var = name.partition(".")
    return inst, var


def _validate(system: System, result_dir: Path | None):
    """Check everything before any FMU is instantiated; return per-instance info."""
    problems: list[str] = []
    s = system.settings
    names = [c.name for c in system.components]
    for n in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"instance name {n!r} is used more than once")
    if not (isinstance(s.step, (int, float)) and s.step > 0 and math.isfinite(s.step)):
        problems.append(f"settings.step = {s.step!r} must be a finite number > 0")
    if not (math.isfinite(s.start) and math.isfinite(s.stop) and s.stop > s.start):
        problems.append(f"settings.stop = {s.stop!r} must be > settings.start = {s.start!r}")
    if s.scheme not in ("gauss-seidel", "jacobi"):
        problems.append(f"settings.scheme = {s.scheme!r}; allowed: 'gauss-seidel', 'jacobi'")
    n_steps = 0
    if not problems:
        ratio = (s.stop - s.start) / s.step
        n_steps = int(round(ratio))
        if n_steps < 1 or abs(ratio - n_steps) > 1e-9 * max(1.0, ratio):
            problems.append(
                f"(stop - start) / step = {ratio!r} is not a whole number of steps; choose stop = start + n*step"
            )
    info: dict[str, tuple] = {}
    for comp in system.components:
        if not isinstance(comp.step_multiple, int) or isinstance(comp.step_multiple, bool) or comp.step_multiple < 1:
            problems.append(f"{comp.name}: step_multiple = {comp.step_multiple!r} must be an integer >= 1")
        elif n_steps and n_steps % comp.step_multiple:
            problems.append(
                f"{comp.name}: step_multiple = {comp.step_multiple} does not divide the {n_steps} steps of the run"
            )
        fmu = Path(comp.fmu)
        if not fmu.is_file():
            problems.append(f"{comp.name}: FMU file {fmu} does not exist")
            continue
        try:
            # the SHA-256 before and after reading: the metadata pairs this GUID with this hash
            sha = _sha256(fmu)
            md, variables = _read_variables(fmu)
            if _sha256(fmu) != sha:
                problems.append(f"{comp.name}: {fmu} changed while it was read (being rebuilt?); run again")
                continue
        except Exception as exc:  # a broken file is bad input, reported with the others
            problems.append(f"{comp.name}: cannot read {fmu}: {exc}")
            continue
        if md.coSimulation is None:
            problems.append(f"{comp.name}: {fmu} is not a co-simulation FMU")
            continue
        params: list[tuple[_Var, object]] = []
        for key, value in comp.parameters.items():
            var = variables.get(key)
            if var is None:
                conv = to_si(key, value)
                if conv is not None and conv[0] in variables:
                    var, value = variables[conv[0]], conv[1]
                else:
                    problems.append(f"{comp.name}: {fmu.name} has no variable {key!r}")
                    continue
            if var.causality not in ("parameter", "input") or var.variability == "constant":
                problems.append(
                    f"{comp.name}.{var.name}: causality {var.causality}/{var.variability} cannot be set as a parameter"
                )
                continue
            try:
                value = _coerce(value, var.type)
            except ValueError as exc:
                problems.append(f"{comp.name}.{var.name} ({var.type}): {exc}")
                continue
            if var.type == "String" and var.name.endswith(OUTPUT_PATH_SUFFIXES) and value and result_dir is not None:
                try:
                    value = str(safe_result_path(result_dir, value))
                except ScenarioError as exc:
                    problems.extend(f"{comp.name}.{var.name}: {p}" for p in exc.problems)
                    continue
            params.append((var, value))
        info[comp.name] = (md, variables, params, sha)

    # pythonfmu FMUs share the host's interpreter: two *different* FMUs with the same model
    # identifier (script name) would share one imported Python module and silently run the
    # same code (pythonfmu loads each script as a module of the one interpreter).
    by_identifier: dict[str, dict[str, str]] = {}
    for comp in system.components:
        if comp.name in info:
            md = info[comp.name][0]
            if (md.generationTool or "").startswith("PythonFMU"):
                by_identifier.setdefault(md.coSimulation.modelIdentifier, {})[comp.name] = info[comp.name][3]
    for ident, shas in by_identifier.items():
        if len(set(shas.values())) > 1:
            problems.append(
                f"instances {', '.join(shas)} use different pythonfmu FMUs with the same model identifier"
                f" {ident!r}; in one process they would share one Python module (rename one script)"
            )

    def lookup(qualified: str, what: str) -> _Var | None:
        inst, var = _split(qualified)
        if inst not in info:
            if inst not in names:
                problems.append(f"{what} {qualified!r}: no instance {inst!r} (instances: {', '.join(names)})")
            return None
        v = info[inst][1].get(var)
        if v is None:
            problems.append(f"{what} {qualified!r}: {inst} has no variable {var!r}")
        return v

    targets: dict[str, Connection] = {}
    for c in system.connections:
        src = lookup(f"{c.source}.{c.source_variable}", "connection source")
        dst = lookup(f"{c.target}.{c.target_variable}", "connection target")
        if src is not None and src.causality != "output":
            problems.append(f"connection {c}: source has causality {src.causality!r}, must be 'output'")
        if dst is not None and dst.causality != "input":
            problems.append(f"connection {c}: target has causality {dst.causality!r}, must be 'input'")
        if src is not None and dst is not None:
            if src.type != dst.type:
                problems.append(f"connection {c}: types differ ({src.type} -> {dst.type})")
            elif src.type not in _TYPES:
                problems.append(f"connection {c}: {src.type} variables cannot be connected (Real, Integer, Boolean)")
            elif src.unit and dst.unit and src.unit != dst.unit:
                problems.append(f"connection {c}: units differ ({src.unit} -> {dst.unit})")
        key = f"{c.target}.{c.target_variable}"
        if key in targets:
            problems.append(f"input {key} is fed by two connections: {targets[key]} and {c}")
        targets[key] = c
    conn_keys = {(c.source, c.source_variable, c.target, c.target_variable) for c in system.connections}
    for c in s.cut:
        if (c.source, c.source_variable, c.target, c.target_variable) not in conn_keys:
            problems.append(f"settings.cut {c}: not one of the system's connections")
    for name in stop_conditions(s):
        v = lookup(name, "settings.stop_when")
        if v is not None and (v.type != "Boolean" or v.causality != "output"):
            problems.append(f"settings.stop_when {name!r} must be a Boolean output (is {v.type} {v.causality})")
    if s.progress:
        v = lookup(s.progress, "settings.progress")
        if v is not None and (v.type != "Real" or v.causality != "output"):
            problems.append(f"settings.progress {s.progress!r} must be a Real output (is {v.type} {v.causality})")
    for name in s.outputs:
        v = lookup(name, "settings.outputs")
        if v is not None and v.type not in _TYPES:
            problems.append(f"settings.outputs {name!r}: {v.type} variables cannot be recorded")
    if problems:
        source = getattr(system, "source", None)
        raise ScenarioError([f"{source}: {p}" for p in problems] if source else problems)
    return info, n_steps


# --------------------------------------------------------------------------------------------
# runtime


#: Initialisation phases in which an FMU error means it rejected its parameters (bad input).
_PARAMETER_PHASES = ("setting parameters", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode")


class _StepFailure(Exception):
    def __init__(self, message: str, stage: str = "stepping"):
        super().__init__(message)
        self.message = message
        self.stage = stage


_CT = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
_GET = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean"}
_SET = {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean"}


class _Block:
    """Pre-resolved ctypes buffers for one FMI get/set call of one type."""

    __slots__ = ("names", "vr", "n", "val", "view", "fn", "call", "buf_idx")

    def __init__(self, fmu, vtype: str, names: list[str], vrs: list[int], buf_idx: list[int], setter: bool):
        self.names = names
        self.n = len(vrs)
        self.vr = (ctypes.c_uint * self.n)(*vrs)
        self.val = (_CT[vtype] * self.n)()
        self.view = np.frombuffer(self.val, dtype=np.float64 if vtype == "Real" else np.int32)
        self.call = (_SET if setter else _GET)[vtype]
        self.fn = fmu._functions[self.call]
        self.buf_idx = np.asarray(buf_idx, dtype=np.intp)


class _Instance:
    def __init__(self, comp: Component, md, variables, params, unzip_dir: Path):
        from fmpy.fmi2 import FMU2Slave

        self.name = comp.name
        self.comp = comp
        self.md = md
        self.variables = variables
        self.params = params
        self.messages: deque[str] = deque(maxlen=20)
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzip_dir),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=comp.name,
        )
        self.component = None
        self.inputs: list[_Block] = []
        self.outputs: list[_Block] = []
        self.real_out: _Block | None = None
        self.instantiated = False
        self.failed = False
        self.fatal = False

    def instantiate(self):
        _LOG_ROUTES[self.name] = self.messages
        self.fmu.instantiate(callbacks=_callbacks(), loggingOn=True)
        self.component = self.fmu.component
        self.instantiated = True

    def log_text(self) -> str:
        return " | ".join(self.messages) if self.messages else "(no FMU log messages)"

    def last_inputs(self) -> str:
        parts = []
        for b in self.inputs:
            for name, value in zip(b.names, b.view):
                parts.append(f"{name}={float(value):.10g}")
        return ", ".join(parts) if parts else "(no inputs)"


#: instance name -> message buffer of the running instance with that name
_LOG_ROUTES: dict[str, deque] = {}
_CALLBACKS = None
#: FMU objects that returned fmi2Fatal and must never be freed (kept referenced)
_LEAKED: list = []


def _callbacks():
    """One process-wide fmi2CallbackFunctions whose logger routes messages by instance name.

    fmpy's variadic-logger proxy keeps a single global pointer to the Python logger, so a
    per-instance callback would be overwritten (and, once garbage-collected, dangle); this
    one lives as long as the process.
    """
    global _CALLBACKS
    if _CALLBACKS is None:
        from fmpy.fmi1 import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        def logger(env, instance_name, status, category, message):
            name = instance_name.decode("utf-8", "replace") if instance_name else ""
            text = message.decode("utf-8", "replace") if message else ""
            route = _LOG_ROUTES.get(name)
            if route is not None:
                route.append(f"[{_STATUS.get(status, status)}] {text}")

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))
        except Exception:
            pass  # fmpy without its logging proxy: the FMU messages arrive unformatted
        _CALLBACKS = (cb, logger)
    return _CALLBACKS[0]


def _set_parameters(inst: _Instance) -> None:
    fmu = inst.fmu
    for var, value in inst.params:
        if var.type == "Real":
            fmu.setReal([var.vr], [value])
        elif var.type in ("Integer", "Enumeration"):
            fmu.setInteger([var.vr], [value])
        elif var.type == "Boolean":
            fmu.setBoolean([var.vr], [value])
        else:
            fmu.setString([var.vr], [value])


def _extracted_guid(unzip_dir: Path) -> str | None:
    """The GUID in an extracted FMU's modelDescription.xml (None if unreadable)."""
    from xml.etree import ElementTree as ET

    try:
        return ET.parse(unzip_dir / "modelDescription.xml").getroot().get("guid")
    except (OSError, ET.ParseError):
        return None


def _fmu_info(comp: Component, md, sha256: str) -> dict:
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


def _scenario_info(system: System) -> dict:
    src = getattr(system, "source", None)
    out: dict = {"name": system.name, "path": str(src) if src else None, "text": None, "sha256": None}
    if src and Path(src).is_file():
        p = Path(src)
        out["sha256"] = _sha256(p)
        if p.suffix.lower() in (".toml", ".json", ".txt") and p.stat().st_size < 1_000_000:
            out["text"] = p.read_text(encoding="utf-8", errors="replace")
    return out


def _advance_bar(bar, t: float, time_fraction: float, output_fraction: float | None) -> None:
    """Progress [%]: the larger of the simulated-time fraction and the ``progress`` output
    (a run ends at the stop time or earlier, when its stop condition turns true; an FMU's
    progress output measures the latter, e.g. the noise grid left behind the aircraft)."""
    fraction = time_fraction
    if output_fraction is not None and math.isfinite(output_fraction):
        fraction = max(fraction, min(max(float(output_fraction), 0.0), 1.0))
    bar.n = round(100.0 * fraction, 1)
    bar.set_postfix_str(f"t = {t:.1f} s", refresh=False)
    bar.refresh()


def _progress_bar(progress: bool | None):
    """A tqdm bar in percent of the run (see _advance_bar), or None."""
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=100.0, unit="%", unit_scale=False, desc="run", file=sys.stderr,
                bar_format="{desc}: {n:5.1f} % |{bar}| [{elapsed}<{remaining}] {postfix}")


def simulate(
    system: System,
    result_dir: Path | None = None,
    progress: bool | None = None,
    *,
    step_callback: Callable[[int, float], None] | None = None,
) -> RunResult:
    """Run ``system`` in lock-step; write the result folder if ``result_dir`` is given.

    Parameters
    ----------
    system : components, connections, settings (orchestrator.system).
    result_dir : folder for timeseries.csv, timeseries.npz, metadata.json (created).
    progress : tqdm progress bar on stderr; None: only when stderr is a terminal.
    step_callback : called as ``step_callback(n, t_n)`` after each completed step n (t_n [s]
        is the new time); an exception it raises ends the run (KeyboardInterrupt ->
        "interrupted", anything else -> "failed").

    Raises ScenarioError (every problem) if the system is invalid; run failures do not raise,
    they are reported in the returned RunResult (status "failed"/"interrupted").
    """
    wall0 = _time.perf_counter()
    if result_dir is not None:
        result_dir = Path(result_dir).resolve()
    info, n_steps = _validate(system, result_dir)
    lock = None
    if result_dir is not None:
        # before any FMU is loaded: a folder that cannot be written is bad input, found now
        result_dir = prepare_result_dir(result_dir)
        lock = ResultDirLock(result_dir).acquire()
    try:
        with StopRequests() as stop_requests:
            result = _run(system, result_dir, info, n_steps, progress, step_callback, stop_requests, wall0)
            if result_dir is not None:
                _write_or_fall_back(result, result_dir, system)
    finally:
        if lock is not None:
            lock.release()
    return result


def _run(system: System, result_dir: Path | None, info: dict, n_steps: int, progress: bool | None,
         step_callback: Callable[[int, float], None] | None, stop_requests: StopRequests,
         wall0: float) -> RunResult:
    """Load, initialise and step the FMUs of a validated ``system``; the RunResult (not written)."""
    from fmpy import extract

    s = system.settings
    h = float(s.step)
    t0 = float(s.start)
    names = [c.name for c in system.components]
    log: list[str] = []

    if s.scheme == "gauss-seidel":
        order, auto_cut, order_log = gauss_seidel_order(names, system.connections, s.cut)
        log.extend(order_log)
        if s.cut:
            log.append("cut at declared connections: " + "; ".join(str(c) for c in s.cut))
        log.append("Gauss-Seidel order: " + " -> ".join(order))
    else:
        order, auto_cut = list(names), []
        log.append("Jacobi: all FMUs step from the outputs at t_n")
    for line in log:
        _logger.info(line)

    # recorded signals: every connected output, then requested outputs (no duplicates)
    recorded: list[str] = []
    for c in system.connections:
        q = f"{c.source}.{c.source_variable}"
        if q not in recorded:
            recorded.append(q)
    for q in s.outputs:
        if q not in recorded:
            recorded.append(q)
    for name in stop_conditions(s) + ((s.progress,) if s.progress else ()):
        if name not in recorded:
            recorded.append(name)
    index = {q: i for i, q in enumerate(recorded)}
    n_sig = len(recorded)

    tmp_root = Path(tempfile.mkdtemp(prefix="enoise-run-"))
    instances: dict[str, _Instance] = {}
    buf = np.zeros(n_sig)
    # the record grows by doubling (a run may stop early on stop_when), capped at n_steps + 1
    rows = np.zeros((min(n_steps + 1, 4096), n_sig))
    times = t0 + h * np.arange(n_steps + 1)
    n_done = -1  # index of the last recorded row
    status: str = "done"
    message = ""
    failed_stage = "stepping"
    bar = None
    loop_time = None
    terminate_problems: list[str] = []
    try:
        try:
            for comp in system.components:
                if stop_requests.requested:
                    raise KeyboardInterrupt
                md, variables, params, _ = info[comp.name]
                unzip = extract(str(comp.fmu), unzipdir=tmp_root / comp.name)
                guid = _extracted_guid(Path(unzip))
                if guid != md.guid:
                    raise _StepFailure(f"{comp.name}: {comp.fmu} was replaced after validation (GUID {md.guid},"
                                       f" now {guid}); run again", stage="instantiation")
                instances[comp.name] = _Instance(comp, md, variables, params, Path(unzip))

            # pre-resolve blocks
            for name, inst in instances.items():
                for vtype in _TYPES:
                    out_names = [q for q in recorded if _split(q)[0] == name and inst.variables[_split(q)[1]].type == vtype]
                    if out_names:
                        blk = _Block(inst.fmu, vtype, [_split(q)[1] for q in out_names],
                                     [inst.variables[_split(q)[1]].vr for q in out_names],
                                     [index[q] for q in out_names], setter=False)
                        inst.outputs.append(blk)
                        if vtype == "Real":
                            inst.real_out = blk
                    conns = [c for c in system.connections if c.target == name
                             and inst.variables[c.target_variable].type == vtype]
                    if conns:
                        inst.inputs.append(_Block(inst.fmu, vtype, [c.target_variable for c in conns],
                                                  [inst.variables[c.target_variable].vr for c in conns],
                                                  [index[f"{c.source}.{c.source_variable}"] for c in conns], setter=True))


            def publish(inst: _Instance):
                for b in inst.outputs:
                    buf[b.buf_idx] = b.view

            def get_outputs(inst: _Instance, t: float, now: bool = True):
                for b in inst.outputs:
                    st = b.fn(inst.component, b.vr, b.n, b.val)
                    if st > 1:
                        inst.failed, inst.fatal = True, st == 4
                        raise _StepFailure(
                            f"{inst.name}: {b.call} of outputs returned {_STATUS.get(st, st)} at t = {t:.10g} s; last inputs: {inst.last_inputs()};"
                            f" FMU log: {inst.log_text()}"
                        )
                    if now:
                        buf[b.buf_idx] = b.view
                ro = inst.real_out
                if ro is not None:
                    if not np.isfinite(ro.view).all():
                        bad = [f"{nm}={float(v)!r}" for nm, v in zip(ro.names, ro.view) if not math.isfinite(v)]
                        inst.failed = True
                        raise _StepFailure(
                            f"{inst.name}: non-finite output {', '.join(bad)} at t = {t:.10g} s"
                            f" (status fmi2OK); last inputs: {inst.last_inputs()}; FMU log: {inst.log_text()}"
                        )

            def set_inputs(inst: _Instance, t: float):
                for b in inst.inputs:
                    b.view[:] = buf[b.buf_idx]
                    st = b.fn(inst.component, b.vr, b.n, b.val)
                    if st > 1:
                        inst.failed, inst.fatal = True, st == 4
                        raise _StepFailure(
                            f"{inst.name}: setting inputs returned {_STATUS.get(st, st)} at t = {t:.10g} s;"
                            f" inputs: {inst.last_inputs()}; FMU log: {inst.log_text()}"
                        )

            def do_step(inst: _Instance, t: float, step: float):
                try:
                    st = inst._do(inst.component, t, step, 1)
                except Exception as exc:  # ctypes-level failure of the FMU call
                    inst.failed = True
                    raise _StepFailure(
                        f"{inst.name}: fmi2DoStep raised {type(exc).__name__}: {exc} at t = {t:.10g} s;"
                        f" last inputs: {inst.last_inputs()}; FMU log: {inst.log_text()}"
                    ) from None
                if st > 1:
                    inst.failed, inst.fatal = True, st == 4
                    raise _StepFailure(
                        f"{inst.name}: fmi2DoStep returned {_STATUS.get(st, st)} at t = {t:.10g} s"
                        f" (step {step:g} s); last inputs: {inst.last_inputs()}; FMU log: {inst.log_text()}"
                    )

            # Initialisation. Gauss-Seidel initialises the FMUs in dependency order and, before
            # each one leaves initialisation mode, sets its inputs from the post-initialisation
            # outputs of the FMUs upstream of it (FMI 2.0 section 4.2.4 allows the fmi2Set and
            # fmi2Get functions in initialisation mode), so that e.g. the engine starts at the aircraft's real flight
            # condition and throttle, not at its default inputs. Jacobi does what Ecos does:
            # every FMU enters initialisation mode, then as many rounds as there are FMUs of
            # reading every output (computed in initialisation mode, initial="calculated")
            # and setting every connected input, then every FMU leaves it. Both schemes then
            # copy every post-initialisation output into the connected inputs before the first step.
            gauss_seidel = s.scheme == "gauss-seidel"
            initialised: set[str] = set()
            phase = "instantiate"
            current = None
            try:
                for name in (order if gauss_seidel else names):
                    if stop_requests.requested:
                        raise KeyboardInterrupt
                    current = instances[name]
                    phase = "fmi2Instantiate"
                    current.instantiate()
                    phase = "fmi2SetupExperiment"
                    current.fmu.setupExperiment(startTime=t0, stopTime=float(s.stop))
                    phase = "setting parameters"
                    _set_parameters(current)
                    phase = "fmi2EnterInitializationMode"
                    current.fmu.enterInitializationMode()
                    if gauss_seidel:
                        phase = "setting inputs from upstream FMUs in initialisation mode"
                        for c in system.connections:
                            if c.target != name or c.source not in initialised:
                                continue
                            var = current.variables[c.target_variable]
                            value = buf[index[f"{c.source}.{c.source_variable}"]]
                            if var.type == "Real":
                                current.fmu.setReal([var.vr], [float(value)])
                            elif var.type == "Integer":
                                current.fmu.setInteger([var.vr], [int(value)])
                            elif var.type == "Boolean":
                                current.fmu.setBoolean([var.vr], [bool(value)])
                    if not gauss_seidel:
                        continue  # Jacobi: all FMUs leave initialisation mode together (below)
                    phase = "fmi2ExitInitializationMode"
                    current.fmu.exitInitializationMode()
                    phase = "reading post-initialisation outputs"
                    get_outputs(current, t0)
                    initialised.add(name)
                if not gauss_seidel:
                    for _ in names:
                        for name in names:
                            current = instances[name]
                            phase = "reading outputs in initialisation mode"
                            get_outputs(current, t0)
                        for name in names:
                            current = instances[name]
                            phase = "setting inputs in initialisation mode"
                            set_inputs(current, t0)
                    for name in names:
                        current = instances[name]
                        phase = "fmi2ExitInitializationMode"
                        current.fmu.exitInitializationMode()
            except (_StepFailure, KeyboardInterrupt):
                raise
            except Exception as exc:
                current.failed = True
                current.fatal = getattr(exc, "status", None) == 4
                raise _StepFailure(
                    f"{current.name}: {phase} failed at t = {t0:g} s: {exc}; FMU log: {current.log_text()}",
                    stage="initialisation" if phase in _PARAMETER_PHASES else "instantiation",
                ) from None

            for inst in instances.values():
                inst._do = inst.fmu._functions["fmi2DoStep"]
            for name in names:
                get_outputs(instances[name], t0)
            # post-initialisation outputs into the connected inputs (both schemes, as Ecos)
            for name in names:
                set_inputs(instances[name], t0)
            rows[0] = buf
            n_done = 0
            stops = stop_conditions(s)
            stop_idx = [index[name] for name in stops]
            progress_idx = index[s.progress] if s.progress else None

            def stopped() -> str | None:
                """The first stop condition that is true now, or None."""
                for name, i in zip(stops, stop_idx):
                    if buf[i] != 0:
                        return name
                return None

            if stop_requests.requested:
                raise KeyboardInterrupt
            if stopped():
                message = f"stopped at t = {t0:g} s: {stopped()} was true after initialisation"
            else:
                seq = [instances[n] for n in order]
                multiples = [(inst, inst.comp.step_multiple) for inst in seq]
                slow = [(inst, m) for inst, m in multiples if m > 1]
                jacobi = s.scheme == "jacobi"
                bar = _progress_bar(progress)
                bar_every = max(1, n_steps // 200)
                loop0 = _time.perf_counter()
                for n in range(n_steps):
                    if stop_requests.requested:
                        raise KeyboardInterrupt
                    t = t0 + n * h
                    t_next = t0 + (n + 1) * h
                    if jacobi:
                        active = [(inst, m) for inst, m in multiples if n % m == 0]
                        for inst, m in active:
                            set_inputs(inst, t)
                        for inst, m in active:
                            do_step(inst, t, m * h)
                        for inst, m in active:
                            get_outputs(inst, t + m * h, m == 1)
                    else:
                        for inst, m in multiples:
                            if n % m == 0:
                                set_inputs(inst, t)
                                do_step(inst, t, m * h)
                                get_outputs(inst, t + m * h, m == 1)
                    # a slower FMU's outputs belong to t_n + m h: publish them when that point is reached
                    for inst, m in slow:
                        if (n + 1) % m == 0:
                            publish(inst)
                    if n + 1 == rows.shape[0]:
                        grown = np.zeros((min(n_steps + 1, 2 * rows.shape[0]), n_sig))
                        grown[: rows.shape[0]] = rows
                        rows = grown
                    rows[n + 1] = buf
                    n_done = n + 1
                    if step_callback is not None:
                        step_callback(n + 1, t_next)
                    if bar is not None and (n + 1) % bar_every == 0:
                        _advance_bar(bar, t_next, (t_next - t0) / (float(s.stop) - t0),
                                     None if progress_idx is None else buf[progress_idx])
                    name = stopped() if stop_idx else None
                    if name:
                        message = f"stopped at t = {t_next:.10g} s: {name} became true"
                        break
                else:
                    message = f"reached the stop time {float(s.stop):g} s"
                loop_time = _time.perf_counter() - loop0
        except _StepFailure as exc:
            status, message, failed_stage = "failed", exc.message, exc.stage
        except KeyboardInterrupt:
            status = "interrupted"
            t_last = times[n_done] if n_done >= 0 else t0
            by = stop_requests.reason or "Ctrl-C (SIGINT)"
            where = f"after t = {t_last:.10g} s" if n_done >= 0 else "before the first step (during loading or initialisation)"
            message = f"interrupted by {by} {where}"
        except Exception as exc:  # an injected callback or fmpy raised: the run failed, keep results
            status = "failed"
            t_last = times[n_done] if n_done >= 0 else t0
            message = f"run failed after t = {t_last:.10g} s: {type(exc).__name__}: {exc}"
        finally:
            if bar is not None:
                bar.close()
            for inst in instances.values():
                if inst.instantiated and not inst.failed:
                    try:
                        inst.fmu.terminate()
                    except Exception as exc:  # the run fails (below); keep ending the others
                        st = getattr(exc, "status", None)
                        inst.failed, inst.fatal = True, st == 4 or st is None
                        terminate_problems.append(
                            f"{inst.name}: fmi2Terminate returned {_STATUS.get(st, st or 'an error')}"
                            f" ({exc}); its files written at terminate may be missing; FMU log: {inst.log_text()}")
                if inst.instantiated and inst.fatal:
                    # FMI 2.0 (fmi2Fatal): no further call to the FMU is allowed; pythonfmu 0.7
                    # also corrupts the heap if an instance that raised is freed (crash at the
                    # next garbage collection), so the instance is left allocated.
                    _LEAKED.append(inst.fmu)
                    log.append(f"{inst.name}: returned fmi2Fatal; instance not terminated or freed")
                elif inst.instantiated:
                    try:
                        inst.fmu.freeInstance()
                    except Exception as exc:  # report, keep freeing the others
                        log.append(f"{inst.name}: fmi2FreeInstance failed: {exc}")
    finally:
        # pythonfmu prepends each instance's resources folder to sys.path; drop those entries
        sys.path[:] = [p for p in sys.path if not str(p).startswith(str(tmp_root))]
        shutil.rmtree(tmp_root, ignore_errors=True)

    if terminate_problems:
        log.extend(terminate_problems)
        if status == "done":
            status, failed_stage = "failed", "terminate"
            message = f"{message}; then " + "; ".join(terminate_problems)
        else:
            message = f"{message}; also " + "; ".join(terminate_problems)
    if message:
        log.append(message)
    n_rows = n_done + 1
    values = {q: rows[:n_rows, i].copy() for i, q in enumerate(recorded)}
    time_out = times[:n_rows].copy()
    wall = _time.perf_counter() - wall0

    import enoise

    units = {}
    for q in recorded:
        inst, var = _split(q)
        v = info[inst][1][var]
        units[q] = {"unit": v.unit or "", "type": v.type, "description": v.description or ""}
    metadata = {
        "status": status,
        "message": message,
        "failed_stage": failed_stage if status == "failed" else None,
        "scenario": _scenario_info(system),
        "package": {"name": "enoise", "version": enoise.__version__},
        "python": sys.version.split()[0],
        "pid": os.getpid(),
        "fmus": {c.name: _fmu_info(c, info[c.name][0], info[c.name][3]) for c in system.components},
        "connections": [str(c) for c in system.connections],
        "scheme": s.scheme,
        "start": t0,
        "stop": float(s.stop),
        "step": h,
        "order": order,
        "cut": [str(c) for c in s.cut],
        "automatic_cut": [str(c) for c in auto_cut],
        "stop_when": s.stop_when,
        "progress": s.progress,
        "steps_completed": max(n_done, 0),
        "end_time": float(time_out[-1]) if n_rows else None,
        "wall_time_s": wall,
        "loop_time_s": loop_time,
        "log": log,
        "variables": units,
    }
    return RunResult(time_out, values, status, message, result_dir, log, wall, metadata)


def _write_or_fall_back(result: RunResult, result_dir: Path, system: System) -> None:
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
    for comp in system.components:  # files the FMUs wrote into the result folder at terminate
        for key, value in comp.parameters.items():
            if isinstance(value, str) and key.endswith(OUTPUT_PATH_SUFFIXES) and value:
                src = Path(value) if Path(value).is_absolute() else result_dir / value
                try:
                    if src.is_file() and result_dir in src.resolve().parents:
                        dst = fallback / src.resolve().relative_to(result_dir)
                        dst.parent.mkdir(parents=True, exist_ok=True)
                        shutil.copy2(src, dst)
                except OSError:
                    pass  # that file stays where the FMU wrote it (if anywhere)
    try:
        write_results(result, fallback)
    except OSError as exc:
        result.message += f"; writing the fallback folder failed as well ({type(exc).__name__}: {exc})"
        result.metadata["message"] = result.message
        result.result_dir = None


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


# --------------------------------------------------------------------------------------------
# many cases, one worker process each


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

    pythonfmu FMUs must not be loaded and freed repeatedly in one process (crashes at the
    second instantiation and heap corruption at exit reported upstream,
    github.com/NTNU-IHB/PythonFMU/issues/213 and /228), so every case gets a new interpreter. ``workers`` cases run at a time.
    A worker that crashes or times out (``timeout`` [s] per case) gives a RunResult with
    status "failed" naming the exit code; a ScenarioError in a case gives a "failed" result
    listing its problems. Results are returned in the order of ``systems``.

    Ctrl-C, SIGTERM or SIGHUP to this process stop the sweep: each running worker is sent
    SIGTERM, ends its case as "interrupted" and writes it; the cases not started are
    "interrupted" too. A worker also gets SIGTERM when this process dies (Linux).

    ``progress``: a bar on stderr counting the finished cases and, at the end, the cases not
    done named (:class:`orchestrator.distributed.CaseProgress`; None: on a terminal).
    """
    if cluster is not None:
        from .distributed import run_cases_dask

        return run_cases_dask(systems, result_dirs, cluster=cluster, workers=workers, timeout=timeout,
                              progress=progress)
    from .distributed import CaseProgress

    systems = list(systems)
    dirs = list(result_dirs) if result_dirs is not None else [None] * len(systems)
    if len(dirs) != len(systems):
        raise ValueError(f"{len(systems)} systems but {len(dirs)} result folders")
    ctx = multiprocessing.get_context("spawn")
    results: list[RunResult | None] = [None] * len(systems)
    pending = list(range(len(systems)))
    running: list[tuple[int, object, object, float]] = []

    def failed(i: int, msg: str) -> RunResult:
        return RunResult(np.zeros(0), {}, "failed", msg, Path(dirs[i]) if dirs[i] else None,
                         [msg], 0.0, {"status": "failed", "message": msg})

    def finish(i: int, proc, parent) -> None:
        msg = None
        try:
            if parent.poll():
                kind, payload = parent.recv()
                if kind == "ok":
                    results[i] = payload
                elif kind == "scenario":
                    results[i] = failed(i, "invalid case: " + "; ".join(payload))
                else:
                    results[i] = failed(i, f"case {i} raised in its worker: {payload}")
        except (EOFError, OSError):
            pass  # the worker died before it sent a result: reported just below
        proc.join(timeout=30)
        if results[i] is None and stopping:
            results[i] = interrupted(i, "stopped while its worker started")
        elif results[i] is None:
            msg = f"case {i}: worker process exited with code {proc.exitcode} without a result"
            results[i] = failed(i, msg)
        parent.close()

    def interrupted(i: int, why: str = "not run") -> RunResult:
        msg = f"case {i}: {why} (interrupted)"
        return RunResult(np.zeros(0), {}, "interrupted", msg, Path(dirs[i]) if dirs[i] else None,
                         [msg], 0.0, {"status": "interrupted", "message": msg})

    stopping = False
    bar = CaseProgress(CaseProgress.names_of(dirs), progress)
    old_handlers = {}
    if threading.current_thread() is threading.main_thread():
        for sig in STOP_SIGNALS:
            if sig != signal.SIGINT:
                old_handlers[sig] = signal.signal(sig, raise_terminated)
    try:
        while pending or running:
            while pending and len(running) < max(1, workers):
                i = pending.pop(0)
                parent, child = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_worker, args=(child, systems[i], dirs[i]), daemon=True)
                proc.start()
                child.close()
                running.append((i, proc, parent, _time.monotonic()))
            still = []
            for i, proc, parent, started in running:
                # a finished worker has sent its result (or died): the pipe is readable
                if parent.poll(0.05) or not proc.is_alive():
                    finish(i, proc, parent)
                    bar.update(i, results[i])
                elif timeout is not None and _time.monotonic() - started > timeout:
                    proc.kill()
                    proc.join()
                    results[i] = failed(i, f"case {i}: timed out after {timeout:g} s")
                    parent.close()
                    bar.update(i, results[i])
                else:
                    still.append((i, proc, parent, started))
            running = still
    except KeyboardInterrupt:
        # Ctrl-C on a terminal reaches the workers too, SIGTERM/SIGHUP to this process do not:
        # every running worker is sent SIGTERM (to its run the same stop request), stops as
        # "interrupted" and writes its results; collect those, mark the cases not started.
        stopping = True
        for i in pending:
            results[i] = interrupted(i)
        pending = []
        for i, proc, parent, _ in running:
            if proc.is_alive():
                proc.terminate()
        deadline = _time.monotonic() + 30
        for i, proc, parent, _ in running:
            if parent.poll(max(0.0, deadline - _time.monotonic())) or not proc.is_alive():
                finish(i, proc, parent)
            else:
                proc.kill()
                proc.join()
                results[i] = interrupted(i, "its worker did not stop within 30 s and was killed")
        running = []
    finally:
        for sig, old in old_handlers.items():
            signal.signal(sig, old)
        for i, proc, parent, _ in running:
            proc.kill()
            proc.join()
        bar.close(results)
    return [r for r in results]  # type: ignore[misc]
