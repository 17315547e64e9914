"""One validation for scenarios, SSP packages and the master (orchestrator.validation).

Before, each of the three checked a system with its own code and they disagreed: an
Integer -> Real connection passed the scenario and was refused by the master, and the
scenario's parameter ranges were its own table while the master checked none. Each test
here gives the same bad system to all three front ends and asserts the same verdict, with the
allowed range named as the FMU's model description gives it (reference: the ``min``/``max``
attributes of the built ``modelDescription.xml``, read here with fmpy independently of the
code under test, and the table they are generated from, ``enoise_fmi.ranges``).
"""

from __future__ import annotations

import dataclasses
import re
import textwrap

import pytest

import orchestrator.master as master
from enoise.errors import ScenarioError
from enoise_fmi.ranges import PARAMETER_RANGES
from orchestrator.scenario import load_scenario_file
from orchestrator.ssp import read_ssp, write_ssp
from orchestrator.system import Connection


@pytest.fixture()
def resolver(built_fmu):
    return lambda name: built_fmu(name.split("/")[-1])


def _scenario(tmp_path, body: str, resolver):
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent("[simulation]\nstop = 1.0\nstep = 0.05\n" + body))
    return path, lambda: load_scenario_file(path, fmu_resolver=resolver)


def _problems(call) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        call()
    return info.value.problems


def _verdicts(tmp_path, system, monkeypatch) -> dict[str, list[str]]:
    """The problems the master and the SSP reader find in ``system``; the master must find
    them before any FMU is loaded (no instance created, no result folder)."""

    def never(*args, **kwargs):
        raise AssertionError("an FMU was loaded before the validation refused the system")

    monkeypatch.setattr(master, "_Instance", never)
    run_dir = tmp_path / "run"
    out = {"master": _problems(lambda: master.simulate(system, run_dir, progress=False))}
    assert not run_dir.exists()
    package = write_ssp(system, tmp_path / "bad.ssp")  # export writes what it is given
    out["ssp"] = _problems(lambda: read_ssp(package, tmp_path / "unpacked"))
    return out


def _md_range(fmu, name: str) -> tuple[float, float]:
    """min/max of variable ``name`` in the FMU's modelDescription.xml (fmpy, no validation code)."""
    from fmpy import read_model_description

    var = next(v for v in read_model_description(str(fmu)).modelVariables if v.name == name)
    return float(var.min), float(var.max)


def _matching(problems: list[str], pattern: str) -> list[str]:
    """The part of each problem from ``pattern`` on (the front ends' labels differ before it)."""
    return [m.group(0) for p in problems if (m := re.search(pattern, p))]


def test_integer_to_real_connection_same_verdict(tmp_path, resolver, monkeypatch):
    """flight.phase (Integer output) -> engine.throttle (Real input): refused by all three,
    each with the same reason naming both types (a connection joins variables of one type)."""
    good, _ = _scenario(tmp_path, "", resolver)
    system = load_scenario_file(good, fmu_resolver=resolver).system
    bad_conn = Connection("flight", "phase", "engine", "throttle")
    conns = tuple(c for c in system.connections if (c.target, c.target_variable) != ("engine", "throttle"))
    bad = dataclasses.replace(system, connections=conns + (bad_conn,))

    path, load = _scenario(tmp_path, '[[connections]]\nfrom = "flight.phase"\nto = "engine.throttle"\n', resolver)
    verdicts = {"scenario": _problems(load), **_verdicts(tmp_path, bad, monkeypatch)}
    expected = "'flight.phase -> engine.throttle': incompatible types Integer -> Real"
    for front, problems in verdicts.items():
        assert _matching(problems, re.escape(expected) + ".*") == [
            expected + " (a connection joins two variables of one type)"], (front, problems)
    assert all(str(path) in p for p in verdicts["scenario"])
    assert all("bad.ssp: SystemStructure.ssd: ssd:Connection" in p for p in _matching(
        verdicts["ssp"], ".*incompatible types.*"))


def test_out_of_range_h0_and_mass_same_verdict(tmp_path, resolver, built_fmu, monkeypatch):
    """h0 = -100 m and mass = 30000 kg: refused by all three with the allowed range of the
    model description (equal to enoise_fmi.ranges, from which the build writes it), in its
    unit; before, the scenario used its own table and the master let the FMU refuse them at
    initialisation."""
    fmu = built_fmu("F16Flight")
    assert _md_range(fmu, "h0") == PARAMETER_RANGES["F16Flight"]["h0"] == (0.0, 12000.0)
    assert _md_range(fmu, "mass") == PARAMETER_RANGES["F16Flight"]["mass"] == (5000.0, 20000.0)
    base = load_scenario_file(_scenario(tmp_path, "", resolver)[0], fmu_resolver=resolver).system
    flight = base.component("flight")
    params = {**flight.parameters, "h0": -100.0, "mass": 30000.0}
    comps = tuple(dataclasses.replace(c, parameters=params) if c.name == "flight" else c for c in base.components)
    path, load = _scenario(tmp_path, "[flight]\nh0 = -100.0\nmass = 30000.0\n", resolver)
    verdicts = {"scenario": _problems(load),
                **_verdicts(tmp_path, dataclasses.replace(base, components=comps), monkeypatch)}
    for front, problems in verdicts.items():
        assert _matching(problems, r"= -100\.0: outside.*") == ["= -100.0: outside the allowed range 0..12000 m"], (front, problems)
        assert _matching(problems, r"= 30000\.0: outside.*") == ["= 30000.0: outside the allowed range 5000..20000 kg"], (front, problems)
    # each names its own key: the scenario's TOML key, the SSV parameter, the instance variable
    assert any(p.startswith(f"{path}: [flight] h0 = -100.0") for p in verdicts["scenario"])
    assert any("resources/flight.ssv: ssv:Parameter" in p and "name='h0' = -100.0" in p for p in verdicts["ssp"])
    assert any(p.endswith(": flight.h0 = -100.0: outside the allowed range 0..12000 m") for p in verdicts["master"])


def test_suffixed_value_shown_in_its_unit(tmp_path, resolver):
    """A range problem of a suffixed key is shown in the user's unit: h0_ft = -10 ft against
    0..12000 m = 0..39370.1 ft (1 ft = 0.3048 m exactly)."""
    _, load = _scenario(tmp_path, "[flight]\nh0_ft = -10.0\n", resolver)
    problems = _problems(load)
    assert _matching(problems, r"\[flight\] h0_ft.*") == [
        f"[flight] h0_ft = -10.0: outside the allowed range 0..{12000 / 0.3048:.6g} ft"], problems


#: Lower bounds of the range table that the flight model excludes: it asks for t_max > 0 and
#: level_duration > 0 (F16Parameters.problems), which an FMI min (inclusive) cannot state.
_OPEN_LOWER_BOUNDS = ("t_max", "level_duration")


def test_range_table_within_the_flight_model():
    """Every F16Flight range of enoise_fmi.ranges (the model description's min/max, what the
    validation allows) is accepted by the flight model's own checks at both ends
    (reference: enoise.flight.simulation.F16Parameters.problems, level procedure, where no
    procedure rule applies), so a value the validation passes is not refused at
    initialisation. Before, V_cas_climb allowed 40..450 m/s against the model's 0..400 m/s."""
    from enoise.flight.simulation import F16Parameters

    refused = []
    for key, (lo, hi) in PARAMETER_RANGES["F16Flight"].items():
        for bound in ((hi,) if key in _OPEN_LOWER_BOUNDS else (lo, hi)):
            problems = [p for p in F16Parameters(procedure="level", **{key: bound}).problems()
                        if p.startswith(f"{key} ")]
            refused += problems
    assert refused == [], refused
