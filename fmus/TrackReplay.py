"""TrackReplay FMU: a recorded or measured flight track played back in place of F16Flight.

Thin pythonfmu wrapper of :class:`enoise.track.Track` (the CSV columns, interpolation and
checks are documented there): the track is read and validated in exit_initialization_mode
(every problem logged and raised -> fmi2Fatal, the status pythonfmu 0.7 gives an exception);
do_step publishes the track's state at the end of the step.  The outputs carry F16Flight's names and units, so the engine and noise FMUs
run on the track unchanged.  ``finished`` turns true at the track's last sample.  No physics
here.
"""

import math

from pythonfmu import (Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real,
                       String)
from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave

from enoise.errors import EnoiseError, ScenarioError
from enoise.track import MAX_GAP, RunwayFrame, read_track

_REAL_PARAMETERS = {
    # name: (unit, default, description)
    "h0": ("m", 0.0, "runway altitude above mean sea level (the engine's h is h0 + h)"),
    "dT_isa": ("K", 0.0, "ISA temperature offset for ambient values the track lacks"),
    "p_sl": ("Pa", 101325.0, "mean-sea-level pressure for ambient values the track lacks"),
    "wind_10m": ("m/s", 0.0, "headwind at 10 m (power law) for airspeeds the track lacks"),
    "wind_exponent": ("1", 0.14, "exponent of the power-law wind profile"),
    "max_gap": ("s", MAX_GAP, "longest accepted gap between two track samples"),
    "latitude": ("rad", 0.0, "WGS84 tracks: runway threshold latitude (scenario: latitude_deg)"),
    "longitude": ("rad", 0.0, "WGS84 tracks: runway threshold longitude (scenario: longitude_deg)"),
    "runway_heading": ("rad", 0.0, "WGS84 tracks: true heading of the take-off direction "
                                   "(scenario: runway_heading_deg)"),
}

_OUTPUTS = {
    "x": ("m", "position along the take-off direction from brake release"),
    "y": ("m", "position to the right of the take-off direction"),
    "h": ("m", "height above the runway, >= 0"),
    "altitude": ("m", "altitude above mean sea level = h0 + h, the engine's h input"),
    "vx": ("m/s", "ground velocity along x"),
    "vy": ("m/s", "ground velocity along y"),
    "vh": ("m/s", "vertical ground velocity (up)"),
    "V_t": ("m/s", "true airspeed"),
    "V_cas": ("m/s", "calibrated airspeed"),
    "Mach": ("1", "flight Mach number"),
    "phi": ("rad", "bank angle (3-2-1 Euler, body vs x north, y east, -h down)"),
    "theta": ("rad", "pitch attitude"),
    "psi": ("rad", "heading from the x axis"),
    "alpha": ("rad", "angle of attack"),
    "beta": ("rad", "sideslip angle"),
    "p": ("rad/s", "body roll rate"),
    "q": ("rad/s", "body pitch rate"),
    "r": ("rad/s", "body yaw rate"),
    "throttle": ("1", "throttle 0..1 (0.77 military, 1.0 full afterburner)"),
    "thrust_demand": ("N", "thrust demand of the track (or Stevens & Lewis steady thrust at its "
                           "throttle)"),
    "thrust_applied": ("N", "the thrust input (engine thrust), recorded only"),
    "p_amb": ("Pa", "static pressure at the aircraft"),
    "T_amb": ("K", "static temperature at the aircraft"),
    "rho_amb": ("kg/m3", "air density at the aircraft"),
    "wind": ("m/s", "headwind at the aircraft (0: the track's airspeeds are used as given)"),
    "elevator": ("rad", "elevator deflection"),
    "aileron": ("rad", "aileron deflection"),
    "rudder": ("rad", "rudder deflection"),
    "lef": ("rad", "leading-edge flap deflection"),
    "flap": ("rad", "trailing-edge flap deflection"),
    "gear": ("1", "landing-gear position, 1 down, 0 up"),
}
_BOOLEAN_OUTPUTS = {
    "on_ground": "true while the aircraft rolls on the runway",
    "finished": "true at and after the track's last sample",
    "final_segment": "the track's final_segment column (false when absent)",
    "timed_out": "always false (a track has no time limit)",
}


class TrackReplay(Fmi2Slave):
    """A flight track from a CSV file, with F16Flight's outputs."""

    author = "E-NoiSE"
    description = ("Plays back a recorded or measured flight track (runway frame or WGS84) "
                   "with the F16Flight outputs: position, velocity, attitude, airspeeds, "
                   "ambient state, throttle / thrust demand, phase")

    units = {**{k: v[0] for k, v in _REAL_PARAMETERS.items()}, "track_path": "", "thrust": "N",
             **{k: v[0] for k, v in _OUTPUTS.items()}, "phase": "1",
             **{k: "" for k in _BOOLEAN_OUTPUTS}}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.track = None
        par, fixed = Fmi2Causality.parameter, Fmi2Variability.fixed
        self.track_path = ""
        self.register_variable(String("track_path", causality=par, variability=fixed,
                                      description="CSV track file (columns: enoise.track)"))
        for name, (unit, default, text) in _REAL_PARAMETERS.items():
            setattr(self, name, default)
            self.register_variable(Real(name, causality=par, variability=fixed,
                                        description=f"{text} [{unit}]"))
        self.thrust = 0.0
        self.register_variable(Real("thrust", causality=Fmi2Causality.input,
                                    variability=Fmi2Variability.continuous,
                                    description="installed net thrust from the engine [N]; "
                                                "recorded as thrust_applied, the track is not "
                                                "changed by it"))
        out = Fmi2Causality.output
        for name, (unit, text) in _OUTPUTS.items():
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=out, variability=Fmi2Variability.continuous,
                                        initial=Fmi2Initial.exact, description=f"{text} [{unit}]"))
        self.phase = 0
        self.register_variable(Integer("phase", causality=out, variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact,
                                       description="flight segment number of the track"))
        for name, text in _BOOLEAN_OUTPUTS.items():
            setattr(self, name, False)
            self.register_variable(Boolean(name, causality=out, variability=Fmi2Variability.discrete,
                                           initial=Fmi2Initial.exact, description=text))

    def _log(self, text, status):
        self.log(str(text), status)   # the guarded base class escapes '%'

    def exit_initialization_mode(self):
        runway = RunwayFrame(math.degrees(self.latitude), math.degrees(self.longitude),
                             math.degrees(self.runway_heading), float(self.h0))
        try:
            self.track = read_track(str(self.track_path), h0=float(self.h0),
                                    dT_isa=float(self.dT_isa), p_sl=float(self.p_sl),
                                    wind_10m=float(self.wind_10m),
                                    wind_exponent=float(self.wind_exponent),
                                    max_gap=float(self.max_gap), runway=runway)
        except ScenarioError as exc:
            for problem in exc.problems:
                self._log(f"TrackReplay: {problem}", Fmi2Status.error)
            raise
        except (EnoiseError, OSError) as exc:
            self._log(f"TrackReplay: cannot read track_path = {self.track_path!r}: {exc}",
                      Fmi2Status.error)
            raise
        for note in self.track.derived:
            self._log(f"TrackReplay: {note}", Fmi2Status.ok)
        self._publish(self.track.t_start)

    def do_step(self, current_time, step_size):
        self._publish(current_time + step_size)
        return True

    def _publish(self, t):
        out = self.track.at(t)
        for name in _OUTPUTS:
            if name in out:
                setattr(self, name, float(out[name]))
        self.thrust_applied = float(self.thrust)
        self.phase = int(out["phase"])
        self.on_ground = bool(out["on_ground"])
        self.final_segment = bool(out["final_segment"])
        self.finished = bool(out["finished"])
        self.timed_out = False
