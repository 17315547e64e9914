"""The FMI 3.0 build (``enoise build --fmi 3``, pythonfmu3, enoise_fmi.fmi3) against the FMI 2.0
build of the same three FMUs, both through fmpy.

Reference: the FMI 2.0 FMU. Both builds run the same slave class (the FMI 3.0 one behind a
facade), so with the same inputs and communication points every output must be equal to the
last bit. Cases: F100Engine with a transient throttle ramp; F16Flight's take-off with its
own thrust table (no engine) for 2 s; JetNoise with a source 100 m up and a fixed jet.
"""

from __future__ import annotations

import json

import pytest

from tests.fmus.fmu_child import run_child

_DRIVER = r"""
import json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
path2, path3, case = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])

def run(path, v3):
    md = read_model_description(path)
    var = {v.name: v for v in md.modelVariables}
    cls = FMU3Slave if v3 else FMU2Slave
    f = cls(guid=md.instantiationToken if v3 else md.guid, unzipDirectory=extract(path),
            modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    def put(name, value):
        vr = [var[name].valueReference]
        t = var[name].type
        if t in ("Real", "Float64"):
            (f.setFloat64 if v3 else f.setReal)(vr, [float(value)])
        elif t == "Boolean":
            f.setBoolean(vr, [bool(value)])
        else:
            f.setString(vr, [value])
    if v3:
        f.instantiate()
    else:
        f.instantiate(); f.setupExperiment(startTime=0.0)
    for k, v in case["parameters"].items():
        put(k, v)
    if v3:
        f.enterInitializationMode(startTime=0.0)
    else:
        f.enterInitializationMode()
    for k, v in case["inputs"].items():
        put(k, v)
    f.exitInitializationMode()
    rows = []
    get = f.getFloat64 if v3 else f.getReal
    vrs = [var[n].valueReference for n in case["outputs"]]
    for k in range(case["steps"]):
        for name, (v0, dv) in case["ramps"].items():
            put(name, v0 + dv * k)
        f.doStep(currentCommunicationPoint=k * case["h"], communicationStepSize=case["h"])
        rows.append(list(get(vrs)))
    f.terminate()
    return rows, md.fmiVersion

a, va = run(path2, False)
b, vb = run(path3, True)
print(json.dumps({"a": a, "b": b, "versions": [va, vb]}))
"""

CASES = {
    "F100Engine": dict(parameters={"transient": True}, inputs={"throttle": 0.5}, h=0.05, steps=20,
                       ramps={"throttle": (0.5, 0.02)}, outputs=["thrust", "N1", "N2", "jet_velocity", "fuel_flow"]),
    "F16Flight": dict(parameters={"thrust_source": "table", "aero_model": "lofi"}, inputs={}, h=0.05,
                      steps=40, ramps={}, outputs=["x", "V_t", "theta", "alpha", "thrust_applied"]),
    "JetNoise": dict(parameters={"grid_spacing": 4000.0, "obs1_x": 30.0, "obs1_y": 200.0, "sources": "jet_mixing"},
                     h=0.1, steps=10,
                     inputs={"h": 100.0, "jet_velocity": 600.0, "jet_T_total": 900.0, "jet_T_static": 700.0,
                             "jet_density": 0.5, "jet_area": 0.4, "Mach": 0.2, "vx": 68.0},
                     ramps={"x": (0.0, 6.8)}, outputs=["obs1_LA", "obs1_LA_max", "obs1_SEL", "obs1_OASPL"]),
}


@pytest.fixture(scope="module")
def fmi3_fmus(fmu_build_dir):
    from orchestrator.build import FMU_DIR, build_fmu3

    return {n: build_fmu3(FMU_DIR / f"{n}.py", fmu_build_dir) for n in CASES}


@pytest.mark.parametrize("name", list(CASES))
def test_fmi3_build_gives_the_fmi2_results(built_fmu, fmi3_fmus, tmp_path, name):
    """Same outputs, bit for bit, from the FMI 2.0 and the FMI 3.0 FMU; the FMI 3.0 one is
    an FMI 3.0 model description."""
    out = run_child(_DRIVER, built_fmu(name), fmi3_fmus[name], json.dumps(CASES[name]), timeout=300)
    assert out["versions"] == ["2.0", "3.0"]
    assert out["a"] == out["b"]
    assert len(out["a"]) == CASES[name]["steps"]
    first, last = out["a"][0], out["a"][-1]
    assert first != last   # the case moves


@pytest.mark.parametrize("name", list(CASES))
def test_fmi3_model_description_is_complete(built_fmu, fmi3_fmus, name):
    """The FMI 3.0 model description validates against the FMI 3.0 schema shipped with fmpy
    (fmpy/schema/fmi3/fmi3ModelDescription.xsd) and fmpy's own checks, and carries what the
    FMI 2.0 one carries, from the same tables: the DefaultExperiment, every variable's unit,
    declared type and display unit, min/max of parameters and inputs equal to the range table
    (enoise_fmi.ranges) the FMU enforces, the display units' factors and offsets; the facade's
    ``time`` is in s. Exact equality (the same numbers written twice)."""
    import zipfile
    from pathlib import Path

    import fmpy
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    from lxml import etree

    from enoise_fmi.ranges import ranges_of

    path3 = fmi3_fmus[name]
    schema = etree.XMLSchema(file=str(Path(fmpy.__file__).parent / "schema" / "fmi3" / "fmi3ModelDescription.xsd"))
    with zipfile.ZipFile(path3) as z:
        doc = etree.fromstring(z.read("modelDescription.xml"))
    assert schema.validate(doc), schema.error_log
    assert validate_fmu(str(path3)) == []
    md2, md3 = read_model_description(str(built_fmu(name))), read_model_description(str(path3))
    assert md3.fmiVersion == "3.0"
    e2, e3 = md2.defaultExperiment, md3.defaultExperiment
    assert (e3.startTime, e3.stopTime, e3.stepSize) == (e2.startTime, e2.stopTime, e2.stepSize)

    def shown(v):
        return v.displayUnit or getattr(v.declaredType, "displayUnit", None)

    v3 = {v.name: v for v in md3.modelVariables}
    assert v3["time"].unit == "s" and v3["time"].causality == "independent"
    limits = ranges_of(name)
    checked = 0
    for v in md2.modelVariables:
        w = v3[v.name]
        if v.type != "Real":
            continue
        assert w.type == "Float64", v.name
        assert w.unit == v.unit, v.name
        assert (w.declaredType and w.declaredType.name) == (v.declaredType and v.declaredType.name), v.name
        assert shown(w) == shown(v), v.name
        assert (w.min, w.max) == (v.min, v.max), v.name
        if v.causality in ("parameter", "input"):
            assert (float(w.min), float(w.max)) == limits[v.name], v.name
            checked += 1
    assert checked >= 5
    units2 = {u.name: {d.name: (d.factor, d.offset) for d in u.displayUnits} for u in md2.unitDefinitions}
    units3 = {u.name: {d.name: (d.factor, d.offset) for d in u.displayUnits} for u in md3.unitDefinitions}
    assert {k: v for k, v in units3.items() if k != "s"} == {k: v for k, v in units2.items() if k != "s"}
    assert units3["m"] == {"ft": (1.0 / 0.3048, 0.0)} and units3["K"] == {"degC": (1.0, -273.15)}


_START_DRIVER = r"""
import json, sys
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
path, sets = sys.argv[1], json.loads(sys.argv[2])
md = read_model_description(path)
var = {v.name: v for v in md.modelVariables}
f = FMU3Slave(guid=md.instantiationToken, unzipDirectory=extract(path),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
f.instantiate()
for name, value in sets.items():
    if isinstance(value, str):
        f.setString([var[name].valueReference], [value])
    else:
        f.setFloat64([var[name].valueReference], [float(value)])
f.enterInitializationMode(startTime=0.0)
f.exitInitializationMode()
f.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.05)
names = ["throttle", "p_amb", "thrust", "N2"]
out = dict(zip(names, f.getFloat64([var[n].valueReference for n in names])))
out["mode"] = f.getString([var["mode"].valueReference])[0]
out["mode"] = out["mode"].decode() if isinstance(out["mode"], bytes) else out["mode"]
f.terminate()
print(json.dumps(out))
import os
os._exit(0)
"""


def test_fmi3_start_values_come_from_its_model_description(fmi3_fmus, tmp_path):
    """The FMI 3.0 F100Engine with start values rewritten in its model description (Float64
    ``start``, String ``<Start value>``; FMI 3.0 section 2.4.7) starts from them: the values read
    back and the outputs after one step equal those of the original FMU given the same values
    with fmi3Set calls (bit for bit)."""
    import zipfile
    from xml.etree import ElementTree as ET

    starts = {"throttle": 0.6, "p_amb": 95461.0, "T_amb": 284.9, "Mach": 0.3, "h": 500.0}
    src = fmi3_fmus["F100Engine"]
    dest = tmp_path / "F100Engine.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "modelDescription.xml":
                root = ET.fromstring(data)
                for el in root.find("ModelVariables"):
                    if el.get("name") in starts:
                        el.set("start", repr(starts[el.get("name")]))
                    elif el.get("name") == "mode":
                        el.find("Start").set("value", "thrust")
                data = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
            zout.writestr(info, data)
    got = run_child(_START_DRIVER, dest, json.dumps({}), timeout=300)
    ref = run_child(_START_DRIVER, src, json.dumps({**starts, "mode": "thrust"}), timeout=300)
    assert got == ref
    assert got["mode"] == "thrust" and got["throttle"] == 0.6 and got["p_amb"] == 95461.0
