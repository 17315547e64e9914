"""F-16 installation terms of the F100 (enoise/engine/installation.py): inlet spillage drag.

Reference: the one-dimensional additive drag of the captured stream tube (Mattingly, Heiser &
Pratt, Aircraft Engine Design, 2nd ed., 2002, section 10.2) and its incompressible limit,
derived from Bernoulli and the momentum balance between free stream (0) and lip (1):

    D_add / (q0 A1) = (1 - A0/A1)^2          (M0 -> 0)
"""

import math

import pytest

from enoise.constants import P0, R_AIR, T0
from enoise.engine.installation import F16Installation



def airflow_for_capture_ratio(ratio, V0, inst):
    """Engine airflow [kg/s] whose free-stream tube area is ratio * capture area."""
    return ratio * inst.capture_area * P0 / (R_AIR * T0) * V0


@pytest.mark.parametrize("ratio", [0.2, 0.5, 0.8])
def test_spillage_drag_incompressible_limit(ratio):
    """At Mach 0.05 the additive drag equals q0 A1 (1 - A0/A1)^2 within 1 % (the
    compressibility correction is of order M0^2)."""
    inst = F16Installation()
    V0 = 0.05 * math.sqrt(1.4 * R_AIR * T0)
    W = airflow_for_capture_ratio(ratio, V0, inst)
    q0 = 0.5 * P0 / (R_AIR * T0) * V0 ** 2
    D = inst.spillage_drag(W, V0, P0, T0)
    expected = q0 * inst.capture_area * (1.0 - ratio) ** 2
    print(f"\nA0/A1 = {ratio}: D = {D:.3f} N, incompressible {expected:.3f} N")
    assert D == pytest.approx(expected, rel=0.01)


def test_spillage_drag_vanishes_at_full_capture_and_grows_with_spillage():
    """Zero when the engine swallows the whole capture stream tube (A0 >= A1, and at zero
    flight speed); at Mach 0.8 sea level strictly decreasing in A0/A1 and continuous at
    A0/A1 = 1 (drag below 1e-3 q0 A1 at A0/A1 = 0.999)."""
    inst = F16Installation()
    V0 = 0.8 * math.sqrt(1.4 * R_AIR * T0)
    q0A1 = 0.5 * P0 / (R_AIR * T0) * V0 ** 2 * inst.capture_area
    assert inst.spillage_drag(airflow_for_capture_ratio(1.2, V0, inst), V0, P0, T0) == 0.0
    assert inst.spillage_drag(80.0, 0.0, P0, T0) == 0.0
    D = [inst.spillage_drag(airflow_for_capture_ratio(r, V0, inst), V0, P0, T0)
         for r in (0.3, 0.5, 0.7, 0.9, 0.999)]
    print("\nMach 0.8 SL, D/(q0 A1) at A0/A1 = 0.3, 0.5, 0.7, 0.9, 0.999:",
          [round(d / q0A1, 4) for d in D])
    assert all(a > b for a, b in zip(D, D[1:]))
    assert D[-1] < 1e-3 * q0A1
