"""The turn procedure flown in time (enoise.flight.simulation, procedure "turn").

Reference: analytical steady coordinated level turn: ground track a circle of radius
V^2 / a_c (500 m at 70 m/s, 2294 m at 150 m/s, 6373 m at 250 m/s for a_c = 1 g), constant
height; tolerance 1 % on the radius, 1 m on the height over 30 s.
"""

import math

import numpy as np
import pytest

from enoise.atmosphere import G0
from enoise.flight.simulation import F16Model, F16Parameters


def circle_radius(x, y):
    """Least-squares circle through the points (Kasa fit)."""
    A = np.c_[2 * x, 2 * y, np.ones_like(x)]
    c = np.linalg.lstsq(A, x**2 + y**2, rcond=None)[0]
    return math.sqrt(c[2] + c[0] ** 2 + c[1] ** 2)


@pytest.mark.parametrize("aero_model", ["hifi", "lofi"])
@pytest.mark.parametrize("V,radius", [(70.0, 500.0), (150.0, 2294.0), (250.0, 6373.0)])
def test_turn_track_radius(aero_model, V, radius):
    """1 g turn at 1500 m: the simulated ground track over 30 s is a circle of radius V^2/g
    within 1 % (and the rounded figure above within 1 %), height held within 1 m, lift-vector
    bank of the trim 45 deg within 0.5 deg."""
    m = F16Model(F16Parameters(aero_model=aero_model, procedure="turn", h0=1500.0, V_t0=V,
                               a_c=G0, t_max=30.0))
    xs, ys, hs = [], [], []
    n = 0
    while not m.finished:
        m.step(n * 0.1, 0.1)
        n += 1
        o = m.outputs()
        xs.append(o["x"]), ys.append(o["y"]), hs.append(o["h"])
    R = circle_radius(np.array(xs), np.array(ys))
    assert R == pytest.approx(V**2 / G0, rel=0.01)
    assert R == pytest.approx(radius, rel=0.01)
    assert np.max(np.abs(np.array(hs) - 1500.0)) < 1.0
    assert math.degrees(m.trim.bank_wind) == pytest.approx(45.0, abs=0.5)
