"""The reference study's level-flight findings (NLR E-NoiSE, ICAS 2010, section 2), from the
library: trimmed flight (enoise.flight.trim), the F100 at the trim thrust
(enoise.engine.engine.F100Engine.match_thrust) and the jet noise of a steady straight pass
(enoise.noise.model.NoiseModel), 1500 m, 11190 kg, ISA.

Findings checked, each with the study's statement and our tolerance:

- section 2.1, figure 6: the thrust for straight level flight is least near V_t = 150 m/s
  (near the maximum lift-to-drag ratio, alpha about 4 deg, figure 5): of 70, 100, 150, 200,
  250 m/s, 150 m/s needs the least thrust;
- section 2.1, figures 9-10: the lowest LA,max is found near 150 m/s and LA,max differs by
  up to about 10 dB(A) across the speeds: our spread over 100-250 m/s beside the track is
  asserted to lie between 5 and 15 dB(A) (the printed figure is what we get);
- section 2.2: a 1 g level coordinated turn has a bank of about 45 deg and a radius of
  V_t^2 / a_c, 500 m at 70 m/s and 6373 m at 250 m/s (the trim's kinematic radius within
  0.5 %, the wind-axis bank within 0.1 deg of atan(a_c / g) = 45 deg).
"""

import math

import numpy as np
import pytest

from enoise.atmosphere import G0, Atmosphere
from enoise.engine.engine import F100Engine
from enoise.flight.airframe import f16_airframe
from enoise.flight.trim import trim_level, trim_turn
from enoise.flight.vehicle import build_vehicle
from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import ReceiverGrid

H = 1500.0
SPEEDS = (70.0, 100.0, 150.0, 200.0, 250.0)


@pytest.fixture(scope="module")
def vehicle():
    return build_vehicle("hifi", f16_airframe(11190.0, "scaled"))


@pytest.fixture(scope="module")
def trims(vehicle):
    return {v: trim_level(vehicle, Atmosphere(), H, v) for v in SPEEDS}


def test_least_thrust_near_150_m_s(trims):
    """Figure 6: the level-flight thrust is least at 150 m/s among 70-250 m/s, where alpha is
    near the maximum-L/D angle of figure 5 (3-5 deg)."""
    thrust = {v: tr.thrust for v, tr in trims.items()}
    print("level thrust [kN]: " + ", ".join(f"{v:.0f} m/s {t / 1e3:.1f}" for v, t in thrust.items()))
    assert min(thrust, key=thrust.get) == 150.0
    assert 3.0 < math.degrees(trims[150.0].alpha) < 5.0


def steady_pass(trim, engine_out, grid, dx=50.0, half_length=12000.0):
    """A straight pass along y = 0 at H of a source with a fixed jet; the grid's LA_max."""
    model = NoiseModel(NoiseParameters(grid=grid, f_min=50.0, f_max=10000.0, n_sub=4,
                                      sources=("jet_mixing",)))
    jet = JetState(engine_out.jet_velocity, engine_out.jet_T_total, engine_out.jet_T_static,
                   engine_out.jet_density, engine_out.jet_area)
    atm = Atmosphere()
    T, p, _, a = (float(np.asarray(v)) for v in atm.state(H))
    V = trim.V_t
    dt = dx / V
    n = int(2 * half_length / dx) + 1
    for k in range(n):
        src = SourceState(x=-half_length + k * dx, y=0.0, h=H, vx=V, vy=0.0, vh=0.0, phi=0.0,
                          theta=trim.theta, psi=0.0, Mach=V / a, p_amb=p, T_amb=T)
        model.step(k * dt + dt, dt, src, jet)
    return model.result()


def test_lowest_la_max_near_150_m_s_and_spread_of_about_10_dB(trims):
    """Figures 9-10: LA,max across the track (x = 0, y = 0..6 km) of a steady pass at each
    speed, the F100 at each trim's thrust: lowest at 150 m/s (at every lateral distance up to
    3 km), louder at 70 m/s than at 150 m/s, and a spread over 100-250 m/s of 5-15 dB(A)
    (the study: up to 10 dB(A))."""
    engine = F100Engine()
    atm = Atmosphere()
    T, p, _, a = (float(np.asarray(v)) for v in atm.state(H))
    grid = ReceiverGrid(-50.0, 50.0, 0.0, 6000.0, 100.0, 1.2)
    la = {}
    for v, tr in trims.items():
        out = engine.match_thrust(tr.thrust, v / a, H, p, T)
        assert out.converged and not out.saturated, (v, out.message)
        r = steady_pass(tr, out, grid)
        la[v] = r["LA_max"][:, 1]            # the column x = 0
    y = grid.y
    near = y <= 3000.0
    for v in SPEEDS:
        print(f"V_t {v:.0f} m/s: LA,max " + ", ".join(f"y={yy:.0f} m {L:.1f}" for yy, L in
                                                      zip(y[::10], la[v][::10])))
    for j in np.nonzero(near)[0]:
        assert min(SPEEDS[1:], key=lambda v: la[v][j]) == 150.0, (y[j], {v: la[v][j] for v in SPEEDS})
    assert np.all(la[70.0][near] > la[150.0][near])
    spread = np.max([la[v][near] for v in SPEEDS[1:]], axis=0) - la[150.0][near]
    print(f"spread over 100-250 m/s beside the track: {spread.min():.1f}..{spread.max():.1f} dB(A)")
    assert 5.0 < spread.max() < 15.0


@pytest.mark.parametrize("V_t, radius", [(70.0, 500.0), (250.0, 6373.0)])
def test_one_g_turn_radius_and_bank(vehicle, V_t, radius):
    """Section 2.2: 1 g level turn, bank about 45 deg, radius 500 m at 70 m/s and 6373 m at
    250 m/s (V_t^2 / a_c): the trim's kinematic radius within 0.5 % of the study's figure, its
    wind-axis bank within 0.1 deg of 45 deg; the body's Euler bank at least that (alpha > 0)."""
    tr = trim_turn(vehicle, Atmosphere(), H, V_t, G0)
    print(f"V_t {V_t:.0f} m/s: radius {tr.radius:.0f} m, bank (wind axes) "
          f"{math.degrees(tr.bank_wind):.2f} deg, Euler bank {math.degrees(tr.phi):.2f} deg")
    assert tr.radius == pytest.approx(radius, rel=5e-3)
    assert math.degrees(tr.bank_wind) == pytest.approx(45.0, abs=0.1)
    assert tr.phi >= tr.bank_wind - 1e-9
