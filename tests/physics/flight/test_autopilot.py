"""Autopilot laws of enoise.flight.autopilot closed around plants with known solutions.

Each law is closed around a small linear plant whose response is known analytically: the
pitch attitude hold (PAH) around a pure pitch-inertia plant (q' = -b de + m0), the
constant-CAS hold (CASH) around the long-period speed equation dV/dt = -g (theta_ref -
theta_eq) of the module docstring, and the auto-thrust around a point mass with a
first-order engine (spool lag tau_e).  The loop is integrated with a fixed-step RK4 (the
integrators carried in the state, as in enoise.flight.simulation), dt = 1 ms, and compared
with (a) closed-form solutions (second-order step response, double-root response,
steady-state error), (b) the characteristic polynomial's roots, (c) the matrix exponential
of the same linear system (an independent calculation: the laws are evaluated only in the
simulation).  RK4 at dt = 1 ms is accurate to ~1e-12 on these plants, so the tolerances
below are set by the analytical references, each stated at its assertion.
"""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from enoise.constants import G0
from enoise.flight import autopilot as ap

GAINS = ap.AutopilotGains()
DT = 1e-3


def rk4(f, x0, t_end, dt=DT):
    """Fixed-step RK4 of x' = f(x) -> (t (n,), x (n, m))."""
    n = int(round(t_end / dt))
    xs = np.empty((n + 1, len(x0)))
    x = np.asarray(x0, dtype=float)
    xs[0] = x
    for i in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        xs[i + 1] = x
    return np.arange(n + 1) * dt, xs


def linear_response(A, x0, t):
    """x(t) = expm(A t) x0 for each t."""
    return np.array([expm(A * ti) @ x0 for ti in t])


# ------------------------------------------------------------------ pitch attitude hold

B_PITCH = 5.0  # pitch acceleration per rad of elevator [1/s^2]; positive elevator -> nose down


def pah_loop(gains, theta_ref, m0=0.0, qbar=GAINS.qbar_ref, sign=1.0, plant_sign=1.0,
             limit=math.radians(25.0), b=B_PITCH):
    """State (theta, q, I): q' = -plant_sign b de + m0, de from pitch_attitude_hold."""
    def f(x):
        theta, q, integ = x
        de, d_int = ap.pitch_attitude_hold(theta, q, theta_ref, 0.0, integ, 0.0, qbar, sign,
                                           limit, gains)
        return np.array([q, -plant_sign * b * de + m0, d_int])
    return f


def test_pah_proportional_step_is_the_second_order_response():
    """PD law (k_theta_i = 0) on q' = -b de: theta'' + b k_q theta' + b k_theta theta =
    b k_theta theta_ref, omega_n = (b k_theta)^0.5 = 3.162 rad/s, zeta = b k_q / (2 omega_n)
    = 0.632.  Reference: the closed-form underdamped step response
    1 - e^(-zeta wn t) (cos wd t + zeta/(1-zeta^2)^0.5 sin wd t); tolerance 1e-8 rad on a
    0.1 rad step (integration error only).  Overshoot exp(-pi zeta/(1-zeta^2)^0.5) = 7.7 %
    within 1e-4 of the step (the sampled maximum on the 1 ms grid)."""
    gains = ap.AutopilotGains(k_theta_i=0.0)
    step = 0.1
    t, x = rk4(pah_loop(gains, step), [0.0, 0.0, 0.0], 6.0)
    wn = math.sqrt(B_PITCH * gains.k_theta)
    zeta = B_PITCH * gains.k_q / (2.0 * wn)
    wd = wn * math.sqrt(1.0 - zeta**2)
    c = zeta / math.sqrt(1.0 - zeta**2)
    ref = step * (1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + c * np.sin(wd * t)))
    assert np.max(np.abs(x[:, 0] - ref)) < 1e-8
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))
    assert overshoot == pytest.approx(0.0770, abs=5e-4)
    assert x[:, 0].max() / step - 1.0 == pytest.approx(overshoot, abs=1e-4)


def test_pah_proportional_droop_and_integral_removes_it():
    """A constant pitching moment m0 = 0.5 rad/s^2 (an out-of-trim aircraft): with the PD law
    the steady-state error is m0 / (b k_theta) = 0.05 rad (analytical; tolerance 1e-6 rad
    after 20 s, the slowest mode has decayed to 1e-9); with the integral (default gains)
    the steady-state error is 0 (|error| < 1e-6 rad after 40 s) and the integrator holds
    the trim elevator m0 / b."""
    m0 = 0.5
    pd = ap.AutopilotGains(k_theta_i=0.0)
    _, x = rk4(pah_loop(pd, 0.0, m0=m0), [0.0, 0.0, 0.0], 20.0)
    assert x[-1, 0] == pytest.approx(m0 / (B_PITCH * pd.k_theta), abs=1e-6)
    _, x = rk4(pah_loop(GAINS, 0.0, m0=m0), [0.0, 0.0, 0.0], 40.0)
    assert abs(x[-1, 0]) < 1e-6
    assert x[-1, 2] == pytest.approx(m0 / B_PITCH, abs=1e-6)   # de = I at zero error (k = 1)


def test_pah_with_integral_matches_the_linear_system_and_its_poles():
    """PID law: the closed loop is x' = A x with x = (theta - ref, q, I),
    A = [[0, 1, 0], [-b k_theta, -b k_q, -b], [k_i, 0, 0]]; characteristic polynomial
    s^3 + b k_q s^2 + b k_theta s + b k_i (Routh: stable as b k_q k_theta > k_i).
    Reference: expm(A t) x0 (tolerance 1e-8 rad) and the polynomial's roots = eig(A)
    (1e-9)."""
    b, g = B_PITCH, GAINS
    A = np.array([[0.0, 1.0, 0.0], [-b * g.k_theta, -b * g.k_q, -b], [g.k_theta_i, 0.0, 0.0]])
    roots = np.roots([1.0, b * g.k_q, b * g.k_theta, b * g.k_theta_i])
    assert np.allclose(np.sort_complex(roots), np.sort_complex(np.linalg.eigvals(A)), atol=1e-9)
    assert np.all(roots.real < 0.0)
    t, x = rk4(pah_loop(GAINS, 0.1), [0.0, 0.0, 0.0], 10.0)
    ref = linear_response(A, np.array([-0.1, 0.0, 0.0]), t[::500])
    assert np.max(np.abs(x[::500, 0] - 0.1 - ref[:, 0])) < 1e-8


def test_pah_gain_schedule_and_elevator_sign():
    """Gain scheduling k = qbar_ref / qbar: at twice the reference dynamic pressure on a plant
    twice as effective (b -> 2 b, as dCm/de qbar doubles) the loop is the same: responses
    equal to 1e-9 rad.  Elevator sign: on a plant whose elevator acts the other way
    (q' = +b de) the law with sign = -1 gives the identical response (1e-12 rad); with the
    wrong sign it diverges (|theta| > 1 rad within 5 s)."""
    _, ref = rk4(pah_loop(GAINS, 0.1), [0.0, 0.0, 0.0], 5.0)
    _, x = rk4(pah_loop(GAINS, 0.1, qbar=2.0 * GAINS.qbar_ref, b=2.0 * B_PITCH), [0.0, 0.0, 0.0],
               5.0)
    assert np.max(np.abs(x[:, 0] - ref[:, 0])) < 1e-9
    _, x = rk4(pah_loop(GAINS, 0.1, sign=-1.0, plant_sign=-1.0), [0.0, 0.0, 0.0], 5.0)
    assert np.max(np.abs(x[:, 0] - ref[:, 0])) < 1e-12
    _, x = rk4(pah_loop(GAINS, 0.1, sign=1.0, plant_sign=-1.0, limit=10.0), [0.0, 0.0, 0.0], 5.0)
    assert np.max(np.abs(x[:, 0])) > 1.0


def test_pah_anti_windup():
    """Saturated elevator: the integrator stops when it would drive the command further into
    the limit and runs when it would bring it back (anti-windup of the module docstring)."""
    limit = 0.1
    # large positive error -> raw command above +limit; integrating further would wind up
    cmd, d_int = ap.pitch_attitude_hold(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, GAINS.qbar_ref, 1.0,
                                        limit, GAINS)
    assert cmd == limit and d_int == 0.0
    # integrator far above, error negative: integrating brings the command back -> allowed
    cmd, d_int = ap.pitch_attitude_hold(-0.01, 0.0, 0.0, 0.0, 1.0, 0.0, GAINS.qbar_ref, 1.0,
                                        limit, GAINS)
    assert cmd == limit and d_int == pytest.approx(GAINS.k_theta_i * -0.01, rel=1e-15)


# ------------------------------------------------------------------ constant-CAS hold

def cash_loop(gains, V_ref, theta_eq, theta_0, disturbance=0.0):
    """State (V, I_v): dV/dt = -g (theta_ref - theta_eq) + disturbance (pitch follows its
    reference: the PAH is much faster than the speed loop)."""
    def f(x):
        V, integ = x
        ref, d_int = ap.cas_hold(V, V_ref, 0.0, integ, theta_0, gains)
        return np.array([-G0 * (ref - theta_eq) + disturbance, d_int])
    return f


def test_cash_speed_error_follows_the_two_real_roots():
    """e = V - V_ref obeys e'' + g k_v e' + g k_vi e = 0 (module docstring), roots
    (-g k_v +- ((g k_v)^2 - 4 g k_vi)^0.5) / 2: with the default gains both near
    lambda = g k_v / 2 = 0.49 1/s (critical damping at k_vi = g k_v^2 / 4).  Reference: the
    closed-form sum of the two exponentials for e(0) = 5 m/s, I(0) = 0 (tolerance 1e-7 m/s);
    the capture lead 1/lambda = 2/(g k_v) = 2.04 s.  Engaged as the procedure engages it,
    where e + e'/lambda = 0 (here: I(0) = -k_v e0 / 2 gives e'(0) = -lambda e0), the
    response is e0 exp(-lambda t) to first order in the root split: no overshoot (e > 0 for
    20 s), and within 1 % of e0 of that exponential; engaged with I(0) = 0 instead, the
    speed undershoots (critically damped from e'(0) = -2 lambda e0: e = e0 (1 - lambda t)
    e^(-lambda t), minimum -e0 e^-2 = -0.68 m/s at t = 2/lambda, tolerance 2 % of e0)."""
    theta_eq = math.radians(8.0)
    e0 = 5.0
    t, x = rk4(cash_loop(GAINS, 128.6, theta_eq, theta_eq), [128.6 + e0, 0.0], 20.0)
    a, c = G0 * GAINS.k_v, G0 * GAINS.k_vi
    disc = a * a - 4.0 * c
    assert disc >= 0.0                                  # real roots: no oscillation
    r1, r2 = (-a + math.sqrt(disc)) / 2.0, (-a - math.sqrt(disc)) / 2.0
    de0 = -a * e0                                       # e'(0) = -g (k_v e0 + I0)
    A1 = (de0 - r2 * e0) / (r1 - r2)
    ref = A1 * np.exp(r1 * t) + (e0 - A1) * np.exp(r2 * t)
    assert np.max(np.abs(x[:, 0] - 128.6 - ref)) < 1e-7
    lam = a / 2.0
    assert np.min(x[:, 0] - 128.6) == pytest.approx(-e0 * math.exp(-2.0), abs=0.02 * e0)
    t, x = rk4(cash_loop(GAINS, 128.6, theta_eq, theta_eq), [128.6 + e0, -GAINS.k_v * e0 / 2.0],
               20.0)
    assert np.all(x[:, 0] - 128.6 > 0.0)
    assert np.max(np.abs(x[:, 0] - 128.6 - e0 * np.exp(-lam * t))) < 0.01 * e0
    assert r1 == pytest.approx(-0.49, abs=0.02) and r2 == pytest.approx(-0.49, abs=0.02)
    assert ap.cas_capture_lead(GAINS) == pytest.approx(2.0 / (G0 * GAINS.k_v), rel=1e-15)
    assert ap.cas_capture_lead(GAINS) == pytest.approx(1.0 / 0.49, rel=0.01)


def test_cash_sign_and_zero_steady_state_error():
    """Too fast -> pitch up (theta_ref > theta_0 for V > V_ref).  With a wrong initial pitch
    (theta_0 = theta_eq + 1 deg) and a constant disturbance 0.3 m/s^2 the integral removes
    the error: |V - V_ref| < 1e-6 m/s after 60 s, and the integrator then holds
    theta_eq - theta_0 + d/g (analytical steady state, 1e-7 rad)."""
    ref, _ = ap.cas_hold(130.0, 128.6, 0.0, 0.0, 0.1, GAINS)
    assert ref > 0.1
    ref, _ = ap.cas_hold(120.0, 128.6, 0.0, 0.0, 0.1, GAINS)
    assert ref < 0.1
    theta_eq, theta_0, d = math.radians(8.0), math.radians(9.0), 0.3
    _, x = rk4(cash_loop(GAINS, 128.6, theta_eq, theta_0, d), [128.6, 0.0], 60.0)
    assert abs(x[-1, 0] - 128.6) < 1e-6
    assert x[-1, 1] == pytest.approx(theta_eq - theta_0 + d / G0, abs=1e-7)


def test_cash_pitch_limit_stops_the_integrator():
    """Pitch reference clipped at theta_max = 45 deg: the integrator derivative is 0 there."""
    ref, d_int = ap.cas_hold(300.0, 100.0, 0.0, 0.0, 0.2, GAINS)
    assert ref == pytest.approx(math.radians(45.0), rel=1e-15) and d_int == 0.0


# ------------------------------------------------------------------ auto-thrust

MASS = 11190.0
SLOPE = 60e3        # engine thrust per unit throttle [N]
T_REQ = 25e3        # drag + m g sin(gamma) [N]


def autothrust_loop(gains, tau_e, V_ref, slope_model=SLOPE, throttle_0=0.3):
    """State (V, T, I_T): m dV/dt = T - T_req, engine T' = (SLOPE throttle - T) / tau_e,
    throttle from auto_thrust with the measured T and a thrust slope ``slope_model``."""
    def f(x):
        V, T, integ = x
        thr, d_int = ap.auto_thrust(V, V_ref, T, integ, throttle_0, T_REQ, MASS, slope_model,
                                    gains)
        return np.array([(T - T_REQ) / MASS, (SLOPE * thr - T) / tau_e, d_int])
    return f


def test_autothrust_speed_is_first_order_with_time_constant_1_over_k_vt():
    """With a fast engine and thrust loop (tau_e = tau_T = 0.02 s) the characteristic
    polynomial tau_e tau_T s^3 + tau_T s^2 + s + k_vt has its slow root at -k_vt (1e-2
    relative), and the speed follows dV/dt = k_vt (V_ref - V): e(t) = e0 exp(-k_vt t) with
    time constant 1/k_vt = 3.33 s.  Tolerance: 1 % of e0 = 2 m/s over 20 s (the fast loop's
    lag); e(3.33 s) / e0 = e^-1 within 0.01."""
    gains = ap.AutopilotGains(tau_thrust=0.02)
    tau_e, e0, V_ref = 0.02, 2.0, 128.6
    roots = np.roots([tau_e * gains.tau_thrust, gains.tau_thrust, 1.0, gains.k_vt])
    slow = roots[np.argmin(np.abs(roots))]
    assert slow.real == pytest.approx(-gains.k_vt, rel=1e-2) and abs(slow.imag) < 1e-12
    thr0 = T_REQ / SLOPE
    t, x = rk4(autothrust_loop(gains, tau_e, V_ref, throttle_0=thr0), [V_ref - e0, T_REQ, 0.0],
               20.0)
    e = V_ref - x[:, 0]
    assert np.max(np.abs(e - e0 * np.exp(-gains.k_vt * t))) < 0.01 * e0
    i = int(round(1.0 / gains.k_vt / DT))
    assert e[i] / e0 == pytest.approx(math.exp(-1.0), abs=0.01)


def test_autothrust_matches_the_linear_system():
    """Default gains (tau_T = 1 s) on an engine with tau_e = 1 s: with e = V_ref - V,
    x = T - T_req, y = S I_T + S throttle_0 - T_req, the loop is e' = -x/m,
    x' = (y - x)/tau_e, y' = (m k_vt e - x)/tau_T (module docstring).  Reference:
    expm(A t) of that system (tolerance 1e-7 m/s on V, 1e-4 N on T)."""
    tau_e, g = 1.0, GAINS
    e0, V_ref, thr0 = 3.0, 128.6, 0.35
    A = np.array([[0.0, -1.0 / MASS, 0.0],
                  [0.0, -1.0 / tau_e, 1.0 / tau_e],
                  [MASS * g.k_vt / g.tau_thrust, -1.0 / g.tau_thrust, 0.0]])
    T0 = SLOPE * thr0
    t, x = rk4(autothrust_loop(g, tau_e, V_ref, throttle_0=thr0), [V_ref - e0, T0, 0.0], 30.0)
    ref = linear_response(A, np.array([e0, T0 - T_REQ, SLOPE * thr0 - T_REQ]), t[::1000])
    assert np.max(np.abs(V_ref - x[::1000, 0] - ref[:, 0])) < 1e-7
    assert np.max(np.abs(x[::1000, 1] - T_REQ - ref[:, 1])) < 1e-4


def test_autothrust_thrust_loop_damping_and_steady_state():
    """The thrust loop alone (speed held at V_ref) is tau_e tau_T s^2 + tau_T s + 1 = 0:
    damping 0.5 (tau_T / tau_e)^0.5 = 0.5 at tau_T = tau_e = 1 s, so a step of the required
    thrust overshoots by exp(-pi zeta / (1 - zeta^2)^0.5) = 16.3 % (tolerance 0.1 % of the
    step).  With the loop's thrust slope 30 % off the engine's, the integrator still drives
    T to T_req and the throttle to T_req / S (1e-6 relative after 40 s)."""
    tau_e, V_ref = 1.0, 128.6
    T0 = 15e3

    def held(slope_model):
        f = autothrust_loop(GAINS, tau_e, V_ref, slope_model=slope_model, throttle_0=T0 / SLOPE)

        def g(x):
            d = f(x)
            d[0] = 0.0                      # speed held: thrust loop only
            return d
        return g
    _, x = rk4(held(SLOPE), [V_ref, T0, 0.0], 15.0)
    zeta = 0.5 * math.sqrt(GAINS.tau_thrust / tau_e)
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))
    assert overshoot == pytest.approx(0.163, abs=1e-3)
    assert (x[:, 1].max() - T_REQ) / (T_REQ - T0) == pytest.approx(overshoot, abs=1e-3)
    _, x = rk4(held(1.3 * SLOPE), [V_ref, T0, 0.0], 40.0)
    assert x[-1, 1] == pytest.approx(T_REQ, rel=1e-6)
    assert T0 / SLOPE + x[-1, 2] == pytest.approx(T_REQ / SLOPE, rel=1e-6)


def test_autothrust_throttle_limits_and_anti_windup():
    """Throttle clipped to 0..1; the integrator stops only when integrating would push the
    command further into the limit."""
    cmd, d_int = ap.auto_thrust(100.0, 128.6, 0.0, 0.9, 0.3, T_REQ, MASS, SLOPE, GAINS)
    assert cmd == 1.0 and d_int == 0.0          # too slow, no thrust: would wind up
    cmd, d_int = ap.auto_thrust(128.6, 128.6, 2 * T_REQ, 0.9, 0.3, T_REQ, MASS, SLOPE, GAINS)
    assert cmd == 1.0 and d_int == pytest.approx(-T_REQ / (SLOPE * GAINS.tau_thrust), rel=1e-15)
    cmd, _ = ap.auto_thrust(200.0, 128.6, 0.0, -0.5, 0.3, T_REQ, MASS, SLOPE, GAINS)
    assert cmd == 0.0
    assert ap.thrust_command(120.0, 128.6, T_REQ, MASS, GAINS) == pytest.approx(
        T_REQ + MASS * GAINS.k_vt * 8.6, rel=1e-12)
