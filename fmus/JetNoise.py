"""JetNoise FMU: aircraft noise on a ground receiver grid and at 8 observers.

Thin wrapper of :class:`enoise.noise.model.NoiseModel`: parameters -> NoiseParameters at
exit_initialization_mode, inputs (F16Flight and F100Engine outputs, by their names) ->
SourceState/JetState and one emission step per do_step, observer outputs, and the result
``.npz`` written atomically at terminate.  No physics here.

Time convention: the inputs of do_step(t, h) are taken as the source state at the end of the
communication step, emission time t + h (Gauss-Seidel order flight -> engine -> noise),
with emission-time weight h.  Observer outputs after do_step are those at time t + h:
``obsN_LA`` / ``obsN_OASPL`` the level arriving then (reception time t_e + r/c; -100 dB
before the first sound arrives), ``obsN_LA_max`` / ``obsN_SEL`` of the sound received up to
then (the result file's obs_LA_max / obs_SEL also count the sound still on its way).
The parameter ``sources`` (comma-separated; default all five: jet_mixing, jet_shock, fan,
core, airframe) selects the sources summed on the same propagation (enoise.noise.sources);
jet_shock, fan and core take the engine's noise-state inputs (fan, combustor, nozzle design
Mach, fully expanded Mach), airframe the flight's ``flap`` and ``gear``; the result keeps each
source's LA_max and SEL beside the total.  An unknown source name is refused at
initialisation with the allowed names.  The parameter ``kernel`` chooses the grid kernel:
``compiled`` (default, enoise.noise.compiled) or ``reference`` (the numpy kernel); another value
is refused at initialisation naming the two.  ``receiver_sampling`` chooses which grid
receivers a step evaluates: ``adaptive`` (default, enoise.noise.sampling; bounds
``sampling_angle``, ``sampling_level`` and ``sampling_error``; communication steps merged into
one emission step within ``emission_step_angle``, NoiseModel.advance) or ``every_step`` (the
reference path).
Bad parameters are refused at initialisation (fmi2Fatal) and bad inputs at the step
(fmi2Discard, enoise_fmi.guard), each after logging the reason; soft validity limits of
the source methods are logged as warnings once per limit (the first time, with the value),
those of the propagation models (Delany-Bazley fit range, absorption accuracy class) once
at initialisation.  The flight's ``phase`` input splits LA,max and SEL per flight segment
(``phase_names``); ``receiver_lines_y`` and ``footprint_times`` (comma-separated lists) add
receiver lines and instantaneous footprints to the result; ``footprint_complete`` turns true
when, in the flight's final segment (``final_segment`` input), no sound still to come can
change the footprint above ``lowest_level`` (enoise.noise.footprint_completion), and
``progress`` is the fraction of the grid behind the aircraft.  A step whose jet velocity is not above
the flight velocity is a silent source (no jet-mixing noise; logged once as a warning,
counted in the result metadata ``silent_source_steps``), not an error.  Receivers that come
closer than the parameter ``far_field_distance`` (default 30 m) to the source are evaluated
at that distance and flagged ``near_field`` / ``obs_near_field`` in the result; at
terminate one warning names how many grid receivers and observers were flagged.
"""

import re

from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave
from enoise_fmi import interfaces
from enoise_fmi.interfaces import jet_noise as interface

from enoise.errors import EnoiseError
from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid
from enoise.noise.sources import (ENGINE_SOURCES, AirframeState, EngineNoiseState, FanGeometry,
                                  parse_sources)


def _numbers(name: str, text: str) -> tuple[float, ...]:
    """Comma- (or space-) separated numbers of a String parameter."""
    items = [v for v in re.split(r"[,\s]+", str(text).strip()) if v]
    try:
        return tuple(float(v) for v in items)
    except ValueError:
        raise EnoiseError(f"{name} = {text!r}: expected comma-separated numbers") from None


class JetNoise(Fmi2Slave):
    """Jet mixing noise (Stone / SAE ARP876), propagation and LA, LA_max, SEL on the ground."""

    author = "E-NoiSE"
    #: Longest communication step [s]: one emission sample per step.
    max_step = 1.0
    description = ("Jet mixing noise with flight effects, ISO 9613-1 absorption, impedance-ground "
                   "reflection, A-weighting: LA(t), LA_max, SEL on a 1.2 m receiver grid")
    units = interfaces.units(interface.variables())

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        interfaces.register(self, interface.variables())
        self.model = None
        self._logged = set()

    # ------------------------------------------------------------------ helpers
    def _fail(self, message: str):
        self.log(message, Fmi2Status.error)
        raise EnoiseError(message)

    def _parameters(self) -> NoiseParameters:
        grid = ReceiverGrid(self.grid_x_min, self.grid_x_max, self.grid_y_min, self.grid_y_max,
                            self.grid_spacing, self.receiver_height)
        obs = Observers(tuple(getattr(self, f"obs{k}_x") for k in range(1, interface.N_OBS + 1)),
                        tuple(getattr(self, f"obs{k}_y") for k in range(1, interface.N_OBS + 1)),
                        self.receiver_height)
        return NoiseParameters(grid=grid, observers=obs, f_min=self.f_min, f_max=self.f_max,
                               flow_resistivity=self.flow_resistivity, T_ground=self.T_ground,
                               p_ground=self.p_ground, relative_humidity=self.relative_humidity,
                               source_method=self.source_method, absorption=self.absorption,
                               sources=parse_sources(str(self.sources)),
                               fan_geometry=FanGeometry(int(self.fan_blade_count),
                                                        int(self.fan_vane_count),
                                                        float(self.fan_rotor_stator_spacing),
                                                        bool(self.fan_inlet_guide_vanes)),
                               ground=bool(self.ground), n_day=self.n_day,
                               n_evening=self.n_evening, n_night=self.n_night,
                               far_field_distance=self.far_field_distance,
                               kernel=str(self.kernel),
                               receiver_sampling=str(self.receiver_sampling),
                               sampling_angle=self.sampling_angle,
                               sampling_level=self.sampling_level,
                               sampling_error=self.sampling_error,
                               emission_step_angle=self.emission_step_angle,
                               phase_names=tuple(v.strip() for v in str(self.phase_names).split(";")),
                               receiver_lines=_numbers("receiver_lines_y", self.receiver_lines_y),
                               footprint_times=_numbers("footprint_times", self.footprint_times),
                               lowest_level=self.lowest_level, sel_tolerance=self.sel_tolerance)

    # ------------------------------------------------------------------ FMI
    def exit_initialization_mode(self):
        try:
            self.model = NoiseModel(self._parameters())
        except EnoiseError as exc:
            self._fail(f"JetNoise: invalid parameters: {exc}")
        self.log(f"JetNoise: {self.model.params.grid.count} receivers x {self.model.f.size} bands, "
                 f"c = {self.model.sound_speed:.2f} m/s", Fmi2Status.ok)
        for message in self.model.propagation_warnings():
            self.log(f"JetNoise: {message}", Fmi2Status.warning)

    def do_step(self, current_time, step_size):
        t_emission = current_time + step_size
        engine = None
        try:
            source = SourceState(self.x, self.y, self.h, self.vx, self.vy, self.vh, self.phi,
                                 self.theta, self.psi, self.Mach, self.p_amb, self.T_amb)
            jet = JetState(self.jet_velocity, self.jet_T_total, self.jet_T_static,
                           self.jet_density, self.jet_area)
            names = self.model.params.sources
            engine = (EngineNoiseState(**{n: float(getattr(self, n)) for n in interface.ENGINE_NOISE_INPUTS})
                      if any(n in ENGINE_SOURCES for n in names) else None)
            airframe = (AirframeState(float(self.flap), float(self.gear))
                        if "airframe" in names else None)
            stepped = self.model.advance(t_emission, step_size, source, jet, int(self.phase),
                                         bool(self.final_segment), engine, airframe)
            for message in (self.model.source_warnings(source, jet, engine, airframe)
                            if stepped else ()):
                limit = re.sub(r"\d[\d.eE+-]*", "#", message)   # the message without its numbers
                if limit not in self._logged:
                    self._logged.add(limit)
                    self.log(f"t = {t_emission:.3f} s: {message}", Fmi2Status.warning)
        except EnoiseError as exc:
            hint = ""
            if engine is not None and any(float(getattr(self, n)) == 0.0 for n in interface.ENGINE_NOISE_INPUTS):
                hint = (" (engine noise-state inputs at 0: connect the engine's fan, combustor "
                        "and nozzle outputs, or leave jet_shock, fan, core out of sources)")
            self._fail(f"JetNoise at t = {t_emission:.4f} s: {exc}{hint}")
        if self.model.footprint_complete and not self.footprint_complete:
            self.log(f"JetNoise: footprint complete at t = {t_emission:.2f} s, aircraft at "
                     f"x = {self.x:.0f} m, y = {self.y:.0f} m", Fmi2Status.ok)
        self.footprint_complete = bool(self.model.footprint_complete)
        self.progress = self.model.progress(self.x, self.y, self.vx, self.vy)
        out = self.model.observer_levels(t_emission)
        for k in range(1, interface.N_OBS + 1):
            for name in interface.OBS_OUTPUTS:
                setattr(self, f"obs{k}_{name}", float(out[name][k - 1]))
        return True

    def terminate(self):
        last_step_failed = None
        if self.model is not None:
            m = self.model
            try:
                m.flush()   # a communication step kept for a merged emission step
                m.wait()   # the last step's kernel part (NoiseModel, comment "Concurrency")
            except EnoiseError as exc:   # reported once the results up to it are written
                last_step_failed = exc
            n_grid, n_obs = int(m.near_field.sum()), int(m.obs_near_field.sum())
            if n_grid or n_obs:
                self.log(f"JetNoise: {n_grid} of {m.params.grid.count} grid receivers and {n_obs} "
                         f"observers came within far_field_distance = "
                         f"{m.params.far_field_distance:g} m of the source; their levels there are "
                         f"those at {m.params.far_field_distance:g} m (near_field / obs_near_field "
                         f"in the result)", Fmi2Status.warning)
            if m.silent_source_steps:
                self.log(f"JetNoise: {m.silent_source_steps} of {m.steps} emission steps had a "
                         f"silent source (jet velocity not above the flight velocity)",
                         Fmi2Status.ok)
        if self.model is not None and self.result_path:
            try:
                path = self.model.write(self.result_path)
            except (OSError, EnoiseError) as exc:
                self._fail(f"JetNoise: cannot write result_path = {self.result_path!r}: {exc}")
            self.log(f"JetNoise: wrote {path} ({self.model.steps} emission steps)", Fmi2Status.ok)
        if last_step_failed is not None:
            self._fail(f"JetNoise: the last emission step failed: {last_step_failed}")
