"""F100Engine's variables (:mod:`enoise_fmi.interfaces`): mode and transient parameters,
throttle / thrust demand and the flight condition as inputs, thrust, fuel flow, spools, the
fully expanded jet and the noise sources' engine states as outputs (the FMU interface
contract)."""

from __future__ import annotations

from . import Variable

INPUTS = {
    "throttle": ("1", 0.77, "throttle (power lever) 0..1: 0 idle, 0.77 military, 1 max afterburner"),
    "thrust_demand": ("N", 50000.0, "installed thrust to match when mode = thrust"),
    "Mach": ("1", 0.0, "flight Mach number, 0..1.2"),
    "h": ("m", 0.0, "altitude, 0..15000 m (range check; the cycle uses p_amb and T_amb)"),
    "p_amb": ("Pa", 101325.0, "ambient static pressure"),
    "T_amb": ("K", 288.15, "ambient static temperature"),
}
OUTPUTS = {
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
START = {"thrust": 56400.0, "thrust_uninstalled": 64900.0, "fuel_flow": 1.3, "N1": 100.0,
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
NOISE_OUTPUTS = ("fan_mass_flow", "fan_corrected_flow", "fan_stage_temperature_rise",
                  "fan_tip_relative_Mach", "fan_tip_tangential_Mach", "fan_design_tip_relative_Mach",
                  "fan_shaft_speed", "combustor_mass_flow", "combustor_T_in", "combustor_T_out",
                  "combustor_pressure", "turbine_design_temperature_drop", "nozzle_design_Mach",
                  "jet_fully_expanded_Mach")


def variables() -> list[Variable]:
    """The rows in registration order."""
    rows = [Variable("mode", "String", "parameter", "", "throttle",
                     "throttle (throttle input drives) or thrust (match thrust_demand)"),
            Variable("transient", "Boolean", "parameter", "", False,
                     "spool inertia and actuator dynamics on")]
    rows += [Variable(name, "Real", "input", unit, start, text)
             for name, (unit, start, text) in INPUTS.items()]
    rows += [Variable(name, "Real", "output", unit, START[name], text)
             for name, (unit, text) in OUTPUTS.items()]
    rows += [Variable("converged", "Boolean", "output", "", True,
                      "the engine match converged at this step"),
             Variable("thrust_saturated", "Boolean", "output", "", False,
                      "thrust mode: thrust_demand outside idle..max (throttle held at idle or "
                      "maximum)")]
    return rows
