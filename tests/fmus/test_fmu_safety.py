"""Safe failure of the three real FMUs through fmpy (enoise_fmi.guard.GuardedSlave).

References: FMI 2.0 (2014) section 2.1.5 (the logger's message is a printf format) and
section 4.2.4 (the co-simulation state machine); pythonfmu 0.7's C++ wrapper (a Python
exception -> fmi2Fatal after it has dropped its references to the instance; do_step
returning False -> fmi2Discard; no way to return fmi2Error).

Every case runs in its own child process (tests/fmus/fmu_child.py) with the master's
logger, which goes through fmpy's C logger proxy and so formats every message with
vsnprintf as a real host does: an unescaped ``%s``/``%n`` there reads or writes arbitrary
memory. The child must exit normally (exit code 0) after all its calls, including
fmi2FreeInstance of a failed instance and a garbage collection.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from tests.fmus.fmu_child import REPO_ROOT

PERCENT = "%s%s%s%n%s%n%s%s%x%n"

# A child driver: open the FMU with the master's (vsnprintf-formatting) logger, run the
# calls listed in argv[2] (JSON), print statuses and messages as JSON, then free and collect.
_DRIVER = r"""
import gc, json, sys, time
from collections import deque
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from orchestrator.master import _LOG_ROUTES, _callbacks

path, calls, unzip = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
messages = deque(maxlen=1000)
_LOG_ROUTES["probe"] = messages
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=unzip),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="probe")
fmu.instantiate(callbacks=_callbacks(), loggingOn=True)
statuses, values, seconds = [], {}, []
def call(fn, *args):
    try:
        fn(*args)
        return 0
    except FMICallException as exc:
        return int(exc.status)
for c in calls:
    op, args = c[0], c[1:]
    t0 = time.perf_counter()
    if op == "setup":
        st = call(fmu.setupExperiment, None, 0.0)
    elif op == "enter":
        st = call(fmu.enterInitializationMode)
    elif op == "exit":
        st = call(fmu.exitInitializationMode)
    elif op == "step":
        st = call(fmu.doStep, float(args[0]), float(args[1]))
    elif op == "terminate":
        st = call(fmu.terminate)
    elif op == "real":
        st = call(fmu.setReal, [vr[args[0]]], [float(args[1])])
    elif op == "string":
        st = call(fmu.setString, [vr[args[0]]], [args[1]])
    elif op == "get":
        try:
            values[args[0]] = fmu.getReal([vr[args[0]]])[0]
            st = 0
        except FMICallException as exc:
            st = int(exc.status)
    elif op == "getstr":
        values[args[0]] = fmu.getString([vr[args[0]]])[0].decode()
        st = 0
    elif op == "gc":
        gc.collect(); st = 0
    seconds.append(time.perf_counter() - t0)
    statuses.append(st)
print(json.dumps({"statuses": statuses, "values": values, "messages": list(messages),
                  "seconds": seconds}), flush=True)
fmu.freeInstance()
gc.collect()
print(json.dumps({"freed": True}), flush=True)
# every FMI call, the free and a collection after it ran above; the interpreter's own
# shutdown with a pythonfmu library loaded can abort on its own (reported upstream at
# github.com/NTNU-IHB/PythonFMU/issues/228), as the enoise CLI's os._exit avoids too
import os
os._exit(0)
"""


def run_calls(fmu, calls, tmp_path, timeout=120):
    """Run ``calls`` on ``fmu`` in a child; return (result dict, exit code, freed)."""
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), env.get("PYTHONPATH")) if p)
    proc = subprocess.run([sys.executable, "-c", _DRIVER, str(fmu), json.dumps(calls), str(tmp_path / "u")],
                          capture_output=True, text=True, timeout=timeout, env=env, cwd=tmp_path)
    lines = [json.loads(ln) for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, f"rc={proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return lines[0], proc.returncode, any(d.get("freed") for d in lines)


OK, DISCARD, FATAL = 0, 2, 4

STRING_PARAMETERS = {
    "F16Flight": ("aero_model", "procedure", "thrust_source"),
    "F100Engine": ("mode",),
    "JetNoise": ("source_method", "absorption"),
}


@pytest.mark.parametrize("name, parameter", [(n, p) for n, ps in STRING_PARAMETERS.items() for p in ps])
def test_percent_in_string_parameters_is_logged_literally(built_fmu, tmp_path, name, parameter):
    """A String parameter holding printf directives (%s, %n, %x) is refused at
    exitInitializationMode (fmi2Fatal, the only failure status pythonfmu gives there) with
    a message that shows the value literally and names the allowed values; afterwards
    getReal, doStep (Discard), terminate, fmi2FreeInstance and a garbage collection run
    without a crash (exit code 0)."""
    out, rc, freed = run_calls(built_fmu(name), [
        ["setup"], ["enter"], ["string", parameter, PERCENT], ["exit"], ["gc"],
        ["get", {"F16Flight": "x", "F100Engine": "thrust", "JetNoise": "obs1_LA"}[name]],
        ["step", 0.0, 0.05], ["gc"], ["step", 0.0, 0.05], ["terminate"]], tmp_path)
    assert rc == 0 and freed, (rc, out)
    assert out["statuses"] == [OK, OK, OK, FATAL, OK, OK, DISCARD, OK, DISCARD, OK], out
    text = [m for m in out["messages"] if f"{parameter} = '{PERCENT}'" in m]
    assert text and "allowed:" in text[0], out["messages"]


def test_percent_in_result_path_writes_that_file(built_fmu, tmp_path):
    """JetNoise.result_path = "out%s%n%x.npz" is a legal file name: the run writes exactly
    that file and the log message naming it arrives literally."""
    name = "out%s%n%x.npz"
    jet = [["real", "jet_velocity", 600.0], ["real", "jet_T_total", 900.0],
           ["real", "jet_T_static", 700.0], ["real", "jet_density", 0.5], ["real", "jet_area", 0.4]]
    out, rc, freed = run_calls(built_fmu("JetNoise"), [
        ["setup"], ["string", "result_path", name], ["string", "sources", "jet_mixing"], ["real", "grid_spacing", 2000.0],
        ["real", "grid_x_max", 2000.0], ["real", "grid_y_min", -2000.0], ["real", "grid_y_max", 2000.0],
        ["real", "grid_x_min", -2000.0], ["enter"], ["exit"], *jet,
        ["real", "h", 100.0], ["step", 0.0, 0.1], ["terminate"]], tmp_path)
    assert rc == 0 and freed, out
    assert all(s == OK for s in out["statuses"]), out
    assert (tmp_path / name).is_file()
    assert any(f"wrote {name} (1 emission steps)" in m for m in out["messages"]), out["messages"]


def test_call_sequence_and_step_checks(built_fmu, tmp_path):
    """The FMI 2.0 call sequence and the communication points are enforced on F100Engine:
    each refused call logs the reason (doStep -> fmi2Discard; the calls whose status
    pythonfmu fixes at fmi2OK do nothing) and the instance stays usable."""
    calls = [
        ["step", 0.0, 0.05],              # 0 before initialisation
        ["exit"],                         # 1 exit without enter
        ["setup"], ["enter"], ["exit"],   # 2..4
        ["string", "mode", "thrust"],     # 5 fixed parameter after initialisation
        ["getstr", "mode"],               # 6
        ["real", "thrust", 1.0],          # 7 an output
        ["step", 0.0, 0.0],               # 8 step 0
        ["step", 0.0, -0.05],             # 9 negative
        ["step", 0.0, math.nan],          # 10 NaN step
        ["step", math.nan, 0.05],         # 11 NaN time
        ["step", 0.0, 11.0],              # 12 longer than max_step = 10 s
        ["step", 0.0, 0.05],              # 13 fine
        ["step", 0.0, 0.05],              # 14 backwards (the last step ended at 0.05)
        ["step", 0.1, 0.05],              # 15 gap
        ["step", 0.05, 0.05],             # 16 fine
        ["real", "p_amb", 1e-300],        # 17 impossible ambient pressure: set is accepted ...
        ["step", 0.1, 0.05],              # 18 ... the step refuses it, naming the range
        ["real", "p_amb", 101325.0],      # 19
        ["step", 0.1, 0.05],              # 20 usable again
        ["terminate"], ["terminate"],     # 21, 22 twice
        ["step", 0.15, 0.05],             # 23 after terminate
    ]
    out, rc, freed = run_calls(built_fmu("F100Engine"), calls, tmp_path)
    assert rc == 0 and freed, out
    st = out["statuses"]
    assert st[0] == DISCARD and st[1] == OK and st[2:5] == [OK, OK, OK]
    assert st[8:13] == [DISCARD] * 5 and st[13] == OK and st[14] == DISCARD and st[15] == DISCARD
    assert st[16] == OK and st[18] == DISCARD and st[20] == OK and st[23] == DISCARD, st
    assert out["values"]["mode"] == "throttle"   # the refused set changed nothing
    log = "\n".join(out["messages"])
    for text in ("fmi2DoStep refused in state 'instantiated'",
                 "fmi2ExitInitializationMode refused in state 'instantiated'",
                 "fmi2SetString mode = 'thrust' refused: it is a fixed parameter",
                 "fmi2SetReal thrust = 1.0 refused: it is an output",
                 "communication step 0.0 s: must be finite and > 0",
                 "communication step -0.05 s: must be finite and > 0",
                 "communication step nan s", "current time nan s is not finite",
                 "communication step 11.0 s is longer than this FMU's limit max_step = 10 s",
                 "current time 0.0 s does not continue the previous step, which ended at 0.05 s",
                 "current time 0.1 s does not continue the previous step",
                 "p_amb = 1e-300 outside its range 5000..110000",
                 "fmi2Terminate refused in state 'terminated'",
                 "fmi2DoStep refused in state 'terminated'"):
        assert text in log, (text, log)


def test_flight_refuses_a_huge_step_at_once(built_fmu, tmp_path):
    """F16Flight doStep(0, 1e6) is refused (Discard) in well under a second, naming the
    limit, instead of integrating 1e6 s."""
    out, rc, freed = run_calls(built_fmu("F16Flight"), [
        ["setup"], ["enter"], ["exit"], ["step", 0.0, 1e6], ["step", 0.0, 0.05], ["terminate"]], tmp_path)
    assert rc == 0 and freed, out
    assert out["statuses"] == [OK, OK, OK, DISCARD, OK, OK], out
    assert out["seconds"][3] < 1.0
    assert any("max_step = 10 s" in m for m in out["messages"])


@pytest.mark.parametrize("name, value, limits", [
    ("p_amb", 1e-300, "5000..110000"), ("T_amb", 1e300, "180..330"),
    ("jet_T_static", 1e-300, "100..2500"), ("jet_velocity", -5.0, "0..2000"),
])
def test_jetnoise_refuses_impossible_states(built_fmu, tmp_path, name, value, limits):
    """Physically impossible ambient and jet states are refused at doStep (Discard) with the
    input and its range named; with the value corrected the next step runs."""
    grid = [["real", "grid_spacing", 4000.0], ["real", "grid_x_min", -4000.0],
            ["real", "grid_x_max", 4000.0], ["real", "grid_y_min", -4000.0], ["real", "grid_y_max", 4000.0],
            ["string", "sources", "jet_mixing"]]
    jet = [["real", "jet_velocity", 600.0], ["real", "jet_T_total", 900.0],
           ["real", "jet_T_static", 700.0], ["real", "jet_density", 0.5], ["real", "jet_area", 0.4]]
    good = {"p_amb": 101325.0, "T_amb": 288.15, "jet_T_static": 700.0, "jet_velocity": 600.0}[name]
    out, rc, freed = run_calls(built_fmu("JetNoise"), [
        ["setup"], *grid, ["enter"], ["exit"], *jet, ["real", name, value], ["step", 0.0, 0.1],
        ["real", name, good], ["step", 0.0, 0.1], ["terminate"]], tmp_path)
    assert rc == 0 and freed, out
    assert out["statuses"][-4:] == [DISCARD, OK, OK, OK], out
    assert any(f"{name} = {value!r} outside its range {limits}" in m for m in out["messages"]), out["messages"]
