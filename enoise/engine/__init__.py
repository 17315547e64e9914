"""F100-PW-220 0-D cycle: twin-spool mixed-flow afterburning turbofan.

One component per module, stacked station by station (W, Pt, Tt, FAR):
gas_properties (Walsh & Fletcher F3.23 polynomials, h and s), inlet (ram, MIL-E-5008B),
compressor (fan and HPC on scaled NPSS generic maps, maps.py), combustor, turbine
(HPT and LPT on scaled NPSS generic turbine maps, maps.py), duct, mixer, afterburner, nozzle (variable C-D nozzle and fully expanded
jet); cycle (design point), off_design (matching equations, Newton-Broyden solver, control
limits), schedules (throttle), installation (F-16), transient (spool dynamics, actuators),
calibration (how the calibrated constants were obtained) and engine (:class:`F100Engine`,
the object fmus/F100Engine.py wraps).
"""

from .engine import EngineOutput, F100Engine

__all__ = ["F100Engine", "EngineOutput"]
