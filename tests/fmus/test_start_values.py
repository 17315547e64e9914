"""Start values from the FMU's own model description, and zero inputs before the first
exchange (enoise_fmi.guard: model description starts, ``zero_first_inputs_are_unset``).

References: FMI 2.0 section 2.2.7 (``start``: the value of a parameter or input after
fmi2Instantiate); for each case the same FMU with the same values given through fmi2Set*
calls instead (an independent path into the instance): outputs must be bit-identical
(tolerance 0). What fmpy 0.3.32's ``simulate_ssp`` does before the first step (every input
connector set to 0.0 after fmi2ExitInitializationMode, fmpy/ssp/simulation.py) is what the
``zeros`` calls replay. Every case runs in its own child process (tests/fmus/fmu_child.py).
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

from tests.fmus.test_fmu_safety import DISCARD, OK, run_calls

# a flight condition of the F-16 climb: ISA at 500 m (p = 95461 Pa, T = 284.90 K, ICAO Doc
# 7488), Mach 0.3, throttle 0.6, thrust matching of 40 kN
STARTS = {"throttle": 0.6, "thrust_demand": 40000.0, "Mach": 0.3, "h": 500.0,
          "p_amb": 95461.0, "T_amb": 284.9}
INPUTS = tuple(STARTS)
STEP = 0.05


def _rewritten(fmu: Path, dest: Path, starts: dict[str, str]) -> Path:
    """A copy of ``fmu`` whose modelDescription.xml has the given start attributes."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "modelDescription.xml":
                root = ET.fromstring(data)
                for sv in root.find("ModelVariables"):
                    if sv.get("name") in starts:
                        next(iter(sv)).set("start", starts[sv.get("name")])
                data = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
            dst.writestr(info, data)
    return dest


@pytest.fixture(scope="module")
def engines(built_fmu, tmp_path_factory):
    """(original FMU, copy with STARTS and mode=thrust as start values and the guard's
    parameter true, the same copy with it false)."""
    base = built_fmu("F100Engine")
    tmp = tmp_path_factory.mktemp("starts")
    text = {k: repr(v) for k, v in STARTS.items()} | {"mode": "thrust"}
    on = _rewritten(base, tmp / "on.fmu", text | {"zero_first_inputs_are_unset": "true"})
    off = _rewritten(base, tmp / "off.fmu", text)
    return base, on, off


def _dir(tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    path.mkdir()
    return path


READ = [["get", "thrust"], ["get", "N2"], ["get", "fuel_flow"]]


def test_start_values_come_from_the_model_description(engines, tmp_path):
    """An instance of the rewritten FMU, nothing set, has the model description's start
    values (mode = "thrust" String, the Real inputs) and gives after initialisation and one
    step the outputs of the original FMU given the same values with fmi2Set calls."""
    base, on, _ = engines
    calls = ([["setup"], ["enter"], ["exit"]] + READ + [["getstr", "mode"]]
             + [["get", k] for k in INPUTS] + [["step", 0.0, STEP]] + READ)
    got, rc, _ = run_calls(on, calls, _dir(tmp_path, "a"))
    assert got["statuses"] == [OK] * len(calls), got["messages"]
    assert got["values"]["mode"] == "thrust"
    assert {k: got["values"][k] for k in INPUTS} == STARTS
    sets = [["string", "mode", "thrust"]] + [["real", k, v] for k, v in STARTS.items()]
    ref_calls = [["setup"]] + sets + [["enter"], ["exit"]] + READ + [["step", 0.0, STEP]] + READ
    ref, _, _ = run_calls(base, ref_calls, _dir(tmp_path, "b"))
    assert ref["statuses"] == [OK] * len(ref_calls), ref["messages"]
    assert {k: got["values"][k] for k in ("thrust", "N2", "fuel_flow")} == \
        {k: ref["values"][k] for k in ("thrust", "N2", "fuel_flow")}
    assert got["values"]["thrust"] > 1000.0  # a running engine, not a placeholder


def _zeros(names=INPUTS):
    return [["real", k, 0.0] for k in names]


def test_all_zero_inputs_at_the_first_step_are_taken_as_not_set(engines, tmp_path):
    """zero_first_inputs_are_unset = true (a model-description start, so the Boolean start is
    applied too): every input set to 0.0 after initialisation, as fmpy's simulate_ssp does,
    -> the first step uses the inputs' values at initialisation, bit-identical to an instance
    whose inputs were not touched, with a warning naming the inputs. At the second step the
    same zeros are refused (fmi2Discard, p_amb = 0 Pa out of range): only the first step."""
    _, on, _ = engines
    calls = ([["setup"], ["enter"], ["exit"]] + _zeros() + [["step", 0.0, STEP]] + READ
             + _zeros() + [["step", STEP, STEP]])
    got, _, _ = run_calls(on, calls, _dir(tmp_path, "a"))
    assert got["statuses"][:-1] == [OK] * (len(calls) - 1), got["messages"]
    assert got["statuses"][-1] == DISCARD
    warned = [m for m in got["messages"] if "taken as not set" in m]
    assert len(warned) == 1 and all(k in warned[0] for k in INPUTS), got["messages"]
    assert any("p_amb = 0.0 outside its range" in m for m in got["messages"]), got["messages"]
    untouched = [["setup"], ["enter"], ["exit"], ["step", 0.0, STEP]] + READ
    ref, _, _ = run_calls(on, untouched, _dir(tmp_path, "b"))
    assert ref["statuses"] == [OK] * len(untouched), ref["messages"]
    assert got["values"] == ref["values"]


@pytest.mark.parametrize("case", ["not all zero", "parameter false"])
def test_zero_inputs_are_refused_otherwise(engines, tmp_path, case):
    """0 Pa stays impossible: with one input not zero (throttle 0.6) the zeros are real inputs,
    and with zero_first_inputs_are_unset = false (the default) nothing is substituted; both
    first steps are refused (fmi2Discard) naming p_amb."""
    _, on, off = engines
    fmu, zeros = (on, _zeros(INPUTS[1:]) + [["real", "throttle", 0.6]]) if case == "not all zero" \
        else (off, _zeros())
    calls = [["setup"], ["enter"], ["exit"]] + zeros + [["step", 0.0, STEP]]
    got, _, _ = run_calls(fmu, calls, _dir(tmp_path, "a"))
    assert got["statuses"][-1] == DISCARD
    assert not any("taken as not set" in m for m in got["messages"])
    assert any("p_amb = 0.0 outside its range" in m for m in got["messages"]), got["messages"]
