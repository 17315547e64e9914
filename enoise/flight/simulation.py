"""The F-16 flight model as a time-stepping object: ``F16Model``.

``F16Model(F16Parameters(...))`` validates the parameters, trims (level/turn) or sets the
aircraft on the runway (take-off), and then ``step(t, dt)`` advances it by one communication
step with a fixed internal RK4 step ``dt_internal`` (40 Hz default, a divisor of the usual
communication steps 0.05/0.1 s; the take-off's position at 80 s changes by 4e-6 relative from
0.025 s to 0.005 s) on the global grid n * dt_internal, independent of the communication step; phase changes of the procedure are
checked after each internal step. ``outputs()`` returns the F16Flight FMU's outputs.

State vector (SI): 13 rigid-body states (:mod:`enoise.flight.equations_of_motion`), engine
power [%] (S&L power lag), flap [rad], gear [0..1], five autopilot integrators (pitch,
outer loop CASH/altitude, auto-throttle, bank, ground track), then the LEF filter/actuator
states.

Thrust: ``thrust_source="table"`` uses the S&L engine (throttle -> power lag -> thrust table);
``"engine"`` flies on the thrust given to :meth:`F16Model.step` (the FMU's ``thrust`` input,
held over the communication step). ``thrust_demand`` is, in both, the S&L steady-state thrust
at the current throttle command, altitude and Mach: what the autopilot/procedure asks for,
in newtons, for an engine run in ``thrust`` mode.

Frames: x along the runway (north), y right (east), h up, above the runway (take-off) or above
sea level (level/turn, where the runway datum is taken at sea level; these start with the
ground track along +x). The output h (and altitude = h_runway + h) is never below 0: a
touch of the gear just after lift-off (a spring-damper gear force acts then, 5 cm static
deflection) shows in the state only, and it stays at mm level (1.5-2.9 mm measured for
theta_climb 10-15 deg, throttle 0.74-1; tests/physics/flight/test_simulation_takeoff.py
bounds it at 10 mm; below
-0.5 m the model raises "hit the ground"). The clamp keeps the engine's altitude input and the
noise source height non-negative; the thrust table is read at the same clamped altitude. The atmosphere is
evaluated at the altitude h_runway + h; the headwind (air mass moving toward -x) at the
height h + CG_HEIGHT_ON_GROUND above the runway (the c.g. sits about 2 m above the runway on
its gear, where h = 0).

Actuators: take-off flaps and gear move at finite rates (FLAP_RATE, GEAR_TIME); elevator,
aileron and rudder are commanded directly (their actuators are fast against the autopilot
loops) within their limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from .. import atmosphere
from ..atmosphere import G0, P0, Atmosphere
from ..constants import KT
from ..errors import ModelRangeError
from . import autopilot as ap
from .airframe import DEFAULT_MASS, DEFAULT_XCG, f16_airframe
from .equations_of_motion import (N_RIGID, air_relative_velocity, body_to_ned, earth_velocity,
                                  rigid_body_rates, wind_angles)
from .ground import GroundParameters, ground_acceleration
from .high_lift import FLAP_MAX
from . import procedures as proc
from .procedures import (LEVEL_OFF_MODES, ROTATION_SPEED_RATIO, ControlMode, SteadyProcedure,
                         TakeoffProcedure)
from .trim import (AILERON_LIMIT, ELEVATOR_LIMIT, RUDDER_LIMIT, TrimError, lift_off_speed,
                   moment_balance_elevator, rigid_state, trim_level, trim_turn)
from .vehicle import build_vehicle

#: Height of the c.g. above the runway when the aircraft stands on its gear [m]; the headwind
#: on the runway is taken there (F-16 c.g. height, about 2 m from the published side view).
CG_HEIGHT_ON_GROUND = 2.0
#: Flap actuator rate [rad/s] and gear travel time [s] (assumed typical values).
FLAP_RATE = math.radians(5.0)
GEAR_TIME = 6.0
#: Static deflection defining the gear stiffness for a touch after lift-off [m] (assumed).
GEAR_STATIC_DEFLECTION = 0.05
#: Altitude step of the atmosphere look-up table [m] (linear interpolation error < 1e-7).
ATMOSPHERE_TABLE_STEP = 5.0
#: Forward airspeed component below which the aerodynamic forces are taken as zero on the
#: runway [m/s] (standing still, or a tailwind from behind before the aircraft outruns it:
#: the aero tables do not cover reversed flow; the forces there are a few newtons).
MIN_AERO_SPEED = 1.0

I_POWER, I_FLAP, I_GEAR, I_PITCH, I_OUTER, I_THROTTLE, I_ROLL, I_TRACK = range(N_RIGID, N_RIGID + 8)
N_FIXED = N_RIGID + 8



def cas_from_tas_scalar(V_t: float, T: float, p: float) -> float:
    """Calibrated airspeed [m/s] from true airspeed V_t [m/s], static T [K] and p [Pa]: the
    formulas of :func:`enoise.atmosphere.cas_from_tas` (impact pressure, Anderson eq. 3.80;
    CAS from impact pressure, eq. 3.85) in the same operation order on Python floats (the
    integrator's hot path; numpy's per-call overhead is ~10 us). Flight Mach above 1 or CAS
    above a0 go to enoise.atmosphere itself (Rayleigh pitot branch).
    tests/physics/flight/test_equations_of_motion.py checks agreement to 1e-14."""
    g = atmosphere.GAMMA
    M = V_t / math.sqrt(g * atmosphere.R_AIR * T)
    if M <= 1.0:
        q_c = p * ((1.0 + 0.5 * (g - 1.0) * (M * M)) ** (g / (g - 1.0)) - 1.0)
        V = atmosphere.A0 * math.sqrt(2.0 / (g - 1.0)
                                      * ((q_c / atmosphere.P0 + 1.0) ** ((g - 1.0) / g) - 1.0))
        if V <= atmosphere.A0:
            return V
    return float(atmosphere.cas_from_tas(V_t, T, p))


PROCEDURES = ("takeoff", "level", "turn")
AERO_MODELS = ("hifi", "lofi")
THRUST_SOURCES = ("engine", "table")


@dataclass(frozen=True)
class F16Parameters:
    """Parameters of the F16Flight model (the F16Flight FMU's parameters plus model options).

    Parameters
    ----------
    mass : float
        Mass [kg] (> 0; 11 190 default).
    aero_model : {"hifi", "lofi"}
        NASA TP-1538 with LEF (hifi) or Stevens & Lewis (lofi).
    procedure : {"takeoff", "level", "turn"}
    h0 : float
        Runway altitude (take-off) or flight altitude (level/turn) above sea level [m].
    V_t0 : float
        True airspeed of the level/turn trim [m/s].
    x0 : float
        Initial position along x of the level/turn procedures [m] (the take-off starts at
        brake release, x = 0).
    a_c : float
        Centripetal acceleration of the turn [m/s^2] (> 0).
    theta_climb : float
        Pitch attitude of the first climb [rad] (-30..30 deg accepted; a take-off needs > 0).
    throttle_takeoff, throttle_climb : float
        Throttle 0..1 (0.77 military, 1 full afterburner) for the take-off and the CAS climb.
    V_cas_climb : float
        CAS of the second climb [m/s] (above the clean stall speed).
    h_final : float
        Final altitude above sea level [m] (> h0).
    level_off : {"retrim", "capture"}
        How the take-off reaches level flight at h_final: re-trimmed for steady level flight
        when the climb crosses h_final (the study's step 7, default) or a smooth altitude
        capture (:mod:`enoise.flight.procedures`).
    level_duration : float
        Time flown in level flight after the level-off before ``finished`` [s] (> 0; 10 s
        default; a run that should go on until another stop condition sets it long).
    t_max : float
        Maximum simulation time [s].
    dT_isa, p_sl, wind_10m, wind_exponent : float
        Atmosphere (enoise.atmosphere.Atmosphere).
    thrust_source : {"table", "engine"}
    dt_internal : float
        Internal RK4 step [s].
    xcg, inertia, rolling_friction, rotation_rate : model options (airframe, ground).
    gains : AutopilotGains
    drag_enabled, thrust_enabled : bool
        Test hooks (vehicle docstring); the initial trim is always with drag and thrust.
    engine_angular_momentum : bool
        Include the engine rotor's angular momentum (gyroscopic coupling); False for tests of
        exact longitudinal/lateral decoupling.
    aero : callable or None
        Test hook: replaces the aero model's coefficient function.
    """

    mass: float = DEFAULT_MASS
    aero_model: str = "hifi"
    procedure: str = "takeoff"
    h0: float = 0.0
    V_t0: float = 150.0
    x0: float = 0.0
    a_c: float = G0
    theta_climb: float = math.radians(10.0)
    throttle_takeoff: float = 0.74
    V_cas_climb: float = 250.0 * KT
    throttle_climb: float = 0.74
    h_final: float = 1500.0
    level_off: str = "retrim"
    level_duration: float = 10.0
    t_max: float = 300.0
    dT_isa: float = 0.0
    p_sl: float = P0
    wind_10m: float = 0.0
    wind_exponent: float = 0.14
    thrust_source: str = "table"
    dt_internal: float = 0.025
    xcg: float = DEFAULT_XCG
    inertia: str = "scaled"
    rolling_friction: float = 0.025
    rotation_rate: float = math.radians(5.0)
    gains: ap.AutopilotGains = field(default_factory=ap.AutopilotGains)
    drag_enabled: bool = True
    thrust_enabled: bool = True
    engine_angular_momentum: bool = True
    aero: Callable | None = None

    def problems(self) -> list[str]:
        """Every parameter problem found (empty when valid), each naming value and range."""
        out = []

        def finite(name):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                out.append(f"{name} = {v!r}: must be a finite number")
                return False
            return True

        if finite("mass") and not self.mass > 0.0:
            out.append(f"mass = {self.mass} kg: must be positive")
        if self.aero_model not in AERO_MODELS:
            out.append(f"aero_model = {self.aero_model!r}: allowed {', '.join(AERO_MODELS)}")
        if self.procedure not in PROCEDURES:
            out.append(f"procedure = {self.procedure!r}: allowed {', '.join(PROCEDURES)}")
        if self.level_off not in LEVEL_OFF_MODES:
            out.append(f"level_off = {self.level_off!r}: allowed {', '.join(LEVEL_OFF_MODES)}")
        if finite("level_duration") and not 0.0 < self.level_duration <= 36000.0:
            out.append(f"level_duration = {self.level_duration} s: allowed 0..36000 s")
        if self.thrust_source not in THRUST_SOURCES:
            out.append(f"thrust_source = {self.thrust_source!r}: allowed "
                       f"{', '.join(THRUST_SOURCES)}")
        for name in ("throttle_takeoff", "throttle_climb"):
            if finite(name) and not 0.0 <= getattr(self, name) <= 1.0:
                out.append(f"{name} = {getattr(self, name)}: allowed 0..1")
        if finite("theta_climb") and not abs(self.theta_climb) <= math.radians(30.0) + 1e-12:
            out.append(f"theta_climb = {math.degrees(self.theta_climb):.2f} deg: allowed "
                       f"-30..30 deg")
        elif self.procedure == "takeoff" and not self.theta_climb > 0.0:
            out.append(f"theta_climb = {math.degrees(self.theta_climb):.2f} deg: a take-off "
                       f"needs a positive climb attitude (0..30 deg)")
        if finite("h0") and not -400.0 <= self.h0 <= 12000.0:
            out.append(f"h0 = {self.h0} m: allowed -400..12000 m")
        if finite("h_final") and self.procedure == "takeoff" and not self.h_final > self.h0:
            out.append(f"h_final = {self.h_final} m: must be above h0 = {self.h0} m")
        if self.procedure == "takeoff" and not self.h_final <= 15000.0:
            out.append(f"h_final = {self.h_final} m: allowed up to 15000 m")
        if finite("V_t0") and not 10.0 <= self.V_t0 <= 400.0:
            out.append(f"V_t0 = {self.V_t0} m/s: allowed 10..400 m/s")
        if finite("x0") and not abs(self.x0) <= 1e6:
            out.append(f"x0 = {self.x0} m: allowed -1e6..1e6 m")
        if finite("a_c") and self.procedure == "turn" and not 0.0 < self.a_c <= 9.0 * G0:
            out.append(f"a_c = {self.a_c} m/s^2: allowed 0 < a_c <= 9 g for a turn")
        if finite("V_cas_climb") and not 0.0 < self.V_cas_climb <= 400.0:
            out.append(f"V_cas_climb = {self.V_cas_climb} m/s: allowed 0..400 m/s")
        if finite("t_max") and not 0.0 < self.t_max <= 36000.0:
            out.append(f"t_max = {self.t_max} s: allowed 0..36000 s")
        if finite("dt_internal") and not 1e-4 <= self.dt_internal <= 0.05:
            out.append(f"dt_internal = {self.dt_internal} s: allowed 1e-4..0.05 s")
        for name in ("dT_isa", "p_sl", "wind_10m", "wind_exponent"):
            finite(name)
        if finite("xcg") and not 0.1 <= self.xcg <= 0.5:
            out.append(f"xcg = {self.xcg}: allowed 0.1..0.5 cbar")
        if finite("rolling_friction") and not 0.0 <= self.rolling_friction <= 0.1:
            out.append(f"rolling_friction = {self.rolling_friction}: allowed 0..0.1")
        return out


class F16Model:
    """The F-16 flown through a procedure (module docstring).

    Example (the study's take-off on the table engine, 0.1 s communication step)::

        m = F16Model(F16Parameters(procedure="takeoff", thrust_source="table"))
        n = 0
        while not m.finished:
            m.step(n * 0.1, 0.1)          # engine source: m.step(t, dt, thrust=...)
            n += 1
        out = m.outputs()                 # dict of the F16Flight outputs (SI)
        events = m.procedure.events       # phase_k: (t, x, h, V_t, V_cas) at entry

    Parameters
    ----------
    params : F16Parameters

    Raises
    ------
    ModelRangeError
        Invalid parameters (all problems in one message), KCAS below the stall speed.
    TrimError
        The level/turn trim or the lift-off speed does not exist.
    """

    def __init__(self, params: F16Parameters):
        problems = params.problems()
        if problems:
            raise ModelRangeError("invalid F16Flight parameters: " + "; ".join(problems))
        self.params = params
        self.atmosphere = Atmosphere(params.dT_isa, params.p_sl, params.wind_10m,
                                     params.wind_exponent)
        self.airframe = f16_airframe(params.mass, params.inertia, params.xcg)
        if not params.engine_angular_momentum:
            self.airframe = replace(self.airframe, heng=0.0)
        engine = "stevens_lewis"
        self.trim_vehicle = build_vehicle(params.aero_model, self.airframe, aero=params.aero,
                                          engine=engine)
        af = self.airframe
        self._mass_props = (af.mass, af.Jxx, af.Jyy, af.Jzz, af.Jxz, af.heng)
        self.vehicle = replace(self.trim_vehicle, drag_enabled=params.drag_enabled,
                               thrust_enabled=params.thrust_enabled)
        self.engine = self.vehicle.engine
        self.ground_params = GroundParameters(params.rolling_friction, params.rotation_rate)
        self.h_runway = params.h0 if params.procedure == "takeoff" else 0.0
        self._build_atmosphere_table()
        self._control_signs()
        self.n_lef = self.vehicle.lef.n_states
        self.takeoff_flap = 0.0
        self.V_lof = float("nan")
        self.V_rotate = float("nan")
        self.trim = None
        self.lift_off_elevator = 0.0
        self.ground_elevator = 0.0
        self.dVcas_dt = 0.0
        self.throttle_feedforward = 0.0
        self.thrust_required = 0.0
        self.thrust_slope = 1000.0
        self.level_trim = None
        self.t = 0.0
        self._n = 0
        self.thrust_input = 0.0
        self._stage1 = None
        self._state_version = 0
        self._ratio_cache = None
        x = np.zeros(N_FIXED + self.n_lef)
        if params.procedure == "takeoff":
            from . import high_lift

            self.takeoff_flap = high_lift.FLAP_MAX
            self._check_climb_speed()
            self.V_lof = lift_off_speed(self.trim_vehicle, self.atmosphere, params.h0,
                                        params.theta_climb, params.throttle_takeoff,
                                        self.takeoff_flap, 1.0)
            self.V_rotate = ROTATION_SPEED_RATIO * self.V_lof
            x[:N_RIGID] = rigid_state(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            x[I_POWER] = self.engine.power_command(params.throttle_takeoff)
            x[I_FLAP] = self.takeoff_flap
            x[I_GEAR] = 1.0
            _, p_s, _, _ = self.air(0.0)
            x[N_FIXED:] = self.vehicle.lef.initial_states(0.0, 0.0, p_s)
            self.procedure = TakeoffProcedure()
        else:
            alt = params.h0
            if params.procedure == "level":
                self.trim = trim_level(self.trim_vehicle, self.atmosphere, alt, params.V_t0)
            else:
                self.trim = trim_turn(self.trim_vehicle, self.atmosphere, alt, params.V_t0,
                                      params.a_c)
            tr = self.trim
            wind = self.wind(params.h0)
            # initial heading such that the ground track points along +x (with a trimmed
            # sideslip the heading differs from the track by about beta)
            psi0 = 0.0
            for _ in range(3):
                rb = rigid_state(tr.V_t, tr.alpha, tr.beta, tr.phi, tr.theta, psi0, tr.p, tr.q,
                                 tr.r, params.h0, wind_x=wind, x=params.x0)
                vn, ve, _vh = earth_velocity(rb)
                psi0 -= math.atan2(ve, vn)
            x[:N_RIGID] = rb
            x[I_POWER] = self.engine.power_command(tr.throttle)
            _, p_s, rho, _ = self.air(params.h0)
            x[N_FIXED:] = self.vehicle.lef.initial_states(tr.alpha, 0.5 * rho * tr.V_t**2, p_s)
            self.thrust_input = tr.thrust
            self._thrust_slope_at(alt, tr.mach)
            self.procedure = SteadyProcedure()
        self.x = x
        self.mode: ControlMode = self.procedure.initial_mode(self)
        self.signals = self._signals(self.x)
        self._V_cas_prev = self.signals["V_cas"]
        self.update_feedforward()

    # ------------------------------------------------------------------ set-up helpers
    def _build_atmosphere_table(self):
        lo = self.h_runway - 50.0
        hi = max(self.params.h_final, self.params.h0) + 6000.0
        hi = min(hi, 19990.0)
        n = int(math.ceil((hi - lo) / ATMOSPHERE_TABLE_STEP)) + 1
        alt = lo + ATMOSPHERE_TABLE_STEP * np.arange(n)
        T, p, rho, a = self.atmosphere.state(alt)
        self._atm_lo = lo
        self._atm_n = n
        self._atm = [list(map(float, v)) for v in (T, p, rho, a)]

    def air(self, h: float):
        """(T [K], p [Pa], rho [kg/m^3], a [m/s]) at height h above the runway, linearly
        interpolated in a 5 m table of :mod:`enoise.atmosphere` (relative error < 1e-7)."""
        s = (self.h_runway + h - self._atm_lo) / ATMOSPHERE_TABLE_STEP
        i = int(s)
        if not 0 <= i < self._atm_n - 1:
            raise ModelRangeError(f"altitude {self.h_runway + h:.0f} m outside the simulated "
                                  f"range {self._atm_lo:.0f}.."
                                  f"{self._atm_lo + ATMOSPHERE_TABLE_STEP * (self._atm_n - 1):.0f} m")
        f = s - i
        T, p, rho, a = self._atm
        return (T[i] + f * (T[i + 1] - T[i]), p[i] + f * (p[i + 1] - p[i]),
                rho[i] + f * (rho[i + 1] - rho[i]), a[i] + f * (a[i + 1] - a[i]))

    def wind(self, h: float) -> float:
        """Headwind [m/s] (air mass moving toward -x) for the aircraft at height h."""
        p = self.params
        if p.wind_10m == 0.0:
            return 0.0
        return float(atmosphere.wind_profile(max(h, 0.0) + CG_HEIGHT_ON_GROUND, p.wind_10m,
                                             p.wind_exponent))

    def _control_signs(self):
        """Signs of dCm/d(elevator), dCl/d(aileron), dCn/d(rudder) of the aero model, measured
        at alpha = 5 deg (the autopilots act through them)."""
        a = self.vehicle.aero
        xcg = self.airframe.xcg
        alpha, V = math.radians(5.0), 150.0
        d = math.radians(2.0)

        def c(de, da, dr):
            return a(alpha, 0.0, de, da, dr, 0.0, 0.0, 0.0, V, 0.0, 0.0, 0.0, xcg)

        self.sign_elevator = -math.copysign(1.0, c(d, 0, 0)[4] - c(-d, 0, 0)[4])
        self.sign_aileron = -math.copysign(1.0, c(0, d, 0)[3] - c(0, -d, 0)[3])
        self.sign_rudder = math.copysign(1.0, c(0, 0, d)[5] - c(0, 0, -d)[5])

    def stall_speed_cas(self) -> float:
        """Clean 1 g stall CAS [m/s] at sea level: sqrt(2 m g / (rho0 S CL_max)), CL_max the
        maximum lift coefficient of the aero model for alpha 0..45 deg (LEF on schedule)."""
        v = self.trim_vehicle
        V = 80.0
        rho = atmosphere.RHO0
        qbar = 0.5 * rho * V * V
        cl_max = 0.0
        for a_deg in np.arange(0.0, 45.01, 1.0):
            al = math.radians(float(a_deg))
            lef = v.lef.steady(al, qbar, P0)
            c = v.aero(al, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, V, lef, 0.0, 0.0, self.airframe.xcg)
            cl = c[0] * math.sin(al) - c[2] * math.cos(al)
            cl_max = max(cl_max, cl)
        return math.sqrt(2.0 * self.airframe.mass * G0 / (rho * self.airframe.S * cl_max))

    def _check_climb_speed(self):
        V_s = self.stall_speed_cas()
        if self.params.V_cas_climb <= V_s:
            raise ModelRangeError(
                f"V_cas_climb = {self.params.V_cas_climb:.1f} m/s "
                f"({self.params.V_cas_climb / KT:.0f} KCAS) is below the clean stall speed "
                f"{V_s:.1f} m/s ({V_s / KT:.0f} KCAS) at mass {self.airframe.mass:.0f} kg")

    # ------------------------------------------------------------------ procedure actions
    def apply(self, actions) -> None:
        """Apply a procedure's actions (:mod:`enoise.flight.procedures`) in order."""
        for action in actions:
            kind = type(action)
            if kind is proc.SetMode:
                self.mode = action.mode
            elif kind is proc.RecordEvent:
                s = self.signals
                self.procedure.events[action.name] = (self.t, s["x"], s["h"], s["V_t"],
                                                      s["V_cas"])
            elif kind is proc.StartRotation:
                self.set_rotation(self.ground_params.rotation_rate)
            elif kind is proc.ClampPitch:
                self.clamp_pitch(action.theta)
            elif kind is proc.BalanceGroundElevator:
                self.update_ground_elevator()
            elif kind is proc.LiftOff:
                self.lift_off()
                self.mode = replace(action.mode, elevator_0=self.lift_off_elevator)
            elif kind is proc.ResetOuterIntegrator:
                self.reset_outer_integrator()
            elif kind is proc.RetrimLevel:
                self.mode = action.mode
                self.retrim_level()
            elif kind is proc.CaptureLevel:
                self.capture_level(action.mode)
            else:
                raise TypeError(f"unknown procedure action {action!r}")

    def capture_level(self, mode: ControlMode) -> None:
        """Start the smooth level-off capture (``level_off = "capture"``) from ``mode``:
        altitude hold with the pitch attitude of the current flight-path error, the level
        trim's throttle as the auto-throttle's starting point, both integrators reset."""
        throttle_0 = self.level_trim_throttle()
        gamma_cmd, gamma = self.flight_path_errors(mode.h_ref)
        theta_0 = self.signals["theta"] - self.params.gains.k_gamma * (gamma_cmd - gamma)
        self.reset_outer_integrator()
        self.reset_throttle_integrator()
        self.mode = replace(mode, pitch="alt", theta_0=theta_0,
                            throttle_mode=self.auto_throttle_mode, throttle=throttle_0)
        self.update_feedforward()

    def set_rotation(self, rate: float):
        """Start the rotation on the runway (pitch rate state)."""
        self.x[11] = rate
        self._touch_state()

    def clamp_pitch(self, theta: float):
        """End of rotation: attitude exactly theta, no pitch rate."""
        x = self.x
        V_g = math.hypot(x[3], x[5])
        x[3], x[5] = V_g * math.cos(theta), V_g * math.sin(theta)
        x[6], x[7], x[8], x[9] = math.cos(0.5 * theta), 0.0, math.sin(0.5 * theta), 0.0
        x[11] = 0.0
        self._touch_state()

    def update_ground_elevator(self):
        """During the rotation the pilot holds the attitude with the elevator that balances the
        aerodynamic pitching moment (the gear then carries no pitching moment, and the
        transition to the pitch-attitude hold at lift-off is continuous); held over the next
        internal step. Same definition as in :func:`enoise.flight.trim.lift_off_speed`."""
        s = self.signals
        if s["V_t"] < 10.0:
            return
        T, p_s, rho, a = self.air(self.x[2])
        self.ground_elevator = moment_balance_elevator(
            self.vehicle, rho, p_s, s["V_t"], s["alpha"], min(max(self.x[I_FLAP], 0.0), FLAP_MAX),
            min(max(self.x[I_GEAR], 0.0), 1.0), s["q"])
        self._stage1 = None

    def lift_off(self):
        """Gear unloaded: stop the rotation; the PAH takes over from the elevator that
        balances the pitching moment at this instant."""
        x = self.x
        x[11] = 0.0
        T, p_s, rho, a = self.air(x[2])
        s = self.signals
        self.lift_off_elevator = moment_balance_elevator(
            self.vehicle, rho, p_s, s["V_t"], s["alpha"], min(max(x[I_FLAP], 0.0), FLAP_MAX),
            min(max(x[I_GEAR], 0.0), 1.0), 0.0)
        x[I_PITCH] = 0.0
        self._touch_state()

    def reset_outer_integrator(self):
        self.x[I_OUTER] = 0.0
        self._touch_state()

    def reset_throttle_integrator(self):
        self.x[I_THROTTLE] = 0.0
        self._touch_state()

    def level_trim_throttle(self) -> float:
        """Throttle of the level trim at h_final and V_cas_climb (the re-trim of the level-off);
        the current throttle when no such trim exists."""
        p = self.params
        T_amb, p_s, rho, a = self.air(p.h_final - self.h_runway)
        V_t = float(atmosphere.tas_from_cas(p.V_cas_climb, T_amb, p_s))
        try:
            self.level_trim = trim_level(self.trim_vehicle, self.atmosphere, p.h_final, V_t)
            self._thrust_slope_at(p.h_final, self.level_trim.mach)
            return self.level_trim.throttle
        except (TrimError, ModelRangeError) as exc:
            self.level_trim = exc
            return self.mode.throttle

    @property
    def auto_throttle_mode(self) -> str:
        """Throttle mode of the speed-holding segments: the S&L feedforward ("auto_ff") when
        the table engine acts, the thrust-feedback auto-thrust ("auto_thrust") when the
        engine's thrust input acts (the S&L throttle is not the engine's)."""
        return "auto_ff" if self.params.thrust_source == "table" else "auto_thrust"

    def retrim_level(self) -> ControlMode:
        """Re-trim for steady level flight at h_final (the study's section 3.1 step 7).

        The aircraft keeps its position (x, y), heading and calibrated airspeed; its height is
        set to h_final, and attitude, velocity, control surfaces, flaps and gear (retracted),
        leading-edge flap and throttle are set to those of the straight level trim
        (:func:`enoise.flight.trim.trim_level`) at that altitude and CAS.  Returns the control
        mode of the level segment: altitude hold about the trim attitude and elevator; the
        throttle steps to the trim's.  With the table engine the S&L power state is set to the
        trim's too (the discontinuity of the study's quasi-steady engine).  With the engine's
        thrust acting, the throttle steps to the S&L throttle of the trim thrust divided by
        the engine's measured thrust ratio r = T_engine / T_S&L at the climb throttle, and the
        auto-thrust loop then drives the engine's thrust to the required thrust.

        Raises TrimError (a ModelRangeError) when no level trim exists there.
        """
        p = self.params
        s = self.signals
        h = p.h_final - self.h_runway
        T_amb, p_amb, rho, _ = self.air(h)
        V_cas = min(s["V_cas"], p.V_cas_climb)
        V_t = float(atmosphere.tas_from_cas(V_cas, T_amb, p_amb))
        tr = trim_level(self.trim_vehicle, self.atmosphere, p.h_final, V_t)
        self.level_trim = tr
        x = self.x
        psi = math.atan2(2.0 * (x[6] * x[9] + x[7] * x[8]), 1.0 - 2.0 * (x[8] ** 2 + x[9] ** 2))
        x[:N_RIGID] = rigid_state(tr.V_t, tr.alpha, tr.beta, tr.phi, tr.theta, psi, tr.p, tr.q,
                                  tr.r, h, wind_x=self.wind(h), x=float(x[0]), y=float(x[1]))
        x[I_FLAP] = 0.0
        x[I_GEAR] = 0.0
        for i in (I_PITCH, I_OUTER, I_THROTTLE, I_ROLL):
            x[i] = 0.0
        x[N_FIXED:] = self.vehicle.lef.initial_states(tr.alpha, 0.5 * rho * tr.V_t ** 2, p_amb)
        eng = self.engine
        mach = tr.mach
        throttle = tr.throttle
        if p.thrust_source == "table":
            x[I_POWER] = eng.power_command(tr.throttle)
        else:
            ratio = 1.0
            table_thrust = eng.steady_thrust(s["throttle"], p.h_final, mach)
            if self.thrust_input > 0.0 and table_thrust > 0.0:
                ratio = self.thrust_input / table_thrust
            idle, _, t_max = eng.thrust_limits(p.h_final, mach)
            target = min(max(tr.thrust / ratio, idle), t_max)
            throttle = eng.throttle_for_thrust(target, p.h_final, mach)
        self._thrust_slope_at(p.h_final, mach)
        self._touch_state()
        mode = replace(self.mode, ground=False, rotating=False, pitch="alt", h_ref=h,
                       theta_0=tr.theta, elevator_0=tr.elevator, aileron_0=tr.aileron,
                       rudder_0=tr.rudder, V_ref=V_cas, throttle_mode=self.auto_throttle_mode,
                       throttle=throttle, flap_cmd=0.0, gear_cmd=0.0)
        self.mode = mode
        self.signals = self._signals(self.x)
        self.update_feedforward()
        self.signals = self._signals(self.x)  # outputs with the feedforward of the trim
        self._V_cas_prev = self.signals["V_cas"]
        self.dVcas_dt = 0.0
        return mode

    def _thrust_slope_at(self, altitude: float, mach: float) -> None:
        """Thrust per unit throttle [N] of the auto-thrust loop: the S&L table's
        (military - idle) / 0.77 at this condition (a scale for the loop gain)."""
        idle, mil, _ = self.engine.thrust_limits(altitude, mach)
        self.thrust_slope = max((mil - idle) / 0.77, 1000.0)

    def update_feedforward(self):
        """Auto-throttle feedforward, held over the next step: the thrust required for the
        current flight path, drag + m g sin(gamma) [N] (``thrust_required``), and in mode
        "auto_ff" the S&L throttle whose steady thrust equals it."""
        s = self.signals
        if s["V_t"] < 10.0 or self._mode.throttle_mode not in ("auto_ff", "auto_thrust"):
            return
        required = s["drag"] + self.airframe.mass * G0 * s["vh"] / s["V_t"]
        self.thrust_required = max(required, 0.0)
        if self._mode.throttle_mode == "auto_thrust":
            self._stage1 = self._with_thrust_loop_rate(self._stage1)
            return
        self._stage1 = None
        alt = self.h_runway + max(s["h"], 0.0)
        mach = s["Mach"]
        idle, _, t_max = self.engine.thrust_limits(alt, mach)
        required = min(max(required, idle), t_max)
        self.throttle_feedforward = self.engine.throttle_for_thrust(required, alt, mach)
        self._stage1 = None  # the cached first stage used the previous feedforward

    def _with_thrust_loop_rate(self, stage1):
        """The kept first RK4 stage (``_signals``) for a new ``thrust_required``: of the
        derivative only the auto-thrust integrator's rate depends on it (the throttle is its
        integrator's value), so that entry is evaluated again, as :meth:`_controls` does, at
        the stage's state, thrust input and V_cas; None stays None."""
        if stage1 is None or stage1[2] is not self._mode or stage1[4] != self._state_version:
            return None
        dx, ratio, mode, thrust_input, version = stage1
        _, d_thr = ap.auto_thrust(self.signals["V_cas"], mode.V_ref, thrust_input,
                                  float(self.x[I_THROTTLE]), mode.throttle,
                                  self.thrust_required, self._mass_props[0], self.thrust_slope,
                                  self.params.gains)
        dx = list(dx)
        dx[I_THROTTLE] = d_thr
        return (dx, ratio, mode, thrust_input, version)

    def flight_path_errors(self, h_ref: float):
        s = self.signals
        vh_cmd = ap.vertical_speed_command(s["h"], h_ref, self.params.gains)
        gamma_cmd = math.asin(ap.clip(vh_cmd / s["V_t"], -0.5, 0.5))
        gamma = math.asin(ap.clip(s["vh"] / s["V_t"], -1.0, 1.0))
        return gamma_cmd, gamma

    # ------------------------------------------------------------------ dynamics
    def _controls(self, x, mode: ControlMode, V_t, V_cas, alpha, beta, qbar, theta, phi, vh,
                  vx=0.0, vy=0.0, thrust_input=0.0):
        """Control positions and integrator derivatives of the current mode."""
        g = self.params.gains
        d_pitch = d_outer = d_thr = d_roll = d_track = 0.0
        if mode.ground:
            elevator = self.ground_elevator
            aileron = rudder = 0.0
        else:
            if mode.pitch == "cash":
                theta_ref, d_outer = ap.cas_hold(V_cas, mode.V_ref, self.dVcas_dt, x[I_OUTER],
                                                 mode.theta_0, g)
            elif mode.pitch == "alt":
                theta_ref, d_outer = ap.altitude_hold(x[2], vh, mode.h_ref, V_t, x[I_OUTER],
                                                      mode.theta_0, g)
            else:
                theta_ref = mode.theta_ref
            p_ref, q_ref, r_ref = ap.coordinated_rates(phi, theta, V_t, mode.turn_rate)
            phi_ref = mode.phi_ref
            if mode.track_hold:
                bank, d_track = ap.track_hold_bank(vx, vy, x[1], x[I_TRACK], g)
                phi_ref += bank
            elevator, d_pitch = ap.pitch_attitude_hold(theta, x[11], theta_ref, q_ref,
                                                       x[I_PITCH], mode.elevator_0, qbar,
                                                       self.sign_elevator, ELEVATOR_LIMIT, g)
            aileron, rudder, d_roll = ap.lateral_directional(
                phi, x[10], x[12], beta - mode.beta_ref, phi_ref, p_ref, r_ref, x[I_ROLL], qbar,
                self.sign_aileron, self.sign_rudder, AILERON_LIMIT, RUDDER_LIMIT, g,
                mode.aileron_0, mode.rudder_0)
        if mode.throttle_mode == "auto_thrust":
            throttle, d_thr = ap.auto_thrust(V_cas, mode.V_ref, thrust_input, x[I_THROTTLE],
                                             mode.throttle, self.thrust_required,
                                             self._mass_props[0], self.thrust_slope, g)
        elif mode.throttle_mode == "auto":
            throttle, d_thr = ap.auto_throttle(V_cas, mode.V_ref, x[I_THROTTLE], mode.throttle, g)
        elif mode.throttle_mode == "auto_ff":
            throttle, d_thr = ap.auto_throttle(V_cas, mode.V_ref, x[I_THROTTLE],
                                               self.throttle_feedforward, g)
        else:
            throttle = mode.throttle
        return elevator, aileron, rudder, throttle, (d_pitch, d_outer, d_thr, d_roll, d_track)

    def _evaluate(self, x, mode: ControlMode, thrust_input: float, cas_ratio: float,
                  full: bool = False):
        """State derivative as a list of floats (and, with ``full``, the output signals) at
        state x (array or list)."""
        if type(x) is not list:
            x = x.tolist()  # Python floats: scalar arithmetic is several times faster than numpy's
        h = x[2]
        T_amb, p_amb, rho, a_snd = self.air(h)
        wind = self.wind(h)
        q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
        C = body_to_ned(q0, q1, q2, q3)
        c0, c1, c2 = C
        u, v, w = x[3], x[4], x[5]
        # air-relative velocity: ground velocity + (wind, 0, 0) earth -> body (C^T)
        ua, va, wa = u + c0[0] * wind, v + c0[1] * wind, w + c0[2] * wind
        V_t, alpha, beta = wind_angles(ua, va, wa)
        qbar = 0.5 * rho * V_t * V_t
        mach = V_t / a_snd
        # 3-2-1 Euler angles from C (Stevens & Lewis section 1.8), clipped asin at +-90 deg
        n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
        theta = math.asin(max(-1.0, min(1.0, -c2[0] / n2)))
        phi = math.atan2(c2[1], c2[2])
        vh = -(c2[0] * u + c2[1] * v + c2[2] * w)
        vx = c0[0] * u + c0[1] * v + c0[2] * w
        vy = c1[0] * u + c1[1] * v + c1[2] * w
        V_cas = V_t * cas_ratio
        elevator, aileron, rudder, throttle, d_int = self._controls(
            x, mode, V_t, V_cas, alpha, beta, qbar, theta, phi, vh, vx, vy, thrust_input)
        eng = self.engine
        power = min(max(x[I_POWER], 0.0), 100.0)
        power_cmd = eng.power_command(throttle)
        d_power = eng.power_rate(power, power_cmd)
        if self.params.thrust_source == "table":
            thrust = eng.thrust(power, self.h_runway + max(h, 0.0), mach)
        else:
            thrust = thrust_input
        lef_states = x[N_FIXED:]
        lef = self.vehicle.lef.deflection(lef_states)
        d_lef = self.vehicle.lef.derivatives(lef_states, alpha, qbar, p_amb)
        flap, gear = x[I_FLAP], x[I_GEAR]
        drag = 0.0
        if ua >= MIN_AERO_SPEED or not mode.ground:
            out = self.vehicle.forces_moments(ua, va, wa, x[10], x[11], x[12], rho, elevator,
                                              aileron, rudder, lef, min(max(flap, 0.0), FLAP_MAX),
                                              min(max(gear, 0.0), 1.0), thrust)
            F, M = out[0:3], out[3:6]
            if full:
                c = out[10]
                qS = qbar * self.airframe.S
                drag = -qS * (c[0] * ua + c[1] * va + c[2] * wa) / V_t
        else:
            F = (thrust if self.vehicle.thrust_enabled else 0.0, 0.0, 0.0)
            M = (0.0, 0.0, 0.0)
        normal = 0.0
        if mode.ground:
            V_g = math.hypot(u, w)
            accel, normal = ground_acceleration(self.airframe.mass, F[0], F[2], 0.0, theta, V_g,
                                                self.ground_params)
            rate = x[11]
            c, s = math.cos(theta), math.sin(theta)
            d = [V_g, 0.0, 0.0, accel * c - V_g * s * rate, 0.0, accel * s + V_g * c * rate,
                 -0.5 * math.sin(0.5 * theta) * rate, 0.0, 0.5 * math.cos(0.5 * theta) * rate,
                 0.0, 0.0, 0.0, 0.0]
        else:
            if h < 0.0:
                # gear touching the runway again (a few mm just after lift-off): spring-damper
                # normal force N = -K h - D vh >= 0 along -down, K from a 5 cm static deflection,
                # 0.7 of critical damping (assumed oleo characteristics)
                mass = self._mass_props[0]
                K = mass * G0 / GEAR_STATIC_DEFLECTION
                N = max(-K * h - 1.4 * math.sqrt(K * mass) * vh, 0.0)
                normal = N
                F = (F[0] - N * c2[0], F[1] - N * c2[1], F[2] - N * c2[2])
            d = rigid_body_rates(x, C, F, M, *self._mass_props)
        d.append(d_power)
        d.append(ap.clip(5.0 * (mode.flap_cmd - flap), -FLAP_RATE, FLAP_RATE))
        d.append(ap.clip(5.0 * (mode.gear_cmd - gear), -1.0 / GEAR_TIME, 1.0 / GEAR_TIME))
        d.extend(d_int)
        d.extend(d_lef)
        if not full:
            return d, None
        if mode.throttle_mode == "auto_thrust":
            thrust_demand = ap.thrust_command(V_cas, mode.V_ref, self.thrust_required,
                                              self._mass_props[0], self.params.gains)
        else:
            thrust_demand = eng.steady_thrust(throttle, self.h_runway + max(h, 0.0), mach)
        psi = math.atan2(c1[0], c0[0])
        h_out = max(h, 0.0)
        sig = dict(x=x[0], y=x[1], h=h_out, altitude=self.h_runway + h_out, vx=vx, vy=vy,
                   vh=vh, V_t=V_t, V_cas=V_cas, Mach=mach,
                   phi=phi, theta=theta, psi=psi, alpha=alpha, beta=beta, p=x[10], q=x[11],
                   r=x[12], throttle=throttle, thrust_demand=thrust_demand,
                   thrust_applied=thrust if self.vehicle.thrust_enabled else 0.0,
                   p_amb=p_amb, T_amb=T_amb, rho_amb=rho, wind=wind, elevator=elevator,
                   aileron=aileron, rudder=rudder, lef=lef, flap=flap, gear=gear,
                   power=power, drag=drag, normal_force=normal if mode.ground else 0.0,
                   on_ground=bool(mode.ground))
        return d, sig

    def _cas_ratio(self, x) -> float:
        """V_cas / V_t at the state's altitude and Mach (held over one internal step).

        A pure function of x: the last result is kept for the same state (the outputs of a
        step and the first RK4 stage of the next one are evaluated at the same state)."""
        key = x.tobytes()
        cached = self._ratio_cache
        if cached is not None and cached[0] == key:
            return cached[1]
        h = x[2]
        T_amb, p_amb, rho, a_snd = self.air(h)
        ua, va, wa = air_relative_velocity(x, self.wind(h))
        V_t = math.sqrt(ua * ua + va * va + wa * wa)
        if V_t < 1e-3:
            ratio = math.sqrt(rho / atmosphere.RHO0)
        else:
            ratio = cas_from_tas_scalar(V_t, T_amb, p_amb) / V_t
        self._ratio_cache = (key, ratio)
        return ratio

    def _signals(self, x):
        """Output signals at x (current mode and input); the derivative of this evaluation is
        kept as the first RK4 stage of the next step (valid until mode, state or input change)."""
        ratio = self._cas_ratio(x)
        dx, sig = self._evaluate(x, self.mode, self.thrust_input, ratio, full=True)
        self._stage1 = (dx, ratio, self._mode, self.thrust_input, self._state_version)
        return sig

    @property
    def mode(self) -> ControlMode:
        return self._mode

    @mode.setter
    def mode(self, value: ControlMode):
        self._mode = value
        self._stage1 = None

    def _touch_state(self):
        """Mark an in-place change of the state vector (procedure events)."""
        self._state_version += 1
        self._stage1 = None

    def derivatives(self, x=None):
        """State derivative at x (the current state by default), current mode and inputs."""
        x = self.x if x is None else np.asarray(x, dtype=float)
        return np.array(self._evaluate(x, self.mode, self.thrust_input, self._cas_ratio(x))[0])

    def _rk4(self, h):
        """One classical RK4 step of length h [s] on Python float lists (the element-wise
        operations in the same order as numpy's ``x + (h / 6) * (k1 + 2 k2 + 2 k3 + k4)``,
        so the results are the same to the last bit, without numpy's per-call overhead)."""
        x, mode, T_in = self.x, self.mode, self.thrust_input
        st = self._stage1
        if st is not None and st[2] is mode and st[3] == T_in and st[4] == self._state_version:
            k1, ratio = st[0], st[1]
        else:
            ratio = self._cas_ratio(x)
            k1, _ = self._evaluate(x, mode, T_in, ratio)
        xl = x.tolist()
        hh = 0.5 * h
        k2, _ = self._evaluate([a + hh * b for a, b in zip(xl, k1)], mode, T_in, ratio)
        k3, _ = self._evaluate([a + hh * b for a, b in zip(xl, k2)], mode, T_in, ratio)
        k4, _ = self._evaluate([a + h * b for a, b in zip(xl, k3)], mode, T_in, ratio)
        h6 = h / 6.0
        xn = [a + h6 * (((b1 + 2.0 * b2) + 2.0 * b3) + b4)
              for a, b1, b2, b3, b4 in zip(xl, k1, k2, k3, k4)]
        if not math.isfinite(sum(xn)) and not all(map(math.isfinite, xn)):
            raise ModelRangeError(f"non-finite state at t = {self.t:.3f} s")
        if mode.ground:
            xn[2] = 0.0
        self.x = np.array(xn)
        self._state_version += 1

    def step(self, t: float, dt: float, thrust: float | None = None) -> bool:
        """Advance from t to t + dt [s] with internal RK4 steps on the grid n dt_internal.

        ``thrust`` [N] is the engine's thrust (thrust_source "engine"), held over the step.
        Returns the ``finished`` flag. Raises ModelRangeError when the aircraft leaves the
        models' range (e.g. hits the ground after lift-off, alpha beyond the tables).
        """
        if thrust is not None:
            if not math.isfinite(thrust):
                raise ModelRangeError(f"thrust input {thrust} is not finite")
            self.thrust_input = float(thrust)
        dti = self.params.dt_internal
        t_end = t + dt
        self.t = t
        while self.t < t_end - 1e-9 * dti:
            n_next = math.floor(self.t / dti + 1e-6) + 1
            t_next = min(n_next * dti, t_end)
            if abs(t_next - t_end) < 1e-9 * dti:
                t_next = t_end
            self._rk4(t_next - self.t)
            h_step = t_next - self.t
            self.t = t_next
            self.signals = self._signals(self.x)
            if h_step > 0.0:
                self.dVcas_dt = (self.signals["V_cas"] - self._V_cas_prev) / h_step
                if self._mode.pitch == "cash" and self.params.gains.k_a != 0.0:
                    self._stage1 = None
            self._V_cas_prev = self.signals["V_cas"]
            self.update_feedforward()
            if not self.mode.ground and self.x[2] < -0.5:
                raise ModelRangeError(f"the aircraft hit the ground at t = {self.t:.2f} s, "
                                      f"x = {self.x[0]:.0f} m")
            self.apply(self.procedure.update(self.t, self))
        return self.finished

    @property
    def phase(self) -> int:
        return self.procedure.phase

    @property
    def finished(self) -> bool:
        return self.procedure.finished or self.t >= self.params.t_max - 1e-9

    @property
    def timed_out(self) -> bool:
        return self.t >= self.params.t_max - 1e-9 and not self.procedure.finished

    def outputs(self) -> dict:
        """F16Flight outputs (SI) at the current time, plus a few extras."""
        s = dict(self.signals)
        s["phase"] = self.phase
        s["final_segment"] = bool(self.procedure.final_segment)
        s["finished"] = self.finished
        s["timed_out"] = self.timed_out
        for k, v in s.items():
            if isinstance(v, float) and not math.isfinite(v):
                raise ModelRangeError(f"output {k} is not finite at t = {self.t:.3f} s")
        return s

