"""F16Flight FMU through fmpy: model description (interface contract), fmpy validate, each
procedure with both thrust sources, and bad parameters rejected at initialisation.

References: the F16Flight interface contract (names, SI units); the library model
(enoise.flight.simulation.F16Model) for the trajectories, which the FMU must reproduce
exactly (same code, same internal grid: 1e-9 relative); F16Parameters' documented ranges for
bad input.
Every FMU instance runs in its own child process (pythonfmu re-instantiation crashes:
https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228).
"""

import json
import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from enoise.flight.simulation import KT, F16Model, F16Parameters
from tests.fmus.fmu_child import run_child

PARAMETERS = ["mass", "aero_model", "procedure", "h0", "V_t0", "a_c", "theta_climb",
              "throttle_takeoff", "V_cas_climb", "throttle_climb", "h_final", "t_max", "dT_isa",
              "p_sl", "wind_10m", "wind_exponent", "thrust_source"]
OUTPUTS = ["x", "y", "h", "altitude", "vx", "vy", "vh", "V_t", "V_cas", "Mach", "phi", "theta", "psi",
           "alpha", "beta", "p", "q", "r", "throttle", "thrust_demand", "p_amb", "T_amb",
           "rho_amb", "wind", "elevator", "lef", "flap", "gear", "on_ground", "phase", "finished"]

_DRIVER = r"""
import json, sys
from fmpy.fmi1 import FMICallException
from tests.fmus.fmu_child import open_fmu
path, unzip, spec = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
fmu, var, messages = open_fmu(path, unzip, "f16")
def get(name):
    v = var[name]
    if v.type == "Real":
        return fmu.getReal([v.valueReference])[0]
    if v.type == "Integer":
        return fmu.getInteger([v.valueReference])[0]
    return bool(fmu.getBoolean([v.valueReference])[0])
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
for name, value in spec["parameters"].items():
    if isinstance(value, str):
        fmu.setString([var[name].valueReference], [value])
    else:
        fmu.setReal([var[name].valueReference], [float(value)])
out = {"failed_at": None, "error": "", "messages": messages, "track": {}}
try:
    fmu.exitInitializationMode()
except FMICallException as exc:
    out["failed_at"], out["error"] = "init", str(exc)
if out["failed_at"] is None:
    names = spec["record"]
    track = {n: [] for n in names}
    dt, n_max = spec["dt"], int(round(spec["stop"] / spec["dt"]))
    thrust = None
    if spec["feed"] == "table":
        from enoise.flight import thrust_table
    for n in range(n_max):
        if spec["feed"] == "table":
            thrust = thrust_table.steady_thrust(min(max(get("throttle"), 0.0), 1.0),
                                                spec["h_runway"] + max(get("h"), 0.0),
                                                min(get("Mach"), 1.0))
            fmu.setReal([var["thrust"].valueReference], [thrust])
        elif spec["feed"] == "constant":
            fmu.setReal([var["thrust"].valueReference], [spec["thrust"]])
        try:
            fmu.doStep(currentCommunicationPoint=n * dt, communicationStepSize=dt)
        except FMICallException as exc:
            out["failed_at"], out["error"] = "step", str(exc)
            break
        for name in names:
            track[name].append(get(name))
        if get("finished"):
            break
    out["track"] = track
    fmu.terminate()
    fmu.freeInstance()
print(json.dumps(out))
sys.stdout.flush()
"""


@pytest.fixture(scope="module")
def f16_fmu(built_fmu):
    return built_fmu("F16Flight")


def run_fmu(path, tmp_path, parameters, stop=200.0, dt=0.1, feed="none", thrust=0.0,
            record=("x", "y", "h", "vh", "V_t", "V_cas", "psi", "phi", "phase", "finished",
                    "throttle", "thrust_demand", "on_ground")):
    spec = dict(parameters=parameters, stop=stop, dt=dt, feed=feed, thrust=thrust,
                record=list(record), h_runway=parameters.get("h0", 0.0)
                if parameters.get("procedure", "takeoff") == "takeoff" else 0.0)
    res = run_child(_DRIVER, path, tmp_path / "u", json.dumps(spec), timeout=300)
    res["track"] = {k: np.array(v, dtype=float) for k, v in res["track"].items()}
    return res


def test_model_description_contract(f16_fmu):
    """Interface contract: every parameter, the thrust input and every output exist with the
    right causality, a description and a unit (SI) on each Real; fmpy validate passes."""
    md = read_model_description(str(f16_fmu))
    var = {v.name: v for v in md.modelVariables}
    for name in PARAMETERS:
        assert var[name].causality == "parameter", name
    assert var["thrust"].causality == "input"
    for name in OUTPUTS:
        assert var[name].causality == "output", name
        assert var[name].description
    units = {n: var[n].unit for n in ("x", "V_t", "theta", "p", "thrust_demand", "p_amb",
                                      "T_amb", "rho_amb", "mass", "altitude")}
    assert units == {"x": "m", "altitude": "m", "V_t": "m/s", "theta": "rad", "p": "rad/s",
                     "thrust_demand": "N", "p_amb": "Pa", "T_amb": "K", "rho_amb": "kg/m3",
                     "mass": "kg"}
    assert validate_fmu(str(f16_fmu)) == []


def test_takeoff_table_thrust_matches_library(f16_fmu, tmp_path):
    """Take-off (lofi, table thrust, default procedure parameters) through fmpy: finishes at
    1500 m +-10 m with the phases 1..5 and 7 in order (the re-trim at 1500 m skips the
    capture phase 6), and x, h agree with the library F16Model run
    at the same communication step to 1e-9 relative (identical code and internal grid)."""
    res = run_fmu(f16_fmu, tmp_path, dict(aero_model="lofi", thrust_source="table"))
    assert res["failed_at"] is None, res
    tr = res["track"]
    assert tr["finished"][-1] == 1.0
    assert list(np.unique(tr["phase"])) == [1, 2, 3, 4, 5, 7]
    assert np.all(np.diff(tr["phase"]) >= 0)
    assert abs(tr["h"][-1] - 1500.0) < 10.0
    m = F16Model(F16Parameters(aero_model="lofi", thrust_source="table"))
    for n in range(len(tr["x"])):
        m.step(n * 0.1, 0.1)
    o = m.outputs()
    assert o["x"] == pytest.approx(tr["x"][-1], rel=1e-9)
    assert o["h"] == pytest.approx(tr["h"][-1], rel=1e-9)


def test_takeoff_engine_thrust_closed_loop(f16_fmu, tmp_path):
    """Take-off with the default hifi aero on thrust_source "engine", the test feeding the
    thrust input with the Stevens & Lewis steady thrust at the FMU's throttle output (an
    engine in throttle mode without lag): lifts off, climbs at 250 KCAS +-2 kt, levels at
    1500 m +-10 m, finishes. The thrust the airframe used in a step (thrust_applied) is the
    input, i.e. the previous step's thrust_demand (same S&L steady thrust), to 1e-9, up to the
    re-trim; in level flight thrust_demand is the auto-thrust's command, which the thrust
    loop makes the fed thrust follow (within 0.5 % over the last 5 s)."""
    res = run_fmu(f16_fmu, tmp_path, dict(aero_model="hifi", thrust_source="engine"),
                  feed="table", record=("h", "V_cas", "phase", "finished", "thrust_demand",
                                        "thrust_applied"))
    assert res["failed_at"] is None, res
    tr = res["track"]
    assert tr["finished"][-1] == 1.0 and abs(tr["h"][-1] - 1500.0) < 10.0
    cas = tr["V_cas"][tr["phase"] == 5][100:] / KT
    assert cas.size > 50 and np.max(np.abs(cas - 250.0)) < 2.0
    assert np.all(tr["thrust_demand"] > 0.0) and np.all(np.isfinite(tr["thrust_demand"]))
    climb = tr["phase"][1:] < 7
    np.testing.assert_allclose(tr["thrust_applied"][1:][climb], tr["thrust_demand"][:-1][climb],
                               rtol=1e-9)
    np.testing.assert_allclose(tr["thrust_applied"][-50:], tr["thrust_demand"][-50:], rtol=5e-3)


def test_takeoff_altitude_is_runway_altitude_plus_height(f16_fmu, tmp_path):
    """Output altitude (what F100Engine's h input means: above mean sea level) on a take-off
    from a runway at h0 = 300 m (hifi, table thrust, first 40 s: ground roll, lift-off and
    first climb): altitude = h0 + h to 1e-9 m at every step (h is the height above the
    runway, the earth frame of enoise.flight.equations_of_motion), 300 m on the runway, and
    p_amb is the ISA static pressure at that altitude (enoise.atmosphere, 1e-6 relative: the
    model's 5 m atmosphere table)."""
    from enoise import atmosphere

    res = run_fmu(f16_fmu, tmp_path, dict(thrust_source="table", h0=300.0, h_final=1800.0),
                  stop=40.0, record=("h", "altitude", "p_amb", "on_ground"))
    assert res["failed_at"] is None, res
    tr = res["track"]
    assert tr["h"][-1] > 50.0 and tr["on_ground"][0] == 1.0  # rolled, lifted off, climbed
    np.testing.assert_allclose(tr["altitude"], 300.0 + tr["h"], rtol=0.0, atol=1e-9)
    assert np.all(tr["altitude"][tr["on_ground"] == 1.0] == 300.0)
    np.testing.assert_allclose(tr["p_amb"], atmosphere.pressure(tr["altitude"]), rtol=1e-6)


@pytest.mark.parametrize("thrust_source", ["table", "engine"])
def test_level_flight(f16_fmu, tmp_path, thrust_source):
    """Level procedure at 1500 m, 150 m/s (hifi): starts trimmed and stays level, height
    within 1 m and airspeed within 0.5 m/s over 20 s, bank within 0.5 deg of the trim's
    (0.75 deg, TP-1538 lateral asymmetry), track on y = 0 within 0.5 m; with
    thrust_source engine the input is fed with the table thrust at the throttle output;
    finished turns true at t_max."""
    par = dict(procedure="level", h0=1500.0, V_t0=150.0, t_max=20.0,
               thrust_source=thrust_source)
    res = run_fmu(f16_fmu, tmp_path, par, stop=20.0,
                  feed="table" if thrust_source == "engine" else "none")
    assert res["failed_at"] is None, res
    tr = res["track"]
    assert np.max(np.abs(tr["h"] - 1500.0)) < 1.0
    assert np.max(np.abs(tr["V_t"] - 150.0)) < 0.5
    assert np.max(np.abs(tr["phi"] - tr["phi"][0])) < math.radians(0.5)
    assert np.max(np.abs(tr["y"])) < 0.5
    assert tr["finished"][-1] == 1.0 and tr["finished"][0] == 0.0
    assert tr["x"][-1] == pytest.approx(20.0 * 150.0, rel=0.01)


@pytest.mark.parametrize("thrust_source", ["table", "engine"])
def test_turn(f16_fmu, tmp_path, thrust_source):
    """1 g coordinated level turn at 1500 m, 150 m/s (hifi): heading rate a_c / V
    (0.0654 rad/s) within 1 %, height within 2 m over 20 s, for both thrust sources."""
    par = dict(procedure="turn", h0=1500.0, V_t0=150.0, a_c=9.80665, t_max=20.0,
               thrust_source=thrust_source)
    res = run_fmu(f16_fmu, tmp_path, par, stop=20.0,
                  feed="table" if thrust_source == "engine" else "none")
    assert res["failed_at"] is None, res
    tr = res["track"]
    psi = np.unwrap(tr["psi"])
    rate = (psi[-1] - psi[0]) / (0.1 * (len(psi) - 1))
    assert rate == pytest.approx(9.80665 / 150.0, rel=0.01)
    assert np.max(np.abs(tr["h"] - 1500.0)) < 2.0


@pytest.mark.parametrize("bad, needle", [
    (dict(mass=-1.0), "mass"),
    (dict(throttle_takeoff=1.5), "throttle_takeoff"),
    (dict(theta_climb=0.6), "theta_climb"),
    (dict(V_cas_climb=30.0), "V_cas_climb = 30.0 outside its range 40..400"),
    (dict(h0=500.0, h_final=300.0), "h_final"),
    (dict(procedure="landing"), "procedure"),
    (dict(aero_model="midfi"), "aero_model"),
])
def test_bad_parameters_fail_at_initialisation(f16_fmu, tmp_path, bad, needle):
    """exitInitializationMode fails (pythonfmu 0.7 reports the raised exception as
    fmi2Fatal) and the FMU log names the parameter; no step is taken."""
    res = run_fmu(f16_fmu, tmp_path, {"aero_model": "lofi", **bad}, stop=1.0)
    assert res["failed_at"] == "init", res
    assert any(needle in m for m in res["messages"]), res["messages"]
