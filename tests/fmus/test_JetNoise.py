"""JetNoise FMU through fmpy: build (orchestrator.build.build_fmu, which runs fmpy validate),
a short straight level fly-over, terminate, and the result .npz against the library run."""

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid
from tests.fmus.fmu_child import open_fmu, run_child

GRID = dict(grid_x_min=-1000.0, grid_x_max=1000.0, grid_y_min=-800.0, grid_y_max=800.0,
            grid_spacing=100.0)
JET = dict(jet_velocity=700.0, jet_T_total=900.0, jet_T_static=750.0, jet_density=0.47,
           jet_area=0.35, jet_Mach=1.2, jet_mass_flow=100.0)
#: Engine noise states of the F100 at throttle 0.74, sea-level static (enoise.engine.noise_states)
#: and a take-off flap and gear.
ENGINE = dict(fan_mass_flow=91.77, fan_stage_temperature_rise=42.82, fan_tip_relative_Mach=1.556,
              fan_tip_tangential_Mach=1.492, fan_design_tip_relative_Mach=1.58,
              fan_shaft_speed=1073.7, combustor_mass_flow=44.22, combustor_T_in=798.7,
              combustor_T_out=1677.3, combustor_pressure=2.186e6,
              turbine_design_temperature_drop=665.2, nozzle_design_Mach=1.15,
              jet_fully_expanded_Mach=1.21)
AIRFRAME = dict(flap=0.35, gear=1.0)
SPEED, H, STEP, N_STEPS = 150.0, 200.0, 0.5, 30


def source_at(t):
    return dict(x=-2250.0 + SPEED * t, y=0.0, h=H, vx=SPEED, vy=0.0, vh=0.0, phi=0.0,
                theta=0.05, psi=0.0, Mach=SPEED / 340.0, V_t=SPEED, p_amb=99000.0,
                T_amb=286.8, rho_amb=1.2)


class Fmu:
    """Minimal fmpy co-simulation driver over the FMU's variables by name."""

    def __init__(self, path, tmp_path):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(path), unzipdir=str(tmp_path / "JetNoise_unzipped"))
        self.log = []
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName="noise")
        self.fmu.instantiate(loggingOn=True)

    def set(self, **values):
        for name, value in values.items():
            v = self.vr[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type == "String":
                self.fmu.setString([v.valueReference], [str(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])

    def get(self, name):
        return self.fmu.getReal([self.vr[name].valueReference])[0]


@pytest.fixture(scope="module")
def jetnoise_fmu(built_fmu):
    return built_fmu("JetNoise")


def test_model_description(jetnoise_fmu):
    """Interface contract: parameter, input and output names present, with units, and
    `fmpy validate` reports no problem."""
    md = read_model_description(str(jetnoise_fmu))
    names = {v.name: v for v in md.modelVariables}
    for n in ["grid_x_min", "grid_x_max", "grid_y_min", "grid_y_max", "grid_spacing",
              "receiver_height", "flow_resistivity", "T_ground", "p_ground", "relative_humidity",
              "f_min", "f_max", "result_path", "source_method", "absorption", "ground",
              "sources"]:
        assert names[n].causality == "parameter", n
    for k in range(1, 9):
        for s in ("x", "y"):
            assert names[f"obs{k}_{s}"].causality == "parameter"
        for s in ("LA", "LA_max", "SEL", "OASPL"):
            assert names[f"obs{k}_{s}"].causality == "output"
    for n in list(source_at(0.0)) + list(JET) + list(ENGINE) + list(AIRFRAME):
        assert names[n].causality == "input", n
    assert names["sources"].start == "jet_mixing, jet_shock, fan, core, airframe"
    assert names["grid_spacing"].unit == "m" and names["obs1_SEL"].unit == "dB"
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(jetnoise_fmu)) == []


def test_flyover_through_fmpy_matches_library(jetnoise_fmu, tmp_path):
    """FMU run == library run (same NoiseModel, same inputs, all five sources, an
    over-expanded jet so that the shock source radiates): LA_max and SEL grids and the
    per-source grids and observer levels equal to 1e-6 dB, shapes (ny, nx); observer outputs
    finite and LA_max >= LA at the end."""
    result = tmp_path / "noise.npz"
    f = Fmu(jetnoise_fmu, tmp_path)
    try:
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(**GRID, result_path=str(result), obs1_x=0.0, obs1_y=0.0, obs2_x=0.0, obs2_y=500.0)
        f.set(**source_at(0.0), **JET, **ENGINE, **AIRFRAME)
        f.fmu.exitInitializationMode()
        outs = []
        for n in range(N_STEPS):
            t = n * STEP
            f.set(**source_at(t + STEP))
            f.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            outs.append([f.get(f"obs1_{s}") for s in ("LA", "LA_max", "SEL", "OASPL")])
        f.fmu.terminate()
    finally:
        f.fmu.freeInstance()
        shutil.rmtree(f.dir, ignore_errors=True)
    outs = np.array(outs)
    assert np.all(np.isfinite(outs))
    assert outs[-1, 1] >= outs[-1, 0]

    grid = ReceiverGrid(GRID["grid_x_min"], GRID["grid_x_max"], GRID["grid_y_min"],
                        GRID["grid_y_max"], GRID["grid_spacing"], 1.2)
    from enoise_fmi.interfaces.jet_noise import DEFAULT_OBSERVERS as _DEFAULT_OBSERVERS
    obs = [list(p) for p in _DEFAULT_OBSERVERS]
    obs[0], obs[1] = [0.0, 0.0], [0.0, 500.0]
    lib = NoiseModel(NoiseParameters(grid=grid, observers=Observers(
        tuple(p[0] for p in obs), tuple(p[1] for p in obs))))
    jet = JetState(JET["jet_velocity"], JET["jet_T_total"], JET["jet_T_static"],
                   JET["jet_density"], JET["jet_area"])
    from enoise.noise.sources import SOURCE_NAMES, AirframeState, EngineNoiseState

    for n in range(N_STEPS):
        s = source_at((n + 1) * STEP)
        lib.step((n + 1) * STEP, STEP, SourceState(
            s["x"], s["y"], s["h"], s["vx"], s["vy"], s["vh"], s["phi"], s["theta"], s["psi"],
            s["Mach"], s["p_amb"], s["T_amb"]), jet, engine=EngineNoiseState(**ENGINE),
            airframe=AirframeState(**AIRFRAME))
    ref = lib.result()
    with np.load(result) as z:
        assert tuple(z["source_names"]) == SOURCE_NAMES
        for key in ("source_LA_max", "source_SEL", "obs_source_LA_max", "obs_source_SEL"):
            np.testing.assert_allclose(z[key], ref[key], atol=1e-6, err_msg=key)
        assert z["source_LA_max"].shape == (5, grid.ny, grid.nx)
        assert np.all(z["source_LA_max"].max(axis=(1, 2)) > 20.0)   # every source radiates
        assert z["LA_max"].shape == (grid.ny, grid.nx) == z["SEL"].shape
        np.testing.assert_allclose(z["LA_max"], ref["LA_max"], atol=1e-6)
        np.testing.assert_allclose(z["SEL"], ref["SEL"], atol=1e-6)
        np.testing.assert_allclose(z["x"], grid.x)
        assert z["f"].shape == (24,)
        # causal observer outputs: equal to the library's at the last time, and not above
        # the file's totals (which also count the sound still on its way)
        last = lib.observer_levels(N_STEPS * STEP)
        for col, key in enumerate(("LA", "LA_max", "SEL", "OASPL")):
            assert outs[-1, col] == pytest.approx(float(last[key][0]), abs=1e-9), key
        assert outs[-1, 1] <= float(z["obs_LA_max"][0]) + 1e-9
        assert outs[-1, 2] <= float(z["obs_SEL"][0]) + 1e-9
        # a plausible fly-over: loudest under the track near closest approach
        assert 60.0 < z["LA_max"].max() < 140.0


# Driver run in a child process: pythonfmu turns a Python exception into an FMI failure
# status and leaves the interpreter in a state that can crash at exit (PythonFMU bug
# reports https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228), so each failing case gets
# its own process.
_BAD_CASE_DRIVER = r"""
import json, sys
from fmpy.fmi1 import FMICallException
from tests.fmus.fmu_child import open_fmu
path, unzip, reals, bad, where = sys.argv[1], sys.argv[2], *map(json.loads, sys.argv[3:5]), sys.argv[5]
fmu, variables, messages = open_fmu(path, unzip, "bad")
vr = {name: v.valueReference for name, v in variables.items()}
failed_at, error = None, ""
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
def set_(name, value):
    if isinstance(value, str):
        fmu.setString([vr[name]], [value])
    else:
        fmu.setReal([vr[name]], [value])
for name, value in reals.items():
    set_(name, value)
if where == "init":
    for name, value in bad.items():
        set_(name, value)
try:
    fmu.exitInitializationMode()
except FMICallException as exc:
    failed_at, error = "init", str(exc)
if failed_at is None:
    for name, value in bad.items():
        fmu.setReal([vr[name]], [value])
    try:
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    except FMICallException as exc:
        failed_at, error = "step", str(exc)
print(json.dumps({"failed_at": failed_at, "error": error, "messages": messages}))
sys.stdout.flush()
"""


@pytest.mark.parametrize("bad, where, text", [
    (dict(grid_spacing=0.0), "init", "grid_spacing = 0.0 outside its range 0.001..100000"),
    (dict(grid_x_max=-2000.0), "init", "inverted grid"),
    (dict(f_min=20.0), "init", "f_min = 20.0 outside its range 50..10000"),
    (dict(h=-5.0), "step", "h = -5.0 outside its range 0..20000"),
    (dict(jet_velocity=float("nan")), "step", "jet_velocity = nan"),
    (dict(sources="jet_mixing, rotor"), "init", "unknown source name(s) 'rotor'; allowed: "
     "jet_mixing, jet_shock, fan, core, airframe"),
    (dict(fan_mass_flow=0.0), "step", "engine noise-state inputs at 0: connect"),
    (dict(fan_tip_relative_Mach=2.3), "step", "tip_relative_mach = 2.3 must be <= 2"),
])
def test_bad_input_fails_with_log(jetnoise_fmu, tmp_path, bad, where, text):
    """Bad parameters (at exitInitializationMode: fmi2Fatal, the only failure status
    pythonfmu 0.7 gives there) or inputs (at doStep: fmi2Discard) make the FMI call fail and
    the FMU logs the reason naming the variable and its range; no output of it is read."""
    import json

    reals = {**GRID, **source_at(0.0), **JET, **ENGINE, **AIRFRAME}
    out = run_child(_BAD_CASE_DRIVER, jetnoise_fmu, tmp_path / "u", json.dumps(reals),
                    json.dumps(bad), where, timeout=120)
    assert out["failed_at"] == where, out
    assert "status" in out["error"]
    assert any(text in m for m in out["messages"]), out["messages"]


def test_near_field_flag_and_silent_source_through_fmpy(jetnoise_fmu, tmp_path):
    """Near-field flag and silent source through the FMU: ground roll along y = 0 (h = 0) with
    far_field_distance = 40 m, then two steps with the jet slower than the flight
    (Vj = 50 m/s < Va = 60 m/s).  The run does not fail; the result has the Boolean grid
    near_field (ny, nx) equal to the library's, obs_near_field, metadata
    silent_source_steps = 2 and far_field_distance_m = 40; the FMU logs one warning naming
    the number of flagged receivers and exactly one silent-source warning."""
    import json

    md = read_model_description(str(jetnoise_fmu))
    names = {v.name: v for v in md.modelVariables}
    assert names["far_field_distance"].causality == "parameter"
    assert names["far_field_distance"].unit == "m"
    result = tmp_path / "roll.npz"
    f = Fmu.__new__(Fmu)
    f.dir = tmp_path / "roll_unzipped"
    f.fmu, f.vr, messages = open_fmu(jetnoise_fmu, f.dir, "roll")
    grid = dict(grid_x_min=-100.0, grid_x_max=300.0, grid_y_min=-100.0, grid_y_max=100.0,
                grid_spacing=20.0)
    speed, step = 60.0, 0.5

    def roll(t, jet_velocity=JET["jet_velocity"]):
        return dict(x=speed * t, y=0.0, h=0.0, vx=speed, vy=0.0, vh=0.0, phi=0.0, theta=0.0,
                    psi=0.0, Mach=speed / 340.294, V_t=speed, p_amb=101325.0, T_amb=288.15,
                    rho_amb=1.225, **{**JET, "jet_velocity": jet_velocity})

    states = [roll((n + 1) * step) for n in range(6)] + [roll(3.5, 50.0), roll(4.0, 50.0)]
    try:
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(**grid, result_path=str(result), far_field_distance=40.0, obs1_x=60.0, obs1_y=0.0,
              sources="jet_mixing")
        f.set(**roll(0.0))
        f.fmu.exitInitializationMode()
        for n, s in enumerate(states):
            f.set(**s)
            f.fmu.doStep(currentCommunicationPoint=n * step, communicationStepSize=step)
            assert np.isfinite(f.get("obs1_LA"))
        f.fmu.terminate()
    finally:
        f.fmu.freeInstance()
        shutil.rmtree(f.dir, ignore_errors=True)

    g = ReceiverGrid(grid["grid_x_min"], grid["grid_x_max"], grid["grid_y_min"],
                     grid["grid_y_max"], grid["grid_spacing"], 1.2)
    lib = NoiseModel(NoiseParameters(grid=g, far_field_distance=40.0, sources=("jet_mixing",)))
    for n, s in enumerate(states):
        lib.step((n + 1) * step, step, SourceState(
            s["x"], s["y"], s["h"], s["vx"], s["vy"], s["vh"], s["phi"], s["theta"], s["psi"],
            s["Mach"], s["p_amb"], s["T_amb"]), JetState(
            s["jet_velocity"], s["jet_T_total"], s["jet_T_static"], s["jet_density"],
            s["jet_area"]))
    ref = lib.result()
    with np.load(result) as z:
        assert z["near_field"].dtype == bool and z["near_field"].shape == (g.ny, g.nx)
        np.testing.assert_array_equal(z["near_field"], ref["near_field"])
        n_flagged = int(z["near_field"].sum())
        assert n_flagged > 0
        assert z["obs_near_field"].shape == (8,) and bool(z["obs_near_field"][0])
        meta = json.loads(str(z["metadata"]))
        assert np.all(np.isfinite(z["LA_max"])) and np.all(np.isfinite(z["SEL"]))
    assert meta["silent_source_steps"] == 2 and meta["far_field_distance_m"] == 40.0
    near_msgs = [m for m in messages if "far_field_distance" in m and "grid receivers" in m]
    assert len(near_msgs) == 1 and f"{n_flagged} of {g.count} grid receivers" in near_msgs[0]
    assert sum("silent source" in m and "Vj <= Va" in m for m in messages) == 1
