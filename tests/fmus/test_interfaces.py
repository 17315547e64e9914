"""The FMU interface tables (enoise_fmi.interfaces) against the built model descriptions.

Reference: the FMI 2.0 standard, section 2.2.7 (ScalarVariable: name, causality,
variability, type element, start, unit).  Each table row must appear in the built FMU's
``modelDescription.xml`` with the same causality, type, unit and start value, in the same
order (the order of the value references); exact comparison (Real start values to the 16
significant digits pythonfmu writes).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest

from enoise_fmi.guard import ZERO_INPUTS_PARAMETER
from enoise_fmi.interfaces import f16_flight, f100_engine, jet_noise, track_replay

TABLES = {"F16Flight": f16_flight, "F100Engine": f100_engine, "JetNoise": jet_noise,
          "TrackReplay": track_replay}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from orchestrator.build import build_all

    return build_all(tmp_path_factory.mktemp("fmus"))


@pytest.mark.parametrize("name", sorted(TABLES))
def test_table_rows_are_the_model_description(built, name):
    with zipfile.ZipFile(built[name]) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    variables = root.find("ModelVariables").findall("ScalarVariable")
    rows = TABLES[name].variables()
    # the guard layer (enoise_fmi.guard) registers its own parameter after the table's rows
    assert [v.get("name") for v in variables] == [r.name for r in rows] + [ZERO_INPUTS_PARAMETER]
    for sv, row in zip(variables, rows):
        kind = next(iter(sv)).tag
        assert kind == row.kind, row.name
        assert sv.get("causality") == row.causality, row.name
        assert sv.get("description") == row.description, row.name
        element = sv.find(kind)
        if kind == "Real":
            assert element.get("unit", "") == row.unit, row.name
        start = element.get("start")
        if start is not None and row.causality != "output":
            # pythonfmu writes Real start values with 16 significant digits (1e-15 relative)
            expected = {"Real": lambda v: math.isclose(float(v), float(row.start),
                                                       rel_tol=1e-15, abs_tol=0.0),
                        "Integer": lambda v: int(v) == int(row.start),
                        "Boolean": lambda v: (v == "true") == bool(row.start),
                        "String": lambda v: v == str(row.start)}[kind]
            assert expected(start), (row.name, start, row.start)


def test_every_fmu_script_uses_its_table():
    """The wrappers register their table and declare no variable of their own."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "fmus"
    for name, module in TABLES.items():
        text = (root / f"{name}.py").read_text()
        assert f"interfaces import {module.__name__.rsplit('.', 1)[1]} as interface" in text
        assert "register_variable(" not in text, name
