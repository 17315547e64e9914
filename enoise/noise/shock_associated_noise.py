"""Broadband shock-associated noise of an imperfectly expanded supersonic jet (SAE ARP876 / ANOPP).

Method
------
The single-stream shock-cell noise module of NASA's Aircraft Noise Prediction Program, SAE
ARP876's method after Harper-Bourne & Fisher (1973): Zorumski, *Aircraft Noise Prediction
Program Theoretical Manual*, NASA TM-83199 part 2 (1982), section 8.5, as reproduced in
MIT-LAE/pyNA and MIT-LAE/pyna (``jet_shock_sae876`` / ``compute_jet_shock_source_noise``, which
name the equation and table numbers used below). In dimensional form, at distance r::

    <p^2> = (rho_0 c_0^2)^2 1.92e-3 A_j/(4 pi r^2) (1 + W)/(1 - M_0 cos theta)^4
            beta^eta H(sigma)                                                  (eq. 1)
    sigma = 7.80 beta_c (1 - M_0 cos theta) sqrt(A_j) f / c_0                  (eq. 3)
    beta_c = (M_j^2 - 1)^(1/2)                                                 (eq. 4)
    eta = 4 if beta <= 1;  else 1 (Tt_j/T_0 < 1.1) or 2                        (eq. 5)
    W = 4/(N_s b) sum_{k=1}^{N_s-1} C(sigma)^(k^2)
          sum_{m=0}^{N_s-k-1} sin(b sigma q_km/2)/(sigma q_km) cos(sigma q_km)  (eqs. 6-7)
    q_km = 1.70 k/V* (1 - 0.06 (m + (k+1)/2)) (1 + 0.7 V* cos theta),  b = 0.23077

with V* = V_j/c_0, M_j, V_j, A_j the fully expanded jet Mach number, velocity and area, N_s the
number of shock cells (8, pyNA's default), C(sigma) Table II and log10 H(sigma) Table III
(minus 0.2 for a cold jet, Tt_j/T_0 < 1.1, section 8.5.4), both in enoise/data/shock_noise.
W is written as pyNA writes eq. 6, without the factor b below the sine (pyNA's note: that form
reproduces Zorumski's Figure 4).

Nozzle design Mach number (the generalisation made here)
--------------------------------------------------------
Zorumski's eq. 4 is for a convergent nozzle (design Mach number 1). For a convergent-divergent
nozzle the shock strength is set by the mismatch between the fully expanded Mach number M_j
and the nozzle design Mach number M_d, while the shock-cell spacing stays about
1.1 (M_j^2 - 1)^(1/2) D_j (Tam & Tanna, "Shock associated noise of supersonic jets from
convergent-divergent nozzles", J. Sound Vib. 81(3), 1982; Tanna, J. Sound Vib. 50(3), 1977).
Hence the amplitude uses

    beta = |M_j^2 - M_d^2|^(1/2)                                               (eq. 4')

in beta^eta and in the choice of eta, while sigma keeps beta_c of eq. 4. For M_d = 1 both are
Zorumski's beta; for an ideally expanded jet (M_j = M_d) the noise vanishes, both over- and
under-expanded jets radiate (beta below IDEAL_EXPANSION_BETA = 1e-3 counts as ideally expanded).
A subsonic jet (M_j <= 1) has no shock cells: zero.

Frequency, Doppler and flight
-----------------------------
``f`` are the observed band centres; sigma holds (1 - M_0 cos theta) f, i.e. the emitted
frequency f_e = f (1 - M_0 cos theta), the convention of :mod:`enoise.noise.jet_source`. The
amplitude factor (1 - M_0 cos theta)^-4 is the method's own (pyNA's code; its documentation
page prints the first power, which its code does not use). theta is measured from the inlet
axis (flight direction), the angle delta between engine axis and flight path is zero.

Validity
--------
Hard limits (ModelRangeError): non-finite input, f <= 0, theta outside [0, pi], non-positive
temperatures, pressure, jet area or velocity, M_j <= 0, M_d < 1, flight Mach outside [0, 1).
Soft limits (:func:`shock_associated_warnings`): log10 sigma outside Table III's
[-0.8, 2.5] (log10 H extended linearly with its end slopes) or Table II's [-0.7, 2.0] (C held
at its end value); beta above 1.5 or M_j above 2, beyond the cold- and hot-jet data of the
method (Harper-Bourne & Fisher's data reach beta of about 1.4).
"""

from __future__ import annotations

import math

import numpy as np

from ..atmosphere import GAMMA, R_AIR
from .source_tables import check_spectrum_arguments, finite_number, read_table

SOURCE = "jet shock noise"
#: Power constant of eq. 1 [-].
POWER_CONSTANT = 1.92e-3
#: Frequency-parameter constant of eq. 3 [-].
SIGMA_CONSTANT = 7.80
#: b of eqs. 6-7 [-].
INTERFERENCE_B = 0.23077
#: Number of shock cells N_s (pyNA settings default).
DEFAULT_SHOCK_CELLS = 8
#: Cold-jet limit of Tt_j/T_0 for eta and the H correction (section 8.5.4).
COLD_JET_TEMPERATURE_RATIO = 1.1
#: beta below which the jet is taken as ideally expanded (zero spectrum): beta^4 < 1e-12, the
#: noise more than 120 dB below that of beta = 1; a nozzle model that sets A9 to the ideal
#: exit area leaves a residue beta ~ 1e-7 from its iteration (enoise.engine.nozzle).
IDEAL_EXPANSION_BETA = 1e-3
#: Soft limits (module docstring).
SOFT_BETA_MAX = 1.5
SOFT_JET_MACH_MAX = 2.0


def _tables():
    _, c = read_table("shock_noise", "sae_arp876_correlation_coefficient.csv")
    _, h = read_table("shock_noise", "sae_arp876_group_source_strength.csv")
    return c, h


def design_mach_number(area_ratio, gamma=GAMMA) -> float:
    """Nozzle design Mach number M_d [-]: supersonic root of A/A*(M) = area_ratio.

    A/A* = (1/M) [(2/(gamma+1)) (1 + (gamma-1)/2 M^2)]^((gamma+1)/(2(gamma-1))) (isentropic
    area-Mach relation, e.g. Anderson, *Modern Compressible Flow*, eq. 5.20). area_ratio = 1
    (convergent nozzle) gives 1.

    Parameters
    ----------
    area_ratio : float
        Nozzle exit-to-throat area ratio A9/A8 [-], >= 1.
    gamma : float
        Ratio of specific heats of the nozzle flow [-], > 1.
    """
    ar = finite_number(SOURCE, "nozzle area ratio A9/A8", area_ratio, 1.0 - 1e-12)
    g = finite_number(SOURCE, "gamma", gamma, 1.0, lower_inclusive=False)
    if ar <= 1.0:
        return 1.0
    lo, hi = 1.0, 2.0
    ex = 0.5 * (g + 1.0) / (g - 1.0)

    def area(m):
        return (1.0 / m) * ((2.0 / (g + 1.0)) * (1.0 + 0.5 * (g - 1.0) * m * m)) ** ex

    while area(hi) < ar:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if area(mid) < ar:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13:
            break
    return 0.5 * (lo + hi)


def pressure_ratio_parameter(jet_mach, design_mach=1.0) -> float:
    """Shock-strength parameter beta = |M_j^2 - M_d^2|^(1/2) [-] (eq. 4', module docstring)."""
    return math.sqrt(abs(float(jet_mach) ** 2 - float(design_mach) ** 2))


def _check(f, theta, jet_velocity, jet_T_total, jet_Mach, jet_area, design_mach, flight_mach,
           T_amb, p_amb, n_shock_cells):
    f, theta = check_spectrum_arguments(SOURCE, f, theta)
    v = dict(
        jet_velocity=finite_number(SOURCE, "jet_velocity", jet_velocity, 0.0, lower_inclusive=False),
        jet_T_total=finite_number(SOURCE, "jet_T_total", jet_T_total, 0.0, lower_inclusive=False),
        jet_Mach=finite_number(SOURCE, "jet_Mach", jet_Mach, 0.0, lower_inclusive=False),
        jet_area=finite_number(SOURCE, "jet_area", jet_area, 0.0, lower_inclusive=False),
        design_mach=finite_number(SOURCE, "nozzle design Mach number", design_mach, 1.0),
        flight_mach=finite_number(SOURCE, "flight_mach", flight_mach, 0.0),
        T_amb=finite_number(SOURCE, "T_amb", T_amb, 0.0, lower_inclusive=False),
        p_amb=finite_number(SOURCE, "p_amb", p_amb, 0.0, lower_inclusive=False))
    if v["flight_mach"] >= 1.0:
        from ..errors import ModelRangeError
        raise ModelRangeError(f"{SOURCE}: flight_mach = {v['flight_mach']} outside [0, 1)")
    n = int(n_shock_cells)
    if n != n_shock_cells or n < 2:
        from ..errors import ModelRangeError
        raise ModelRangeError(f"{SOURCE}: n_shock_cells = {n_shock_cells!r} must be an integer >= 2")
    return f, theta, v, n


def frequency_parameter(f, theta, jet_Mach, jet_area, flight_mach, c_amb) -> np.ndarray:
    """sigma of eq. 3, shape (n_theta, n_f): 7.80 beta_c (1 - M_0 cos theta) sqrt(A_j) f/c_0."""
    beta_c = math.sqrt(jet_Mach**2 - 1.0)
    doppler = 1.0 - flight_mach * np.cos(np.asarray(theta, dtype=float))
    return (SIGMA_CONSTANT * beta_c * math.sqrt(jet_area) / c_amb) * doppler[:, None] * np.asarray(f)[None, :]


def interference_function(sigma, theta, velocity_ratio, n_shock_cells=DEFAULT_SHOCK_CELLS):
    """Shock-cell interference function W (eqs. 6-7), same shape as sigma (n_theta, n_f).

    sin(b sigma q/2)/(sigma q) is evaluated as (b/2) sinc(b sigma q/(2 pi)) (numpy's sinc),
    finite where q = 0.
    """
    c_tab, _ = _tables()
    sigma = np.asarray(sigma, dtype=float)
    log_s = np.log10(sigma)
    C = np.interp(log_s, c_tab[:, 0], c_tab[:, 1])
    b = INTERFERENCE_B
    directivity = 1.0 + 0.7 * velocity_ratio * np.cos(np.asarray(theta, dtype=float))[:, None]
    W = np.zeros_like(sigma)
    n = int(n_shock_cells)
    for k in range(1, n):
        inner = np.zeros_like(sigma)
        for m in range(n - k):
            q = 1.70 * k / velocity_ratio * (1.0 - 0.06 * (m + 0.5 * (k + 1))) * directivity
            x = sigma * q
            inner += 0.5 * b * np.sinc(b * x / (2.0 * np.pi)) * np.cos(x)
        W += (4.0 / (n * b)) * inner * C ** (k * k)
    return W


def group_source_strength_log10(sigma, jet_temperature_ratio) -> np.ndarray:
    """log10 H(sigma) of Table III (linear end-slope extension), -0.2 for a cold jet (8.5.4)."""
    _, h = _tables()
    x = np.log10(np.asarray(sigma, dtype=float))
    out = np.interp(x, h[:, 0], h[:, 1])
    lo_slope = (h[1, 1] - h[0, 1]) / (h[1, 0] - h[0, 0])
    hi_slope = (h[-1, 1] - h[-2, 1]) / (h[-1, 0] - h[-2, 0])
    out = np.where(x < h[0, 0], h[0, 1] + lo_slope * (x - h[0, 0]), out)
    out = np.where(x > h[-1, 0], h[-1, 1] + hi_slope * (x - h[-1, 0]), out)
    if jet_temperature_ratio < COLD_JET_TEMPERATURE_RATIO:
        out = out - 0.2
    return out


def shock_associated_spectrum(f, theta, jet_velocity, jet_T_total, jet_Mach, jet_area,
                              design_mach, flight_mach, T_amb, p_amb, *,
                              n_shock_cells=DEFAULT_SHOCK_CELLS) -> np.ndarray:
    """Broadband shock-associated noise, band mean-square pressure at 1 m [Pa^2], (n_theta, n_f).

    Parameters
    ----------
    f : array_like (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array_like (n_theta,)
        Emission angles from the engine inlet axis [rad], 0..pi (jet axis = pi).
    jet_velocity : float
        Fully expanded jet velocity V_j [m/s], > 0.
    jet_T_total : float
        Jet total temperature [K] (eta and the cold-jet correction use Tt_j/T_amb).
    jet_Mach : float
        Fully expanded jet Mach number M_j [-]; <= 1 gives zeros (no shock cells).
    jet_area : float
        Fully expanded jet area A_j [m^2].
    design_mach : float
        Nozzle design Mach number M_d [-] >= 1 (:func:`design_mach_number` of A9/A8; 1 for a
        convergent nozzle).
    flight_mach : float
        Aircraft Mach number M_0 [-], 0 <= M_0 < 1.
    T_amb, p_amb : float
        Ambient static temperature [K] and pressure [Pa] at the aircraft.
    n_shock_cells : int, keyword-only
        N_s of eq. 6 (default 8).

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square pressure per band [Pa^2] at r = 1 m, lossless (far-field law); zeros for
        a subsonic or ideally expanded jet.

    References
    ----------
    Zorumski 1982, NASA TM-83199 part 2, sec. 8.5, eqs. 1, 3-7, Tables II-III; Tam & Tanna
    1982 for eq. 4' (module docstring).
    """
    f, theta, v, n = _check(f, theta, jet_velocity, jet_T_total, jet_Mach, jet_area, design_mach,
                            flight_mach, T_amb, p_amb, n_shock_cells)
    out = np.zeros((theta.size, f.size))
    beta = pressure_ratio_parameter(v["jet_Mach"], v["design_mach"])
    if v["jet_Mach"] <= 1.0 or beta < IDEAL_EXPANSION_BETA:
        return out
    c0 = math.sqrt(GAMMA * R_AIR * v["T_amb"])
    rho0 = v["p_amb"] / (R_AIR * v["T_amb"])
    tt_ratio = v["jet_T_total"] / v["T_amb"]
    eta = 4.0 if beta <= 1.0 else (1.0 if tt_ratio < COLD_JET_TEMPERATURE_RATIO else 2.0)
    sigma = frequency_parameter(f, theta, v["jet_Mach"], v["jet_area"], v["flight_mach"], c0)
    W = interference_function(sigma, theta, v["jet_velocity"] / c0, n)
    H = 10.0 ** group_source_strength_log10(sigma, tt_ratio)
    doppler = (1.0 - v["flight_mach"] * np.cos(theta)) ** -4
    amplitude = (rho0 * c0 * c0) ** 2 * POWER_CONSTANT * v["jet_area"] / (4.0 * np.pi) * beta**eta
    return amplitude * np.maximum(1.0 + W, 0.0) * H * doppler[:, None]


def shock_associated_warnings(f, theta, jet_velocity, jet_T_total, jet_Mach, jet_area,
                              design_mach, flight_mach, T_amb, p_amb, *,
                              n_shock_cells=DEFAULT_SHOCK_CELLS) -> list[str]:
    """Soft validity-limit messages for this state (empty list if none; module docstring).

    Arguments as :func:`shock_associated_spectrum`; raises ModelRangeError where it would.
    """
    f, theta, v, n = _check(f, theta, jet_velocity, jet_T_total, jet_Mach, jet_area, design_mach,
                            flight_mach, T_amb, p_amb, n_shock_cells)
    out: list[str] = []
    beta = pressure_ratio_parameter(v["jet_Mach"], v["design_mach"])
    if v["jet_Mach"] <= 1.0 or beta < IDEAL_EXPANSION_BETA:
        return out
    if beta > SOFT_BETA_MAX:
        out.append(f"{SOURCE}: beta = |Mj^2 - Md^2|^0.5 = {beta:.3f} above {SOFT_BETA_MAX}, beyond "
                   f"the data of the SAE ARP876 shock-noise method")
    if v["jet_Mach"] > SOFT_JET_MACH_MAX:
        out.append(f"{SOURCE}: jet_Mach = {v['jet_Mach']:.3f} above {SOFT_JET_MACH_MAX}")
    c0 = math.sqrt(GAMMA * R_AIR * v["T_amb"])
    s = np.log10(frequency_parameter(f, theta, v["jet_Mach"], v["jet_area"], v["flight_mach"], c0))
    c_tab, h_tab = _tables()
    if s.min() < h_tab[0, 0] or s.max() > h_tab[-1, 0]:
        out.append(f"{SOURCE}: log10 sigma in [{s.min():.2f}, {s.max():.2f}] beyond Zorumski "
                   f"Table III's [{h_tab[0, 0]}, {h_tab[-1, 0]}]: log10 H extended with its end slopes")
    if s.min() < c_tab[0, 0] or s.max() > c_tab[-1, 0]:
        out.append(f"{SOURCE}: log10 sigma in [{s.min():.2f}, {s.max():.2f}] beyond Zorumski "
                   f"Table II's [{c_tab[0, 0]}, {c_tab[-1, 0]}]: C held at its end value")
    return out
