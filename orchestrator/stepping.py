"""The master's schedule, initialisation and stepping loop (the algorithm of
:mod:`orchestrator.master`'s docstring, points 3 to 6).

- :func:`gauss_seidel_order`: dependency order of the instances, cutting algebraic loops;
- :func:`initialise`: every instance through instantiate, setupExperiment, parameters and
  initialisation mode, Gauss-Seidel in dependency order (inputs from the instances upstream
  set in initialisation mode) or Jacobi (rounds of exchange in initialisation mode, as Ecos
  does);
- :func:`step_loop`: set inputs -> doStep -> get outputs -> record for n = 0 .. n_steps - 1 at
  t_n = t0 + n h, Gauss-Seidel or Jacobi, multi-rate by step multiples, until the stop time or
  a stop condition.

Every FMU call goes through :class:`orchestrator.fmu_instance.Instance`; a failure raises
:class:`~orchestrator.fmu_instance.StepFailure`, a stop request KeyboardInterrupt.
"""

from __future__ import annotations

import math
import sys
import time as _time
from collections.abc import Callable, Sequence

from .fmu_instance import Instance, StepFailure
from .recorder import Recorder
from .system import Connection, System, stop_conditions

__all__ = ["gauss_seidel_order", "schedule", "initialise", "step_loop", "PARAMETER_PHASES"]

#: Initialisation phases in which an FMU error means it rejected its parameters (bad input).
PARAMETER_PHASES = ("setting parameters", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode")


def _strongly_connected(names: list[str], edges: list[Connection]) -> dict[str, frozenset]:
    """The strongly connected component of each of ``names`` in the graph of ``edges``."""
    nodes = set(names)

    def reach(start: str) -> set[str]:
        seen, stack = set(), [start]
        while stack:
            u = stack.pop()
            for e in edges:
                if e.source == u and e.target in nodes and e.target not in seen:
                    seen.add(e.target)
                    stack.append(e.target)
        return seen

    reachable = {n: reach(n) for n in names}
    return {n: frozenset({n} | {m for m in reachable[n] if n in reachable[m]}) for n in names}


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
    while remaining:
        rem = set(remaining)
        free = [n for n in remaining if not any(e.target == n and e.source in rem for e in edges)]
        if free:
            nxt = free[0]
        else:
            scc = _strongly_connected(remaining, [e for e in edges if e.source in rem])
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


def schedule(system: System) -> tuple[list[str], list[Connection], list[str]]:
    """(order, automatic cuts, log lines) of the system's scheme: Gauss-Seidel in dependency
    order, or Jacobi in declaration order."""
    s = system.settings
    names = [c.name for c in system.components]
    if s.scheme != "gauss-seidel":
        return names, [], ["Jacobi: all FMUs step from the outputs at t_n"]
    order, auto_cut, log = gauss_seidel_order(names, system.connections, s.cut)
    if s.cut:
        log.append("cut at declared connections: " + "; ".join(str(c) for c in s.cut))
    log.append("Gauss-Seidel order: " + " -> ".join(order))
    return order, auto_cut, log


# --------------------------------------------------------------------------- initialisation


class _Phase:
    """The instance and the FMI call the initialisation is at (for the failure message)."""

    def __init__(self) -> None:
        self.inst: Instance | None = None
        self.name = "instantiate"

    def at(self, inst: Instance, name: str) -> Instance:
        self.inst, self.name = inst, name
        return inst


def _enter(inst: Instance, system: System, phase: _Phase) -> None:
    """fmi2Instantiate, fmi2SetupExperiment, the parameters, fmi2EnterInitializationMode."""
    phase.at(inst, "fmi2Instantiate")
    inst.instantiate()
    phase.at(inst, "fmi2SetupExperiment")
    inst.fmu.setupExperiment(startTime=float(system.settings.start), stopTime=float(system.settings.stop))
    phase.at(inst, "setting parameters")
    inst.set_parameters()
    phase.at(inst, "fmi2EnterInitializationMode")
    inst.fmu.enterInitializationMode()


def _initialise_gauss_seidel(instances: dict[str, Instance], order: list[str], system: System,
                             rec: Recorder, stop_requests, phase: _Phase) -> None:
    """In dependency order: enter initialisation mode, set the inputs fed by the instances
    already initialised from their post-initialisation outputs (FMI 2.0 section 4.2.4 allows
    fmi2Set/fmi2Get in initialisation mode), exit it and read the outputs. So e.g. the engine
    starts at the aircraft's real flight condition and throttle, not at its default inputs."""
    t0 = float(system.settings.start)
    initialised: set[str] = set()
    for name in order:
        if stop_requests.requested:
            raise KeyboardInterrupt
        inst = instances[name]
        _enter(inst, system, phase)
        phase.at(inst, "setting inputs from upstream FMUs in initialisation mode")
        for c in system.connections:
            if c.target == name and c.source in initialised:
                inst.set_value(inst.variables[c.target_variable], rec.buf[rec.index[f"{c.source}.{c.source_variable}"]])
        phase.at(inst, "fmi2ExitInitializationMode")
        inst.fmu.exitInitializationMode()
        phase.at(inst, "reading post-initialisation outputs")
        inst.get_outputs(rec.buf, t0)
        initialised.add(name)


def _initialise_jacobi(instances: dict[str, Instance], system: System, rec: Recorder,
                       stop_requests, phase: _Phase) -> None:
    """As Ecos does: every instance enters initialisation mode, then as many rounds as there
    are instances of reading every output (computed in initialisation mode,
    initial="calculated") and setting every connected input, then every instance leaves it."""
    t0 = float(system.settings.start)
    for inst in instances.values():
        if stop_requests.requested:
            raise KeyboardInterrupt
        _enter(inst, system, phase)
    for _ in instances:
        for inst in instances.values():
            phase.at(inst, "reading outputs in initialisation mode").get_outputs(rec.buf, t0)
        for inst in instances.values():
            phase.at(inst, "setting inputs in initialisation mode").set_inputs(rec.buf, t0)
    for inst in instances.values():
        phase.at(inst, "fmi2ExitInitializationMode").fmu.exitInitializationMode()


def initialise(instances: dict[str, Instance], order: list[str], system: System, rec: Recorder,
               stop_requests) -> None:
    """Initialise every instance (Gauss-Seidel or Jacobi, module docstring); then, in both
    schemes, read every output and copy the post-initialisation outputs into the connected
    inputs (as Ecos does), and record row 0. A failing call raises StepFailure naming the
    instance and the call; a failure while parameters are set or initialisation mode is
    entered or left is the stage "initialisation" (the FMU rejected its parameters)."""
    t0 = float(system.settings.start)
    phase = _Phase()
    try:
        if system.settings.scheme == "gauss-seidel":
            _initialise_gauss_seidel(instances, order, system, rec, stop_requests, phase)
        else:
            _initialise_jacobi(instances, system, rec, stop_requests, phase)
    except (StepFailure, KeyboardInterrupt):
        raise
    except Exception as exc:
        inst = phase.inst
        inst.failed = True
        inst.fatal = getattr(exc, "status", None) == 4
        raise StepFailure(
            f"{inst.name}: {phase.name} failed at t = {t0:g} s: {exc}; FMU log: {inst.log_text()}",
            stage="initialisation" if phase.name in PARAMETER_PHASES else "instantiation",
        ) from None
    for inst in instances.values():
        inst.get_outputs(rec.buf, t0)
    for inst in instances.values():
        inst.set_inputs(rec.buf, t0)
    rec.record(0)


# --------------------------------------------------------------------------- stepping


def _progress_bar(progress: bool | None):
    """A tqdm bar in percent of the run (see _advance_bar), or None."""
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=100.0, unit="%", unit_scale=False, desc="run", file=sys.stderr,
                bar_format="{desc}: {n:5.1f} % |{bar}| [{elapsed}<{remaining}] {postfix}")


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


def _step(seq: list[tuple[Instance, int]], jacobi: bool, buf, n: int, t: float, h: float) -> None:
    """One communication step n: the instances due (n a multiple of their step multiple m)
    step from t over m h. Jacobi sets every due instance's inputs first, then steps them all,
    then reads them all; Gauss-Seidel does set -> step -> get one instance after the other.
    Outputs of an instance with m > 1 are kept until its communication point (publish)."""
    if jacobi:
        active = [(inst, m) for inst, m in seq if n % m == 0]
        for inst, m in active:
            inst.set_inputs(buf, t)
        for inst, m in active:
            inst.do_step(t, m * h)
        for inst, m in active:
            inst.get_outputs(buf, t + m * h, m == 1)
    else:
        for inst, m in seq:
            if n % m == 0:
                inst.set_inputs(buf, t)
                inst.do_step(t, m * h)
                inst.get_outputs(buf, t + m * h, m == 1)
    for inst, m in seq:
        if m > 1 and (n + 1) % m == 0:
            inst.publish(buf)


def _first_stop(stops: tuple[str, ...], rec: Recorder) -> str | None:
    """The first stop condition that is true in the buffer now, or None."""
    for name in stops:
        if rec.buf[rec.index[name]] != 0:
            return name
    return None


def step_loop(instances: dict[str, Instance], order: list[str], system: System, rec: Recorder,
              n_steps: int, stop_requests, progress: bool | None,
              step_callback: Callable[[int, float], None] | None) -> tuple[str, float | None]:
    """Step from row 0 (after :func:`initialise`) to the stop time or a stop condition;
    returns (message, wall time of the loop [s], None if no step was taken)."""
    s = system.settings
    t0, h, stop = float(s.start), float(s.step), float(s.stop)
    stops = stop_conditions(s)
    if stop_requests.requested:
        raise KeyboardInterrupt
    if _first_stop(stops, rec):
        return f"stopped at t = {t0:g} s: {_first_stop(stops, rec)} was true after initialisation", None
    progress_idx = rec.index[s.progress] if s.progress else None
    seq = [(instances[n], instances[n].comp.step_multiple) for n in order]
    jacobi = s.scheme == "jacobi"
    bar = _progress_bar(progress)
    bar_every = max(1, n_steps // 200)
    loop0 = _time.perf_counter()
    message = f"reached the stop time {stop:g} s"
    try:
        for n in range(n_steps):
            if stop_requests.requested:
                raise KeyboardInterrupt
            t_next = t0 + (n + 1) * h
            _step(seq, jacobi, rec.buf, n, t0 + n * h, h)
            rec.record(n + 1)
            if step_callback is not None:
                step_callback(n + 1, t_next)
            if bar is not None and (n + 1) % bar_every == 0:
                _advance_bar(bar, t_next, (t_next - t0) / (stop - t0),
                             None if progress_idx is None else rec.buf[progress_idx])
            name = _first_stop(stops, rec) if stops else None
            if name:
                message = f"stopped at t = {t_next:.10g} s: {name} became true"
                break
    finally:
        if bar is not None:
            bar.close()
    return message, _time.perf_counter() - loop0
