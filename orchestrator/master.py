"""Lock-step co-simulation master for FMI 2.0 co-simulation FMUs, on fmpy.

Algorithm: fixed communication step h, time t_n = start + n h (never
accumulated):

1. validate the whole system first, on the FMUs' model descriptions and before any FMU is
   loaded (:mod:`orchestrator.validation`, the same checks a scenario and an SSP package get:
   parameters against their type, min/max and allowed values, connections, cut edges, stop
   condition, progress and recorded names; here also the settings, step multiples and output
   files); every problem is reported at once in a :class:`~enoise.errors.ScenarioError`;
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

Failures: an FMU call returning fmi2Discard, fmi2Error or fmi2Fatal (the pythonfmu 0.7 FMUs
built here return fmi2Discard from a refused step and fmi2Fatal from an exception, never
fmi2Error), or a non-finite Real output, stops the run with a message naming the instance,
the time, the status and the FMU's last inputs; an FMU failing at fmi2Terminate fails a run that was done. SIGINT (any number of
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

Layers, as FMPy keeps its raw ``fmi2*`` calls apart from its simulation loop: this module holds
:func:`simulate` (validate, lock the result folder, run, write) and its validation;
:mod:`orchestrator.fmu_instance` every fmpy call and status; :mod:`orchestrator.stepping` the
schedule, initialisation and stepping loop; :mod:`orchestrator.recorder` the record, the
metadata and the files; :mod:`orchestrator.cases` the worker processes of :func:`run_cases`.
"""

from __future__ import annotations

import logging
import math
import sys
import time as _time
from collections.abc import Callable
from pathlib import Path

from enoise.errors import ScenarioError

from . import validation
from .cases import run_cases
from .fmu_instance import LEAKED as _LEAKED
from .fmu_instance import LOG_ROUTES as _LOG_ROUTES
from .fmu_instance import Instance as _Instance
from .fmu_instance import StepFailure, end_instances, extracted_guid
from .fmu_instance import callbacks as _callbacks
from .recorder import Recorder, RunResult, recorded_names, run_metadata, write_or_fall_back, write_results
from .resultdir import OUTPUT_PATH_SUFFIXES, ResultDirLock, prepare_result_dir, safe_result_path
from .signals import StopRequests, temporary_folder
from .stepping import gauss_seidel_order, initialise, schedule, step_loop
from .system import System

_logger = logging.getLogger("orchestrator.master")

__all__ = ["RunResult", "simulate", "run_cases", "safe_result_path", "gauss_seidel_order", "OUTPUT_PATH_SUFFIXES",
           "write_results"]


# --------------------------------------------------------------------------------------------
# validation: orchestrator.validation, plus what only a run needs


def _settings_problems(system: System) -> tuple[list[str], int]:
    """Problems of the settings' numbers and step multiples, and the number of steps."""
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
                f"(stop - start) / step = {ratio!r} is not a whole number of steps; choose stop = start + n*step")
    for comp in system.components:
        m = comp.step_multiple
        if not isinstance(m, int) or isinstance(m, bool) or m < 1:
            problems.append(f"{comp.name}: step_multiple = {m!r} must be an integer >= 1")
        elif n_steps and n_steps % m:
            problems.append(f"{comp.name}: step_multiple = {m} does not divide the {n_steps} steps of the run")
    return problems, n_steps


def _parameter_values(comp, model: validation.ModelInfo, result_dir: Path | None,
                      problems: list[str]) -> list[tuple]:
    """(variable, value) pairs to set, values in the variable's type; output files (String
    parameters ending in OUTPUT_PATH_SUFFIXES) placed in ``result_dir`` (safe_result_path).
    Values the validation refused are left out (their problems are already listed)."""
    params = []
    for key, value in comp.parameters.items():
        var, value, _ = validation.resolve_parameter(model, key, value)
        if var is None or validation.type_problem(var.type, value) is not None:
            continue
        value = float(value) if var.type == "Real" else value
        if var.type == "String" and var.name.endswith(OUTPUT_PATH_SUFFIXES) and value and result_dir is not None:
            try:
                value = str(safe_result_path(result_dir, value))
            except ScenarioError as exc:
                problems.extend(f"{comp.name}.{var.name}: {p}" for p in exc.problems)
                continue
        params.append((var, value))
    return params


def _validate(system: System, result_dir: Path | None):
    """Check everything before any FMU is loaded (orchestrator.validation on the model
    descriptions, and the settings); return ({instance: (ModelInfo, parameters)}, n_steps)
    or raise ScenarioError with every problem, each prefixed by the system's source file."""
    problems, n_steps = _settings_problems(system)
    models: dict[str, validation.ModelInfo] = {}
    for comp in system.components:
        try:
            models[comp.name] = validation.read_model(comp.fmu)
        except validation.ModelReadError as exc:
            problems.append(f"{comp.name}: {exc}")
    problems += validation.system_problems(system, models)
    plan = {name: (model, _parameter_values(system.component(name), model, result_dir, problems))
            for name, model in models.items()}
    if problems:
        source = getattr(system, "source", None)
        raise ScenarioError([f"{source}: {p}" for p in problems] if source else problems)
    return plan, n_steps


# --------------------------------------------------------------------------------------------
# a run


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
    plan, n_steps = _validate(system, result_dir)
    lock = None
    if result_dir is not None:
        # before any FMU is loaded: a folder that cannot be written is bad input, found now
        result_dir = prepare_result_dir(result_dir)
        lock = ResultDirLock(result_dir).acquire()
    try:
        with StopRequests() as stop_requests:
            result = _run(system, result_dir, plan, n_steps, progress, step_callback, stop_requests, wall0)
            if result_dir is not None:
                write_or_fall_back(result, result_dir, system)
    finally:
        if lock is not None:
            lock.release()
    return result


def _load(system: System, plan: dict, tmp_root: Path, instances: dict, stop_requests) -> None:
    """Extract each FMU into ``tmp_root`` and create its fmpy instance object (into
    ``instances``); an FMU whose GUID is not the validated one was replaced meanwhile."""
    from fmpy import extract

    for comp in system.components:
        if stop_requests.requested:
            raise KeyboardInterrupt
        model, params = plan[comp.name]
        unzip = extract(str(comp.fmu), unzipdir=tmp_root / comp.name)
        guid = extracted_guid(Path(unzip))
        if guid != model.md.guid:
            raise StepFailure(f"{comp.name}: {comp.fmu} was replaced after validation (GUID {model.md.guid},"
                              f" now {guid}); run again", stage="instantiation")
        instances[comp.name] = _Instance(comp, model.md, model.variables, params, Path(unzip))


def _interrupted(stop_requests, rec: Recorder, t0: float) -> str:
    by = stop_requests.reason or "Ctrl-C (SIGINT)"
    where = (f"after t = {rec.last_time(t0):.10g} s" if rec.n_done >= 0
             else "before the first step (during loading or initialisation)")
    return f"interrupted by {by} {where}"


def _run(system: System, result_dir: Path | None, plan: dict, n_steps: int, progress: bool | None,
         step_callback: Callable[[int, float], None] | None, stop_requests: StopRequests,
         wall0: float) -> RunResult:
    """Load, initialise and step the FMUs of a validated ``system``; the RunResult (not written)."""
    s = system.settings
    t0 = float(s.start)
    order, auto_cut, log = schedule(system)
    for line in log:
        _logger.info(line)
    rec = Recorder(recorded_names(system), t0, float(s.step), n_steps)
    run = {"status": "done", "message": "", "failed_stage": "stepping", "loop_time": None}
    instances: dict[str, _Instance] = {}
    terminate_problems: list[str] = []
    with temporary_folder("enoise-run-") as tmp_root:
        try:
            try:
                _load(system, plan, tmp_root, instances, stop_requests)
                for inst in instances.values():
                    inst.resolve(rec.names, rec.index, system.connections)
                initialise(instances, order, system, rec, stop_requests)
                run["message"], run["loop_time"] = step_loop(instances, order, system, rec, n_steps,
                                                             stop_requests, progress, step_callback)
            except StepFailure as exc:
                run.update(status="failed", message=exc.message, failed_stage=exc.stage)
            except KeyboardInterrupt:
                run.update(status="interrupted", message=_interrupted(stop_requests, rec, t0))
            except Exception as exc:  # an injected callback or fmpy raised: the run failed, keep results
                run.update(status="failed",
                           message=f"run failed after t = {rec.last_time(t0):.10g} s: {type(exc).__name__}: {exc}")
            finally:
                terminate_problems = end_instances(instances.values(), log)
        finally:
            # pythonfmu prepends each instance's resources folder to sys.path; drop those entries
            sys.path[:] = [p for p in sys.path if not str(p).startswith(str(tmp_root))]
    if terminate_problems:
        log.extend(terminate_problems)
        if run["status"] == "done":
            run.update(status="failed", failed_stage="terminate",
                       message=f"{run['message']}; then " + "; ".join(terminate_problems))
        else:
            run["message"] = f"{run['message']}; also " + "; ".join(terminate_problems)
    if run["message"]:
        log.append(run["message"])
    wall = _time.perf_counter() - wall0
    run.update(order=order, auto_cut=auto_cut, log=log, wall_time=wall)
    metadata = run_metadata(system, {n: m for n, (m, _) in plan.items()}, rec, run)
    time_out, values = rec.arrays()
    return RunResult(time_out, values, run["status"], run["message"], result_dir, log, wall, metadata)
