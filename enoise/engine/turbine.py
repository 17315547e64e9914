"""High- and low-pressure turbines: expansion on enthalpy and entropy.

Expansion (Walsh & Fletcher 2004, F3.23-F3.28):

    phi(T_is) = phi(Tt_in) - R ln PR,   h_out = h_in - eta (h_in - h(T_is))

Off-design, the flow capacity W sqrt(Tt_in)/Pt_in and the adiabatic efficiency eta come
from generic NPSS turbine maps scaled to the design point (:class:`~enoise.engine.maps.
TurbineMap`, data enoise/data/f100/hpt_map_1269.csv and lpt_map_2269.csv), looked up at the
turbine's corrected speed and pressure ratio (off_design.py).
"""

from __future__ import annotations

import math

from ._jit import jitable
from .gas_properties import R_s, T_from_h_s, T_from_phi_s, h_s, phi_s


@jitable
def expand_s(Tt_in, PR, eff, far, T_guess=None):
    """Expansion from Tt_in [K] over total pressure ratio PR = Pt_in/Pt_out > 1 (scalar).

    Returns (Tt_out [K], dh [J/kg], positive specific work extracted).
    """
    h_in = h_s(Tt_in, far)
    phi_out = phi_s(Tt_in, far) - R_s(far) * math.log(PR)
    if T_guess is None:
        T_guess = Tt_in * PR ** -0.25
    T_is = T_from_phi_s(phi_out, far, T_guess)
    dh = eff * (h_in - h_s(T_is, far))
    Tt_out = T_from_h_s(h_in - dh, far, Tt_in - eff * (Tt_in - T_is))
    return Tt_out, dh


@jitable
def pressure_ratio_for_work_s(Tt_in, dh, eff, far, T_guess=None):
    """Pressure ratio that extracts specific work dh [J/kg] at efficiency eff (design mode)."""
    h_in = h_s(Tt_in, far)
    T_is = T_from_h_s(h_in - dh / eff, far, T_guess or Tt_in * 0.75)
    Tt_out = T_from_h_s(h_in - dh, far, T_is)
    PR = math.exp((phi_s(Tt_in, far) - phi_s(T_is, far)) / R_s(far))
    return PR, Tt_out

