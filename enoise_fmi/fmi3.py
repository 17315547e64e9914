"""FMI 3.0 co-simulation facade (PyPI ``pythonfmu3``) over an FMI 2.0 slave class of ``fmus/``.

``enoise build --fmi 3`` bundles, for each FMU, the FMI 2.0 script under the module name
``_fmi2_<Name>`` and a small generated script whose class derives from :class:`Fmi3Adapter`
and names that class in ``inner_class``. The facade

- registers a ``time`` variable (causality ``independent``, which FMI 3.0 requires) and one
  FMI 3.0 variable per FMI 2.0 variable: Real -> Float64, Integer -> Int32, Boolean, String,
  with the same name, causality, variability, initial and description (value references
  follow in the same order, after ``time``);
- passes every get and set through the FMI 2.0 instance's own ``get_*``/``set_*``
  (:class:`enoise_fmi.guard.GuardedSlave`: call-sequence checks, initial outputs computed in
  initialisation mode) and every FMI call to the same method of the FMI 2.0 instance;
- answers a refused or failed doStep with fmi3Discard, as the FMI 2.0 build does (pythonfmu3
  could give fmi3Error, but both builds then give the same statuses for the same calls);
- forwards the FMI 2.0 instance's log messages (already ``%``-escaped) to the FMI 3.0 logger.

So both builds compute with the same code and give the same results. pythonfmu3 0.3 writes
no units for variables registered like this; ``orchestrator.build.build_fmu3`` adds units,
display units, declared types, min/max and the DefaultExperiment to the model description
afterwards, from the same tables as the FMI 2.0 build. The FMI 2.0 instance takes its start
values from this FMI 3.0 model description (:mod:`enoise_fmi.guard` reads both layouts).
"""

from __future__ import annotations

from pythonfmu3 import Fmi3Slave
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult
from pythonfmu3.variables import Boolean, Float64, Int32, String
from pythonfmu import variables as fmi2_variables

__all__ = ["Fmi3Adapter"]

_TYPES = {fmi2_variables.Real: (Float64, "real"), fmi2_variables.Integer: (Int32, "integer"),
          fmi2_variables.Boolean: (Boolean, "boolean"), fmi2_variables.String: (String, "string")}


class Fmi3Adapter(Fmi3Slave):
    """FMI 3.0 facade of the FMI 2.0 slave class ``inner_class`` (module docstring)."""

    inner_class = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._inner = self.inner_class(**kwargs)
        for attr in ("author", "description", "license", "version", "copyright"):
            value = getattr(self.inner_class, attr, None)
            if isinstance(value, str):
                setattr(self, attr, value)
        self.time = 0.0
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous,
                                       description="simulation time"))
        for var in self._inner.vars.values():
            kind, suffix = _TYPES[type(var)]
            vr = var.value_reference
            get = getattr(self._inner, f"get_{suffix}")
            set_ = getattr(self._inner, f"set_{suffix}")
            initial = None if var.initial is None else Fmi3Initial[var.initial.name]
            if var.causality.name == "output":
                initial = Fmi3Initial.calculated  # computed at initialisation, as in the FMI 2.0 build
            self.register_variable(kind(
                var.name, causality=Fmi3Causality[var.causality.name],
                variability=Fmi3Variability[var.variability.name], initial=initial,
                description=var.description,
                getter=lambda get=get, vr=vr: get([vr])[0],
                setter=lambda value, set_=set_, vr=vr: set_([vr], [value])), nested=False)
        self._forward_log()

    def _forward_log(self) -> None:
        queue = self._inner.log_queue
        for message in list(queue):
            super().log(message.msg, Fmi3Status(int(message.status)), message.category)  # already escaped
        queue.clear()

    def setup_experiment(self, start_time):
        try:
            self._inner.setup_experiment(start_time)
        finally:
            self._forward_log()

    def enter_initialization_mode(self):
        try:
            self._inner.enter_initialization_mode()
        finally:
            self._forward_log()

    def exit_initialization_mode(self):
        try:
            self._inner.exit_initialization_mode()
        finally:
            self._forward_log()

    def do_step(self, current_time, step_size):
        try:
            ok = self._inner.do_step(current_time, step_size)
        finally:
            self._forward_log()
        self.time = current_time + step_size if ok else current_time
        return Fmi3StepResult(status=Fmi3Status.ok if ok else Fmi3Status.discard)

    def terminate(self):
        try:
            self._inner.terminate()
        finally:
            self._forward_log()

    def get_float64(self, vrs):
        try:
            return super().get_float64(vrs)
        finally:
            self._forward_log()

    def set_float64(self, vrs, values):
        try:
            super().set_float64(vrs, values)
        finally:
            self._forward_log()
