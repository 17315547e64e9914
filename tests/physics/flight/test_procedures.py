"""The take-off procedure as a phase machine, without the flight model.

Reference: the take-off of NLR's E-NoiSE study (ICAS 2010), section 3.1 steps 3-7:
V_r = 0.89 V_LOF, rotation to the prescribed pitch angle on the runway, lift-off, flaps and
gear retracted when theta - alpha exceeds 2 deg, the constant-KCAS climb at the second
throttle setting, the re-trim for level flight at the final altitude.  The procedure reads an
aircraft and returns actions; these tests feed it a stand-in aircraft (signals set by hand)
and check the actions and phases it returns.  Exact comparisons (the logic has no tolerance
of its own; the thresholds are the study's numbers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from enoise.flight import procedures as proc
from enoise.flight.autopilot import AutopilotGains
from enoise.flight.procedures import ControlMode, TakeoffProcedure


@dataclass
class Params:
    theta_climb: float = math.radians(10.0)
    throttle_takeoff: float = 0.74
    throttle_climb: float = 0.60
    V_cas_climb: float = 250 * 0.514444
    h_final: float = 1500.0
    h0: float = 0.0
    level_off: str = "retrim"
    level_duration: float = 10.0
    gains: AutopilotGains = field(default_factory=AutopilotGains)


@dataclass
class Aircraft:
    """Stand-in for the F16Model: what a procedure may read."""

    params: Params
    V_rotate: float = 70.0
    dVcas_dt: float = 0.0
    takeoff_flap: float = 0.35
    signals: dict = field(default_factory=dict)
    mode: ControlMode | None = None

    def set(self, **signals):
        base = dict(V_t=0.0, V_cas=0.0, theta=0.0, alpha=0.0, normal_force=1e5, h=0.0, vh=0.0,
                    x=0.0)
        base.update(self.signals)
        base.update(signals)
        self.signals = base

    def apply(self, actions):
        for a in actions:
            if isinstance(a, (proc.SetMode, proc.LiftOff, proc.RetrimLevel, proc.CaptureLevel)):
                self.mode = a.mode


def kinds(actions):
    return [type(a).__name__ for a in actions]


@pytest.fixture
def takeoff():
    aircraft = Aircraft(Params())
    procedure = TakeoffProcedure()
    aircraft.mode = procedure.initial_mode(aircraft)
    aircraft.set()
    return procedure, aircraft


def test_initial_mode_is_the_ground_roll_at_takeoff_throttle(takeoff):
    procedure, a = takeoff
    assert procedure.phase == proc.GROUND_ROLL
    assert a.mode.ground and a.mode.throttle == 0.74 and a.mode.throttle_mode == "fixed"
    assert a.mode.flap_cmd == a.takeoff_flap and a.mode.gear_cmd == 1.0
    assert a.mode.h_ref == 1500.0


def test_rotation_starts_at_the_rotation_speed(takeoff):
    """Step 3: the ground roll continues until V_r; at V_r the rotation starts."""
    procedure, a = takeoff
    a.set(V_t=69.99)
    assert procedure.update(1.0, a) == []
    a.set(V_t=70.0)
    actions = procedure.update(1.1, a)
    assert kinds(actions) == ["RecordEvent", "SetMode", "StartRotation"]
    assert actions[0].name == "phase_2" and actions[1].mode.rotating
    assert procedure.phase == proc.ROTATION


def test_rotation_holds_theta_climb_and_lifts_off_when_the_gear_unloads(takeoff):
    """Step 4: pitch to the prescribed theta on the runway, lift-off when the gear unloads."""
    procedure, a = takeoff
    a.set(V_t=70.0)
    a.apply(procedure.update(1.0, a))
    a.set(theta=math.radians(10.0), normal_force=2e4)
    actions = procedure.update(2.0, a)
    assert kinds(actions) == ["BalanceGroundElevator", "ClampPitch", "SetMode"]
    assert actions[1].theta == pytest.approx(math.radians(10.0), abs=0.0)
    a.apply(actions)
    assert not a.mode.rotating and procedure.phase == proc.ROTATION
    a.set(normal_force=0.0)
    actions = procedure.update(3.0, a)
    assert kinds(actions) == ["BalanceGroundElevator", "LiftOff", "RecordEvent"]
    lift_off = actions[1].mode
    assert not lift_off.ground and lift_off.pitch == "pah" and lift_off.track_hold
    assert lift_off.theta_ref == math.radians(10.0)
    assert procedure.phase == proc.FIRST_CLIMB


def climbing(procedure, a):
    a.set(V_t=70.0)
    a.apply(procedure.update(1.0, a))
    a.set(theta=math.radians(10.0), normal_force=0.0)
    a.apply(procedure.update(2.0, a))
    assert procedure.phase == proc.FIRST_CLIMB


def test_flaps_and_gear_retract_when_theta_minus_alpha_exceeds_2_deg(takeoff):
    """Step 5: clean-up at theta - alpha > 2 deg, not at 2 deg."""
    procedure, a = takeoff
    climbing(procedure, a)
    a.set(alpha=math.radians(8.0) + 1e-9, h=50.0, V_cas=90.0)
    assert procedure.update(5.0, a) == []
    a.set(alpha=math.radians(7.99))
    actions = procedure.update(5.1, a)
    assert kinds(actions) == ["RecordEvent", "SetMode"]
    assert actions[1].mode.flap_cmd == 0.0 and actions[1].mode.gear_cmd == 0.0
    assert procedure.phase == proc.CLEAN_UP


def test_constant_kcas_climb_at_the_second_throttle_then_retrim_at_h_final(takeoff):
    """Steps 6-7: the CASH climb at throttle_climb from the climb CAS, the re-trim at
    h_final, finished level_duration after it."""
    procedure, a = takeoff
    climbing(procedure, a)
    a.set(alpha=math.radians(5.0), h=100.0, V_cas=100.0)
    a.apply(procedure.update(5.0, a))
    assert procedure.phase == proc.CLEAN_UP
    a.set(V_cas=a.params.V_cas_climb)
    actions = procedure.update(20.0, a)
    assert kinds(actions) == ["ResetOuterIntegrator", "RecordEvent", "SetMode"]
    assert actions[2].mode.pitch == "cash" and actions[2].mode.throttle == 0.60
    a.apply(actions)
    assert procedure.phase == proc.CAS_CLIMB
    a.set(h=1499.9)
    assert procedure.update(60.0, a) == []
    a.set(h=1500.0)
    actions = procedure.update(61.0, a)
    assert kinds(actions) == ["RetrimLevel", "RecordEvent"]
    assert actions[1].name == "phase_7" and procedure.phase == proc.LEVEL
    assert procedure.final_segment and not procedure.finished
    procedure.update(70.9, a)
    assert not procedure.finished
    procedure.update(71.0, a)
    assert procedure.finished and procedure.events["finished"][0] == 71.0


def test_capture_option_levels_off_through_phase_6(takeoff):
    """level_off = "capture": the capture action, then level within 2 m and 0.5 m/s."""
    procedure, a = takeoff
    a.params.level_off = "capture"
    climbing(procedure, a)
    a.set(h=1400.0, vh=60.0, V_cas=100.0, alpha=math.radians(9.5))
    actions = procedure.update(40.0, a)
    assert kinds(actions) == ["RecordEvent", "CaptureLevel"]
    assert actions[1].mode.flap_cmd == 0.0       # level-off before the climb CAS cleans up
    a.apply(actions)
    assert procedure.phase == proc.LEVEL_OFF
    a.set(h=1497.9, vh=0.1)
    assert procedure.update(60.0, a) == []
    a.set(h=1498.1, vh=0.49)
    assert kinds(procedure.update(61.0, a)) == ["RecordEvent", "SetMode"]
    assert procedure.phase == proc.LEVEL


def test_procedure_holds_no_reference_to_the_aircraft(takeoff):
    """The procedure's state is its phase, its timer and its events only."""
    procedure, _ = takeoff
    assert set(vars(procedure)) == {"phase", "finished", "t_level", "events"}
