"""Free stream and engine inlet: total conditions and ram recovery.

Free-stream total state from the real-gas energy equation h(Tt0) = h(T0) + V0^2/2 and the
isentropic relation on the entropy function, Pt0 = p0 exp((phi(Tt0) - phi(T0)) / R)
(Walsh & Fletcher 2004, F3.23-F3.28 applied to a stagnation process).

Ram recovery of an ideal (test-stand / specification) inlet: MIL-E-5008B,
    eta_R = 1                             for M0 <= 1
    eta_R = 1 - 0.075 (M0 - 1)^1.35        for 1 < M0 < 5
(as quoted e.g. in Mattingly, Heiser & Pratt, Aircraft Engine Design, 2nd ed., eq. 4.12a).
The installed F-16 inlet losses are in :mod:`enoise.engine.installation`.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ModelRangeError
from ._jit import jitable, kernel
from .gas_properties import R_s, T_from_h_s, gamma_s, h_s, phi_s


def ram_recovery_mil_e_5008b(mach):
    """MIL-E-5008B inlet total-pressure recovery [-] for flight Mach number mach (0..5)."""
    m = np.asarray(mach, dtype=float)
    if not np.all(np.isfinite(m)) or np.any(m < 0.0) or np.any(m >= 5.0):
        raise ModelRangeError(f"Mach {mach} outside MIL-E-5008B range 0..5")
    return np.where(m <= 1.0, 1.0, 1.0 - 0.075 * np.abs(m - 1.0) ** 1.35)


def ram_recovery_s(mach):
    """Scalar kernel of :func:`ram_recovery_mil_e_5008b`."""
    return 1.0 if mach <= 1.0 else 1.0 - 0.075 * (mach - 1.0) ** 1.35


@jitable
def freestream_total(T0, p0, mach):
    """Free-stream total temperature [K], total pressure [Pa] and speed [m/s] (scalar).

    Parameters
    ----------
    T0, p0 : float
        Ambient static temperature [K] and pressure [Pa].
    mach : float
        Flight Mach number [-] (0..2).
    """
    R = R_s(0.0)
    V0 = mach * math.sqrt(gamma_s(T0, 0.0) * R * T0)
    Tt0 = T_from_h_s(h_s(T0, 0.0) + 0.5 * V0 * V0, 0.0, T0 * (1.0 + 0.2 * mach * mach))
    Pt0 = p0 * math.exp((phi_s(Tt0, 0.0) - phi_s(T0, 0.0)) / R)
    return Tt0, Pt0, V0


@kernel
def freestream_total_compiled(T0, p0, mach):
    """:func:`freestream_total` compiled: for Python callers one call instead of the Python
    arithmetic of its gas-property look-ups and Newton iteration (the same operations)."""
    return freestream_total(T0, p0, mach)
