"""Scenario validation: every problem is found at once, before any FMU is instantiated, each naming file, key and what is allowed."""

import math
import textwrap

import pytest

from enoise.errors import ScenarioError
from orchestrator.scenario import convert_key, load_scenario_file, parse_connection


@pytest.fixture()
def resolver(built_fmu):
    """Built-in FMU name ("F16Flight", "demo/DemoPlant") -> the session's built FMU."""
    return lambda name: built_fmu(name.split("/")[-1])


def _never_resolve(name):
    raise AssertionError(f"FMU {name} must not be resolved for a file that cannot be read")


def _problems(tmp_path, text, resolver):
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent(text))
    with pytest.raises(ScenarioError) as info:
        load_scenario_file(path, fmu_resolver=resolver)
    for p in info.value.problems:
        assert str(path) in p  # every message names the file
    return info.value.problems


def test_unit_suffix_conversion():
    """Suffix factors are exact by definition: 1 deg = pi/180 rad, 1 kt = 1852/3600 m/s,
    1 ft = 0.3048 m (international foot); relative tolerance 1e-12."""
    assert convert_key("theta_climb_deg", 10.0) == ("theta_climb", pytest.approx(math.radians(10.0), rel=1e-12), "_deg")
    assert convert_key("V_cas_climb_kt", 250) == ("V_cas_climb", pytest.approx(250 * 1852 / 3600, rel=1e-12), "_kt")
    assert convert_key("h_final_ft", 5000) == ("h_final", pytest.approx(1524.0, rel=1e-12), "_ft")
    assert convert_key("mass", 11190.0) == ("mass", 11190.0, None)


def test_connection_syntax():
    """'a.x -> b.y' is the connection syntax of the built-in system file (data/enoise_system.toml)."""
    assert parse_connection("flight.thrust_demand -> engine.thrust_demand") == ("flight", "thrust_demand", "engine", "thrust_demand")
    with pytest.raises(ValueError, match="instance.output -> instance.input"):
        parse_connection("flight.thrust engine.thrust")
    with pytest.raises(ValueError, match="instance.variable"):
        parse_connection("flight -> engine.thrust")


def test_many_structural_problems_reported_together(tmp_path, resolver):
    """Twelve different kinds of bad input in one file give twelve messages, in one error,
    checked against the real F16Flight/F100Engine/JetNoise FMUs."""
    problems = _problems(tmp_path, """
        [scenario]
        name = "bad"

        [simulaton]                 # 1 unknown section, did-you-mean
        stop = 10.0

        [simulation]
        stop = -5.0                 # 2 stop before start
        step = 0.0                  # 3 non-positive step
        scheme = "jakobi"           # 4 unknown scheme, did-you-mean
        step_multiple = { noise = 0 }   # 5 step multiple < 1
        stepsize = 0.1              # 6 unknown key, did-you-mean

        [flight]
        throttle_takeoff = 1.5      # 7 out of range
        theta_climb_deg = "ten"     # 8 unit suffix on a non-number
        mass = -3.0                 # 9 out of range (non-positive mass)

        [outputs]
        result_dir = "../../etc"    # 10 escapes the working directory
        record = ["flightx"]        # 11 not instance.variable

        [sweep]
        "wing.span" = [1.0, 2.0]    # 12 unknown instance
        """, resolver)
    text = "\n".join(problems)
    assert len(problems) == 12, text
    assert "unknown section [simulaton] (did you mean 'simulation'?)" in text
    assert "stop = -5.0: must be greater than start" in text
    assert "step = 0.0: must be a positive number" in text
    assert "scheme = 'jakobi' (did you mean 'jacobi'?)" in text
    assert "step_multiple.noise = 0" in text
    assert "unknown key 'stepsize' (did you mean 'step'?)" in text
    # the ranges are the model description's min/max (written from enoise_fmi.ranges), in its unit
    assert "[flight] throttle_takeoff = 1.5: outside the allowed range 0..1" in text
    assert "theta_climb_deg = 'ten': a '_deg' key needs a number" in text
    assert "[flight] mass = -3.0: outside the allowed range 5000..20000 kg" in text
    assert "result_dir = '../../etc'" in text
    assert "'flightx' is not of the form 'instance.variable'" in text
    assert "[sweep] 'wing.span': no instance 'wing'" in text


def test_type_errors_and_missing_stop(tmp_path, resolver):
    """Wrong TOML types and a missing required key are named with the type expected."""
    problems = _problems(tmp_path, """
        [simulation]
        step = "fast"
        default_connections = "yes"
        """, resolver)
    text = "\n".join(problems)
    assert "[simulation] step = 'fast': expected integer or number" in text
    assert "default_connections = 'yes': expected true/false" in text
    assert "[simulation] stop is required" in text


def test_invalid_toml_and_missing_file(tmp_path):
    """A file that is not TOML, or not there, is reported without building any FMU."""
    problems = _problems(tmp_path, "[simulation\nstop = 1\n", _never_resolve)
    assert "not valid TOML" in problems[0]
    with pytest.raises(ScenarioError, match="scenario file not found"):
        load_scenario_file(tmp_path / "nope.toml", fmu_resolver=_never_resolve)


def test_connection_problems(tmp_path, resolver):
    """A connection to an unknown instance and a connection table without 'to'."""
    problems = _problems(tmp_path, """
        [simulation]
        stop = 1.0
        [[connections]]
        from = "flight.throttle"
        to = "motor.throttle"
        [[connections]]
        from = "flight.h"
        """, resolver)
    text = "\n".join(problems)
    assert "no instance 'motor'" in text
    assert "needs exactly the keys 'from' and 'to'" in text


def test_missing_fmu_file(tmp_path, resolver):
    """A replaced FMU given by a path that does not exist is reported, naming the path."""
    problems = _problems(tmp_path, """
        [simulation]
        stop = 1.0
        [fmus]
        engine = "other_engine.fmu"
        """, resolver)
    assert any("[fmus] engine = 'other_engine.fmu': file not found" in p for p in problems)


def test_shipped_scenarios_are_structurally_valid(tmp_path):
    """Every scenario in scenarios/ passes the structural stage: with a resolver that finds
    no FMU, the only problems reported are the FMUs not found (the FMU stage is tested with
    the built FMUs in tests/coupled).  The same resolver on a file with a structural error
    reports that error too (so this check can fail)."""
    from pathlib import Path

    def no_fmus(name):
        raise FileNotFoundError("not built in this test")

    def structural(path):
        with pytest.raises(ScenarioError) as info:
            load_scenario_file(path, fmu_resolver=no_fmus)
        return [p for p in info.value.problems if "not built in this test" not in p]

    paths = sorted(Path(__file__).parents[2].joinpath("scenarios").rglob("*.toml"))
    assert len(paths) >= 7
    for path in paths:
        assert structural(path) == [], path
    bad = tmp_path / "bad.toml"
    bad.write_text(paths[0].read_text().replace("[simulation]", "[simulation]\nschem = 1", 1))
    assert any("schem" in p for p in structural(bad))


# ----------------------------------------------------------------- second stage: real FMUs


def test_demo_scenario_loads_into_the_demo_system(resolver):
    """scenarios/demo.toml gives the demonstration system: three instances, four
    connections, SI settings, the observer's result file parameter."""
    from pathlib import Path

    sc = load_scenario_file(Path(__file__).parents[2] / "scenarios" / "demo.toml", resolver)
    s = sc.system
    assert [c.name for c in s.components] == ["plant", "actuator", "observer"]
    assert len(s.connections) == 4
    assert s.settings.stop == 5.0 and s.settings.step == 0.01 and s.settings.stop_when == "observer.settled"
    assert s.component("observer").parameters == {"result_path": "observer.npz"}
    assert sc.cases == (("base", s),)


DEMO_HEAD = """
    [scenario]
    base_system = "empty"
    [fmus]
    plant = "demo/DemoPlant"
    actuator = "demo/DemoActuator"
    observer = "demo/DemoObserver"
    """


def test_fmu_stage_problems_reported_together(tmp_path, resolver):
    """Against the model descriptions: an unknown parameter (did-you-mean), a wrong type, an
    output used as a parameter, a connection to a missing input, an input-to-input connection,
    a connection between different units, a non-Boolean stop condition, an unknown recorded
    variable, an unmatched shared parameter."""
    problems = _problems(tmp_path, DEMO_HEAD + """
    [simulation]
    stop = 1.0
    stop_when = "observer.ise"
    [plant]
    stifness = 3.0
    mass = "heavy"
    x = 1.0
    [atmosphere]
    dT_isa = 5.0
    [[connections]]
    from = "plant.x"
    to = "observer.xx"
    [[connections]]
    from = "actuator.x"
    to = "plant.force"
    [outputs]
    record = ["plant.acceleration"]
    """, resolver)
    text = "\n".join(problems)
    assert len(problems) == 9, text
    assert "FMU 'plant' has no parameter 'stifness' (did you mean 'stiffness'?)" in text
    assert "[plant] mass = 'heavy': 'plant.mass' is a Real, expected integer or number" in text
    assert "'plant.x' is an output, not a parameter or input" in text
    assert "'observer' has no input 'xx'" in text
    assert "'actuator.x' is an input, not an output" in text
    assert "incompatible units m -> N" in text
    assert "stop_when = 'observer.ise': must name a Boolean output" in text
    assert "'plant' has no variable 'acceleration'" in text
    assert "[atmosphere] dT_isa: no FMU has a parameter 'dT_isa'" in text


def test_incompatible_connection_types(tmp_path, resolver):
    """A Boolean output cannot feed a Real input."""
    problems = _problems(tmp_path, DEMO_HEAD + """
    [simulation]
    stop = 1.0
    [[connections]]
    from = "observer.settled"
    to = "actuator.x"
    """, resolver)
    assert any("incompatible types Boolean -> Real" in p for p in problems), problems


def test_sweep_cases_are_the_cartesian_product(tmp_path, resolver):
    """[sweep] with 2 x 3 values gives 6 cases, each with its SI values, labels distinct."""
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent(DEMO_HEAD + """
    [simulation]
    stop = 1.0
    [sweep]
    "plant.stiffness" = [1.0, 2.0]
    "actuator.gain" = [0.5, 1.0, 2.0]
    """))
    sc = load_scenario_file(path, resolver)
    assert len(sc.cases) == 6
    assert len({label for label, _ in sc.cases}) == 6
    assert sc.cases[0][0] == "plant.stiffness=1_actuator.gain=0.5"  # as written, not in SI
    values = sorted((s.component("plant").parameters["stiffness"], s.component("actuator").parameters["gain"]) for _, s in sc.cases)
    assert values == [(1.0, 0.5), (1.0, 1.0), (1.0, 2.0), (2.0, 0.5), (2.0, 1.0), (2.0, 2.0)]


def test_structural_and_fmu_problems_reported_together(tmp_path, resolver):
    """A structural problem (unknown section) does not hide the FMU-stage problems (unknown
    parameter, wrong type): all are in one error."""
    problems = _problems(tmp_path, """
    [scenarioo]
    name = "x"
    [simulation]
    stop = 1.0
    [engine]
    throttle_gain = 2.0
    [flight]
    mass = "heavy"
    h_final = -5.0
    """, resolver)
    text = "\n".join(problems)
    assert "unknown section [scenarioo] (did you mean 'scenario'?)" in text
    assert "FMU 'engine' has no parameter 'throttle_gain'" in text
    assert "[flight] mass = 'heavy': 'flight.mass' is a Real" in text
    assert "[flight] h_final = -5.0: outside the allowed range" in text


def test_choices_order_and_user_units(tmp_path, resolver):
    """String parameters are checked against the closed sets of enoise_fmi.ranges, ordered
    pairs (h_final > h0, grid max > min) against each other, and a range problem of a suffixed
    key is shown in the user's unit (30 deg limit, not 0.5236 rad)."""
    problems = _problems(tmp_path, """
    [simulation]
    stop = 1.0
    [flight]
    procedure = "takeoff"
    thrust_source = "tabel"
    aero_model = "medfi"
    h0 = 1000.0
    h_final = 500.0
    theta_climb_deg = 45.0
    [noise]
    grid_x_min = 1000.0
    grid_x_max = -1000.0
    """, resolver)
    text = "\n".join(problems)
    assert "[flight] thrust_source = 'tabel' (did you mean 'table'?); allowed: engine, table" in text
    assert "[flight] aero_model = 'medfi'; allowed: hifi, lofi" in text
    assert "[flight] h_final = 500 must be greater than [flight] h0 = 1000" in text
    assert "[flight] theta_climb_deg = 45.0: outside the allowed range -30..30 deg" in text
    assert "[noise] grid_x_max = -1000 must be greater than [noise] grid_x_min = 1000" in text
    assert len(problems) == 5, text


def test_noise_sources_checked_before_the_run(tmp_path, resolver):
    """[noise] sources: each comma-separated name must be one of the five sources; an unknown
    name is reported with the allowed ones before any FMU runs; a valid list passes."""
    problems = _problems(tmp_path, """
    [simulation]
    stop = 1.0
    [noise]
    sources = "jet_mixing, fan, rotor_alone"
    """, resolver)
    text = "\n".join(problems)
    assert ("[noise] sources = 'jet_mixing, fan, rotor_alone': unknown name(s) 'rotor_alone'; "
            "allowed (comma-separated): jet_mixing, jet_shock, fan, core, airframe") in text
    assert len(problems) == 1, text
    path = tmp_path / "ok.toml"
    path.write_text(textwrap.dedent("""
    [simulation]
    stop = 1.0
    [noise]
    sources = "jet_mixing, airframe"
    """))
    sc = load_scenario_file(path, fmu_resolver=resolver)
    noise = next(c for c in sc.system.components if c.name == "noise")
    assert noise.parameters["sources"] == "jet_mixing, airframe"
