"""F16Flight FMU: the F-16 6-DOF model, autopilots and procedures (enoise.flight.simulation).

Thin pythonfmu wrapper: parameters are validated in exit_initialization_mode (every
problem logged and raised -> fmi2Fatal, the only failure status pythonfmu 0.7 gives there,
made safe by enoise_fmi.guard); do_step advances
the enoise F16Model with its own fixed internal RK4 step; the outputs are copied from
F16Model.outputs(). No physics here.
"""

from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave
from enoise_fmi import interfaces
from enoise_fmi.interfaces import f16_flight as interface

from enoise.errors import EnoiseError
from enoise.flight.simulation import F16Model, F16Parameters


class F16Flight(Fmi2Slave):
    """F-16 aircraft with autopilots and the E-NoiSE take-off / level / turn procedures."""

    author = "E-NoiSE"
    #: Longest communication step [s] (the model integrates it in dt_internal sub-steps).
    max_step = 10.0
    #: outputs are computed in initialisation mode when read (trim from the parameters)
    init_preview = True
    description = ("F-16 6-DOF flight model (NASA TP-1538 or Stevens & Lewis aerodynamics), "
                   "autopilots and the NLR E-NoiSE procedures")

    units = interfaces.units(interface.variables())

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = None
        interfaces.register(self, interface.variables())

    def exit_initialization_mode(self):
        values = {}
        for name in interface.PARAMETERS:
            v = getattr(self, name)
            values[name] = str(v) if name in interface.STRING_PARAMETERS else float(v)
        try:
            params = F16Parameters(**values)
            self.model = F16Model(params)
        except EnoiseError as exc:
            self.log(f"F16Flight initialisation failed: {exc}", Fmi2Status.error)
            raise
        self._publish()

    def do_step(self, current_time, step_size):
        thrust = float(self.thrust) if self.model.params.thrust_source == "engine" else None
        try:
            self.model.step(current_time, step_size, thrust)
        except EnoiseError as exc:
            self.log(f"F16Flight step at t = {current_time} s failed: {exc}", Fmi2Status.error)
            raise
        self._publish()
        return True

    def _publish(self):
        out = self.model.outputs()
        for name in interface.OUTPUTS:
            setattr(self, name, float(out[name]))
        self.phase = int(out["phase"])
        for name in interface.BOOLEAN_OUTPUTS:
            setattr(self, name, bool(out[name]))
