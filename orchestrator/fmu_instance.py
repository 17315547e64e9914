"""The master's FMU instance layer: every fmpy call on an FMI 2.0 co-simulation instance and
the handling of the status it returns.

:class:`Instance` wraps one ``fmpy.fmi2.FMU2Slave``: instantiation with the process-wide
logger (:func:`callbacks`), parameters, the pre-resolved ctypes buffers of its connected
inputs and recorded outputs (:class:`Block`: one fmi2SetReal / fmi2GetReal call per step for
all its Reals), doStep, terminate and free. A call that returns fmi2Discard, fmi2Error or
fmi2Fatal, or a Real output that is not finite, raises :class:`StepFailure` with a message
naming the instance, the call, the time, the status, the instance's last inputs and its log.

pythonfmu 0.7 FMUs (the ones this project builds) answer a Python exception with fmi2Fatal
and a ``do_step`` returning False with fmi2Discard; they cannot return fmi2Error. Other FMUs
may return any status, and each is named as returned. After fmi2Fatal no further call to the
instance is made (FMI 2.0 section 2.1.3); it is not freed either (:func:`end_instances`).
"""

from __future__ import annotations

import ctypes
import math
from collections import deque
from pathlib import Path

import numpy as np

from .system import Component

__all__ = ["Instance", "Block", "StepFailure", "callbacks", "end_instances", "extracted_guid",
           "STATUS", "LOG_ROUTES", "LEAKED"]

#: fmi2Status values by number (FMI 2.0 section 2.1.3).
STATUS = {0: "fmi2OK", 1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal", 5: "fmi2Pending"}
_FATAL = 4

_CT = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
_GET = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean"}
_SET = {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean"}

#: instance name -> message buffer of the running instance with that name
LOG_ROUTES: dict[str, deque] = {}
_CALLBACKS = None
#: FMU objects that returned fmi2Fatal and must never be freed (kept referenced)
LEAKED: list = []


class StepFailure(Exception):
    """An FMU call failed; ``message`` says which, ``stage`` where the run was
    ("instantiation", "initialisation", "stepping")."""

    def __init__(self, message: str, stage: str = "stepping"):
        super().__init__(message)
        self.message = message
        self.stage = stage


def callbacks():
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
            route = LOG_ROUTES.get(name)
            if route is not None:
                route.append(f"[{STATUS.get(status, status)}] {text}")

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


class Block:
    """Pre-resolved ctypes buffers for one FMI get/set call of one type: ``names`` and value
    references of the variables, ``view`` their values as a numpy array, ``buf_idx`` their
    places in the master's signal buffer."""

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


class Instance:
    """One FMU instance of a run: ``comp`` its component, ``md`` and ``variables`` its model
    description (orchestrator.validation.ModelInfo), ``params`` the (variable, value) pairs
    to set; ``inputs`` / ``outputs`` the Blocks (:meth:`resolve`); ``failed`` after a failed
    call, ``fatal`` after fmi2Fatal (no further call allowed)."""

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
        self.inputs: list[Block] = []
        self.outputs: list[Block] = []
        self.real_out: Block | None = None
        self.instantiated = False
        self.failed = False
        self.fatal = False
        self._do = None

    # ---------------------------------------------------------------- set-up

    def instantiate(self):
        LOG_ROUTES[self.name] = self.messages
        self.fmu.instantiate(callbacks=callbacks(), loggingOn=True)
        self.component = self.fmu.component
        self.instantiated = True

    def set_parameters(self) -> None:
        """Set every parameter by the type of its variable."""
        for var, value in self.params:
            self.set_value(var, value)

    def set_value(self, var, value) -> None:
        """Set one variable with fmpy by its type (Real, Integer/Enumeration, Boolean, String)."""
        if var.type == "Real":
            self.fmu.setReal([var.vr], [float(value)])
        elif var.type in ("Integer", "Enumeration"):
            self.fmu.setInteger([var.vr], [int(value)])
        elif var.type == "Boolean":
            self.fmu.setBoolean([var.vr], [bool(value)])
        else:
            self.fmu.setString([var.vr], [value])

    def resolve(self, recorded: list[str], index: dict[str, int], connections) -> None:
        """Blocks for the recorded outputs of this instance and its connected inputs, one per
        type; ``index`` gives each "instance.variable" its place in the signal buffer."""
        for vtype in _CT:
            out_names = [q.partition(".")[2] for q in recorded
                         if q.partition(".")[0] == self.name and self.variables[q.partition(".")[2]].type == vtype]
            if out_names:
                blk = Block(self.fmu, vtype, out_names, [self.variables[v].vr for v in out_names],
                            [index[f"{self.name}.{v}"] for v in out_names], setter=False)
                self.outputs.append(blk)
                if vtype == "Real":
                    self.real_out = blk
            conns = [c for c in connections if c.target == self.name
                     and self.variables[c.target_variable].type == vtype]
            if conns:
                self.inputs.append(Block(self.fmu, vtype, [c.target_variable for c in conns],
                                         [self.variables[c.target_variable].vr for c in conns],
                                         [index[f"{c.source}.{c.source_variable}"] for c in conns], setter=True))

    # ---------------------------------------------------------------- stepping

    def get_outputs(self, buf: np.ndarray, t: float, now: bool = True) -> None:
        """Read the recorded outputs (into ``buf`` when ``now``, else kept in the blocks until
        :meth:`publish`); a failed call or a non-finite Real output raises StepFailure."""
        for b in self.outputs:
            st = b.fn(self.component, b.vr, b.n, b.val)
            if st > 1:
                self.failed, self.fatal = True, st == _FATAL
                raise StepFailure(
                    f"{self.name}: {b.call} of outputs returned {STATUS.get(st, st)} at t = {t:.10g} s;"
                    f" last inputs: {self.last_inputs()}; FMU log: {self.log_text()}")
            if now:
                buf[b.buf_idx] = b.view
        ro = self.real_out
        if ro is not None and not np.isfinite(ro.view).all():
            bad = [f"{nm}={float(v)!r}" for nm, v in zip(ro.names, ro.view) if not math.isfinite(v)]
            self.failed = True
            raise StepFailure(
                f"{self.name}: non-finite output {', '.join(bad)} at t = {t:.10g} s"
                f" (status fmi2OK); last inputs: {self.last_inputs()}; FMU log: {self.log_text()}")

    def publish(self, buf: np.ndarray) -> None:
        """Copy the outputs last read into ``buf`` (a slower FMU's, at its communication point)."""
        for b in self.outputs:
            buf[b.buf_idx] = b.view

    def set_inputs(self, buf: np.ndarray, t: float) -> None:
        """Set the connected inputs from ``buf``; a failed call raises StepFailure."""
        for b in self.inputs:
            b.view[:] = buf[b.buf_idx]
            st = b.fn(self.component, b.vr, b.n, b.val)
            if st > 1:
                self.failed, self.fatal = True, st == _FATAL
                raise StepFailure(
                    f"{self.name}: setting inputs returned {STATUS.get(st, st)} at t = {t:.10g} s;"
                    f" inputs: {self.last_inputs()}; FMU log: {self.log_text()}")

    def do_step(self, t: float, step: float) -> None:
        """fmi2DoStep(t, step); any status above fmi2Warning raises StepFailure."""
        if self._do is None:
            self._do = self.fmu._functions["fmi2DoStep"]
        try:
            st = self._do(self.component, t, step, 1)
        except Exception as exc:  # ctypes-level failure of the FMU call
            self.failed = True
            raise StepFailure(
                f"{self.name}: fmi2DoStep raised {type(exc).__name__}: {exc} at t = {t:.10g} s;"
                f" last inputs: {self.last_inputs()}; FMU log: {self.log_text()}") from None
        if st > 1:
            self.failed, self.fatal = True, st == _FATAL
            raise StepFailure(
                f"{self.name}: fmi2DoStep returned {STATUS.get(st, st)} at t = {t:.10g} s"
                f" (step {step:g} s); last inputs: {self.last_inputs()}; FMU log: {self.log_text()}")

    # ---------------------------------------------------------------- reporting

    def log_text(self) -> str:
        return " | ".join(self.messages) if self.messages else "(no FMU log messages)"

    def last_inputs(self) -> str:
        parts = []
        for b in self.inputs:
            for name, value in zip(b.names, b.view):
                parts.append(f"{name}={float(value):.10g}")
        return ", ".join(parts) if parts else "(no inputs)"


def end_instances(instances, log: list[str]) -> list[str]:
    """Terminate every instance that has not failed, then free each one; the problems of
    fmi2Terminate are returned (they fail a run that was done), other events go to ``log``.

    An instance that returned fmi2Fatal is neither terminated nor freed: FMI 2.0 allows no
    further call, and pythonfmu 0.7 corrupts the heap when an instance that raised is freed
    (a crash at the next garbage collection), so it stays allocated (kept in LEAKED).
    """
    problems = []
    for inst in instances:
        if inst.instantiated and not inst.failed:
            try:
                inst.fmu.terminate()
            except Exception as exc:  # the run fails (caller); keep ending the others
                st = getattr(exc, "status", None)
                inst.failed, inst.fatal = True, st == _FATAL or st is None
                problems.append(
                    f"{inst.name}: fmi2Terminate returned {STATUS.get(st, st or 'an error')}"
                    f" ({exc}); its files written at terminate may be missing; FMU log: {inst.log_text()}")
        if inst.instantiated and inst.fatal:
            LEAKED.append(inst.fmu)
            log.append(f"{inst.name}: returned fmi2Fatal; instance not terminated or freed")
        elif inst.instantiated:
            try:
                inst.fmu.freeInstance()
            except Exception as exc:  # report, keep freeing the others
                log.append(f"{inst.name}: fmi2FreeInstance failed: {exc}")
    return problems


def extracted_guid(unzip_dir: Path) -> str | None:
    """The GUID in an extracted FMU's modelDescription.xml (None if unreadable)."""
    from xml.etree import ElementTree as ET

    try:
        return ET.parse(unzip_dir / "modelDescription.xml").getroot().get("guid")
    except (OSError, ET.ParseError):
        return None
