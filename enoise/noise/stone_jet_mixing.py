"""Stone's jet mixing-noise method (NASA Glenn), single-stream form: 1/3-octave spectra.

Method
------
The NASA (Lewis/Glenn) jet-noise method of Stone, which began as Stone & Montegani
(1980, NASA TM-81470, "An improved prediction method for the noise generated in
flight by circular jets") and was later extended by NASA into a sum of noise
components (large-scale mixing, small-scale mixing, transition, plug separation,
shock). The public copy available to this project is the transcription of that
component method in SUAVE (suavecode/SUAVE,
``trunk/SUAVE/Methods/Noise/Fidelity_One/Engine/Stone_method/engine_noise_Stone.py``,
commit 049a2c1b; functions ``large_scale_mixing_noise``, ``small_scale_mixing_noise``
and the generic ``mixing_noise_component``, arrays ``table_1`` and ``table_2``).
The NASA report itself (and TM-81470's own equations) could not be read here; the
equation labels below (S1...S9) are this module's, each pointing at the SUAVE line
it was taken from.

For one component *c* (large-scale "L" or small-scale "S") the band level at the
observer, in dB re 20 uPa, at distance R from the source is::

    SPL_c = UOL_c + 10 log10[(rho_a/rho_ISA)^2 (c_a/c_ISA)^4] + 10 log10(A_j/R^2)
            + 10 omega log10(rho_j/rho_a)
            - 20 log10[(1 + M_c cos theta)^2 + 0.09 M_c^2]            (S1)
            + T_c(log10 S, theta')

    UOL_c = C_c + 10 log10[(Ve/c_a)^N_c / (1 + b_c (Ve/c_a)^(N_c - 3))]   (S2)
        L: C = 140, N = 8,   b = 0.02   (``UOLl`` line of large_scale_mixing_noise)
        S: C = 136, N = 7.5, b = 0      (``Cs = 130 + 6/(1 + 1.5 (Vo/Vi)^3.5)`` with
                                          no outer stream, and ``75 log10(Ve/c)``)
    Ve = Vj (1 - Va/Vj)^0.5                       effective (flight) velocity  (S3)
    omega = 3 (Ve/c_a)^3.5 / (0.6 + (Ve/c_a)^3.5) - 1   density exponent     (S4)
    M_c = n_c (Vj/c_a - M_a),  n_c = 0.46 (L), 0.50 (S)  convective Mach no. (S5)
    theta' = theta (Vj/c_a)^0.1                   effective angle [deg]        (S6)
    S = f_e D_j / Ve (Tt_j/T_a)^(0.4 (1 + cos theta'))   Strouhal number   (S7)
    T_c = tabulated band level relative to UOL_c (SUAVE ``table_1``: L,
          ``table_2``: S), enoise/data/jet_noise/stone_*_mixing_spectrum.csv  (S8)
    p^2 = sum over components of p_ref^2 10^(SPL_c/10),  p_ref = 20 uPa    (S9)

theta is the emission angle from the engine inlet axis (so cos theta < 0 in the aft
arc and (S1)'s convective term amplifies the aft arc), D_j = sqrt(4 A_j/pi) the fully
expanded jet diameter, the "0.09" is alpha^2 with alpha = 0.3 (``alfa``) and the factor
20 is the copy's 5k with the convection coefficient k = 4 (``mixing_noise_component``),
so the band intensity varies as C^-4 with C^2 = (1 + M_c cos theta)^2 + alpha^2 M_c^2.
The reference
state is ISA sea level (rho_ISA = 1.225 kg/m^3, c_ISA = 340.29 m/s, enoise.atmosphere).

Choices made here (not in the SUAVE copy)
-----------------------------------------
- Far field at the source point: the source-location correction of the copy
  (R_cor, theta_cor from the displacement X_s of the noise source) is not applied;
  the result is the far-field law extrapolated to R = 1 m on the nozzle exit.
- Doppler shift (moving source): the spectrum is evaluated at the emitted frequency
  f_e = f (1 - M_a cos theta) of each observed band f (the moving-source Doppler shift,
  e.g. Dowling & Ffowcs Williams, *Sound and Sources of Sound*, 1983, ch. 9), so the function returns what
  an observer hears in the band centred at f. A 1/3-octave band maps onto a
  1/3-octave band, so the band energy itself is not rescaled; no separate Doppler
  amplitude factor is applied: the method carries the flight effect through Ve (S3)
  and M_c (S5), i.e. through the relative velocity Vj - Va, as in the copy.
- Table identification: the SUAVE file does not label its four tables. ``table_1`` is
  read as large-scale mixing (aft-peaked, +4.2 dB at theta' = 140 deg) and ``table_2``
  as small-scale mixing, following the order of the file's component functions (large,
  small, transition, plug; ``table_4`` has the plug's dipole-like directivity). With both
  components the band spectra of F100-like jets lie within 2-4 dB rms of the SAE ARP876
  spectra at 90-140 deg (large-scale alone: 3-9 dB, 5-18 dB low above 5 kHz); this was
  checked once, it is not a fitted choice. ``table_2`` peaks near S = 10, so the Stone
  spectra keep more high-frequency energy than ARP876 (about +4 to +7 dB above 5 kHz).
- Components: single-stream nozzles (no plug, no inner/outer annulus) have only the
  large- and small-scale mixing components; the copy's transition and plug-
  separation components need the geometry of a coannular or plug nozzle and are not
  built. Shock-associated noise is not part of this module.
- The copy's generic ``mixing_noise_component`` writes theta' = theta/(V/c)^0.1;
  its two component functions write theta*(V/c)^0.1 (S6), which is used here.

Flight effect: a parameter (``flight_effect``)
----------------------------------------------
Stone & Montegani (TM-81470) write the flight effect with a flight-velocity exponent
m(theta) on the relative velocity; that function could not be sourced (the report was
not readable here). Two choices are offered:

``"relative_velocity"`` (default)
    the SUAVE copy's form: Ve = Vj (1 - Va/Vj)^0.5 in (S2)-(S4) and M_c from Vj/c_a - M_a
    (S5); no further factor.
``"sae_arp876"``
    the static Stone levels (Ve = Vj, M_c = n_c Vj/c_a) times the flight factor of the
    SAE ARP876 / ANOPP method, ((Vj - Va)/Vj)^m(theta) / (1 - M_a cos theta), with
    m(theta) of Zorumski 1982 part 2 sec. 8.4 Table VII (eq. 8), from
    :mod:`enoise.noise.sae_arp876`. The Doppler frequency shift (S7) applies in both.

Validity
--------
Hard limits (ModelRangeError): log10 S within the table, [-3.6, 3.6]; theta' <= 250 deg;
Vj > Va. Soft limits (reported by :func:`stone_warnings`): log10 S outside the finely
tabulated [-2.2, 2.0] (only the table's end rows at +/-3.6 bracket it); theta' above
200 deg (one coarse column at 250 deg). The public copy states no velocity or
temperature range of the fit; the dispatcher (jet_source) reports the SAE ARP876 data
range as the nearest published one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from ..atmosphere import A0, RHO0
from ..compile_cache import register_module
from ..data import read_rows
from ..errors import ModelRangeError

# the compiled band sum (_band_mean_square) keeps its code in the project's compile cache
register_module(__file__)

#: Reference pressure [Pa].
P_REF = 20e-6
#: alpha^2 of the convective amplification term (S1): alpha = 0.3 (SUAVE ``alfa``).
ALPHA_SQUARED = 0.09
#: Table bounds of log10 S [-] (first and last spectrum rows of the SUAVE tables).
LOG_S_TABLE = (-3.6, 3.6)
#: Finely tabulated log10 S range [-] (0.1-decade rows).
LOG_S_FINE = (-2.2, 2.0)
#: Largest tabulated effective angle theta' [deg] and the last finely spaced one.
THETA_EFF_MAX_DEG = 250.0
THETA_EFF_FINE_DEG = 200.0


@dataclass(frozen=True)
class StoneComponent:
    """Constants of one Stone mixing-noise component (S2, S5, S8).

    Attributes
    ----------
    name : str
        "large_scale" or "small_scale".
    level_constant : float
        C of (S2) [dB].
    velocity_exponent : float
        N of (S2) [-].
    saturation : float
        b of (S2) [-].
    convection_factor : float
        n_c of (S5) [-].
    table : str
        CSV file of T_c (S8) under enoise/data/jet_noise.
    """

    name: str
    level_constant: float
    velocity_exponent: float
    saturation: float
    convection_factor: float
    table: str


#: Large-scale mixing noise, single-stream nozzle (SUAVE large_scale_mixing_noise, nozzle == 1).
LARGE_SCALE = StoneComponent("large_scale", 140.0, 8.0, 0.02, 0.46,
                             "stone_large_scale_mixing_spectrum.csv")
#: Small-scale mixing noise, single-stream nozzle (SUAVE small_scale_mixing_noise, Vo = 0).
SMALL_SCALE = StoneComponent("small_scale", 136.0, 7.5, 0.0, 0.50,
                             "stone_small_scale_mixing_spectrum.csv")
COMPONENTS = {c.name: c for c in (LARGE_SCALE, SMALL_SCALE)}
DEFAULT_COMPONENTS = ("large_scale", "small_scale")
#: Flight-effect choices (module docstring).
FLIGHT_EFFECTS = ("relative_velocity", "sae_arp876")


@dataclass(frozen=True)
class SpectrumTable:
    """T_c(log10 S, theta') of (S8) and the component's overall row."""

    log_s: np.ndarray  # (n_s,)
    theta_eff_deg: np.ndarray  # (n_theta,)
    level: np.ndarray  # (n_s, n_theta) [dB re UOL]
    overall: np.ndarray  # (n_theta,) [dB re UOL]


@lru_cache(maxsize=None)
def load_table(filename: str) -> SpectrumTable:
    """Read one Stone spectrum table (CSV with '#' header lines naming its source)."""
    rows = read_rows("jet_noise", filename)
    header, body = rows[0], rows[1:]
    theta = np.array(header[1:], dtype=float)
    spectrum = [r for r in body if r[0] != "overall"]
    overall = [r for r in body if r[0] == "overall"]
    if len(overall) != 1:
        raise ValueError(f"{filename}: expected one 'overall' row")
    log_s = np.array([r[0] for r in spectrum], dtype=float)
    level = np.array([r[1:] for r in spectrum], dtype=float)
    if level.shape != (log_s.size, theta.size) or np.any(np.diff(log_s) <= 0):
        raise ValueError(f"{filename}: malformed table")
    return SpectrumTable(log_s, theta, level, np.array(overall[0][1:], dtype=float))


def effective_velocity(jet_velocity, flight_velocity):
    """Ve = Vj (1 - Va/Vj)^0.5 [m/s] (S3); needs Vj > Va."""
    Vj = np.asarray(jet_velocity, dtype=float)
    return Vj * np.sqrt(1.0 - np.asarray(flight_velocity, dtype=float) / Vj)


def density_exponent(velocity_ratio):
    """omega = 3 x^3.5 / (0.6 + x^3.5) - 1 with x = Ve/c_a [-] (S4)."""
    x35 = np.asarray(velocity_ratio, dtype=float) ** 3.5
    return 3.0 * x35 / (0.6 + x35) - 1.0


def convective_mach(jet_velocity_ratio, flight_mach, convection_factor):
    """M_c = n_c (Vj/c_a - M_a) [-] (S5)."""
    return convection_factor * (np.asarray(jet_velocity_ratio, dtype=float) - flight_mach)


def convective_amplification_db(convective_mach_number, theta):
    """-20 log10[(1 + M_c cos theta)^2 + alpha^2 M_c^2] [dB] (S1), theta from the inlet axis [rad]."""
    Mc = np.asarray(convective_mach_number, dtype=float)
    return -20.0 * np.log10((1.0 + Mc * np.cos(theta)) ** 2 + ALPHA_SQUARED * Mc**2)


def effective_angle_deg(theta, jet_velocity_ratio):
    """theta' = theta (Vj/c_a)^0.1 [deg] (S6), theta [rad] from the inlet axis."""
    return np.degrees(np.asarray(theta, dtype=float)) * float(jet_velocity_ratio) ** 0.1


def uncorrected_overall_level(component: StoneComponent, velocity_ratio):
    """UOL = C + 10 log10[x^N / (1 + b x^(N-3))], x = Ve/c_a [dB] (S2)."""
    x = np.asarray(velocity_ratio, dtype=float)
    N = component.velocity_exponent
    return component.level_constant + 10.0 * np.log10(x**N / (1.0 + component.saturation * x ** (N - 3.0)))


@dataclass(frozen=True)
class StoneState:
    """Derived quantities of one jet/flight state, shared by both components."""

    jet_velocity_ratio: float  # Vj / c_a
    effective_velocity_ratio: float  # Ve / c_a
    omega: float
    theta_eff_deg: np.ndarray  # (n_theta,)
    log_s_band: np.ndarray  # (n_f,) log10 f
    log_s_angle: np.ndarray  # (n_theta,) log10 of the rest of S: (1 - M_a cos theta) D/Ve T-factor

    @property
    def log_s(self) -> np.ndarray:
        """log10 S of each (theta, f) pair, (n_theta, n_f): the sum of its two parts."""
        return self.log_s_angle[:, None] + self.log_s_band[None, :]

    @property
    def log_s_range(self) -> tuple[float, float]:
        """Smallest and largest log10 S of the pairs (the sums of the parts' extremes: a
        rounded sum is monotonic in each term)."""
        if not (self.log_s_band.size and self.log_s_angle.size):
            return (math.inf, -math.inf)
        return (float(self.log_s_angle.min() + self.log_s_band.min()),
                float(self.log_s_angle.max() + self.log_s_band.max()))


def stone_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb,
                flight_effect="relative_velocity") -> StoneState:
    """Velocity ratios, omega, theta' and log10 S of each (theta, f) pair (S3, S4, S6, S7).

    The Strouhal number uses the emitted frequency f_e = f (1 - M_a cos theta) of each
    observed band centre f (Doppler shift of the moving source). With
    ``flight_effect="sae_arp876"`` the effective velocity is the static one, Ve = Vj.
    log10 S is kept as the sum of a band part, log10 f, and an angle part (StoneState).
    """
    if flight_effect not in FLIGHT_EFFECTS:
        raise ModelRangeError(f"Stone jet mixing: flight_effect = {flight_effect!r}; allowed: {FLIGHT_EFFECTS}")
    f = np.asarray(f, dtype=float)
    theta = np.asarray(theta, dtype=float)
    Va = flight_mach * c_amb
    if not jet_velocity > Va:
        raise ModelRangeError(
            f"Stone jet mixing: jet_velocity = {jet_velocity:.1f} m/s must exceed the flight "
            f"velocity {Va:.1f} m/s (relative velocity Vj - Va > 0)")
    Ve = float(effective_velocity(jet_velocity, Va if flight_effect == "relative_velocity" else 0.0))
    vr = jet_velocity / c_amb
    ver = Ve / c_amb
    theta_eff = effective_angle_deg(theta, vr)
    if np.any(theta_eff > THETA_EFF_MAX_DEG):
        raise ModelRangeError(
            f"Stone jet mixing: effective angle theta' = {theta_eff.max():.1f} deg above the table's "
            f"{THETA_EFF_MAX_DEG:.0f} deg (Vj/c = {vr:.2f})")
    D = np.sqrt(4.0 * jet_area / np.pi)
    temperature_factor = (jet_T_total / T_amb) ** (0.4 * (1.0 + np.cos(np.radians(theta_eff))))
    state = StoneState(vr, ver, float(density_exponent(ver)), theta_eff, np.log10(f),
                       np.log10((1.0 - flight_mach * np.cos(theta)) * (D / Ve)
                                * temperature_factor))
    lo, hi = LOG_S_TABLE
    s_min, s_max = state.log_s_range
    if s_min < lo or s_max > hi:
        raise ModelRangeError(
            f"Stone jet mixing: log10 Strouhal number in [{s_min:.2f}, {s_max:.2f}] "
            f"leaves the table range [{lo}, {hi}] (f = {f.min():.0f}-{f.max():.0f} Hz, "
            f"D = {D:.3f} m, Ve = {Ve:.1f} m/s)")
    return state


def component_levels(component: StoneComponent, state: StoneState, theta, jet_density,
                     jet_area, flight_mach, rho_amb, c_amb, distance=1.0,
                     flight_effect="relative_velocity") -> np.ndarray:
    """SPL_c of (S1) without the spectrum table T_c [dB re 20 uPa], shape (len(theta),):
    every term that depends on the emission angle but not on the band."""
    theta = np.asarray(theta, dtype=float)
    mach_for_mc = flight_mach if flight_effect == "relative_velocity" else 0.0
    Mc = convective_mach(state.jet_velocity_ratio, mach_for_mc, component.convection_factor)
    return (uncorrected_overall_level(component, state.effective_velocity_ratio)
            + 10.0 * np.log10((rho_amb / RHO0) ** 2 * (c_amb / A0) ** 4)
            + 10.0 * np.log10(jet_area / distance**2)
            + 10.0 * state.omega * np.log10(jet_density / rho_amb)
            + convective_amplification_db(Mc, theta))


@lru_cache(maxsize=None)
def _component_tables(components: tuple) -> tuple:
    """(log10 S breakpoints, theta' breakpoints, T_c of each component stacked (n_c, n_s,
    n_theta')) of the components' tables, which share one grid (ValueError if not)."""
    tables = [load_table(COMPONENTS[name].table) for name in components]
    first = tables[0]
    for t in tables[1:]:
        if not (np.array_equal(t.log_s, first.log_s)
                and np.array_equal(t.theta_eff_deg, first.theta_eff_deg)):
            raise ValueError(f"Stone tables {components} are not on one (log10 S, theta') grid")
    return first.log_s, first.theta_eff_deg, np.stack([t.level for t in tables])


@njit(cache=True, nogil=True)
def _cell(breakpoints, x):
    """(index of the lower breakpoint, fraction) of x in ascending ``breakpoints``, the
    cell clipped to the table (linear extrapolation beyond its ends)."""
    i = min(max(np.searchsorted(breakpoints, x, side="right") - 1, 0), breakpoints.size - 2)
    return i, (x - breakpoints[i]) / (breakpoints[i + 1] - breakpoints[i])


@njit(cache=True, nogil=True)
def _band_mean_square(log_s_angle, log_s_band, theta_eff_deg, levels, log_s_nodes, theta_nodes,
                      table):
    """(S8)-(S9): sum over the components c of p_ref^2 10^((levels[c] + T_c)/10) [Pa^2],
    shape (n_theta, n_f), with T_c(log10 S, theta') bilinear in ``table[c]`` (n_s, n_theta')
    on the breakpoints ``log_s_nodes`` x ``theta_nodes`` and log10 S = log_s_angle[theta] +
    log_s_band[f] (StoneState); ``levels`` (n_c, n_theta) from :func:`component_levels`."""
    n_theta, n_f = log_s_angle.size, log_s_band.size
    out = np.zeros((n_theta, n_f))
    p_ref2 = P_REF * P_REF
    ln10_10 = math.log(10.0) / 10.0
    for i in range(n_theta):
        j, v = _cell(theta_nodes, theta_eff_deg[i])
        for b in range(n_f):
            k, u = _cell(log_s_nodes, log_s_angle[i] + log_s_band[b])
            one_u, one_v = 1.0 - u, 1.0 - v
            for c in range(table.shape[0]):
                t_c = (one_u * one_v * table[c, k, j] + u * one_v * table[c, k + 1, j]
                       + one_u * v * table[c, k, j + 1] + u * v * table[c, k + 1, j + 1])
                out[i, b] += p_ref2 * math.exp((levels[c, i] + t_c) * ln10_10)
    return out


def stone_mean_square_pressure(f, theta, jet_velocity, jet_T_total, jet_density, jet_area,
                               flight_mach, T_amb, rho_amb, c_amb,
                               components=DEFAULT_COMPONENTS, distance=1.0,
                               flight_effect="relative_velocity") -> np.ndarray:
    """Band mean-square pressure [Pa^2] at ``distance`` [m] (S9), shape (len(theta), len(f)).

    Parameters
    ----------
    f : array (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array (n_theta,)
        Emission angle from the inlet axis [rad], 0..pi.
    jet_velocity, jet_T_total, jet_density, jet_area : float
        Fully expanded jet: Vj [m/s], total temperature [K], density [kg/m^3], area [m^2].
    flight_mach : float
        Aircraft Mach number M_a [-], 0 <= M_a < 1.
    T_amb, rho_amb, c_amb : float
        Ambient temperature [K], density [kg/m^3], speed of sound [m/s].
    components : tuple of str
        Any of "large_scale", "small_scale" (default both).
    distance : float
        Far-field distance R [m] (jet_source.jet_mixing_spectrum uses 1 m).
    flight_effect : {"relative_velocity", "sae_arp876"}
        Flight-effect form (module docstring).

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square sound pressure per band [Pa^2].
    """
    unknown = [c for c in components if c not in COMPONENTS]
    if unknown or not components:
        raise ModelRangeError(f"Stone jet mixing: components {tuple(components)!r}; allowed: "
                              f"{tuple(COMPONENTS)}")
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    state = stone_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb,
                        flight_effect)
    levels = np.stack([component_levels(COMPONENTS[name], state, theta, jet_density, jet_area,
                                        flight_mach, rho_amb, c_amb, distance, flight_effect)
                       for name in components])
    total = _band_mean_square(state.log_s_angle, state.log_s_band, state.theta_eff_deg, levels,
                              *_component_tables(tuple(components)))
    if flight_effect == "sae_arp876":
        from .sae_arp876 import forward_velocity_index
        vr = state.jet_velocity_ratio
        factor = (((vr - flight_mach) / vr) ** forward_velocity_index(np.degrees(theta))
                  / (1.0 - flight_mach * np.cos(theta)))
        total *= factor[:, None]
    return total


def stone_warnings(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb,
                   flight_effect="relative_velocity") -> list[str]:
    """Soft-limit messages of the Stone tables for this state (see module docstring)."""
    state = stone_state(f, theta, jet_velocity, jet_T_total, jet_area, flight_mach, T_amb, c_amb,
                        flight_effect)
    out = []
    lo, hi = LOG_S_FINE
    s_min, s_max = state.log_s_range
    if s_min < lo or s_max > hi:
        out.append(f"Stone: log10 Strouhal number range [{s_min:.2f}, {s_max:.2f}] "
                   f"extends beyond the finely tabulated [{lo}, {hi}]; those bands are interpolated "
                   f"towards the table's end rows at +/-3.6")
    if state.theta_eff_deg.max() > THETA_EFF_FINE_DEG:
        out.append(f"Stone: effective angle theta' up to {state.theta_eff_deg.max():.1f} deg, beyond the "
                   f"finely tabulated {THETA_EFF_FINE_DEG:.0f} deg (coarse 200-250 deg column)")
    return out
