"""The parametric take-off of the NLR E-NoiSE study flown by enoise.flight.simulation.F16Model.

References: NLR E-NoiSE study (de Bruin & Tuinstra, ICAS 2010 / NLR-TP-2010-495) take-off
procedure (section 3.1) and its trends: figure 13 (higher climb KCAS -> the constant-CAS
segment starts later and climbs shallower), figure 23 (a headwind shortens the ground distance
to the final altitude). Tolerances: CAS hold +-2 kt, level-off +-10 m;
integration: final position change < 0.1 % when the communication step is halved.
The level-off is the study's re-trim at the final altitude (section 3.1 step 7) by default;
the smooth capture option is tested beside it.
"""

import math

import numpy as np
import pytest

from enoise.flight import procedures as P
from enoise.flight.simulation import KT, F16Model, F16Parameters

slow = pytest.mark.slow


def fly(dt=0.1, t_stop=None, thrust_loop=False, **kw):
    """Fly a take-off; record the outputs at every communication step. With ``thrust_loop``
    the model runs on thrust_source "engine" fed with its own thrust_demand of the previous
    step (a table-derived thrust input, as an engine FMU in thrust mode would give)."""
    params = F16Parameters(procedure="takeoff", t_max=kw.pop("t_max", 200.0),
                           thrust_source="engine" if thrust_loop else "table", **kw)
    m = F16Model(params)
    rec = []
    thrust = m.outputs()["thrust_demand"]
    n = 0
    with np.errstate(all="raise"):
        while not m.finished:
            m.step(n * dt, dt, thrust if thrust_loop else None)
            n += 1
            o = m.outputs()
            rec.append(o)
            thrust = o["thrust_demand"]
            if t_stop is not None and n * dt >= t_stop - 1e-9:
                break
    track = {k: np.array([r[k] for r in rec], dtype=float) for k in rec[0] if k != "on_ground"}
    track["t"] = dt * np.arange(1, n + 1)
    track["on_ground"] = np.array([r["on_ground"] for r in rec])
    return m, track


@pytest.fixture(scope="module", params=["hifi", "lofi"])
def baseline(request):
    return fly(aero_model=request.param, theta_climb=math.radians(10.0), throttle_takeoff=0.74,
               V_cas_climb=250.0 * KT, throttle_climb=0.74, h_final=1500.0)


def level_start(m) -> float:
    """Time [s] the take-off left its climb: the re-trim (phase 7) or the capture (phase 6)."""
    ev = m.procedure.events
    return ev["phase_6"][0] if "phase_6" in ev else ev["phase_7"][0]


def test_takeoff_lifts_off_cleans_up_holds_cas_levels_and_finishes(baseline):
    """theta 10 deg, throttle 0.74, 250 KCAS, 1500 m: lifts off, retracts flaps and gear,
    holds 250 KCAS +-2 kt in the constant-CAS climb (from 10 s after its capture to the
    level-off), is re-trimmed at 1500 m (phases 2, 3, 4, 5, then 7 directly) and holds
    1500 m +-1 m without overshoot, finishes (not by time-out)."""
    m, tr = baseline
    ev = m.procedure.events
    assert m.finished and not m.timed_out
    assert [k for k in ev if k.startswith("phase_")] == [f"phase_{i}" for i in (2, 3, 4, 5, 7)]
    airborne = ~tr["on_ground"]
    assert airborne.any() and tr["h"][airborne].max() > 1400.0
    t5, t6 = ev["phase_5"][0], level_start(m)
    cas_seg = (tr["t"] >= t5 + 10.0) & (tr["t"] < t6)
    assert cas_seg.sum() > 50
    kcas = tr["V_cas"][cas_seg] / KT
    assert np.max(np.abs(kcas - 250.0)) < 2.0, (kcas.min(), kcas.max())
    assert tr["flap"][cas_seg].max() < math.radians(0.1) and tr["gear"][cas_seg].max() < 0.01
    after = tr["t"] >= t6
    assert np.max(np.abs(tr["h"][after] - 1500.0)) < 1.0
    assert tr["h"].max() < 1501.0
    assert np.all(np.isfinite(np.column_stack([v for k, v in tr.items() if k != "on_ground"])))


def test_takeoff_stays_on_the_runway_axis(baseline):
    """The take-off is flown along the runway axis (ground-track hold after lift-off): the
    lateral offset stays below 2 m and the bank below 2 deg (the gyroscopic coupling and the
    TP-1538 lateral asymmetry would otherwise drift the track; a footprint symmetric about
    the axis needs this); h never below 0 in the output."""
    m, tr = baseline
    assert np.max(np.abs(tr["y"])) < 2.0
    assert np.max(np.abs(tr["phi"])) < math.radians(2.0)
    assert tr["h"].min() >= 0.0


def test_ground_roll_and_rotation(baseline):
    """Procedure steps (study section 3.1): alpha = theta = 0 on the ground roll, rotation at
    V_r = 0.89 V_LOF (within one integration step's speed change, 0.1 m/s), flaps 20 deg and
    gear down until theta - alpha > 2 deg, lift-off when the gear unloads near V_LOF (+-5 %)."""
    m, tr = baseline
    ev = m.procedure.events
    roll = tr["phase"] == P.GROUND_ROLL
    assert np.max(np.abs(tr["theta"][roll])) < 1e-12 and np.max(np.abs(tr["alpha"][roll])) < 1e-12
    assert ev["phase_2"][3] == pytest.approx(0.89 * m.V_lof, abs=0.1)
    assert ev["phase_3"][3] == pytest.approx(m.V_lof, rel=0.05)
    before = tr["t"] < ev["phase_4"][0]
    assert np.all(tr["gear"][before] > 0.999) and np.all(tr["flap"][before] > math.radians(19.9))
    i4 = np.searchsorted(tr["t"], ev["phase_4"][0] - 1e-9)
    assert math.degrees(tr["theta"][i4] - tr["alpha"][i4]) > 2.0


@pytest.mark.parametrize("aero_model", ["lofi"])
def test_communication_step_halving(aero_model):
    """With the thrust fed back through the input once per communication
    step, the position at t = 80 s changes by less than 0.1 % of the distance flown when the
    communication step is halved (0.1 s -> 0.05 s); the internal RK4 grid is fixed."""
    _, a = fly(0.1, t_stop=80.0, thrust_loop=True, aero_model=aero_model)
    _, b = fly(0.05, t_stop=80.0, thrust_loop=True, aero_model=aero_model)
    pa = np.array([a["x"][-1], a["h"][-1]])
    pb = np.array([b["x"][-1], b["h"][-1]])
    assert np.linalg.norm(pa - pb) / np.linalg.norm(pb) < 1e-3
    assert pb[1] > 1000.0


def _cas_study(aero_model):
    runs = {}
    for kcas in (250.0, 300.0, 350.0):
        m, tr = fly(aero_model=aero_model, V_cas_climb=kcas * KT)
        ev = m.procedure.events
        t5, t6 = ev["phase_5"][0], level_start(m)
        seg = (tr["t"] >= t5) & (tr["t"] < t6)
        gamma = np.degrees(np.arcsin(tr["vh"][seg] / tr["V_t"][seg]))
        runs[kcas] = (t5, float(np.mean(gamma)), m.finished and not m.timed_out)
    return runs


@pytest.mark.parametrize("aero_model", ["lofi", pytest.param("hifi", marks=slow)])
def test_higher_climb_speed_starts_later_and_climbs_shallower(aero_model):
    """Study fig. 13: at 300 and 350 KCAS the constant-CAS segment starts later and its mean
    flight-path angle (over the whole segment, capture included) is smaller than at
    250 KCAS (strictly ordered), all runs finish."""
    r = _cas_study(aero_model)
    assert r[250.0][0] < r[300.0][0] < r[350.0][0]
    assert r[250.0][1] > r[300.0][1] > r[350.0][1]
    assert all(v[2] for v in r.values())


@pytest.mark.parametrize("aero_model", ["lofi", pytest.param("hifi", marks=slow)])
def test_headwind_shortens_ground_distance_to_final_altitude(aero_model):
    """Study fig. 23: a 15 m/s headwind at 10 m (power law, exponent 0.14) shortens the ground
    distance at which 1490 m is first reached, and the ground roll; a 5 m/s tailwind
    lengthens both (and the take-off still works with the air coming from behind at rest)."""
    out = {}
    for wind in (-5.0, 0.0, 15.0):
        m, tr = fly(aero_model=aero_model, wind_10m=wind)
        i = int(np.argmax(tr["h"] >= 1490.0))
        assert tr["h"][i] >= 1490.0
        out[wind] = (tr["x"][i], m.procedure.events["phase_3"][1])
    assert out[15.0][0] < out[0.0][0] < out[-5.0][0]
    assert out[15.0][1] < out[0.0][1] < out[-5.0][1]


@pytest.mark.parametrize("level_off", ["retrim", "capture"])
def test_final_altitude_below_the_cas_capture(level_off):
    """Procedure logic: with 400 KCAS and a final altitude of 300 m the aircraft reaches the
    final altitude before the climb CAS; it cleans up and levels off at 300 m directly from
    the first climb (no constant-CAS phase): re-trimmed at its CAS of that moment (held
    +-1 kt, height +-1 m), or captured (+-10 m) and accelerated towards the climb CAS."""
    m, tr = fly(aero_model="lofi", V_cas_climb=400.0 * KT, h_final=300.0, level_off=level_off)
    ev = m.procedure.events
    assert m.finished and not m.timed_out
    assert "phase_5" not in ev and ("phase_6" in ev) == (level_off == "capture")
    assert tr["flap"][-1] < 1e-3 and tr["gear"][-1] < 1e-3
    level = tr["t"] >= level_start(m)
    if level_off == "capture":
        assert tr["h"].max() < 310.0 and abs(tr["h"][-1] - 300.0) < 10.0
        assert tr["V_cas"][-1] > tr["V_cas"][level][0] + 5.0
    else:
        assert np.max(np.abs(tr["h"][level] - 300.0)) < 1.0
        kcas = tr["V_cas"][level] / KT
        assert np.max(np.abs(kcas - kcas[0])) < 1.0, (kcas.min(), kcas.max())


def test_retrim_at_final_altitude_is_the_level_trim():
    """Study section 3.1 step 7: at the final altitude the aircraft is re-trimmed for steady
    level flight with a step of throttle.  Checked against the level trim at 1500 m and the
    climb CAS (enoise.flight.trim.trim_level): the first level sample has the trim's pitch
    (0.05 deg), alpha and throttle (1e-3); the throttle steps down from 0.74 at once; the level
    segment then holds 1500 m +-0.5 m and its CAS +-0.5 kt (table thrust: the trim is exact,
    only the autopilots' small corrections remain)."""
    m, tr = fly(aero_model="hifi", level_duration=30.0)
    t7 = m.procedure.events["phase_7"][0]
    trim = m.level_trim
    i = int(np.searchsorted(tr["t"], t7 - 1e-9))
    assert tr["phase"][i] == P.LEVEL and tr["phase"][i - 1] == P.CAS_CLIMB
    assert math.degrees(abs(tr["theta"][i] - trim.theta)) < 0.05
    assert math.degrees(abs(tr["alpha"][i] - trim.alpha)) < 0.05
    assert abs(tr["throttle"][i] - trim.throttle) < 1e-3 and tr["throttle"][i - 1] == 0.74
    level = tr["t"] >= t7
    assert np.max(np.abs(tr["h"][level] - 1500.0)) < 0.5
    kcas = tr["V_cas"][level] / KT
    assert np.max(np.abs(kcas - trim.V_cas / KT)) < 0.5, (kcas.min(), kcas.max())


def test_capture_option_levels_off_smoothly():
    """The smooth altitude capture (level_off = "capture"): phases 2-7 in order, the climb
    rate brought to zero without overshoot above 1510 m, level within 10 m of 1500 m at the
    end, and the capture starts below the final altitude (the re-trim starts at it)."""
    m, tr = fly(aero_model="lofi", level_off="capture")
    ev = m.procedure.events
    assert [k for k in ev if k.startswith("phase_")] == [f"phase_{i}" for i in range(2, 8)]
    assert ev["phase_6"][2] < 1490.0
    assert tr["h"].max() < 1510.0 and abs(tr["h"][-1] - 1500.0) < 10.0


def test_gear_touch_after_lift_off_stays_at_mm_level():
    """The output h is clamped at 0 (simulation docstring); the state's gear penetration when
    the aircraft settles on the spring-damper gear just after lift-off (5 cm static
    deflection, 0.7 critical damping) must stay at mm level: below 10 mm at every internal
    step of the steepest rotation (theta_climb 15 deg, full afterburner, first 35 s), and the
    output h never negative."""
    m = F16Model(F16Parameters(procedure="takeoff", thrust_source="table",
                               theta_climb=math.radians(15.0), throttle_takeoff=1.0))
    lowest, n = 0.0, 0
    rk4 = m._rk4

    def watched(h):
        nonlocal lowest
        rk4(h)
        if not m.mode.ground:
            lowest = min(lowest, m.x[2])

    m._rk4 = watched
    while m.t < 35.0:
        m.step(n * 0.1, 0.1)
        n += 1
        assert m.outputs()["h"] >= 0.0
    assert m.phase >= 4  # airborne, in the first climb
    assert -0.010 < lowest <= 0.0
