"""Noise kernel: the level at every receiver for one emission step.

For one emission time, a point source at height ``hs`` with a tabulated directivity
spectrum, straight rays to receivers at height ``hr`` over a flat, locally reacting
ground in a uniform still atmosphere.  Per receiver ``k`` and 1/3-octave band ``b``
the mean-square pressure is

    p2[k, b] = S_b(theta_k) / r1_k^2 * 10^(-alpha_b r1_k / 10) * G_b(r1_k, r2_k, cos_k) ,

with ``S_b(theta)`` [Pa^2 m^2] the band mean-square pressure at 1 m (far-field law) at
the emission angle ``theta`` from the inlet axis, ``r1`` the direct and ``r2`` the
image-source path (:mod:`enoise.noise.geometry`), ``alpha_b`` the absorption coefficient
[dB/m] at the exact mid-band frequency (ISO 9613-1 eq. 3-5 or SAE ARP 866A), and
``G_b`` the band-averaged spherical-wave ground-effect factor
``|1 + Q (r1/r2) exp(i k (r2 - r1))|^2`` (mean-square ratio to free field, Chien &
Soroka 1975 / Attenborough, implemented in :mod:`enoise.noise.ground_reflection`).
The A-weighted level is ``LA = 10 lg( sum_b p2[k, b] 10^(A_b/10) / p_ref^2 )`` with
``A_b`` from IEC 61672-1 (Annex E, eq. E.6) and ``p_ref = 20 uPa``.  Absorption of
the reflected ray is taken equal to that of the direct ray.  The neglected difference in
the reflected wave's level is ``alpha (r2 - r1)`` with ``r2 - r1 = 4 hs hr / (r1 + r2)``:
at most ``2 hr alpha`` directly under the source (0.48 dB for hr = 1.2 m and
alpha = 0.2 dB/m, the 10 kHz band), and below 0.01 dB wherever
``alpha (r2 - r1) < 0.01 dB``, e.g. for hs = 300 m at distances beyond 14 km at 10 kHz,
beyond about 1 km below 1 kHz (alpha < 0.005 dB/m).

Two implementations of the same model:

- :func:`exact_levels` evaluates every receiver and band directly with the source
  function and :func:`ground_effect_factor` (the reference; about 0.2-0.4 million
  receiver-band evaluations per second with 8 slices per band, benchmarks/bench_noise.py);
- :func:`grid_levels` is the hot path.  Everything that depends only on the source
  height, the horizontal distance ``d`` and the band -- spreading, absorption, ground
  effect and A-weighting -- is tabulated once per emission step on nodes uniform in
  ``u = asinh(d / a)`` (linear near the source, logarithmic far away) as a level in dB
  (:func:`tabulate_propagation`); the source spectrum is tabulated on a uniform grid of
  emission angle (:func:`tabulate_spectrum`).  Each receiver then needs two linear
  interpolations in dB (one row gather each, the same weight for all bands) and one
  ``exp`` per band, in float32, in cache-sized blocks of receivers.  The tabulation is
  exact at the nodes; the interpolation error is bounded by the tests
  (tests/physics/noise/test_kernel.py: <= 0.2 dB on LA against :func:`exact_levels`).

Near field.  The source spectra are far-field laws (Stone; SAE ARP876) extrapolated to
1 m; they mean nothing close to the jet.  Every function here that evaluates levels at
receivers (tabulate_propagation, grid_levels, exact_levels) takes a
``far_field_distance`` R [m] (default :data:`R_MIN` = 1 m; the NoiseModel default is
30 m, see :class:`enoise.noise.model.NoiseParameters`): a receiver whose direct distance
r1 is below R is evaluated as the receiver at direct distance R with the same source
and receiver heights and the same emission angle (horizontal distance
``sqrt(R^2 - (hs - hr)^2)``: spreading, absorption and ground effect all at r1 = R), and
is flagged in ``Levels.near_field``.  The reception time and the Doppler factor use the
true distance.  Levels are never NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ModelRangeError

#: Reference sound pressure [Pa] (IEC 61672-1).
P_REF = 2.0e-5
#: Smallest admissible far-field distance [m] (far-field spectra are referred to 1 m); the
#: default ``far_field_distance`` of the kernel functions.
R_MIN = 1.0
#: Floor of tabulated levels [dB re 20 uPa]; a band with zero power is held at this level so
#: that every level stays finite (10^(-10) of p_ref^2, far below any audible level).
LEVEL_FLOOR_DB = -100.0
_LN10_10 = np.log(10.0) / 10.0

#: Source spectrum function: emission angles theta [rad], shape (n,) ->
#: band mean-square pressure at 1 m [Pa^2], shape (n, n_bands).
SpectrumFunction = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Propagation:
    """Per-band propagation data of a uniform atmosphere over a flat ground.

    Parameters
    ----------
    f : ndarray, shape (n_bands,)
        Exact 1/3-octave mid-band frequencies [Hz].
    alpha : ndarray, shape (n_bands,)
        Atmospheric absorption coefficient [dB/m] (zeros: no absorption).
    impedance : callable, ndarray of complex (n_bands,), or None
        Normalised ground impedance Z / (rho0 c0): a function Z(f) evaluated at every
        sub-frequency of the band average (exact, e.g. Delany-Bazley), or values at
        ``f`` used for the whole band; ``inf`` = hard ground; None = no ground (free field).
    sound_speed : float
        c [m/s].
    weighting : ndarray, shape (n_bands,)
        Frequency weighting [dB] added to each band for the grid level (A-weighting).
    n_sub : int
        Sub-frequencies per band of the band-averaged ground effect.
    """

    f: np.ndarray
    alpha: np.ndarray
    impedance: np.ndarray | None
    sound_speed: float
    weighting: np.ndarray
    n_sub: int = 8

    def __post_init__(self):
        n = np.shape(self.f)[0]
        for name in ("alpha", "weighting"):
            if np.shape(getattr(self, name)) != (n,):
                raise ModelRangeError(f"Propagation.{name} must have shape ({n},)")
        if (self.impedance is not None and not callable(self.impedance)
                and np.shape(self.impedance) != (n,)):
            raise ModelRangeError(f"Propagation.impedance must be callable or have shape ({n},)")
        if not (np.all(np.isfinite(self.f)) and np.all(np.isfinite(self.alpha))
                and np.all(np.isfinite(self.weighting)) and np.isfinite(self.sound_speed)):
            raise ModelRangeError("Propagation: non-finite band data or sound speed")
        if (self.impedance is not None and not callable(self.impedance)
                and np.any(np.isnan(np.asarray(self.impedance, dtype=complex)))):
            raise ModelRangeError("Propagation: NaN ground impedance")
        if self.sound_speed <= 0.0:
            raise ModelRangeError(f"sound_speed = {self.sound_speed} m/s must be > 0")
        if np.any(self.alpha < 0.0):
            raise ModelRangeError("Propagation: negative absorption coefficient")

    @property
    def ground(self) -> bool:
        """True when the ground reflection is modelled."""
        return self.impedance is not None

    def ground_effect(self):
        """The band-averaged ground effect of these bands, ground and sound speed
        (:class:`enoise.noise.ground_reflection.BandGroundEffect`), made once per instance;
        None without ground."""
        if not self.ground:
            return None
        known = self.__dict__.get("_ground_effect")
        if known is None:
            from .ground_reflection import BandGroundEffect

            known = BandGroundEffect(self.f, self.impedance, self.sound_speed, n_sub=self.n_sub)
            object.__setattr__(self, "_ground_effect", known)   # frozen: the cache only
        return known


def ground_factor(prop: Propagation, r1, r2, cos_incidence, parallel: bool = True) -> np.ndarray:
    """Band-averaged ground-effect factor ``G`` [-] per (point, band); ones without ground.

    Parameters
    ----------
    prop : Propagation
    r1, r2, cos_incidence : ndarray, shape (n,)
        Direct and reflected path [m], cosine of the incidence angle from the normal.
    parallel : bool
        As in :func:`enoise.noise.compiled.ground_effect_points`.

    Returns
    -------
    ndarray, shape (n, n_bands)
        :func:`enoise.noise.ground_reflection.ground_effect_factor` evaluated exactly (its
        compiled form :func:`~enoise.noise.ground_reflection.ground_effect_factor_points`).
    """
    r1 = np.asarray(r1, dtype=float)
    n_bands = np.shape(prop.f)[0]
    if not prop.ground:
        return np.ones((r1.shape[0], n_bands))
    return prop.ground_effect().factor(r1, r2, cos_incidence, parallel)


def check_far_field_distance(far_field_distance) -> float:
    """``far_field_distance`` as a float, checked finite and >= R_MIN [m]."""
    r = float(far_field_distance)
    if not (np.isfinite(r) and r >= R_MIN):
        raise ModelRangeError(f"far_field_distance = {far_field_distance} m must be finite and "
                              f">= {R_MIN} m")
    return r


def far_field_horizontal_distance(source_height: float, receiver_height: float,
                                  horizontal_distance, far_field_distance: float) -> np.ndarray:
    """Horizontal distance [m] at which a receiver is evaluated (near-field clamp).

    Receivers with direct distance ``r1 = sqrt(d^2 + (hs - hr)^2)`` below
    ``far_field_distance`` R move out to ``d = sqrt(R^2 - (hs - hr)^2)`` (r1 = R, same
    heights); the others keep ``d``.
    """
    d = np.asarray(horizontal_distance, dtype=float)
    dh2 = (float(source_height) - float(receiver_height)) ** 2
    r2 = far_field_distance * far_field_distance
    return np.where(d * d + dh2 < r2, np.sqrt(max(r2 - dh2, 0.0)), d)


def _level_db(p2_over_pref2):
    """10 lg(x), floored at LEVEL_FLOOR_DB (never -inf or NaN)."""
    x = np.asarray(p2_over_pref2, dtype=float)
    if np.any(~np.isfinite(x)) or np.any(x < 0.0):
        raise ModelRangeError("non-finite or negative mean-square pressure in the noise kernel")
    return 10.0 * np.log10(np.maximum(x, 10.0 ** (LEVEL_FLOOR_DB / 10.0)))


def _source_p2(spectrum: SpectrumFunction, theta: np.ndarray, n_bands: int) -> np.ndarray:
    p2 = np.asarray(spectrum(theta), dtype=float)
    if p2.shape != (theta.shape[0], n_bands):
        raise ModelRangeError(
            f"source spectrum has shape {p2.shape}, expected ({theta.shape[0]}, {n_bands})")
    if not np.all(np.isfinite(p2)) or np.any(p2 < 0.0):
        raise ModelRangeError("source spectrum is non-finite or negative")
    return p2


# ----------------------------------------------------------------------------------------
# exact reference model
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Levels:
    """Levels at a set of receivers for one emission step.

    Attributes
    ----------
    band_p2 : ndarray (n, n_bands) or None
        Unweighted band mean-square pressure [Pa^2] (exact model only).
    LA : ndarray (n,)
        A-weighted (``Propagation.weighting``) level [dB re 20 uPa].
    r1 : ndarray (n,)
        Direct distance [m] (for the reception time t + r1/c).
    doppler : ndarray (n,)
        Reception-time compression ``dt_r/dt_e = 1 - M cos theta_v`` [-].
    near_field : ndarray of bool (n,) or None
        True where the true direct distance is below the far-field distance (the level
        is that at the far-field distance, see the module docstring).
    """

    band_p2: np.ndarray | None
    LA: np.ndarray
    r1: np.ndarray
    doppler: np.ndarray
    near_field: np.ndarray | None = None


def exact_levels(receiver_x, receiver_y, receiver_height: float, source_position, inlet_axis,
                 velocity, spectrum: SpectrumFunction, prop: Propagation,
                 far_field_distance: float = R_MIN) -> Levels:
    """Direct evaluation of the model of this module at every receiver (the reference).

    Parameters
    ----------
    receiver_x, receiver_y : ndarray, shape (n,)
        Receiver coordinates [m].
    receiver_height : float
        hr [m].
    source_position : array_like (3,)
        (x, y, h) [m], h >= 0.
    inlet_axis : array_like (3,)
        Unit inlet-axis vector (geometry.body_x_axis).
    velocity : array_like (3,)
        Earth-frame source velocity [m/s] (Doppler compression of reception time).
    spectrum : SpectrumFunction
        theta [rad] (n,) -> band mean-square pressure at 1 m [Pa^2], (n, n_bands).
    prop : Propagation
    far_field_distance : float
        R [m] >= R_MIN: receivers closer than R are evaluated at R and flagged
        (module docstring).

    Returns
    -------
    Levels
        With ``band_p2`` and ``near_field`` filled.
    """
    paths = exact_paths(receiver_x, receiver_y, receiver_height, source_position, inlet_axis,
                        velocity, prop, far_field_distance)
    n_bands = np.shape(prop.f)[0]
    p2 = _source_p2(spectrum, paths.theta, n_bands) * paths.factor
    weighted = p2 * 10.0 ** (np.asarray(prop.weighting)[None, :] / 10.0)
    LA = _level_db(weighted.sum(axis=1) / P_REF**2)
    return Levels(band_p2=p2, LA=LA, r1=paths.r1, doppler=paths.doppler,
                  near_field=paths.near_field)


@dataclass(frozen=True)
class ExactPaths:
    """Source-independent part of the exact model at a set of receivers (one emission step).

    Attributes
    ----------
    theta : ndarray (n,)
        Emission angle from the inlet axis [rad].
    factor : ndarray (n, n_bands)
        ``10^(-alpha r1/10) G / r1^2`` [1/m^2]: band mean-square pressure at the receiver per
        unit band mean-square pressure at 1 m (spreading, absorption, ground; unweighted).
    r1 : ndarray (n,)
        True direct distance [m] (>= R_MIN; reception time).
    doppler : ndarray (n,)
        ``dt_r/dt_e`` [-].
    near_field : ndarray of bool (n,)
        Receivers closer than the far-field distance (evaluated at it).
    """

    theta: np.ndarray
    factor: np.ndarray
    r1: np.ndarray
    doppler: np.ndarray
    near_field: np.ndarray


def exact_paths(receiver_x, receiver_y, receiver_height: float, source_position, inlet_axis,
                velocity, prop: Propagation, far_field_distance: float = R_MIN) -> ExactPaths:
    """Emission angles and the exact propagation factor of :func:`exact_levels` (arguments as
    there), for several sources sharing one propagation."""
    from .geometry import doppler_compression, emission_angle, path_geometry

    rx = np.asarray(receiver_x, dtype=float)
    ry = np.asarray(receiver_y, dtype=float)
    hr = float(receiver_height)
    sx, sy, hs = (float(v) for v in source_position)
    theta, r_direct = emission_angle((sx, sy, hs), inlet_axis, rx, ry, np.full_like(rx, hr))
    r_far = check_far_field_distance(far_field_distance)
    d = np.hypot(rx - sx, ry - sy)
    near = np.hypot(d, hs - hr) < r_far
    r1, r2, cos_inc = path_geometry(hs, hr, far_field_horizontal_distance(hs, hr, d, r_far))
    r1 = np.maximum(r1, R_MIN)
    factor = 10.0 ** (-np.asarray(prop.alpha)[None, :] * r1[:, None] / 10.0) / (r1 * r1)[:, None]
    factor = factor * ground_factor(prop, r1, r2, cos_inc)
    doppler = doppler_compression((sx, sy, hs), velocity, prop.sound_speed, rx, ry,
                                  np.full_like(rx, hr))
    return ExactPaths(theta=theta, factor=factor, r1=np.maximum(r_direct, R_MIN),
                      doppler=doppler, near_field=near)


# ----------------------------------------------------------------------------------------
# tabulated fast kernel
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SpectrumTable:
    """Source level on a uniform emission-angle grid.

    Attributes
    ----------
    theta0, dtheta : float
        First node and spacing [rad].
    level : ndarray float32, shape (n_theta, n_bands)
        10 lg(S_b(theta) / p_ref^2) [dB re 20 uPa at 1 m].
    slope : ndarray float32, shape (n_theta, n_bands)
        level[i+1] - level[i] (last row zero).
    """

    theta0: float
    dtheta: float
    level: np.ndarray
    slope: np.ndarray


def tabulate_spectrum(spectrum: SpectrumFunction, n_bands: int, n_theta: int = 361,
                      theta_min: float = 0.0, theta_max: float = np.pi) -> SpectrumTable:
    """Tabulate a source spectrum over emission angle (uniform nodes, level in dB).

    Parameters
    ----------
    spectrum : SpectrumFunction
    n_bands : int
    n_theta : int
        Nodes (361: 0.5 degree over 0..180 deg).
    theta_min, theta_max : float
        Range [rad]; receivers outside it take the end value (use 0..pi unless the
        source function is undefined at the axis).
    """
    if n_theta < 2 or not (0.0 <= theta_min < theta_max <= np.pi):
        raise ModelRangeError(f"tabulate_spectrum: bad theta grid ({n_theta}, {theta_min}, {theta_max})")
    theta = np.linspace(theta_min, theta_max, n_theta)
    level = _level_db(_source_p2(spectrum, theta, n_bands) / P_REF**2).astype(np.float32)
    slope = np.zeros_like(level)
    slope[:-1] = level[1:] - level[:-1]
    return SpectrumTable(theta0=float(theta_min), dtheta=float(theta[1] - theta[0]),
                         level=level, slope=slope)


@dataclass(frozen=True)
class PropagationTable:
    """Propagation level vs horizontal distance for one source height, per band.

    Nodes ``d_i = a sinh(i du)``, i = 0..n-1.  ``level`` [dB] is
    ``-10 lg r1^2 - alpha r1 + 10 lg G + weighting``.
    """

    scale: float
    du: float
    level: np.ndarray
    slope: np.ndarray
    weighting: np.ndarray | None = None


def tabulate_propagation(source_height: float, receiver_height: float, d_max: float,
                         prop: Propagation, n_nodes: int = 256,
                         scale: float | None = None, far_field_distance: float = R_MIN,
                         parallel: bool = True) -> PropagationTable:
    """Tabulate spreading, absorption, ground effect and weighting against distance.

    Parameters
    ----------
    source_height, receiver_height : float
        hs, hr [m] (>= 0).
    d_max : float
        Largest horizontal distance needed [m].
    prop : Propagation
    n_nodes : int
        Table nodes, uniform in ``asinh(d / scale)``.
    scale : float, optional
        ``a`` [m]; default ``max(hs + hr, 5 m) / 2``.
    far_field_distance : float
        R [m] >= R_MIN: nodes whose direct distance is below R hold the level at
        direct distance R (module docstring).
    parallel : bool
        The ground effect on numba's threads (:func:`ground_factor`).
    """
    from .geometry import path_geometry

    if n_nodes < 2:
        raise ModelRangeError("tabulate_propagation: need at least 2 nodes")
    if not np.isfinite(d_max) or d_max < 0.0:
        raise ModelRangeError(f"tabulate_propagation: d_max = {d_max} m")
    a = float(scale) if scale is not None else max(source_height + receiver_height, 5.0) / 2.0
    u_max = float(np.arcsinh(max(d_max, 1.0) / a)) * (1.0 + 1e-4)  # float32 margin
    du = u_max / (n_nodes - 1)
    d = a * np.sinh(du * np.arange(n_nodes))
    d = far_field_horizontal_distance(source_height, receiver_height, d,
                                      check_far_field_distance(far_field_distance))
    r1, r2, cos_inc = path_geometry(source_height, receiver_height, d)
    r1 = np.maximum(r1, R_MIN)
    g = ground_factor(prop, r1, r2, cos_inc, parallel)
    level = (-20.0 * np.log10(r1)[:, None] - np.asarray(prop.alpha)[None, :] * r1[:, None]
             + _level_db(g) + np.asarray(prop.weighting)[None, :]).astype(np.float32)
    slope = np.zeros_like(level)
    slope[:-1] = level[1:] - level[:-1]
    return PropagationTable(scale=a, du=du, level=level, slope=slope,
                            weighting=np.asarray(prop.weighting, dtype=np.float32))


def grid_levels(receiver_x: np.ndarray, receiver_y: np.ndarray, receiver_height: float,
                source_position, inlet_axis, velocity, sound_speed: float,
                spectrum_table: SpectrumTable, propagation_table: PropagationTable,
                block: int = 2048, bands: bool = False,
                far_field_distance: float = R_MIN) -> Levels:
    """Fast tabulated kernel: A-weighted level at every receiver (no per-receiver Python).

    Parameters
    ----------
    receiver_x, receiver_y : ndarray float32, shape (n,)
        Receiver coordinates [m] (cast to float32 if needed).
    receiver_height : float
        hr [m], the height the propagation table was built for.
    source_position, inlet_axis, velocity : array_like (3,)
        As in :func:`exact_levels`.
    sound_speed : float
        c [m/s].
    spectrum_table, propagation_table : SpectrumTable, PropagationTable
        From :func:`tabulate_spectrum` and :func:`tabulate_propagation` (same bands, the
        table covering every receiver's horizontal distance).
    block : int
        Receivers per block (2048 keeps the (block, n_bands) work arrays in L2 cache).
    bands : bool
        Also return the unweighted band mean-square pressure (n, n_bands) [Pa^2]
        (the table's weighting removed again); costs one more pass and n x n_bands memory.
    far_field_distance : float
        R [m]: receivers with direct distance below R are flagged in ``near_field``; their
        level is the table's, so build the table with the same R
        (:func:`tabulate_propagation`).

    Returns
    -------
    Levels
        ``LA``, ``r1``, ``doppler`` float32 arrays of shape (n,); ``near_field`` bool (n,);
        ``band_p2`` float32 (n, n_bands) if ``bands`` else None.
    """
    f32 = np.float32
    rx = np.asarray(receiver_x, dtype=f32)
    ry = np.asarray(receiver_y, dtype=f32)
    n = rx.shape[0]
    n_bands = spectrum_table.level.shape[1]
    if propagation_table.level.shape[1] != n_bands:
        raise ModelRangeError("spectrum and propagation tables have different band counts")
    sx, sy, hs = (float(v) for v in source_position)
    ax, ay, ah = (f32(v) for v in inlet_axis)
    vx, vy, vh = (f32(float(v) / sound_speed) for v in velocity)
    dh = f32(float(receiver_height) - hs)
    n_theta = spectrum_table.level.shape[0]
    n_nodes = propagation_table.level.shape[0]
    inv_dtheta = f32(1.0 / spectrum_table.dtheta)
    theta0 = f32(spectrum_table.theta0)
    inv_a = f32(1.0 / propagation_table.scale)
    inv_du = f32(1.0 / propagation_table.du)
    ones = np.ones(n_bands, dtype=f32)
    LA = np.empty(n, dtype=f32)
    r1_out = np.empty(n, dtype=f32)
    doppler = np.empty(n, dtype=f32)
    near = np.empty(n, dtype=bool)
    r_far = f32(check_far_field_distance(far_field_distance))
    band_p2 = np.empty((n, n_bands), dtype=f32) if bands else None
    if bands:
        unweight = (np.zeros(n_bands, dtype=f32) if propagation_table.weighting is None
                    else -propagation_table.weighting.astype(f32))
        unweight = (unweight + f32(20.0 * np.log10(P_REF))) * f32(_LN10_10)
    work = np.empty((block, n_bands), dtype=f32)
    tmp = np.empty((block, n_bands), dtype=f32)
    s_level, s_slope = spectrum_table.level, spectrum_table.slope
    p_level, p_slope = propagation_table.level, propagation_table.slope
    u_last = f32(n_nodes - 1)
    for start in range(0, n, block):
        stop = min(start + block, n)
        m = stop - start
        dx = rx[start:stop] - f32(sx)
        dy = ry[start:stop] - f32(sy)
        d2 = dx * dx + dy * dy
        r1 = np.sqrt(d2 + dh * dh)
        np.less(r1, r_far, out=near[start:stop])
        np.maximum(r1, f32(R_MIN), out=r1)
        inv_r = f32(1.0) / r1
        proj = (ax * dx + ay * dy + ah * dh) * inv_r
        np.clip(proj, f32(-1.0), f32(1.0), out=proj)
        # emission-angle node and weight
        ft = (np.arccos(proj) - theta0) * inv_dtheta
        np.clip(ft, f32(0.0), f32(n_theta - 1), out=ft)
        it = ft.astype(np.intp)
        wt = ft - it
        # distance node and weight
        fu = np.arcsinh(np.sqrt(d2) * inv_a) * inv_du
        if float(fu.max(initial=0.0)) > float(u_last):
            raise ModelRangeError("grid_levels: a receiver lies beyond the propagation table")
        iu = fu.astype(np.intp)
        wu = fu - iu
        w = work[:m]
        t = tmp[:m]
        np.take(s_level, it, axis=0, out=w)
        np.take(s_slope, it, axis=0, out=t)
        t *= wt[:, None]
        w += t
        np.take(p_level, iu, axis=0, out=t)
        w += t
        np.take(p_slope, iu, axis=0, out=t)
        t *= wu[:, None]
        w += t
        w *= f32(_LN10_10)
        if bands:
            np.exp(w + unweight, out=band_p2[start:stop])
        np.exp(w, out=w)
        e = w @ ones
        np.maximum(e, f32(10.0 ** (LEVEL_FLOOR_DB / 10.0)), out=e)
        LA[start:stop] = f32(10.0) * np.log10(e)
        r1_out[start:stop] = r1
        doppler[start:stop] = f32(1.0) - (vx * dx + vy * dy + vh * dh) * inv_r
    if n and (not np.all(np.isfinite(LA)) or float(doppler.min()) <= 0.0):
        raise ModelRangeError(
            "grid_levels: non-finite level or a source approaching a receiver at or above "
            "the speed of sound")
    return Levels(band_p2=band_p2, LA=LA, r1=r1_out, doppler=doppler, near_field=near)


# ----------------------------------------------------------------------------------------
# several sources on one propagation
# ----------------------------------------------------------------------------------------
#
# Each source is given by one or more terms.  A source whose spectrum depends on the azimuth
# phi about the flight axis as a quadratic in cos(phi) (Fink's airframe noise) is given by its
# spectra at cos(phi) = -1, 0, 1 and combined per receiver with the quadratic Lagrange weights
# c (c - 1)/2, 1 - c^2, c (c + 1)/2 of c = cos(phi) (exact for such spectra); the other
# sources have one azimuth-independent term.  For every term t the band sum of source times
# propagation is tabulated on the (theta, distance) nodes of the source and propagation tables,
#
#     M_t[i, j] = sum_b S_t,b(theta_i) 10^(L_b(d_j)/10) r1(d_j)^2 / p_ref^2    (a matrix product)
#
# (the spherical spreading divided out and applied per receiver exactly), and interpolated
# bilinearly in dB per receiver: four gathers and one exp per receiver and term, whatever the
# number of bands, where grid_levels needs one exp and four gathers per receiver and band.  The
# per-source A-weighted energies thus come beside the total at no cost per band.

#: Azimuth nodes cos(phi) of azimuth-dependent terms (phi = 180, 90, 0 deg).
AZIMUTH_NODES = (-1.0, 0.0, 1.0)


@dataclass(frozen=True)
class SourceTerms:
    """Source spectra of several sources as terms on uniform emission-angle nodes.

    Attributes
    ----------
    theta0, dtheta : float
        First node and spacing [rad].
    power : ndarray float64, shape (n_terms, n_theta, n_bands)
        Band mean-square pressure at 1 m of each term [Pa^2], >= 0.
    azimuth : tuple (n_terms,)
        cos(phi) node of each term (one of AZIMUTH_NODES), or None for a term that holds for
        every azimuth.
    source : tuple of int (n_terms,)
        Index of the source each term belongs to, 0..n_sources-1.
    n_sources : int
    smooth_power : ndarray float64 (n_terms, n_theta, n_bands) or None
        ``power`` without the parts whose band levels jump with emission angle (a tone
        changes band where its Doppler-shifted frequency crosses a band edge), for the
        directivity's curvature in adaptive receiver sampling
        (:class:`enoise.noise.sampling.StepSweep`); None: the same as ``power``.
    """

    theta0: float
    dtheta: float
    power: np.ndarray
    azimuth: tuple
    source: tuple
    n_sources: int
    smooth_power: np.ndarray | None = None

    def total_table(self) -> SpectrumTable:
        """An upper bound over azimuth of the summed sources as a dB :class:`SpectrumTable`
        (what a bound on future levels needs): for a source with terms a, b, c at
        cos(phi) = -1, 0, 1, max over phi <= b + |c - a|/2 + max((a + c)/2 - b, 0).
        Computed once per instance (the terms are immutable)."""
        known = self.__dict__.get("_total_table")
        if known is not None:
            return known
        bound = np.zeros(self.power.shape[1:])
        for s in range(self.n_sources):
            rows = [t for t in range(len(self.source)) if self.source[t] == s]
            plain = [t for t in rows if self.azimuth[t] is None]
            bound += self.power[plain].sum(axis=0)
            nodes = {self.azimuth[t]: self.power[t] for t in rows if self.azimuth[t] is not None}
            if nodes:
                a, b, c = (nodes[k] for k in AZIMUTH_NODES)
                bound += b + 0.5 * np.abs(c - a) + np.maximum(0.5 * (a + c) - b, 0.0)
        level = _level_db(bound / P_REF**2).astype(np.float32)
        slope = np.zeros_like(level)
        slope[:-1] = level[1:] - level[:-1]
        table = SpectrumTable(theta0=self.theta0, dtheta=self.dtheta, level=level, slope=slope)
        object.__setattr__(self, "_total_table", table)   # frozen: the cache only
        return table


def _check_terms(terms, n_sources: int):
    terms = list(terms)
    if not terms or n_sources < 1:
        raise ModelRangeError("several-source kernel: need at least one source and one term")
    for s, c, _ in terms:
        if not 0 <= int(s) < n_sources:
            raise ModelRangeError(f"source term of source {s}: source index outside "
                                  f"0..{n_sources - 1}")
        if c is not None and c not in AZIMUTH_NODES:
            raise ModelRangeError(f"source term of source {s}: azimuth node cos(phi) = {c!r} "
                                  f"not None or one of {AZIMUTH_NODES}")
    for s in range(n_sources):
        nodes = [c for t, c, _ in terms if t == s]
        if None in nodes and len(nodes) > 1 or (None not in nodes and nodes
                                                 and sorted(nodes) != sorted(AZIMUTH_NODES)):
            raise ModelRangeError(f"source {s}: either one azimuth-independent term or one term "
                                  f"at each cos(phi) node {AZIMUTH_NODES}")
    return terms


def tabulate_source_terms(terms, n_sources: int, n_bands: int, n_theta: int = 361) -> SourceTerms:
    """Tabulate source terms over emission angle 0..pi (uniform nodes, mean-square pressure).

    Parameters
    ----------
    terms : sequence of (source index, cos(phi) node or None, SpectrumFunction)
        Each source: one term with None, or three with the AZIMUTH_NODES.  A spectrum
        function with band levels that jump with emission angle may carry
        ``smooth_spectrum``, the same function without those parts
        (:attr:`SourceTerms.smooth_power`).
    n_sources, n_bands : int
    n_theta : int
        Nodes over 0..180 deg (361: 0.5 deg).
    """
    terms = _check_terms(terms, n_sources)
    if n_theta < 2:
        raise ModelRangeError(f"tabulate_source_terms: n_theta = {n_theta} < 2")
    theta = np.linspace(0.0, np.pi, n_theta)
    power = np.stack([_source_p2(fn, theta, n_bands) for _, _, fn in terms])
    smooth = [getattr(fn, "smooth_spectrum", None) for _, _, fn in terms]
    smooth_power = None
    if any(fn is not None for fn in smooth):
        smooth_power = np.stack([power[t] if fn is None else _source_p2(fn, theta, n_bands)
                                 for t, fn in enumerate(smooth)])
    return SourceTerms(theta0=0.0, dtheta=float(theta[1] - theta[0]), power=power,
                       azimuth=tuple(c for _, c, _ in terms),
                       source=tuple(int(s) for s, _, _ in terms), n_sources=int(n_sources),
                       smooth_power=smooth_power)


def stack_source_terms(parts) -> SourceTerms:
    """Several sources' tables as one: ``parts[k]`` (one source each, from
    :func:`tabulate_source_terms` on the same angle nodes) becomes source k."""
    smooth = None
    if any(p.smooth_power is not None for p in parts):
        smooth = np.concatenate([p.power if p.smooth_power is None else p.smooth_power
                                 for p in parts])
    return SourceTerms(theta0=parts[0].theta0, dtheta=parts[0].dtheta,
                       power=np.concatenate([p.power for p in parts]),
                       azimuth=tuple(c for p in parts for c in p.azimuth),
                       source=tuple(k for k, p in enumerate(parts) for _ in p.azimuth),
                       n_sources=len(parts), smooth_power=smooth)


@dataclass(frozen=True)
class SourceLevels:
    """Levels of several sources at a set of receivers for one emission step.

    Attributes
    ----------
    LA : ndarray (n,)
        A-weighted level of the sum of the sources [dB re 20 uPa].
    energy : ndarray (n_sources, n)
        A-weighted mean-square pressure of each source / p_ref^2 [-] (>= 0).
    r1, doppler, near_field : ndarray (n,)
        As in :class:`Levels`.
    band_p2 : ndarray (n_sources, n, n_bands) or None
        Unweighted band mean-square pressure of each source [Pa^2] (exact model only).
    """

    LA: np.ndarray
    energy: np.ndarray
    r1: np.ndarray
    doppler: np.ndarray
    near_field: np.ndarray
    band_p2: np.ndarray | None = None


def _term_to_source(source, n_sources):
    """(n_terms, n_sources) 0/1 matrix: term t belongs to source source[t]."""
    a = np.zeros((len(source), n_sources))
    a[np.arange(len(source)), list(source)] = 1.0
    return a


def azimuth_weights(cos_phi, node):
    """Quadratic Lagrange weight of the azimuth node ``node`` (cos phi = -1, 0 or 1) at
    ``cos_phi`` (ones for node None)."""
    c = np.asarray(cos_phi)
    if node is None:
        return np.ones_like(c)
    if node == 0.0:
        return 1.0 - c * c
    return 0.5 * c * (c + node)


def term_table(source_height: float, receiver_height: float, terms: SourceTerms,
               propagation_table: PropagationTable, far_field_distance: float):
    """Band sums of every active term x propagation on the (theta, distance) nodes, in ln
    units (module section "several sources"; float32 matrix product).

    Returns
    -------
    table : ndarray float32, shape (n_nodes * n_theta, n_active)
        Row ``j n_theta + i`` holds ``ln max(M_t[i, j], floor)`` of node (theta_i, d_j) for the
        active terms, ``M_t`` the band sum of the term's mean-square pressure at 1 m times
        10^(L_b(d_j)/10) r1(d_j)^2 / p_ref^2 [-] (spherical spreading divided out).
    active : list of int
        Indices of the terms with some power (a silent source, e.g. an ideally expanded
        jet's shock noise, adds nothing and is skipped); ``[0]`` when every term is silent.
    """
    f32 = np.float32
    n_terms, n_theta, n_bands = terms.power.shape
    if propagation_table.level.shape[1] != n_bands:
        raise ModelRangeError("source terms and propagation table have different band counts")
    n_nodes = propagation_table.level.shape[0]
    hs = float(source_height)
    d_nodes = far_field_horizontal_distance(
        hs, receiver_height, propagation_table.scale * np.sinh(propagation_table.du * np.arange(n_nodes)),
        float(far_field_distance))
    r_nodes = np.maximum(np.hypot(d_nodes, hs - receiver_height), R_MIN)
    prop_power = (np.exp(propagation_table.level.astype(float) * _LN10_10)
                  * (r_nodes**2 / P_REF**2)[:, None]).astype(f32)             # (n_nodes, nb)
    floor = f32(10.0 ** (LEVEL_FLOOR_DB / 10.0))
    active = [t for t in range(n_terms) if np.any(terms.power[t])] or [0]
    # one matrix product (n_nodes, nb) x (nb, n_theta * n_active): rows by distance node, then
    # emission angle (several times faster than a product per angle)
    power = np.ascontiguousarray(terms.power[active].transpose(2, 1, 0), dtype=f32)
    table = prop_power @ power.reshape(n_bands, n_theta * len(active))
    np.maximum(table, floor, out=table)
    np.log(table, out=table)
    return table.reshape(n_nodes * n_theta, len(active)), active


def grid_source_levels(receiver_x: np.ndarray, receiver_y: np.ndarray, receiver_height: float,
                       source_position, inlet_axis, down_axis, velocity, sound_speed: float,
                       terms: SourceTerms, propagation_table: PropagationTable,
                       block: int = 8192, far_field_distance: float = R_MIN) -> SourceLevels:
    """Tabulated kernel for several sources: per-source and total A-weighted level per receiver.

    Parameters
    ----------
    receiver_x, receiver_y, receiver_height, source_position, inlet_axis, velocity,
    sound_speed, propagation_table, far_field_distance :
        As in :func:`grid_levels`.
    down_axis : array_like (3,)
        Body z axis (:func:`enoise.noise.geometry.body_z_axis`): the azimuth of
        azimuth-dependent terms.
    terms : SourceTerms
        From :func:`tabulate_source_terms` (same bands as the propagation table).
    block : int
        Receivers per block.

    Returns
    -------
    SourceLevels
        ``LA``, ``r1``, ``doppler`` float32 (n,), ``energy`` float32 (n_sources, n).

    Notes
    -----
    The band sums of source term x propagation are interpolated in dB (module section
    "several sources"); the accuracy against :func:`exact_source_levels` is bounded by
    tests/physics/noise/test_kernel_sources.py, as that of :func:`grid_levels`.
    """
    f32 = np.float32
    rx = np.asarray(receiver_x, dtype=f32)
    ry = np.asarray(receiver_y, dtype=f32)
    n = rx.shape[0]
    n_terms, n_theta, _ = terms.power.shape
    n_nodes = propagation_table.level.shape[0]
    r_far = f32(check_far_field_distance(far_field_distance))
    hs = float(source_position[2])
    table, active = term_table(hs, receiver_height, terms,
                               propagation_table, float(r_far))
    floor = f32(10.0 ** (LEVEL_FLOOR_DB / 10.0))
    azimuth_terms = [(i, f32(terms.azimuth[t])) for i, t in enumerate(active)
                     if terms.azimuth[t] is not None]
    # active term -> source sums, and a last column for the total
    n_s = terms.n_sources
    to_source = np.concatenate([_term_to_source(terms.source, n_s), np.ones((n_terms, 1))],
                               axis=1)[active].astype(f32)
    if not np.any(terms.power[active[0]]):
        to_source[:] = 0.0                # every term silent
    sx, sy = float(source_position[0]), float(source_position[1])
    ax, ay, ah = (f32(v) for v in inlet_axis)
    zx, zy, zh = (f32(v) for v in down_axis)
    vx, vy, vh = (f32(float(v) / sound_speed) for v in velocity)
    dh = f32(float(receiver_height) - hs)
    inv_dtheta = f32(1.0 / terms.dtheta)
    theta0 = f32(terms.theta0)
    inv_a = f32(1.0 / propagation_table.scale)
    inv_du = f32(1.0 / propagation_table.du)
    LA = np.empty(n, dtype=f32)
    r1_out = np.empty(n, dtype=f32)
    doppler = np.empty(n, dtype=f32)
    near = np.empty(n, dtype=bool)
    energy = np.empty((terms.n_sources, n), dtype=f32)
    u_last = f32(n_nodes - 1)
    for start in range(0, n, block):
        stop = min(start + block, n)
        dx = rx[start:stop] - f32(sx)
        dy = ry[start:stop] - f32(sy)
        d2 = dx * dx + dy * dy
        r1 = np.sqrt(d2 + dh * dh)
        np.less(r1, r_far, out=near[start:stop])
        np.maximum(r1, f32(R_MIN), out=r1)
        inv_r = f32(1.0) / r1
        proj = (ax * dx + ay * dy + ah * dh) * inv_r
        np.clip(proj, f32(-1.0), f32(1.0), out=proj)
        ft = (np.arccos(proj) - theta0) * inv_dtheta
        np.clip(ft, f32(0.0), f32(n_theta - 1), out=ft)
        it = np.minimum(ft.astype(np.intp), n_theta - 2)
        wt = ft - it
        fu = np.arcsinh(np.sqrt(d2) * inv_a) * inv_du
        if float(fu.max(initial=0.0)) > float(u_last):
            raise ModelRangeError("grid_source_levels: a receiver lies beyond the propagation table")
        iu = np.minimum(fu.astype(np.intp), n_nodes - 2)
        wu = fu - iu
        i00 = iu * n_theta + it        # node (theta_i, d_j): row j n_theta + i (term_table)
        i10 = i00 + 1
        w1 = wu[:, None]
        w0 = f32(1.0) - w1
        e = np.take(table, i00, axis=0) * w0
        e += np.take(table, i00 + n_theta, axis=0) * w1
        e *= (f32(1.0) - wt)[:, None]
        e1 = np.take(table, i10, axis=0) * w0
        e1 += np.take(table, i10 + n_theta, axis=0) * w1
        e1 *= wt[:, None]
        e += e1
        np.exp(e, out=e)                                          # (m, n_terms)
        e *= (f32(1.0) / np.maximum(r1, r_far) ** 2)[:, None]     # spherical spreading
        if azimuth_terms:
            down = (zx * dx + zy * dy + zh * dh) * inv_r
            sin_theta = np.sqrt(np.maximum(f32(1.0) - proj * proj, f32(0.0)))
            cos_phi = np.where(sin_theta > f32(1e-6),
                               np.clip(down / np.maximum(sin_theta, f32(1e-6)), f32(-1), f32(1)),
                               f32(1.0))
            for t, c in azimuth_terms:
                e[:, t] *= azimuth_weights(cos_phi, c)
        es = e @ to_source                                        # (m, n_sources + 1)
        np.maximum(es, f32(0.0), out=es)
        energy[:, start:stop] = es[:, :n_s].T
        LA[start:stop] = f32(10.0) * np.log10(np.maximum(es[:, n_s], floor))
        r1_out[start:stop] = r1
        doppler[start:stop] = f32(1.0) - (vx * dx + vy * dy + vh * dh) * inv_r
    if n and (not np.all(np.isfinite(LA)) or float(doppler.min()) <= 0.0):
        raise ModelRangeError(
            "grid_source_levels: non-finite level or a source approaching a receiver at or "
            "above the speed of sound")
    return SourceLevels(LA=LA, energy=energy, r1=r1_out, doppler=doppler, near_field=near)


# ----------------------------------------------------------------------------------------
# compiled several-source kernel (numba, enoise.noise.compiled)
# ----------------------------------------------------------------------------------------

#: Kernel implementations of a noise run: the compiled, fused one (enoise.noise.compiled) and
#: the numpy reference (grid_source_levels and the metric updates of enoise.noise.metrics).
KERNELS = ("compiled", "reference")


@dataclass(frozen=True)
class CompiledInputs:
    """Arguments of :func:`enoise.noise.compiled.source_step` shared by the receivers of one
    emission step (built by :func:`compiled_inputs`)."""

    geo: np.ndarray
    table: np.ndarray
    n_theta: int
    n_nodes: int
    term_source: np.ndarray
    term_node: np.ndarray
    silent: bool
    n_sources: int
    u_last: float

    def args(self) -> tuple:
        """The leading positional arguments after the receiver coordinates."""
        return (self.geo, self.table, self.n_theta, self.n_nodes, self.term_source,
                self.term_node, self.silent, self.n_sources)


def compiled_inputs(receiver_height: float, source_position, inlet_axis, down_axis, velocity,
                    sound_speed: float, terms: SourceTerms, propagation_table: PropagationTable,
                    far_field_distance: float = R_MIN, term=None) -> CompiledInputs:
    """Tables and geometry scalars of the compiled kernel (arguments as
    :func:`grid_source_levels`); the (theta, distance) table is :func:`term_table`'s, or
    ``term`` (its result for these tables, computed before)."""
    from .compiled import NO_AZIMUTH

    r_far = float(np.float32(check_far_field_distance(far_field_distance)))
    hs = float(source_position[2])
    table, active = term if term is not None else term_table(hs, receiver_height, terms,
                                                             propagation_table, r_far)
    n_nodes = propagation_table.level.shape[0]
    c = float(sound_speed)
    geo = np.array([float(source_position[0]), float(source_position[1]),
                    float(receiver_height) - hs, *(float(v) for v in inlet_axis),
                    *(float(v) for v in down_axis), *(float(v) / c for v in velocity), r_far,
                    float(terms.theta0), 1.0 / float(terms.dtheta),
                    1.0 / float(propagation_table.scale), 1.0 / float(propagation_table.du),
                    R_MIN], dtype=np.float64)
    node = np.array([NO_AZIMUTH if terms.azimuth[t] is None else float(terms.azimuth[t])
                     for t in active], dtype=np.float64)
    return CompiledInputs(geo=geo, table=np.ascontiguousarray(table, dtype=np.float32),
                          n_theta=int(terms.power.shape[1]), n_nodes=int(n_nodes),
                          term_source=np.array([terms.source[t] for t in active], dtype=np.int64),
                          term_node=node, silent=not bool(np.any(terms.power[active[0]])),
                          n_sources=int(terms.n_sources), u_last=float(n_nodes - 1))


def check_compiled_coverage(inputs: CompiledInputs, receiver_x, receiver_y) -> None:
    """Raise ModelRangeError (as :func:`grid_source_levels`) when a receiver lies beyond the
    propagation table or the source moves at or above the speed of sound (the compiled
    kernel clamps instead, so this is checked before any accumulator changes).
    ``receiver_x, receiver_y``: the receivers' coordinates [m], or only their (min, max)."""
    g = inputs.geo
    if float(np.sqrt(g[9] ** 2 + g[10] ** 2 + g[11] ** 2)) >= 1.0:
        raise ModelRangeError(
            "compiled kernel: a source at or above the speed of sound (Doppler factor <= 0)")
    x = np.asarray(receiver_x, dtype=float)
    y = np.asarray(receiver_y, dtype=float)
    if x.size:
        d = np.sqrt(max((x.min() - g[0]) ** 2, (x.max() - g[0]) ** 2)
                    + max((y.min() - g[1]) ** 2, (y.max() - g[1]) ** 2))
        if float(np.arcsinh(d * g[15]) * g[16]) > inputs.u_last:
            raise ModelRangeError("compiled kernel: a receiver lies beyond the propagation table")


def compiled_source_levels(receiver_x, receiver_y, receiver_height: float, source_position,
                           inlet_axis, down_axis, velocity, sound_speed: float,
                           terms: SourceTerms, propagation_table: PropagationTable,
                           far_field_distance: float = R_MIN) -> SourceLevels:
    """The compiled counterpart of :func:`grid_source_levels` (same arguments but ``block``;
    float64 results): :func:`enoise.noise.compiled.source_levels`."""
    from .compiled import source_levels

    inputs = compiled_inputs(receiver_height, source_position, inlet_axis, down_axis, velocity,
                             sound_speed, terms, propagation_table, far_field_distance)
    rx = np.ascontiguousarray(receiver_x, dtype=np.float32)
    ry = np.ascontiguousarray(receiver_y, dtype=np.float32)
    check_compiled_coverage(inputs, rx, ry)
    LA, energy, r1, doppler, near = source_levels(rx, ry, *inputs.args(),
                                                  10.0 ** (LEVEL_FLOOR_DB / 10.0))
    return SourceLevels(LA=LA, energy=energy, r1=r1, doppler=doppler, near_field=near)


def exact_source_levels(receiver_x, receiver_y, receiver_height: float, source_position,
                        inlet_axis, down_axis, velocity, terms, n_sources: int,
                        prop: Propagation, far_field_distance: float = R_MIN) -> SourceLevels:
    """Direct evaluation for several sources on one propagation (the reference of
    :func:`grid_source_levels`; arguments as :func:`exact_levels`, ``terms`` as
    :func:`tabulate_source_terms`, ``down_axis`` the body z axis).

    Returns
    -------
    SourceLevels
        With ``band_p2`` (n_sources, n, n_bands) [Pa^2] filled.
    """
    from .geometry import azimuth_cosine

    terms = _check_terms(terms, n_sources)
    paths = exact_paths(receiver_x, receiver_y, receiver_height, source_position, inlet_axis,
                        velocity, prop, far_field_distance)
    rx = np.asarray(receiver_x, dtype=float)
    n, n_bands = paths.factor.shape
    cos_phi = azimuth_cosine(source_position, inlet_axis, down_axis, rx,
                             np.asarray(receiver_y, dtype=float), np.full_like(rx, receiver_height))
    source_p2 = np.zeros((n_sources, n, n_bands))
    for s, c, fn in terms:
        source_p2[int(s)] += _source_p2(fn, paths.theta, n_bands) * azimuth_weights(cos_phi, c)[:, None]
    band_p2 = np.maximum(source_p2, 0.0) * paths.factor[None, :, :]
    a_weight = 10.0 ** (np.asarray(prop.weighting) / 10.0)
    energy = band_p2 @ a_weight / P_REF**2
    LA = _level_db(energy.sum(axis=0))
    return SourceLevels(LA=LA, energy=energy, r1=paths.r1, doppler=paths.doppler,
                        near_field=paths.near_field, band_p2=band_p2)


def table_source_levels(receiver_x, receiver_y, receiver_height: float, source_position,
                        inlet_axis, down_axis, velocity, terms: SourceTerms, prop: Propagation,
                        far_field_distance: float = R_MIN) -> SourceLevels:
    """:func:`exact_source_levels` with each term's spectrum taken from the source table
    ``terms`` (:func:`tabulate_source_terms`: mean-square pressure linear in emission angle
    between its nodes), compiled (:func:`enoise.noise.compiled.table_source_levels`) for a few
    receivers, e.g. the observers of adaptive receiver sampling.  Arguments and result as
    :func:`exact_source_levels`; raises ModelRangeError for a source approaching a receiver at
    or above the speed of sound or a non-finite or negative spectrum."""
    from .compiled import (LEVELS_BAD_SPECTRUM, LEVELS_SUPERSONIC, NO_AZIMUTH,
                           faddeeva_root_k)
    from .compiled import table_source_levels as compiled_levels

    rx = np.ascontiguousarray(receiver_x, dtype=float)
    ry = np.ascontiguousarray(receiver_y, dtype=float)
    n, n_bands, n_sources = rx.shape[0], np.shape(prop.f)[0], int(terms.n_sources)
    if terms.power.shape[2] != n_bands:
        raise ModelRangeError("source terms and propagation have different band counts")
    if prop.ground:
        ground = prop.ground_effect()
        k_sub, beta_sub = ground.k_sub, ground.beta_sub
        half_width, phase_average = ground.half_relative_slice_width, ground.phase_average
    else:
        k_sub, beta_sub = np.ones((1, n_bands)), np.zeros((1, n_bands), dtype=complex)
        half_width, phase_average = 0.0, False
    band_p2 = np.zeros((n_sources, n, n_bands))
    energy = np.zeros((n_sources, n))
    LA, r1, doppler = np.empty(n), np.empty(n), np.empty(n)
    near = np.zeros(n, dtype=bool)
    status = compiled_levels(
        rx, ry, float(receiver_height), np.asarray(source_position, dtype=float),
        np.asarray(inlet_axis, dtype=float), np.asarray(down_axis, dtype=float),
        np.asarray(velocity, dtype=float), float(prop.sound_speed),
        check_far_field_distance(far_field_distance),
        np.ascontiguousarray(terms.power, dtype=float), float(terms.theta0),
        float(terms.dtheta), np.asarray(terms.source, dtype=np.int64),
        np.array([NO_AZIMUTH if c is None else float(c) for c in terms.azimuth]),
        np.asarray(prop.alpha, dtype=float),
        10.0 ** (np.asarray(prop.weighting, dtype=float) / 10.0),
        bool(prop.ground), k_sub, beta_sub, faddeeva_root_k(k_sub), float(half_width),
        bool(phase_average), R_MIN, 10.0 ** (LEVEL_FLOOR_DB / 10.0), P_REF, band_p2, energy, LA,
        r1, doppler, near)
    if status == LEVELS_SUPERSONIC:
        raise ModelRangeError("source approaches a receiver at or above the speed of sound; "
                              "supersonic fly-over not modelled")
    if status == LEVELS_BAD_SPECTRUM:
        raise ModelRangeError("source spectrum is non-finite or negative")
    return SourceLevels(LA=LA, energy=energy, r1=r1, doppler=doppler, near_field=near,
                        band_p2=band_p2)
