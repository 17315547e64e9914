"""The noise FMU's ``kernel`` parameter: declared with its default, checked by the scenario
validation against the allowed values of enoise_fmi.ranges (compiled, reference)."""

import textwrap

import pytest
from fmpy import read_model_description

from enoise.errors import ScenarioError
from orchestrator.scenario import load_scenario_file


@pytest.fixture(scope="module")
def jetnoise_fmu(built_fmu):
    return built_fmu("JetNoise")


def test_kernel_parameter_declared(jetnoise_fmu):
    """A fixed String parameter with start "compiled" (NoiseParameters' default)."""
    names = {v.name: v for v in read_model_description(str(jetnoise_fmu)).modelVariables}
    v = names["kernel"]
    assert (v.causality, v.variability, v.type, v.start) == ("parameter", "fixed", "String",
                                                             "compiled")


def test_bad_kernel_refused_before_the_run(tmp_path, built_fmu):
    """[noise] kernel = "fast" is refused by the scenario validation, naming the allowed
    values; "reference" passes."""
    resolver = (lambda name: built_fmu(name.split("/")[-1]))
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent("""
        [simulation]
        stop = 1.0
        [noise]
        kernel = "fast"
        """))
    with pytest.raises(ScenarioError) as info:
        load_scenario_file(path, fmu_resolver=resolver)
    text = "\n".join(info.value.problems)
    assert "[noise] kernel = 'fast'" in text and "allowed: compiled, reference" in text, text
    assert len(info.value.problems) == 1, text
    path.write_text(path.read_text().replace('"fast"', '"reference"'))
    sc = load_scenario_file(path, fmu_resolver=resolver)
    noise = next(c for c in sc.system.components if c.name == "noise")
    assert noise.parameters["kernel"] == "reference"
