"""Annular combustor (and afterburner fuel): energy balance with the fuel heating value.

With enthalpies referred to 298.15 K (the heating value's reference temperature) and the
W&F gas model h = h_air + FAR/(1+FAR) h_fuel (F3.26), a stream of W_a kg/s of air at fuel-air
ratio f has enthalpy flux W_a [(1+f) h_air + f h_fuel].  Burning df = W_f / W_a with
combustion efficiency eta gives (Walsh & Fletcher 2004, Chapter 3, combustion temperature
rise by enthalpy balance):

    df (eta LHV - h_air(T_out) - h_fuel(T_out))
        = (1 + f)(h_air(T_out) - h_air(T_in)) + f (h_fuel(T_out) - h_fuel(T_in))

Pressure loss: dP/P = lambda (W sqrt(T)/P)^2, lambda fixed at the design point (the
"pressure loss factor" form, Walsh & Fletcher 2004, Chapter 5, combustor pressure loss).
"""

from __future__ import annotations

from ._jit import jitable
from .gas_properties import LHV_KEROSENE, T_from_h_s, cp_s, h_parts_s


@jitable
def fuel_air_increment_s(T_in, far_in, T_out, eta, lhv=LHV_KEROSENE):
    """Fuel added per unit air mass df [-] to go from T_in to T_out [K] (scalar)."""
    ha_i, hb_i = h_parts_s(T_in)
    ha_o, hb_o = h_parts_s(T_out)
    return ((1.0 + far_in) * (ha_o - ha_i) + far_in * (hb_o - hb_i)) / (eta * lhv - ha_o - hb_o)


@jitable
def burn_fuel_s(T_in, far_in, df, eta, lhv=LHV_KEROSENE, T_guess=1500.0):
    """Exit temperature [K] after adding df kg fuel per kg air at efficiency eta (scalar)."""
    ha_i, hb_i = h_parts_s(T_in)
    far_out = far_in + df
    # total enthalpy per kg air, then per kg gas
    H = (1.0 + far_in) * ha_i + far_in * hb_i + eta * df * lhv
    T = T_guess
    for _ in range(30):
        ha, hb = h_parts_s(T)
        r = (1.0 + far_out) * ha + far_out * hb - H
        # d/dT of ((1+f) ha + f hb) = (1+f) cp_mix
        dT = -r / ((1.0 + far_out) * cp_s(T, far_out))
        T += dT
        if abs(dT) < 1e-9 * T:
            break
    return T


@jitable
def mix_s(W1, T1, f1, W2, T2, f2, T_guess=None):
    """Adiabatic mixing of two streams (W [kg/s], Tt [K], FAR) -> (W, Tt, FAR) (scalar).

    Conserves mass, air, fuel and total enthalpy.
    """
    a1 = W1 / (1.0 + f1)
    a2 = W2 / (1.0 + f2)
    ha1, hb1 = h_parts_s(T1)
    ha2, hb2 = h_parts_s(T2)
    H = a1 * ((1.0 + f1) * ha1 + f1 * hb1) + a2 * ((1.0 + f2) * ha2 + f2 * hb2)
    a = a1 + a2
    f = (a1 * f1 + a2 * f2) / a
    W = W1 + W2
    h = H / W
    T = T_from_h_s(h, f, T_guess if T_guess is not None else (W1 * T1 + W2 * T2) / W)
    return W, T, f
