"""Energy sums of a traffic mix (enoise.ops.energy, enoise.noise.metrics dnl/lnight) against
hand-computed cases, and the lateral sub-tracks (enoise.ops.dispersion) against ECAC Doc 29
vol. 2 Appendix C, Table C-1.

Hand computations (SEL = 90 dB, 10 lg 86400 = 49.3651, 10 lg 28800 = 44.5939,
10 lg 43200 = 46.3548, 10 lg 14400 = 41.5836):
- one day movement: Lden = DNL = 90 - 49.3651 = 40.6349 dB, Lday = 43.6452, Lnight floor;
- N = 10 day movements: + 10 dB;
- one evening movement: Lden = 40.6349 + 5 = 45.6349 (END 5 dB); DNL = 40.6349 +
  10 lg(0.75 + 0.25 x 10) = 45.7536 (three quarters before 22 h, one after);
- one night movement: Lden = DNL = 50.6349 (10 dB), Lnight = 90 - 44.5939 = 45.4061;
- two flights of 90 and 80 dB, one day movement each: 10 lg(10^9 + 10^8) - 49.3651 = 41.0488.
Tolerance 1e-4 dB (rounding of the hand values).
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.noise.metrics import dnl, lden, lnight
from enoise.ops.dispersion import subtracks
from enoise.ops.energy import Contribution, exposure

SEL = np.array([90.0])


def levels(*contributions):
    return {k: float(v[0]) for k, v in exposure(contributions).levels().items()}


def test_one_event_in_the_day():
    out = levels(Contribution(SEL, n_day=1))
    assert out["Lden"] == pytest.approx(40.6349, abs=1e-4)
    assert out["DNL"] == pytest.approx(40.6349, abs=1e-4)
    assert out["Lday"] == pytest.approx(43.6452, abs=1e-4)
    assert out["Lnight"] == -100.0


def test_n_events_add_ten_lg_n():
    out = levels(Contribution(SEL, n_day=10))
    assert out["Lden"] == pytest.approx(50.6349, abs=1e-4)
    split = levels(*[Contribution(SEL, n_day=1) for _ in range(10)])
    assert split["Lden"] == pytest.approx(out["Lden"], abs=1e-12)


def test_evening_and_night_penalties():
    ev = levels(Contribution(SEL, n_evening=1))
    assert ev["Lden"] == pytest.approx(45.6349, abs=1e-4)
    assert ev["DNL"] == pytest.approx(45.7536, abs=1e-4)
    assert ev["Levening"] == pytest.approx(90 - 41.5836, abs=1e-4)
    night = levels(Contribution(SEL, n_night=1))
    assert night["Lden"] == pytest.approx(50.6349, abs=1e-4)
    assert night["DNL"] == pytest.approx(50.6349, abs=1e-4)
    assert night["Lnight"] == pytest.approx(45.4061, abs=1e-4)


def test_two_flights_and_weights():
    out = levels(Contribution(SEL, n_day=1), Contribution(np.array([80.0]), n_day=1))
    assert out["Lden"] == pytest.approx(41.0488, abs=1e-4)
    halves = levels(Contribution(SEL, n_day=2, weight=0.5))
    assert halves["Lden"] == pytest.approx(40.6349, abs=1e-4)


def test_single_flight_equals_the_metric_functions():
    sel = np.array([70.0, 85.5, 101.0])
    out = exposure([Contribution(sel, 12, 3, 2)]).levels()
    np.testing.assert_allclose(out["Lden"], lden(sel, 12, 3, 2), atol=1e-10)
    np.testing.assert_allclose(out["DNL"], dnl(sel, 12, 3, 2), atol=1e-10)
    np.testing.assert_allclose(out["Lnight"], lnight(sel, 2), atol=1e-10)


@pytest.mark.parametrize("n,table_c1", [
    (5, [1.00, 2.00]), (7, [0.71, 1.43, 2.14]), (9, [0.56, 1.11, 1.67, 2.22]),
    (11, [0.45, 0.91, 1.36, 1.82, 2.27]), (13, [0.38, 0.77, 1.15, 1.54, 1.92, 2.31])])
def test_subtrack_locations_of_doc29_table_c1(n, table_c1):
    offsets, weights = subtracks(100.0, n)
    np.testing.assert_allclose(offsets[n // 2 + 1:] / 100.0, table_c1, atol=0.005)
    np.testing.assert_allclose(offsets, -offsets[::-1], atol=1e-12)
    assert weights.sum() == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(weights, weights[::-1], atol=1e-15)
    # the discrete spread keeps the Gaussian's standard deviation within 8 % (the swathe is
    # cut at +-2.5 S and each strip is lumped at its centre)
    assert np.sqrt(np.sum(weights * offsets ** 2)) == pytest.approx(100.0, rel=0.08)


def test_no_dispersion_and_bad_counts():
    offsets, weights = subtracks(0.0, 7)
    assert offsets.tolist() == [0.0] and weights.tolist() == [1.0]
    with pytest.raises(ValueError, match="odd integer"):
        subtracks(100.0, 4)
