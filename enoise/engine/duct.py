"""Ducts (bypass duct, inter-turbine and jet-pipe ducts): total-pressure loss.

dP/P = lambda (W sqrt(Tt)/Pt)^2 with lambda set from the design-point loss, i.e.
dP/P = dP/P_design (Q / Q_design)^2 where Q is the inlet corrected flow (Walsh & Fletcher
2004, Chapter 5, duct pressure loss scaling with the square of the inlet flow function).
Adiabatic: total temperature unchanged.
"""

from __future__ import annotations

import math

from ._jit import jitable


@jitable
def loss_factor(dp_design, W, Tt, Pt):
    """Loss factor lambda = (dP/P)_design / (W sqrt(Tt)/Pt)^2_design [(Pa/(kg/s))^2/K]."""
    q = W * math.sqrt(Tt) / Pt
    return dp_design / (q * q)


@jitable
def duct_s(lam, W, Tt, Pt):
    """Exit total pressure [Pa] of a duct with loss factor lam (scalar)."""
    q = W * math.sqrt(Tt) / Pt
    return Pt * (1.0 - lam * q * q)
