"""TrackReplay's variables (:mod:`enoise_fmi.interfaces`): the track file and the ambient
and runway parameters, the engine's thrust as input (recorded only), and F16Flight's outputs
(the FMU interface contract)."""

from __future__ import annotations

from enoise.track import MAX_GAP

from . import Variable

REAL_PARAMETERS = {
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

OUTPUTS = {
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
BOOLEAN_OUTPUTS = {
    "on_ground": "true while the aircraft rolls on the runway",
    "finished": "true at and after the track's last sample",
    "final_segment": "the track's final_segment column (false when absent)",
    "timed_out": "always false (a track has no time limit)",
}


def variables() -> list[Variable]:
    """The rows in registration order."""
    rows = [Variable("track_path", "String", "parameter", "", "",
                     "CSV track file (columns: enoise.track)")]
    rows += [Variable(name, "Real", "parameter", unit, default, f"{text} [{unit}]")
             for name, (unit, default, text) in REAL_PARAMETERS.items()]
    rows.append(Variable("thrust", "Real", "input", "N", 0.0,
                         "installed net thrust from the engine [N]; recorded as thrust_applied, "
                         "the track is not changed by it"))
    rows += [Variable(name, "Real", "output", unit, 0.0, f"{text} [{unit}]")
             for name, (unit, text) in OUTPUTS.items()]
    rows.append(Variable("phase", "Integer", "output", "1", 0,
                         "flight segment number of the track"))
    rows += [Variable(name, "Boolean", "output", "", False, text)
             for name, text in BOOLEAN_OUTPUTS.items()]
    return rows
