"""Constant-area mixer of the F100 (enoise/engine/mixer.py, impulse balance).

References: conservation of mass and impulse in a constant-area duct and its incompressible
limit (Borda-Carnot mixing loss), e.g. Mattingly, Elements of Propulsion, 2006, the
constant-area mixer of the mixed-flow turbofan.
"""

import math

import pytest

from enoise.engine.combustor import mix_s
from enoise.engine.gas_properties import R_s, gamma_s
from enoise.engine.mixer import (constant_area_mixer_s, flow_function_s, mixed_out_mach_s,
                                 static_pressure_s)


def stream(A, Pt, Tt, Ps, far=0.0):
    g, R = gamma_s(Tt, far), R_s(far)
    M = math.sqrt(2.0 / (g - 1.0) * ((Pt / Ps) ** ((g - 1.0) / g) - 1.0))
    return A * Pt * flow_function_s(M, g, R) / math.sqrt(Tt), M


@pytest.mark.parametrize("M", [0.05, 0.3, 0.7, 0.95])
def test_mixed_out_mach_inverts_the_impulse_function(M):
    """mixed_out_mach_s returns the Mach number of the stream it was given (1e-12)."""
    g, R, Tt, Pt, A = 1.38, 287.05, 700.0, 2e5, 0.2
    Ps = static_pressure_s(Pt, M, g)
    W = A * Pt * flow_function_s(M, g, R) / math.sqrt(Tt)
    assert mixed_out_mach_s(W, Tt, Ps * A * (1 + g * M * M), g, R) == pytest.approx(M, abs=1e-12)


def test_identical_streams_mix_without_loss():
    """Two streams at the same Pt, Tt and static pressure: Pt6 = Pt (1e-9), M6 = M (1e-9)."""
    Pt, Tt, Ps = 3.0e5, 400.0, 2.8e5
    W1, M1 = stream(0.1, Pt, Tt, Ps)
    W2, _ = stream(0.3, Pt, Tt, Ps)
    W6, Tt6, far6 = mix_s(W1, Tt, 0.0, W2, Tt, 0.0)
    Pt6, M6 = constant_area_mixer_s(0.1, Pt, Tt, 0.3, Pt, Tt, 0.0, Ps, W6, Tt6, far6)
    assert Pt6 == pytest.approx(Pt, rel=1e-9)
    assert M6 == pytest.approx(M1, rel=1e-9)


def test_incompressible_limit_borda_carnot_loss():
    """Low-speed streams of equal temperature (Mach 0.06 and 0.03, equal areas A): the loss
    of total pressure against the mass-weighted mean equals the incompressible one,
    [p + rho/2 sum(V^3)/sum(V)] - [p6 + rho/2 V6^2] with V6 = mean V and
    p6 = p + rho (V1^2 + V2^2)/2 - rho V6^2 (momentum), within 2 % (compressibility
    corrections are O(M^2))."""
    Tt, Ps, A = 300.0, 1.0e5, 0.1
    g, R = gamma_s(Tt, 0.0), R_s(0.0)
    Pts = [static_pressure_s(1.0, M, g) ** -1 * Ps for M in (0.06, 0.03)]
    (W1, M1), (W2, M2) = stream(A, Pts[0], Tt, Ps), stream(A, Pts[1], Tt, Ps)
    W6, Tt6, far6 = mix_s(W1, Tt, 0.0, W2, Tt, 0.0)
    Pt6, _ = constant_area_mixer_s(A, Pts[0], Tt, A, Pts[1], Tt, 0.0, Ps, W6, Tt6, far6)
    loss = (W1 * Pts[0] + W2 * Pts[1]) / W6 - Pt6
    rho = Ps / (R * Tt)
    V1, V2 = W1 / (rho * A), W2 / (rho * A)
    V6 = (V1 + V2) / 2.0
    p6 = Ps + rho * (V1 ** 2 + V2 ** 2) / 2.0 - rho * V6 ** 2
    loss_incompressible = (Ps + 0.5 * rho * (V1 ** 3 + V2 ** 3) / (V1 + V2)) - (p6 + 0.5 * rho * V6 ** 2)
    print(f"\nmixing loss {loss:.3f} Pa, incompressible {loss_incompressible:.3f} Pa")
    assert loss == pytest.approx(loss_incompressible, rel=0.02)


def test_choked_entry_is_continuous_at_the_critical_pressure():
    """Below the bypass stream's critical pressure its entry is choked (M = 1 at p*): the
    mixed-out total pressure is continuous across Ps = p* (1e-6 relative)."""
    Pt16, Tt16, Pt5, Tt5, far5 = 2.0e5, 320.0, 1.2e5, 700.0, 0.015
    g = gamma_s(Tt16, 0.0)
    p_star = Pt16 * (0.5 * (g + 1.0)) ** (-g / (g - 1.0))
    out = []
    for Ps in (p_star * (1 + 1e-9), p_star * (1 - 1e-9)):
        W16, _ = stream(0.1, Pt16, Tt16, max(Ps, p_star))
        W5, _ = stream(0.2, Pt5, Tt5, Ps, far5)
        W6, Tt6, far6 = mix_s(W16, Tt16, 0.0, W5, Tt5, far5)
        out.append(constant_area_mixer_s(0.1, Pt16, Tt16, 0.2, Pt5, Tt5, far5, Ps, W6, Tt6, far6)[0])
    assert out[0] == pytest.approx(out[1], rel=1e-6)
