"""TrackReplay FMU: a recorded or measured flight track played back in place of F16Flight.

Thin pythonfmu wrapper of :class:`enoise.track.Track` (the CSV columns, interpolation and
checks are documented there): the track is read and validated in exit_initialization_mode
(every problem logged and raised -> fmi2Fatal, the status pythonfmu 0.7 gives an exception,
made safe by enoise_fmi.guard); do_step publishes the track's state at the end of the step.
The outputs carry F16Flight's names and units, so the engine and noise FMUs
run on the track unchanged.  ``finished`` turns true at the track's last sample.  No physics
here.
"""

import math

from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave
from enoise_fmi import interfaces
from enoise_fmi.interfaces import track_replay as interface

from enoise.errors import EnoiseError, ScenarioError
from enoise.track import RunwayFrame, read_track


class TrackReplay(Fmi2Slave):
    """A flight track from a CSV file, with F16Flight's outputs."""

    author = "E-NoiSE"
    description = ("Plays back a recorded or measured flight track (runway frame or WGS84) "
                   "with the F16Flight outputs: position, velocity, attitude, airspeeds, "
                   "ambient state, throttle / thrust demand, phase")

    units = interfaces.units(interface.variables())

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.track = None
        interfaces.register(self, interface.variables())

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
        for name in interface.OUTPUTS:
            if name in out:
                setattr(self, name, float(out[name]))
        self.thrust_applied = float(self.thrust)
        self.phase = int(out["phase"])
        self.on_ground = bool(out["on_ground"])
        self.final_segment = bool(out["final_segment"])
        self.finished = bool(out["finished"])
        self.timed_out = False
