"""Forced mixer of the bypass (station 16) and core (station 5) streams.

Static-pressure balance at the mixer entry plane (the Kutta condition of the splitter, as
in pyCycle's and GSP's mixer elements): Ps16 = Ps_core, each from the compressible flow
function at the fixed design entry areas A16 and A_core (a choked entry stays at its
critical pressure, see :func:`constant_area_mixer_s`),

    W sqrt(Tt) / (A Pt) = Q(M) = M sqrt(gamma/R) (1 + (gamma-1)/2 M^2)^(-(gamma+1)/(2(gamma-1)))
    Ps = Pt (1 + (gamma-1)/2 M^2)^(-gamma/(gamma-1))

(the isentropic mass-flow parameter and static-pressure relations of a perfect gas, e.g.
Walsh & Fletcher 2004, chapter 3, compressible-flow relations)

with gamma taken at the stream's total temperature (frozen over the small static-dynamic
difference).  Mixed stream: mass, air, fuel and total enthalpy conserved
(:func:`enoise.engine.combustor.mix_s`); mixed-out total pressure from the impulse balance
of a constant-area mixing duct (:func:`constant_area_mixer_s`).
"""

from __future__ import annotations

import math

from ._jit import jitable
from .gas_properties import R_s, gamma_s


@jitable
def flow_function_s(M, g, R):
    """Q(M) = W sqrt(Tt)/(A Pt) [sqrt(K) s/m] for Mach M, gamma g, gas constant R (scalar)."""
    return M * math.sqrt(g / R) * (1.0 + 0.5 * (g - 1.0) * M * M) ** (-0.5 * (g + 1.0) / (g - 1.0))


@jitable
def mach_from_flow_s(q, g, R, M_guess=0.4):
    """Subsonic Mach number with Q(M) = q (Newton; returns at most 1 when q exceeds choking)."""
    M = M_guess
    qmax = flow_function_s(1.0, g, R)
    if q >= qmax:
        return 1.0
    if M <= 0.0 or M >= 1.0:
        M = 0.4
    for _ in range(40):
        k = 1.0 + 0.5 * (g - 1.0) * M * M
        Q = M * math.sqrt(g / R) * k ** (-0.5 * (g + 1.0) / (g - 1.0))
        dQ = Q / M * (1.0 - M * M) / k
        dM = (q - Q) / dQ
        Mn = M + dM
        if Mn >= 1.0:
            Mn = 0.5 * (M + 1.0)
        elif Mn <= 0.0:
            Mn = 0.5 * M
        if abs(Mn - M) < 1e-13:
            return Mn
        M = Mn
    return M


@jitable
def static_pressure_s(Pt, M, g):
    """Ps = Pt (1 + (g-1)/2 M^2)^(-g/(g-1)) [Pa] (scalar)."""
    return Pt * (1.0 + 0.5 * (g - 1.0) * M * M) ** (-g / (g - 1.0))


@jitable
def mach_from_pressure_ratio_s(Pt_over_Ps, g):
    """Mach number from Pt/Ps (isentropic, frozen gamma)."""
    return math.sqrt(max(0.0, 2.0 / (g - 1.0) * (Pt_over_Ps ** ((g - 1.0) / g) - 1.0)))


@jitable
def impulse_s(Ps, A, M, g):
    """Stream impulse Ps A (1 + gamma M^2) [N] of a uniform stream (scalar) (Mattingly,
    Elements of Propulsion, 2006: impulse function I = P A + W V)."""
    return Ps * A * (1.0 + g * M * M)


@jitable
def mixed_out_mach_s(W, Tt, impulse, g, R):
    """Subsonic Mach number of a uniform stream with mass flow W [kg/s], total temperature
    Tt [K] and impulse [N] (scalar); returns 1 when no subsonic stream carries them.

    From W sqrt(R Tt)/impulse = phi(M) = M sqrt(g (1 + (g-1)/2 M^2)) / (1 + g M^2), which is
    quadratic in y = M^2:  (g^2 phi^2 - g(g-1)/2) y^2 + (2 g phi^2 - g) y + phi^2 = 0
    (e.g. Mattingly, Elements of Propulsion, 2006, the constant-area mixer).
    """
    phi2 = W * W * R * Tt / (impulse * impulse)
    a = g * g * phi2 - 0.5 * g * (g - 1.0)
    b = 2.0 * g * phi2 - g
    disc = b * b - 4.0 * a * phi2
    if disc <= 0.0:
        return 1.0
    y = 2.0 * phi2 / (-b + math.sqrt(disc))   # the smaller root, written without cancellation
    return math.sqrt(y) if y < 1.0 else 1.0


@jitable
def constant_area_mixer_s(A16, Pt16, Tt16, A5, Pt5, Tt5, far5, Ps, W6, Tt6, far6):
    """Mixed-out total pressure Pt6 [Pa] and Mach number M6 of a constant-area mixer (scalar).

    Conservation of mass, energy (W6, Tt6, far6 from combustor.mix_s) and impulse over the
    mixing duct of area A6 = A16 + A5, without wall friction (Mattingly, Elements of
    Propulsion, 2006, the constant-area mixer of the mixed-flow turbofan):

        Ps6 A6 (1 + g6 M6^2) = Ps16 A16 (1 + g16 M16^2) + Ps5 A5 (1 + g5 M5^2)

    Each entry stream is at the common static pressure Ps (the Kutta condition at the
    splitter) unless it is choked, when its entry plane is at its critical pressure
    Pt/((g+1)/2)^(g/(g-1)) > Ps and M = 1 (an under-expanded bypass at high-ram idle).
    The mixing loss (the entropy rise of mixing two streams of different velocity and
    temperature) follows from the balance: at the design point Pt6 is 1.4 % below the
    mass-weighted mean of the entry total pressures.
    """
    impulse = 0.0
    for A, Pt, Tt, far in ((A16, Pt16, Tt16, 0.0), (A5, Pt5, Tt5, far5)):
        g = gamma_s(Tt, far)
        p_star = Pt * (0.5 * (g + 1.0)) ** (-g / (g - 1.0))
        p = Ps if Ps > p_star else p_star
        M = mach_from_pressure_ratio_s(Pt / p, g) if Pt > p else 0.0
        impulse += impulse_s(p, A, M, g)
    g6, R6 = gamma_s(Tt6, far6), R_s(far6)
    M6 = mixed_out_mach_s(W6, Tt6, impulse, g6, R6)
    Ps6 = impulse / ((A16 + A5) * (1.0 + g6 * M6 * M6))
    return Ps6 * (1.0 + 0.5 * (g6 - 1.0) * M6 * M6) ** (g6 / (g6 - 1.0)), M6
