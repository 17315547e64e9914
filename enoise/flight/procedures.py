"""Flight procedures of the NLR E-NoiSE study (ICAS 2010) as phase machines.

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


class TakeoffProcedure:
    """The study's take-off (module docstring); ``model`` is the F16Model being flown."""

    def __init__(self, model):
        self.model = model
        self.phase = GROUND_ROLL
        self.finished = False
        self.t_level = None
        self.events: dict[str, tuple] = {}

    def initial_mode(self) -> ControlMode:
        m = self.model
        return ControlMode(ground=True, theta_ref=0.0, throttle_mode="fixed",
                           throttle=m.params.throttle_takeoff, flap_cmd=m.takeoff_flap,
                           gear_cmd=1.0, V_ref=m.params.V_cas_climb,
                           h_ref=m.params.h_final - m.params.h0)

    def update(self, t: float) -> None:
        """Phase transitions, checked after every internal integration step."""
        m = self.model
        mode = m.mode
        s = m.signals
        if self.phase == GROUND_ROLL and s["V_t"] >= m.V_rotate:
            self._enter(ROTATION, t, replace(mode, rotating=True))
            m.set_rotation(m.ground_params.rotation_rate)
        elif self.phase == ROTATION:
            m.update_ground_elevator()
            if mode.rotating and s["theta"] >= m.params.theta_climb:
                m.clamp_pitch(m.params.theta_climb)
                m.mode = mode = replace(mode, rotating=False)
            if s["normal_force"] <= 0.0:
                m.lift_off()
                self._enter(FIRST_CLIMB, t, replace(
                    m.mode, ground=False, rotating=False, pitch="pah", track_hold=True,
                    theta_ref=m.params.theta_climb, elevator_0=m.lift_off_elevator))
        elif self.phase in (FIRST_CLIMB, CLEAN_UP) and self._final_altitude_due(mode):
            # final altitude reached before the climb CAS: clean up and level off directly
            self._level_off(t, replace(mode, flap_cmd=0.0, gear_cmd=0.0))
        elif self.phase == FIRST_CLIMB:
            if s["theta"] - s["alpha"] > RETRACT_MARGIN:
                self._enter(CLEAN_UP, t, replace(mode, flap_cmd=0.0, gear_cmd=0.0))
            elif self._cas_due():
                self._enter(CLEAN_UP, t, replace(mode, flap_cmd=0.0, gear_cmd=0.0))
        elif self.phase == CLEAN_UP:
            if self._cas_due():
                g = m.params.gains
                e = s["V_cas"] - m.params.V_cas_climb
                theta_0 = s["theta"] - g.k_v * e - g.k_a * m.dVcas_dt
                m.reset_outer_integrator()
                self._enter(CAS_CLIMB, t, replace(mode, pitch="cash", theta_0=theta_0,
                                                  throttle=m.params.throttle_climb))
        elif self.phase == CAS_CLIMB:
            if self._final_altitude_due(mode):
                self._level_off(t, mode)
        elif self.phase == LEVEL_OFF:
            if (abs(s["h"] - mode.h_ref) < LEVEL_HEIGHT_TOLERANCE
                    and abs(s["vh"]) < LEVEL_RATE_TOLERANCE):
                self.t_level = t
                self._enter(LEVEL, t, mode)
        elif self.phase == LEVEL:
            if t - self.t_level >= m.params.level_duration - 1e-9:
                if not self.finished:
                    self.events["finished"] = (t, s["x"], s["h"])
                self.finished = True

    @property
    def final_segment(self) -> bool:
        """True in the procedure's final, steady segment (level flight at h_final)."""
        return self.phase == LEVEL

    def _final_altitude_due(self, mode: ControlMode) -> bool:
        """Re-trim: the climb has reached h_final; capture: the level-off capture is due."""
        s = self.model.signals
        if self.model.params.level_off == "retrim":
            return s["h"] >= mode.h_ref
        return altitude_capture_due(s["h"], s["vh"], mode.h_ref, self.model.params.gains)

    def _level_off(self, t: float, mode: ControlMode) -> None:
        """Re-trim for level flight at h_final (phase 7) or start the smooth capture (phase 6)."""
        m = self.model
        if m.params.level_off == "retrim":
            self.t_level = t
            m.mode = mode  # flap/gear commands of a direct level-off before the climb CAS
            self._enter(LEVEL, t, m.retrim_level())
            return
        s = m.signals
        throttle_0 = m.level_trim_throttle()
        gamma_cmd, gamma = m.flight_path_errors(mode.h_ref)
        theta_0 = s["theta"] - m.params.gains.k_gamma * (gamma_cmd - gamma)
        m.reset_outer_integrator()
        m.reset_throttle_integrator()
        self._enter(LEVEL_OFF, t, replace(mode, pitch="alt", theta_0=theta_0,
                                          throttle_mode=m.auto_throttle_mode,
                                          throttle=throttle_0))
        m.update_feedforward()

    def _cas_due(self) -> bool:
        """CAS capture: V_cas + tau dV_cas/dt >= V_ref, tau the CASH loop's lead time."""
        m = self.model
        tau = cas_capture_lead(m.params.gains)
        return m.signals["V_cas"] + tau * max(m.dVcas_dt, 0.0) >= m.params.V_cas_climb

    def _enter(self, phase: int, t: float, mode: ControlMode) -> None:
        s = self.model.signals
        self.events[f"phase_{phase}"] = (t, s["x"], s["h"], s["V_t"], s["V_cas"])
        self.phase = phase
        self.model.mode = mode


class SteadyProcedure:
    """Level or turning flight held from a trim (module docstring)."""

    def __init__(self, model):
        self.model = model
        self.phase = 1
        self.finished = False
        self.events: dict[str, tuple] = {}

    def initial_mode(self) -> ControlMode:
        m = self.model
        tr = m.trim
        return ControlMode(ground=False, pitch="alt", theta_ref=tr.theta, theta_0=tr.theta,
                           elevator_0=tr.elevator, aileron_0=tr.aileron, rudder_0=tr.rudder,
                           V_ref=tr.V_cas, h_ref=m.params.h0,
                           throttle_mode="auto" if m.auto_throttle_mode == "auto_ff"
                           else m.auto_throttle_mode,
                           throttle=tr.throttle, phi_ref=tr.phi, beta_ref=tr.beta,
                           track_hold=tr.a_c == 0.0,
                           turn_rate=tr.turn_rate if tr.a_c > 0.0 else None,
                           flap_cmd=0.0, gear_cmd=0.0)

    #: Level and turning flight are steady from the start.
    final_segment = True

    def update(self, t: float) -> None:
        return None
