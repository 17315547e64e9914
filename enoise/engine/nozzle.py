"""Variable convergent-divergent exhaust nozzle and the fully expanded jet.

Throat flow (station 8), with gamma frozen at the nozzle-entry total temperature:

    W8 = C_D A8 Pt Q(M8) / sqrt(Tt),  M8 = 1 when Pt/p_amb >= ((gamma+1)/2)^(gamma/(gamma-1)),
    otherwise M8 from Pt/p_amb (isentropic)

Fully expanded jet (what jet-noise methods take): isentropic expansion to ambient pressure on
the entropy function, phi(T_is) = phi(Tt) - R ln(Pt/p_amb), V_is = sqrt(2 (h(Tt) - h(T_is))),
with the velocity coefficient C_V: V_j = C_V V_is and static temperature from the energy
equation h(T_j) = h(Tt) - V_j^2/2 (Walsh & Fletcher 2004, Chapter 5, nozzle C_D and C_V;
gas properties F3.23-F3.28).  rho_j = p_amb/(R T_j), A_j = W/(rho_j V_j), M_j = V_j/a(T_j).

Exit (station 9) of the variable C-D nozzle: the exit area follows the throat so that the
flow is fully expanded, A9/A8 = (A/A*)(M9 ideal), limited to A9/A8 <= area_ratio_max
(F100 nozzle exit-to-throat ratio 1.4, Fenrich 2015, measured from a P&W drawing); beyond it
the jet leaves under-expanded with exit pressure p9 > p_amb from the supersonic area-Mach
relation and gross thrust F_g = W V9 + (p9 - p_amb) A9.  Unchoked: A9 = A8, p9 = p_amb.
"""

from __future__ import annotations

import math

from ..errors import ModelRangeError
from ._jit import jitable, kernel
from .gas_properties import T_MAX, T_MIN, R_s, T_from_h_s, T_from_phi_s, gamma_s, h_s, phi_s
from .mixer import flow_function_s, mach_from_pressure_ratio_s


@jitable
def critical_pressure_ratio_s(g):
    """Pt/p at M = 1, ((g+1)/2)^(g/(g-1)) (scalar)."""
    return (0.5 * (g + 1.0)) ** (g / (g - 1.0))


@jitable
def throat_flow_s(A8, Pt, Tt, far, p_amb, Cd):
    """Mass flow [kg/s] through the throat of area A8 [m2] (scalar, see module docstring)."""
    g = gamma_s(Tt, far)
    R = R_s(far)
    npr = Pt / p_amb
    if npr >= critical_pressure_ratio_s(g):
        M = 1.0
    elif npr > 1.0:
        M = mach_from_pressure_ratio_s(npr, g)
    else:
        M = 0.0
    return Cd * A8 * Pt * flow_function_s(M, g, R) / math.sqrt(Tt)


@jitable
def area_ratio_s(M, g):
    """Isentropic A/A* at Mach M (frozen gamma)."""
    return (1.0 / M) * ((2.0 / (g + 1.0)) * (1.0 + 0.5 * (g - 1.0) * M * M)) ** (0.5 * (g + 1.0) / (g - 1.0))


@jitable
def supersonic_mach_from_area_ratio_s(ar, g):
    """Supersonic root of A/A*(M) = ar (Newton on ln A/A*)."""
    M = 1.0 + 1.2 * math.sqrt(ar - 1.0) + 0.1
    for _ in range(50):
        f = math.log(area_ratio_s(M, g)) - math.log(ar)
        k = 1.0 + 0.5 * (g - 1.0) * M * M
        df = -1.0 / M + (g + 1.0) * M / (2.0 * k)
        dM = -f / df
        M += dM
        if M < 1.0000001:
            M = 1.0000001
        if abs(dM) < 1e-12:
            break
    return M


@jitable
def expand_to_pressure_s(Tt, Pt, far, p, Cv):
    """Velocity [m/s] and static temperature [K] after expansion Pt -> p with coefficient Cv."""
    R = R_s(far)
    ht = h_s(Tt, far)
    T_is = T_from_phi_s(phi_s(Tt, far) - R * math.log(Pt / p), far, Tt * (p / Pt) ** 0.25)
    V_is = math.sqrt(max(0.0, 2.0 * (ht - h_s(T_is, far))))
    V = Cv * V_is
    T = T_from_h_s(ht - 0.5 * V * V, far, T_is)
    return V, T


def exhaust_s(W, Tt, Pt, far, p_amb, A8, Cv, area_ratio_max):
    """Nozzle exit and fully expanded jet (scalar).

    Returns
    -------
    dict with gross_thrust [N], jet_velocity [m/s], jet_T_static [K], jet_Mach [-],
    jet_density [kg/m3], jet_area [m2], nozzle_exit_area [m2], nozzle_exit_pressure [Pa],
    nozzle_pressure_ratio [-], choked (bool).

    The arithmetic runs compiled (:func:`_exhaust_compiled`, the gas-property inversions
    included: about a tenth of the time of the same functions in Python).
    """
    npr = Pt / p_amb
    if npr <= 1.0:
        raise ModelRangeError(f"nozzle pressure ratio {npr:.4f} <= 1: no forward flow")
    Fg, Vj, Tj, M_j, rho_j, A_j, A9, p9, choked = _exhaust_compiled(W, Tt, Pt, far, p_amb, A8,
                                                                     Cv, area_ratio_max)
    if not (T_MIN <= Tj <= T_MAX):
        raise ModelRangeError(f"jet static temperature {Tj:.1f} K outside {T_MIN:.0f}..{T_MAX:.0f} K")
    return {"gross_thrust": Fg, "jet_velocity": Vj, "jet_T_static": Tj, "jet_Mach": M_j,
            "jet_density": rho_j, "jet_area": A_j, "nozzle_exit_area": A9,
            "nozzle_exit_pressure": p9, "nozzle_pressure_ratio": npr, "choked": bool(choked)}


@jitable
def exhaust_values_s(W, Tt, Pt, far, p_amb, A8, Cv, area_ratio_max):
    """The values of :func:`exhaust_s` (Pt > p_amb): (gross thrust, V_j, T_j, M_j, rho_j, A_j,
    A9, p9, choked) (module docstring)."""
    R = R_s(far)
    g = gamma_s(Tt, far)
    npr = Pt / p_amb
    Vj, Tj = expand_to_pressure_s(Tt, Pt, far, p_amb, Cv)
    rho_j = p_amb / (R * Tj)
    A_j = W / (rho_j * Vj)
    M_j = Vj / math.sqrt(gamma_s(Tj, far) * R * Tj)
    choked = npr >= critical_pressure_ratio_s(g)
    if not choked:
        A9, p9, Fg = A8, p_amb, W * Vj
    else:
        M_ideal = mach_from_pressure_ratio_s(npr, g)
        ar_ideal = area_ratio_s(M_ideal, g)
        if ar_ideal <= area_ratio_max:
            A9, p9, Fg = A8 * ar_ideal, p_amb, W * Vj
        else:
            A9 = A8 * area_ratio_max
            M9 = supersonic_mach_from_area_ratio_s(area_ratio_max, g)
            p9 = Pt * (1.0 + 0.5 * (g - 1.0) * M9 * M9) ** (-g / (g - 1.0))
            V9, _ = expand_to_pressure_s(Tt, Pt, far, p9, Cv)
            Fg = W * V9 + (p9 - p_amb) * A9
    return Fg, Vj, Tj, M_j, rho_j, A_j, A9, p9, choked


_exhaust_compiled = kernel(exhaust_values_s)
