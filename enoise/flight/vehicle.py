"""The aircraft as the 6-DOF model sees it: airframe + aerodynamics + LEF + S&L engine.

:class:`Vehicle` bundles the pieces and turns a flight condition and control positions into
body-axis forces and moments. It is used by the trim (:mod:`enoise.flight.trim`) and by the
time simulation (:mod:`enoise.flight.simulation`), so both see exactly the same aircraft.

Forces (Stevens & Lewis, *Aircraft Control and Simulation*, section 3.5, subroutine F):
F_aero = qbar S (CX, CY, CZ), M_aero = qbar S (b Cl, cbar Cm, b Cn), qbar = rho V_t^2 / 2,
thrust T along body x. The coefficients include the c.g. transfer from the data's reference
(done in the aero modules from ``xcg``).

Test hooks (explicit, never global): ``drag_enabled=False`` removes the component of the
aerodynamic force along the air velocity (what is left, lift and side force, does no work in
still air); ``thrust_enabled=False`` sets the thrust to zero. They exist for the
energy-conservation test and default to True.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from ..errors import ModelRangeError
from .airframe import Airframe


class StevensLewisEngine:
    """Adapter over :mod:`enoise.flight.thrust_table` (the S&L F100 model) for the dynamics.

    power [%] 0..100, throttle 0..1 (0.77 = military), thrust [N].
    """

    def __init__(self):
        from . import thrust_table

        self._tt = thrust_table

    def power_command(self, throttle: float) -> float:
        """Commanded power [%] of a throttle position (S&L throttle gearing TGEAR)."""
        return float(self._tt.throttle_gearing(throttle))

    def power_rate(self, power: float, power_command: float) -> float:
        """d(power)/dt [%/s] of the S&L first-order power lag (PDOT with RTAU)."""
        return float(self._tt.power_rate(power, power_command))

    def thrust(self, power: float, altitude: float, mach: float) -> float:
        """Installed thrust [N] at power [%], altitude [m] and Mach (S&L THRUST)."""
        return float(self._tt.thrust(power, altitude, mach))

    def steady_thrust(self, throttle: float, altitude: float, mach: float) -> float:
        """Thrust [N] once the power has settled at the throttle's commanded power."""
        return self.thrust(self.power_command(throttle), altitude, mach)

    def thrust_limits(self, altitude: float, mach: float) -> tuple[float, float, float]:
        """(idle, military, maximum) thrust [N] (S&L tables)."""
        return tuple(float(v) for v in self._tt.thrust_limits(float(altitude), float(mach)))

    def throttle_for_thrust(self, thrust: float, altitude: float, mach: float) -> float:
        """Throttle 0..1 whose steady thrust is ``thrust`` [N] (inverse of THRUST and TGEAR).

        Raises ModelRangeError naming the limit when the thrust is above full afterburner or
        below idle.
        """
        t_idle, _, t_max = self._tt.thrust_limits(float(altitude), float(mach))
        if thrust > t_max:
            raise ModelRangeError(
                f"thrust limit: {thrust:.0f} N required, maximum (full afterburner) is "
                f"{t_max:.0f} N at altitude {altitude:.0f} m, Mach {mach:.3f}")
        if thrust < t_idle:
            raise ModelRangeError(
                f"idle-thrust limit: {thrust:.0f} N required, idle gives {t_idle:.0f} N at "
                f"altitude {altitude:.0f} m, Mach {mach:.3f}")
        return float(self._tt.throttle_for_power(self._tt.power_for_thrust(thrust, altitude, mach)))


class LeadingEdgeFlap:
    """Adapter over :mod:`enoise.flight.leading_edge_flap` (TP-1538 automatic LEF schedule).

    Two states carried by the integrator: the schedule's lag-filter state alpha_lag [rad] and
    the actuator position lef [rad] (leading_edge_flap module docstring).
    """

    n_states = 2

    def __init__(self):
        from . import leading_edge_flap

        self._m = leading_edge_flap
        self._max = float(leading_edge_flap.LEF_MAX)
        self._min = float(leading_edge_flap.LEF_MIN)

    def steady(self, alpha: float, qbar: float, p_static: float) -> float:
        """Steady-state LEF deflection [rad] (schedule with its 0..25 deg limits)."""
        return float(self._m.lef_steady_state(alpha, qbar, p_static))

    def initial_states(self, alpha: float, qbar: float, p_static: float) -> list[float]:
        """States (alpha_lag, lef) in equilibrium at a flight condition."""
        return [float(v) for v in self._m.lef_initial_states(alpha, qbar, p_static)]

    def derivatives(self, states, alpha: float, qbar: float, p_static: float):
        """Time derivatives of (alpha_lag, lef): the leading_edge_flap module's equations
        (lef_state_derivatives) evaluated on Python floats with the module's own constants
        (same arithmetic, without its array checks: this is the integrator's hot path;
        tests/physics/flight/test_equations_of_motion.py checks equality)."""
        m = self._m
        alpha_lag, lef = float(states[0]), float(states[1])
        if not (p_static > 0.0 and qbar >= 0.0):
            raise ModelRangeError("LEF schedule needs p_static > 0 and qbar >= 0")
        cmd_deg = (m.K_ALPHA * (2.0 * alpha - alpha_lag) * m.RAD2DEG
                   - m.K_QBAR_PS * qbar / p_static + m.OFFSET_DEG)
        cmd = cmd_deg * m.DEG2RAD
        cmd = self._min if cmd < self._min else self._max if cmd > self._max else cmd
        rate = (cmd - lef) / m.ACTUATOR_TAU
        rl = m.RATE_LIMIT
        rate = -rl if rate < -rl else rl if rate > rl else rate
        if (lef >= self._max and rate > 0.0) or (lef <= self._min and rate < 0.0):
            rate = 0.0
        return (m.LEAD_LAG_W * (alpha - alpha_lag), rate)

    def deflection(self, states) -> float:
        """Actual LEF deflection [rad], held within the 0..25 deg position limits."""
        v = float(states[1])
        return self._min if v < self._min else self._max if v > self._max else v


class NoLeadingEdgeFlap:
    """Stand-in for models without a LEF (the S&L low-fidelity model): always 0 rad."""

    n_states = 0

    def steady(self, alpha, qbar, p_static):
        return 0.0

    def initial_states(self, alpha, qbar, p_static):
        return []

    def derivatives(self, states, alpha, qbar, p_static):
        return []

    def deflection(self, states):
        return 0.0


def aero_function(aero_model: str) -> Callable:
    """The coefficient function of an aero model name ("hifi" or "lofi")."""
    if aero_model == "hifi":
        from . import aero_hifi

        return aero_hifi.coefficients
    if aero_model == "lofi":
        from . import aero_lofi

        return aero_lofi.coefficients
    raise ModelRangeError(f"aero_model = {aero_model!r}: allowed 'hifi' or 'lofi'")


@dataclass(frozen=True)
class Vehicle:
    """Airframe, aerodynamic coefficient function, LEF and engine.

    Parameters
    ----------
    airframe : Airframe
    aero : callable
        coefficients(alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef, flap, gear, xcg)
        -> (CX, CY, CZ, Cl, Cm, Cn), the signature of aero_hifi and aero_lofi.
    lef : LeadingEdgeFlap or NoLeadingEdgeFlap
    engine : StevensLewisEngine or any object with the same methods (None: no table engine)
    drag_enabled, thrust_enabled : bool
        Test hooks (module docstring).
    """

    airframe: Airframe
    aero: Callable
    lef: object
    engine: object | None
    drag_enabled: bool = True
    thrust_enabled: bool = True

    def forces_moments(self, ua, va, wa, p, q, r, rho, elevator, aileron, rudder, lef, flap,
                       gear, thrust):
        """Body forces [N] and moments [N m] (aero + thrust), and air data.

        Parameters
        ----------
        ua, va, wa : float
            Body components of the air-relative velocity [m/s].
        p, q, r : float
            Body rates [rad/s].
        rho : float
            Air density [kg/m^3].
        elevator, aileron, rudder, lef, flap : float
            Deflections [rad]; gear 0..1; thrust [N] along body x.

        Returns
        -------
        (Fx, Fy, Fz, L, M, N, V_t, alpha, beta, qbar, coefficients)
        """
        V_t = math.sqrt(ua * ua + va * va + wa * wa)
        if not V_t > 0.5:
            raise ModelRangeError(f"airspeed {V_t:.3f} m/s too low for the aerodynamic model")
        alpha = math.atan2(wa, ua)
        beta = math.asin(max(-1.0, min(1.0, va / V_t)))
        af = self.airframe
        c = self.aero(alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef, flap, gear,
                      af.xcg)
        qbar = 0.5 * rho * V_t * V_t
        qS = qbar * af.S
        Fx, Fy, Fz = qS * c[0], qS * c[1], qS * c[2]
        if not self.drag_enabled:
            along = (Fx * ua + Fy * va + Fz * wa) / V_t
            Fx -= along * ua / V_t
            Fy -= along * va / V_t
            Fz -= along * wa / V_t
        if self.thrust_enabled:
            Fx += thrust
        return (Fx, Fy, Fz, qS * af.b * c[3], qS * af.cbar * c[4], qS * af.b * c[5], V_t, alpha,
                beta, qbar, c)


def build_vehicle(aero_model: str, airframe: Airframe, drag_enabled: bool = True,
                  thrust_enabled: bool = True, aero: Callable | None = None,
                  with_lef: bool | None = None, engine: object | None = "stevens_lewis") -> Vehicle:
    """Assemble a :class:`Vehicle`.

    ``aero`` overrides the coefficient function of ``aero_model`` (used by tests with an
    analytic model); ``with_lef`` defaults to True for "hifi"; ``engine="stevens_lewis"``
    loads the S&L thrust model, None builds a vehicle without a table engine.
    """
    fn = aero if aero is not None else aero_function(aero_model)
    if with_lef is None:
        with_lef = aero_model == "hifi" and aero is None
    lef = LeadingEdgeFlap() if with_lef else NoLeadingEdgeFlap()
    eng = StevensLewisEngine() if engine == "stevens_lewis" else engine
    return Vehicle(airframe, fn, lef, eng, drag_enabled, thrust_enabled)
