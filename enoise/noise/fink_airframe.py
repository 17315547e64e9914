"""Airframe noise: Fink's method (FAA-RD-77-85) as in ANOPP (Zorumski 1982, section 8.8).

Method
------
Fink, "Airframe noise prediction method", FAA-RD-77-29 / FAA-RD-77-85 (1977), in the form of
NASA's Aircraft Noise Prediction Program: Zorumski, NASA TM-83199 part 2 (1982), section 8.8,
as reproduced in MIT-LAE/pyNA (``Airframe`` in pyNA/src/noise_src_py/airframe.py and its theory
page, which name the equations used below). Lengths are normalised by the wing span b_w, power
by rho_0 c_0^3 b_w^2; for each component c, dimensionally::

    <p^2>_c = (rho_0 c_0^2)^2 b_w^2 Pi*_c D_c(theta, phi) F_c(S_c) / (4 pi r^2 (1 - M_0 cos theta)^4)   (eq. 1)

Components (Zorumski sec. 8.8 equation numbers as pyNA gives them):
- trailing edge of the wing, horizontal and vertical tail (x), eqs. 5, 7, 8, 10-12:
  delta*_x = 0.37 (A_x/b_x^2) (rho_0 M_0 c_0 A_x/(mu_0 b_x))^-0.2 (turbulent boundary layer),
  Pi*_x = K M_0^5 delta*_x (b_x/b_w)^2, K = 4.464e-5 (conventional) or 7.075e-6
  (aerodynamically clean, e.g. sailplanes); D = 4 cos^2 phi cos^2(theta/2) (sin^2 phi for the
  fin); S = f_e delta*_x b_x/(M_0 c_0); F = 0.613 (10 S)^4 ((10 S)^1.5 + 0.5)^-4 (conventional
  wing; 0.485 and exponent 1.35 for a delta wing). pyNA's code pairs 0.485 with 1.5 and 0.613
  with 1.35 (and its slat term 0.613 with 1.5); the pairing used here is the one whose spectrum
  sums to 1 over 1/3-octave bands (1.001 and 1.011), as every other Fink spectrum does
  (flaps, gear: 1.000-1.005), i.e. the normalisation of eq. 1;
- trailing-edge flaps, eqs. 14-19: Pi* = 2.787e-4 (1-2 slots) or 3.509e-4 (3 slots)
  M_0^6 (A_f/b_w^2) sin^2 delta_f; D = 3 (sin delta_f cos theta + cos delta_f sin theta cos phi)^2;
  S = f_e A_f/(M_0 b_f c_0); F = 0.0480 S (S < 2), 0.1406 S^-0.55 (2 <= S <= 20),
  216.49 S^-3 (S > 20) for 1-2 slots; 0.0257 S, 0.0536 S^-0.0625 (2..75), 17078 S^-3 for 3 slots;
- landing gear, each gear, eqs. 20-29: wheels Pi* = 4.349e-4 M_0^6 n (d/b_w)^2 (1-2 wheels;
  3.414e-4 for 4 wheels), strut Pi* = 2.753e-4 M_0^6 (d/b_w)^2 (l/d); D_wheel = 1.5 sin^2 theta,
  D_strut = 3 sin^2 theta sin^2 phi; S = f_e d/(M_0 c_0); F_wheel = 13.59 S^2 (12.5 + S^2)^-2.25,
  F_strut = 5.325 S^2 (30 + S^8)^-1 (1-2 wheels); 0.0577 S^2 (1 + 0.25 S^2)^-1.5 and
  1.280 S^3 (1.06 + S^2)^-3 (4 wheels).

The leading-edge slat terms of the method are not built: the F-16's leading-edge flap is a
plain hinged flap, not a slat (it stays in the clean-wing term). The directivities are
normalised to a unit mean over the sphere (tests/physics/noise/test_fink_airframe.py).

Angles and flight: theta is the polar emission angle from the flight direction (the inlet axis;
cos^2(theta/2) peaks forward), phi the azimuth about the flight path, 0 in the vertical plane
below the aircraft (flyover), pi/2 to the side. ``f`` are the observed band centres; the
Strouhal numbers hold the emitted frequency f_e = f (1 - M_0 cos theta) and (1 - M_0 cos theta)^-4
is the method's convective amplification. mu_0 from Sutherland's law (U.S. Standard
Atmosphere 1976, eq. 51). Flap deflection and gear position come from the flight model; a gear in
transit (0 < gear < 1) radiates its fraction of the gear-down power (a stated simplification).
At M_0 = 0 the airframe is silent (zeros).

Validity
--------
Hard limits (ModelRangeError): non-finite input, f <= 0, theta outside [0, pi], flight Mach
outside [0, 1), flap deflection outside [0, 90 deg], gear outside [0, 1], non-positive geometry.
Soft limit (:func:`fink_airframe_warnings`): M_0 above 0.5, beyond Fink's approach and take-off
data; flap deflection above 60 deg.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..atmosphere import GAMMA, R_AIR
from ..data import read_quantities
from ..compile_cache import register_module
from ..errors import ModelRangeError
from .source_tables import check_spectrum_arguments, finite_number

# the compiled spectra (_spectra_compiled) keep their code in the project's compile cache
register_module(__file__)

SOURCE = "Fink airframe noise"
COMPONENTS = ("wing", "horizontal_tail", "vertical_tail", "flaps", "main_gear", "nose_gear")
K_CONVENTIONAL = 4.464e-5
K_CLEAN = 7.075e-6
SOFT_MACH_MAX = 0.5
SOFT_FLAP_MAX = math.radians(60.0)
#: Component kinds of the compiled sum (_spectra_compiled): a trailing edge radiating as
#: cos^2 phi (wing, horizontal tail) or as sin^2 phi (vertical tail), the flaps, a gear.
_EDGE, _FIN_EDGE, _FLAPS, _GEAR = 0.0, 1.0, 2.0, 3.0


@dataclass(frozen=True)
class AirframeGeometry:
    """Airframe geometry of Fink's method (SI; areas m^2, lengths m)."""

    wing_area: float
    wing_span: float
    horizontal_tail_area: float
    horizontal_tail_span: float
    vertical_tail_area: float
    vertical_tail_span: float
    flap_area: float
    flap_span: float
    flap_slots: int
    main_gear_count: int
    main_gear_wheels: int
    main_gear_tire_diameter: float
    main_gear_strut_length: float
    nose_gear_count: int
    nose_gear_wheels: int
    nose_gear_tire_diameter: float
    nose_gear_strut_length: float
    delta_wing: bool = False
    aerodynamically_clean: bool = False


@functools.lru_cache(maxsize=1)
def f16_geometry() -> AirframeGeometry:
    """F-16 geometry from enoise/data/f16/f16_airframe_noise_geometry.csv (sources in its header);
    read once per process (the result is immutable)."""
    values = read_quantities("f16", "f16_airframe_noise_geometry.csv")
    ints = ("flap_slots", "main_gear_count", "main_gear_wheels", "nose_gear_count", "nose_gear_wheels")
    return AirframeGeometry(**{k: (int(v) if k in ints else v) for k, v in values.items()})


def sutherland_viscosity(T) -> float:
    """Dynamic viscosity of air mu = 1.458e-6 T^1.5/(T + 110.4) [Pa s] (US Std. Atm. 1976 eq. 51)."""
    return 1.458e-6 * T**1.5 / (T + 110.4)


def trailing_edge_thickness(area, span, flight_mach, T_amb, p_amb) -> float:
    """delta*/b = 0.37 (A/b^2) (rho M c A/(mu b))^-0.2 [-] (Zorumski sec. 8.8 eq. 5)."""
    c0 = math.sqrt(GAMMA * R_AIR * T_amb)
    rho0 = p_amb / (R_AIR * T_amb)
    reynolds = rho0 * flight_mach * c0 * area / (sutherland_viscosity(T_amb) * span)
    return 0.37 * (area / span**2) * reynolds**-0.2


def _check(f, theta, geometry, flight_mach, T_amb, p_amb, flap_deflection, gear, phi):
    """The arguments checked (ModelRangeError naming the first one out of range):
    (f, theta, M_0, T_amb, p_amb, flap deflection >= 0, gear, phi)."""
    f, theta = check_spectrum_arguments(SOURCE, f, theta)
    m0 = finite_number(SOURCE, "flight_mach", flight_mach, 0.0)
    if m0 >= 1.0:
        raise ModelRangeError(f"{SOURCE}: flight_mach = {m0} outside [0, 1)")
    t0 = finite_number(SOURCE, "T_amb", T_amb, 0.0, lower_inclusive=False)
    p0 = finite_number(SOURCE, "p_amb", p_amb, 0.0, lower_inclusive=False)
    flap = finite_number(SOURCE, "flap deflection [rad]", flap_deflection, -1e-9, math.pi / 2)
    g = finite_number(SOURCE, "gear", gear, 0.0, 1.0)
    ph = finite_number(SOURCE, "phi", phi)
    for name, value in geometry.__dict__.items():
        if not isinstance(value, bool):
            finite_number(SOURCE, f"geometry {name}", value, 0.0, lower_inclusive=False)
    if geometry.flap_slots not in (1, 2, 3):
        raise ModelRangeError(f"{SOURCE}: flap_slots = {geometry.flap_slots}; allowed 1, 2, 3")
    for name in ("main_gear_wheels", "nose_gear_wheels"):
        if getattr(geometry, name) not in (1, 2, 4):
            raise ModelRangeError(f"{SOURCE}: {name} = {getattr(geometry, name)}; allowed 1, 2, 4")
    return f, theta, m0, t0, p0, max(flap, 0.0), g, ph


@register_jitable
def _trailing_edge(S, delta_wing):
    """F of trailing-edge noise (module docstring, Zorumski sec. 8.8) at one Strouhal number:
    0.613 x^4 (x^1.5 + 0.5)^-4 (0.485 x^4 (x^1.35 + 0.5)^-4 for a delta wing), x = 10 S."""
    x = 10.0 * S
    x2 = x * x
    if delta_wing:
        y = x**1.35 + 0.5
        c = 0.485
    else:
        y = x * math.sqrt(x) + 0.5
        c = 0.613
    y2 = y * y
    return c * (x2 * x2) / (y2 * y2)


@register_jitable
def flap_spectrum(S, slots):
    """F of trailing-edge flap noise (Zorumski sec. 8.8 eqs. 17-18) at one Strouhal number."""
    if slots < 3:
        if S < 2.0:
            return 0.0480 * S
        return 0.1406 * S**-0.55 if S <= 20.0 else 216.49 * S**-3.0
    if S < 2.0:
        return 0.0257 * S
    return 0.0536 * S**-0.0625 if S <= 75.0 else 17078.0 * S**-3.0


@register_jitable
def gear_spectra(S, wheels):
    """(F_wheel, F_strut) of landing-gear noise (Zorumski sec. 8.8 eqs. 25-28) at one
    Strouhal number."""
    S2 = S * S
    if wheels <= 2:
        y = 12.5 + S2   # y^-2.25 = 1 / (y^2 y^(1/4)), without a general power
        S4 = S2 * S2
        return 13.59 * S2 / (y * y * math.sqrt(math.sqrt(y))), 5.325 * S2 / (30.0 + S4 * S4)
    z = 1.0 + 0.25 * S2
    y = 1.06 + S2
    return 0.0577 * S2 / (z * math.sqrt(z)), 1.280 * S2 * S / (y * y * y)


def fink_airframe_spectrum(f, theta, geometry: AirframeGeometry, flight_mach, T_amb, p_amb,
                           flap_deflection=0.0, gear=0.0, phi=0.0, *,
                           components=COMPONENTS) -> np.ndarray:
    """Airframe noise band mean-square pressure at 1 m [Pa^2], shape (n_theta, n_f).

    Parameters
    ----------
    f : array_like (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array_like (n_theta,)
        Polar emission angles from the flight direction (inlet axis) [rad], 0..pi.
    geometry : AirframeGeometry
        (:func:`f16_geometry` for the F-16).
    flight_mach : float
        Aircraft Mach number M_0 [-], 0 <= M_0 < 1 (0: silent).
    T_amb, p_amb : float
        Ambient static temperature [K] and pressure [Pa].
    flap_deflection : float
        Trailing-edge flap deflection delta_f [rad], 0..pi/2 (flight model ``flap``).
    gear : float
        Landing-gear position 0 (up) .. 1 (down) (flight model ``gear``).
    phi : float
        Azimuth about the flight path [rad], 0 below the aircraft (module docstring).
    components : tuple of str, keyword-only
        Any of COMPONENTS (default all).

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square pressure per band [Pa^2] at r = 1 m, lossless.

    References
    ----------
    Fink 1977 (FAA-RD-77-85); Zorumski 1982, NASA TM-83199 part 2, sec. 8.8, eqs. 1, 5, 7, 8,
    10-29.
    """
    return fink_airframe_spectra(f, theta, geometry, flight_mach, T_amb, p_amb,
                                 flap_deflection, gear, (phi,), components=components)[0]


def fink_airframe_spectra(f, theta, geometry: AirframeGeometry, flight_mach, T_amb, p_amb,
                          flap_deflection=0.0, gear=0.0, phis=(0.0,), *,
                          components=COMPONENTS) -> list[np.ndarray]:
    """:func:`fink_airframe_spectrum` at several azimuths ``phis`` [rad] (one array per azimuth,
    the same values as separate calls): the azimuth-independent band shapes are computed once.
    """
    if not len(phis):
        return []
    f, theta, m0, t0, p0, flap, g, _ = _check(f, theta, geometry, flight_mach, T_amb, p_amb,
                                              flap_deflection, gear, phis[0])
    phis = [finite_number(SOURCE, "phi", phi) for phi in phis]
    unknown = [c for c in components if c not in COMPONENTS]
    if unknown or not components:
        raise ModelRangeError(f"{SOURCE}: components {tuple(components)!r}; allowed: {COMPONENTS}")
    if m0 == 0.0:
        return [np.zeros((theta.size, f.size)) for _ in phis]
    c0 = math.sqrt(GAMMA * R_AIR * t0)
    rho0 = p0 / (R_AIR * t0)
    bw = geometry.wing_span
    k_te = K_CLEAN if geometry.aerodynamically_clean else K_CONVENTIONAL
    # per component: (Pi*, S / f_e, kind, flag, Pi* of the strut); the flag is the delta
    # wing's (trailing edges), the slot count (flaps) or the wheel count (gear)
    rows = []
    surfaces = (("wing", geometry.wing_area, geometry.wing_span, _EDGE, geometry.delta_wing),
                ("horizontal_tail", geometry.horizontal_tail_area, geometry.horizontal_tail_span,
                 _EDGE, False),
                ("vertical_tail", geometry.vertical_tail_area, geometry.vertical_tail_span,
                 _FIN_EDGE, geometry.delta_wing))
    for name, area, span, kind, delta in surfaces:
        if name in components:
            d_star = trailing_edge_thickness(area, span, m0, t0, p0)  # delta/b_x
            rows.append((k_te * m0**5 * d_star * (span / bw) ** 2,
                         d_star * span / (m0 * c0), kind, float(delta), 0.0))
    if "flaps" in components and flap > 0.0:
        k = 2.787e-4 if geometry.flap_slots < 3 else 3.509e-4
        rows.append((k * m0**6 * geometry.flap_area / bw**2 * math.sin(flap) ** 2,
                     geometry.flap_area / (m0 * geometry.flap_span * c0), _FLAPS,
                     float(geometry.flap_slots), 0.0))
    gears = (("main_gear", geometry.main_gear_count, geometry.main_gear_wheels,
              geometry.main_gear_tire_diameter, geometry.main_gear_strut_length),
             ("nose_gear", geometry.nose_gear_count, geometry.nose_gear_wheels,
              geometry.nose_gear_tire_diameter, geometry.nose_gear_strut_length))
    for name, count, wheels, d, length in gears:
        if name in components and g != 0.0:
            k_wheel = 4.349e-4 if wheels <= 2 else 3.414e-4
            p_wheel = k_wheel * m0**6 * wheels * (d / bw) ** 2
            p_strut = 2.753e-4 * m0**6 * (d / bw) ** 2 * (length / d)
            rows.append((g * count * p_wheel, d / (m0 * c0), _GEAR, float(wheels),
                         g * count * p_strut))
    out = _spectra_compiled(f, theta, np.asarray(phis, dtype=float), m0,
                            (rho0 * c0 * c0) ** 2 * bw**2 / (4.0 * np.pi),
                            np.array(rows, dtype=float).reshape(-1, 5), math.sin(flap),
                            math.cos(flap))
    return list(out)


@njit(cache=True, nogil=True)
def _spectra_compiled(f, theta, phis, flight_mach, scale, rows, sin_flap, cos_flap):
    """The sum of eq. 1 over the components ``rows`` (Pi*, S / f_e, kind, flag, Pi*_strut;
    kinds _EDGE .. _GEAR, rows as built by :func:`fink_airframe_spectra`), shape
    (n_phi, n_theta, n_f) [Pa^2 at 1 m]: each (theta, f) pair's Doppler factor, Strouhal
    number, band shape and directivity in one loop."""
    n_phi, n_theta, n_f = phis.size, theta.size, f.size
    out = np.zeros((n_phi, n_theta, n_f))
    cos2 = np.empty(n_phi)
    sin2 = np.empty(n_phi)
    cos1 = np.empty(n_phi)
    for p in range(n_phi):
        cos1[p] = math.cos(phis[p])
        cos2[p] = cos1[p] ** 2
        sin2[p] = math.sin(phis[p]) ** 2
    directivity = np.empty(n_phi)
    for i in range(n_theta):
        ct, st = math.cos(theta[i]), math.sin(theta[i])
        doppler = 1.0 - flight_mach * ct
        amplification = scale * doppler**-4
        cos_half2 = math.cos(0.5 * theta[i]) ** 2
        for c in range(rows.shape[0]):
            power, s_per_f, kind, flag, power_strut = rows[c]
            for p in range(n_phi):
                if kind == _EDGE:
                    directivity[p] = 4.0 * cos2[p] * cos_half2
                elif kind == _FIN_EDGE:
                    directivity[p] = 4.0 * sin2[p] * cos_half2
                elif kind == _FLAPS:
                    directivity[p] = 3.0 * (sin_flap * ct + cos_flap * st * cos1[p]) ** 2
            for j in range(n_f):
                S = f[j] * doppler * s_per_f
                if kind == _EDGE or kind == _FIN_EDGE:
                    shape = _trailing_edge(S, flag != 0.0)
                elif kind == _FLAPS:
                    shape = flap_spectrum(S, flag)
                else:
                    wheel, strut = gear_spectra(S, flag)
                for p in range(n_phi):
                    if kind != _GEAR:
                        out[p, i, j] += amplification * power * directivity[p] * shape
                    else:
                        out[p, i, j] += amplification * (power * 1.5 * st * st * wheel
                                                         + power_strut * 3.0 * st * st
                                                         * sin2[p] * strut)
    return out


def fink_airframe_warnings(f, theta, geometry: AirframeGeometry, flight_mach, T_amb, p_amb,
                           flap_deflection=0.0, gear=0.0, phi=0.0) -> list[str]:
    """Soft validity-limit messages (empty list if none); raises ModelRangeError as the spectrum."""
    _, _, m0, _, _, flap, _, _ = _check(f, theta, geometry, flight_mach, T_amb, p_amb,
                                        flap_deflection, gear, phi)
    out = []
    if m0 > SOFT_MACH_MAX:
        out.append(f"{SOURCE}: flight_mach = {m0:.3f} above {SOFT_MACH_MAX}, beyond Fink's data")
    if flap > SOFT_FLAP_MAX:
        out.append(f"{SOURCE}: flap deflection {math.degrees(flap):.1f} deg above 60 deg")
    return out
