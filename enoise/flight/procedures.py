"""Flight procedures of the NLR E-NoiSE study (ICAS 2010) as phase machines.

A procedure reads the aircraft it flies and returns actions (section "actions" below) that
the flight model applies; it never changes the model itself.

Take-off (``TakeoffProcedure``; the study's parametric take-off, section 3.1), phases:

1. ground roll at alpha = theta = 0, take-off flaps and gear down, throttle ``throttle_takeoff``,
   until the airspeed reaches V_r = 0.89 V_LOF, where V_LOF is the airspeed at which the gear
   unloads on the runway at the prescribed climb attitude ``theta_climb`` with flaps down
   (:func:`enoise.flight.trim.lift_off_speed`);
2. rotation at the ground model's rotation rate to ``theta_climb``, still on the runway,
   accelerating until lift-off (gear normal force <= 0); the elevator is the one that
   balances the pitching moment (as in the V_LOF definition), so lift-off is at V_LOF;
3. first climb with the pitch attitude hold (PAH) at ``theta_climb``, flaps and gear down;
4. when theta - alpha > 2 deg: flaps and gear retract (actuators), PAH continues;
5. at ``V_cas_climb`` (engaged with the CASH loop's lead, so the speed is captured without
   overshoot) the throttle is set to ``throttle_climb`` and the aircraft climbs at constant
   CAS (CASH autopilot on the elevator);
6. at ``h_final``, with ``level_off = "retrim"`` (default, the study's section 3.1 step 7): as
   soon as the climb crosses ``h_final`` the aircraft is re-trimmed for steady level flight at
   ``h_final`` and the climb CAS (:meth:`F16Model.retrim_level`): position kept, height set to
   ``h_final``, attitude, airspeed, control surfaces and throttle set to the level trim's, a
   discontinuity between two piecewise-continuous phases as in the study; the procedure goes
   straight to phase 7.  With ``level_off = "capture"`` (option) the aircraft levels off
   smoothly instead (phase 6: altitude hold with a constant-deceleration capture, the level
   trim's throttle as feedforward and an auto-throttle holding the CAS), also directly from
   phase 3 or 4 (with clean-up) when the final altitude comes before the climb CAS;
7. level flight at ``h_final`` and the climb CAS (altitude hold, auto-throttle; with the
   engine's thrust acting, the auto-thrust loop of :mod:`enoise.flight.autopilot`), entered
   at the re-trim or, after a capture, when the level-off is within LEVEL_HEIGHT_TOLERANCE
   (2 m) of ``h_final`` and LEVEL_RATE_TOLERANCE (0.5 m/s) of zero climb rate; ``finished``
   turns true ``level_duration`` (default 10 s) after that.

After lift-off the ground-track hold keeps the aircraft on the runway axis y = 0.

Level and turn (``SteadyProcedure``): start trimmed (straight level or coordinated level turn),
the ground track along +x, held by altitude hold, auto-throttle and the lateral-directional
autopilot (bank hold; level flight also holds the track y = 0);
one phase (1); ``finished`` at ``t_max``.

Every procedure also finishes at ``t_max`` (``timed_out`` then tells a procedure that did not
complete).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .autopilot import altitude_capture_due, cas_capture_lead

# Take-off phase numbers (the ``phase`` output).
GROUND_ROLL = 1
ROTATION = 2
FIRST_CLIMB = 3
CLEAN_UP = 4
CAS_CLIMB = 5
LEVEL_OFF = 6
LEVEL = 7

#: theta - alpha above which flaps and gear are retracted [rad] (study section 3.1).
RETRACT_MARGIN = math.radians(2.0)
#: V_r / V_LOF (study section 3.1).
ROTATION_SPEED_RATIO = 0.89
#: Level-flight criterion after a capture: height error [m], vertical speed [m/s].
LEVEL_HEIGHT_TOLERANCE = 2.0
LEVEL_RATE_TOLERANCE = 0.5
#: How a take-off reaches level flight (``level_off`` parameter).
LEVEL_OFF_MODES = ("retrim", "capture")
#: Phase names of the take-off (the ``phase`` output's numbers) and of level/turn flight.
TAKEOFF_PHASE_NAMES = {GROUND_ROLL: "ground roll", ROTATION: "rotation",
                       FIRST_CLIMB: "first climb", CLEAN_UP: "clean-up",
                       CAS_CLIMB: "second climb", LEVEL_OFF: "level-off", LEVEL: "level"}


@dataclass(frozen=True)
class ControlMode:
    """What the autopilots do in the current phase (replaced at each phase change)."""

    ground: bool = False
    rotating: bool = False
    pitch: str = "pah"  # "pah" | "cash" | "alt"
    theta_ref: float = 0.0
    theta_0: float = 0.0
    elevator_0: float = 0.0
    aileron_0: float = 0.0
    rudder_0: float = 0.0
    V_ref: float = 0.0
    h_ref: float = 0.0
    throttle_mode: str = "fixed"  # "fixed" | "auto" | "auto_ff" | "auto_thrust" (autopilot)
    throttle: float = 0.0
    phi_ref: float = 0.0
    track_hold: bool = False
    beta_ref: float = 0.0
    turn_rate: float | None = None
    flap_cmd: float = 0.0
    gear_cmd: float = 0.0


# ----------------------------------------------------------------------------------------
# actions: what a procedure asks of the aircraft it flies
# ----------------------------------------------------------------------------------------
#
# A procedure reads the aircraft (its signals, parameters and current control mode) and
# returns the changes it decides as a list of actions; the flight model applies them in order
# (:meth:`enoise.flight.simulation.F16Model.apply`).  The procedure thus holds only its phase
# logic and never changes the model's state itself.


@dataclass(frozen=True)
class SetMode:
    """Replace the control mode."""

    mode: ControlMode


@dataclass(frozen=True)
class StartRotation:
    """Start the rotation on the runway at the ground model's rotation rate."""


@dataclass(frozen=True)
class ClampPitch:
    """End of the rotation: attitude exactly ``theta`` [rad], no pitch rate."""

    theta: float


@dataclass(frozen=True)
class BalanceGroundElevator:
    """Hold the attitude on the runway with the elevator that balances the pitching moment."""


@dataclass(frozen=True)
class LiftOff:
    """Gear unloaded: stop the rotation and fly ``mode``, its pitch-attitude hold starting
    from the elevator that balances the pitching moment at this instant."""

    mode: ControlMode


@dataclass(frozen=True)
class ResetOuterIntegrator:
    """Zero the outer-loop (CAS or altitude) integrator."""


@dataclass(frozen=True)
class RetrimLevel:
    """Re-trim for steady level flight at h_final (the study's section 3.1 step 7), after
    setting ``mode`` (the flap and gear commands of a level-off before the climb CAS)."""

    mode: ControlMode


@dataclass(frozen=True)
class CaptureLevel:
    """Start the smooth level-off capture from ``mode``: altitude hold from the current
    flight-path error, the level trim's throttle as feedforward, integrators reset."""

    mode: ControlMode


@dataclass(frozen=True)
class RecordEvent:
    """Record ``name``: (t, x, h, V_t, V_cas) of the aircraft once the actions before this
    one are applied, in the procedure's ``events``."""

    name: str


Action = (SetMode | StartRotation | ClampPitch | BalanceGroundElevator | LiftOff
          | ResetOuterIntegrator | RetrimLevel | CaptureLevel | RecordEvent)


class TakeoffProcedure:
    """The study's take-off (module docstring) as a phase machine.

    ``initial_mode(aircraft)`` and ``update(t, aircraft)`` read the F16Model being flown
    (``signals``, ``params``, ``mode``, ``V_rotate``, ``dVcas_dt``, ``takeoff_flap``) and
    return the initial control mode and the list of actions of this instant.
    """

    def __init__(self):
        self.phase = GROUND_ROLL
        self.finished = False
        self.t_level = None
        self.events: dict[str, tuple] = {}

    def initial_mode(self, aircraft) -> ControlMode:
        p = aircraft.params
        return ControlMode(ground=True, theta_ref=0.0, throttle_mode="fixed",
                           throttle=p.throttle_takeoff, flap_cmd=aircraft.takeoff_flap,
                           gear_cmd=1.0, V_ref=p.V_cas_climb, h_ref=p.h_final - p.h0)

    def update(self, t: float, aircraft) -> list[Action]:
        """Phase transitions, checked after every internal integration step."""
        p = aircraft.params
        mode = aircraft.mode
        s = aircraft.signals
        if self.phase == GROUND_ROLL and s["V_t"] >= aircraft.V_rotate:
            return self._enter(ROTATION, replace(mode, rotating=True)) + [StartRotation()]
        if self.phase == ROTATION:
            actions: list[Action] = [BalanceGroundElevator()]
            if mode.rotating and s["theta"] >= p.theta_climb:
                mode = replace(mode, rotating=False)
                actions += [ClampPitch(p.theta_climb), SetMode(mode)]
            if s["normal_force"] <= 0.0:
                self.phase = FIRST_CLIMB
                actions += [LiftOff(replace(mode, ground=False, rotating=False, pitch="pah",
                                            track_hold=True, theta_ref=p.theta_climb)),
                            RecordEvent(f"phase_{FIRST_CLIMB}")]
            return actions
        if self.phase in (FIRST_CLIMB, CLEAN_UP) and self._final_altitude_due(aircraft):
            # final altitude reached before the climb CAS: clean up and level off directly
            return self._level_off(t, replace(mode, flap_cmd=0.0, gear_cmd=0.0), p)
        if self.phase == FIRST_CLIMB:
            if s["theta"] - s["alpha"] > RETRACT_MARGIN or self._cas_due(aircraft):
                return self._enter(CLEAN_UP, replace(mode, flap_cmd=0.0, gear_cmd=0.0))
        elif self.phase == CLEAN_UP:
            if self._cas_due(aircraft):
                g = p.gains
                e = s["V_cas"] - p.V_cas_climb
                theta_0 = s["theta"] - g.k_v * e - g.k_a * aircraft.dVcas_dt
                return [ResetOuterIntegrator()] + self._enter(
                    CAS_CLIMB, replace(mode, pitch="cash", theta_0=theta_0,
                                       throttle=p.throttle_climb))
        elif self.phase == CAS_CLIMB:
            if self._final_altitude_due(aircraft):
                return self._level_off(t, mode, p)
        elif self.phase == LEVEL_OFF:
            if (abs(s["h"] - mode.h_ref) < LEVEL_HEIGHT_TOLERANCE
                    and abs(s["vh"]) < LEVEL_RATE_TOLERANCE):
                self.t_level = t
                return self._enter(LEVEL, mode)
        elif self.phase == LEVEL:
            if t - self.t_level >= p.level_duration - 1e-9:
                if not self.finished:
                    self.events["finished"] = (t, s["x"], s["h"])
                self.finished = True
        return []

    @property
    def final_segment(self) -> bool:
        """True in the procedure's final, steady segment (level flight at h_final)."""
        return self.phase == LEVEL

    @staticmethod
    def _final_altitude_due(aircraft) -> bool:
        """Re-trim: the climb has reached h_final; capture: the level-off capture is due."""
        s = aircraft.signals
        p = aircraft.params
        h_ref = aircraft.mode.h_ref
        if p.level_off == "retrim":
            return s["h"] >= h_ref
        return altitude_capture_due(s["h"], s["vh"], h_ref, p.gains)

    def _level_off(self, t: float, mode: ControlMode, params) -> list[Action]:
        """Re-trim for level flight at h_final (phase 7) or start the smooth capture (phase 6)."""
        if params.level_off == "retrim":
            self.t_level = t
            self.phase = LEVEL
            return [RetrimLevel(mode), RecordEvent(f"phase_{LEVEL}")]
        self.phase = LEVEL_OFF
        return [RecordEvent(f"phase_{LEVEL_OFF}"), CaptureLevel(mode)]

    @staticmethod
    def _cas_due(aircraft) -> bool:
        """CAS capture: V_cas + tau dV_cas/dt >= V_ref, tau the CASH loop's lead time."""
        p = aircraft.params
        tau = cas_capture_lead(p.gains)
        return aircraft.signals["V_cas"] + tau * max(aircraft.dVcas_dt, 0.0) >= p.V_cas_climb

    def _enter(self, phase: int, mode: ControlMode) -> list[Action]:
        self.phase = phase
        return [RecordEvent(f"phase_{phase}"), SetMode(mode)]


class SteadyProcedure:
    """Level or turning flight held from a trim (module docstring)."""

    def __init__(self):
        self.phase = 1
        self.finished = False
        self.events: dict[str, tuple] = {}

    @staticmethod
    def initial_mode(aircraft) -> ControlMode:
        tr = aircraft.trim
        auto = aircraft.auto_throttle_mode
        return ControlMode(ground=False, pitch="alt", theta_ref=tr.theta, theta_0=tr.theta,
                           elevator_0=tr.elevator, aileron_0=tr.aileron, rudder_0=tr.rudder,
                           V_ref=tr.V_cas, h_ref=aircraft.params.h0,
                           throttle_mode="auto" if auto == "auto_ff" else auto,
                           throttle=tr.throttle, phi_ref=tr.phi, beta_ref=tr.beta,
                           track_hold=tr.a_c == 0.0,
                           turn_rate=tr.turn_rate if tr.a_c > 0.0 else None,
                           flap_cmd=0.0, gear_cmd=0.0)

    #: Level and turning flight are steady from the start.
    final_segment = True

    def update(self, t: float, aircraft) -> list[Action]:
        return []
