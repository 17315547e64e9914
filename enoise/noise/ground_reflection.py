"""Reflection of a point-source field from a locally reacting impedance ground.

Time convention exp(-i omega t) (outgoing waves exp(i k r)), the same as
enoise.noise.delany_bazley: a passive ground has Im Z >= 0, Re(1/Z) > 0.
Z is the normalised surface impedance Z/(rho0 c0), beta = 1/Z the admittance.

Geometry: source at height h_s, receiver at h_r, horizontal distance d;
direct path r1 = sqrt(d^2 + (h_s - h_r)^2), image path r2 = sqrt(d^2 + (h_s + h_r)^2),
angle of incidence theta from the ground NORMAL, cos(theta) = (h_s + h_r) / r2
(grazing incidence is cos(theta) -> 0).

Equations (Chien & Soroka, J. Sound Vib. 43 (1975) 9-20; as summarised by
Attenborough, Li & Horoshenkov, *Predicting Outdoor Sound*, Taylor & Francis 2007,
ch. 2, "spherical wave reflection coefficient"; equation numbers of those texts were
not checked against the printed books, the formulas were):

- plane-wave reflection coefficient  R_p = (cos theta - beta) / (cos theta + beta)
- numerical distance                 w = sqrt(i k r2 / 2) (cos theta + beta)
                                       = (1 + i)/2 sqrt(k r2) (cos theta + beta)
- boundary-loss factor               F(w) = 1 + i sqrt(pi) w exp(-w^2) erfc(-i w)
                                          = 1 + i sqrt(pi) w W(w),
  W the Faddeeva function (scipy.special.wofz), W(z) = exp(-z^2) erfc(-i z)
- spherical-wave reflection coeff.   Q = R_p + (1 - R_p) F(w)
- total field relative to free field p / p_free = 1 + Q (r1/r2) exp(i k (r2 - r1)),
  its mean square |.|^2 is the ground-effect factor (4 = +6.02 dB over hard ground).

The formula for Q is the asymptotic (k r2 >> 1, |beta| << 1) evaluation of the exact
Sommerfeld / Weyl-van der Pol integral; the tests compare it with a direct numerical
integration of the exact reflected field (Laplace-transform image-source integral):
p_reflected = exp(i k r2)/r2 - 2 k beta int_0^inf exp(-k beta q) exp(i k R_q)/R_q dq,
R_q = sqrt(d^2 + (h_s + h_r + i q)^2), valid for Re beta > 0 (see
:func:`exact_reflected_field`), which in turn is checked against the Sommerfeld integral
over horizontal wavenumber (:func:`sommerfeld_reflected_field`).

Band averaging: |1 + Q (r1/r2) e^{ik(r2-r1)}|^2 is averaged over each third-octave
band split into n_sub slices of equal log width (enoise.noise.bands.sub_band_frequencies)
-- an incoherent band average (flat spectrum within the band) so that interference
dips are not single-tone artefacts. By default the interference phase is integrated
exactly over each slice (Q held at the slice centre), which removes the aliasing of a
point average when a band spans many fringes; see :func:`ground_effect_factor`.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy import integrate, special

from ..errors import ModelRangeError
from . import bands

SQRT_PI = float(np.sqrt(np.pi))
#: (1 + i)/2 = sqrt(i)/sqrt(2): w = (1+i)/2 sqrt(k r2) (cos theta + beta).
_HALF_ONE_PLUS_I = 0.5 + 0.5j
#: Default number of sub-frequencies per third-octave band.
N_SUB_DEFAULT = 8

ImpedanceLike = complex | np.ndarray | Callable[[np.ndarray], np.ndarray]


def ground_geometry(source_height, receiver_height, horizontal_distance):
    """Direct and image path lengths and cosine of the angle of incidence.

    r1 = sqrt(d^2 + (h_s - h_r)^2), r2 = sqrt(d^2 + (h_s + h_r)^2),
    cos theta = (h_s + h_r) / r2 (theta from the ground normal).

    Parameters
    ----------
    source_height, receiver_height : array_like
        Heights above the ground [m], >= 0, not both zero.
    horizontal_distance : array_like
        Horizontal distance d [m], >= 0.

    Returns
    -------
    r1, r2, cos_theta : ndarray
    """
    hs = np.asarray(source_height, dtype=float)
    hr = np.asarray(receiver_height, dtype=float)
    d = np.asarray(horizontal_distance, dtype=float)
    if not (np.all(np.isfinite(hs)) and np.all(np.isfinite(hr)) and np.all(np.isfinite(d))):
        raise ModelRangeError("ground_geometry: heights and distance must be finite")
    if np.any(hs < 0.0) or np.any(hr < 0.0):
        raise ModelRangeError("ground_geometry: source and receiver must not be below the ground (height >= 0)")
    if np.any(d < 0.0):
        raise ModelRangeError("ground_geometry: horizontal distance must be >= 0")
    r1 = np.sqrt(d * d + (hs - hr) ** 2)
    r2 = np.sqrt(d * d + (hs + hr) ** 2)
    if np.any(r2 <= 0.0):
        raise ModelRangeError("ground_geometry: source and receiver both on the ground at zero distance")
    return r1, r2, (hs + hr) / r2


def _admittance(Z) -> np.ndarray:
    """beta = 1/Z with Z = inf (hard ground) -> 0; checks passivity Re(beta) >= 0."""
    Z = np.asarray(Z, dtype=complex)
    if np.any(np.isnan(Z)):
        raise ModelRangeError("ground_reflection: impedance Z is NaN")
    hard = np.isinf(Z.real) | np.isinf(Z.imag)
    if np.any(Z[~hard] == 0.0):
        raise ModelRangeError("ground_reflection: impedance Z = 0 (pressure-release surface) is not supported")
    beta = np.where(hard, 0.0 + 0.0j, 1.0 / np.where(hard, 1.0, Z))
    if np.any(beta.real < 0.0):
        raise ModelRangeError(
            "ground_reflection: Re(1/Z) < 0 is an active surface; use the exp(-i omega t) convention "
            "(Re Z > 0, Im Z >= 0 for porous ground)"
        )
    return beta


def _check_cos(cos_theta) -> np.ndarray:
    cos_theta = np.asarray(cos_theta, dtype=float)
    if not np.all(np.isfinite(cos_theta)) or np.any(cos_theta < 0.0) or np.any(cos_theta > 1.0):
        raise ModelRangeError("ground_reflection: cos_theta_incidence must lie in [0, 1]")
    return cos_theta


def plane_wave_reflection_coefficient(cos_theta_incidence, Z) -> np.ndarray:
    """Plane-wave reflection coefficient R_p = (cos theta - beta)/(cos theta + beta) [-].

    Locally reacting surface, beta = 1/Z; Z = inf gives R_p = 1 at every angle.

    Parameters
    ----------
    cos_theta_incidence : array_like
        Cosine of the angle of incidence from the ground normal, 0..1.
    Z : array_like of complex
        Normalised surface impedance Z/(rho0 c0) (exp(-i omega t)), or inf.
    """
    cos_theta = _check_cos(cos_theta_incidence)
    beta = _admittance(Z)
    denominator = cos_theta + beta
    hard = beta == 0.0
    return np.where(hard, 1.0 + 0.0j, (cos_theta - beta) / np.where(denominator == 0.0, 1.0, denominator))


def numerical_distance(k, r2, cos_theta_incidence, beta) -> np.ndarray:
    """Numerical distance w = (1 + i)/2 sqrt(k r2) (cos theta + beta) [-] (Chien & Soroka 1975).

    Parameters
    ----------
    k : array_like
        Wavenumber omega/c [1/m].
    r2 : array_like
        Image-path length [m].
    cos_theta_incidence : array_like
        Cosine of the angle of incidence from the normal.
    beta : array_like of complex
        Normalised surface admittance 1/Z.
    """
    return _HALF_ONE_PLUS_I * np.sqrt(np.asarray(k) * np.asarray(r2)) * (np.asarray(cos_theta_incidence) + beta)


def boundary_loss_factor(w) -> np.ndarray:
    """Boundary-loss factor F(w) = 1 + i sqrt(pi) w exp(-w^2) erfc(-i w) [-].

    Evaluated as 1 + i sqrt(pi) w W(w) with the Faddeeva function W = scipy.special.wofz
    (no overflow of exp(-w^2) for the |arg w| < 45 deg + ... range of passive grounds).
    F(0) = 1; F -> -1/(2 w^2) for |w| -> inf with Im w > 0.
    """
    w = np.asarray(w, dtype=complex)
    return 1.0 + 1j * SQRT_PI * w * special.wofz(w)


def spherical_reflection_coefficient(f, r2, cos_theta_incidence, Z, c) -> np.ndarray:
    """Spherical-wave reflection coefficient Q = R_p + (1 - R_p) F(w) [-].

    Chien & Soroka (1975) / Attenborough, Li & Horoshenkov (2007) ch. 2, with R_p, w
    and F(w) as in the module docstring. All arguments broadcast.

    Parameters
    ----------
    f : array_like
        Frequency [Hz], > 0.
    r2 : array_like
        Image-source path length [m], > 0.
    cos_theta_incidence : array_like
        Cosine of the angle of incidence from the ground normal, 0..1
        ((h_s + h_r)/r2).
    Z : array_like of complex
        Normalised ground impedance (exp(-i omega t), e.g. delany_bazley.normalized_impedance);
        inf = hard ground (Q = 1).
    c : array_like
        Speed of sound [m/s], > 0.

    Returns
    -------
    ndarray of complex
        Q, shape of the broadcast arguments.
    """
    f = np.asarray(f, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    c = np.asarray(c, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise ModelRangeError("spherical_reflection_coefficient: frequencies must be finite and > 0 Hz")
    if not np.all(np.isfinite(r2)) or np.any(r2 <= 0.0):
        raise ModelRangeError("spherical_reflection_coefficient: r2 must be finite and > 0 m")
    if not np.all(np.isfinite(c)) or np.any(c <= 0.0):
        raise ModelRangeError("spherical_reflection_coefficient: speed of sound must be finite and > 0 m/s")
    cos_theta = _check_cos(cos_theta_incidence)
    beta = _admittance(Z)
    return _q(2.0 * np.pi * f / c, r2, cos_theta, beta)


def _q(k, r2, cos_theta, beta):
    """Q for validated arrays (k = omega/c)."""
    denominator = cos_theta + beta
    hard = beta == 0.0
    rp = np.where(hard, 1.0 + 0.0j, (cos_theta - beta) / np.where(denominator == 0.0, 1.0, denominator))
    w = _HALF_ONE_PLUS_I * np.sqrt(k * r2) * denominator
    return rp + (1.0 - rp) * (1.0 + 1j * SQRT_PI * w * special.wofz(w))


def _check_ground_effect_arguments(f_band, r1, r2, c, n_sub) -> int:
    """The checks of :func:`ground_effect_factor` on validated arrays; returns n_sub."""
    n_sub = _check_band_arguments(f_band, c, n_sub)
    _check_paths(r1, r2)
    return n_sub


def _check_paths(r1, r2) -> None:
    """Direct and image paths finite, r1 > 0 and r2 >= r1 (to rounding) [m]."""
    if not (np.all(np.isfinite(r1)) and np.all(np.isfinite(r2))) or np.any(r1 <= 0.0):
        raise ModelRangeError("ground_effect_factor: path lengths must be finite and r1 > 0")
    if np.any(r2 < r1 * (1.0 - 1e-12)):
        raise ModelRangeError("ground_effect_factor: the image path r2 must not be shorter than the direct path r1")


def _check_band_arguments(f_band, c, n_sub) -> int:
    """Frequencies and sound speed finite and > 0, n_sub >= 1; returns n_sub."""
    if not np.all(np.isfinite(f_band)) or np.any(f_band <= 0.0):
        raise ModelRangeError("ground_effect_factor: frequencies must be finite and > 0 Hz")
    if not np.all(np.isfinite(c)) or np.any(c <= 0.0):
        raise ModelRangeError("ground_effect_factor: speed of sound must be finite and > 0 m/s")
    n_sub = int(n_sub)
    if n_sub < 1:
        raise ModelRangeError(f"ground_effect_factor: n_sub must be >= 1, got {n_sub}")
    return n_sub


def half_relative_slice_width(n_sub: int) -> float:
    """Half the relative width Delta f_j / (2 f_j) of one of n_sub slices of equal log width
    of a third-octave band: (10^(1/(20 n_sub)) - 10^(-1/(20 n_sub))) / 2 [-] (the slice
    average of :func:`ground_effect_factor`)."""
    half_slice = 10.0 ** (1.0 / (20.0 * n_sub))
    return 0.5 * (half_slice - 1.0 / half_slice)


def ground_effect_factor(
    f_band,
    r1,
    r2,
    cos_theta_incidence,
    Z: ImpedanceLike,
    c,
    n_sub: int = N_SUB_DEFAULT,
    phase_average: bool = True,
):
    """Band-averaged mean-square ratio to free field of |1 + Q (r1/r2) exp(i k (r2 - r1))|^2 [-].

    Incoherent average over each third-octave band, split into n_sub slices of equal
    log width centred on f_j (enoise.noise.bands.sub_band_frequencies). With
    A_j = Q(f_j) r1/r2 and phi_j = k_j (r2 - r1), k_j = 2 pi f_j / c:

    - phase_average=False (point average):
      G = (1/n_sub) sum_j |1 + A_j exp(i phi_j)|^2;
    - phase_average=True (default, slice average): Q is held at Q(f_j) over slice j
      and the interference phase is integrated exactly over a slice of width
      Delta f_j = f_j (10^(1/(20 n_sub)) - 10^(-1/(20 n_sub))) centred on f_j:
      G = (1/n_sub) sum_j [1 + |A_j|^2 + 2 Re(A_j exp(i phi_j)) sinc(Delta phi_j / 2)],
      Delta phi_j = 2 pi Delta f_j (r2 - r1) / c, sinc(x) = sin(x)/x.
      Identical to the point average when the phase hardly changes within a slice;
      when a band holds many interference fringes (elevated source, high frequency)
      it tends to the incoherent limit 1 + |A|^2 instead of aliasing. It converges to the
      band integral with far fewer sub-frequencies than the point average (tests).

    4 (+6.02 dB) is full coherent doubling over hard ground, 0 total cancellation.

    Parameters
    ----------
    f_band : array_like
        Exact mid-band frequencies of third-octave bands [Hz] (e.g. shape (n_band,)).
    r1, r2 : array_like
        Direct and image path lengths [m], 0 < r1 <= r2 (broadcast with f_band, e.g.
        shape (n_receiver, 1)).
    cos_theta_incidence : array_like
        (h_s + h_r)/r2, 0..1.
    Z : complex array_like or callable
        Normalised ground impedance. A callable Z(f) is evaluated at every
        sub-frequency (exact, e.g. ``lambda f: normalized_impedance(f, 200e3)``);
        an array is used for all sub-frequencies of its band (broadcast with f_band).
        inf = hard ground.
    c : array_like
        Speed of sound [m/s].
    n_sub : int
        Sub-frequencies (slices) per band, >= 1.
    phase_average : bool
        Integrate the interference phase over each slice (default) or sample it.

    Returns
    -------
    ndarray of float
        Ground-effect factor, broadcast shape of the arguments; multiply the
        free-field mean-square pressure by it.
    """
    f_band = np.asarray(f_band, dtype=float)
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    c = np.asarray(c, dtype=float)
    n_sub = _check_ground_effect_arguments(f_band, r1, r2, c, n_sub)
    cos_theta = _check_cos(cos_theta_incidence)
    ratio_sub = bands.sub_band_frequencies(1.0, n_sub)
    half_width = half_relative_slice_width(n_sub)
    beta_band = None if callable(Z) else _admittance(Z)
    amplitude = r1 / r2
    path_difference = np.maximum(r2 - r1, 0.0)
    sqrt_r2 = np.sqrt(r2)
    two_pi_over_c = 2.0 * np.pi / c
    # all sub-frequencies at once on a leading axis (summed over it at the end)
    depth = max(np.ndim(f_band), np.ndim(r1), np.ndim(r2), np.ndim(cos_theta), np.ndim(c))
    ratio = np.asarray(ratio_sub, dtype=float).reshape((-1,) + (1,) * depth)
    f_j = f_band * ratio
    beta = _admittance(Z(f_j)) if beta_band is None else beta_band
    k = two_pi_over_c * f_j
    # Q = R_p + (1 - R_p) F(w) = F + R_p (1 - F), R_p = (cos - beta)/(cos + beta)
    denominator = cos_theta + beta
    w = denominator * (_HALF_ONE_PLUS_I * np.sqrt(k))
    w = w * sqrt_r2
    boundary = special.wofz(w)
    boundary *= w
    boundary *= 1j * SQRT_PI
    boundary += 1.0  # F(w)
    if np.any(beta == 0.0):
        rp = np.where(beta == 0.0, 1.0 + 0.0j,
                      (cos_theta - beta) / np.where(denominator == 0.0, 1.0, denominator))
    else:
        rp = (cos_theta - beta) / denominator
    a = 1.0 - boundary
    a *= rp
    a += boundary  # Q
    a *= amplitude  # A = Q r1/r2
    phase = k * path_difference
    cross = np.exp(1j * phase)
    cross *= a
    if phase_average:
        # coherence over the slice: sinc(half-width phase), sin(x)/x
        x = phase * half_width
        coherence = np.sin(x)
        np.divide(coherence, x, out=coherence, where=x > 1e-8)
        coherence[x <= 1e-8] = 1.0
        term = a.real**2
        term += a.imag**2
        term += 1.0
        term += 2.0 * cross.real * coherence
    else:
        cross += 1.0
        term = cross.real**2
        term += cross.imag**2
    total = term[0].copy()
    for j in range(1, term.shape[0]):   # in sub-frequency order, as a running sum
        total += term[j]
    return total / n_sub


def ground_effect_factor_points(f_band, r1, r2, cos_theta_incidence, Z: ImpedanceLike, c,
                                n_sub: int = N_SUB_DEFAULT, phase_average: bool = True):
    """:func:`ground_effect_factor` of n points x n_bands bands in one compiled pass
    (:func:`enoise.noise.compiled.ground_effect_points`: the same formulas, with
    :func:`enoise.noise.compiled.faddeeva` for w), for the propagation tables and observers.

    Parameters
    ----------
    f_band : array_like (n_bands,)
        Exact mid-band frequencies [Hz].
    r1, r2, cos_theta_incidence : array_like (n,)
        Direct and image path [m] and cosine of the angle of incidence, per point.
    Z, c, n_sub, phase_average :
        As in :func:`ground_effect_factor` (an array Z has shape (n_bands,)).

    Returns
    -------
    ndarray float64 (n, n_bands)
        Equal to ``ground_effect_factor(f_band[None, :], r1[:, None], r2[:, None],
        cos[:, None], Z, c, n_sub, phase_average)`` to 1e-11 relative
        (tests/physics/noise/test_ground_compiled.py).
    """
    return BandGroundEffect(f_band, Z, c, n_sub, phase_average).factor(r1, r2,
                                                                       cos_theta_incidence)


class BandGroundEffect:
    """:func:`ground_effect_factor_points` for fixed bands, ground and sound speed: the
    sub-frequency wavenumbers and admittances are computed once (the impedance model is not
    evaluated again for every set of points).

    Parameters
    ----------
    f_band, Z, c, n_sub, phase_average :
        As in :func:`ground_effect_factor_points`.
    """

    def __init__(self, f_band, Z: ImpedanceLike, c, n_sub: int = N_SUB_DEFAULT,
                 phase_average: bool = True):
        f_band = np.asarray(f_band, dtype=float)
        if f_band.ndim != 1:
            raise ModelRangeError("ground_effect_factor_points: f_band (n_bands,)")
        c = float(c)
        n_sub = _check_band_arguments(f_band, c, n_sub)
        f_sub = f_band[None, :] * bands.sub_band_frequencies(1.0, n_sub)[:, None]  # (n_sub, nb)
        beta = _admittance(Z(f_sub)) if callable(Z) else _admittance(Z)
        self.beta_sub = np.ascontiguousarray(np.broadcast_to(beta, f_sub.shape), dtype=complex)
        self.k_sub = 2.0 * np.pi / c * f_sub
        self.half_relative_slice_width = half_relative_slice_width(n_sub)
        self.phase_average = bool(phase_average)

    def factor(self, r1, r2, cos_theta_incidence, parallel: bool = True) -> np.ndarray:
        """G [-] (n, n_bands) of the points: direct and image path r1, r2 [m] and cosine of
        the angle of incidence, arrays (n,); ``parallel`` as in
        :func:`enoise.noise.compiled.ground_effect_points`."""
        from .compiled import ground_effect_points

        r1 = np.ascontiguousarray(r1, dtype=float)
        r2 = np.ascontiguousarray(r2, dtype=float)
        if r1.ndim != 1 or r1.shape != r2.shape:
            raise ModelRangeError("ground_effect_factor_points: r1 and r2 (n,)")
        _check_paths(r1, r2)
        cos_theta = np.ascontiguousarray(np.broadcast_to(_check_cos(cos_theta_incidence),
                                                         r1.shape))
        return ground_effect_points(self.k_sub, self.beta_sub, r1, r2, cos_theta,
                                    self.half_relative_slice_width, self.phase_average,
                                    parallel)


def exact_reflected_field(f, source_height, receiver_height, horizontal_distance, Z, c, n_per_segment: int = 32):
    """Exact reflected field of a point source over a locally reacting plane [1/m].

    Reference solution (slow, scalar) for testing Q. Laplace-transform
    (complex image-source) representation, exp(-i omega t), Re beta > 0:

    p_r = exp(i k r2)/r2 - 2 k beta int_0^inf exp(-k beta q) exp(i k R_q)/R_q dq,
    R_q = sqrt(d^2 + (z + i q)^2), z = h_s + h_r > 0 (principal root, Re R_q > 0),

    derived from the Sommerfeld integral of the reflected field with the
    plane-wave coefficient (k_z - k beta)/(k_z + k beta) = 1 - 2 k beta/(k_z + k beta)
    and 1/(k_z + k beta) = int_0^inf exp(-(k_z + k beta) q) dq (Re(k_z + k beta) > 0).
    The free field is exp(i k r)/r, so Q_exact = p_r r2 exp(-i k r2).

    The integral is evaluated by composite Gauss-Legendre quadrature on segments of
    at most a quarter wavelength and z/4 up to where the integrand has decayed by
    exp(-40); :func:`exact_reflected_field_quad` does the same with scipy.integrate.quad.

    Parameters
    ----------
    f : float
        Frequency [Hz].
    source_height, receiver_height, horizontal_distance : float
        Geometry [m]; source_height + receiver_height > 0.
    Z : complex
        Normalised impedance (finite, Re(1/Z) > 0).
    c : float
        Speed of sound [m/s].
    n_per_segment : int
        Gauss-Legendre points per segment.

    Returns
    -------
    complex
        p_r with the free-field normalisation exp(i k r)/r.
    """
    k, d, z, beta = _exact_setup(f, source_height, receiver_height, horizontal_distance, Z, c)
    q_max = _q_max(k, d, z, beta)
    segment = min(0.25 * 2.0 * np.pi / k, 0.25 * z, q_max / 8.0)
    n_segments = int(np.ceil(q_max / segment))
    nodes, weights = np.polynomial.legendre.leggauss(int(n_per_segment))
    edges = np.linspace(0.0, q_max, n_segments + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    q = (mid[:, None] + half[:, None] * nodes[None, :]).ravel()
    wq = (half[:, None] * weights[None, :]).ravel()
    integral = np.sum(wq * _exact_integrand(q, k, d, z, beta))
    r2 = np.hypot(d, z)
    return np.exp(1j * k * r2) / r2 - 2.0 * k * beta * integral


def exact_reflected_field_quad(f, source_height, receiver_height, horizontal_distance, Z, c):
    """As :func:`exact_reflected_field`, integrating with scipy.integrate.quad (real and
    imaginary parts separately, on quarter-wavelength sub-intervals, epsabs 1e-13)."""
    k, d, z, beta = _exact_setup(f, source_height, receiver_height, horizontal_distance, Z, c)
    q_max = _q_max(k, d, z, beta)
    segment = min(0.25 * 2.0 * np.pi / k, 0.25 * z, q_max / 8.0)
    edges = np.linspace(0.0, q_max, int(np.ceil(q_max / segment)) + 1)
    total = 0.0 + 0.0j
    for a, b in zip(edges[:-1], edges[1:]):
        re = integrate.quad(lambda s: _exact_integrand(s, k, d, z, beta).real, a, b, epsabs=1e-13, epsrel=1e-11)[0]
        im = integrate.quad(lambda s: _exact_integrand(s, k, d, z, beta).imag, a, b, epsabs=1e-13, epsrel=1e-11)[0]
        total += re + 1j * im
    r2 = np.hypot(d, z)
    return np.exp(1j * k * r2) / r2 - 2.0 * k * beta * total


def sommerfeld_reflected_field(f, source_height, receiver_height, horizontal_distance, Z, c):
    """Exact reflected field by the Sommerfeld integral over horizontal wavenumber [1/m].

    Second, independent reference for :func:`exact_reflected_field` (slow, scalar):
    p_r = i int_0^inf (kappa/k_z) R(k_z/k) J0(kappa d) exp(i k_z z) dkappa,
    R(cos) = (cos - beta)/(cos + beta), k_z = sqrt(k^2 - kappa^2) (Im k_z >= 0),
    z = h_s + h_r (Weyl-van der Pol / Sommerfeld representation of the field reflected
    by a locally reacting plane, exp(-i omega t), free field exp(i k r)/r).
    The 1/k_z singularity is removed by kappa = k sin t on the propagating part
    (0 <= t <= pi/2) and kappa = k cosh u on the evanescent part (u >= 0, integrand
    decaying as exp(-k z sinh u), cut where it is below exp(-40)); both smooth integrals
    are done with scipy.integrate.quad (epsrel 1e-12). Needs k (h_s + h_r) not small
    (the evanescent tail) and a moderate k d (J0 oscillation).
    """
    k, d, z, beta = _exact_setup(f, source_height, receiver_height, horizontal_distance, Z, c)

    def rp(cos_theta):
        return (cos_theta - beta) / (cos_theta + beta)

    def propagating(t):
        return 1j * k * np.sin(t) * rp(np.cos(t)) * special.j0(k * d * np.sin(t)) * np.exp(1j * k * z * np.cos(t))

    def evanescent(u):
        return k * np.cosh(u) * rp(1j * np.sinh(u)) * special.j0(k * d * np.cosh(u)) * np.exp(-k * z * np.sinh(u))

    u_max = float(np.arcsinh(40.0 / (k * z)))
    total = 0.0 + 0.0j
    for func, upper in ((propagating, 0.5 * np.pi), (evanescent, u_max)):
        for part in (np.real, np.imag):
            value = integrate.quad(lambda x: part(func(x)), 0.0, upper, limit=2000, epsabs=1e-14, epsrel=1e-12)[0]
            total += value if part is np.real else 1j * value
    return total


def _exact_setup(f, source_height, receiver_height, horizontal_distance, Z, c):
    f = float(f)
    c = float(c)
    z = float(source_height) + float(receiver_height)
    d = float(horizontal_distance)
    if not (f > 0.0 and c > 0.0 and z > 0.0 and d >= 0.0):
        raise ModelRangeError("exact_reflected_field: need f > 0, c > 0, h_s + h_r > 0, d >= 0")
    beta = complex(_admittance(complex(Z)))
    if not beta.real > 0.0:
        raise ModelRangeError("exact_reflected_field: the Laplace-transform integral needs Re(1/Z) > 0")
    return 2.0 * np.pi * f / c, d, z, beta


def _q_max(k, d, z, beta):
    # |integrand| <= exp(-k Re(beta) q) and, beyond q = r, also exp(-k sqrt(q^2 - d^2)):
    decay = 40.0 / k
    return min(decay / beta.real, np.hypot(d, z) + decay)


def _exact_integrand(q, k, d, z, beta):
    r_q = np.sqrt(d * d + (z + 1j * q) ** 2)
    return np.exp(-k * beta * q + 1j * k * r_q) / r_q
