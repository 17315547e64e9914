"""Power-lever (throttle) schedules of the F100 model.

Throttle convention of the Stevens & Lewis F-16 model (Aircraft Control and Simulation,
2nd ed., 2003, engine model: 0 = idle, 0.77 = military, 1.0 = maximum afterburner).

Dry range 0..0.77 (u = throttle/0.77): the control demands a corrected fan speed
    Nc1_cmd = Nc1_idle + (Nc1_mil - Nc1_idle) u^k,
    Nc1_mil = min(N1_max / sqrt(Tt2/288.15 K), Nc1_max)
and schedules the nozzle throat open towards ground idle,
    A8/A8_design = 1 + (A8_idle - 1)(1 - u)^2 [max(0, 1 - M0/M_fade) max(0, 1 - h/h_fade)]^2,
with T4 <= T4_max as the maximum-fuel limit (the DEEC's fan-speed / nozzle-area /
FTIT-limit structure, Fenrich 2015 after Childre 1989).

Idle is the lowest fuel flow that satisfies every minimum-fuel limit of the control
(off_design.select_control), so it is not one fan speed but the highest of:
    the ground-idle fan speed Nc1_idle         (CALIBRATED: S&L idle 1,060 lbf at SLS),
    the minimum burner pressure Pt3 >= Pt3_min  (CALIBRATED: S&L idle 1,500 lbf at
                                                 40,000 ft static; it raises the idle with
                                                 altitude, a combustor-stability limit),
    the fan R-line <= 2.5                       (choke side of the map).
With one S&L point calibrated per limit, the installed idle (with the inlet spillage drag
of installation.py and the impulse mixer of mixer.py) follows the S&L idle table from
-2,700 to +1,500 lbf within 0.45 of the SLS idle thrust at every point Mach 0-0.8 x
0-40,000 ft (tests/physics/engine/test_off_design.py prints the table).
The ground-idle nozzle opening A8_idle, its fade-out and the shape exponent k are stated
assumptions (see the dataclass).

Augmented range 0.77..1.0: the gas generator stays at military; the afterburner's lit
fraction is (throttle - 0.77)/0.23 and its exit temperature is scheduled linearly from the
mixed-flow temperature to Tt7_max.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelRangeError

#: Throttle of military (maximum dry) power.
THROTTLE_MILITARY = 0.77


@dataclass(frozen=True)
class ThrottleSchedule:
    """Constants of the throttle schedules (see module docstring)."""

    nc1_idle: float = 0.4864   # idle corrected fan speed: CALIBRATED to S&L idle 1060 lbf SLS
    a8_idle: float = 1.40      # ground-idle throat area / design: assumption (the F100 nozzle opens
                               #   at ground idle, keeping the fan away from surge)
    mach_fade: float = 0.4     # flight Mach number above which the idle opening is gone: assumption
    altitude_fade: float = 3000.0  # altitude [m] above which the idle opening is gone: assumption
    exponent: float = 0.70     # shape of the fan-speed demand (see module docstring)
    n1_max: float = 1.0        # physical fan speed at military / design: assumption (100 % mechanical)
    nc1_max: float = 1.06      # corrected fan-speed limit / design: CHOSEN (1.0 and 1.06 tried) against
                               #   the S&L military lapse at 20-40 kft; inside the map (<= 1.1)
    burner_pressure_min: float = 297197.0  # minimum burner (HPC exit) total pressure [Pa]: CALIBRATED to
                                           #   the S&L idle thrust at 40,000 ft static (1,500 lbf)

    def check(self, throttle):
        """throttle as float or array; ModelRangeError outside 0..1 (NaN included)."""
        if type(throttle) is float:   # scalar fast path (the engine's per-step calls)
            if not 0.0 <= throttle <= 1.0:
                raise ModelRangeError(f"throttle {throttle} outside 0..1")
            return throttle
        t = np.asarray(throttle, dtype=float)
        if not np.all(np.isfinite(t)) or np.any(t < 0.0) or np.any(t > 1.0):
            raise ModelRangeError(f"throttle {throttle} outside 0..1")
        return t

    def dry_fraction(self, throttle):
        """u = min(throttle, 0.77)/0.77 [-]."""
        t = self.check(throttle)
        if type(t) is float:
            return min(t, THROTTLE_MILITARY) / THROTTLE_MILITARY
        return np.minimum(t, THROTTLE_MILITARY) / THROTTLE_MILITARY

    def military_fan_speed(self, Tt2):
        """Corrected fan speed at military power [-]: physical speed n1_max, at most nc1_max."""
        return min(self.n1_max / (Tt2 / 288.15) ** 0.5, self.nc1_max)

    def fan_speed_demand(self, throttle, Tt2=288.15):
        """Corrected fan speed demand Nc1_cmd [-] (1 = design) for throttle 0..1."""
        u = self.dry_fraction(throttle)
        nm = self.military_fan_speed(Tt2)
        return self.nc1_idle + (nm - self.nc1_idle) * u ** self.exponent

    def nozzle_area_demand(self, throttle, mach=0.0, altitude=0.0):
        """Dry throat area relative to design [-]: opened towards ground idle, the opening
        fading out with flight Mach number and altitude (gone above mach_fade or
        altitude_fade: ground idle only)."""
        u = self.dry_fraction(throttle)
        fade = (max(0.0, 1.0 - float(mach) / self.mach_fade)
                * max(0.0, 1.0 - float(altitude) / self.altitude_fade)) ** 2
        return 1.0 + (self.a8_idle - 1.0) * (1.0 - u) ** 2 * fade

    def afterburner_fraction(self, throttle):
        """Lit fraction of the afterburner, (throttle - 0.77)/0.23 clipped to 0..1 [-]."""
        t = self.check(throttle)
        f = (t - THROTTLE_MILITARY) / (1.0 - THROTTLE_MILITARY)
        if type(t) is float:
            return min(max(f, 0.0), 1.0)
        return np.clip(f, 0.0, 1.0)
