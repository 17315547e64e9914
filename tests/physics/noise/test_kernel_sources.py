"""Several sources on one propagation (enoise.noise.kernel.grid_source_levels) against the
exact model (exact_source_levels, and exact_levels source by source).

References: the exact model of the kernel module (every receiver and band evaluated
directly, the reference of the tabulated kernels), the additivity of mean-square pressures of
incoherent sources, and Fink's azimuthal dependence (Zorumski 1982 sec. 8.8: wing
cos^2 phi, fin sin^2 phi, flap (a + b cos phi)^2) for the azimuthal terms.
"""

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import kernel
from enoise.noise.delany_bazley import normalized_impedance
from enoise.noise.geometry import azimuth_cosine, body_x_axis, body_z_axis
from enoise.noise.iec61672_1 import a_weighting
from enoise.noise.iso9613_1 import absorption_coefficient
from tests.physics.noise.test_kernel import C, F, _grid, directive, isotropic


def grass():
    return kernel.Propagation(f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0),
                              impedance=lambda f: normalized_impedance(f, 200e3),
                              sound_speed=C, weighting=a_weighting(F))


def forward(theta):
    """A fan-like source: forward lobe, high-frequency peak, 30 dB weaker than `directive`."""
    shape = 0.05 + np.cos(0.5 * np.asarray(theta)) ** 4
    return 10.0 ** (10.0 - 0.3 * np.log10(F / 2500.0) ** 2)[None, :] * shape[:, None]


def tone(theta):
    """A band-jumping tone: all power in the band that holds 3150 Hz Doppler-shifted at
    M = 0.3 (steps between bands with theta), as the Heidmann tones are."""
    th = np.asarray(theta)
    out = np.zeros((th.size, F.size))
    f_obs = 3150.0 / (1.0 - 0.3 * np.cos(th))
    band = np.argmin(np.abs(np.log(F[None, :] / f_obs[:, None])), axis=1)
    out[np.arange(th.size), band] = 1e9
    return out


def airframe_spectrum(theta, cos_phi):
    """A Fink-like azimuth-dependent source, >= 0 for every phi: a flap
    (0.5 cos theta + sin theta cos phi)^2 plus a fin sin^2 phi."""
    base = 10.0 ** (9.0 - 0.5 * np.log10(F / 800.0) ** 2)[None, :]
    th = np.asarray(theta)[:, None]
    c = np.asarray(cos_phi)[:, None] if np.ndim(cos_phi) else cos_phi
    return base * ((0.5 * np.cos(th) + np.sin(th) * c) ** 2 + (1.0 - c * c))


def airframe_terms(source_index):
    return [(source_index, c, lambda th, c=c: airframe_spectrum(th, c))
            for c in kernel.AZIMUTH_NODES]


def _setup(hs):
    rx, ry = _grid()
    pos = (-250.0, 60.0, hs)
    att = (np.radians(20.0), np.radians(15.0), np.radians(-3.0))
    return rx, ry, pos, body_x_axis(*att), body_z_axis(*att), (80.0, -4.0, 21.0)


@pytest.mark.parametrize("hs", [0.0, 5.0, 30.0, 300.0, 1500.0])
def test_several_sources_match_exact(hs):
    """Per-source and total LA of the several-source kernel vs the exact model, grass,
    ISO 9613-1, A-weighting, a banked aircraft (phi = 20 deg): worst |delta LA| <= 0.2 dB
    (the tolerance of the single-source kernel), per source within 60 dB of the total."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(hs)
    terms = [(0, None, directive), (1, None, forward)] + airframe_terms(2)
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel, terms, 3, prop)
    st = kernel.tabulate_source_terms(terms, 3, F.size)
    pt = kernel.tabulate_propagation(hs, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    fast = kernel.grid_source_levels(rx, ry, 1.2, pos, ax, az, vel, C, st, pt, block=256)
    worst = np.max(np.abs(fast.LA - ex.LA))
    assert worst <= 0.2, f"worst |LA fast - exact| = {worst:.3f} dB"
    lf = 10 * np.log10(np.maximum(fast.energy, 1e-10))
    le = 10 * np.log10(np.maximum(ex.energy, 1e-10))
    for s in range(3):
        relevant = le[s] > ex.LA - 60.0
        w = np.max(np.abs(lf[s] - le[s])[relevant])
        assert w <= 0.2, f"source {s}: worst |delta| = {w:.3f} dB"
    np.testing.assert_allclose(fast.r1, ex.r1, rtol=1e-5)
    np.testing.assert_allclose(fast.doppler, ex.doppler, atol=1e-5)


@pytest.mark.parametrize("hs", [5.0, 300.0])
def test_band_jumping_tone(hs):
    """A tone that changes band with theta: away from the band changes (receivers whose theta
    is more than one node from a change) <= 0.2 dB against the exact model; at a change the
    kernel's level lies between the exact levels of the tone in either band (the kernel
    shares the tone's power between the two bands across one 0.5 deg node interval)."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(hs)
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel, [(0, None, tone)], 1, prop)
    st = kernel.tabulate_source_terms([(0, None, tone)], 1, F.size)
    pt = kernel.tabulate_propagation(hs, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    fast = kernel.grid_source_levels(rx, ry, 1.2, pos, ax, az, vel, C, st, pt)
    theta = kernel.exact_paths(rx, ry, 1.2, pos, ax, vel, prop).theta
    node = np.linspace(0.0, np.pi, 361)
    i = np.clip((theta / node[1]).astype(int), 0, 359)
    jump = np.argmax(tone(node[i]), axis=1) != np.argmax(tone(node[i + 1]), axis=1)
    assert 0 < jump.sum() < 0.1 * theta.size
    worst = np.max(np.abs(fast.LA - ex.LA)[~jump])
    assert worst <= 0.2, f"worst |LA fast - exact| away from band changes = {worst:.3f} dB"
    either = [kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel,
                                         [(0, None, lambda th, k=k: tone(node[i + k]))], 1, prop).LA
              for k in (0, 1)]
    lo, hi = np.minimum(*either), np.maximum(*either)
    assert np.all((fast.LA >= lo - 0.2) & (fast.LA <= hi + 0.2)), "level outside the two bands'"


def test_azimuth_terms_reproduce_the_quadratic():
    """Three terms at cos(phi) = -1, 0, 1 with the Lagrange weights reproduce a spectrum
    quadratic in cos(phi) exactly (1e-12) at any azimuth (exact_source_levels vs the source
    evaluated at each receiver's own phi)."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(300.0)
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel, airframe_terms(0), 1, prop)
    paths = kernel.exact_paths(rx, ry, 1.2, pos, ax, vel, prop)
    c = azimuth_cosine(pos, ax, az, rx, ry, np.full_like(rx, 1.2))
    direct = airframe_spectrum(paths.theta, c) * paths.factor
    np.testing.assert_allclose(ex.band_p2[0], direct, rtol=1e-12)


def test_exact_sources_add_and_match_single_source_model():
    """exact_source_levels: each source equals exact_levels of that source alone (1e-9 dB)
    and the total energy is the sum of the sources' (incoherent sources)."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(300.0)
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel,
                                    [(0, None, directive), (1, None, forward)], 2, prop)
    for s, fn in enumerate((directive, forward)):
        one = kernel.exact_levels(rx, ry, 1.2, pos, ax, vel, fn, prop)
        np.testing.assert_allclose(10 * np.log10(ex.energy[s]), one.LA, atol=1e-9)
        np.testing.assert_allclose(ex.band_p2[s], one.band_p2, rtol=1e-12)
    np.testing.assert_allclose(10 ** (ex.LA / 10), ex.energy.sum(axis=0), rtol=1e-12)


def test_single_source_agrees_with_grid_levels():
    """One isotropic and one directive source: grid_source_levels and grid_levels (dB
    interpolation) agree within 0.2 dB (both within 0.2 dB of the exact model)."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(30.0)
    pt = kernel.tabulate_propagation(30.0, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop)
    for fn in (isotropic, directive):
        old = kernel.grid_levels(rx, ry, 1.2, pos, ax, vel, C, kernel.tabulate_spectrum(fn, F.size), pt)
        new = kernel.grid_source_levels(rx, ry, 1.2, pos, ax, az, vel, C,
                                        kernel.tabulate_source_terms([(0, None, fn)], 1, F.size), pt)
        assert np.max(np.abs(new.LA - old.LA)) <= 0.2


def test_azimuth_cosine_of_fink():
    """cos phi: 1 straight below a wings-level aircraft, 0 abeam, -1 above; a 90 deg bank
    turns the flyover plane to the side (phi measured in the aircraft's symmetry plane)."""
    ax, az = body_x_axis(0.0, 0.0, 0.0), body_z_axis(0.0, 0.0, 0.0)
    np.testing.assert_allclose(az, (0.0, 0.0, -1.0), atol=1e-15)
    c = azimuth_cosine((0.0, 0.0, 100.0), ax, az, np.array([50.0, 50.0, 50.0]),
                       np.array([0.0, 100.0, 0.0]), np.array([0.0, 100.0, 200.0]))
    np.testing.assert_allclose(c, (1.0, 0.0, -1.0), atol=1e-12)
    az_bank = body_z_axis(math.pi / 2, 0.0, 0.0)       # right wing down: body z points to -y
    c = azimuth_cosine((0.0, 0.0, 100.0), ax, az_bank, np.array([0.0]), np.array([-100.0]),
                       np.array([100.0]))
    np.testing.assert_allclose(c, (1.0,), atol=1e-12)


def test_total_table_bounds_every_azimuth():
    """SourceTerms.total_table: the dB bound of the summed sources is >= the sum for
    phi = 0, 30, ..., 180 deg at every node and band."""
    terms = [(0, None, directive)] + airframe_terms(1)
    st = kernel.tabulate_source_terms(terms, 2, F.size)
    bound = st.total_table().level.astype(float)
    theta = np.linspace(0.0, np.pi, 361)
    for phi in np.radians(np.arange(0.0, 181.0, 30.0)):
        total = directive(theta) + airframe_spectrum(theta, math.cos(phi))
        assert np.all(10 * np.log10(total / kernel.P_REF**2) <= bound + 1e-3)


def test_bad_terms_are_refused():
    with pytest.raises(ModelRangeError, match="source index"):
        kernel.tabulate_source_terms([(1, None, isotropic)], 1, F.size)
    with pytest.raises(ModelRangeError, match="azimuth node"):
        kernel.tabulate_source_terms([(0, 0.5, isotropic)], 1, F.size)
    with pytest.raises(ModelRangeError, match="each cos"):
        kernel.tabulate_source_terms([(0, 1.0, isotropic)], 1, F.size)
    with pytest.raises(ModelRangeError, match="negative"):
        kernel.tabulate_source_terms([(0, None, lambda th: -isotropic(th))], 1, F.size)


def _table_interpolated(table, k):
    """Term k of a source table as a spectrum function: mean-square pressure linear in
    emission angle between the table's nodes (written out here, independent of the kernel)."""
    def spectrum(theta):
        x = np.clip((np.asarray(theta, dtype=float) - table.theta0) / table.dtheta, 0.0,
                    table.power.shape[1] - 1.0)
        i = np.minimum(x.astype(int), table.power.shape[1] - 2)
        w = (x - i)[:, None]
        return table.power[k, i] * (1.0 - w) + table.power[k, i + 1] * w
    return spectrum


@pytest.mark.parametrize("hs, ground", [(0.0, True), (30.0, True), (300.0, True),
                                        (1500.0, True), (300.0, False)])
def test_table_source_levels_equal_the_exact_model_with_the_tables_spectra(hs, ground):
    """The compiled observer evaluation (kernel.table_source_levels) against the numpy exact
    model (exact_source_levels) given the same table spectra, for every receiver of the test
    grid (near the source, overhead, far), three sources (one azimuth-dependent), grass or no
    ground, a banked aircraft: band mean-square pressures within 1e-12 relative (the same
    formulas, summed in another order), LA within 1e-9 dB, r1, Doppler factor and near-field
    flags equal."""
    prop = grass() if ground else kernel.Propagation(
        f=F, alpha=absorption_coefficient(F, 288.15, 101325.0, 70.0), impedance=None,
        sound_speed=C, weighting=a_weighting(F))
    rx, ry, pos, ax, az, vel = _setup(hs)
    terms = [(0, None, directive), (1, None, forward)] + airframe_terms(2)
    table = kernel.tabulate_source_terms(terms, 3, F.size)
    table_terms = [(s, c, _table_interpolated(table, k))
                   for k, (s, c) in enumerate(zip(table.source, table.azimuth))]
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel, table_terms, 3, prop,
                                    far_field_distance=100.0)
    fast = kernel.table_source_levels(rx, ry, 1.2, pos, ax, az, vel, table, prop,
                                      far_field_distance=100.0)
    scale = ex.band_p2.max(axis=2, keepdims=True)
    assert np.max(np.abs(fast.band_p2 - ex.band_p2) / np.where(scale > 0, scale, 1.0)) < 1e-12
    assert np.max(np.abs(fast.LA - ex.LA)) < 1e-9
    np.testing.assert_allclose(fast.energy, ex.energy, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(fast.r1, ex.r1, rtol=1e-15)
    np.testing.assert_allclose(fast.doppler, ex.doppler, rtol=1e-14)
    np.testing.assert_array_equal(fast.near_field, ex.near_field)
    assert ex.near_field.any() or hs > 100.0   # the near-field clamp is exercised


def test_table_source_levels_refuse_a_supersonic_approach():
    """A source approaching a receiver at the speed of sound (Doppler factor <= 0) is refused,
    as by the exact model."""
    prop = grass()
    rx, ry, pos, ax, az, _ = _setup(300.0)
    table = kernel.tabulate_source_terms([(0, None, directive)], 1, F.size)
    with pytest.raises(ModelRangeError, match="speed of sound"):
        kernel.table_source_levels(rx, ry, 1.2, pos, ax, az, (2.0 * C, 0.0, 0.0), table, prop)
