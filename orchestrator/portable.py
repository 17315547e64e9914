"""What an exported SSP needs so that a master that knows nothing of our annotation gets our run.

A run of ours ends at the stop time or when a Boolean output (``settings.stop_when``, e.g.
``flight.finished``) turns true. SSP 1.0 has no element for the second, so another master
(Ecos, fmpy) runs to the ``ssd:DefaultExperiment`` stop time. :func:`stop_time_for_export`
finds the time at which our master would stop, by running the part of the system the stop
condition depends on (its instances and every instance upstream of them through the
connections; e.g. flight and engine for ``flight.finished``, the noise FMU too for
``noise.footprint_complete``) in a worker process with the scenario's own scheme (e.g.
Gauss-Seidel with the noise FMU at step multiple 2), so the package's DefaultExperiment can
carry it. A master that steps every FMU at one step in Jacobi fashion (Ecos, fmpy) ends at
that time too, but follows a slightly different trajectory: its own stop condition may turn
true a step away and its levels differ by the scheme and the noise step (figures in the
README's section on other tools).

A master may also start differently from ours: fmpy 0.3's ``simulate_ssp`` initialises every
FMU on its inputs' start values, without exchanging anything, and then feeds 0.0 into every
input at the first step. :func:`initial_inputs` gives the values our master copies into the
inputs after initialisation; written as the inputs' start values of the FMUs in the package
(:func:`orchestrator.ssp.write_ssp`, ``input_starts``), they make such a master initialise
and take its first step as ours does (see :mod:`enoise_fmi.guard`,
``zero_first_inputs_are_unset``).
"""

from __future__ import annotations

import dataclasses

from enoise.errors import CouplingError

from .system import System, stop_conditions

__all__ = ["stop_condition_closure", "stop_time_for_export", "initial_inputs"]


def stop_condition_closure(system: System) -> list[str]:
    """Names of the instances the stop condition depends on (upstream closure), in system order."""
    needed = {name.partition(".")[0] for name in stop_conditions(system.settings)}
    changed = True
    while changed:
        changed = False
        for c in system.connections:
            if c.target in needed and c.source not in needed:
                needed.add(c.source)
                changed = True
    return [c.name for c in system.components if c.name in needed]


def stop_time_for_export(system: System, timeout: float = 1800.0) -> float | None:
    """The time [s] at which our master stops ``system`` on its stop condition, or None when
    the system has no stop condition or the condition stays false up to the stop time.

    Runs the upstream closure of the condition (:func:`stop_condition_closure`) with our
    master in a worker process (output-file parameters cleared, nothing written). Raises
    :class:`CouplingError` if that run fails.
    """
    from .master import OUTPUT_PATH_SUFFIXES, run_cases

    if not stop_conditions(system.settings):
        return None
    keep = set(stop_condition_closure(system))
    components = [_without_output_files(c, OUTPUT_PATH_SUFFIXES) for c in system.components
                  if c.name in keep]
    connections = tuple(c for c in system.connections if c.source in keep and c.target in keep)
    cut = tuple(c for c in system.settings.cut if c.source in keep and c.target in keep)
    outputs = tuple(o for o in system.settings.outputs if o.partition(".")[0] in keep)
    progress = system.settings.progress
    if progress and progress.partition(".")[0] not in keep:
        progress = None
    sub = dataclasses.replace(system, components=tuple(components), connections=connections,
                              settings=dataclasses.replace(system.settings, cut=cut, outputs=outputs,
                                                           progress=progress))
    result = run_cases([sub], [None], timeout=timeout)[0]
    if result.status != "done":
        raise CouplingError(f"the run that finds the stop time ({', '.join(sorted(keep))}) "
                            f"failed: {result.message}")
    if "became true" not in result.message and "was true" not in result.message:
        return None
    return float(result.time[-1])


def _without_output_files(component, suffixes):
    params = {k: ("" if k.endswith(suffixes) and isinstance(v, str) else v)
              for k, v in component.parameters.items()}
    return dataclasses.replace(component, parameters=params)


def initial_inputs(system: System, timeout: float = 1800.0) -> dict[str, dict[str, object]]:
    """instance -> input -> the value our master sets into that (connected) input after
    initialisation, before the first step [the input's unit], for the instances whose FMU
    takes its start values from its model description (:mod:`enoise_fmi.guard`; the others
    could not carry them): the source output's value at the start time of a run of the
    whole system with the scenario's scheme (one communication step of the slowest FMU, in a
    worker process, output-file parameters cleared, nothing written). Integer and Boolean
    inputs get int and bool values.

    Raises :class:`CouplingError` if that run fails.
    """
    from fmpy import read_model_description

    from enoise_fmi.guard import ZERO_INPUTS_PARAMETER

    from .master import OUTPUT_PATH_SUFFIXES, run_cases

    types = {}
    for c in system.components:
        md = read_model_description(str(c.fmu), validate=False)
        types[c.name] = {v.name: v.type for v in md.modelVariables}
    if not any(ZERO_INPUTS_PARAMETER in t and c.target == name
               for name, t in types.items() for c in system.connections):
        return {}
    s = system.settings
    longest = max((c.step_multiple for c in system.components), default=1)
    sub = dataclasses.replace(
        system, components=tuple(_without_output_files(c, OUTPUT_PATH_SUFFIXES) for c in system.components),
        settings=dataclasses.replace(s, stop=s.start + longest * s.step, stop_when=None, progress=None))
    result = run_cases([sub], [None], timeout=timeout)[0]
    if result.status != "done":
        raise CouplingError(f"the run that finds the initial inputs failed: {result.message}")
    out: dict[str, dict[str, object]] = {}
    for con in system.connections:
        if ZERO_INPUTS_PARAMETER not in types[con.target]:
            continue
        value = float(result.values[f"{con.source}.{con.source_variable}"][0])
        kind = types[con.target].get(con.target_variable)
        if kind == "Integer":
            value = int(round(value))
        elif kind == "Boolean":
            value = value != 0.0
        out.setdefault(con.target, {})[con.target_variable] = value
    return out
