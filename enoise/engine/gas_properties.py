"""Thermodynamic properties of dry air and kerosene combustion products.

Polynomial fits of Walsh & Fletcher, *Gas Turbine Performance*, 2nd ed. (Blackwell, 2004),
Chapter 3, Formula F3.23 (specific heat), with the enthalpy (F3.26) and entropy function
(F3.28) obtained by integrating it:

    cp  = A0 + A1 TZ + ... + A8 TZ^8 + FAR/(1+FAR) (B0 + B1 TZ + ... + B7 TZ^7)      [kJ/(kg K)]
    h   = A0 TZ + A1/2 TZ^2 + ... + A8/9 TZ^9 + A9
          + FAR/(1+FAR) (B0 TZ + B1/2 TZ^2 + ... + B7/8 TZ^8 + B8)                    [MJ/kg]
    phi = A0 ln TZ + A1 TZ + A2/2 TZ^2 + ... + A8/8 TZ^8 + A10
          + FAR/(1+FAR) (B0 ln TZ + B1 TZ + ... + B7/7 TZ^7 + B9)                      [kJ/(kg K)]

with TZ = T / 1000 K and FAR the fuel-air ratio of the products of kerosene combustion.
The coefficients were checked against two independent public transcriptions
(a Python gas-turbine library and a Simulink engine model found through the project's search
tool; they agree with the values below for A; B1 = 8.747481 is the value of the Python copy).
Valid range quoted by Walsh & Fletcher: 200..2000 K; this module accepts 200..2200 K (the
afterburner's hottest state) and raises ModelRangeError outside.

Compressions and expansions are computed exactly on h and s: the isentropic end state
solves phi(T2s) = phi(T1) + R ln(P2/P1) (entropy function at constant FAR), not with a
constant gamma.

Gas constant: from the stoichiometry of a C12H23 Jet-A surrogate burning in dry air
(molar mass 28.9647 kg/kmol): each kmol of CH_y adds y/4 kmol of products, so
R(FAR) = Ru (1/M_air + FAR (y/4)/M_CHy) / (1 + FAR), y = 23/12.  The change from air is
below 0.1 % at stoichiometric FAR (Walsh & Fletcher, F3.24, give the same order of change).

Fuel lower heating value: 43.124 MJ/kg for kerosene (Walsh & Fletcher 2004, Chapter 3,
the reference LHV used with F3.23); Jet-A minimum 42.8 MJ/kg (ASTM D1655).  Enthalpies are
referred to 298.15 K, the reference temperature of the heating value, so that the
combustor energy balance is W_in h(T_in) + eta W_f LHV = W_out h(T_out).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ModelRangeError
from ._jit import jitable, overload

#: Walsh & Fletcher F3.23 coefficients for dry air, A0..A8 (cp), A9 (h), A10 (phi).
A_AIR = (0.992313, 0.236688, -1.852148, 6.083152, -8.893933, 7.097112,
         -3.234725, 0.794571, -0.081873, 0.422178, 0.001053)
#: Walsh & Fletcher F3.23 correction for kerosene combustion products, B0..B7 (cp), B8 (h), B9 (phi).
B_KEROSENE = (-0.718874, 8.747481, -15.863157, 17.254096, -10.233795, 3.081778,
              -0.361112, -0.003919, 0.0555930, -0.0016079)

#: Universal gas constant [J/(kmol K)].
R_UNIVERSAL = 8314.462618
#: Molar mass of dry air [kg/kmol].
M_AIR = 28.9647
#: Hydrogen-to-carbon ratio of the C12H23 Jet-A surrogate [-].
Y_HC = 23.0 / 12.0
#: Molar mass of CH_y [kg/kmol].
M_CHY = 12.011 + 1.008 * Y_HC
#: Fuel lower heating value [J/kg] (Walsh & Fletcher 2004, kerosene).
LHV_KEROSENE = 43.124e6
#: Stoichiometric fuel-air ratio of CH_y in air (21 % O2 by volume, per kmol air 0.2095 O2).
FAR_STOICHIOMETRIC = 0.2095 / (1.0 + Y_HC / 4.0) * M_CHY / M_AIR
#: Reference temperature of the enthalpies [K].
T_REF = 298.15
#: Validity range of the polynomials accepted here [K].
T_MIN, T_MAX = 200.0, 2200.0

_A = A_AIR
_B = B_KEROSENE
# Integrated coefficients (per TZ power) for the enthalpy [MJ/kg] ...
_HA = tuple(_A[i] / (i + 1) for i in range(9))
_HB = tuple(_B[i] / (i + 1) for i in range(8))
# ... and for the polynomial part of the entropy function [kJ/(kg K)], powers TZ^1..TZ^8.
_SA = tuple(_A[i] / i for i in range(1, 9))
_SB = tuple(_B[i] / i for i in range(1, 8))


def _cp_air_tz(tz):
    a = _A
    return a[0] + tz * (a[1] + tz * (a[2] + tz * (a[3] + tz * (a[4] + tz * (a[5] + tz * (
        a[6] + tz * (a[7] + tz * a[8])))))))


def _cp_fuel_tz(tz):
    b = _B
    return b[0] + tz * (b[1] + tz * (b[2] + tz * (b[3] + tz * (b[4] + tz * (b[5] + tz * (
        b[6] + tz * b[7]))))))


def _h_air_tz(tz):
    c = _HA
    return tz * (c[0] + tz * (c[1] + tz * (c[2] + tz * (c[3] + tz * (c[4] + tz * (c[5] + tz * (
        c[6] + tz * (c[7] + tz * c[8]))))))))


def _h_fuel_tz(tz):
    c = _HB
    return tz * (c[0] + tz * (c[1] + tz * (c[2] + tz * (c[3] + tz * (c[4] + tz * (c[5] + tz * (
        c[6] + tz * c[7])))))))


def _s_air_poly(tz):
    c = _SA
    return tz * (c[0] + tz * (c[1] + tz * (c[2] + tz * (c[3] + tz * (c[4] + tz * (c[5] + tz * (
        c[6] + tz * c[7])))))))


def _s_fuel_poly(tz):
    c = _SB
    return tz * (c[0] + tz * (c[1] + tz * (c[2] + tz * (c[3] + tz * (c[4] + tz * (
        c[5] + tz * c[6]))))))


_TZ_REF = T_REF / 1000.0
_H_AIR_REF = _h_air_tz(_TZ_REF)
_H_FUEL_REF = _h_fuel_tz(_TZ_REF)



# --------------------------------------------------------------------------------------------
# Fast scalar kernels used by the cycle's inner loop (floats in, floats out, no checks).
# --------------------------------------------------------------------------------------------


# Tabulated kernels: the polynomials above sampled every 1 K from T_MIN to T_MAX and
# interpolated by cubic Hermite polynomials that use the exact derivatives (cp for h, cp/T for
# phi).  The interpolation error is below 1e-10 of the value (checked in the tests), and the
# kernels are 2-3 times faster than evaluating the degree-9 polynomials.  The kernels are
# plain Python for Python callers and compiled into the matching kernels (_jit.jitable).  The
# table has one row per 1 K cell with 16 coefficients: h_air, h_fuel, phi_air, phi_fuel, each
# (f0, f0', c2, c3) of the cell polynomial in the cell's local variable t = T - T_cell [K].
_NT = int(T_MAX - T_MIN) + 1


def _build_tables():
    ha, hb, ca, cb, pa, pb = [], [], [], [], [], []
    for i in range(_NT):
        T = T_MIN + i
        tz = T * 1e-3
        ha.append(1e6 * (_h_air_tz(tz) - _H_AIR_REF))
        hb.append(1e6 * (_h_fuel_tz(tz) - _H_FUEL_REF))
        ca.append(1e3 * _cp_air_tz(tz))
        cb.append(1e3 * _cp_fuel_tz(tz))
        ln_tz = math.log(tz)
        pa.append(1e3 * (_A[0] * ln_tz + _s_air_poly(tz) + _A[10]))
        pb.append(1e3 * (_B[0] * ln_tz + _s_fuel_poly(tz) + _B[9]))
    rows = []
    for i in range(_NT - 1):
        T0, T1 = T_MIN + i, T_MIN + i + 1
        r = []
        for f, d0, d1 in ((ha, ca[i], ca[i + 1]), (hb, cb[i], cb[i + 1]),
                          (pa, ca[i] / T0, ca[i + 1] / T1), (pb, cb[i] / T0, cb[i + 1] / T1)):
            f0, f1 = f[i], f[i + 1]
            r += [f0, d0, 3.0 * (f1 - f0) - 2.0 * d0 - d1, 2.0 * (f0 - f1) + d0 + d1]
        rows.append(r)
    return np.array(rows)


_TAB = _build_tables()
_TAB_ROWS = tuple(tuple(row) for row in _TAB.tolist())
_IMAX = _NT - 2


def _row(i):
    """Coefficients of table cell i: a tuple for Python callers (fast indexing), an array row
    in compiled code (the overload below)."""
    return _TAB_ROWS[i]


@overload(_row)
def _row_compiled(i):
    def impl(i):
        return _TAB[i]
    return impl


@jitable
def _hcp_tab(T, x):
    """(h, cp) of the tabulated Hermite kernel, x = FAR/(1+FAR)."""
    u = T - T_MIN
    i = int(u)
    if i < 0:
        i = 0
    elif i > _IMAX:
        i = _IMAX
    t = u - i
    r = _row(i)
    h = (r[0] + t * (r[1] + t * (r[2] + t * r[3]))) + x * (r[4] + t * (r[5] + t * (r[6] + t * r[7])))
    c = (r[1] + t * (2.0 * r[2] + 3.0 * t * r[3])) + x * (r[5] + t * (2.0 * r[6] + 3.0 * t * r[7]))
    return h, c


@jitable
def _phicp_tab(T, x):
    """(phi, cp) of the tabulated Hermite kernel, x = FAR/(1+FAR)."""
    u = T - T_MIN
    i = int(u)
    if i < 0:
        i = 0
    elif i > _IMAX:
        i = _IMAX
    t = u - i
    r = _row(i)
    p = (r[8] + t * (r[9] + t * (r[10] + t * r[11]))) + x * (r[12] + t * (r[13] + t * (r[14] + t * r[15])))
    c = T * ((r[9] + t * (2.0 * r[10] + 3.0 * t * r[11])) + x * (r[13] + t * (2.0 * r[14] + 3.0 * t * r[15])))
    return p, c


@jitable
def cp_s(T, far):
    """Specific heat at constant pressure [J/(kg K)], scalar kernel of :func:`cp`."""
    return _hcp_tab(T, far / (1.0 + far))[1]


@jitable
def h_s(T, far):
    """Specific enthalpy referred to 298.15 K [J/kg], scalar kernel of :func:`enthalpy`."""
    return _hcp_tab(T, far / (1.0 + far))[0]


@jitable
def phi_s(T, far):
    """Entropy function phi(T) = int cp/T dT [J/(kg K)], scalar kernel of :func:`entropy_function`."""
    return _phicp_tab(T, far / (1.0 + far))[0]


@jitable
def R_s(far):
    """Gas constant of the products [J/(kg K)], scalar kernel of :func:`gas_constant`."""
    return R_UNIVERSAL * (1.0 / M_AIR + far * (0.25 * Y_HC) / M_CHY) / (1.0 + far)


@jitable
def T_from_h_s(h, far, T_guess=1000.0):
    """Temperature [K] with h_s(T, far) = h, by Newton on dh/dT = cp (scalar kernel).

    Stops when the last correction is below 1e-3 K: with the curvature cp'/(2 cp) < 2e-4 1/K
    of these gases, quadratic convergence leaves an error below 1e-9 K.
    """
    x = far / (1.0 + far)
    T = T_guess
    for _ in range(30):
        hh, c = _hcp_tab(T, x)
        dT = (h - hh) / c
        T += dT
        if -1e-3 < dT < 1e-3:
            return T
    return T


@jitable
def T_from_phi_s(phi, far, T_guess=1000.0):
    """Temperature [K] with phi_s(T, far) = phi, by Newton on dphi/dT = cp/T (scalar kernel)."""
    x = far / (1.0 + far)
    T = T_guess
    for _ in range(30):
        pp, c = _phicp_tab(T, x)
        dT = (phi - pp) * T / c
        T += dT
        if -1e-3 < dT < 1e-3:
            return T
    return T


@jitable
def isentropic_T_s(T1, pressure_ratio, far, T_guess=None):
    """Temperature [K] reached isentropically from T1 over P2/P1 = pressure_ratio (scalar)."""
    phi2 = phi_s(T1, far) + R_s(far) * math.log(pressure_ratio)
    if T_guess is None:
        T_guess = T1 * pressure_ratio ** 0.28
    return T_from_phi_s(phi2, far, T_guess)


@jitable
def gamma_s(T, far):
    """Ratio of specific heats cp/(cp - R) [-] (scalar kernel)."""
    c = cp_s(T, far)
    return c / (c - R_s(far))


# --------------------------------------------------------------------------------------------
# Public array API (checked).
# --------------------------------------------------------------------------------------------


def _check(T, far):
    T = np.asarray(T, dtype=float)
    far = np.asarray(far, dtype=float)
    if not np.all(np.isfinite(T)) or np.any(T < T_MIN) or np.any(T > T_MAX):
        raise ModelRangeError(
            f"gas temperature {np.min(T):.1f}..{np.max(T):.1f} K outside the Walsh & Fletcher "
            f"F3.23 polynomial range {T_MIN:.0f}..{T_MAX:.0f} K")
    if not np.all(np.isfinite(far)) or np.any(far < 0.0) or np.any(far > FAR_STOICHIOMETRIC):
        raise ModelRangeError(
            f"fuel-air ratio {np.min(far):.4f}..{np.max(far):.4f} outside 0..{FAR_STOICHIOMETRIC:.4f}")
    return T, far


def cp(T, far=0.0):
    """Specific heat at constant pressure cp(T, FAR) [J/(kg K)].

    Parameters
    ----------
    T : array_like
        Static or total temperature [K], 200..2200.
    far : array_like
        Fuel-air ratio of kerosene combustion products [-], 0..stoichiometric (0.0676).

    References
    ----------
    Walsh & Fletcher, Gas Turbine Performance, 2nd ed., 2004, Formula F3.23.
    """
    T, far = _check(T, far)
    tz = T * 1e-3
    return 1e3 * (_cp_air_tz(tz) + far / (1.0 + far) * _cp_fuel_tz(tz))


def enthalpy(T, far=0.0):
    """Specific enthalpy h(T, FAR) referred to 298.15 K [J/kg] (integral of F3.23, W&F F3.26)."""
    T, far = _check(T, far)
    tz = T * 1e-3
    return 1e6 * ((_h_air_tz(tz) - _H_AIR_REF) + far / (1.0 + far) * (_h_fuel_tz(tz) - _H_FUEL_REF))


def entropy_function(T, far=0.0):
    """Entropy function phi(T, FAR) = int cp/T dT [J/(kg K)] (W&F F3.28).

    The specific entropy is s = phi(T) - R ln(P / P_ref).
    """
    T, far = _check(T, far)
    tz = T * 1e-3
    ln_tz = np.log(tz)
    x = far / (1.0 + far)
    return 1e3 * (_A[0] * ln_tz + _s_air_poly(tz) + _A[10] + x * (_B[0] * ln_tz + _s_fuel_poly(tz) + _B[9]))


def gas_constant(far=0.0):
    """Gas constant R(FAR) [J/(kg K)] of air burnt with C12H23 (stoichiometry, see module doc)."""
    far = np.asarray(far, dtype=float)
    return R_UNIVERSAL * (1.0 / M_AIR + far * (0.25 * Y_HC) / M_CHY) / (1.0 + far)


def gamma(T, far=0.0):
    """Ratio of specific heats cp / (cp - R) [-]."""
    c = cp(T, far)
    return c / (c - gas_constant(far))


def temperature_from_enthalpy(h, far=0.0):
    """Inverse of :func:`enthalpy`: T [K] such that h(T, FAR) = h (Newton, array-wise)."""
    h = np.asarray(h, dtype=float)
    far = np.broadcast_to(np.asarray(far, dtype=float), h.shape)
    out = np.array([T_from_h_s(float(hi), float(fi)) for hi, fi in zip(h.ravel(), far.ravel())])
    out = out.reshape(h.shape)
    _check(out, far)
    return out


def isentropic_temperature(T1, pressure_ratio, far=0.0):
    """End temperature of an isentropic change P2/P1 = pressure_ratio from T1 [K].

    Solves phi(T2) = phi(T1) + R ln(P2/P1) at constant FAR (W&F F3.28 applied to an
    isentropic process).
    """
    T1, far = _check(T1, far)
    pr = np.broadcast_to(np.asarray(pressure_ratio, dtype=float), np.broadcast(T1, far).shape)
    T1b = np.broadcast_to(T1, pr.shape)
    fb = np.broadcast_to(far, pr.shape)
    out = np.array([isentropic_T_s(float(t), float(p), float(f))
                    for t, p, f in zip(T1b.ravel(), pr.ravel(), fb.ravel())]).reshape(pr.shape)
    _check(out, fb)
    return out


@jitable
def h_parts_s(T):
    """(h_air, h_fuel_correction) [J/kg] at T, both referred to 298.15 K (scalar kernel).

    The enthalpy of a gas with fuel-air ratio FAR is h_air + FAR/(1+FAR) h_fuel_correction
    (W&F F3.26); the total enthalpy flux of a stream carrying W_a kg/s of air is
    W_a [(1+FAR) h_air + FAR h_fuel_correction], used by the combustor balances.
    """
    u = T - T_MIN
    i = int(u)
    if i < 0:
        i = 0
    elif i > _IMAX:
        i = _IMAX
    t = u - i
    r = _row(i)
    return r[0] + t * (r[1] + t * (r[2] + t * r[3])), r[4] + t * (r[5] + t * (r[6] + t * r[7]))
