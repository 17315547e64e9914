"""F100Engine FMU through fmpy: build (orchestrator.build.build_fmu, which runs fmpy
validate), throttle mode, thrust mode, transient on, bad input, non-converged point.

References: the library engine enoise.engine.engine.F100Engine (the FMU must reproduce it
exactly: same inputs -> same outputs to 1e-9 relative), the interface contract
(variable names, causality, units) and the documented failure behaviour (bad input -> Discard
with a log message; non-convergence -> converged false, residual logged, Discard).  Every
case runs in its own process (pythonfmu instances loaded and freed repeatedly in one process
crash: https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228).
"""

import json

import pytest
from fmpy import read_model_description

from enoise.engine.engine import F100Engine
from tests.fmus.fmu_child import run_child

CONTRACT_INPUTS = ["throttle", "thrust_demand", "Mach", "h", "p_amb", "T_amb"]
CONTRACT_OUTPUTS = ["thrust", "thrust_uninstalled", "fuel_flow", "N1", "N2", "T4", "afterburner",
                    "jet_velocity", "jet_T_total", "jet_T_static", "jet_Mach", "jet_area",
                    "jet_density", "jet_mass_flow", "nozzle_exit_area", "nozzle_throat_area",
                    "nozzle_exit_pressure", "nozzle_pressure_ratio", "converged"]
FLIGHT = dict(Mach=0.4, h=2000.0, p_amb=79495.2, T_amb=275.15)

_DRIVER = r"""
import json, sys
from fmpy.fmi1 import FMICallException
from tests.fmus.fmu_child import open_fmu
path, unzip = sys.argv[1], sys.argv[2]
case = json.loads(sys.argv[3])
fmu, var, messages = open_fmu(path, unzip, "engine")
def set_(values):
    for name, value in values.items():
        v = var[name]
        if v.type == "Real":
            fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "String":
            fmu.setString([v.valueReference], [str(value)])
        else:
            fmu.setBoolean([v.valueReference], [bool(value)])
def get():
    out = {}
    for name, v in var.items():
        if v.causality == "output":
            out[name] = (bool(fmu.getBoolean([v.valueReference])[0]) if v.type == "Boolean"
                         else fmu.getReal([v.valueReference])[0])
    return out
result = {"failed_at": None, "error": "", "outputs": [], "messages": messages}
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
set_(case["parameters"])
set_(case["steps"][0])
try:
    fmu.exitInitializationMode()
    result["outputs"].append(get())
except FMICallException as exc:
    result["failed_at"], result["error"] = "init", str(exc)
if result["failed_at"] is None:
    if case.get("break_solver"):
        import enoise.engine.off_design as od
        od.SteadySolver.solve = lambda self, oc: (self.x, False, 3.5e-3)
    h = case["step_size"]
    for n, inputs in enumerate(case["steps"][1:]):
        set_(inputs)
        try:
            fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
        except FMICallException as exc:
            result["failed_at"], result["error"] = f"step{n}", str(exc)
            result["outputs"].append(get())
            break
        result["outputs"].append(get())
print(json.dumps(result))
sys.stdout.flush()
"""


def run_case(fmu_path, tmp_path, case):
    return run_child(_DRIVER, fmu_path, tmp_path / "u", json.dumps(case), timeout=300)


@pytest.fixture(scope="module")
def engine_fmu(built_fmu):
    return built_fmu("F100Engine")


def test_model_description(engine_fmu):
    """Interface contract: parameters mode and transient, the six inputs and every contract
    output present with the right causality and SI unit; fmpy validate reports nothing."""
    md = read_model_description(str(engine_fmu))
    v = {x.name: x for x in md.modelVariables}
    assert v["mode"].causality == "parameter" and v["transient"].causality == "parameter"
    for n in CONTRACT_INPUTS:
        assert v[n].causality == "input", n
    for n in CONTRACT_OUTPUTS:
        assert v[n].causality == "output", n
    assert v["thrust"].unit == "N" and v["fuel_flow"].unit == "kg/s" and v["jet_area"].unit == "m2"
    assert v["p_amb"].unit == "Pa" and v["T4"].unit == "K"
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(engine_fmu)) == []


def test_throttle_mode_matches_library(engine_fmu, tmp_path):
    """Throttle mode, steady: each step's outputs equal the library's steady point for the
    same inputs (1e-9 relative), across military and into the afterburner."""
    steps = [dict(throttle=t, **FLIGHT) for t in (0.5, 0.6, 0.77, 0.78, 0.9, 1.0)]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=False),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] is None, out
    lib = F100Engine()
    for inputs, o in zip(steps, out["outputs"]):
        ref = lib.steady(inputs["throttle"], FLIGHT["Mach"], FLIGHT["h"], FLIGHT["p_amb"], FLIGHT["T_amb"])
        assert o["converged"] is True
        for name in ("thrust", "thrust_uninstalled", "fuel_flow", "N1", "N2", "T4", "afterburner",
                     "jet_velocity", "jet_T_total", "jet_area", "jet_density", "nozzle_throat_area"):
            assert o[name] == pytest.approx(getattr(ref, name), rel=1e-9, abs=1e-12), name


def test_thrust_mode(engine_fmu, tmp_path):
    """Thrust mode: installed thrust equals thrust_demand within 1 N; a demand above maximum
    saturates at throttle 1, is logged and flagged (thrust_saturated)."""
    steps = [dict(thrust_demand=d, **FLIGHT) for d in (40e3, 55e3, 70e3, 400e3)]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="thrust", transient=False),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] is None, out
    for inputs, o in zip(steps[:3], out["outputs"][:3]):
        assert o["thrust"] == pytest.approx(inputs["thrust_demand"], abs=1.0)
        assert o["thrust_saturated"] is False
    assert out["outputs"][3]["throttle_out"] == 1.0
    assert out["outputs"][3]["thrust_saturated"] is True
    assert any("above maximum" in m for m in out["messages"])


def test_transient_on(engine_fmu, tmp_path):
    """Transient on: after a throttle step 0.3 -> 0.77 the thrust rises over about a second
    (first 0.1 s step below 60 % of the change) and settles on the library's steady value
    (1e-6 relative after 15 s)."""
    steps = [dict(throttle=0.3, **FLIGHT)] + [dict(throttle=0.77, **FLIGHT)] * 150
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=True),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] is None, out
    lib = F100Engine()
    F0 = lib.steady(0.3, FLIGHT["Mach"], FLIGHT["h"], FLIGHT["p_amb"], FLIGHT["T_amb"]).thrust
    F1 = lib.steady(0.77, FLIGHT["Mach"], FLIGHT["h"], FLIGHT["p_amb"], FLIGHT["T_amb"]).thrust
    F = [o["thrust"] for o in out["outputs"]]
    assert F[0] == pytest.approx(F0, rel=1e-9)
    assert F[1] < F0 + 0.6 * (F1 - F0)
    assert F[-1] == pytest.approx(F1, rel=1e-6)


@pytest.mark.parametrize("bad, text", [
    (dict(throttle=1.5), "throttle = 1.5 outside its range 0..1"),
    (dict(Mach=-0.2), "Mach = -0.2 outside"),
    (dict(h=16000.0), "h = 16000.0 outside its range -1..15000"),
    (dict(p_amb=float("nan")), "p_amb = nan is not a finite number"),
])
def test_bad_input_fails_with_log(engine_fmu, tmp_path, bad, text):
    """Bad inputs at doStep are refused (fmi2Discard, enoise_fmi.guard) with a log message
    naming the input and its range; the step is not completed, so no output of it is read."""
    steps = [dict(throttle=0.5, **FLIGHT), {**dict(throttle=0.5, **FLIGHT), **bad}]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=False),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] == "step0", out
    assert any(text in m for m in out["messages"]), out["messages"]


def test_bad_mode_parameter(engine_fmu, tmp_path):
    """A mode other than throttle/thrust fails at exitInitializationMode with a message
    naming the parameter and the allowed values."""
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="auto"),
                                              steps=[dict(throttle=0.5, **FLIGHT)], step_size=0.1))
    assert out["failed_at"] == "init"
    assert any("mode = 'auto'" in m and "'thrust'" in m for m in out["messages"])


def test_non_converged_point_is_discarded(engine_fmu, tmp_path):
    """A point that does not converge (solver forced to fail after initialisation): doStep
    returns Discard, converged becomes false, the residual is logged."""
    steps = [dict(throttle=0.5, **FLIGHT), dict(throttle=0.6, **FLIGHT)]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=False),
                                              steps=steps, step_size=0.1, break_solver=True))
    assert out["failed_at"] == "step0", out
    assert "status 2 (discard)" in out["error"], out["error"]  # fmi2Discard, not an error
    assert out["outputs"][-1]["converged"] is False
    assert out["outputs"][-1]["residual"] == pytest.approx(3.5e-3)
    assert any("residual 3.500e-03" in m for m in out["messages"]), out["messages"]


def test_soft_limit_note_logged_when_it_appears(engine_fmu, tmp_path):
    """A soft-limit note of the engine (the LPT on its map's low-PR continuation at sea-level
    static idle, engine.F100Engine._notes) is logged as a warning once when it appears, not
    at every step: idle, idle, military, idle -> logged twice."""
    sls = dict(Mach=0.0, h=0.0, p_amb=101325.0, T_amb=288.15)
    steps = [dict(throttle=t, **sls) for t in (0.0, 0.0, 0.77, 0.0)]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=False),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] is None, out
    assert sum("LPT expansion ratio" in m for m in out["messages"]) == 2, out["messages"]


def test_noise_source_outputs(engine_fmu, tmp_path):
    """The engine states of the noise sources (fan, combustor, nozzle design Mach, fully
    expanded Mach) equal the library's enoise.engine.noise_states.noise_outputs of the same
    steady point (1e-9 relative), with SI units in the model description."""
    from enoise.engine.noise_states import noise_outputs

    md = read_model_description(str(engine_fmu))
    v = {x.name: x for x in md.modelVariables}
    assert v["fan_shaft_speed"].unit == "rad/s" and v["combustor_pressure"].unit == "Pa"
    assert v["fan_mass_flow"].unit == "kg/s" and v["nozzle_design_Mach"].unit == "1"
    steps = [dict(throttle=t, **FLIGHT) for t in (0.6, 0.77, 1.0)]
    out = run_case(engine_fmu, tmp_path, dict(parameters=dict(mode="throttle", transient=False),
                                              steps=steps, step_size=0.1))
    assert out["failed_at"] is None, out
    lib = F100Engine()
    for inputs, o in zip(steps, out["outputs"]):
        ref = noise_outputs(lib.steady(inputs["throttle"], FLIGHT["Mach"], FLIGHT["h"],
                                       FLIGHT["p_amb"], FLIGHT["T_amb"]), lib.design)
        for name, value in ref.items():
            assert v[name].causality == "output" and v[name].description, name
            assert o[name] == pytest.approx(value, rel=1e-9), name
