"""6-DOF rigid-body equations of motion over a flat, non-rotating earth, quaternion attitude.

Frames: earth frame x along the take-off direction (= local "north"), y to the
right (= "east"), h up (= -down); body frame x forward, y right, z down.

Rigid-body state (13): ``x, y, h`` [m], ``u, v, w`` [m/s] (body components of the velocity
relative to the earth), ``q0, q1, q2, q3`` (unit quaternion of the body relative to the local
north-east-down frame, scalar first), ``p, q, r`` [rad/s] (body rates).

References
----------
Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed. (2016), ch. 1:
the flat-earth force equations m (dV/dt + w x V) = F + m g_b and the moment equations with a
spinning rotor J dw/dt = M - w x (J w + h_eng) (section 1.7, "rigid-body equations, flat
earth", with the engine angular momentum as in the book's F-16 model, section 3.5), the
quaternion kinematics dq/dt = 1/2 q (x) [0, w] and the quaternion to direction-cosine-matrix
and Euler-angle relations (section 1.8). A constraint term k (1 - |q|^2) q keeps |q| = 1
(section 1.8, the usual norm-correction term). Using the quaternion, the integration is singularity free at +-90 deg pitch; the
Euler-angle outputs use atan2 and a clipped asin.
"""

from __future__ import annotations

import math

import numpy as np

from ..atmosphere import G0

#: Number of rigid-body states.
N_RIGID = 13
#: Gain of the quaternion norm constraint [1/s] (Stevens & Lewis section 1.8).
QUATERNION_NORM_GAIN = 1.0


def quaternion_from_euler(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """Unit quaternion (scalar first) from 3-2-1 Euler angles [rad] (Stevens & Lewis section 1.8)."""
    c1, s1 = math.cos(0.5 * psi), math.sin(0.5 * psi)
    c2, s2 = math.cos(0.5 * theta), math.sin(0.5 * theta)
    c3, s3 = math.cos(0.5 * phi), math.sin(0.5 * phi)
    return (
        c3 * c2 * c1 + s3 * s2 * s1,
        s3 * c2 * c1 - c3 * s2 * s1,
        c3 * s2 * c1 + s3 * c2 * s1,
        c3 * c2 * s1 - s3 * s2 * c1,
    )


def euler_from_quaternion(q0: float, q1: float, q2: float, q3: float) -> tuple[float, float, float]:
    """3-2-1 Euler angles (phi, theta, psi) [rad] of a quaternion (Stevens & Lewis section 1.8).

    theta uses a clipped asin, so +-90 deg is returned without NaN; psi in (-pi, pi].
    """
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    s = 2.0 * (q0 * q2 - q3 * q1) / n
    theta = math.asin(max(-1.0, min(1.0, s)))
    phi = math.atan2(2.0 * (q0 * q1 + q2 * q3), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)
    psi = math.atan2(2.0 * (q0 * q3 + q1 * q2), q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
    return phi, theta, psi


def body_to_ned(q0: float, q1: float, q2: float, q3: float) -> tuple:
    """Direction cosine matrix C (body -> NED) of a unit quaternion, as a 3x3 tuple of rows.

    Stevens & Lewis section 1.8 (the transpose of the NED -> body matrix).
    """
    return (
        (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 - q0 * q3), 2.0 * (q1 * q3 + q0 * q2)),
        (2.0 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q2 * q3 - q0 * q1)),
        (2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3),
    )


def air_relative_velocity(state, wind_x: float) -> tuple[float, float, float]:
    """Body components of the velocity relative to the air [m/s].

    The air mass moves toward -x with speed ``wind_x`` (a headwind), so
    V_air = V_ground - V_wind = V_ground + (wind_x, 0, 0) in earth axes.
    """
    q0, q1, q2, q3 = state[6], state[7], state[8], state[9]
    C = body_to_ned(q0, q1, q2, q3)
    # NED (+wind_x, 0, 0) in body axes: C^T (wind_x, 0, 0) = wind_x times row 0 of C (body->NED).
    return (state[3] + C[0][0] * wind_x, state[4] + C[0][1] * wind_x, state[5] + C[0][2] * wind_x)


def wind_angles(u: float, v: float, w: float) -> tuple[float, float, float]:
    """True airspeed V_t [m/s], angle of attack alpha and sideslip beta [rad].

    alpha = atan2(w, u), beta = asin(v / V_t) (Stevens & Lewis section 2.3, wind angles).
    """
    V_t = math.sqrt(u * u + v * v + w * w)
    alpha = math.atan2(w, u)
    beta = math.asin(max(-1.0, min(1.0, v / V_t))) if V_t > 0.0 else 0.0
    return V_t, alpha, beta


def rigid_body_derivatives(state, force, moment, mass: float, inertia: np.ndarray, heng: float) -> np.ndarray:
    """Time derivative of the 13 rigid-body states.

    Parameters
    ----------
    state : sequence of 13 floats
        x, y, h [m], u, v, w [m/s], q0..q3, p, q, r [rad/s].
    force : sequence of 3 floats
        Sum of aerodynamic, propulsive and ground forces in body axes [N] (gravity excluded).
    moment : sequence of 3 floats
        Moments about the c.g. in body axes [N m].
    mass : float
        Mass [kg].
    inertia : (3, 3) ndarray
        Body-axis inertia matrix [kg m^2] (Jxx, Jyy, Jzz on the diagonal, -Jxz off it).
    heng : float
        Engine angular momentum along body x [kg m^2/s].

    Returns
    -------
    ndarray (13,)
        dx/dt, dy/dt, dh/dt, du/dt, dv/dt, dw/dt, dq0..dq3/dt, dp/dt, dq/dt, dr/dt.

    Equations (Stevens & Lewis): dV/dt = F/m + g_b - w x V; J dw/dt = M - w x (J w + h_eng);
    dq/dt = 1/2 Omega(w) q + k (1 - |q|^2) q; d(x, y, -h)/dt = C_bn V.
    """
    J = inertia
    C = body_to_ned(state[6], state[7], state[8], state[9])
    return np.array(rigid_body_rates(state, C, force, moment, mass, float(J[0, 0]),
                                     float(J[1, 1]), float(J[2, 2]), float(-J[0, 2]), heng))


def rigid_body_rates(state, C, force, moment, m, Jxx, Jyy, Jzz, Jxz, heng) -> list:
    """Core of :func:`rigid_body_derivatives` with the direction-cosine matrix C (body ->
    NED, :func:`body_to_ned`) and the inertia scalars given; returns a list of 13 floats."""
    u, v, w = state[3], state[4], state[5]
    q0, q1, q2, q3 = state[6], state[7], state[8], state[9]
    p, q, r = state[10], state[11], state[12]
    c0, c1, c2 = C
    # gravity in body axes: C^T (0, 0, g)
    du = force[0] / m + G0 * c2[0] - (q * w - r * v)
    dv = force[1] / m + G0 * c2[1] - (r * u - p * w)
    dw = force[2] / m + G0 * c2[2] - (p * v - q * u)
    Jw0 = Jxx * p - Jxz * r + heng
    Jw1 = Jyy * q
    Jw2 = Jzz * r - Jxz * p
    rhs0 = moment[0] - (q * Jw2 - r * Jw1)
    rhs1 = moment[1] - (r * Jw0 - p * Jw2)
    rhs2 = moment[2] - (p * Jw1 - q * Jw0)
    det = Jxx * Jzz - Jxz * Jxz
    dp = (Jzz * rhs0 + Jxz * rhs2) / det
    dq = rhs1 / Jyy
    dr = (Jxx * rhs2 + Jxz * rhs0) / det
    k = QUATERNION_NORM_GAIN * (1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3))
    return [c0[0] * u + c0[1] * v + c0[2] * w,
            c1[0] * u + c1[1] * v + c1[2] * w,
            -(c2[0] * u + c2[1] * v + c2[2] * w),
            du, dv, dw,
            0.5 * (-p * q1 - q * q2 - r * q3) + k * q0,
            0.5 * (p * q0 + r * q2 - q * q3) + k * q1,
            0.5 * (q * q0 - r * q1 + p * q3) + k * q2,
            0.5 * (r * q0 + q * q1 - p * q2) + k * q3,
            dp, dq, dr]


def earth_velocity(state) -> tuple[float, float, float]:
    """Earth-frame ground velocity (vx, vy, vh) [m/s] of a rigid-body state."""
    C = body_to_ned(state[6], state[7], state[8], state[9])
    u, v, w = state[3], state[4], state[5]
    vn = C[0][0] * u + C[0][1] * v + C[0][2] * w
    ve = C[1][0] * u + C[1][1] * v + C[1][2] * w
    vd = C[2][0] * u + C[2][1] * v + C[2][2] * w
    return vn, ve, -vd


def mechanical_energy(state, mass: float, inertia: np.ndarray) -> tuple[float, float]:
    """Translational (kinetic + potential) and rotational kinetic energy [J].

    E_t = m (u^2 + v^2 + w^2) / 2 + m g h, E_r = w^T J w / 2 (rotor energy excluded; the
    gyroscopic term w x h_eng does no work).
    """
    u, v, w = state[3], state[4], state[5]
    omega = np.array([state[10], state[11], state[12]])
    E_t = 0.5 * mass * (u * u + v * v + w * w) + mass * G0 * state[2]
    E_r = 0.5 * float(omega @ inertia @ omega)
    return E_t, E_r
