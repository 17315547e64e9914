"""SAE ARP876 / ANOPP single-stream jet mixing noise (Zorumski 1982): 1/3-octave spectra.

Method
------
The single-stream jet mixing-noise module of NASA's Aircraft Noise Prediction
Program (SAE ARP876 method), Zorumski, *Aircraft Noise Prediction Program
Theoretical Manual*, NASA TM-83199 part 2 (1982), section 8.4. The public copy used
is its reproduction in MIT-LAE/pyNA / MIT-LAE/pyna (the ``jet_mixing_sae876``
functions, the theory page ``docs/.../jet.rst`` and the tables in
``tables/source_jet_mixing.json``), which name the equation and table numbers below.
In ANOPP's normalised variables (pressure / (rho_0 c_0^2), lengths / sqrt(A_e),
speeds / c_0) the band mean-square pressure at distance r is::

    Pi* = K rho*^omega(V*) V*^8 P(V*),   K = 6.67e-5          (Zorumski eq. 3)
    <p*^2> = Pi* A*/(4 pi r*^2) D(theta, V*) F(S_c, theta, V*, Tt*)
             / (1 - M_0 cos theta) ((V* - M_0)/V*)^m(theta)        (eq. 8)
    S_c = f* D*_j / (xi(V*, theta) (V* - M_0))                    (eq. 9)

with V* = Vj/c_0, rho* = rho_j/rho_0, Tt* = Tt_j/T_0, D_j = sqrt(4 A_j / pi), and the
tables omega (Table II), log10 P (Table III), log10 D (Table IV), xi (Table V),
-10 log10 F (Table VI) and m (Table VII) in enoise/data/jet_noise/sae_arp876_*.csv.
In dimensional form (the reference area A_e cancels)::

    p^2 = (rho_0 c_0^2)^2 Pi* A_j/(4 pi r^2) D F / (1 - M_0 cos theta) ((Vj - V0)/Vj)^m
    S_c = f_e D_j / (xi (Vj - V0))

theta is the polar emission angle from the engine inlet axis; the angle delta between
engine axis and flight direction of eq. 8 is taken as zero (the noise model's theta is measured
from the inlet axis = flight direction).

Frequency and Doppler shift
---------------------------
ANOPP's source modules give the spectrum at the source frequency; the observer's band
at f holds the energy emitted in the band at f_e = f (1 - M_0 cos theta) (the moving-source
Doppler shift, e.g. Dowling & Ffowcs Williams, *Sound and Sources of Sound*, 1983, ch. 9). This module
evaluates S_c with f_e, so the result is what an observer hears at the band centre f.
The amplitude factor 1/(1 - M_0 cos theta) is eq. 8's own (first power).

Interpolation
-------------
As pyNA: omega and log10 P linear in log10 V*; log10 D bilinear in (theta, log10 V*);
xi bilinear in (V*, theta); -10 log10 F multilinear in (theta, Tt*, log10 V*, log10 S_c),
done here as bilinear in (Tt*, log10 V*) for the state, then bilinear in (theta, log10 S_c)
for every (theta, f) pair; m linear in theta.

Validity
--------
Hard limits (ModelRangeError): log10 V* in [-0.4, 0.4] (Tables III, IV, VI; the upper
limit V* <= 2.512 also covers Table V, which ends at V* = 2.5); Vj > V0; Tt* in [0.9, 8]; log10 S_c in [-2.0, 2.5] (table incl.
pyNA's extension). Soft limits (:func:`sae_arp876_warnings`): log10 S_c outside
Zorumski's [-1.6, 1.6] (pyNA's extension columns used); Tt* outside [1, 3.5]: the
spectral function is taken at the nearest tabulated Tt* plane (held, not extrapolated;
pyNA instead extrapolates linearly). theta < 90 deg uses the 90-deg spectrum (pyNA's
theta = 0 plane is a copy of its 90-deg plane).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..data import read_table
from ..errors import ModelRangeError

#: Acoustic power constant K of Zorumski eq. 3 [-].
POWER_CONSTANT = 6.67e-5
#: Hard range of log10(Vj/c_0) (Tables III, IV, VI).
LOG_V_RANGE = (-0.4, 0.4)
#: Hard range of log10 S_c (Table VI with pyNA's extension columns) and Zorumski's own range.
LOG_S_RANGE = (-2.0, 2.5)
LOG_S_ZORUMSKI = (-1.6, 1.6)
#: Hard range of Tt_j/T_0 and the tabulated range of Table VI.
TT_RATIO_HARD = (0.9, 8.0)
TT_RATIO_TABLE = (1.0, 3.5)


def _read_csv(name: str) -> tuple[tuple[str, ...], np.ndarray]:
    return read_table("jet_noise", name)


@dataclass(frozen=True)
class Arp876Tables:
    """Zorumski 1982 part 2 sec. 8.4 Tables II-VII as arrays (see the CSV headers)."""

    omega_log_v: np.ndarray
    omega: np.ndarray
    p_log_v: np.ndarray
    log_p: np.ndarray
    d_theta: np.ndarray
    d_log_v: np.ndarray
    log_d: np.ndarray  # (n_theta, n_log_v)
    xi_v: np.ndarray
    xi_theta: np.ndarray
    xi: np.ndarray  # (n_v, n_theta)
    f_theta: np.ndarray  # (10,) 90..180
    f_tt: np.ndarray  # (5,)
    f_log_v: np.ndarray  # (8,)
    f_log_s: np.ndarray  # (18,)
    minus_10_log_f: np.ndarray  # (n_theta, n_tt, n_log_v, n_log_s)
    m_theta: np.ndarray
    m: np.ndarray


@lru_cache(maxsize=1)
def load_tables() -> Arp876Tables:
    """Read the ARP876 tables from enoise/data/jet_noise (cached)."""
    _, om = _read_csv("sae_arp876_density_exponent.csv")
    _, pp = _read_csv("sae_arp876_power_deviation.csv")
    hd, dd = _read_csv("sae_arp876_directivity.csv")
    hx, xx = _read_csv("sae_arp876_strouhal_correction.csv")
    hf, ff = _read_csv("sae_arp876_spectral_function.csv")
    _, mm = _read_csv("sae_arp876_forward_velocity_index.csv")
    f_theta = np.unique(ff[:, 0])
    f_tt = np.unique(ff[:, 1])
    f_log_v = np.unique(ff[:, 2])
    f_log_s = np.array(hf[3:], dtype=float)
    cube = np.empty((f_theta.size, f_tt.size, f_log_v.size, f_log_s.size))
    filled = np.zeros(cube.shape[:3], dtype=bool)
    for row in ff:
        i, j, k = (int(np.searchsorted(f_theta, row[0])), int(np.searchsorted(f_tt, row[1])),
                   int(np.searchsorted(f_log_v, row[2])))
        cube[i, j, k] = row[3:]
        filled[i, j, k] = True
    if not filled.all():
        raise ValueError("sae_arp876_spectral_function.csv: incomplete (theta, Tt, V) grid")
    return Arp876Tables(om[:, 0], om[:, 1], pp[:, 0], pp[:, 1],
                        dd[:, 0], np.array(hd[1:], dtype=float), dd[:, 1:],
                        xx[:, 0], np.array(hx[1:], dtype=float), xx[:, 1:],
                        f_theta, f_tt, f_log_v, f_log_s, cube, mm[:, 0], mm[:, 1])


def _weights(axis: np.ndarray, x):
    """Lower index and linear weight of x on a sorted axis (x clipped to the axis)."""
    x = np.clip(x, axis[0], axis[-1])
    i = np.clip(np.searchsorted(axis, x, side="right") - 1, 0, axis.size - 2)
    return i, (x - axis[i]) / (axis[i + 1] - axis[i])


def _bilinear(z: np.ndarray, ax0: np.ndarray, ax1: np.ndarray, x0, x1):
    i, u = _weights(ax0, x0)
    j, v = _weights(ax1, x1)
    return ((1 - u) * (1 - v) * z[i, j] + u * (1 - v) * z[i + 1, j]
            + (1 - u) * v * z[i, j + 1] + u * v * z[i + 1, j + 1])


def density_exponent(log_v):
    """omega(log10 V*) [-], Zorumski Table II (held at 2.0 above log10 V* = 0.25)."""
    t = load_tables()
    return np.interp(log_v, t.omega_log_v, t.omega)


def power_deviation(log_v):
    """P(V*) = 10^(Table III value) [-], Zorumski Table III."""
    t = load_tables()
    return 10.0 ** np.interp(log_v, t.p_log_v, t.log_p)


def normalized_acoustic_power(jet_density_ratio, jet_velocity_ratio):
    """Pi* = 6.67e-5 rho*^omega V*^8 P(V*) [-], Zorumski eq. 3."""
    lv = np.log10(jet_velocity_ratio)
    return POWER_CONSTANT * jet_density_ratio ** density_exponent(lv) * jet_velocity_ratio**8 * power_deviation(lv)


def directivity(theta_deg, log_v):
    """D(theta, V*) = 10^(Table IV value) [-], Zorumski Table IV; theta [deg] from the inlet."""
    t = load_tables()
    return 10.0 ** _bilinear(t.log_d, t.d_theta, t.d_log_v, theta_deg, log_v)


def strouhal_correction(velocity_ratio, theta_deg):
    """xi(V*, theta) [-], Zorumski Table V; theta [deg] from the inlet."""
    t = load_tables()
    return _bilinear(t.xi, t.xi_v, t.xi_theta, velocity_ratio, theta_deg)


def forward_velocity_index(theta_deg):
    """m(theta) [-], Zorumski Table VII; theta [deg] from the inlet."""
    t = load_tables()
    return np.interp(theta_deg, t.m_theta, t.m)


def spectral_function_db(theta_deg, tt_ratio, log_v, log_s):
    """-10 log10 F [dB] of Zorumski Table VI for one (Tt*, log10 V*) state.

    theta_deg (n,), log_s (n, m) -> (n, m). Tt* and theta are held at the table's edge
    planes (Tt* 1...3.5, theta >= 90 deg); log10 V* and log10 S_c must lie in the table.
    """
    t = load_tables()
    i, u = _weights(t.f_tt, tt_ratio)
    j, v = _weights(t.f_log_v, log_v)
    c = t.minus_10_log_f
    plane = ((1 - u) * (1 - v) * c[:, i, j] + u * (1 - v) * c[:, i + 1, j]
             + (1 - u) * v * c[:, i, j + 1] + u * v * c[:, i + 1, j + 1])  # (n_theta, n_s)
    k, a = _weights(t.f_theta, np.asarray(theta_deg, dtype=float))
    n, b = _weights(t.f_log_s, log_s)
    kk, aa = k[:, None], a[:, None]
    return ((1 - aa) * (1 - b) * plane[kk, n] + aa * (1 - b) * plane[kk + 1, n]
            + (1 - aa) * b * plane[kk, n + 1] + aa * b * plane[kk + 1, n + 1])


@dataclass(frozen=True)
class Arp876State:
    velocity_ratio: float
    log_v: float
    tt_ratio: float
    theta_deg: np.ndarray
    log_s: np.ndarray  # (n_theta, n_f)


def arp876_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb) -> Arp876State:
    """Validate the state against the hard limits and compute log10 S_c (eq. 9, Doppler-shifted f)."""
    f = np.asarray(f, dtype=float)
    theta = np.asarray(theta, dtype=float)
    vr = jet_velocity / c_amb
    lv = float(np.log10(vr))
    lo, hi = LOG_V_RANGE
    if not lo <= lv <= hi:
        raise ModelRangeError(
            f"SAE ARP876 jet mixing: Vj/c_amb = {vr:.3f} (log10 {lv:.3f}) outside the tables' "
            f"[{10**lo:.3f}, {10**hi:.3f}] (Zorumski 1982 Tables III, IV, VI)")
    if not vr > flight_mach:
        raise ModelRangeError(
            f"SAE ARP876 jet mixing: jet_velocity = {jet_velocity:.1f} m/s must exceed the flight "
            f"velocity {flight_mach * c_amb:.1f} m/s")
    tt = jet_T_total / T_amb
    lo, hi = TT_RATIO_HARD
    if not lo <= tt <= hi:
        raise ModelRangeError(f"SAE ARP876 jet mixing: Tt_j/T_amb = {tt:.3f} outside [{lo}, {hi}]")
    theta_deg = np.degrees(theta)
    xi = strouhal_correction(vr, theta_deg)
    D = np.sqrt(4.0 * jet_area / np.pi)
    f_emitted = f[None, :] * (1.0 - flight_mach * np.cos(theta))[:, None]
    log_s = np.log10(f_emitted * D / (xi[:, None] * (jet_velocity - flight_mach * c_amb)))
    lo, hi = LOG_S_RANGE
    if log_s.min() < lo or log_s.max() > hi:
        raise ModelRangeError(
            f"SAE ARP876 jet mixing: log10 Strouhal number in [{log_s.min():.2f}, {log_s.max():.2f}] "
            f"leaves the table range [{lo}, {hi}] (f = {f.min():.0f}-{f.max():.0f} Hz, D = {D:.3f} m)")
    return Arp876State(vr, lv, tt, theta_deg, log_s)


def sae_arp876_mean_square_pressure(f, theta, jet_velocity, jet_T_total, jet_density, jet_area,
                                    flight_mach, T_amb, rho_amb, c_amb, distance=1.0) -> np.ndarray:
    """Band mean-square pressure [Pa^2] at ``distance`` [m], shape (len(theta), len(f)) (eqs. 3, 8, 9).

    Parameters as :func:`enoise.noise.stone_jet_mixing.stone_mean_square_pressure` without
    its ``components`` and ``flight_effect`` (ARP876 has one component and its own flight
    exponent m(theta)).
    """
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    s = arp876_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb)
    pi_star = normalized_acoustic_power(jet_density / rho_amb, s.velocity_ratio)
    D = directivity(s.theta_deg, s.log_v)
    m = forward_velocity_index(s.theta_deg)
    flight = ((s.velocity_ratio - flight_mach) / s.velocity_ratio) ** m
    dynamic = 1.0 / (1.0 - flight_mach * np.cos(theta))
    per_angle = (rho_amb * c_amb**2) ** 2 * pi_star * jet_area / (4.0 * np.pi * distance**2) * D * dynamic * flight
    F = 10.0 ** (-spectral_function_db(s.theta_deg, s.tt_ratio, s.log_v, s.log_s) / 10.0)
    return per_angle[:, None] * F


def sae_arp876_warnings(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb) -> list[str]:
    """Soft-limit messages of the ARP876 tables for this state (see module docstring)."""
    s = arp876_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb)
    out = []
    lo, hi = LOG_S_ZORUMSKI
    if s.log_s.min() < lo or s.log_s.max() > hi:
        out.append(f"SAE ARP876: log10 Strouhal number range [{s.log_s.min():.2f}, {s.log_s.max():.2f}] "
                   f"beyond Zorumski's Table VI [{lo}, {hi}]; pyNA's extension columns used")
    lo, hi = TT_RATIO_TABLE
    if not lo <= s.tt_ratio <= hi:
        out.append(f"SAE ARP876: Tt_j/T_amb = {s.tt_ratio:.2f} outside Table VI's [{lo}, {hi}]; spectral "
                   f"shape held at the {'lowest' if s.tt_ratio < lo else 'highest'} tabulated plane")
    return out
