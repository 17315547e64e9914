"""Noise metrics: SEL with Doppler compression, LA,max and its time, Lden (END)."""

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import metrics
from enoise.noise.kernel import LEVEL_FLOOR_DB


def test_sel_of_constant_level():
    """SEL of a steady 80 dB for 10 s of reception time is 90 dB (ISO 1996-1 def., 1e-9 dB);
    the same emission time with dt_r/dt_e = 0.5 gives 87 dB (Doppler-compressed exposure)."""
    m = metrics.GridMetrics(2)
    for k in range(100):
        m.update(0.1 * k, 0.1, np.array([80.0, 80.0]), np.array([340.0, 340.0]),
                 np.array([1.0, 0.5]), 340.0)
    np.testing.assert_allclose(m.SEL, [90.0, 90.0 - 10 * np.log10(2.0)], atol=1e-9)


def test_la_max_and_time():
    """LA,max is the largest sample; its time is emission time + r/c (exact)."""
    m = metrics.GridMetrics(1)
    for t, la in [(0.0, 60.0), (1.0, 75.0), (2.0, 70.0)]:
        m.update(t, 1.0, np.array([la]), np.array([680.0]), np.array([1.0]), 340.0)
    assert m.LA_max[0] == 75.0 and m.t_LA_max[0] == 3.0


def test_empty_metrics_are_floor_not_nan():
    """Before any step LA,max and SEL are the floor, never NaN/-inf."""
    m = metrics.GridMetrics(3)
    assert np.all(m.SEL == LEVEL_FLOOR_DB) and np.all(m.LA_max == LEVEL_FLOOR_DB)


def test_lden_hand_computation():
    """END Annex I Lden, hand computation (tolerance 1e-3 dB).

    SEL 90 dB, 10 day, 2 evening, 1 night movements:
    Ld = 90 + 10 lg 10 - 10 lg 43200 = 53.6452;  Le = 90 + 10 lg 2 - 10 lg 14400 = 51.4267;
    Ln = 90 + 0 - 10 lg 28800 = 45.4061;
    Lden = 10 lg[(12*10^5.36452 + 4*10^5.64267 + 8*10^5.54061)/24]
         = 10 lg[(2.77778e6 + 1.75694e6 + 2.77778e6)/24] = 10 lg(304687.5) = 54.8385.
    """
    assert float(metrics.period_level(90.0, 10, "day")) == pytest.approx(53.6452, abs=1e-3)
    assert float(metrics.period_level(90.0, 2, "evening")) == pytest.approx(51.4267, abs=1e-3)
    assert float(metrics.period_level(90.0, 1, "night")) == pytest.approx(45.4061, abs=1e-3)
    ld, le, ln = 53.6452, 51.4267, 45.4061
    hand = 10 * np.log10((12 * 10 ** (ld / 10) + 4 * 10 ** ((le + 5) / 10)
                          + 8 * 10 ** ((ln + 10) / 10)) / 24)
    assert hand == pytest.approx(54.8385, abs=1e-3)
    assert float(metrics.lden(90.0, 10, 2, 1)) == pytest.approx(54.8385, abs=1e-3)


def test_lden_bad_counts():
    """Negative, non-finite or all-zero counts -> ModelRangeError."""
    for counts in [(-1, 0, 0), (0, 0, 0), (np.nan, 1, 0)]:
        with pytest.raises(ModelRangeError):
            metrics.lden(80.0, *counts)


def test_level_at_reception_time():
    """Before first arrival: floor; between samples: linear in dB (exact)."""
    tr = np.array([1.0, 2.0, 3.0])
    la = np.array([50.0, 70.0, 60.0])
    assert metrics.level_at_reception_time(tr, la, 0.5) == LEVEL_FLOOR_DB
    assert metrics.level_at_reception_time(tr, la, 1.5) == 60.0
    assert metrics.level_at_reception_time(tr, la, 5.0) == 60.0


def test_copied_accumulators_keep_their_views():
    """A pickled copy (an FMU state is one, enoise_fmi.guard) of GridMetrics and
    EnergyMetrics: the named rows stay views of the copy's own ``rows``, so a kernel that
    updates ``rows`` in place updates what LA_max, t_LA_max, exposure and SEL report."""
    import pickle

    for acc in (metrics.GridMetrics(3), metrics.EnergyMetrics(3)):
        copy = pickle.loads(pickle.dumps(acc))
        copy.rows[0, 1] = 90.0
        copy.rows[1, 1] = 12.5
        copy.rows[2, 1] = 4.0
        first = copy.LA_max if isinstance(copy, metrics.GridMetrics) else copy.energy_max
        assert first[1] == 90.0 and copy.t_LA_max[1] == 12.5 and copy.exposure[1] == 4.0
        assert acc.rows[0, 1] != 90.0   # the original is untouched
