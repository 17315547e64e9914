"""Noise kernel (enoise.noise.kernel): spreading law, tabulated kernel against the exact model.

Test sources are defined here (not in the library): an isotropic source of 1 Pa^2 per band
at 1 m, and a smooth directive source peaking at 140 deg from the inlet axis with a
frequency-dependent beam, which exercises the emission-angle table.
"""

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import kernel
from enoise.noise.bands import third_octave_bands
from enoise.noise.delany_bazley import normalized_impedance
from enoise.noise.geometry import body_x_axis
from enoise.noise.iec61672_1 import a_weighting
from enoise.noise.iso9613_1 import absorption_coefficient

F, _ = third_octave_bands(50.0, 10000.0)
C = 340.29


def isotropic(theta):
    return np.ones((np.size(theta), F.size))


def directive(theta):
    """Jet-like directivity: broad peak at 140 deg, narrower at high frequency, plus a floor."""
    width = 0.5 / (1.0 + np.log10(F / 50.0))[None, :]
    shape = np.exp(-((np.asarray(theta)[:, None] - np.radians(140.0)) / width) ** 2)
    return 10.0 ** (13.0 - 0.5 * np.log10(F / 500.0) ** 2)[None, :] * (0.02 + shape)


def free_field(alpha=None, weighting=None):
    return kernel.Propagation(f=F, alpha=np.zeros_like(F) if alpha is None else alpha,
                              impedance=None, sound_speed=C,
                              weighting=np.zeros_like(F) if weighting is None else weighting)


def test_inverse_square_law():
    """Spherical spreading, absorption and ground off: 20 lg 2 = 6.02 dB per doubling of
    distance (exact model 1e-9 dB; tabulated kernel 0.01 dB)."""
    prop = free_field()
    hs, hr = 300.0, 1.2
    r = np.array([400.0, 800.0, 1600.0, 3200.0])
    d = np.sqrt(r**2 - (hs - hr) ** 2)
    rx, ry = d, np.zeros_like(d)
    axis = body_x_axis(0.0, 0.0, 0.0)
    ex = kernel.exact_levels(rx, ry, hr, (0.0, 0.0, hs), axis, (0, 0, 0), isotropic, prop)
    np.testing.assert_allclose(-np.diff(ex.LA), 20 * np.log10(2.0), atol=1e-9)
    # absolute: 24 bands of 1 Pa^2 at 1 m -> 10 lg(24 / p_ref^2) - 20 lg r
    np.testing.assert_allclose(ex.LA, 10 * np.log10(24 / 4e-10) - 20 * np.log10(r), atol=1e-9)
    st = kernel.tabulate_spectrum(isotropic, F.size)
    pt = kernel.tabulate_propagation(hs, hr, d.max(), prop)
    fast = kernel.grid_levels(rx, ry, hr, (0.0, 0.0, hs), axis, (0, 0, 0), C, st, pt)
    np.testing.assert_allclose(-np.diff(fast.LA), 20 * np.log10(2.0), atol=0.01)


def _grid(hs_x=0.0):
    x, y = np.meshgrid(np.linspace(-4000.0, 4000.0, 41), np.linspace(-3000.0, 3000.0, 31))
    return x.ravel() + hs_x, y.ravel()


@pytest.mark.parametrize("hs", [1.5, 30.0, 300.0, 1500.0])
def test_kernel_matches_exact_free_field(hs):
    """Tabulated kernel vs exact model with ISO 9613-1 absorption and A-weighting, ground off:
    worst |delta LA| <= 0.2 dB (tabulation tolerance) over a 41 x 31 grid, directive source."""
    prop = free_field(alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                      weighting=a_weighting(F))
    rx, ry = _grid()
    pos = (120.0, -35.0, hs)
    axis = body_x_axis(0.0, np.radians(12.0), np.radians(5.0))
    vel = (90.0, 3.0, 20.0)
    ex = kernel.exact_levels(rx, ry, 1.2, pos, axis, vel, directive, prop)
    st = kernel.tabulate_spectrum(directive, F.size)
    d_max = np.hypot(rx - pos[0], ry - pos[1]).max()
    pt = kernel.tabulate_propagation(hs, 1.2, d_max, prop)
    fast = kernel.grid_levels(rx, ry, 1.2, pos, axis, vel, C, st, pt)
    worst = np.max(np.abs(fast.LA - ex.LA))
    assert worst <= 0.2, f"worst |LA fast - exact| = {worst:.3f} dB"
    np.testing.assert_allclose(fast.r1, ex.r1, rtol=1e-5)
    np.testing.assert_allclose(fast.doppler, ex.doppler, atol=1e-5)


@pytest.mark.parametrize("sigma", [200e3, 20e3, np.inf])
@pytest.mark.parametrize("hs", [0.0, 5.0, 30.0, 300.0, 1500.0])
def test_kernel_matches_exact_with_ground(hs, sigma):
    """Tabulated kernel vs exact model (every receiver x band x 8 sub-frequencies through
    ground_reflection.ground_effect_factor with Delany-Bazley Z(f)), ISO 9613-1 absorption,
    A-weighting: worst |delta LA| <= 0.2 dB (tabulation tolerance) over a 41 x 31 grid, for grass
    (200 kPa s/m2), snow-like (20 kPa s/m2) and hard ground, source heights 0..1500 m."""
    prop = kernel.Propagation(f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                              impedance=lambda f: normalized_impedance(f, sigma),
                              sound_speed=C, weighting=a_weighting(F))
    rx, ry = _grid()
    pos = (-250.0, 60.0, hs)
    axis = body_x_axis(0.0, np.radians(15.0), np.radians(-3.0))
    vel = (80.0, -4.0, 21.0)
    ex = kernel.exact_levels(rx, ry, 1.2, pos, axis, vel, directive, prop)
    st = kernel.tabulate_spectrum(directive, F.size)
    pt = kernel.tabulate_propagation(hs, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    fast = kernel.grid_levels(rx, ry, 1.2, pos, axis, vel, C, st, pt)
    worst = np.max(np.abs(fast.LA - ex.LA))
    assert worst <= 0.2, f"worst |LA fast - exact| = {worst:.3f} dB"


@pytest.mark.parametrize("method", ["stone", "sae_arp876"])
def test_kernel_matches_exact_with_jet_source(method):
    """Tabulated kernel vs exact model with the real jet-mixing source
    (jet_source.jet_mixing_spectrum, a military-power-like jet at Mach 0.3, 300 m, climbing
    10 deg), grass ground, ISO 9613-1, A-weighting: worst |delta LA| <= 0.2 dB."""
    from enoise.noise.jet_source import jet_mixing_spectrum

    def spectrum(theta):
        return jet_mixing_spectrum(F, theta, 800.0, 1000.0, 800.0, 0.44, 0.4, 0.3, 286.2,
                                   97700.0, method=method)

    prop = kernel.Propagation(f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                              impedance=lambda f: normalized_impedance(f, 200e3),
                              sound_speed=C, weighting=a_weighting(F))
    x, y = np.meshgrid(np.linspace(-2000.0, 18000.0, 81), np.linspace(-5000.0, 5000.0, 41))
    rx, ry = x.ravel(), y.ravel()
    pos = (3000.0, 0.0, 300.0)
    axis = body_x_axis(0.0, np.radians(10.0), 0.0)
    vel = (99.0, 0.0, 14.0)
    ex = kernel.exact_levels(rx, ry, 1.2, pos, axis, vel, spectrum, prop)
    st = kernel.tabulate_spectrum(spectrum, F.size)
    pt = kernel.tabulate_propagation(300.0, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    fast = kernel.grid_levels(rx, ry, 1.2, pos, axis, vel, C, st, pt)
    worst = np.max(np.abs(fast.LA - ex.LA))
    assert worst <= 0.2, f"worst |LA fast - exact| = {worst:.3f} dB"


@pytest.mark.parametrize("hs", [5.0, 30.0, 300.0])
def test_kernel_band_spectra_match_exact(hs):
    """grid_levels(bands=True): unweighted band levels vs exact model <= 0.2 dB in every
    band within 60 dB of the receiver's strongest band (grass ground, ISO 9613-1), and
    the A-weighted sum of the returned bands equals the returned LA to 1e-3 dB."""
    prop = kernel.Propagation(f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                              impedance=lambda f: normalized_impedance(f, 200e3),
                              sound_speed=C, weighting=a_weighting(F))
    rx, ry = _grid()
    pos = (-250.0, 60.0, hs)
    axis = body_x_axis(0.0, np.radians(15.0), np.radians(-3.0))
    ex = kernel.exact_levels(rx, ry, 1.2, pos, axis, (80.0, 0.0, 21.0), directive, prop)
    st = kernel.tabulate_spectrum(directive, F.size)
    pt = kernel.tabulate_propagation(hs, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    fast = kernel.grid_levels(rx, ry, 1.2, pos, axis, (80.0, 0.0, 21.0), C, st, pt, bands=True)
    floor = 1e-30
    lf = 10 * np.log10(np.maximum(fast.band_p2, floor) / kernel.P_REF**2)
    le = 10 * np.log10(np.maximum(ex.band_p2, floor) / kernel.P_REF**2)
    relevant = le > le.max(axis=1, keepdims=True) - 60.0
    worst = np.max(np.abs(lf - le)[relevant])
    assert worst <= 0.2, f"worst band |delta| = {worst:.3f} dB"
    la_from_bands = 10 * np.log10((fast.band_p2 * 10 ** (a_weighting(F) / 10)).sum(axis=1)
                                  / kernel.P_REF**2)
    np.testing.assert_allclose(la_from_bands, fast.LA, atol=1e-3)


def test_hard_ground_doubles_low_frequency_pressure():
    """Hard ground, low source near a receiver at 1.2 m, 50 Hz band: G -> 4 (+6.02 dB)
    within 0.1 dB (coherent image source, k (r2 - r1) << 1)."""
    prop = kernel.Propagation(f=F, alpha=np.zeros_like(F), impedance=np.full(F.size, np.inf),
                              sound_speed=C, weighting=np.zeros_like(F))
    from enoise.noise.geometry import path_geometry

    r1, r2, cos_inc = path_geometry(0.5, 1.2, np.array([20.0]))
    g = kernel.ground_factor(prop, r1, r2, cos_inc)
    assert abs(10 * np.log10(g[0, 0]) - 10 * np.log10(4.0)) < 0.1


def test_kernel_rejects_nan_spectrum():
    """A source spectrum with NaN raises ModelRangeError, never a NaN grid."""
    with pytest.raises(ModelRangeError):
        kernel.tabulate_spectrum(lambda th: np.full((np.size(th), F.size), np.nan), F.size)
    with pytest.raises(ModelRangeError):
        kernel.tabulate_spectrum(lambda th: np.ones((np.size(th), 3)), F.size)


def test_kernel_rejects_receiver_beyond_table():
    """Receivers beyond the propagation table's range raise, never extrapolate."""
    prop = free_field()
    st = kernel.tabulate_spectrum(isotropic, F.size)
    pt = kernel.tabulate_propagation(100.0, 1.2, 1000.0, prop)
    with pytest.raises(ModelRangeError, match="beyond"):
        kernel.grid_levels(np.array([5000.0]), np.array([0.0]), 1.2, (0, 0, 100.0),
                           (1, 0, 0), (0, 0, 0), C, st, pt)


def test_supersonic_approach_rejected():
    """A source approaching a receiver at M >= 1 raises (the model is subsonic)."""
    prop = free_field()
    st = kernel.tabulate_spectrum(isotropic, F.size)
    pt = kernel.tabulate_propagation(100.0, 1.2, 2000.0, prop)
    with pytest.raises(ModelRangeError, match="speed of sound"):
        kernel.grid_levels(np.array([1000.0]), np.array([0.0]), 1.2, (0, 0, 100.0),
                           (1, 0, 0), (400.0, 0, 0), C, st, pt)


def _grass():
    return kernel.Propagation(f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                              impedance=lambda f: normalized_impedance(f, 200e3),
                              sound_speed=C, weighting=a_weighting(F))


def test_near_field_receiver_gets_the_level_at_the_far_field_distance():
    """Far-field clamp (kernel module docstring): a receiver 5 m from a static source at the
    receiver height is flagged near_field and gets exactly (1e-9 dB, exact model) the level of
    the receiver at 30 m in the same direction; the tabulated kernel agrees within the kernel
    tolerance 0.2 dB and is flat inside 30 m (float32 table, 1e-4 dB)."""
    prop = _grass()
    hs = hr = 1.2
    az = np.radians(130.0)
    dist = np.array([0.0, 1.0, 5.0, 29.0, 30.0, 45.0])
    rx, ry = dist * np.cos(az), dist * np.sin(az)
    axis = body_x_axis(0.0, 0.0, 0.0)
    ex = kernel.exact_levels(rx, ry, hr, (0.0, 0.0, hs), axis, (0, 0, 0), directive, prop,
                             far_field_distance=30.0)
    np.testing.assert_array_equal(ex.near_field, [True, True, True, True, False, False])
    np.testing.assert_allclose(ex.LA[2:4], ex.LA[4], atol=1e-9)
    assert np.all(np.isfinite(ex.LA))
    st = kernel.tabulate_spectrum(directive, F.size)
    pt = kernel.tabulate_propagation(hs, hr, 100.0, prop, far_field_distance=30.0)
    fast = kernel.grid_levels(rx, ry, hr, (0.0, 0.0, hs), axis, (0, 0, 0), C, st, pt,
                              far_field_distance=30.0)
    np.testing.assert_array_equal(fast.near_field, ex.near_field)
    assert np.max(np.abs(fast.LA[1:] - ex.LA[1:])) <= 0.2
    np.testing.assert_allclose(fast.LA[1:4], fast.LA[2], atol=1e-4)
    # reception time uses the true distance
    np.testing.assert_allclose(ex.r1[2], 5.0, rtol=1e-12)


def test_near_field_below_an_elevated_source():
    """Receiver 8.8 m below a source at 10 m (d = 0): evaluated as the receiver at direct
    distance 30 m at the same heights, d = (30^2 - 8.8^2)^0.5 (isotropic source, grass,
    ISO 9613-1, A-weighting); exact model 1e-9 dB."""
    prop = _grass()
    d30 = np.sqrt(30.0**2 - 8.8**2)
    ex = kernel.exact_levels(np.array([0.0, d30]), np.zeros(2), 1.2, (0.0, 0.0, 10.0),
                             (1.0, 0.0, 0.0), (0, 0, 0), isotropic, prop, far_field_distance=30.0)
    np.testing.assert_array_equal(ex.near_field, [True, False])
    np.testing.assert_allclose(ex.LA[0], ex.LA[1], atol=1e-9)


@pytest.mark.parametrize("hs", [0.0, 5.0, 300.0])
def test_far_field_clamp_leaves_far_receivers_unchanged(hs):
    """Receivers at r1 >= 60 m (2 R) have exactly the levels of the unclamped kernel (R = 1 m,
    the former behaviour), exact and tabulated model (bitwise); receivers at r1 >= 30 m
    exactly in the exact model; the clamped kernel still within 0.2 dB of the exact one."""
    prop = _grass()
    x, y = np.meshgrid(np.linspace(-300.0, 300.0, 61), np.linspace(-200.0, 200.0, 41))
    rx, ry = x.ravel() + 3.0, y.ravel() - 2.0
    pos = (0.0, 0.0, hs)
    axis = body_x_axis(0.0, np.radians(8.0), 0.0)
    vel = (80.0, 0.0, 5.0)
    d_max = np.hypot(rx, ry).max()
    st = kernel.tabulate_spectrum(directive, F.size)
    old = kernel.grid_levels(rx, ry, 1.2, pos, axis, vel, C, st,
                             kernel.tabulate_propagation(hs, 1.2, d_max, prop))
    new = kernel.grid_levels(rx, ry, 1.2, pos, axis, vel, C, st,
                             kernel.tabulate_propagation(hs, 1.2, d_max, prop,
                                                         far_field_distance=30.0),
                             far_field_distance=30.0)
    ex_old = kernel.exact_levels(rx, ry, 1.2, pos, axis, vel, directive, prop)
    ex_new = kernel.exact_levels(rx, ry, 1.2, pos, axis, vel, directive, prop,
                                 far_field_distance=30.0)
    r1 = np.hypot(np.hypot(rx, ry), hs - 1.2)
    far = r1 >= 60.0
    assert far.sum() > 2000 and ((~far).sum() > 3 or hs > 60.0)
    np.testing.assert_array_equal(new.LA[far], old.LA[far])
    np.testing.assert_array_equal(ex_new.LA[r1 >= 30.0], ex_old.LA[r1 >= 30.0])
    np.testing.assert_array_equal(new.near_field, r1 < 30.0)
    np.testing.assert_array_equal(new.r1, old.r1)
    assert np.max(np.abs(new.LA - ex_new.LA)) <= 0.2
    # the clamp only lowers levels near the source (the level falls with distance)
    assert np.all(ex_new.LA[~far] <= ex_old.LA[~far] + 1e-9)


def test_far_field_distance_rejects_bad_values():
    """far_field_distance below R_MIN (1 m) or non-finite raises ModelRangeError."""
    prop = free_field()
    for bad in (0.5, float("nan"), float("inf")):
        with pytest.raises(ModelRangeError, match="far_field_distance"):
            kernel.exact_levels(np.array([10.0]), np.array([0.0]), 1.2, (0, 0, 5.0), (1, 0, 0),
                                (0, 0, 0), isotropic, prop, far_field_distance=bad)
