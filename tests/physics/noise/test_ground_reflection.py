"""Spherical-wave ground reflection (Chien & Soroka 1975 / Attenborough et al. 2007).

References and tolerances:
- Direct numerical integration of the exact reflected field of a point source over a
  locally reacting plane (Laplace-transform image integral, derived in
  ground_reflection.exact_reflected_field from the Sommerfeld integral): the
  asymptotic Q must give |1 + Q (r1/r2) e^{ik(r2-r1)}|^2 within 0.1 dB and its phase
  within 1 degree, and |Q - Q_exact| < 0.005 for 14 cases 20 Hz-2 kHz, 5-500 m,
  heights 0.05-10 m, 10-200 kPa s/m^2 (seen: <= 0.02 dB, <= 0.34 deg, 2.5e-3).
  The quadrature itself is checked by doubling its order (1e-12), against
  scipy.integrate.quad (1e-10), and the image integral against the Sommerfeld
  wavenumber integral (1e-9).
- Hard ground, low source, short range, low frequency: factor 4 (+6.02 dB) within 0.1 dB.
- Soft ground (Delany-Bazley 200 kPa s/m^2): the lowest band-level minimum lies within
  one third-octave band of the frequency where k (r2 - r1) + arg Q = pi.
- Grazing limit: R_p -> -1 while Q != -1 (ground wave), Q = -1 + 2 F(w).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from enoise.errors import ModelRangeError
from enoise.noise import bands, delany_bazley, ground_reflection as gr

C = 343.0
GRASS = 200e3


def _grass(f):
    return delany_bazley.normalized_impedance(f, GRASS)


# (f Hz, source height m, receiver height m, horizontal distance m, flow resistivity Pa s/m^2)
CASES = [
    (100.0, 2.0, 1.2, 50.0, GRASS),
    (500.0, 2.0, 1.2, 50.0, GRASS),
    (1000.0, 10.0, 1.2, 200.0, GRASS),
    (250.0, 1.0, 1.2, 100.0, 50e3),
    (2000.0, 5.0, 1.2, 100.0, GRASS),
    (63.0, 3.0, 1.2, 300.0, GRASS),
    (125.0, 1.0, 1.2, 10.0, GRASS),
    # near-grazing, low heights: ground-wave regime (|Q| > 1 at 100 Hz, 200 m)
    (100.0, 0.5, 0.5, 200.0, GRASS),
    (300.0, 0.3, 0.3, 100.0, GRASS),
    (50.0, 0.1, 0.1, 20.0, GRASS),
    (2000.0, 0.05, 0.05, 30.0, GRASS),
    (20.0, 0.5, 0.5, 5.0, GRASS),
    # soft grounds (snow-like 10-20 kPa s/m^2), deep dips (-21 dB, -40 dB)
    (1000.0, 0.1, 1.2, 50.0, 10e3),
    (200.0, 0.2, 0.2, 500.0, 20e3),
]


@pytest.mark.parametrize("f, hs, hr, d, sigma", CASES)
def test_q_against_numerical_integration(f, hs, hr, d, sigma):
    """Asymptotic Q vs the exact reflected field by numerical integration:
    level of |1 + Q r1/r2 e^{ik dr}|^2 within 0.1 dB, phase within 1 deg, |dQ| < 0.005."""
    z = complex(delany_bazley.normalized_impedance(f, sigma))
    r1, r2, cos_theta = gr.ground_geometry(hs, hr, d)
    k = 2.0 * np.pi * f / C
    with np.errstate(all="raise"):
        q = complex(gr.spherical_reflection_coefficient(f, r2, cos_theta, z, C))
        p_r = gr.exact_reflected_field(f, hs, hr, d, z, C)
    q_exact = p_r * r2 * np.exp(-1j * k * r2)
    total = 1.0 + q * (r1 / r2) * np.exp(1j * k * (r2 - r1))
    total_exact = 1.0 + q_exact * (r1 / r2) * np.exp(1j * k * (r2 - r1))
    level_error = 20.0 * np.log10(abs(total) / abs(total_exact))
    phase_error = np.degrees(np.angle(total / total_exact))
    assert abs(level_error) < 0.1, (level_error, q, q_exact)
    assert abs(phase_error) < 1.0, (phase_error, q, q_exact)
    assert abs(q - q_exact) < 0.005, (q, q_exact)


def test_numerical_integration_converged():
    """The reference quadrature: doubling the Gauss-Legendre order changes p_r by < 1e-12
    relative; scipy.integrate.quad on the same segments agrees to 1e-10 relative."""
    z = complex(_grass(500.0))
    a = gr.exact_reflected_field(500.0, 2.0, 1.2, 50.0, z, C)
    b = gr.exact_reflected_field(500.0, 2.0, 1.2, 50.0, z, C, n_per_segment=64)
    c = gr.exact_reflected_field_quad(500.0, 2.0, 1.2, 50.0, z, C)
    assert abs(a - b) <= 1e-12 * abs(b)
    assert abs(a - c) <= 1e-10 * abs(c)


@pytest.mark.parametrize(
    "f, hs, hr, d, sigma",
    [(100.0, 10.0, 5.0, 20.0, GRASS), (250.0, 5.0, 1.2, 30.0, GRASS), (500.0, 2.0, 1.2, 10.0, 50e3),
     (1000.0, 3.0, 1.2, 20.0, GRASS), (100.0, 2.0, 1.2, 50.0, GRASS)],
)
def test_image_integral_against_sommerfeld_integral(f, hs, hr, d, sigma):
    """The two exact representations of the reflected field -- the Laplace-transform
    image integral and the Sommerfeld integral over horizontal wavenumber (two different
    integrands, different quadratures) -- agree to 1e-9 relative (seen 1e-13)."""
    z = complex(delany_bazley.normalized_impedance(f, sigma))
    a = gr.exact_reflected_field(f, hs, hr, d, z, C)
    b = gr.sommerfeld_reflected_field(f, hs, hr, d, z, C)
    assert abs(a - b) <= 1e-9 * abs(b)


def test_hard_ground_doubling():
    """Hard ground (Z = inf, and Delany-Bazley with sigma = 1e12), h_s = 1 m, h_r = 1.2 m,
    d = 20 m, bands 50-100 Hz: 10 lg G within 0.1 dB of 10 lg 4 = 6.02 dB; Q = 1."""
    r1, r2, cos_theta = gr.ground_geometry(1.0, 1.2, 20.0)
    f, _ = bands.third_octave_bands(50.0, 100.0)
    for z in (np.inf, lambda ff: delany_bazley.normalized_impedance(ff, 1e12)):
        level = 10.0 * np.log10(gr.ground_effect_factor(f, r1, r2, cos_theta, z, C))
        assert np.all(np.abs(level - 10.0 * np.log10(4.0)) < 0.1), level
    assert complex(gr.spherical_reflection_coefficient(50.0, r2, cos_theta, np.inf, C)) == 1.0


@pytest.mark.parametrize("hs, hr, d", [(2.0, 1.2, 50.0), (5.0, 1.2, 100.0), (1.5, 1.2, 20.0), (10.0, 1.2, 200.0)])
def test_soft_ground_first_dip(hs, hr, d):
    """Grass: the band-averaged level's first minimum is within one band of the
    frequency f_dip solving k (r2 - r1) + arg Q(f) = pi (first destructive interference)."""
    r1, r2, cos_theta = gr.ground_geometry(hs, hr, d)

    def phase_condition(f):
        k = 2.0 * np.pi * f / C
        q = complex(gr.spherical_reflection_coefficient(f, r2, cos_theta, complex(_grass(f)), C))
        return k * (r2 - r1) + np.angle(q) - np.pi

    grid = np.geomspace(20.0, 10000.0, 600)
    values = np.array([phase_condition(f) for f in grid])
    i = int(np.nonzero(np.diff(np.sign(values)) > 0)[0][0])
    f_dip = brentq(phase_condition, grid[i], grid[i + 1])
    f_m, _ = bands.third_octave_bands(50.0, 10000.0)
    level = 10.0 * np.log10(gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C))
    n_dip = int(bands.band_number(f_dip))
    n = bands.band_number(f_m)
    # first local minimum of the band levels
    first_min = next(j for j in range(1, len(level) - 1) if level[j] < level[j - 1] and level[j] <= level[j + 1])
    assert abs(int(n[first_min]) - n_dip) <= 1, (f_dip, f_m[first_min], level)
    assert level[first_min] < -3.0  # a real dip, not a ripple


def test_grazing_limit_ground_wave():
    """cos theta -> 0: R_p -> -1 (|R_p + 1| = 2 Z cos theta < 1e-4 at cos theta = 1e-6) but Q = -1 + 2 F(w)
    stays away from -1 (ground wave: |Q + 1| > 0.3 at 100 Hz, 100 m over grass) and
    approaches -1 as the range grows (|Q + 1| at 10 km < that at 100 m / 10)."""
    z = complex(_grass(100.0))
    rp = complex(gr.plane_wave_reflection_coefficient(1e-6, z))
    assert abs(rp + 1.0) < 1e-4  # R_p + 1 = 2 cos(theta) Z + O(cos^2)
    q_near = complex(gr.spherical_reflection_coefficient(100.0, 100.0, 0.0, z, C))
    q_far = complex(gr.spherical_reflection_coefficient(100.0, 1e4, 0.0, z, C))
    w = gr.numerical_distance(2 * np.pi * 100.0 / C, 100.0, 0.0, 1.0 / z)
    assert q_near == pytest.approx(-1.0 + 2.0 * complex(gr.boundary_loss_factor(w)), abs=1e-14)
    assert abs(q_near + 1.0) > 0.3
    assert abs(q_far + 1.0) < abs(q_near + 1.0) / 10.0


def test_boundary_loss_factor_limits():
    """F(0) = 1; large |w| (Im w > 0): F(w) -> -1/(2 w^2) within 1 % at |w| = 30."""
    assert complex(gr.boundary_loss_factor(0.0)) == 1.0
    w = 30.0 * np.exp(1j * np.pi / 4.0)
    assert complex(gr.boundary_loss_factor(w)) == pytest.approx(-1.0 / (2.0 * w * w), rel=0.01)


def test_band_average_vectorised():
    """ground_effect_factor broadcasts receivers (n, 1) x bands (24,) without loops and
    equals the per-receiver evaluation (1e-13 relative)."""
    f_m, _ = bands.third_octave_bands()
    d = np.array([[30.0], [120.0], [500.0]])
    r1, r2, cos_theta = gr.ground_geometry(50.0, 1.2, d)
    g8 = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C)
    assert g8.shape == (3, 24)
    for i in range(3):
        one = gr.ground_effect_factor(f_m, float(r1[i, 0]), float(r2[i, 0]), float(cos_theta[i, 0]), _grass, C)
        np.testing.assert_allclose(g8[i], one, rtol=1e-13)


@pytest.mark.parametrize("hs", [2.0, 50.0, 300.0])
def test_band_average_converges_to_band_integral(hs):
    """Reference: the band integral by a 512-point average per band (point rule).
    The default slice average (n_sub = 8, phase integrated over each slice) is within
    0.05 dB of it in all 24 bands for d = 10 m .. 2 km over grass (seen <= 0.02 dB); the
    8-point point average is not (aliasing of many fringes per band: > 1 dB for an
    elevated source), which is why the slice average is the default."""
    f_m, _ = bands.third_octave_bands()
    d = np.array([[10.0], [30.0], [120.0], [500.0], [2000.0]])
    r1, r2, cos_theta = gr.ground_geometry(hs, 1.2, d)
    reference = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C, n_sub=512, phase_average=False)
    slice8 = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C, n_sub=8)
    assert np.max(np.abs(10.0 * np.log10(slice8 / reference))) < 0.05
    if hs >= 50.0:
        point8 = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C, n_sub=8, phase_average=False)
        assert np.max(np.abs(10.0 * np.log10(point8 / reference))) > 1.0


def test_constant_impedance_per_band_matches_callable_at_one_tone():
    """With n_sub = 1 an impedance array evaluated at the mid-band frequencies gives the
    same result as the callable (to 1e-14)."""
    f_m, _ = bands.third_octave_bands()
    r1, r2, cos_theta = gr.ground_geometry(20.0, 1.2, 300.0)
    a = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass(f_m), C, n_sub=1)
    b = gr.ground_effect_factor(f_m, r1, r2, cos_theta, _grass, C, n_sub=1)
    np.testing.assert_allclose(a, b, rtol=1e-14)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"r1": 10.0, "r2": 9.0},  # image path shorter than direct
        {"cos_theta_incidence": 1.5},
        {"cos_theta_incidence": -0.1},
        {"Z": complex(-2.0, 1.0)},  # active surface, Re(1/Z) < 0
        {"Z": complex(np.nan, 0.0)},
        {"r1": np.nan},
        {"f_band": 0.0},
        {"c": 0.0},
        {"n_sub": 0},
    ],
)
def test_bad_input_raises(kwargs):
    """Inconsistent geometry, an active or NaN impedance, zero frequency or sound speed,
    n_sub < 1 -> ModelRangeError, never NaN."""
    args = {"f_band": 500.0, "r1": 10.0, "r2": 10.5, "cos_theta_incidence": 0.2, "Z": complex(5.0, 6.0), "c": C}
    args.update(kwargs)
    with pytest.raises(ModelRangeError):
        gr.ground_effect_factor(**args)


def test_ground_geometry_rejects_source_below_ground():
    """A source or receiver below the ground -> ModelRangeError."""
    with pytest.raises(ModelRangeError):
        gr.ground_geometry(-1.0, 1.2, 100.0)


def test_finite_over_extreme_inputs():
    """No NaN/inf, G >= 0 and (one slice) G <= (1 + |Q| r1/r2)^2 over 20 000 random cases: f 10 Hz-20 kHz,
    sigma 1e3-1e9 Pa s/m^2 (and inf), heights 0-3000 m, distances 0-100 km, grazing
    included (exp(-w^2) stays bounded because |arg w| < 45 deg for a passive ground)."""
    rng = np.random.default_rng(12345)
    n = 20000
    f = 10.0 ** rng.uniform(1.0, np.log10(2e4), n)
    sigma = 10.0 ** rng.uniform(3.0, 9.0, n)
    sigma[::97] = np.inf
    hs = np.concatenate([rng.uniform(0.0, 3000.0, n // 2), rng.uniform(0.0, 0.01, n - n // 2)])
    d = 10.0 ** rng.uniform(-1.0, 5.0, n)
    r1, r2, cos_theta = gr.ground_geometry(hs, 1.2, d)
    z = delany_bazley.normalized_impedance(f, sigma)
    with np.errstate(all="raise"):
        q = gr.spherical_reflection_coefficient(f, r2, cos_theta, z, C)
        g4 = gr.ground_effect_factor(f, r1, r2, cos_theta, z, C, n_sub=4)
        g1 = gr.ground_effect_factor(f, r1, r2, cos_theta, z, C, n_sub=1)
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(g4)) and np.all(g4 >= 0.0)
    # one slice centred on f: G = 1 + |A|^2 + 2 Re(A e^{i phi}) sinc <= (1 + |A|)^2, A = Q r1/r2
    assert np.all(g1 >= 0.0) and np.all(g1 <= (1.0 + np.abs(q) * r1 / r2) ** 2 * (1.0 + 1e-9) + 1e-9)
