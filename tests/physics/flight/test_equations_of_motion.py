"""6-DOF rigid body (enoise.flight.equations_of_motion) and F16Model integration checks.

References: analytical limits (rigid-body mechanics, Stevens & Lewis, *Aircraft Control and
Simulation*, ch. 1): quaternion/Euler identities, uniform gravity (ballistic) motion,
torque-free rotational energy, energy conservation with only work-free forces, mirror
symmetry of symmetric flight.
"""

import math

import numpy as np
import pytest

from enoise.atmosphere import G0
from enoise.flight.airframe import BOOK_MASS, DEFAULT_MASS, f16_airframe
from enoise.flight.equations_of_motion import (body_to_ned, euler_from_quaternion,
                                               mechanical_energy, quaternion_from_euler,
                                               rigid_body_derivatives)
from enoise.flight.simulation import F16Model, F16Parameters


def rk4(f, x, h, n):
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


@pytest.mark.parametrize("phi,theta,psi", [(0.3, 0.2, -1.0), (-2.5, -1.2, 3.0),
                                           (0.1, math.radians(89.99), 0.4),
                                           (0.0, -math.radians(89.99), 0.0)])
def test_quaternion_euler_round_trip(phi, theta, psi):
    """Euler -> quaternion -> Euler is the identity (analytical), to 1e-9 rad, and to 2e-6 rad
    at 89.99 deg pitch (asin's conditioning near 90 deg); the direction-cosine matrix is
    orthonormal to 1e-14."""
    q = quaternion_from_euler(phi, theta, psi)
    assert abs(sum(v * v for v in q) - 1.0) < 1e-14
    out = euler_from_quaternion(*q)
    assert np.allclose(out, (phi, theta, psi), atol=1e-9 if abs(theta) < 1.5 else 2e-6)
    C = np.array(body_to_ned(*q))
    assert np.allclose(C @ C.T, np.eye(3), atol=1e-14)


def test_euler_at_exactly_90_deg_pitch_is_finite():
    """At theta = 90 deg the Euler angles are defined by a clipped asin/atan2: finite, theta
    = pi/2 to 1e-7 (gimbal lock is only in the outputs, the quaternion state has none)."""
    q = quaternion_from_euler(0.2, math.pi / 2, 0.1)
    out = euler_from_quaternion(*q)
    assert all(math.isfinite(v) for v in out)
    assert abs(out[1] - math.pi / 2) < 1e-7


def test_ballistic_motion_is_exact():
    """With no force and no moment the c.g. follows h = h0 + vh0 t - g t^2/2 (analytical);
    RK4 integrates a quadratic exactly: 1e-9 m after 10 s, attitude unchanged."""
    af = f16_airframe()
    theta = 0.3
    q = quaternion_from_euler(0.0, theta, 0.0)
    x = np.array([0.0, 0.0, 1000.0, 100.0, 0.0, 0.0, *q, 0.0, 0.0, 0.0])
    f = lambda s: rigid_body_derivatives(s, (0, 0, 0), (0, 0, 0), af.mass, af.inertia, af.heng)
    out = rk4(f, x, 0.01, 1000)
    vh0 = 100.0 * math.sin(theta)
    assert abs(out[2] - (1000.0 + vh0 * 10.0 - 0.5 * G0 * 100.0)) < 1e-9
    assert abs(out[0] - 100.0 * math.cos(theta) * 10.0) < 1e-9
    assert np.allclose(out[6:10], q, atol=1e-12) and np.allclose(out[10:13], 0.0, atol=0.0)


def test_torque_free_rotation_conserves_energy_and_momentum():
    """Torque-free tumbling with the engine rotor: rotational energy w.Jw/2 and the inertial
    angular momentum C (J w + h_eng) are constants of motion (analytical); RK4 at 100 Hz over
    20 s keeps both to 1e-8 relative."""
    af = f16_airframe()
    q = quaternion_from_euler(0.1, 0.2, 0.3)
    x = np.array([0, 0, 1000.0, 0, 0, 0, *q, 1.0, 0.5, -0.3])
    f = lambda s: rigid_body_derivatives(s, (0, 0, 0), (0, 0, 0), af.mass, af.inertia, af.heng)

    def invariants(s):
        w = s[10:13]
        E = 0.5 * w @ af.inertia @ w
        H = np.array(body_to_ned(*s[6:10])) @ (af.inertia @ w + np.array([af.heng, 0, 0]))
        return E, H

    E0, H0 = invariants(x)
    out = rk4(f, x, 0.01, 2000)
    E1, H1 = invariants(out)
    assert abs(E1 - E0) / E0 < 1e-8
    assert np.linalg.norm(H1 - H0) / np.linalg.norm(H0) < 1e-8


def test_inertia_scaled_with_mass():
    """Documented inertia treatment (airframe docstring): J scales with mass / 20500 lbf."""
    book = f16_airframe(BOOK_MASS, inertia="book")
    scaled = f16_airframe(DEFAULT_MASS)
    assert scaled.Jyy / book.Jyy == pytest.approx(DEFAULT_MASS / BOOK_MASS, rel=1e-12)
    assert book.Jxx == pytest.approx(9496.0 * 1.3558179483314004, rel=1e-9)


@pytest.mark.parametrize("aero_model", ["lofi", "hifi"])
def test_energy_conserved_without_thrust_and_drag(aero_model):
    """With thrust and drag switched off (explicit test hooks) only lift and side force act,
    both normal to the velocity: m V^2/2 + m g h is constant (analytical). The aircraft is
    flown 20 s from a 150 m/s trim through an altitude-hold pitch manoeuvre (the autopilot
    moves the elevator); tolerance 1e-6 relative."""
    with np.errstate(all="raise"):
        m = F16Model(F16Parameters(aero_model=aero_model, procedure="level", h0=1500.0,
                                   V_t0=150.0, drag_enabled=False, thrust_enabled=False))
        E0, _ = mechanical_energy(m.x, m.airframe.mass, m.airframe.inertia)
        m.mode = type(m.mode)(**{**m.mode.__dict__, "h_ref": 1600.0})
        for n in range(200):
            m.step(n * 0.1, 0.1)
        E1, _ = mechanical_energy(m.x, m.airframe.mass, m.airframe.inertia)
    assert m.x[2] > 1530.0  # it did climb, trading speed for height
    assert abs(E1 - E0) / E0 < 1e-6


def _pitch_manoeuvre(aero_model, **kw):
    m = F16Model(F16Parameters(aero_model=aero_model, procedure="level", h0=1500.0,
                               V_t0=150.0, **kw))
    m.mode = type(m.mode)(**{**m.mode.__dict__, "h_ref": 1600.0})
    rec = []
    for n in range(300):
        m.step(n * 0.1, 0.1)
        rec.append(m.outputs())
    return m, rec


def test_symmetric_flight_stays_symmetric():
    """Mirror symmetry (analytical): the laterally symmetric S&L model in symmetric flight,
    without the engine rotor's gyroscopic coupling, keeps beta, p, r, phi exactly zero (1e-12)
    through a 30 s pitching manoeuvre (altitude step of 100 m with speed hold)."""
    m, rec = _pitch_manoeuvre("lofi", engine_angular_momentum=False)
    worst = max(max(abs(o["beta"]), abs(o["p"]), abs(o["r"]), abs(o["phi"])) for o in rec)
    assert abs(rec[-1]["h"] - 1500.0) > 50.0
    assert worst < 1e-12


def test_hifi_symmetric_flight_stays_near_its_trim():
    """TP-1538's tables are slightly asymmetric at beta = 0 (CY, Cl, Cn ~ 1e-3), so its
    zero-sideslip trim has a small bank (0.75 deg at 150 m/s) and aileron/rudder. With the
    engine rotor on, the same pitching manoeuvre is no longer mirror-symmetric; the lateral
    autopilot's requirement (bank within 1 deg of the trim's, sideslip within 0.5 deg of 0,
    roll and yaw rates below 2 deg/s) is checked instead."""
    m, rec = _pitch_manoeuvre("hifi")
    phi0 = m.trim.phi
    assert m.trim.beta == 0.0 and abs(phi0) < math.radians(1.0)
    assert abs(rec[-1]["h"] - 1500.0) > 50.0
    assert max(abs(o["phi"] - phi0) for o in rec) < math.radians(1.0)
    assert max(abs(o["beta"]) for o in rec) < math.radians(0.5)
    assert max(max(abs(o["p"]), abs(o["r"])) for o in rec) < math.radians(2.0)


@pytest.mark.parametrize("alpha_deg,lag_deg,lef_deg,qbar", [(5.0, 4.0, 3.0, 9000.0),
                                                            (20.0, 25.0, 24.0, 3000.0),
                                                            (-3.0, 0.0, 0.5, 20000.0),
                                                            (30.0, 30.0, 25.0, 2500.0)])
def test_lef_adapter_matches_leading_edge_flap_module(alpha_deg, lag_deg, lef_deg, qbar):
    """The integrator's LEF derivative (vehicle.LeadingEdgeFlap, scalar hot path) equals
    enoise.flight.leading_edge_flap.lef_state_derivatives to 1e-15 (same equations)."""
    from enoise.flight import leading_edge_flap as L
    from enoise.flight.vehicle import LeadingEdgeFlap

    a, lag, lef = (math.radians(v) for v in (alpha_deg, lag_deg, lef_deg))
    ref = L.lef_state_derivatives(lag, lef, a, qbar, 84000.0)
    got = LeadingEdgeFlap().derivatives([lag, lef], a, qbar, 84000.0)
    assert np.allclose(got, ref, rtol=0, atol=1e-15)


def test_scalar_cas_equals_atmosphere_cas():
    """The integrator's scalar CAS (simulation.cas_from_tas_scalar) against
    enoise.atmosphere.cas_from_tas (the reference formulas, Anderson eqs. 3.80/3.85 and the
    Rayleigh pitot branch) for 0.5..450 m/s TAS at 0..15 km ISA and a hot/low-pressure day:
    equal to 1e-14 relative, also beyond Mach 1 and above a0 CAS (delegated)."""
    from enoise import atmosphere
    from enoise.flight.simulation import cas_from_tas_scalar

    worst = 0.0
    for dT, p_sl in ((0.0, atmosphere.P0), (25.0, 99000.0)):
        for alt in (0.0, 300.0, 1500.0, 5000.0, 11000.0, 15000.0):
            T, p, _, _ = atmosphere.state(alt, dT, p_sl)
            for V in np.linspace(0.5, 450.0, 91):
                ref = float(atmosphere.cas_from_tas(V, T, p))
                got = cas_from_tas_scalar(float(V), float(T), float(p))
                worst = max(worst, abs(got - ref) / ref)
    assert worst <= 1e-14
