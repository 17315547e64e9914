"""JetNoise FMU: aircraft noise on a ground receiver grid and at 8 observers (DESIGN.md).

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
is refused at initialisation naming the two.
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

from pythonfmu import (Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real,
                       String)
from pythonfmu.enums import Fmi2Status

# pythonfmu's C++ loader finds the slave class by the text "(Fmi2Slave)": the guarded base
# class (call-sequence checks, %-escaped logs, safe failure) is imported under that name.
from enoise_fmi.guard import GuardedSlave as Fmi2Slave

from enoise.errors import EnoiseError
from enoise.noise.kernel import LEVEL_FLOOR_DB
from enoise.noise.model import (FAR_FIELD_DISTANCE, JetState, NoiseModel, NoiseParameters,
                                SourceState)
from enoise.noise.footprint_completion import LOWEST_LEVEL_OF_INTEREST as DEFAULT_LOWEST_LEVEL
from enoise.noise.footprint_completion import SEL_TOLERANCE as DEFAULT_SEL_TOLERANCE
from enoise.noise.receivers import Observers, ReceiverGrid
from enoise.noise.sources import (ENGINE_SOURCES, SOURCE_NAMES, AirframeState, EngineNoiseState,
                                  FanGeometry, parse_sources)


def _numbers(name: str, text: str) -> tuple[float, ...]:
    """Comma- (or space-) separated numbers of a String parameter."""
    items = [v for v in re.split(r"[,\s]+", str(text).strip()) if v]
    try:
        return tuple(float(v) for v in items)
    except ValueError:
        raise EnoiseError(f"{name} = {text!r}: expected comma-separated numbers") from None

N_OBS = 8
_DEFAULT_OBSERVERS = ((6500.0, 0.0), (2000.0, 450.0), (2000.0, -450.0), (-1000.0, 0.0),
                      (3000.0, 0.0), (10000.0, 0.0), (6500.0, 1000.0), (6500.0, -1000.0))
_SOURCE_INPUTS = {
    "x": ("m", 0.0, "aircraft position along the take-off direction (F16Flight x)"),
    "y": ("m", 0.0, "aircraft position to the right of the runway axis (F16Flight y)"),
    "h": ("m", 0.0, "aircraft height above the runway, >= 0 (F16Flight h)"),
    "vx": ("m/s", 0.0, "earth-frame ground velocity along x (F16Flight vx)"),
    "vy": ("m/s", 0.0, "earth-frame ground velocity along y (F16Flight vy)"),
    "vh": ("m/s", 0.0, "earth-frame climb rate (F16Flight vh)"),
    "phi": ("rad", 0.0, "roll angle, 3-2-1 Euler (F16Flight phi)"),
    "theta": ("rad", 0.0, "pitch angle, 3-2-1 Euler (F16Flight theta)"),
    "psi": ("rad", 0.0, "heading from x towards y, 3-2-1 Euler (F16Flight psi)"),
    "Mach": ("1", 0.0, "flight Mach number (F16Flight Mach)"),
    "V_t": ("m/s", 0.0, "true airspeed (F16Flight V_t; informative, Mach is used)"),
    "p_amb": ("Pa", 101325.0, "ambient static pressure at the aircraft (F16Flight p_amb)"),
    "T_amb": ("K", 288.15, "ambient static temperature at the aircraft (F16Flight T_amb)"),
    "rho_amb": ("kg/m3", 1.225, "ambient density at the aircraft (F16Flight rho_amb; informative)"),
}
_JET_INPUTS = {
    "jet_velocity": ("m/s", 0.0, "fully expanded jet velocity (F100Engine jet_velocity)"),
    "jet_T_total": ("K", 288.15, "jet total temperature (F100Engine jet_T_total)"),
    "jet_T_static": ("K", 288.15, "fully expanded jet static temperature (F100Engine jet_T_static)"),
    "jet_density": ("kg/m3", 1.225, "fully expanded jet density (F100Engine jet_density)"),
    "jet_area": ("m2", 0.3, "fully expanded jet area (F100Engine jet_area)"),
    "jet_Mach": ("1", 0.0, "fully expanded jet Mach number (F100Engine jet_Mach; informative)"),
    "jet_mass_flow": ("kg/s", 0.0, "jet mass flow (F100Engine jet_mass_flow; informative)"),
}
_ENGINE_NOISE_INPUTS = {
    "fan_mass_flow": ("kg/s", "fan airflow (F100Engine fan_mass_flow)"),
    "fan_stage_temperature_rise": ("K", "fan stage temperature rise (F100Engine)"),
    "fan_tip_relative_Mach": ("1", "fan rotor tip relative Mach number (F100Engine)"),
    "fan_tip_tangential_Mach": ("1", "fan rotor tip tangential Mach number (F100Engine)"),
    "fan_design_tip_relative_Mach": ("1", "fan tip relative Mach number at the design point (F100Engine)"),
    "fan_shaft_speed": ("rad/s", "fan shaft speed (F100Engine)"),
    "combustor_mass_flow": ("kg/s", "combustor inlet mass flow (F100Engine)"),
    "combustor_T_in": ("K", "combustor inlet total temperature (F100Engine)"),
    "combustor_T_out": ("K", "combustor exit total temperature (F100Engine)"),
    "combustor_pressure": ("Pa", "combustor inlet total pressure (F100Engine)"),
    "turbine_design_temperature_drop": ("K", "design turbine temperature drop (F100Engine)"),
    "nozzle_design_Mach": ("1", "nozzle design Mach number of A9/A8 (F100Engine)"),
    "jet_fully_expanded_Mach": ("1", "isentropic fully expanded jet Mach number (F100Engine)"),
}
_AIRFRAME_INPUTS = {
    "flap": ("rad", "trailing-edge flap deflection (F16Flight flap)"),
    "gear": ("1", "landing-gear position 0 up .. 1 down (F16Flight gear)"),
}
_OBS_OUTPUTS = {
    "LA": "A-weighted level arriving at the observer at the end of the step",
    "LA_max": "maximum A-weighted level of the sound received so far",
    "SEL": "sound exposure level of the sound received so far",
    "OASPL": "unweighted overall sound pressure level arriving at the end of the step",
}


def _units() -> dict:
    u = {"grid_x_min": "m", "grid_x_max": "m", "grid_y_min": "m", "grid_y_max": "m",
         "grid_spacing": "m", "receiver_height": "m", "flow_resistivity": "Pa.s/m2",
         "T_ground": "K", "p_ground": "Pa", "relative_humidity": "%", "f_min": "Hz",
         "f_max": "Hz", "result_path": "", "source_method": "", "absorption": "", "kernel": "",
         "ground": "", "far_field_distance": "m", "n_day": "1", "n_evening": "1", "n_night": "1",
         "phase_names": "", "receiver_lines_y": "", "footprint_times": "", "lowest_level": "dB",
         "sel_tolerance": "dB", "phase": "1", "final_segment": "", "footprint_complete": "",
         "progress": "1"}
    for k in range(1, N_OBS + 1):
        u[f"obs{k}_x"] = "m"
        u[f"obs{k}_y"] = "m"
        for name in _OBS_OUTPUTS:
            u[f"obs{k}_{name}"] = "dB"
    for name, (unit, _, _) in {**_SOURCE_INPUTS, **_JET_INPUTS}.items():
        u[name] = unit
    for name, (unit, _) in {**_ENGINE_NOISE_INPUTS, **_AIRFRAME_INPUTS}.items():
        u[name] = unit
    u.update(sources="", fan_blade_count="1", fan_vane_count="1", fan_rotor_stator_spacing="%",
             fan_inlet_guide_vanes="")
    return u


class JetNoise(Fmi2Slave):
    """Jet mixing noise (Stone / SAE ARP876), propagation and LA, LA_max, SEL on the ground."""

    author = "E-NoiSE"
    #: Longest communication step [s]: one emission sample per step.
    max_step = 1.0
    description = ("Jet mixing noise with flight effects, ISO 9613-1 absorption, impedance-ground "
                   "reflection, A-weighting: LA(t), LA_max, SEL on a 1.2 m receiver grid")
    units = _units()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        par = Fmi2Causality.parameter
        fixed = Fmi2Variability.fixed
        self.grid_x_min, self.grid_x_max = -2000.0, 16000.0
        self.grid_y_min, self.grid_y_max = -4000.0, 4000.0
        self.grid_spacing = 100.0
        self.receiver_height = 1.2
        self.flow_resistivity = 200e3
        self.T_ground = 288.15
        self.p_ground = 101325.0
        self.relative_humidity = 70.0
        self.f_min, self.f_max = 50.0, 10000.0
        self.n_day, self.n_evening, self.n_night = 1.0, 0.0, 0.0
        self.result_path = ""
        self.source_method = "stone"
        self.absorption = "iso9613_1"
        self.ground = True
        self.far_field_distance = FAR_FIELD_DISTANCE
        self.phase_names = ";".join(NoiseParameters.__dataclass_fields__["phase_names"].default)
        self.receiver_lines_y = ""
        self.footprint_times = ""
        self.lowest_level = DEFAULT_LOWEST_LEVEL
        self.sel_tolerance = DEFAULT_SEL_TOLERANCE
        real_params = {
            "grid_x_min": "receiver grid: first x line", "grid_x_max": "receiver grid: last x line (> grid_x_min)",
            "grid_y_min": "receiver grid: first y line", "grid_y_max": "receiver grid: last y line (> grid_y_min)",
            "grid_spacing": "receiver grid spacing, > 0 (at most 250000 receivers)",
            "receiver_height": "height of grid receivers and observers above the runway, 0..100 m",
            "flow_resistivity": "Delany-Bazley effective flow resistivity of the ground (200e3 grass)",
            "T_ground": "air temperature of the propagation path",
            "p_ground": "air pressure of the propagation path",
            "relative_humidity": "relative humidity of the propagation path, 0..100 %",
            "f_min": "lowest 1/3-octave band centre, >= 50 Hz",
            "f_max": "highest 1/3-octave band centre, <= 10000 Hz",
            "n_day": "movements in the day period (12 h) for Lden",
            "n_evening": "movements in the evening period (4 h) for Lden",
            "n_night": "movements in the night period (8 h) for Lden",
            "far_field_distance": ("far-field distance of the jet source model, 1..1000 m (30): "
                                   "closer receivers are evaluated at it and flagged near_field"),
            "lowest_level": "lowest level of interest of the footprint-completion test (65 dB(A))",
            "sel_tolerance": "SEL tolerance of the footprint-completion test (0.1 dB)",
        }
        for name, text in real_params.items():
            self.register_variable(Real(name, causality=par, variability=fixed, description=text))
        for k, (ox, oy) in enumerate(_DEFAULT_OBSERVERS, start=1):
            setattr(self, f"obs{k}_x", ox)
            setattr(self, f"obs{k}_y", oy)
            self.register_variable(Real(f"obs{k}_x", causality=par, variability=fixed,
                                        description=f"observer {k} position x"))
            self.register_variable(Real(f"obs{k}_y", causality=par, variability=fixed,
                                        description=f"observer {k} position y"))
        self.register_variable(String("result_path", causality=par, variability=fixed,
                                      description="result .npz written atomically at terminate ('' = none)"))
        self.register_variable(String("source_method", causality=par, variability=fixed,
                                      description="jet mixing method: stone or sae_arp876"))
        self.sources = ", ".join(SOURCE_NAMES)
        self.register_variable(String("sources", causality=par, variability=fixed,
                                      description="noise sources summed, comma-separated: any of "
                                                  + ", ".join(SOURCE_NAMES)))
        fan = FanGeometry.f100()
        self.fan_blade_count, self.fan_vane_count = fan.blade_count, fan.vane_count
        self.fan_rotor_stator_spacing = fan.rotor_stator_spacing
        self.fan_inlet_guide_vanes = fan.inlet_guide_vanes
        self.register_variable(Integer("fan_blade_count", causality=par, variability=fixed,
                                       description="fan source: first-stage rotor blades (F100 data)"))
        self.register_variable(Integer("fan_vane_count", causality=par, variability=fixed,
                                       description="fan source: first-stage stator vanes (F100 data)"))
        self.register_variable(Real("fan_rotor_stator_spacing", causality=par, variability=fixed,
                                    description="fan source: rotor-stator spacing, % of rotor chord"))
        self.register_variable(Boolean("fan_inlet_guide_vanes", causality=par, variability=fixed,
                                       description="fan source: the fan has inlet guide vanes"))
        self.kernel = "compiled"
        self.register_variable(String("kernel", causality=par, variability=fixed,
                                      description="grid kernel: compiled (numba, default) or "
                                                  "reference (numpy)"))
        self.register_variable(String("absorption", causality=par, variability=fixed,
                                      description="atmospheric absorption: iso9613_1, sae_arp866a or none"))
        self.register_variable(Boolean("ground", causality=par, variability=fixed,
                                       description="ground reflection on (true) or free field (false)"))
        for name, text in (("phase_names", "names of flight phases 1, 2, ... separated by ';'"),
                           ("receiver_lines_y", "y of receiver lines along the grid's x lines, "
                                                "comma-separated [m] ('' = none)"),
                           ("footprint_times", "emission times of instantaneous LA footprints, "
                                               "comma-separated [s] ('' = none)")):
            self.register_variable(String(name, causality=par, variability=fixed,
                                          description=text))
        self.phase = 1
        self.register_variable(Integer("phase", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete,
                                       description="flight phase number (F16Flight phase)"))
        self.final_segment = False
        self.register_variable(Boolean("final_segment", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete,
                                       description="the flight is in its final steady segment "
                                                   "(F16Flight final_segment)"))
        self.footprint_complete = False
        self.register_variable(Boolean("footprint_complete", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact,
                                       description="no sound still to come can change the grid's "
                                                   "LA_max or SEL above lowest_level"))
        self.progress = 0.0
        self.register_variable(Real("progress", causality=Fmi2Causality.output,
                                    variability=Fmi2Variability.continuous,
                                    initial=Fmi2Initial.exact,
                                    description="fraction of the grid behind the aircraft "
                                                "(1 when the footprint is complete)"))
        for name, (_, start, text) in {**_SOURCE_INPUTS, **_JET_INPUTS}.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=text))
        for name, (_, text) in {**_ENGINE_NOISE_INPUTS, **_AIRFRAME_INPUTS}.items():
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=text))
        for k in range(1, N_OBS + 1):
            for name, text in _OBS_OUTPUTS.items():
                setattr(self, f"obs{k}_{name}", LEVEL_FLOOR_DB)
                self.register_variable(Real(f"obs{k}_{name}", causality=Fmi2Causality.output,
                                            variability=Fmi2Variability.continuous,
                                            initial=Fmi2Initial.exact,
                                            description=f"observer {k}: {text} (-100 = none)"))
        self.model = None
        self._logged = set()

    # ------------------------------------------------------------------ helpers
    def _fail(self, message: str):
        self.log(message, Fmi2Status.error)
        raise EnoiseError(message)

    def _parameters(self) -> NoiseParameters:
        grid = ReceiverGrid(self.grid_x_min, self.grid_x_max, self.grid_y_min, self.grid_y_max,
                            self.grid_spacing, self.receiver_height)
        obs = Observers(tuple(getattr(self, f"obs{k}_x") for k in range(1, N_OBS + 1)),
                        tuple(getattr(self, f"obs{k}_y") for k in range(1, N_OBS + 1)),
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
            engine = (EngineNoiseState(**{n: float(getattr(self, n)) for n in _ENGINE_NOISE_INPUTS})
                      if any(n in ENGINE_SOURCES for n in names) else None)
            airframe = (AirframeState(float(self.flap), float(self.gear))
                        if "airframe" in names else None)
            for message in self.model.source_warnings(source, jet, engine, airframe):
                limit = re.sub(r"\d[\d.eE+-]*", "#", message)   # the message without its numbers
                if limit not in self._logged:
                    self._logged.add(limit)
                    self.log(f"t = {t_emission:.3f} s: {message}", Fmi2Status.warning)
            self.model.step(t_emission, step_size, source, jet, int(self.phase),
                            bool(self.final_segment), engine, airframe)
        except EnoiseError as exc:
            hint = ""
            if engine is not None and any(float(getattr(self, n)) == 0.0 for n in _ENGINE_NOISE_INPUTS):
                hint = (" (engine noise-state inputs at 0: connect the engine's fan, combustor "
                        "and nozzle outputs, or leave jet_shock, fan, core out of sources)")
            self._fail(f"JetNoise at t = {t_emission:.4f} s: {exc}{hint}")
        if self.model.footprint_complete and not self.footprint_complete:
            self.log(f"JetNoise: footprint complete at t = {t_emission:.2f} s, aircraft at "
                     f"x = {self.x:.0f} m, y = {self.y:.0f} m", Fmi2Status.ok)
        self.footprint_complete = bool(self.model.footprint_complete)
        self.progress = self.model.progress(self.x, self.y, self.vx, self.vy)
        out = self.model.observer_levels(t_emission)
        for k in range(1, N_OBS + 1):
            for name in _OBS_OUTPUTS:
                setattr(self, f"obs{k}_{name}", float(out[name][k - 1]))
        return True

    def terminate(self):
        if self.model is not None:
            m = self.model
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
