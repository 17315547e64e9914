"""Spool dynamics and actuators of the F100 model (transient mode).

States: relative physical spool speeds N1, N2 (1 = design), gas-generator fuel flow W_f
[kg/s], dry-equivalent nozzle throat area A8/A8_design [-] and afterburner lit fraction [-].

    J1 w1d^2 N1 dN1/dt = eta_m P_LPT - P_fan                  (LP spool, power balance)
    J2 w2d^2 N2 dN2/dt = eta_m P_HPT - P_HPC - P_extraction   (HP spool)
    dW_f/dt  = (W_f,cmd - W_f) / tau_fuel                       (fuel metering actuator)
    dA8/dt   = (A8_cmd - A8) / tau_nozzle                       (nozzle actuator)
    dab/dt   = (ab_cmd - ab) / tau_ab                           (augmentor fuel actuator)

(Walsh & Fletcher 2004, Chapter 8, transient performance: shaft power imbalance and polar
moment of inertia.)  W_f,cmd is the steady-state fuel flow of the demanded throttle (the
closed-loop control's target), limited by a ratio-units (W_f/Pt3) acceleration and
deceleration schedule relative to the target's ratio units, the usual surge/flame-out
protection of a fuel control (Walsh & Fletcher 2004, Chapter 8).  Between steps the gas path
is solved quasi-steadily for [R1, R2, BPR, PR_HPT, PR_LPT, T4, Ps_mix] with the speeds and W_f given.
At equilibrium the power surpluses vanish and W_f = W_f,cmd, so the steady state is the
limit of the transient.

Inertias: the F100's rotor inertias are not published in the sources used here;
J1 = 8 kg m2 (3-stage 0.93 m fan + 2-stage LPT) and J2 = 2.5 kg m2 (10-stage HPC + 2-stage
HPT) are engineering estimates (rotor masses of ~250 kg and ~200 kg at radii of gyration
0.18 m and 0.11 m) and are stated as assumptions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .off_design import (I_SURPLUS_HP, I_SURPLUS_LP, SYSTEM_TRANSIENT, GasGenerator,
                         solve_system_with_stations)

_MAX_STEP6 = np.array([0.4, 0.4, 0.3, 0.6, 0.6, 0.15, 0.1])
_LOWER6 = np.array([0.3, 0.3, 0.05, 1.05, 1.02, 0.25, 0.2])
_UPPER6 = np.array([3.3, 3.3, 5.0, 8.0, 8.0, 1.35, 1.2])


@dataclass(frozen=True)
class TransientParameters:
    """Constants of the dynamics (see module docstring for sources)."""

    J1: float = 8.0            # LP spool polar moment of inertia [kg m2] (estimate)
    J2: float = 2.5            # HP spool polar moment of inertia [kg m2] (estimate)
    tau_fuel: float = 0.10     # fuel metering actuator time constant [s] (typical)
    tau_nozzle: float = 0.30   # nozzle actuator time constant [s] (typical)
    tau_ab: float = 0.30       # augmentor fuel actuator time constant [s] (typical)
    ru_accel: float = 1.15     # accel limit: W_f/Pt3 <= ru_accel * (W_f/Pt3)_target
    ru_decel: float = 0.60     # decel limit: W_f/Pt3 >= ru_decel * (W_f/Pt3)_target
    max_substep: float = 0.02  # integration sub-step [s] (explicit Euler)


class SpoolDynamics:
    """Quasi-steady gas path with spool speeds as states (of the installed engine)."""

    def __init__(self, gg: GasGenerator, params: TransientParameters = TransientParameters()):
        self.gg = gg
        self.p = params
        d = gg.design.p
        self.w1 = d.N1_design_rpm * math.pi / 30.0
        self.w2 = d.N2_design_rpm * math.pi / 30.0
        self.x6 = None
        self.J6 = None

    def start(self, x8):
        """Initialise the gas-path unknowns from a converged steady solution x8."""
        self.x6 = np.array([x8[1], x8[3], x8[4], x8[5], x8[6], x8[7], x8[8]])
        self.J6 = None

    def solve_gas_path(self, oc, n1, n2, wf):
        """Solve the 7 flow equations at given speeds and fuel flow.

        Returns (x8, converged, residual, surplus_hp [W], surplus_lp [W], stations dict).
        """
        gg = self.gg
        x6, J6, ok, res, _, r, st = solve_system_with_stations(
            gg, SYSTEM_TRANSIENT, self.x6, self.J6, oc, n1, n2, wf, max_step=_MAX_STEP6,
            lower=_LOWER6, upper=_UPPER6)
        if ok:
            self.x6, self.J6 = x6, J6
        x8 = np.array([st["Nc1"], x6[0], st["Nc2"], x6[1], x6[2], x6[3], x6[4], x6[5], x6[6]])
        return x8, ok, res, r[I_SURPLUS_HP], r[I_SURPLUS_LP], st

    def speed_derivatives(self, n1, n2, surplus_hp, surplus_lp):
        """dN1/dt, dN2/dt [1/s] from the power surpluses (module docstring)."""
        p = self.p
        dn1 = surplus_lp / (p.J1 * self.w1 * self.w1 * max(n1, 0.05))
        dn2 = surplus_hp / (p.J2 * self.w2 * self.w2 * max(n2, 0.05))
        return dn1, dn2


def limited_fuel_command(wf_target, pt3_target, pt3_now, p: TransientParameters):
    """Fuel command after the ratio-units acceleration/deceleration limits [kg/s]."""
    ru = wf_target / pt3_target
    return min(max(wf_target, p.ru_decel * ru * pt3_now), p.ru_accel * ru * pt3_now)
