"""F100Engine FMU: F100-PW-220 0-D cycle.

Thin wrapper of :class:`enoise.engine.engine.F100Engine`.  Parameters ``mode`` ("throttle":
the throttle input drives the engine; "thrust": the engine finds the throttle whose installed
thrust equals ``thrust_demand``) and ``transient`` (spool and actuator dynamics on/off).
Inputs are read at the end of the communication step (Gauss-Seidel order flight -> engine);
outputs after do_step(t, h) are the engine state at t + h.  Bad inputs (throttle outside
0..1, negative Mach, altitude outside 0..15 km (-1..0 m is taken as 0 m), NaN) are logged and
refused with fmi2Discard (enoise_fmi.guard; pythonfmu 0.7 cannot answer fmi2Error); a
point that does not converge is logged with its residual, sets
``converged`` false and returns Discard.  Soft-limit notes of the engine model (e.g. the LPT
on its map's low-PR continuation near ground idle) are logged as warnings when they appear.
No physics here.
"""

import re

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Real, String
from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave

from enoise.engine.engine import F100Engine as _Engine
from enoise.engine.noise_states import noise_outputs
from enoise.errors import EnoiseError

_INPUTS = {
    "throttle": ("1", 0.77, "throttle (power lever) 0..1: 0 idle, 0.77 military, 1 max afterburner"),
    "thrust_demand": ("N", 50000.0, "installed thrust to match when mode = thrust"),
    "Mach": ("1", 0.0, "flight Mach number, 0..1.2"),
    "h": ("m", 0.0, "altitude, 0..15000 m (range check; the cycle uses p_amb and T_amb)"),
    "p_amb": ("Pa", 101325.0, "ambient static pressure"),
    "T_amb": ("K", 288.15, "ambient static temperature"),
}
_OUTPUTS = {
    "thrust": ("N", "installed net thrust (what the airframe gets)"),
    "thrust_uninstalled": ("N", "uninstalled net thrust (test-stand definition); with transient on, "
                           "the steady value at the demanded throttle"),
    "fuel_flow": ("kg/s", "total fuel flow (gas generator + afterburner)"),
    "N1": ("%", "fan (LP) spool speed, % of design"),
    "N2": ("%", "core (HP) spool speed, % of design"),
    "T4": ("K", "combustor exit (turbine inlet) total temperature"),
    "afterburner": ("1", "afterburner lit fraction 0..1"),
    "jet_velocity": ("m/s", "fully expanded jet velocity"),
    "jet_T_total": ("K", "jet total temperature"),
    "jet_T_static": ("K", "fully expanded jet static temperature"),
    "jet_Mach": ("1", "fully expanded jet Mach number"),
    "jet_area": ("m2", "fully expanded jet area"),
    "jet_density": ("kg/m3", "fully expanded jet density"),
    "jet_mass_flow": ("kg/s", "jet mass flow"),
    "nozzle_exit_area": ("m2", "nozzle exit area A9"),
    "nozzle_throat_area": ("m2", "nozzle throat area A8"),
    "nozzle_exit_pressure": ("Pa", "nozzle exit static pressure"),
    "nozzle_pressure_ratio": ("1", "nozzle total-to-ambient pressure ratio"),
    "fan_mass_flow": ("kg/s", "fan airflow W2 (noise sources)"),
    "fan_corrected_flow": ("kg/s", "fan corrected airflow W2 sqrt(Tt2/288.15 K)/(Pt2/101325 Pa)"),
    "fan_stage_temperature_rise": ("K", "total-temperature rise of one equivalent fan stage "
                                   "(fan rise / 3 stages)"),
    "fan_tip_relative_Mach": ("1", "fan rotor tip relative (helical) Mach number"),
    "fan_tip_tangential_Mach": ("1", "fan rotor tip tangential Mach number"),
    "fan_design_tip_relative_Mach": ("1", "fan rotor tip relative Mach number at the design point"),
    "fan_shaft_speed": ("rad/s", "fan (LP) shaft speed"),
    "combustor_mass_flow": ("kg/s", "combustor inlet mass flow W3"),
    "combustor_T_in": ("K", "combustor inlet total temperature Tt3"),
    "combustor_T_out": ("K", "combustor exit total temperature T4"),
    "combustor_pressure": ("Pa", "combustor inlet total pressure Pt3"),
    "turbine_design_temperature_drop": ("K", "turbine total-temperature drop at the design point"),
    "nozzle_design_Mach": ("1", "design Mach number of the nozzle exit-to-throat area ratio A9/A8"),
    "jet_fully_expanded_Mach": ("1", "isentropic fully expanded jet Mach number from the nozzle "
                                "pressure ratio (shock-noise method)"),
    "throttle_out": ("1", "throttle in effect (the matched throttle in thrust mode)"),
    "residual": ("1", "max-norm residual of the engine match"),
}
_START = {"thrust": 56400.0, "thrust_uninstalled": 64900.0, "fuel_flow": 1.3, "N1": 100.0,
          "N2": 100.0, "T4": 1672.0, "afterburner": 0.0, "jet_velocity": 600.0,
          "jet_T_total": 800.0, "jet_T_static": 620.0, "jet_Mach": 1.2, "jet_area": 0.3,
          "jet_density": 0.57, "jet_mass_flow": 104.0, "nozzle_exit_area": 0.3,
          "nozzle_throat_area": 0.27, "nozzle_exit_pressure": 101325.0,
          "nozzle_pressure_ratio": 2.7, "throttle_out": 0.77, "residual": 0.0,
          "fan_mass_flow": 94.0, "fan_corrected_flow": 103.0, "fan_stage_temperature_rise": 45.0,
          "fan_tip_relative_Mach": 1.58, "fan_tip_tangential_Mach": 1.52,
          "fan_design_tip_relative_Mach": 1.58, "fan_shaft_speed": 1089.0,
          "combustor_mass_flow": 45.0, "combustor_T_in": 810.0, "combustor_T_out": 1672.0,
          "combustor_pressure": 2.3e6, "turbine_design_temperature_drop": 665.0,
          "nozzle_design_Mach": 1.2, "jet_fully_expanded_Mach": 1.2}
#: Outputs of the noise sources' engine states (enoise.engine.noise_states.noise_outputs).
_NOISE_OUTPUTS = ("fan_mass_flow", "fan_corrected_flow", "fan_stage_temperature_rise",
                  "fan_tip_relative_Mach", "fan_tip_tangential_Mach", "fan_design_tip_relative_Mach",
                  "fan_shaft_speed", "combustor_mass_flow", "combustor_T_in", "combustor_T_out",
                  "combustor_pressure", "turbine_design_temperature_drop", "nozzle_design_Mach",
                  "jet_fully_expanded_Mach")


def _units() -> dict:
    u = {"mode": "", "transient": "", "converged": "", "thrust_saturated": ""}
    for name, (unit, _, _) in _INPUTS.items():
        u[name] = unit
    for name, (unit, _) in _OUTPUTS.items():
        u[name] = unit
    return u


class F100Engine(Fmi2Slave):
    """F100-PW-220 afterburning turbofan: thrust, fuel flow, spool speeds and the jet."""

    author = "E-NoiSE"
    #: Longest communication step [s] (the transient is integrated in sub-steps).
    max_step = 10.0
    #: outputs are computed in initialisation mode when read (from the current inputs)
    init_preview = True
    description = ("F100-PW-220 twin-spool mixed-flow afterburning turbofan, 0-D cycle with "
                   "F-16 installation: installed/uninstalled thrust and fully expanded jet")
    units = _units()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.mode = "throttle"
        self.transient = False
        self.register_variable(String("mode", causality=Fmi2Causality.parameter,
                                      variability=Fmi2Variability.fixed,
                                      description="throttle (throttle input drives) or thrust "
                                                  "(match thrust_demand)"))
        self.register_variable(Boolean("transient", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="spool inertia and actuator dynamics on"))
        for name, (_, start, text) in _INPUTS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=text))
        for name, (_, text) in _OUTPUTS.items():
            setattr(self, name, _START[name])
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous,
                                        initial=Fmi2Initial.exact, description=text))
        self.converged = True
        self.register_variable(Boolean("converged", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact,
                                       description="the engine match converged at this step"))
        self.thrust_saturated = False
        self.register_variable(Boolean("thrust_saturated", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact,
                                       description="thrust mode: thrust_demand outside idle..max "
                                                   "(throttle held at idle or maximum)"))
        self.engine = None
        self._saturated = False
        self._notes_last = frozenset()   # soft-limit notes of the previous step (logged on change)

    # ------------------------------------------------------------------ helpers
    def _log_notes(self, t, notes):
        """Log each soft-limit note as a warning when it appears (not at every step)."""
        keys = {}
        for note in notes:
            keys[re.sub(r"\d[\d.eE+-]*", "#", note)] = note   # the note without its numbers
        for key, note in keys.items():
            if key not in self._notes_last:
                self.log(f"F100Engine at t = {t:.4f} s: {note}", Fmi2Status.warning)
        self._notes_last = frozenset(keys)

    def _fail(self, message: str):
        self.log(message, Fmi2Status.error)
        raise EnoiseError(message)

    def _conditions(self):
        return dict(mach=float(self.Mach), altitude=float(self.h), p_amb=float(self.p_amb),
                    T_amb=float(self.T_amb))

    def _compute(self, dt=None):
        """Operating point for the current inputs; dt None = steady (or transient start)."""
        c = self._conditions()
        self._saturated = False
        if self.mode == "thrust":
            out = self.engine.match_thrust(float(self.thrust_demand), **c,
                                           guess=getattr(self, "_matched_throttle", None))
            self._matched_throttle = out.throttle
            throttle = out.throttle
            self._saturated = out.saturated
        else:
            throttle = float(self.throttle)
            out = None
        if self.transient:
            if dt is None:
                return self.engine.start_transient(throttle, **c)
            return self.engine.advance(dt, throttle, **c)
        return out if out is not None else self.engine.steady(throttle, **c)

    def _publish(self, out):
        for name in _OUTPUTS:
            if name == "throttle_out":
                self.throttle_out = out.throttle
            elif name not in _NOISE_OUTPUTS:
                setattr(self, name, float(getattr(out, name)))
        try:
            states = noise_outputs(out, self.engine.design)
        except EnoiseError as exc:
            self._fail(f"F100Engine: noise-source states: {exc}")
        for name, value in states.items():
            setattr(self, name, float(value))
        self.converged = bool(out.converged)
        self.thrust_saturated = bool(self._saturated)

    # ------------------------------------------------------------------ FMI
    def exit_initialization_mode(self):
        if self.mode not in ("throttle", "thrust"):
            self._fail(f"F100Engine: parameter mode = {self.mode!r}; allowed: 'throttle', 'thrust'")
        self.engine = _Engine()
        try:
            out = self._compute()
        except EnoiseError as exc:
            self._fail(f"F100Engine: bad input at initialisation: {exc}")
        if not out.converged:
            self._fail(f"F100Engine: initial operating point did not converge: {out.message}")
        self._publish(out)
        self.log(f"F100Engine: mode {self.mode}, transient {bool(self.transient)}, "
                 f"thrust {out.thrust:.0f} N at throttle {out.throttle:.3f}", Fmi2Status.ok)

    def do_step(self, current_time, step_size):
        t = current_time + step_size
        try:
            out = self._compute(step_size)
        except EnoiseError as exc:
            self._fail(f"F100Engine at t = {t:.4f} s: {exc}")
        if out.message:
            self.log(f"F100Engine at t = {t:.4f} s: {out.message}",
                     Fmi2Status.warning if out.converged else Fmi2Status.error)
        self._log_notes(t, out.notes)
        if not out.converged:
            self.converged = False
            self.residual = float(out.residual) if out.residual == out.residual else 1.0
            self.log(f"F100Engine at t = {t:.4f} s: not converged, residual {out.residual:.3e}; "
                     f"outputs keep the last converged point", Fmi2Status.discard)
            return False
        self._publish(out)
        return True
