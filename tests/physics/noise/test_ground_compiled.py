"""The compiled ground effect against its numpy reference and w(z) against SciPy's.

References: scipy.special.wofz (S. G. Johnson's Faddeeva package) for the Faddeeva function,
tolerance 1e-12 relative; for the boundary-loss factor F(w) also the continued fraction of w
(Abramowitz & Stegun 7.1.4), tolerance 1e-12 relative; enoise.noise.ground_reflection.ground_effect_factor (the numpy
implementation of the same formulas, itself checked against the exact reflected field in
test_ground_reflection.py) for the band-averaged factor, tolerance 1e-11 relative.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from scipy import special

from enoise.noise import bands
from enoise.noise.compiled import boundary_loss_factor, faddeeva
from enoise.noise.delany_bazley import normalized_impedance
from enoise.noise.geometry import path_geometry
from enoise.noise.ground_reflection import ground_effect_factor, ground_effect_factor_points


@njit
def _at_points(fn, z):
    """fn (a compiled function of one complex) at every point of z."""
    out = np.empty_like(z)
    for i in range(z.size):
        out[i] = fn(z[i])
    return out


def _plane_points(seed):
    """200,000 points of the complex plane, |z| 1e-3 .. 5000, Im z > -5 (below it
    exp(-z^2) overflows for large |z| in the compiled and the reference forms)."""
    rng = np.random.default_rng(seed)
    r = 10.0 ** rng.uniform(-3.0, 3.7, 200_000)
    angle = rng.uniform(-0.45 * np.pi, 1.45 * np.pi, r.size)
    z = r * np.exp(1j * angle)
    return z[z.imag > -5.0]


def test_faddeeva_matches_scipy_over_the_plane():
    """w(z) against scipy.special.wofz on 200,000 points of the plane and at the boundaries
    of its three forms (|z| = 8 and 20): relative error below 1e-12."""
    z = np.concatenate([_plane_points(7), [0.0j, 1e-9 + 0j, 20.0 + 0j, 20j, -20j + 0.1, 19.999 + 0.3j,
                            8.0 + 0j, 8j, -8j + 0.1, 7.999 + 0.01j, -8.0 + 1e-3j]])
    reference = special.wofz(z)
    relative = np.abs(_at_points(faddeeva, z) - reference) / np.abs(reference)
    assert relative.max() < 1e-12, relative.max()


def _boundary_continued_fraction(w, terms=400):
    """F(w) for Im w > 0 from the Laplace continued fraction of w(z) (Abramowitz & Stegun
    7.1.4, coefficients n / 2): with E = w - 1 / (w - (3/2) / (w - ...)),
    F = 1 + i sqrt(pi) w w(w) = -(1/2 / E) / (w - 1/2 / E), no leading 1 to cancel."""
    e = np.array(w, dtype=complex)
    for n in range(terms, 1, -1):
        e = w - (n / 2.0) / e
    return -(0.5 / e) / (w - 0.5 / e)


def test_boundary_loss_factor_against_references():
    """F(w) = 1 + i sqrt(pi) w w(w).  Where it sums the asymptotic series (upper half-plane,
    |w| >= 8, out to |w| = 5000): against the continued fraction above (converged: 100 and
    400 terms agree to the bit on these points), relative error below 1e-12.  Elsewhere
    (from faddeeva): against the same formula with scipy.special.wofz, error below
    1e-12 max(1, |F|) (where |F| < 1 the leading 1 cancels in both, F ~ -1 / (2 w^2))."""
    w = np.concatenate([_plane_points(11), [8.0 + 1e-12j, 8j, 7.999 + 0.01j, 20.0 + 1e-9j, 20j, 19.999 + 0.3j]])
    compiled = _at_points(boundary_loss_factor, w)
    series = (w.imag > 0.0) & (np.abs(w) >= 8.0)
    reference = _boundary_continued_fraction(w[series])
    assert (np.abs(compiled[series] - reference) / np.abs(reference)).max() < 1e-12
    reference = 1.0 + 1j * np.sqrt(np.pi) * w[~series] * special.wofz(w[~series])
    scale = np.maximum(np.abs(reference), 1.0)
    assert (np.abs(compiled[~series] - reference) / scale).max() < 1e-12


def _geometry(source_height):
    d = 1.2 * np.sinh(np.linspace(0.0, np.arcsinh(30e3 / 1.2), 256))
    r1, r2, cos_inc = path_geometry(source_height, 1.2, d)
    return np.maximum(r1, 1.0), np.maximum(r2, 1.0), cos_inc   # as the tables (R_MIN)


@pytest.mark.parametrize("source_height", [1.2, 10.0, 150.0, 1500.0])
@pytest.mark.parametrize("phase_average", [True, False])
@pytest.mark.parametrize("ground", ["grass", "hard", "array"])
def test_ground_effect_points_match_the_numpy_reference(source_height, phase_average, ground):
    f = bands.third_octave_bands(50.0, 10000.0)[1]
    if ground == "grass":
        z = lambda f_sub: normalized_impedance(f_sub, 200e3)  # noqa: E731
    elif ground == "hard":
        z = np.full(f.size, np.inf + 0j)
    else:
        z = normalized_impedance(f, 50e3)
    r1, r2, cos_inc = _geometry(source_height)
    compiled = ground_effect_factor_points(f, r1, r2, cos_inc, z, 340.3, n_sub=8,
                                           phase_average=phase_average)
    reference = ground_effect_factor(f[None, :], r1[:, None], r2[:, None], cos_inc[:, None],
                                     z if callable(z) else z[None, :], 340.3, n_sub=8,
                                     phase_average=phase_average)
    assert compiled.shape == (256, f.size)
    np.testing.assert_allclose(compiled, reference, rtol=1e-11, atol=1e-14)


def test_few_points_summed_on_the_calling_thread_equal_the_parallel_rows_to_the_bit():
    """Below GROUND_PARALLEL_POINTS the rows are summed serially (the observers); each row
    depends on its point alone, so any split of the points gives the same rows (exact)."""
    from enoise.noise.compiled import GROUND_PARALLEL_POINTS

    f = bands.third_octave_bands(50.0, 10000.0)[1]
    r1, r2, cos_inc = _geometry(150.0)
    z = lambda f_sub: normalized_impedance(f_sub, 200e3)  # noqa: E731
    together = ground_effect_factor_points(f, r1, r2, cos_inc, z, 340.3, n_sub=8)
    n = GROUND_PARALLEL_POINTS - 1
    assert r1.size > GROUND_PARALLEL_POINTS
    for lo in range(0, r1.size, n):
        part = ground_effect_factor_points(f, r1[lo:lo + n], r2[lo:lo + n], cos_inc[lo:lo + n],
                                           z, 340.3, n_sub=8)
        np.testing.assert_array_equal(part, together[lo:lo + n])
