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

from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave
from enoise_fmi import interfaces
from enoise_fmi.interfaces import f100_engine as interface

from enoise.engine.engine import F100Engine as _Engine
from enoise.engine.noise_states import noise_outputs
from enoise.errors import EnoiseError


class F100Engine(Fmi2Slave):
    """F100-PW-220 afterburning turbofan: thrust, fuel flow, spool speeds and the jet."""

    author = "E-NoiSE"
    #: Longest communication step [s] (the transient is integrated in sub-steps).
    max_step = 10.0
    #: outputs are computed in initialisation mode when read (from the current inputs)
    init_preview = True
    description = ("F100-PW-220 twin-spool mixed-flow afterburning turbofan, 0-D cycle with "
                   "F-16 installation: installed/uninstalled thrust and fully expanded jet")
    units = interfaces.units(interface.variables())

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        interfaces.register(self, interface.variables())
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
        for name in interface.OUTPUTS:
            if name == "throttle_out":
                self.throttle_out = out.throttle
            elif name not in interface.NOISE_OUTPUTS:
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
