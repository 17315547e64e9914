"""SAE ARP 866A band absorption against its published tables.

References (typed in below):
- ISO 3891:1978 Annex A, Tables 9 (70 % RH) and 10 (80 % RH): the ARP 866A coefficient
  in dB/100 m for the 24 bands 50 Hz-10 kHz at -10..40 degC, printed to 0.1. Transcription
  read from the public repository jmrplens/phonometry, tests/aircraft/iso3891_tables_data.py
  (TABLE_9, TABLE_10).
- ECAC Doc 29 (3rd ed.) Vol. 2, Table D-3b: 1000 Hz band, 10 degC, 80 %, 1000 ft:
  1.337 dB (quoted in the same repository, tests/aircraft/test_aircraft_atmospheric_absorption.py).
Tolerances: Table 10, every cell within half a printed unit (0.05 dB/100 m). Table 9, every
cell within one printed unit and at least 249 of 264 within half a unit: the transcription
notes 7 cells printed one unit above Table 10 where humidity cannot matter (eta = 0.200 at
both humidities) plus 8 cells within 0.014 of a rounding boundary.
Comparison with ISO 9613-1 (different method: pure tone at exact mid-band vs ARP 866A
band values at f0): ratio 0.8..1.45 from 500 Hz to 4 kHz and < 1 dB/km apart below
500 Hz, at 0-30 degC and 50-80 % RH (see the test).
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import bands, iso9613_1, sae_arp866a

BANDS = (
    50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800,
    1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000,
)  # fmt: skip
TEMPERATURES_C = (-10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0)

# ISO 3891:1978 Annex A Table 9, 70 % RH, dB/100 m; rows = BANDS, columns = TEMPERATURES_C
TABLE_9 = (
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.1, 0.1, 0.1, 0.2),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.1, 0.2, 0.2, 0.2),
    (0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.2, 0.2),
    (0.3, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.3, 0.3, 0.3),
    (0.4, 0.3, 0.2, 0.2, 0.2, 0.2, 0.3, 0.3, 0.3, 0.4, 0.4),
    (0.6, 0.4, 0.3, 0.3, 0.3, 0.3, 0.3, 0.4, 0.4, 0.4, 0.5),
    (0.8, 0.6, 0.4, 0.4, 0.4, 0.4, 0.4, 0.5, 0.5, 0.6, 0.6),
    (1.1, 0.8, 0.6, 0.5, 0.4, 0.5, 0.5, 0.6, 0.7, 0.7, 0.8),
    (1.5, 1.1, 0.9, 0.7, 0.6, 0.6, 0.7, 0.7, 0.8, 0.9, 1.0),
    (2.1, 1.7, 1.2, 0.9, 0.8, 0.8, 0.9, 1.0, 1.0, 1.1, 1.3),
    (2.9, 2.3, 1.8, 1.3, 1.0, 1.0, 1.1, 1.2, 1.3, 1.4, 1.6),
    (3.7, 3.2, 2.5, 1.9, 1.5, 1.3, 1.4, 1.5, 1.7, 1.8, 2.0),
    (4.6, 4.4, 3.5, 2.7, 2.1, 1.8, 1.8, 1.9, 2.1, 2.3, 2.5),
    (5.7, 6.3, 5.1, 4.0, 3.1, 2.5, 2.3, 2.5, 2.7, 3.0, 3.3),
    (6.3, 7.3, 6.0, 4.7, 3.7, 3.0, 2.7, 2.9, 3.1, 3.4, 3.7),
    (7.5, 9.3, 8.2, 6.6, 5.2, 4.2, 3.6, 3.6, 4.0, 4.3, 4.7),
    (8.8, 11.8, 11.6, 9.5, 7.6, 6.1, 5.1, 4.9, 5.2, 5.7, 6.2),
    (10.2, 14.8, 16.4, 13.7, 11.1, 9.0, 7.4, 6.8, 6.8, 7.4, 8.1),
)

# ISO 3891:1978 Annex A Table 10, 80 % RH, dB/100 m
TABLE_10 = (
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2),
    (0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2),
    (0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.2, 0.2),
    (0.2, 0.2, 0.1, 0.2, 0.2, 0.2, 0.2, 0.2, 0.3, 0.3, 0.3),
    (0.3, 0.2, 0.2, 0.2, 0.2, 0.2, 0.3, 0.3, 0.3, 0.3, 0.4),
    (0.5, 0.3, 0.3, 0.2, 0.3, 0.3, 0.3, 0.4, 0.4, 0.4, 0.5),
    (0.7, 0.5, 0.4, 0.3, 0.3, 0.4, 0.4, 0.5, 0.5, 0.6, 0.6),
    (1.0, 0.7, 0.5, 0.4, 0.4, 0.5, 0.5, 0.6, 0.6, 0.7, 0.8),
    (1.3, 1.0, 0.7, 0.6, 0.6, 0.6, 0.7, 0.7, 0.8, 0.9, 1.0),
    (1.9, 1.5, 1.1, 0.8, 0.7, 0.8, 0.9, 0.9, 1.0, 1.1, 1.3),
    (2.6, 2.0, 1.5, 1.1, 1.0, 1.0, 1.1, 1.2, 1.3, 1.4, 1.6),
    (3.6, 2.9, 2.2, 1.6, 1.3, 1.3, 1.4, 1.5, 1.7, 1.8, 2.0),
    (4.7, 4.0, 3.1, 2.4, 1.9, 1.7, 1.8, 1.9, 2.1, 2.3, 2.5),
    (5.9, 5.6, 4.5, 3.4, 2.7, 2.3, 2.3, 2.5, 2.7, 3.0, 3.3),
    (6.6, 6.6, 5.3, 4.1, 3.2, 2.7, 2.6, 2.8, 3.1, 3.4, 3.7),
    (8.1, 9.1, 7.4, 5.9, 4.6, 3.7, 3.4, 3.6, 4.0, 4.3, 4.7),
    (9.8, 12.0, 10.4, 8.4, 6.7, 5.4, 4.8, 4.8, 5.2, 5.7, 6.2),
    (11.5, 15.3, 14.8, 12.2, 9.8, 7.8, 6.7, 6.4, 6.8, 7.4, 8.1),
)


def _table(rh, interpolation="quadratic"):
    f = np.array(BANDS, dtype=float)[:, None]
    T = np.array(TEMPERATURES_C)[None, :] + 273.15
    return 100.0 * sae_arp866a.absorption_coefficient(f, T, rh, interpolation)  # dB/100 m


def test_iso3891_table_10_every_cell():
    """ISO 3891 Table 10 (80 %): all 264 cells within 0.05 dB/100 m (half a printed unit)."""
    with np.errstate(all="raise"):
        computed = _table(80.0)
    delta = np.abs(computed - np.array(TABLE_10))
    worst = np.unravel_index(np.argmax(delta), delta.shape)
    assert np.max(delta) <= 0.05 + 1e-9, (BANDS[worst[0]], TEMPERATURES_C[worst[1]], computed[worst])


def test_iso3891_table_9():
    """ISO 3891 Table 9 (70 %): every cell within 0.1 dB/100 m, >= 249 of 264 within 0.05."""
    delta = np.abs(_table(70.0) - np.array(TABLE_9))
    assert np.max(delta) <= 0.1 + 1e-9
    assert np.count_nonzero(delta <= 0.05 + 1e-9) >= 249


def test_ecac_doc29_value_and_exact_band_frequencies():
    """ECAC Doc 29 Table D-3b: 1 kHz, 10 degC, 80 %, 304.8 m -> 1.337 dB (+-0.0005).
    Exact mid-band frequencies name the same bands as the nominal ones."""
    a = float(sae_arp866a.absorption_coefficient(1000.0, 283.15, 80.0))
    assert a * 304.8 == pytest.approx(1.337, abs=5e-4)
    f_exact, f_nominal = bands.third_octave_bands()
    np.testing.assert_array_equal(
        sae_arp866a.absorption_coefficient(f_exact, 288.15, 70.0),
        sae_arp866a.absorption_coefficient(f_nominal, 288.15, 70.0),
    )
    np.testing.assert_array_equal(sae_arp866a.evaluation_frequency(f_exact[-4:]), [4500.0, 5600.0, 7100.0, 9000.0])


def test_eta_table_nodes_and_interpolations():
    """eta reproduces the table at its nodes (both interpolations), is 0.200 from 6.5 on,
    and the quadratic between nodes lies on the parabola through three neighbours."""
    x, y = sae_arp866a.eta_table()
    np.testing.assert_allclose(sae_arp866a.eta(x), y, atol=1e-12)
    np.testing.assert_allclose(sae_arp866a.eta(x, "linear"), y, atol=1e-12)
    assert float(sae_arp866a.eta(8.0)) == 0.2 and float(sae_arp866a.eta(50.0)) == 0.2
    d = 2.4  # between 2.30 and 2.50 -> parabola through 2.00, 2.30, 2.50
    px, py = (2.0, 2.3, 2.5), (0.570, 0.495, 0.450)
    expected = np.polyval(np.polyfit(px, py, 2), d)
    assert float(sae_arp866a.eta(d)) == pytest.approx(expected, abs=1e-12)


def test_dry_air_is_classical_term_only():
    """RH = 0: delta = 0, eta = 0, alpha = the classical term of A.2 (1e-12 relative)."""
    a = float(sae_arp866a.absorption_coefficient(2000.0, 293.15, 0.0))
    assert a * 100.0 == pytest.approx(10.0 ** (2.05 * np.log10(2.0) + 1.1394e-3 * 20.0 - 1.916984), rel=1e-12)


def test_against_iso9613_1():
    """ARP 866A (band values at f0) vs ISO 9613-1 (pure tone at exact f_m, 101.325 kPa)
    at 0-30 degC, 50-80 % RH: ratio within 0.8..1.45 from 500 Hz to 4 kHz (seen
    0.86..1.39) and |difference| < 1 dB/km from 50 to 400 Hz (seen 0.72 dB/km; the
    ratio there reaches 8.7 because ARP 866A's classical term is larger than ISO's at
    low frequency in warm humid air). The methods differ by design (ARP 866A predates
    the relaxation model of ISO 9613-1 and applies its band correction through f0),
    so this is a bound on a known difference, not a conformance test."""
    f_exact, f_nominal = bands.third_octave_bands(50.0, 10000.0)
    mid = (f_nominal >= 500.0) & (f_nominal <= 4000.0)
    low = f_nominal <= 400.0
    for t_c in (0.0, 10.0, 20.0, 30.0):
        for rh in (50.0, 70.0, 80.0):
            arp = sae_arp866a.absorption_coefficient(f_nominal, t_c + 273.15, rh)
            iso = iso9613_1.absorption_coefficient(f_exact, t_c + 273.15, 101325.0, rh)
            ratio = arp[mid] / iso[mid]
            assert np.all((ratio > 0.8) & (ratio < 1.45)), (t_c, rh, ratio)
            assert np.all(np.abs(arp[low] - iso[low]) * 1e3 < 1.0), (t_c, rh)


@pytest.mark.parametrize(
    "f, T, rh",
    [
        (40.0, 288.15, 70.0),  # band below the table
        (12500.0, 288.15, 70.0),  # band above the table
        (1000.0, 262.0, 70.0),  # below -10 degC
        (1000.0, 314.0, 70.0),  # above 40 degC
        (1000.0, 288.15, 101.0),
        (1000.0, 288.15, -1.0),
        (1000.0, float("nan"), 70.0),
    ],
)
def test_outside_range_raises(f, T, rh):
    """Outside the 24 bands, -10..40 degC or 0..100 % (or non-finite) -> ModelRangeError."""
    with pytest.raises(ModelRangeError):
        sae_arp866a.absorption_coefficient(f, T, rh)


def test_fitted_range_warnings():
    """Soft limits (fitted 2..30 degC, 30..90 %): 15 degC / 70 % clean; -5 degC / 95 % two warnings."""
    assert sae_arp866a.absorption_warnings(288.15, 70.0) == []
    assert len(sae_arp866a.absorption_warnings(268.15, 95.0)) == 2
