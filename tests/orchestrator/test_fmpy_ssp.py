"""The exported package in fmpy's own SSP master (``fmpy.ssp.simulation.simulate_ssp``,
fmpy 0.3.32), and what that master does differently from an SSP 1.0 master.

What ``simulate_ssp`` does (read from fmpy/ssp/simulation.py): sets every connector's value
to 0.0; for each component instantiate, fmi2SetupExperiment(start), the ``parameter_set``
argument if one is given (Real/Integer/Boolean only: any other type raises "Unsupported
type"), fmi2EnterInitializationMode, fmi2ExitInitializationMode, with no exchange; then per
step every component in turn: set its input connectors from the connector values, doStep,
read its output connectors; only after all components stepped are the values copied along
the connections (Jacobi). So the first step gets 0.0 in every connected input; the package's
``ssd:ParameterBinding``\\ s and ``ssd:DefaultExperiment`` are not read (stop time 1 s unless
given); time is accumulated (``t += h``, ``while t < stop``); each row holds the outputs after
the step from the row's time.

Tests:

- the exported take-off (orchestrator.ssp.write_ssp with orchestrator.portable.initial_inputs)
  runs in ``simulate_ssp`` and gives our Jacobi run (orchestrator.master). Reference: our
  master on the same system. Tolerances as for Ecos (tests/orchestrator/test_ecos_takeoff.py):
  1e-6 relative on flight and engine outputs (absolute floor 1e-9), 0.05 dB on the noise
  outputs and the LA,max/SEL grids;
- the same package without the initial inputs is refused by the engine at the first step
  (0 Pa ambient pressure), as it must be;
- fmpy's behaviour on the demonstration FMUs, which take no start values from their model
  description: three strict xfails (the ParameterBindings, the first step's inputs, String
  parameters), which turn into failures when fmpy changes.

``simulate_ssp`` runs in a child process each time (a pythonfmu FMU must not be loaded and
freed repeatedly in one process).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from orchestrator.master import run_cases
from orchestrator.portable import initial_inputs
from orchestrator.ssp import write_ssp
from tests.coupled.conftest import edited_system, load
from tests.orchestrator.test_ecos_takeoff import DB_TOL, NOISE_OUTPUTS, _compare
from tests.orchestrator.test_ssp import demo_system

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

_CHILD = r"""
import json, os, sys
import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet
ssp, stop, step, out, params = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], json.loads(sys.argv[5])
pset = None
if params:
    pset = ParameterSet(parameters=[Parameter(name=n, type=t, value=v) for n, t, v in params])
try:
    result = simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=pset)
except Exception as exc:
    print(json.dumps({"error": f"{type(exc).__name__}: {exc}"}), flush=True)
    os._exit(0)
np.save(out, result)
print(json.dumps({"rows": len(result)}), flush=True)
os._exit(0)  # the interpreter's shutdown with a pythonfmu library loaded can abort by itself
"""


def fmpy_simulate(ssp, stop, step, workdir, parameters=()):
    """``simulate_ssp(ssp, stop_time=stop, step_size=step)`` in a child process with
    ``workdir`` as working directory; ``parameters``: (name, type, value) for fmpy's
    ``parameter_set`` argument. Returns the structured array, or the error text."""
    workdir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, env.get("PYTHONPATH")) if p)
    out = workdir / "fmpy.npy"
    proc = subprocess.run([sys.executable, "-c", _CHILD, str(ssp), repr(stop), repr(step), str(out),
                           json.dumps(list(parameters))],
                          cwd=workdir, env=env, capture_output=True, text=True, timeout=600)
    lines = [json.loads(ln) for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, f"rc={proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return lines[-1]["error"] if "error" in lines[-1] else np.load(out)


def as_run(result, step):
    """fmpy's rows as our record without its first sample: row i holds the values at
    time[i] + step."""
    return {"time": np.asarray(result["time"]) + step,
            **{k: np.asarray(result[k], dtype=float) for k in result.dtype.names if k != "time"}}


# --------------------------------------------------------------------------- the take-off

STOP = 12.0
STEP = 0.05


@pytest.fixture(scope="module")
def takeoff(built_fmu, tmp_path_factory):
    """(our Jacobi result, our noise grids, the package with initial inputs, the package
    without, tmp) of the 12 s take-off of tests/orchestrator/test_ecos_takeoff.py."""
    base = load(built_fmu, "takeoff.toml").system
    system = edited_system(base, {
        "settings.stop": STOP, "settings.scheme": "jacobi", "noise.step_multiple": 1,
        "noise.grid_spacing": 2000.0, "noise.grid_x_max": 18000.0,
    })
    system = edited_system(system, {"settings.outputs": tuple(system.settings.outputs) + NOISE_OUTPUTS})
    tmp = tmp_path_factory.mktemp("fmpy_takeoff")
    ours = run_cases([system], [tmp / "ours"], timeout=300)[0]
    assert ours.status == "done", ours.message
    with np.load(tmp / "ours" / "noise.npz") as f:
        noise = {k: f[k] for k in ("LA_max", "SEL", "obs_SEL")}
    starts = initial_inputs(system)
    ssp = write_ssp(system, tmp / "takeoff.ssp", input_starts=starts)
    plain = write_ssp(system, tmp / "plain.ssp")
    return system, ours, noise, starts, ssp, plain, tmp


def test_initial_inputs_are_our_post_initialisation_values(takeoff):
    """initial_inputs gives every connected input of the three FMUs the value our run
    recorded for its source at t = 0 (exactly)."""
    system, ours, _, starts, _, _, _ = takeoff
    assert sorted(starts) == ["engine", "flight", "noise"]
    for con in system.connections:
        assert starts[con.target][con.target_variable] == ours.values[f"{con.source}.{con.source_variable}"][0]
    assert starts["engine"]["p_amb"] == pytest.approx(101325.0, rel=1e-12)  # ISA sea level


def test_packaged_fmus_carry_parameters_and_initial_inputs(takeoff):
    """Each FMU in the package passes fmpy validate and its model description's start values
    are the component's parameters and the initial inputs, the guard's parameter true;
    the ParameterBindings are still there; read back and written again: byte-identical."""
    import zipfile

    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    system, _, _, starts, ssp, _, tmp = takeoff
    with zipfile.ZipFile(ssp) as zf:
        ssd = zf.read("SystemStructure.ssd").decode()
        for c in system.components:
            member = f"resources/{c.fmu.name}"
            path = tmp / "members" / c.fmu.name
            path.parent.mkdir(exist_ok=True)
            path.write_bytes(zf.read(member))
            assert validate_fmu(str(path)) == [], member
            md = {v.name: v for v in read_model_description(str(path)).modelVariables}
            expected = {**c.parameters, **starts[c.name], "zero_first_inputs_are_unset": True}
            for name, value in expected.items():
                text = md[name].start
                got = {"Real": float, "Integer": int, "String": str}.get(md[name].type, lambda t: t == "true")(text)
                assert got == value, (c.name, name, text, value)
            assert f'source="resources/{c.name}.ssv"' in ssd
    # reading the package and writing it again gives the same bytes (the start values in the
    # packaged model descriptions are rewritten to what they already are)
    from orchestrator.ssp import read_ssp

    again = write_ssp(read_ssp(ssp, tmp / "read_back"), tmp / "again.ssp")
    assert again.read_bytes() == ssp.read_bytes()


def test_exported_takeoff_runs_in_fmpy_simulate_ssp_and_matches_our_run(takeoff):
    """simulate_ssp on the package (stop 12 s, h = 0.05 s) gives our Jacobi run: 240 rows;
    1e-6 relative on flight and engine, 0.05 dB on the observer levels and the JetNoise grids."""
    system, ours, noise, _, ssp, _, tmp = takeoff
    result = fmpy_simulate(ssp, STOP, STEP, tmp / "fmpy")
    assert not isinstance(result, str), result
    assert len(result) == len(ours.time) - 1 == 240
    theirs = as_run(result, STEP)
    recorded = {k: v[1:] for k, v in ours.values.items() if k in theirs}
    assert {"flight.x", "engine.thrust", "noise.obs3_LA_max"} <= set(recorded)
    assert ours.values["flight.x"][-1] > 100.0 and ours.values["noise.obs3_LA_max"][-1] > 60.0
    from types import SimpleNamespace

    failures, worst = _compare(theirs, SimpleNamespace(time=ours.time[1:], values=recorded))
    assert not failures, failures
    with np.load(tmp / "fmpy" / "noise.npz") as f:
        for grid in ("LA_max", "SEL", "obs_SEL"):
            assert np.abs(f[grid] - noise[grid]).max() <= DB_TOL, grid
    print("fmpy vs ours: max relative flight/engine",
          max(v for k, v in worst.items() if not k.startswith("noise.")),
          "max |dB| noise", max(v for k, v in worst.items() if k.startswith("noise.")))


def test_without_initial_inputs_fmpy_feeds_zero_pressure_and_the_engine_refuses(takeoff):
    """The package written without initial inputs: the engine gets p_amb = 0 Pa at the first
    step of simulate_ssp and refuses it (fmi2Discard, which fmpy raises)."""
    _, _, _, _, _, plain, tmp = takeoff
    result = fmpy_simulate(plain, 1.0, STEP, tmp / "plain")
    assert isinstance(result, str) and "fmi2DoStep" in result, result


# --------------------------------------------------------------------------- fmpy itself
# The demonstration system (fmus/demo), whose FMUs take no start values from their model
# description: what fmpy 0.3.32's simulate_ssp itself does with a package.

DEMO_STOP, DEMO_STEP = 1.0, 0.01


def _ours_and_fmpy(demo_fmus, tmp_path, parameters, fmpy_parameters=()):
    system = demo_system(demo_fmus, stop=DEMO_STOP, step=DEMO_STEP, parameters=parameters)
    ours = run_cases([system], [None], timeout=120)[0]
    assert ours.status == "done", ours.message
    ssp = write_ssp(system, tmp_path / "demo.ssp")
    result = fmpy_simulate(ssp, DEMO_STOP, DEMO_STEP, tmp_path / "fmpy", fmpy_parameters)
    return ours, result


def _differences(ours, result) -> list[str]:
    """The outputs (plant.x, plant.v, actuator.force) in which fmpy's run differs from ours
    beyond rtol 1e-9, atol 1e-12 (all three when fmpy failed: ``result`` is its message)."""
    keys = ("plant.x", "plant.v", "actuator.force")
    if isinstance(result, str):
        return [f"{k} (fmpy failed: {result})" for k in keys]
    theirs = as_run(result, DEMO_STEP)
    n = min(len(theirs["time"]), len(ours.time) - 1)
    return [k for k in keys if not np.allclose(theirs[k][:n], ours.values[k][1:n + 1],
                                               rtol=1e-9, atol=1e-12)]


@pytest.mark.xfail(strict=True, reason="fmpy 0.3.32 simulate_ssp applies no ssd:ParameterBinding: "
                   "the FMUs run on their own start values")
def test_fmpy_applies_the_parameter_bindings(demo_fmus, tmp_path):
    """Parameters that change the dynamics (mass, damping, time constant), all initial
    states zero as by default (so the first step's zero inputs are right): fmpy's run equals
    ours only if it applies the package's ParameterSets."""
    params = {"plant": {"mass": 1.5, "damping": 0.8}, "actuator": {"time_constant": 0.25}}
    assert _differences(*_ours_and_fmpy(demo_fmus, tmp_path, params)) == []


@pytest.mark.xfail(strict=True, reason="fmpy 0.3.32 simulate_ssp feeds 0.0 into every input at the "
                   "first step, not the outputs after initialisation")
def test_fmpy_feeds_the_initial_outputs_at_the_first_step(demo_fmus, tmp_path):
    """Initial actuator force F0 = 0.5 N and plant position x0 = 0.1 m, given to fmpy through
    its own parameter_set argument too (so the parameters are right): the runs agree only if
    the first step's inputs are the outputs after initialisation (plant.force = 0.5 N)."""
    params = {"plant": {"x0": 0.1}, "actuator": {"F0": 0.5}}
    fmpy_params = [("plant.x0", "Real", 0.1), ("actuator.F0", "Real", 0.5)]
    assert _differences(*_ours_and_fmpy(demo_fmus, tmp_path, params, fmpy_params)) == []


@pytest.mark.xfail(strict=True, reason="fmpy 0.3.32 simulate_ssp cannot set a String parameter "
                   "(set_value raises 'Unsupported type: String')")
def test_fmpy_sets_string_parameters(demo_fmus, tmp_path):
    """The actuator's String parameter fault = "none" (its default, so the run is unchanged)
    given through fmpy's parameter_set: the run must go through."""
    ours, result = _ours_and_fmpy(demo_fmus, tmp_path, {}, [("actuator.fault", "String", "none")])
    assert _differences(ours, result) == []
