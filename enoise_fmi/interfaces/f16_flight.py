"""F16Flight's variables (:mod:`enoise_fmi.interfaces`): the F16Parameters as parameters,
the engine's thrust as input, the flight state as outputs (the FMU interface contract)."""

from __future__ import annotations

from enoise.flight.simulation import F16Parameters

from . import Variable

PARAMETERS = {
    # name: (unit, description)
    "mass": ("kg", "aircraft mass, > 0 (11190 kg default)"),
    "aero_model": ("", "aerodynamic model: hifi (NASA TP-1538 with leading-edge flap) or lofi "
                       "(Stevens & Lewis)"),
    "procedure": ("", "procedure: takeoff, level or turn"),
    "h0": ("m", "take-off: runway altitude; level/turn: flight altitude (above sea level)"),
    "V_t0": ("m/s", "level/turn: true airspeed of the initial trim"),
    "x0": ("m", "level/turn: initial position along x (take-off starts at brake release x = 0)"),
    "a_c": ("m/s2", "turn: centripetal acceleration (> 0)"),
    "theta_climb": ("rad", "take-off: pitch attitude of the first climb (0..30 deg; -30..30 accepted)"),
    "throttle_takeoff": ("1", "take-off: throttle 0..1 (0.77 military, 1 full afterburner)"),
    "V_cas_climb": ("m/s", "take-off: calibrated airspeed of the second climb (above stall)"),
    "throttle_climb": ("1", "take-off: throttle 0..1 set when V_cas_climb is reached"),
    "h_final": ("m", "take-off: final altitude above sea level (> h0)"),
    "level_off": ("", "take-off: how level flight at h_final is reached: retrim (re-trimmed "
                      "for steady level flight when the climb crosses h_final, default) or "
                      "capture (smooth altitude capture)"),
    "level_duration": ("s", "take-off: level flight flown before finished turns true (10 s)"),
    "t_max": ("s", "maximum simulation time; finished turns true at t_max"),
    "dT_isa": ("K", "temperature offset from ISA"),
    "p_sl": ("Pa", "mean-sea-level pressure"),
    "wind_10m": ("m/s", "headwind at 10 m above the runway (power-law profile)"),
    "wind_exponent": ("1", "exponent of the power-law wind profile (0.14)"),
    "thrust_source": ("", "engine: fly on the thrust input (closed loop); table: the Stevens & "
                          "Lewis thrust model inside"),
    "dt_internal": ("s", "internal fixed RK4 step of the flight model"),
    "xcg": ("1", "centre of gravity position as a fraction of the mean aerodynamic chord"),
    "rolling_friction": ("1", "runway rolling friction coefficient (0.025)"),
}
STRING_PARAMETERS = ("aero_model", "procedure", "thrust_source", "level_off")

OUTPUTS = {
    "x": ("m", "position along the take-off direction from brake release"),
    "y": ("m", "position to the right of the take-off direction"),
    "h": ("m", "height above the runway (level/turn: above sea level); never below 0: the "
               "few-mm gear touch just after lift-off is not shown"),
    "altitude": ("m", "altitude above mean sea level = runway altitude h0 + h (take-off; "
                      "level/turn: = h), the engine's h input"),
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
    "throttle": ("1", "throttle command 0..1 (0.77 military, 1.0 full afterburner)"),
    "thrust_demand": ("N", "Stevens & Lewis steady thrust at the current throttle command, "
                           "altitude and Mach"),
    "thrust_applied": ("N", "thrust acting on the airframe (input or table)"),
    "p_amb": ("Pa", "static pressure at the aircraft"),
    "T_amb": ("K", "static temperature at the aircraft"),
    "rho_amb": ("kg/m3", "air density at the aircraft"),
    "wind": ("m/s", "headwind at the aircraft (air mass moving toward -x)"),
    "elevator": ("rad", "elevator deflection (positive trailing edge down)"),
    "aileron": ("rad", "aileron deflection (Stevens & Lewis sign)"),
    "rudder": ("rad", "rudder deflection (Stevens & Lewis sign)"),
    "lef": ("rad", "leading-edge flap deflection (0 with the lofi model)"),
    "flap": ("rad", "trailing-edge (flaperon) take-off flap deflection"),
    "gear": ("1", "landing-gear position, 1 down, 0 up"),
}
BOOLEAN_OUTPUTS = {
    "on_ground": "true while the aircraft rolls on the runway",
    "finished": "true when the procedure is complete or t_max is reached",
    "final_segment": "true in the procedure's final steady segment (take-off: level flight "
                     "at h_final; level and turn: always)",
    "timed_out": "true when t_max was reached before the procedure completed",
}


def variables() -> list[Variable]:
    """The rows in registration order; parameter start values are F16Parameters' defaults,
    except thrust_source = "engine" (the FMU flies on its thrust input)."""
    default = F16Parameters()
    rows = []
    for name, (unit, text) in PARAMETERS.items():
        value = "engine" if name == "thrust_source" else getattr(default, name)
        if name in STRING_PARAMETERS:
            rows.append(Variable(name, "String", "parameter", unit, value, text))
        else:
            rows.append(Variable(name, "Real", "parameter", unit, value, f"{text} [{unit}]"))
    rows.append(Variable("thrust", "Real", "input", "N", 0.0,
                         "installed net thrust from the engine [N], used when thrust_source = "
                         "engine"))
    rows += [Variable(name, "Real", "output", unit, 0.0, f"{text} [{unit}]")
             for name, (unit, text) in OUTPUTS.items()]
    rows.append(Variable("phase", "Integer", "output", "1", 0,
                         "procedure segment number (take-off 1 ground roll .. 7 level flight; "
                         "level/turn 1)"))
    rows += [Variable(name, "Boolean", "output", "", False, text)
             for name, text in BOOLEAN_OUTPUTS.items()]
    return rows
