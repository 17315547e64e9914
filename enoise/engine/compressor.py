"""Fan and high-pressure compressor: compression on enthalpy and entropy.

For a total pressure ratio PR and adiabatic efficiency eta (from the scaled map, see
:mod:`enoise.engine.maps`):

    phi(T_is) = phi(Tt_in) + R ln PR                 (isentropic end state, W&F F3.28)
    h_out     = h_in + (h(T_is) - h_in) / eta          (definition of adiabatic efficiency)

References: Walsh & Fletcher, Gas Turbine Performance, 2nd ed., 2004, Chapter 5 (compressor
efficiency definitions) and F3.23-F3.28 (gas properties).
The F100-PW-220 has a 3-stage fan and a 10-stage HPC (Fenrich 2015, from Jane's); both are
represented by one map each, the fan map feeding core and bypass streams at the same
pressure ratio (a common 0-D simplification for low-bypass fans).
"""

from __future__ import annotations

import math

from ._jit import jitable
from .gas_properties import R_s, T_from_h_s, T_from_phi_s, cp_s, h_s, phi_s


@jitable
def compress_s(Tt_in, PR, eff, far=0.0, T_guess=None):
    """Compression from Tt_in [K] over total pressure ratio PR at efficiency eff (scalar).

    Returns
    -------
    Tt_out : float
        Exit total temperature [K].
    dh : float
        Specific work h_out - h_in [J/kg].
    """
    h_in = h_s(Tt_in, far)
    phi_out = phi_s(Tt_in, far) + R_s(far) * math.log(PR)
    if T_guess is None:
        T_guess = Tt_in * PR ** 0.2857
    T_is = T_from_phi_s(phi_out, far, T_guess)
    dh = (h_s(T_is, far) - h_in) / eff
    Tt_out = T_from_h_s(h_in + dh, far, T_is + (T_is - Tt_in) * (1.0 / eff - 1.0))
    return Tt_out, dh


def corrected_flow(W, Tt, Pt):
    """Corrected flow W sqrt(Tt/288.15 K) / (Pt/101325 Pa) [kg/s]."""
    return W * math.sqrt(Tt / 288.15) / (Pt / 101325.0)


@jitable
def polytropic_efficiency_s(Tt_in, Tt_out, PR, far=0.0):
    """Polytropic efficiency R ln PR / (phi(Tt_out) - phi(Tt_in)) [-] (W&F F5.1.x form)."""
    return R_s(far) * math.log(PR) / (phi_s(Tt_out, far) - phi_s(Tt_in, far))


__all__ = ["compress_s", "corrected_flow", "polytropic_efficiency_s", "cp_s"]
