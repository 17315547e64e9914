"""Jet mixing-noise source: one entry point for the noise kernel, several methods.

:func:`jet_mixing_spectrum` (the entry point the noise model calls) returns the mean-square
sound pressure per 1/3-octave band [Pa^2] at r = 1 m (lossless free field, far-field
law extrapolated to 1 m) that an observer hears at the OBSERVED band centre
frequencies f, for emission angles theta from the engine inlet axis (flight
direction; the jet axis is theta = pi), with flight effect, convective amplification
and Doppler shift of the moving source included.

Methods (``method=``)
---------------------
``"stone"`` (default)
    Stone's NASA jet mixing-noise method, single-stream large- plus small-scale
    mixing components, from the public SUAVE transcription
    (:mod:`enoise.noise.stone_jet_mixing`, equations S1-S9 there).
``"sae_arp876"``
    SAE ARP876 / ANOPP single-stream jet mixing method, Zorumski 1982 (NASA TM-83199
    part 2, section 8.4, eqs. 3, 8, 9, Tables II-VII) as reproduced in MIT-LAE/pyNA
    (:mod:`enoise.noise.sae_arp876`).

Doppler factor used by both: the observed band at f collects the energy emitted in
the band at f_e = f (1 - M_a cos theta) (source moving along the inlet axis at M_a; the
Doppler shift of a moving source, e.g. Dowling & Ffowcs Williams, *Sound and Sources of
Sound*, 1983, ch. 9; Zorumski 1982, NASA TM-83199, eq. 8's frequency argument).
ARP876 multiplies the band mean-square pressure by its dynamic factor
1/(1 - M_a cos theta) (Zorumski eq. 8); Stone's method has no separate amplitude
factor (the flight effect acts through the relative velocity), see the modules.

Validity
--------
Hard limits raise :class:`enoise.errors.ModelRangeError` (never a NaN): non-finite
inputs, f <= 0, theta outside [0, pi], non-positive temperatures, density, area or
pressure, a negative jet velocity, jet static temperature above the total temperature,
flight Mach outside [0, 1), and each method's table limits (among them the Strouhal
table, which also bounds how small a positive relative velocity Vj - Va may be:
Stone's Strouhal number uses Ve = (Vj (Vj - Va))^0.5, ARP876's uses Vj - Va itself).
Soft limits are listed by :func:`jet_source_warnings` (the FMU logs them).

Silent source.  Both methods are relative-velocity models: the mixing noise vanishes as
Vj - Va -> 0 (Stone S3: Ve = Vj (1 - Va/Vj)^0.5 -> 0; ARP876 eq. 8: ((Vj - V0)/Vj)^m -> 0).
When the jet velocity is not above the flight velocity (Vj <= Va = M c_amb, including
Vj = 0, no jet) neither method is defined and the physical limit is no jet-mixing noise:
:func:`jet_mixing_spectrum` returns zeros (zero mean-square pressure, no error) and
:func:`is_silent` tells the caller, which records such steps (the noise kernel turns zero
power into its -100 dB level floor, never -inf or NaN).
"""

from __future__ import annotations

import numpy as np

from ..atmosphere import density as air_density
from ..atmosphere import speed_of_sound
from ..errors import ModelRangeError
from . import stone_jet_mixing

METHODS = ("stone", "sae_arp876")

#: Soft range of Vj/c_amb, log10 in [-0.4, 0.4]: the SAE ARP876 data range (Zorumski 1982
#: part 2 sec. 8.4 Tables III-IV), the only published velocity range available to this project.
SOFT_VELOCITY_RATIO = (10.0 ** -0.4, 10.0 ** 0.4)
#: Soft range of Tt_j/T_amb: the ARP876 spectral table (Zorumski Table VI), 1 ... 3.5.
SOFT_TEMPERATURE_RATIO = (1.0, 3.5)
#: Soft upper flight Mach number: the method's flight data are take-off/approach speeds;
#: above 0.4 the flight effect is an extrapolation of both methods' correlations.
SOFT_FLIGHT_MACH = 0.4


def _as_float(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ModelRangeError(f"jet source: {name} = {value!r} is not a number") from None
    if not np.isfinite(v):
        raise ModelRangeError(f"jet source: {name} = {v} is not finite")
    return v


def _check_inputs(f, theta, jet_velocity, jet_T_total, jet_T_static, jet_density, jet_area,
                  flight_mach, T_amb, p_amb):
    f = np.atleast_1d(np.asarray(f, dtype=float))
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    if f.ndim != 1 or theta.ndim != 1 or f.size == 0 or theta.size == 0:
        raise ModelRangeError("jet source: f and theta must be non-empty 1-D arrays")
    if not (np.all(np.isfinite(f)) and np.all(f > 0.0)):
        raise ModelRangeError(f"jet source: band frequencies must be finite and > 0, got "
                              f"[{np.nanmin(f)}, {np.nanmax(f)}] Hz")
    if not np.all(np.isfinite(theta)):
        raise ModelRangeError("jet source: emission angle theta is not finite")
    tol = 1e-9
    if theta.min() < -tol or theta.max() > np.pi + tol:
        raise ModelRangeError(f"jet source: emission angle theta in [{theta.min():.6f}, {theta.max():.6f}] rad "
                              f"outside [0, pi] (measured from the inlet axis)")
    theta = np.clip(theta, 0.0, np.pi)
    vals = {k: _as_float(k, v) for k, v in dict(
        jet_velocity=jet_velocity, jet_T_total=jet_T_total, jet_T_static=jet_T_static,
        jet_density=jet_density, jet_area=jet_area, flight_mach=flight_mach, T_amb=T_amb,
        p_amb=p_amb).items()}
    if vals["jet_velocity"] < 0.0:
        raise ModelRangeError(f"jet source: jet_velocity = {vals['jet_velocity']} must be >= 0")
    for k in ("jet_T_total", "jet_T_static", "jet_density", "jet_area", "T_amb", "p_amb"):
        if vals[k] <= 0.0:
            raise ModelRangeError(f"jet source: {k} = {vals[k]} must be > 0")
    if vals["jet_T_static"] > vals["jet_T_total"] * (1.0 + 1e-9):
        raise ModelRangeError(f"jet source: jet_T_static = {vals['jet_T_static']} K above "
                              f"jet_T_total = {vals['jet_T_total']} K")
    if not 0.0 <= vals["flight_mach"] < 1.0:
        raise ModelRangeError(f"jet source: flight_mach = {vals['flight_mach']} outside [0, 1)")
    return f, theta, vals


def is_silent(jet_velocity, flight_mach, T_amb) -> bool:
    """True when the jet is not faster than the flight, Vj <= Va = M c_amb (silent source).

    Parameters: jet velocity [m/s] (>= 0), flight Mach number [-] and ambient temperature
    [K] at the aircraft (finite; invalid values raise ModelRangeError).
    """
    vj = _as_float("jet_velocity", jet_velocity)
    mach = _as_float("flight_mach", flight_mach)
    t_amb = _as_float("T_amb", T_amb)
    if vj < 0.0:
        raise ModelRangeError(f"jet source: jet_velocity = {vj} m/s must be >= 0")
    if t_amb <= 0.0:
        raise ModelRangeError(f"jet source: T_amb = {t_amb} K must be > 0")
    return not vj > mach * float(speed_of_sound(t_amb))


#: Message of :func:`jet_source_warnings` for a silent source (constant text: logged once).
SILENT_SOURCE_MESSAGE = ("jet source: jet velocity not above the flight velocity (Vj <= Va): "
                         "no jet mixing noise (silent source) for such steps")


def jet_mixing_spectrum(f, theta, jet_velocity, jet_T_total, jet_T_static, jet_density, jet_area,
                        flight_mach, T_amb, p_amb, method="stone", *,
                        stone_components=stone_jet_mixing.DEFAULT_COMPONENTS,
                        stone_flight_effect="relative_velocity") -> np.ndarray:
    """Jet mixing-noise band mean-square pressure at 1 m [Pa^2], shape (len(theta), len(f)).

    Parameters
    ----------
    f : array_like (n_f,)
        Observed 1/3-octave band centre frequencies [Hz], > 0.
    theta : array_like (n_theta,)
        Emission angles from the engine inlet axis [rad], 0..pi (jet axis = pi).
    jet_velocity : float
        Fully expanded jet velocity Vj [m/s].
    jet_T_total, jet_T_static : float
        Jet total and (fully expanded) static temperature [K].
    jet_density : float
        Fully expanded jet density [kg/m^3].
    jet_area : float
        Fully expanded jet area [m^2].
    flight_mach : float
        Aircraft Mach number [-], 0 <= M < 1 (source moves along the inlet axis).
    T_amb, p_amb : float
        Ambient static temperature [K] and pressure [Pa] at the aircraft.
    method : {"stone", "sae_arp876"}
    stone_components : tuple of str, keyword-only
        Stone components to sum, any of "large_scale", "small_scale" (default both).
    stone_flight_effect : {"relative_velocity", "sae_arp876"}, keyword-only
        Stone's flight-effect form (see :mod:`enoise.noise.stone_jet_mixing`): the
        relative-velocity form of the public Stone copy (default), or ARP876's
        ((Vj - V0)/Vj)^m(theta) / (1 - M cos theta) with Zorumski Table VII.

    Both methods use the jet total temperature; ``jet_T_static`` is only checked
    (0 < T_static <= T_total) and kept in the signature of the interface contract.

    Returns
    -------
    ndarray (n_theta, n_f)
        Mean-square sound pressure per band [Pa^2] at r = 1 m; all zeros for a silent
        source, Vj <= Va (:func:`is_silent`, module docstring).

    Raises
    ------
    ModelRangeError
        Outside a hard validity limit (see module docstring).
    """
    f, theta, v = _check_inputs(f, theta, jet_velocity, jet_T_total, jet_T_static, jet_density,
                                jet_area, flight_mach, T_amb, p_amb)
    if method not in METHODS:
        raise ModelRangeError(f"jet source: method = {method!r}; allowed: {METHODS}")
    c_amb = float(speed_of_sound(v["T_amb"]))
    rho_amb = float(air_density(v["T_amb"], v["p_amb"]))
    if not v["jet_velocity"] > v["flight_mach"] * c_amb:
        return np.zeros((theta.size, f.size))
    if method == "stone":
        return stone_jet_mixing.stone_mean_square_pressure(
            f, theta, v["jet_velocity"], v["jet_T_total"], v["jet_density"], v["jet_area"],
            v["flight_mach"], v["T_amb"], rho_amb, c_amb, components=tuple(stone_components),
            flight_effect=stone_flight_effect)
    if method == "sae_arp876":
        from . import sae_arp876
        return sae_arp876.sae_arp876_mean_square_pressure(
            f, theta, v["jet_velocity"], v["jet_T_total"], v["jet_density"], v["jet_area"],
            v["flight_mach"], v["T_amb"], rho_amb, c_amb)
    raise ModelRangeError(f"jet source: method = {method!r}; allowed: {METHODS}")


def jet_source_warnings(f, theta, jet_velocity, jet_T_total, jet_T_static, jet_density, jet_area,
                        flight_mach, T_amb, p_amb, method="stone", *,
                        stone_flight_effect="relative_velocity") -> list[str]:
    """Soft validity-limit messages for this jet state (empty list if none).

    Arguments as :func:`jet_mixing_spectrum` (f, theta, the jet and ambient state, method
    and stone_flight_effect). Raises ModelRangeError where that function would (hard
    limits), so a caller can check a state before stepping.
    """
    f, theta, v = _check_inputs(f, theta, jet_velocity, jet_T_total, jet_T_static, jet_density,
                                jet_area, flight_mach, T_amb, p_amb)
    c_amb = float(speed_of_sound(v["T_amb"]))
    if method not in METHODS:
        raise ModelRangeError(f"jet source: method = {method!r}; allowed: {METHODS}")
    if not v["jet_velocity"] > v["flight_mach"] * c_amb:
        return [SILENT_SOURCE_MESSAGE]
    out: list[str] = []
    vr = v["jet_velocity"] / c_amb
    lo, hi = SOFT_VELOCITY_RATIO
    if not lo <= vr <= hi:
        out.append(f"jet source: Vj/c_amb = {vr:.3f} outside [{lo:.3f}, {hi:.3f}], the SAE ARP876 data "
                   f"range (Zorumski 1982 Tables III-IV)")
    tr = v["jet_T_total"] / v["T_amb"]
    lo, hi = SOFT_TEMPERATURE_RATIO
    if not lo <= tr <= hi:
        out.append(f"jet source: Tt_j/T_amb = {tr:.3f} outside [{lo}, {hi}], the SAE ARP876 spectral "
                   f"table range (Zorumski 1982 Table VI)")
    if v["flight_mach"] > SOFT_FLIGHT_MACH:
        out.append(f"jet source: flight_mach = {v['flight_mach']:.3f} above {SOFT_FLIGHT_MACH}: flight "
                   f"effect extrapolated beyond take-off/approach speeds")
    if method == "stone":
        out += stone_jet_mixing.stone_warnings(f, theta, v["jet_velocity"], v["jet_T_total"],
                                               v["jet_area"], v["flight_mach"], v["T_amb"], c_amb,
                                               stone_flight_effect)
    elif method == "sae_arp876":
        from . import sae_arp876
        out += sae_arp876.sae_arp876_warnings(f, theta, v["jet_velocity"], v["jet_T_total"],
                                              v["jet_area"], v["flight_mach"], v["T_amb"], c_amb)
    else:
        raise ModelRangeError(f"jet source: method = {method!r}; allowed: {METHODS}")
    return out
