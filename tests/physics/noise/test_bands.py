"""Base-10 one-third-octave bands (IEC 61260-1:2014 eqs. (2), (4), (5); ISO 266 labels).

References: IEC 61260-1:2014 (exact mid-band f_m = 1000 * 10^(n/10), edges
f_m * 10^(-+1/20)); ISO 266:1997 preferred frequencies 50 Hz .. 10 kHz (the 24 labels
of the project's default band set). Tolerances: 1e-12 relative (closed forms).
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import bands

ISO266_50_TO_10K = [
    50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800,
    1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000,
]  # fmt: skip


def test_default_bands_exact_and_nominal():
    """Default 50 Hz - 10 kHz: 24 bands, n = -13..10, f_m = 1000*10^(n/10) exactly,
    labels equal to the ISO 266 preferred frequencies, nominal within 1.3 % of exact."""
    f_exact, f_nominal = bands.third_octave_bands()
    n = np.arange(-13, 11)
    np.testing.assert_allclose(f_exact, 1000.0 * 10.0 ** (n / 10.0), rtol=1e-14)
    np.testing.assert_array_equal(f_nominal, ISO266_50_TO_10K)
    assert np.all(np.abs(f_nominal / f_exact - 1.0) < 0.013)
    assert f_exact[0] == pytest.approx(50.11872336, rel=1e-9)


def test_band_range_from_exact_or_nominal_limits():
    """f_min/f_max may be given as exact or nominal frequency; 63-8000 nominal gives 22 bands."""
    a = bands.third_octave_bands(63.0, 8000.0)
    b = bands.third_octave_bands(63.0957, 7943.28)
    assert a[0].size == 22
    np.testing.assert_array_equal(a[0], b[0])


def test_edges_and_sub_bands():
    """Edges: f_2/f_1 = 10^(1/10) and sqrt(f_1 f_2) = f_m; upper edge of a band = lower
    edge of the next. Sub-bands: n_sub geometric slice centres strictly inside the band,
    geometric mean equal to f_m, equal log spacing 1/(10 n_sub) decades; n_sub=1 gives f_m."""
    f_m, _ = bands.third_octave_bands()
    lo, hi = bands.band_edges(f_m)
    np.testing.assert_allclose(hi / lo, 10.0**0.1, rtol=1e-13)
    np.testing.assert_allclose(np.sqrt(lo * hi), f_m, rtol=1e-13)
    np.testing.assert_allclose(hi[:-1], lo[1:], rtol=1e-13)
    sub = bands.sub_band_frequencies(f_m, 5)
    assert sub.shape == (24, 5)
    assert np.all(sub > lo[:, None]) and np.all(sub < hi[:, None])
    np.testing.assert_allclose(np.exp(np.mean(np.log(sub), axis=1)), f_m, rtol=1e-13)
    np.testing.assert_allclose(np.diff(np.log10(sub), axis=1), 0.1 / 5, rtol=1e-10)
    np.testing.assert_allclose(bands.sub_band_frequencies(f_m, 1)[:, 0], f_m, rtol=1e-14)


@pytest.mark.parametrize("f_min, f_max", [(0.0, 1000.0), (1000.0, 500.0), (50.0, 1e6), (float("nan"), 100.0)])
def test_bad_band_range_raises(f_min, f_max):
    """Inverted, non-positive, non-finite or out-of-table (> 100 kHz) range -> ModelRangeError."""
    with pytest.raises(ModelRangeError):
        bands.third_octave_bands(f_min, f_max)


def test_bad_sub_band_count_raises():
    """n_sub < 1 -> ModelRangeError."""
    with pytest.raises(ModelRangeError):
        bands.sub_band_frequencies(1000.0, 0)
