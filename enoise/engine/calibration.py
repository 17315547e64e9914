"""How the calibrated constants of the F100 model were obtained (reproducible).

Each function solves for one constant so that the model hits one published figure, holding
every other constant at its stated value; the values carried in the parameter dataclasses
are these results rounded.  Run ``python -m enoise.engine.calibration`` to repeat.

| constant                              | target (source)                                        |
|---------------------------------------|--------------------------------------------------------|
| F100Parameters.cool_hpt               | 64.9 kN uninstalled dry SLS (Fenrich 2015 table)       |
| F100Parameters.Tt7_max                | 105.72 kN uninstalled max AB SLS (Fenrich 2015 table)  |
| F100Parameters.ab_eff                 | SFC 2.1 lb/(lbf h) uninstalled max AB SLS (Fenrich)    |
| F100Parameters.T4_max                 | S&L military lapse at Mach 0.6-0.8 sea level (round    |
|                                       | value chosen, no solver; stated in cycle.py)           |
| F16Installation.recovery_static       | 12,680 lbf installed military SLS (Stevens & Lewis)    |
| ThrottleSchedule.nc1_idle             | 1,060 lbf installed idle SLS (Stevens & Lewis)         |
| ThrottleSchedule.burner_pressure_min  | 1,500 lbf installed idle at 40,000 ft static (S&L)     |
| ThrottleSchedule.nc1_max              | chosen from {1.0, 1.06} against the S&L military lapse |
|                                       | at 20-40 kft (no solver; stated in schedules.py)       |

Re-run after every change of the cycle's physics (last: scaled HPT/LPT maps and the
impulse mixer).  The idle bracket starts at Nc1 = 0.47 (at 0.45 the LPT leaves its map's
speed range).
"""

from __future__ import annotations

from dataclasses import replace

from scipy.optimize import brentq

from ..atmosphere import state
from .cycle import F100Parameters, design_point
from .engine import F100Engine
from .installation import F16Installation
from .schedules import ThrottleSchedule

from ..constants import LBF  # pound-force [N]
SLS = dict(mach=0.0, altitude=0.0, p_amb=101325.0, T_amb=288.15)


def calibrate_cool_hpt(p=F100Parameters(), target=64.9e3):
    return brentq(lambda c: design_point(replace(p, cool_hpt=c)).state["thrust"] - target, 0.14, 0.19,
                  xtol=1e-7)


def calibrate_tt7_max(p=F100Parameters(), target=105.72e3):
    def f(T):
        return F100Engine(params=replace(p, Tt7_max=T)).steady(1.0, **SLS).thrust_uninstalled - target
    return brentq(f, 1800.0, 2050.0, xtol=1e-3)


def calibrate_ab_eff(p=F100Parameters(), target=2.1):
    def sfc(eta):
        e = F100Engine(params=replace(p, ab_eff=eta))
        un = e._steady_branch(e.uninstalled, 1.0, 0.0, 101325.0, 288.15)[0]
        return (un["Wf"] + un["Wf_ab"]) / un["Fn"] * 3600.0 * 9.80665
    return brentq(lambda eta: sfc(eta) - target, 0.75, 0.9, xtol=1e-5)


def calibrate_recovery_static(p=F100Parameters(), inst=F16Installation(), target=12680 * LBF):
    def f(s):
        return F100Engine(params=p, installation=replace(inst, recovery_static=s)).steady(
            0.77, **SLS, uninstalled=False).thrust - target
    return brentq(f, 0.80, 0.99, xtol=1e-6)


def calibrate_idle(p=F100Parameters(), inst=F16Installation(), sched=ThrottleSchedule(),
                   target=1060 * LBF):
    def f(n):
        e = F100Engine(params=p, installation=inst, schedule=replace(sched, nc1_idle=n))
        return e.steady(0.0, **SLS, uninstalled=False).thrust - target
    return brentq(f, 0.47, 0.62, xtol=1e-6)


def calibrate_burner_pressure_min(p=F100Parameters(), inst=F16Installation(),
                                  sched=ThrottleSchedule(), target=1500 * LBF):
    T, pa, _, _ = state(12192.0)

    def f(pmin):
        e = F100Engine(params=p, installation=inst, schedule=replace(sched, burner_pressure_min=pmin))
        return e.steady(0.0, 0.0, 12192.0, float(pa), float(T), uninstalled=False).thrust - target
    return brentq(f, 2.0e5, 4.0e5, xtol=1.0)


if __name__ == "__main__":  # pragma: no cover
    c = calibrate_cool_hpt()
    print("cool_hpt", c)
    print("Tt7_max", calibrate_tt7_max())
    print("ab_eff", calibrate_ab_eff())
    print("recovery_static", calibrate_recovery_static())
    print("nc1_idle", calibrate_idle())
    print("burner_pressure_min", calibrate_burner_pressure_min())
