"""Atmosphere shared by all models: ISA and non-ISA days, air speeds, wind.

All functions take and return numpy arrays (or scalars) in SI units.

References
----------
- ICAO Doc 7488/3, *Manual of the ICAO Standard Atmosphere* (1993): constants,
  layer lapse rates (Table D), geopotential altitude (eq. 8), hydrostatics (eq. 12-13).
- ISO 2533:1975, *Standard Atmosphere* (identical constants).
- NASA TN D-822 / standard pitot relations as given in Anderson, *Introduction to
  Flight*, 8th ed., section 3.4.1 (calibrated airspeed, eq. 3.85) and the
  Rayleigh pitot formula (eq. 9.92 there) for supersonic flow.
- Power-law wind profile V_H = V_H10 (h / 10 m)^p, as used by the NLR E-NoiSE
  study (ICAS 2010, sect. on headwind), exponent p = 0.14 by default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import G0, GAMMA, P0, R_AIR, T0  # noqa: F401  (ISO 2533 constants, re-exported)
from .errors import ModelRangeError

#: Nominal Earth radius for geopotential altitude [m].
EARTH_RADIUS = 6356766.0
#: Sea-level standard density [kg/m^3] = P0 / (R T0).
RHO0 = P0 / (R_AIR * T0)
#: Sea-level standard speed of sound [m/s].
A0 = float(np.sqrt(GAMMA * R_AIR * T0))
#: Tropospheric lapse rate [K/m] (ICAO Table D, 0-11 km geopotential).
LAPSE_TROPOSPHERE = -0.0065
#: Tropopause geopotential altitude [m].
H_TROPOPAUSE = 11000.0
#: Upper limit of this model (geopotential) [m]: top of the isothermal layer.
H_MAX = 20000.0
#: Lower limit accepted [m] (below sea level, e.g. Dead Sea airfields).
H_MIN = -1000.0


@dataclass(frozen=True)
class Atmosphere:
    """A (possibly non-standard) day.

    Parameters
    ----------
    dT_isa : float
        Temperature offset from ISA [K], applied at every altitude (-60..+60).
    p_sl : float
        Pressure at mean sea level [Pa] (85 000..110 000).
    wind_10m : float
        Headwind at 10 m above the runway [m/s] (-40..40; negative: tailwind).
    wind_exponent : float
        Exponent p of the power-law profile [-] (0..1), 0.14 for open terrain.
    """

    dT_isa: float = 0.0
    p_sl: float = P0
    wind_10m: float = 0.0
    wind_exponent: float = 0.14

    def __post_init__(self):
        problems = []
        if not np.isfinite(self.dT_isa) or abs(self.dT_isa) > 60.0:
            problems.append(f"dT_isa = {self.dT_isa} K outside -60..60 K")
        if not np.isfinite(self.p_sl) or not (85000.0 <= self.p_sl <= 110000.0):
            problems.append(f"p_sl = {self.p_sl} Pa outside 85000..110000 Pa")
        if not np.isfinite(self.wind_10m) or not (-40.0 <= self.wind_10m <= 40.0):
            problems.append(f"wind_10m = {self.wind_10m} m/s outside -40..40 m/s")
        if not np.isfinite(self.wind_exponent) or not (0.0 <= self.wind_exponent <= 1.0):
            problems.append(f"wind_exponent = {self.wind_exponent} outside 0..1")
        if problems:
            raise ModelRangeError("; ".join(problems))

    def state(self, altitude):
        """Temperature, pressure, density and speed of sound at an altitude.

        Parameters
        ----------
        altitude : array_like
            Geometric altitude above mean sea level [m], -1000..20000.

        Returns
        -------
        T, p, rho, a : ndarray
            Static temperature [K], pressure [Pa], density [kg/m^3], speed of sound [m/s].
        """
        return state(altitude, self.dT_isa, self.p_sl)

    def wind(self, height):
        """Headwind at a height above the runway [m/s]; see :func:`wind_profile`."""
        return wind_profile(height, self.wind_10m, self.wind_exponent)


def geopotential_altitude(altitude):
    """Geopotential altitude H = r0 z / (r0 + z) [m] (ICAO Doc 7488/3 eq. 8).

    Parameters
    ----------
    altitude : array_like
        Geometric altitude z [m].
    """
    z = np.asarray(altitude, dtype=float)
    return EARTH_RADIUS * z / (EARTH_RADIUS + z)


def _check_altitude(altitude):
    z = np.asarray(altitude, dtype=float)
    if not np.all(np.isfinite(z)):
        raise ModelRangeError(f"altitude is not finite: {altitude}")
    H = geopotential_altitude(z)
    if np.any(H < H_MIN) or np.any(H > H_MAX + 1e-6):
        raise ModelRangeError(
            f"altitude {np.min(z):.1f}..{np.max(z):.1f} m outside the atmosphere model's "
            f"range {H_MIN:.0f}..{H_MAX:.0f} m (geopotential)"
        )
    return z


def temperature(altitude, dT_isa=0.0):
    """Static temperature T = T0 + L H + dT_isa [K] (ICAO Doc 7488/3 eq. 11, Table D).

    Parameters
    ----------
    altitude : array_like
        Geometric altitude [m], -1000..20000.
    dT_isa : float
        Offset from ISA [K].
    """
    H = geopotential_altitude(_check_altitude(altitude))
    T_isa = T0 + LAPSE_TROPOSPHERE * np.minimum(H, H_TROPOPAUSE)
    return T_isa + dT_isa


def pressure(altitude, dT_isa=0.0, p_sl=P0):
    """Static pressure [Pa] from hydrostatic balance with the actual temperature.

    The hydrostatic equation dp/dH = -p g0 / (R T(H)) (ICAO Doc 7488/3 eq. 12)
    is integrated with T(H) = T_ISA(H) + dT_isa from p = p_sl at H = 0:

    - troposphere: p = p_sl (T(H)/T(0))^(-g0/(R L))            (eq. 13, L != 0)
    - isothermal layer: p = p_11 exp(-g0 (H - H_11) / (R T_11)) (eq. 13, L = 0)

    For dT_isa = 0 and p_sl = P0 this is exactly ISA.

    Parameters
    ----------
    altitude : array_like
        Geometric altitude [m], -1000..20000.
    dT_isa : float
        Offset from ISA [K].
    p_sl : float
        Mean-sea-level pressure [Pa].
    """
    H = geopotential_altitude(_check_altitude(altitude))
    T_base = T0 + dT_isa
    exponent = -G0 / (R_AIR * LAPSE_TROPOSPHERE)
    H_t = np.minimum(H, H_TROPOPAUSE)
    p_trop = p_sl * ((T_base + LAPSE_TROPOSPHERE * H_t) / T_base) ** exponent
    T_11 = T_base + LAPSE_TROPOSPHERE * H_TROPOPAUSE
    above = np.maximum(H - H_TROPOPAUSE, 0.0)
    return p_trop * np.exp(-G0 * above / (R_AIR * T_11))


def density(T, p):
    """Density rho = p / (R T) [kg/m^3] (ideal gas, ICAO Doc 7488/3 eq. 3)."""
    return np.asarray(p, dtype=float) / (R_AIR * np.asarray(T, dtype=float))


def speed_of_sound(T):
    """Speed of sound a = sqrt(gamma R T) [m/s] (ICAO Doc 7488/3 eq. 21)."""
    return np.sqrt(GAMMA * R_AIR * np.asarray(T, dtype=float))


def state(altitude, dT_isa=0.0, p_sl=P0):
    """Temperature [K], pressure [Pa], density [kg/m^3], speed of sound [m/s].

    See :func:`temperature`, :func:`pressure`, :func:`density`, :func:`speed_of_sound`.
    """
    T = temperature(altitude, dT_isa)
    p = pressure(altitude, dT_isa, p_sl)
    return T, p, density(T, p), speed_of_sound(T)


def impact_pressure(mach, p):
    """Pitot impact pressure q_c = p_t2 - p [Pa].

    Subsonic (M <= 1), isentropic: q_c = p [(1 + (g-1)/2 M^2)^(g/(g-1)) - 1]
    (Anderson, Introduction to Flight, eq. 3.80 rearranged).
    Supersonic, Rayleigh pitot formula behind the normal shock:
    p_t2/p = ((g+1)^2 M^2 / (4 g M^2 - 2(g-1)))^(g/(g-1)) (1 - g + 2 g M^2)/(g+1)
    (Anderson eq. 9.92).

    Parameters
    ----------
    mach : array_like
        Flight Mach number [-], >= 0.
    p : array_like
        Static pressure [Pa].
    """
    M = np.asarray(mach, dtype=float)
    p = np.asarray(p, dtype=float)
    g = GAMMA
    sub = (1.0 + 0.5 * (g - 1.0) * M**2) ** (g / (g - 1.0)) - 1.0
    Ms = np.maximum(M, 1.0)
    sup = ((g + 1.0) ** 2 * Ms**2 / (4.0 * g * Ms**2 - 2.0 * (g - 1.0))) ** (g / (g - 1.0)) * (
        (1.0 - g + 2.0 * g * Ms**2) / (g + 1.0)
    ) - 1.0
    return p * np.where(M <= 1.0, sub, sup)


def cas_from_impact_pressure(q_c):
    """Calibrated airspeed from impact pressure [m/s] (Anderson eq. 3.85, subsonic CAS).

    V_cas = a0 sqrt( 2/(g-1) [ (q_c/p0 + 1)^((g-1)/g) - 1 ] ), valid for V_cas <= a0;
    above a0 the supersonic pitot relation is inverted numerically.
    """
    q_c = np.asarray(q_c, dtype=float)
    g = GAMMA
    V = A0 * np.sqrt(2.0 / (g - 1.0) * ((q_c / P0 + 1.0) ** ((g - 1.0) / g) - 1.0))
    over = V > A0
    if np.any(over):
        # Solve impact_pressure(M_cas, P0) = q_c for M_cas >= 1 by Newton iterations.
        M = np.where(over, V / A0, 1.0)
        for _ in range(30):
            f = impact_pressure(M, P0) - q_c
            dM = 1e-6
            df = (impact_pressure(M + dM, P0) - impact_pressure(M - dM, P0)) / (2 * dM)
            M = np.where(over, M - f / df, M)
        V = np.where(over, M * A0, V)
    return V


def cas_from_tas(V_t, T, p):
    """Calibrated airspeed [m/s] from true airspeed [m/s], static T [K] and p [Pa].

    Computes the flight Mach number, the impact pressure (:func:`impact_pressure`) and the
    speed that gives the same impact pressure at sea-level ISA
    (:func:`cas_from_impact_pressure`). KCAS = V_cas / 0.514444.
    """
    M = np.asarray(V_t, dtype=float) / speed_of_sound(T)
    return cas_from_impact_pressure(impact_pressure(M, p))


def tas_from_cas(V_cas, T, p):
    """True airspeed [m/s] from calibrated airspeed [m/s] at static T [K] and p [Pa].

    Inverse of :func:`cas_from_tas`: q_c from V_cas at sea-level ISA, then the Mach
    number from q_c / p (subsonic isentropic inversion, Newton for supersonic).
    """
    V_cas = np.asarray(V_cas, dtype=float)
    T = np.asarray(T, dtype=float)
    p = np.asarray(p, dtype=float)
    q_c = impact_pressure(V_cas / A0, P0)
    g = GAMMA
    M = np.sqrt(2.0 / (g - 1.0) * ((q_c / p + 1.0) ** ((g - 1.0) / g) - 1.0))
    if np.any(M > 1.0):
        over = M > 1.0
        for _ in range(30):
            f = impact_pressure(M, p) - q_c
            dM = 1e-6
            df = (impact_pressure(M + dM, p) - impact_pressure(M - dM, p)) / (2 * dM)
            M = np.where(over, M - f / df, M)
    return M * speed_of_sound(T)


def wind_profile(height, wind_10m, exponent=0.14):
    """Horizontal headwind by the power law V_H = V_H10 (h / 10 m)^p [m/s].

    NLR E-NoiSE study (ICAS 2010), headwind cases; zero at and below the ground.

    Parameters
    ----------
    height : array_like
        Height above the runway [m].
    wind_10m : float
        Headwind V_H10 at 10 m [m/s].
    exponent : float
        Power-law exponent p [-], 0.14 by default.
    """
    h = np.maximum(np.asarray(height, dtype=float), 0.0)
    return wind_10m * (h / 10.0) ** exponent
