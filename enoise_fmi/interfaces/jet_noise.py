"""JetNoise's variables (:mod:`enoise_fmi.interfaces`): the receiver grid, observers,
propagation and source parameters, the flight and engine states as inputs, the observer
levels and the footprint state as outputs (the FMU interface contract)."""

from __future__ import annotations

from enoise.noise.footprint_completion import LOWEST_LEVEL_OF_INTEREST, SEL_TOLERANCE
from enoise.noise.kernel import LEVEL_FLOOR_DB
from enoise.noise.model import (EMISSION_STEP_ANGLE, FAR_FIELD_DISTANCE, SAMPLING_ANGLE,
                                SAMPLING_ERROR, SAMPLING_LEVEL, NoiseParameters)
from enoise.noise.sources import SOURCE_NAMES, FanGeometry

from . import Variable

N_OBS = 8
DEFAULT_OBSERVERS = ((6500.0, 0.0), (2000.0, 450.0), (2000.0, -450.0), (-1000.0, 0.0),
                      (3000.0, 0.0), (10000.0, 0.0), (6500.0, 1000.0), (6500.0, -1000.0))
SOURCE_INPUTS = {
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
JET_INPUTS = {
    "jet_velocity": ("m/s", 0.0, "fully expanded jet velocity (F100Engine jet_velocity)"),
    "jet_T_total": ("K", 288.15, "jet total temperature (F100Engine jet_T_total)"),
    "jet_T_static": ("K", 288.15, "fully expanded jet static temperature (F100Engine jet_T_static)"),
    "jet_density": ("kg/m3", 1.225, "fully expanded jet density (F100Engine jet_density)"),
    "jet_area": ("m2", 0.3, "fully expanded jet area (F100Engine jet_area)"),
    "jet_Mach": ("1", 0.0, "fully expanded jet Mach number (F100Engine jet_Mach; informative)"),
    "jet_mass_flow": ("kg/s", 0.0, "jet mass flow (F100Engine jet_mass_flow; informative)"),
}
ENGINE_NOISE_INPUTS = {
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
AIRFRAME_INPUTS = {
    "flap": ("rad", "trailing-edge flap deflection (F16Flight flap)"),
    "gear": ("1", "landing-gear position 0 up .. 1 down (F16Flight gear)"),
}
OBS_OUTPUTS = {
    "LA": "A-weighted level arriving at the observer at the end of the step",
    "LA_max": "maximum A-weighted level of the sound received so far",
    "SEL": "sound exposure level of the sound received so far",
    "OASPL": "unweighted overall sound pressure level arriving at the end of the step",
}

#: Real parameters: name -> (unit, start value, description).
REAL_PARAMETERS = {
    "grid_x_min": ("m", -2000.0, "receiver grid: first x line"),
    "grid_x_max": ("m", 16000.0, "receiver grid: last x line (> grid_x_min)"),
    "grid_y_min": ("m", -4000.0, "receiver grid: first y line"),
    "grid_y_max": ("m", 4000.0, "receiver grid: last y line (> grid_y_min)"),
    "grid_spacing": ("m", 100.0, "receiver grid spacing, > 0 (at most 250000 receivers)"),
    "receiver_height": ("m", 1.2, "height of grid receivers and observers above the runway, "
                                  "0..100 m"),
    "flow_resistivity": ("Pa.s/m2", 200e3, "Delany-Bazley effective flow resistivity of the "
                                           "ground (200e3 grass)"),
    "T_ground": ("K", 288.15, "air temperature of the propagation path"),
    "p_ground": ("Pa", 101325.0, "air pressure of the propagation path"),
    "relative_humidity": ("%", 70.0, "relative humidity of the propagation path, 0..100 %"),
    "f_min": ("Hz", 50.0, "lowest 1/3-octave band centre, >= 50 Hz"),
    "f_max": ("Hz", 10000.0, "highest 1/3-octave band centre, <= 10000 Hz"),
    "n_day": ("1", 1.0, "movements in the day period (12 h) for Lden"),
    "n_evening": ("1", 0.0, "movements in the evening period (4 h) for Lden"),
    "n_night": ("1", 0.0, "movements in the night period (8 h) for Lden"),
    "far_field_distance": ("m", FAR_FIELD_DISTANCE,
                           "far-field distance of the jet source model, 1..1000 m (30): closer "
                           "receivers are evaluated at it and flagged near_field"),
    "sampling_angle": ("rad", SAMPLING_ANGLE,
                       "adaptive receiver sampling: largest emission-angle change between two "
                       "evaluations of a receiver, 0.001..0.2 rad (4 deg)"),
    "sampling_level": ("dB", SAMPLING_LEVEL,
                       "adaptive receiver sampling: largest change of the source level at 1 m "
                       "between two evaluations of a receiver, 0.01..3 dB (1)"),
    "sampling_error": ("dB", SAMPLING_ERROR,
                       "adaptive receiver sampling: error budget of the source directivity's "
                       "interpolation between two evaluations, 0.001..1 dB (0.1)"),
    "emission_step_angle": ("rad", EMISSION_STEP_ANGLE,
                            "adaptive receiver sampling: largest change of the geometry (V dt / "
                            "r to the nearest receiver, plus the turn of the aircraft) over which "
                            "communication steps merge into one emission step, 0..0.1 rad "
                            "(0.03; 0: every step)"),
    "lowest_level": ("dB", LOWEST_LEVEL_OF_INTEREST,
                     "lowest level of interest of the footprint-completion test (65 dB(A))"),
    "sel_tolerance": ("dB", SEL_TOLERANCE,
                      "SEL tolerance of the footprint-completion test (0.1 dB)"),
}


def variables() -> list[Variable]:
    """The rows in registration order."""
    fan = FanGeometry.f100()
    phase_names = ";".join(NoiseParameters.__dataclass_fields__["phase_names"].default)
    rows = [Variable(name, "Real", "parameter", unit, start, text)
            for name, (unit, start, text) in REAL_PARAMETERS.items()]
    for k, (ox, oy) in enumerate(DEFAULT_OBSERVERS, start=1):
        rows += [Variable(f"obs{k}_x", "Real", "parameter", "m", ox, f"observer {k} position x"),
                 Variable(f"obs{k}_y", "Real", "parameter", "m", oy, f"observer {k} position y")]
    rows += [
        Variable("result_path", "String", "parameter", "", "",
                 "result .npz written atomically at terminate ('' = none)"),
        Variable("source_method", "String", "parameter", "", "stone",
                 "jet mixing method: stone or sae_arp876"),
        Variable("sources", "String", "parameter", "", ", ".join(SOURCE_NAMES),
                 "noise sources summed, comma-separated: any of " + ", ".join(SOURCE_NAMES)),
        Variable("fan_blade_count", "Integer", "parameter", "1", fan.blade_count,
                 "fan source: first-stage rotor blades (F100 data)"),
        Variable("fan_vane_count", "Integer", "parameter", "1", fan.vane_count,
                 "fan source: first-stage stator vanes (F100 data)"),
        Variable("fan_rotor_stator_spacing", "Real", "parameter", "%", fan.rotor_stator_spacing,
                 "fan source: rotor-stator spacing, % of rotor chord"),
        Variable("fan_inlet_guide_vanes", "Boolean", "parameter", "", fan.inlet_guide_vanes,
                 "fan source: the fan has inlet guide vanes"),
        Variable("kernel", "String", "parameter", "", "compiled",
                 "grid kernel: compiled (numba, default) or reference (numpy)"),
        Variable("receiver_sampling", "String", "parameter", "", "adaptive",
                 "grid receivers evaluated per step: adaptive (default) or every_step "
                 "(the reference path)"),
        Variable("absorption", "String", "parameter", "", "iso9613_1",
                 "atmospheric absorption: iso9613_1, sae_arp866a or none"),
        Variable("ground", "Boolean", "parameter", "", True,
                 "ground reflection on (true) or free field (false)"),
        Variable("phase_names", "String", "parameter", "", phase_names,
                 "names of flight phases 1, 2, ... separated by ';'"),
        Variable("receiver_lines_y", "String", "parameter", "", "",
                 "y of receiver lines along the grid's x lines, comma-separated [m] ('' = none)"),
        Variable("footprint_times", "String", "parameter", "", "",
                 "emission times of instantaneous LA footprints, comma-separated [s] "
                 "('' = none)"),
        Variable("phase", "Integer", "input", "1", 1, "flight phase number (F16Flight phase)"),
        Variable("final_segment", "Boolean", "input", "", False,
                 "the flight is in its final steady segment (F16Flight final_segment)"),
        Variable("footprint_complete", "Boolean", "output", "", False,
                 "no sound still to come can change the grid's LA_max or SEL above "
                 "lowest_level"),
        Variable("progress", "Real", "output", "1", 0.0,
                 "fraction of the grid behind the aircraft (1 when the footprint is complete)"),
    ]
    rows += [Variable(name, "Real", "input", unit, start, text)
             for name, (unit, start, text) in {**SOURCE_INPUTS, **JET_INPUTS}.items()]
    rows += [Variable(name, "Real", "input", unit, 0.0, text)
             for name, (unit, text) in {**ENGINE_NOISE_INPUTS, **AIRFRAME_INPUTS}.items()]
    for k in range(1, N_OBS + 1):
        rows += [Variable(f"obs{k}_{name}", "Real", "output", "dB", LEVEL_FLOOR_DB,
                          f"observer {k}: {text} (-100 = none)")
                 for name, text in OBS_OUTPUTS.items()]
    return rows
