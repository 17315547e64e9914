"""Ranges of the built-in FMUs' parameters and inputs: the one table behind

- the checks of :class:`enoise_fmi.guard.GuardedSlave` (parameters at
  fmi2ExitInitializationMode, inputs at every fmi2DoStep, refused with the limits named),
- the ``min``/``max`` attributes the build writes into each ``modelDescription.xml``
  (``orchestrator.build``),
- the validation of scenarios, SSP packages and systems given to the master
  (``orchestrator.validation``), which reads the ranges as the model descriptions'
  ``min``/``max`` and takes ``PARAMETER_CHOICES`` by model name.

Values in SI (m, s, kg, N, Pa, K, rad). A parameter range is the validity range of the model
behind it (the ``enoise`` models check their own, narrower or equal, conditions again, e.g. a
take-off's ``h_final > h0``); an input range is what is physically possible for the signal
(ambient states of the atmosphere up to 20 km, jet states of a turbofan exhaust), so that a
master feeding a placeholder (0 Pa, 0 K) or garbage (1e300 K) gets a refusal naming the
input, not a result.

Sources of the engine limits: :func:`enoise.engine.engine.check_inputs` (its Mach and altitude
ranges are imported, not copied).
"""

from __future__ import annotations

import math

from enoise.constants import G0 as _G0
from enoise.engine.engine import ALTITUDE_RANGE, ALTITUDE_TOLERANCE, MACH_RANGE

__all__ = ["PARAMETER_RANGES", "INPUT_RANGES", "PARAMETER_CHOICES", "FREE_TEXT_PARAMETERS",
           "GRID_KEYS", "ranges_of", "choices_of", "grid_problem"]

_DEG = math.pi / 180.0

#: Parameter ranges (min, max) by FMU name and parameter.
PARAMETER_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "F16Flight": {
        "mass": (5000.0, 20000.0),
        "h0": (0.0, 12000.0),  # the S&L thrust table (thrust_demand) starts at sea level
        "V_t0": (40.0, 400.0),
        "x0": (-1e6, 1e6),
        "a_c": (0.0, 9.0 * _G0),
        "theta_climb": (-30.0 * _DEG, 30.0 * _DEG),
        "throttle_takeoff": (0.0, 1.0),
        "throttle_climb": (0.0, 1.0),
        "V_cas_climb": (40.0, 400.0),  # enoise.flight.simulation.F16Parameters allows up to 400 m/s
        "h_final": (0.0, 15000.0),
        "t_max": (0.0, 7200.0),
        "dT_isa": (-60.0, 60.0),
        "p_sl": (85000.0, 110000.0),
        "wind_10m": (-40.0, 40.0),
        "wind_exponent": (0.0, 1.0),
        "dt_internal": (1e-4, 0.05),
        "xcg": (0.1, 0.5),
        "rolling_friction": (0.0, 0.1),
        "level_duration": (0.0, 36000.0),
    },
    "JetNoise": {
        "grid_x_min": (-1e6, 1e6), "grid_x_max": (-1e6, 1e6),
        "grid_y_min": (-1e6, 1e6), "grid_y_max": (-1e6, 1e6),
        "receiver_height": (0.0, 100.0),
        "grid_spacing": (1e-3, 1e5),
        "flow_resistivity": (1.0, 1e12),
        "T_ground": (223.15, 323.15),
        "p_ground": (50000.0, 110000.0),
        "relative_humidity": (0.0, 100.0),
        "f_min": (50.0, 10000.0),
        "f_max": (50.0, 10000.0),
        "n_day": (0.0, 1e6), "n_evening": (0.0, 1e6), "n_night": (0.0, 1e6),
        "far_field_distance": (1.0, 1000.0),
        "sampling_angle": (1e-3, 0.2),
        "sampling_level": (0.01, 3.0),
        "sampling_error": (1e-3, 1.0),
        "emission_step_angle": (0.0, 0.1),
        "lowest_level": (0.0, 150.0),
        "sel_tolerance": (1e-6, 3.0),
        **{f"obs{k}_{c}": (-1e6, 1e6) for k in range(1, 9) for c in ("x", "y")},
        "fan_rotor_stator_spacing": (1.0, 1000.0),   # % of rotor chord
    },
    "F100Engine": {},
}

#: Input ranges (min, max) by FMU name and input.
INPUT_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "F16Flight": {
        "thrust": (-1e5, 2e5),
        "throttle": (0.0, 1.0),   # a throttle input (re-trim), where the FMU has one
    },
    "F100Engine": {
        "throttle": (0.0, 1.0),
        "thrust_demand": (-1e6, 1e6),  # beyond idle..max the engine saturates (thrust_saturated)
        "Mach": MACH_RANGE,
        "h": (-ALTITUDE_TOLERANCE, ALTITUDE_RANGE[1]),
        "p_amb": (5000.0, 110000.0),
        "T_amb": (180.0, 330.0),
    },
    "JetNoise": {
        "x": (-1e6, 1e6), "y": (-1e6, 1e6), "h": (0.0, 20000.0),
        "vx": (-1000.0, 1000.0), "vy": (-1000.0, 1000.0), "vh": (-1000.0, 1000.0),
        "phi": (-math.pi, math.pi), "theta": (-math.pi / 2.0, math.pi / 2.0),
        "psi": (-1e4, 1e4),  # a heading integrated through many turns leaves -pi..pi
        "Mach": (0.0, 3.0), "V_t": (0.0, 1000.0),
        "p_amb": (5000.0, 110000.0),     # the atmosphere from 20 km to below sea level
        "T_amb": (180.0, 330.0),
        "rho_amb": (0.05, 2.0),
        "jet_velocity": (0.0, 2000.0),
        "jet_T_total": (180.0, 2500.0),  # up to afterburner exhaust
        "jet_T_static": (100.0, 2500.0),
        "jet_density": (0.01, 5.0),
        "jet_area": (0.0, 5.0),
        "jet_Mach": (0.0, 4.0),
        "jet_mass_flow": (0.0, 500.0),
        # engine states of the fan, core and shock sources (0: not connected, refused by the
        # source methods with the variable named) and the flight's flap and gear
        "fan_mass_flow": (0.0, 500.0),
        "fan_stage_temperature_rise": (0.0, 500.0),
        "fan_tip_relative_Mach": (0.0, 4.0),
        "fan_tip_tangential_Mach": (0.0, 4.0),
        "fan_design_tip_relative_Mach": (0.0, 4.0),
        "fan_shaft_speed": (0.0, 5000.0),
        "combustor_mass_flow": (0.0, 500.0),
        "combustor_T_in": (0.0, 1500.0),
        "combustor_T_out": (0.0, 2500.0),
        "combustor_pressure": (0.0, 1e7),
        "turbine_design_temperature_drop": (0.0, 2000.0),
        "nozzle_design_Mach": (0.0, 4.0),
        "jet_fully_expanded_Mach": (0.0, 4.0),
        "flap": (-math.pi / 2.0, math.pi / 2.0),
        "gear": (0.0, 1.0),
        "phase": (0, 1000),
    },
}

#: Allowed values of String parameters by FMU name.
PARAMETER_CHOICES: dict[str, dict[str, tuple[str, ...]]] = {
    "F16Flight": {
        "procedure": ("takeoff", "level", "turn"),
        "aero_model": ("hifi", "lofi"),
        "thrust_source": ("engine", "table"),
        "level_off": ("retrim", "capture"),   # where the FMU has this parameter
    },
    "F100Engine": {"mode": ("throttle", "thrust")},
    "JetNoise": {
        "source_method": ("stone", "sae_arp876"),
        "absorption": ("iso9613_1", "sae_arp866a", "none"),
        "kernel": ("compiled", "reference"),
        "receiver_sampling": ("adaptive", "every_step"),
    },
}


#: String parameters that take free text (a file name, names or number lists checked by the
#: model itself), by FMU name: no list of allowed values.
FREE_TEXT_PARAMETERS: dict[str, tuple[str, ...]] = {
    "JetNoise": ("result_path", "phase_names", "receiver_lines_y", "footprint_times", "sources"),
}


def ranges_of(fmu_name: str) -> dict[str, tuple[float, float]]:
    """Parameter and input ranges of the FMU ``fmu_name`` (empty for unknown FMUs)."""
    return {**PARAMETER_RANGES.get(fmu_name, {}), **INPUT_RANGES.get(fmu_name, {})}


def choices_of(fmu_name: str) -> dict[str, tuple[str, ...]]:
    """Allowed String parameter values of the FMU ``fmu_name``."""
    return dict(PARAMETER_CHOICES.get(fmu_name, {}))


#: The JetNoise receiver grid's parameters [m].
GRID_KEYS = ("grid_x_min", "grid_x_max", "grid_y_min", "grid_y_max", "grid_spacing", "receiver_height")


def grid_problem(values: dict) -> str | None:
    """Why the JetNoise receiver grid ``values`` (SI, every key of GRID_KEYS) would be refused
    by the FMU (too many receivers, inverted or empty, not finite), or None. The check is
    :class:`enoise.noise.receivers.ReceiverGrid`'s own."""
    from enoise.errors import ModelRangeError
    from enoise.noise.receivers import ReceiverGrid

    if not all(isinstance(values.get(k), (int, float)) and not isinstance(values.get(k), bool) for k in GRID_KEYS):
        return None  # a missing value or a type problem, reported by the type checks
    try:
        ReceiverGrid(*(values[k] for k in GRID_KEYS))
    except ModelRangeError as exc:
        return f"receiver grid: {exc}"
    return None
