"""Fan noise: Heidmann's method (NASA TM X-71763), inlet and discharge, broadband and tones.

Method
------
Heidmann, "Interim prediction method for fan and compressor source noise", NASA TM X-71763
(1975, revised 1979), as implemented in ANOPP's fan module (Zorumski 1982, NASA TM-83199 part 2,
sec. 8.1) and reproduced in MIT-LAE/pyNA / MIT-LAE/pyna (``fan_heidman``, ``compute_fan_source_noise``,
which name Heidmann's equations and figures used below). Each component c has the level

    L_c = 20 lg(1.8 dT/1 K) + 10 lg(W/0.45359 kg/s) + F1_c(M_tr, M_d) + F2_c(RSS) + F3_c(theta)
          + C_c - 40 lg(1 - M_0 cos theta) + 20 lg(rho_0 c_0^2/(rho_sl c_sl^2))      (H1)

in dB re 20 uPa as the lossless band (or tone) SPL at r = 1 m: dT the stage total-temperature
rise (in degF, the factor 1.8), W the fan airflow (in lbm/s), M_tr the rotor tip relative Mach
number, M_d its value at the design point, RSS the rotor-stator spacing in % of rotor chord,
F3 the directivity figures, C the inlet-guide-vane increments. The last two terms are ANOPP's
(as pyNA applies them): the convective amplification of a moving source and the ANOPP
normalisation of the level by sea-level rho c^2 and back by the local one.

Components (Heidmann's equations / figures; "original" method):
- inlet broadband (eq. 4, Fig. 4A, 6B, 7A): F1 = 58.5 [+20 lg M_d if M_d > 1]
  [-20 lg(M_tr/0.9) if M_tr > 0.9]; F2 = -5 lg(RSS/300);
- discharge broadband (eq. 10, Fig. 4B, 6B, 7B): F1 = 60 [+20 lg M_d] [-20 lg M_tr if M_tr > 1];
  F2 = -5 lg(RSS/300); C = +3 dB with inlet guide vanes;
- broadband spectrum (Fig. 5): 10 lg exp(-0.5 (ln(f/(2.5 f_b))/ln 2.2)^2) = -3.4930 ln^2(f/(2.5 f_b));
- inlet tones (eq. 6, Fig. 10A, 12, 13A): F1 = 60.5 for M_tr <= 0.72, else
  min(60.5 + 50 lg(M_tr/0.72), 59.5 + 80 lg(1/M_tr)); with M_d > 1: +20 lg M_d on the first
  branch and 59.5 + 80 lg(M_d/M_tr) on the second (the 1979 revision); F2 = -10 lg(RSS/300);
- discharge tones (eq. 12, Fig. 10B, 12, 13B): F1 = 63 [+20 lg M_d] [-20 lg M_tr if M_tr > 1];
  F2 = -10 lg(RSS/300); C = +6 dB with inlet guide vanes;
- harmonics (Fig. 8-9): tone h at h f_b, level L - dL_h with dL_1 = 0 (cut-on) or 8 dB
  (cut-off: delta = M_t/|1 - V/B| < 1.05 and M_t < 1, ANOPP eq. 8), dL_h = 3 (h - 1) dB for
  h >= 2 (3 (h + 1) with inlet guide vanes); each tone goes whole into the 1/3-octave band
  whose edges f_m 10^(+-1/20) hold its observed frequency;
- combination tones (eq. 8-9, Fig. 14, 15A, 16), for M_tr >= 1 (ANOPP's criterion): three
  sub-harmonic components k = 1, 2, 3 peaking at f_b/2^k, coefficients in
  enoise/data/fan_noise/heidmann_combination_tone_coefficients.csv; C = -5 dB with inlet guide
  vanes; radiated forward (counted once, with the inlet components).

f_b = B N is the blade-passing frequency (B rotor blades, N shaft speed [rev/s]); the observed
band f holds emitted frequency f_e = f (1 - M_0 cos theta) (convention of
:mod:`enoise.noise.jet_source`); theta from the inlet axis.

Revision option (``broadband_revision``): ``"heidmann"`` (default) as above; ``"geae"``, the GE
large-fan revision of the broadband F1/F2 (Kontos, Janardan & Gliebe, NASA CR-195480, 1996, as
in pyNA): inlet F1 = 58.5 [+20 lg M_d] - 50 lg(M_tr/0.9) above 0.9 and F2 = 0; discharge
F1 = 63 [+20 lg M_d] - 30 lg M_tr above 1. It is offered so the module can be checked against
the NASA STCA verification data, which use it.

Multi-stage fans: the method is for one stage. A fan of n stages is applied here as one
equivalent stage with the stage temperature rise dT_fan/n and the whole fan airflow, the
first stage's blades, tip speed and spacing (:func:`enoise.engine.noise_states.fan_state`);
the inlet-radiated noise of the later stages is shielded by the first rotor, the discharge
noise of all stages is taken as that of one stage (a stated simplification).
Inflow distortion (static-test) increments are not applied: clean inflow (flight) is assumed.

Validity
--------
Hard limits (ModelRangeError): non-finite input, f <= 0, theta outside [0, pi], non-positive
airflow, temperature rise, shaft speed, tip Mach numbers, blade or vane counts, RSS; flight Mach
outside [0, 1); M_tr above 2.0 (beyond Heidmann's data and the combination-tone figure).
Soft limits (:func:`heidmann_fan_warnings`): M_tr above 1.61 (end of Fig. 15A); RSS outside
[30, 300] %; stage temperature rise above 100 K.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..atmosphere import A0, GAMMA, R_AIR, RHO0
from ..compile_cache import register_module
from ..errors import ModelRangeError
from .bands import band_edges
from .source_tables import check_spectrum_arguments, finite_number, read_table

register_module(__file__)

SOURCE = "Heidmann fan noise"
P_REF = 20e-6
#: ln(10)/10: 10^(L/10) = exp(L LN10_10)
LN10_10 = math.log(10.0) / 10.0
COMPONENTS = ("inlet_broadband", "discharge_broadband", "inlet_tones", "discharge_tones",
              "combination_tones")
#: The components whose band levels are continuous in emission angle: the broadband and the
#: combination tones follow spectrum shapes of the emitted frequency (Figures 5 and 14; the two
#: lines of Figure 14 meet at f/f_b = 1/2^k).  Each rotor-stator tone harmonic lies in the one
#: band that holds its Doppler-shifted frequency, so its band levels jump where that frequency
#: crosses a band edge.
CONTINUOUS_COMPONENTS = ("inlet_broadband", "discharge_broadband", "combination_tones")
BROADBAND_REVISIONS = ("heidmann", "geae")
#: Hard and soft limits (module docstring).
TIP_MACH_MAX = 2.0
SOFT_TIP_MACH_MAX = 1.61
SOFT_RSS = (30.0, 300.0)
SOFT_STAGE_TEMPERATURE_RISE = 100.0
#: Cut-off criterion of the fundamental (ANOPP sec. 8.1 eq. 8).
CUTOFF_DELTA = 1.05
#: 10 lg(e) 0.5 / ln(2.2)^2 of the broadband spectrum (Fig. 5).
BROADBAND_SPECTRUM_COEFFICIENT = 10.0 * math.log10(math.e) * 0.5 / math.log(2.2) ** 2


@dataclass(frozen=True)
class FanState:
    """Fan state of Heidmann's method (SI; one equivalent stage, module docstring).

    Attributes
    ----------
    mass_flow : float
        Fan airflow W [kg/s].
    temperature_rise : float
        Stage total-temperature rise dT [K].
    shaft_frequency : float
        Rotor shaft speed N [rev/s].
    tip_relative_mach : float
        Rotor tip relative (helical) Mach number M_tr [-].
    tip_tangential_mach : float
        Rotor tip tangential Mach number M_t = U_tip/c [-] (cut-off criterion).
    design_tip_relative_mach : float
        M_tr at the engine design point, M_d [-].
    blade_count, vane_count : int
        Rotor blades B and downstream stator vanes V.
    rotor_stator_spacing : float
        RSS [% of rotor chord].
    inlet_guide_vanes : bool
        The stage has inlet guide vanes.
    """

    mass_flow: float
    temperature_rise: float
    shaft_frequency: float
    tip_relative_mach: float
    tip_tangential_mach: float
    design_tip_relative_mach: float
    blade_count: int
    vane_count: int
    rotor_stator_spacing: float
    inlet_guide_vanes: bool

    @property
    def blade_passing_frequency(self) -> float:
        """f_b = B N [Hz] (emitted)."""
        return self.blade_count * self.shaft_frequency


def _check(f, theta, state: FanState, flight_mach, T_amb, p_amb):
    f, theta = check_spectrum_arguments(SOURCE, f, theta)
    for name in ("mass_flow", "temperature_rise", "shaft_frequency", "tip_tangential_mach",
                 "design_tip_relative_mach", "rotor_stator_spacing"):
        finite_number(SOURCE, name, getattr(state, name), 0.0, lower_inclusive=False)
    finite_number(SOURCE, "tip_relative_mach", state.tip_relative_mach, 0.0, TIP_MACH_MAX,
                  lower_inclusive=False)
    for name in ("blade_count", "vane_count"):
        n = getattr(state, name)
        if int(n) != n or n < 1:
            raise ModelRangeError(f"{SOURCE}: {name} = {n!r} must be a positive integer")
    m0 = finite_number(SOURCE, "flight_mach", flight_mach, 0.0)
    if m0 >= 1.0:
        raise ModelRangeError(f"{SOURCE}: flight_mach = {m0} outside [0, 1)")
    t0 = finite_number(SOURCE, "T_amb", T_amb, 0.0, lower_inclusive=False)
    p0 = finite_number(SOURCE, "p_amb", p_amb, 0.0, lower_inclusive=False)
    return f, theta, m0, t0, p0


def _directivity(name, theta):
    _, d = read_table("fan_noise", name)
    return np.interp(np.degrees(theta), d[:, 0], d[:, 1])


def temperature_flow_term(state: FanState, theta, flight_mach, T_amb, p_amb) -> np.ndarray:
    """20 lg(1.8 dT) + 10 lg(2.20462 W) - 40 lg(1 - M_0 cos theta) + ANOPP rho c^2 term [dB] (H1)."""
    c0 = math.sqrt(GAMMA * R_AIR * T_amb)
    rho0 = p_amb / (R_AIR * T_amb)
    return (20.0 * math.log10(1.8 * state.temperature_rise)
            + 10.0 * math.log10(2.20462 * state.mass_flow)
            - 40.0 * np.log10(1.0 - flight_mach * np.cos(theta))
            + 20.0 * math.log10(rho0 * c0 * c0 / (RHO0 * A0 * A0)))


def _design_term(md):
    return 20.0 * math.log10(md) if md > 1.0 else 0.0


def inlet_broadband_f1(mtr, md, revision="heidmann") -> float:
    """F1 of inlet broadband noise [dB] (Heidmann eq. 4, Fig. 4A; GE revision, docstring)."""
    slope = 20.0 if revision == "heidmann" else 50.0
    return 58.5 + _design_term(md) - (slope * math.log10(mtr / 0.9) if mtr > 0.9 else 0.0)


def discharge_broadband_f1(mtr, md, revision="heidmann") -> float:
    """F1 of discharge broadband noise [dB] (Heidmann eq. 10, Fig. 4B; GE revision)."""
    base, slope = (60.0, 20.0) if revision == "heidmann" else (63.0, 30.0)
    return base + _design_term(md) - (slope * math.log10(mtr) if mtr > 1.0 else 0.0)


def inlet_tone_f1(mtr, md) -> float:
    """F1 of inlet rotor-stator interaction tones [dB] (Heidmann eq. 6, Fig. 10A, 1979)."""
    if mtr <= 0.72:
        return 60.5 + _design_term(md)
    a = 60.5 + _design_term(md) + 50.0 * math.log10(mtr / 0.72)
    b = 59.5 + 80.0 * math.log10(max(md, 1.0) / mtr)
    return min(a, b)


def discharge_tone_f1(mtr, md) -> float:
    """F1 of discharge rotor-stator interaction tones [dB] (Heidmann eq. 12, Fig. 10B)."""
    return 63.0 + _design_term(md) - (20.0 * math.log10(mtr) if mtr > 1.0 else 0.0)


def is_cut_off(state: FanState) -> bool:
    """Fundamental tone cut off: M_t/|1 - V/B| < 1.05 and M_t < 1 (ANOPP sec. 8.1 eq. 8)."""
    ratio = abs(1.0 - state.vane_count / state.blade_count)
    if ratio == 0.0:
        return False
    return state.tip_tangential_mach / ratio < CUTOFF_DELTA and state.tip_tangential_mach < 1.0


def harmonic_fall_off(h: int, cut_off: bool, inlet_guide_vanes: bool) -> float:
    """Level of harmonic h below the tone level [dB] (Heidmann Fig. 8-9)."""
    if h == 1:
        return 8.0 if cut_off else 0.0
    return 3.0 * (h + 1) if inlet_guide_vanes else 3.0 * (h - 1)


def broadband_spectrum_db(f_emitted, bpf) -> np.ndarray:
    """-3.4930 ln^2(f_e/(2.5 f_b)) [dB] (Heidmann Fig. 5)."""
    return -BROADBAND_SPECTRUM_COEFFICIENT * np.log(np.asarray(f_emitted) / (2.5 * bpf)) ** 2


def combination_tone_db(mtr, f_emitted, bpf) -> np.ndarray:
    """Sum over k = 1..3 of 10^((F1_k(M_tr) + F3_k(f_e/f_b))/10), as a level [dB] (Fig. 14, 15A)."""
    return 10.0 * np.log10(_combination_tone_power(mtr, f_emitted, bpf))


def _combination_tone_terms(mtr) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The combination tones k = 1..3 (Fig. 14, 15A) as (1/2^k (n_k,), 10^((F1_k(M_tr) + o)/10)
    (n_k, 2), s/10 (n_k, 2)), column 0 for x = f_e/f_b <= 1/2^k (F3_k = s4 lg x + o4), column 1
    above (s3 lg x + o3): tone k is 10^((F1_k + F3_k)/10) = 10^((F1_k + o)/10) x^(s/10)."""
    _, c = read_table("fan_noise", "heidmann_combination_tone_coefficients.csv")
    lm = math.log10(mtr)
    breaks, scale, exponent = [], [], []
    for k, m_break, s1, o1, s2, o2, s3, o3, s4, o4 in c:
        f1 = s1 * lm + o1 if mtr < m_break else s2 * lm + o2
        breaks.append(1.0 / 2.0**k)
        scale.append((math.exp((f1 + o4) * LN10_10), math.exp((f1 + o3) * LN10_10)))
        exponent.append((s4 / 10.0, s3 / 10.0))
    return (np.array(breaks), np.array(scale).reshape(-1, 2),
            np.array(exponent).reshape(-1, 2))


@register_jitable
def _powers(values, exponent):
    """values^exponent [-] of positive values (n,) for every exponent (n_k, 2): (n_k, 2, n)."""
    out = np.empty((exponent.shape[0], 2, values.size))
    for k in range(exponent.shape[0]):
        for b in range(2):
            for i in range(values.size):
                out[k, b, i] = values[i] ** exponent[k, b]
    return out


@register_jitable
def _combination_tone_sum(x, breaks, scale, powers_a, a, powers_b, b):
    """Sum over k of 10^((F1_k + F3_k(x))/10) [-] at x = f_e/f_b = x_a x_b, given the powers
    x_a^(s/10) and x_b^(s/10) (:func:`_powers`, entries ``a`` and ``b``) of its two factors
    (:func:`_combination_tone_terms`)."""
    total = 0.0
    for k in range(breaks.size):
        c = 0 if x <= breaks[k] else 1
        total += scale[k, c] * powers_a[k, c, a] * powers_b[k, c, b]
    return total


def _combination_tone_power(mtr, f_emitted, bpf) -> np.ndarray:
    """The sum of :func:`combination_tone_db` as a power ratio [-]."""
    x = np.asarray(f_emitted, dtype=float) / bpf
    breaks, scale, exponent = _combination_tone_terms(mtr)
    return _combination_tone_array(x.ravel(), breaks, scale, exponent).reshape(x.shape)


@njit(cache=True, nogil=True)
def _combination_tone_array(x, breaks, scale, exponent):
    powers, one = _powers(x, exponent), _powers(np.ones(1), exponent)
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = _combination_tone_sum(x[i], breaks, scale, powers, i, one, 0)
    return out


@register_jitable
def _tone_band(tone, lo, hi, ordered):
    """Band index holding the tone frequency ``tone`` [Hz], -1 if none (edges ``lo``, ``hi``);
    the lowest such band where two bands' edges overlap (by rounding).  With ``ordered``
    bands only the last band starting at or below the tone and the one before it can hold
    it (a band's edges span a factor 10^0.1, the centres at least about as much)."""
    if not ordered:   # test every band
        for j in range(lo.size):
            if tone >= lo[j] and tone < hi[j]:
                return j
        return -1
    k = np.searchsorted(lo, tone, side="right") - 1
    if k >= 1 and tone >= lo[k - 1] and tone < hi[k - 1]:
        return k - 1
    if k >= 0 and tone < hi[k]:
        return k
    return -1


@njit(cache=True, nogil=True)
def _tone_band_array(tones, lo, hi, ordered):
    out = np.empty(tones.size, dtype=np.int64)
    for i in range(tones.size):
        out[i] = _tone_band(tones[i], lo, hi, ordered)
    return out


def _ordered(f) -> bool:
    return bool(f.size >= 2 and np.all(np.diff(f) > 0.0))


def _tone_bands(f, tone_observed):
    """Band index (same shape as ``tone_observed``) holding each tone frequency, -1 if none
    (edges f 10^(+-1/20); :func:`_tone_band`)."""
    f = np.asarray(f, dtype=float)
    lo, hi = band_edges(f)
    tones = np.asarray(tone_observed, dtype=float)
    return _tone_band_array(tones.ravel(), lo, hi, _ordered(f)).reshape(tones.shape)


def heidmann_fan_spectrum(f, theta, state: FanState, flight_mach, T_amb, p_amb, *,
                          components=COMPONENTS, n_harmonics=10,
                          broadband_revision="heidmann") -> np.ndarray:
    """Fan noise band mean-square pressure at 1 m [Pa^2], shape (n_theta, n_f).

    Parameters
    ----------
    f : array_like (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array_like (n_theta,)
        Emission angles from the engine inlet axis [rad], 0..pi.
    state : FanState
        Equivalent-stage fan state (:func:`enoise.engine.noise_states.fan_state` for the F100).
    flight_mach : float
        Aircraft Mach number M_0 [-], 0 <= M_0 < 1.
    T_amb, p_amb : float
        Ambient static temperature [K] and pressure [Pa] at the aircraft.
    components : tuple of str, keyword-only
        Any of COMPONENTS (default all).
    n_harmonics : int, keyword-only
        Tone harmonics of the blade-passing frequency to include (default 10, pyNA's).
    broadband_revision : {"heidmann", "geae"}, keyword-only
        Broadband F1/F2 (module docstring).

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square pressure per band [Pa^2] at r = 1 m, lossless.

    References
    ----------
    Heidmann, NASA TM X-71763 (1979), eqs. 4, 6, 8-10, 12, Figures 4-16; Zorumski 1982 sec. 8.1.
    """
    return _fan_parts(f, theta, state, flight_mach, T_amb, p_amb, components, n_harmonics,
                      broadband_revision)[0]


def _fan_parts(f, theta, state, flight_mach, T_amb, p_amb, components, n_harmonics,
               broadband_revision):
    """(spectrum, its CONTINUOUS_COMPONENTS part) of :func:`heidmann_fan_spectrum`."""
    f, theta, m0, t0, p0 = _check(f, theta, state, flight_mach, T_amb, p_amb)
    unknown = [c for c in components if c not in COMPONENTS]
    if unknown or not components:
        raise ModelRangeError(f"{SOURCE}: components {tuple(components)!r}; allowed: {COMPONENTS}")
    if broadband_revision not in BROADBAND_REVISIONS:
        raise ModelRangeError(f"{SOURCE}: broadband_revision = {broadband_revision!r}; allowed: "
                              f"{BROADBAND_REVISIONS}")
    n_h = int(n_harmonics)
    if n_h != n_harmonics or n_h < 1:
        raise ModelRangeError(f"{SOURCE}: n_harmonics = {n_harmonics!r} must be a positive integer")
    mtr, md = state.tip_relative_mach, state.design_tip_relative_mach
    igv = bool(state.inlet_guide_vanes)
    bpf = state.blade_passing_frequency
    doppler = 1.0 - m0 * np.cos(theta)
    base = temperature_flow_term(state, theta, m0, t0, p0)  # (n_theta,)
    f2_bb = 0.0 if broadband_revision == "geae" else -5.0 * math.log10(state.rotor_stator_spacing / 300.0)
    f2_bb_discharge = -5.0 * math.log10(state.rotor_stator_spacing / 300.0)
    f2_tone = -10.0 * math.log10(state.rotor_stator_spacing / 300.0)
    # levels [dB] -> power ratios as exp(L ln(10)/10) (several times faster than 10^(L/10))
    broadband = np.zeros(theta.size)   # sum of the broadband components' 10^(L_c(theta)/10)
    if "inlet_broadband" in components:
        lvl = (base + inlet_broadband_f1(mtr, md, broadband_revision) + f2_bb
               + _directivity("heidmann_inlet_broadband_directivity.csv", theta))
        broadband += np.exp(lvl * LN10_10)
    if "discharge_broadband" in components:
        lvl = (base + discharge_broadband_f1(mtr, md, broadband_revision) + f2_bb_discharge
               + _directivity("heidmann_discharge_broadband_directivity.csv", theta) + (3.0 if igv else 0.0))
        broadband += np.exp(lvl * LN10_10)
    tones = []   # P_ref^2 10^(L(theta)/10) of each tone kind
    if "inlet_tones" in components:
        tones.append(P_REF**2 * np.exp((base + inlet_tone_f1(mtr, md) + f2_tone
                                        + _directivity("heidmann_inlet_tone_directivity.csv", theta))
                                       * LN10_10))
    if "discharge_tones" in components:
        tones.append(P_REF**2 * np.exp((base + discharge_tone_f1(mtr, md) + f2_tone
                                        + _directivity("heidmann_discharge_tone_directivity.csv", theta)
                                        + (6.0 if igv else 0.0)) * LN10_10))
    cut = is_cut_off(state)
    fall_off = np.array([math.exp(-harmonic_fall_off(h, cut, igv) * LN10_10)
                         for h in range(1, n_h + 1)])
    # P_ref^2 10^(L(theta)/10) of the combination tones and their terms; none: empty
    combination, terms = np.zeros(0), (np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)))
    if "combination_tones" in components and mtr >= 1.0:
        lvl = (base + _directivity("heidmann_combination_tone_directivity.csv", theta)
               + (-5.0 if igv else 0.0))
        combination, terms = P_REF**2 * np.exp(lvl * LN10_10), _combination_tone_terms(mtr)
    lo, hi = band_edges(f)
    return _spectra_compiled(f, doppler, P_REF**2 * broadband, bpf,
                             np.array(tones).reshape(len(tones), theta.size), fall_off, lo, hi,
                             _ordered(f), combination, *terms)


@njit(cache=True, nogil=True)
def _spectra_compiled(f, doppler, broadband, bpf, tones, fall_off, lo, hi, ordered,
                      combination, breaks, scale, exponent):
    """(spectrum, continuous part) [Pa^2 at 1 m], each (n_theta, n_f), of the emission angles'
    Doppler factors 1 - M_0 cos theta: the broadband spectrum shape (Fig. 5,
    :func:`broadband_spectrum_db`) of each (theta, f) pair's emitted frequency
    f_e = f (1 - M_0 cos theta) times ``broadband`` (n_theta), the
    rotor-stator tone harmonics (``tones`` (n_kinds, n_theta) times ``fall_off`` (n_h)) added
    to the band holding each one's observed frequency h f_b / (1 - M_0 cos theta), and the
    combination tones (``combination`` (n_theta), empty if none, times
    :func:`_combination_tone_sum` of f_e / f_b = (f / f_b) (1 - M_0 cos theta)).  The
    logarithm of f_e is the sum of those of its factors, so that the transcendental functions
    are evaluated per band and per angle, one exp per (theta, f) pair."""
    n_theta, n_f = doppler.size, f.size
    out = np.empty((n_theta, n_f))
    continuous = np.empty((n_theta, n_f))
    ln_f = np.log(f / (2.5 * bpf))
    ln_doppler = np.log(doppler)
    width = BROADBAND_SPECTRUM_COEFFICIENT * LN10_10
    if combination.size:
        powers_f, powers_doppler = _powers(f / bpf, exponent), _powers(doppler, exponent)
    for i in range(n_theta):
        for j in range(n_f):
            ln = ln_f[j] + ln_doppler[i]
            out[i, j] = broadband[i] * math.exp(-width * ln * ln)
            continuous[i, j] = out[i, j]
        for h in range(fall_off.size):
            band = _tone_band((h + 1) * bpf / doppler[i], lo, hi, ordered)
            if band >= 0:
                for kind in range(tones.shape[0]):
                    out[i, band] += tones[kind, i] * fall_off[h]
        if combination.size:
            for j in range(n_f):
                tone = combination[i] * _combination_tone_sum(
                    f[j] * doppler[i] / bpf, breaks, scale, powers_f, j, powers_doppler, i)
                out[i, j] += tone
                continuous[i, j] += tone
    return out, continuous


def heidmann_fan_spectra(f, theta, state: FanState, flight_mach, T_amb, p_amb, *,
                         components=COMPONENTS, n_harmonics=10,
                         broadband_revision="heidmann") -> tuple[np.ndarray, np.ndarray]:
    """(:func:`heidmann_fan_spectrum`, the part of its ``components`` that are in
    CONTINUOUS_COMPONENTS) from one evaluation [Pa^2], each of shape (n_theta, n_f): the
    values of two calls, the second with only those components."""
    return _fan_parts(f, theta, state, flight_mach, T_amb, p_amb, components, n_harmonics,
                      broadband_revision)


def heidmann_fan_warnings(f, theta, state: FanState, flight_mach, T_amb, p_amb) -> list[str]:
    """Soft validity-limit messages (empty list if none); raises ModelRangeError as the spectrum."""
    _check(f, theta, state, flight_mach, T_amb, p_amb)
    out = []
    if state.tip_relative_mach > SOFT_TIP_MACH_MAX:
        out.append(f"{SOURCE}: tip relative Mach {state.tip_relative_mach:.3f} above {SOFT_TIP_MACH_MAX}, "
                   f"the end of Heidmann's combination-tone figure 15A")
    lo, hi = SOFT_RSS
    if not lo <= state.rotor_stator_spacing <= hi:
        out.append(f"{SOURCE}: rotor-stator spacing {state.rotor_stator_spacing:g} % outside "
                   f"[{lo:g}, {hi:g}] % of Heidmann's data")
    if state.temperature_rise > SOFT_STAGE_TEMPERATURE_RISE:
        out.append(f"{SOURCE}: stage temperature rise {state.temperature_rise:.1f} K above "
                   f"{SOFT_STAGE_TEMPERATURE_RISE:g} K")
    return out
