"""The model descriptions of the three FMUs are complete (FMI 2.0 section 2.2).

References: FMI 2.0 sections 2.2.2 (UnitDefinitions, DisplayUnit: display = factor * value
+ offset), 2.2.3 (TypeDefinitions), 2.2.5 (DefaultExperiment), 2.2.7 (initial="calculated"
outputs carry no start); the international knot (1852 m / 3600 s) and foot (0.3048 m);
enoise_fmi.ranges, the table the FMUs check their parameters and inputs against.
"""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from enoise_fmi.ranges import FREE_TEXT_PARAMETERS, PARAMETER_CHOICES, ranges_of

NAMES = ("F16Flight", "F100Engine", "JetNoise")


@pytest.mark.parametrize("name", NAMES)
def test_model_description_is_complete(built_fmu, name):
    """fmpy validate is clean; DefaultExperiment is there; every Real parameter and input has
    min/max equal to the range table the FMU enforces (and its start inside); every output
    is initial="calculated" without a start; every String parameter but the free-text ones
    (FREE_TEXT_PARAMETERS) has its allowed values in the table; Real variables of a known quantity carry a
    declared type that exists."""
    path = built_fmu(name)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    exp = md.defaultExperiment
    assert exp is not None and float(exp.startTime) == 0.0 and float(exp.stopTime) > 0 and float(exp.stepSize) > 0
    limits = ranges_of(name)
    types = {t.name for t in md.typeDefinitions}
    for v in md.modelVariables:
        if v.type == "Real" and v.causality in ("parameter", "input"):
            assert v.name in limits, f"{name}.{v.name} has no range"
            assert (float(v.min), float(v.max)) == limits[v.name], v.name
            assert float(v.min) <= float(v.start) <= float(v.max), v.name
        if v.causality == "output":
            assert v.initial == "calculated" and v.start is None, v.name
        if v.type == "Real" and v.unit in ("rad", "m", "m/s", "K", "Pa", "N"):
            assert v.declaredType is not None and v.declaredType.name in types, v.name
        if (v.type == "String" and v.causality == "parameter"
                and v.name not in FREE_TEXT_PARAMETERS.get(name, ())):
            assert v.name in PARAMETER_CHOICES[name], v.name


def test_display_units(built_fmu):
    """Angles show in deg, airspeeds in kt, heights in ft, with the exact factors."""
    md = read_model_description(str(built_fmu("F16Flight")))
    units = {u.name: {d.name: d for d in u.displayUnits} for u in md.unitDefinitions}
    assert float(units["rad"]["deg"].factor) == pytest.approx(180.0 / math.pi, rel=1e-15)
    assert float(units["m/s"]["kt"].factor) == pytest.approx(3600.0 / 1852.0, rel=1e-15)
    assert float(units["m"]["ft"].factor) == pytest.approx(1.0 / 0.3048, rel=1e-15)
    assert float(units["K"]["degC"].offset) == -273.15
    shown = {v.name: v.displayUnit or getattr(v.declaredType, "displayUnit", None) for v in md.modelVariables}
    assert shown["theta_climb"] == shown["theta"] == shown["alpha"] == "deg"
    assert shown["V_cas_climb"] == shown["V_cas"] == shown["V_t"] == "kt"
    assert shown["h0"] == shown["h_final"] == shown["h"] == shown["altitude"] == "ft"
    assert shown["x"] is None and shown["vx"] is None   # other lengths and speeds stay SI


def test_enoise_info_shows_ranges_and_display_units(built_fmu):
    """`enoise info` lists the default experiment, each variable's declared type, display
    unit with its factor, and min/max."""
    out = subprocess.run([sys.executable, "-m", "orchestrator.cli", "info", str(built_fmu("F16Flight"))],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "default experiment: start 0.0 s, stop 300.0 s, step 0.05 s" in out.stdout
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("V_cas_climb "))
    assert "Airspeed" in line and "kt (x1.94384)" in line and "40.0" in line and "400.0" in line
