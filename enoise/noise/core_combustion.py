"""Core (combustion) noise: the GE / SAE ARP876 method as in ANOPP (Emmerling; Zorumski 1982).

Method
------
The combustion-noise module of NASA's Aircraft Noise Prediction Program (the General Electric
method of Emmerling et al., adopted in SAE ARP876): Zorumski, *Aircraft Noise Prediction
Program Theoretical Manual*, NASA TM-83199 part 2 (1982), section 8.2, as reproduced in
MIT-LAE/pyNA and MIT-LAE/pyna (``core_emmerling`` / ``compute_core_source_noise``, which name
the equations and tables). ANOPP writes it in normalised variables (mass flow re
rho_0 c_0 A_e, temperatures re T_0, the combustor pressure re the ambient pressure p_0 (pyNA's
normalisation), power re rho_0 c_0^3 A_e); dimensionally::

    Pi = 8.85e-7 W_c c_0^2 ((Tt_out - Tt_in)/Tt_in)^2 (Pt_in/p_0)^2 g_TT        (eq. 3) [W]
    g_TT = (dTt_turbine,design / T_0)^-4       GE turbine transmission loss       (eq. 3)
    <p^2> = rho_0 c_0 Pi D(theta) S(f_e/f_p) / (4 pi r^2 (1 - M_0 cos theta)^4) (eq. 1)
    f_p = 400 Hz (emitted; 400/(1 - M_0 cos theta) observed)                     (eq. 4)

W_c combustor inlet mass flow, Tt_in, Tt_out combustor inlet and exit total temperatures, Pt_in
combustor inlet total pressure, dTt_turbine,design the total-temperature drop across the
turbines at the engine design point. D(theta) (log10, SAE ARP876E Table 18 with Zorumski Table
II) and S (log10 per 1/3-octave band, ARP876E Table 17 with Zorumski Table III) are in
enoise/data/core_noise; both are normalised (mean of D over the sphere 0.95, sum of S over the
bands 1.00, tests/physics/noise/test_core_combustion.py), so Pi is the radiated acoustic power.

Frequency and Doppler: ``f`` are observed band centres; S is evaluated at the emitted
frequency f_e = f (1 - M_0 cos theta) (same convention as :mod:`enoise.noise.jet_source`);
(1 - M_0 cos theta)^-4 is the method's own amplitude factor. theta from the inlet axis.

Validity
--------
Hard limits (ModelRangeError): non-finite input, f <= 0, theta outside [0, pi], non-positive
mass flow, temperatures, pressures or design turbine temperature drop, Tt_out < Tt_in,
flight Mach outside [0, 1). Soft limits (:func:`core_combustion_warnings`): log10(f_e/f_p)
outside the tabulated [-1.1, 1.6] (S held at its end rows); combustor temperature ratio
Tt_out/Tt_in above 3 or a combustor pressure ratio Pt_in/p_0 above 40, beyond the
conventional-combustor engines of the GE correlation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..atmosphere import GAMMA, R_AIR
from ..errors import ModelRangeError
from .source_tables import check_spectrum_arguments, finite_number, read_table

SOURCE = "core combustion noise"
#: Power constant of Zorumski sec. 8.2 eq. 3 [-].
POWER_CONSTANT = 8.85e-7
#: Peak (emitted) frequency f_p of eq. 4 [Hz].
PEAK_FREQUENCY = 400.0
SOFT_TEMPERATURE_RATIO_MAX = 3.0
SOFT_PRESSURE_RATIO_MAX = 40.0


@dataclass(frozen=True)
class CombustorState:
    """Combustor state of the GE combustion-noise method (SI).

    Attributes
    ----------
    mass_flow : float
        Combustor inlet mass flow W3 [kg/s].
    Tt_in, Tt_out : float
        Combustor inlet (Tt3) and exit (Tt4) total temperatures [K].
    Pt_in : float
        Combustor inlet total pressure Pt3 [Pa].
    turbine_temperature_drop_design : float
        Total-temperature drop across the turbines at the engine design point [K] (g_TT).
    """

    mass_flow: float
    Tt_in: float
    Tt_out: float
    Pt_in: float
    turbine_temperature_drop_design: float


def _check(f, theta, state: CombustorState, flight_mach, T_amb, p_amb):
    f, theta = check_spectrum_arguments(SOURCE, f, theta)
    for name in ("mass_flow", "Tt_in", "Tt_out", "Pt_in", "turbine_temperature_drop_design"):
        finite_number(SOURCE, name, getattr(state, name), 0.0, lower_inclusive=False)
    if state.Tt_out < state.Tt_in:
        raise ModelRangeError(f"{SOURCE}: Tt_out = {state.Tt_out:g} K below Tt_in = {state.Tt_in:g} K")
    m0 = finite_number(SOURCE, "flight_mach", flight_mach, 0.0)
    if m0 >= 1.0:
        raise ModelRangeError(f"{SOURCE}: flight_mach = {m0} outside [0, 1)")
    t0 = finite_number(SOURCE, "T_amb", T_amb, 0.0, lower_inclusive=False)
    p0 = finite_number(SOURCE, "p_amb", p_amb, 0.0, lower_inclusive=False)
    return f, theta, m0, t0, p0


def acoustic_power(state: CombustorState, T_amb, p_amb) -> float:
    """Radiated combustion-noise power Pi [W] (Zorumski sec. 8.2 eq. 3, GE g_TT)."""
    c0 = math.sqrt(GAMMA * R_AIR * T_amb)
    g_tt = (state.turbine_temperature_drop_design / T_amb) ** -4
    return (POWER_CONSTANT * state.mass_flow * c0 * c0
            * ((state.Tt_out - state.Tt_in) / state.Tt_in) ** 2 * (state.Pt_in / p_amb) ** 2 * g_tt)


def directivity(theta) -> np.ndarray:
    """D(theta) [-], theta from the inlet axis [rad] (Zorumski Table II / ARP876E Table 18)."""
    _, d = read_table("core_noise", "sae_arp876_core_directivity.csv")
    return 10.0 ** np.interp(np.degrees(theta), d[:, 0], d[:, 1])


def spectral_function(f_emitted) -> np.ndarray:
    """S(f_e/f_p) per 1/3-octave band [-] (Zorumski Table III / ARP876E Table 17), end rows held."""
    _, s = read_table("core_noise", "sae_arp876_core_spectrum.csv")
    # 10^x as exp(x ln 10) (equal to rounding; several times faster over an array)
    return np.exp(np.interp(np.log10(np.asarray(f_emitted) / PEAK_FREQUENCY), s[:, 0], s[:, 1])
                  * math.log(10.0))


def core_combustion_spectrum(f, theta, state: CombustorState, flight_mach, T_amb, p_amb) -> np.ndarray:
    """Combustion-noise band mean-square pressure at 1 m [Pa^2], shape (n_theta, n_f).

    Parameters
    ----------
    f : array_like (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array_like (n_theta,)
        Emission angles from the engine inlet axis [rad], 0..pi.
    state : CombustorState
        Combustor state (:func:`enoise.engine.noise_states.combustor_state` for the F100).
    flight_mach : float
        Aircraft Mach number M_0 [-], 0 <= M_0 < 1.
    T_amb, p_amb : float
        Ambient static temperature [K] and pressure [Pa] at the aircraft.

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square pressure per band [Pa^2] at r = 1 m, lossless (far-field law).

    References
    ----------
    Zorumski 1982, NASA TM-83199 part 2, sec. 8.2, eqs. 1, 3, 4, Tables II-III.
    """
    f, theta, m0, t0, p0 = _check(f, theta, state, flight_mach, T_amb, p_amb)
    c0 = math.sqrt(GAMMA * R_AIR * t0)
    rho0 = p0 / (R_AIR * t0)
    doppler = 1.0 - m0 * np.cos(theta)
    spectrum = spectral_function(f[None, :] * doppler[:, None])
    amplitude = rho0 * c0 * acoustic_power(state, t0, p0) / (4.0 * np.pi)
    return amplitude * (directivity(theta) * doppler**-4)[:, None] * spectrum


def core_combustion_warnings(f, theta, state: CombustorState, flight_mach, T_amb, p_amb) -> list[str]:
    """Soft validity-limit messages (empty list if none); raises ModelRangeError as the spectrum."""
    f, theta, m0, t0, p0 = _check(f, theta, state, flight_mach, T_amb, p_amb)
    _, s = read_table("core_noise", "sae_arp876_core_spectrum.csv")
    # log10(f (1 - M cos theta) / f_p) over every (theta, f) pair: its extremes are those of
    # f and of the Doppler factor (positive below Mach 1; a rounded product, quotient and
    # logarithm are monotonic in each factor), so no (theta, f) array is formed
    doppler = 1.0 - m0 * np.cos(theta)
    x_min = float(np.log10(f.min() * doppler.min() / PEAK_FREQUENCY))
    x_max = float(np.log10(f.max() * doppler.max() / PEAK_FREQUENCY))
    out = []
    if x_min < s[0, 0] or x_max > s[-1, 0]:
        out.append(f"{SOURCE}: log10(f_e/f_p) in [{x_min:.2f}, {x_max:.2f}] beyond the tabulated "
                   f"[{s[0, 0]}, {s[-1, 0]}] (Zorumski Table III): end rows held")
    if state.Tt_out / state.Tt_in > SOFT_TEMPERATURE_RATIO_MAX:
        out.append(f"{SOURCE}: combustor temperature ratio {state.Tt_out / state.Tt_in:.2f} above "
                   f"{SOFT_TEMPERATURE_RATIO_MAX}")
    if state.Pt_in / p0 > SOFT_PRESSURE_RATIO_MAX:
        out.append(f"{SOURCE}: combustor pressure ratio Pt_in/p_amb = {state.Pt_in / p0:.1f} above "
                   f"{SOFT_PRESSURE_RATIO_MAX}")
    return out
